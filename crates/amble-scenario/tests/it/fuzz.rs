//! No input makes a reader panic: arbitrary bytes, and truncated or mutated
//! copies of real scenarios.

use proptest::prelude::*;

use crate::scenarios;

fn real_xml() -> &'static str {
    static XML: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    XML.get_or_init(|| std::fs::read_to_string(scenarios("commonroad/scenario3.xml")).unwrap())
}

fn real_toml() -> &'static str {
    static TOML: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TOML.get_or_init(|| std::fs::read_to_string(scenarios("walkway/campus_walkway.toml")).unwrap())
}

/// Cuts `s` at a char boundary at or before `at`.
fn floor_char(s: &str, at: usize) -> usize {
    let mut i = at.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A mutation: replace `[a, a + len)` with `insert`.
fn mutate(s: &str, a: usize, len: usize, insert: &str) -> String {
    let a = floor_char(s, a);
    let b = floor_char(s, a.saturating_add(len));
    format!("{}{}{}", &s[..a], insert, &s[b..])
}

fn both(text: &str) {
    let _ = amble_scenario::from_commonroad_str(text, "fuzz.xml");
    let _ = amble_scenario::from_walkway_str(text, "fuzz.toml");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        both(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn xml_like_noise_never_panics(text in "[<>/a-zA-Z =\"0-9.\\-]{0,300}") {
        both(&format!("<commonRoad timeStepSize=\"0.1\">{text}"));
    }

    #[test]
    fn truncated_scenarios_never_panic(frac in 0.0f64..1.0) {
        let xml = real_xml();
        let _ = amble_scenario::from_commonroad_str(&xml[..floor_char(xml, (frac * xml.len() as f64) as usize)], "t.xml");
        let toml = real_toml();
        let _ = amble_scenario::from_walkway_str(&toml[..floor_char(toml, (frac * toml.len() as f64) as usize)], "t.toml");
    }

    #[test]
    fn mutated_scenarios_never_panic(
        frac in 0.0f64..1.0,
        len in 0usize..40,
        insert in "[<>/0-9.eE+\\-naif \\[\\],=]{0,12}",
    ) {
        let xml = real_xml();
        let _ = amble_scenario::from_commonroad_str(&mutate(xml, (frac * xml.len() as f64) as usize, len, &insert), "m.xml");
        let toml = real_toml();
        let _ = amble_scenario::from_walkway_str(&mutate(toml, (frac * toml.len() as f64) as usize, len, &insert), "m.toml");
    }

    #[test]
    fn random_numbers_in_real_scenarios_never_panic(k in 0usize..400, v in any::<f64>()) {
        let xml = real_xml();
        let hits: Vec<usize> = xml.match_indices("<x>").map(|(i, _)| i + 3).collect();
        let at = hits[k % hits.len()];
        let end = at + xml[at..].find('<').unwrap();
        let changed = format!("{}{v}{}", &xml[..at], &xml[end..]);
        let _ = amble_scenario::from_commonroad_str(&changed, "n.xml");
        let toml = real_toml();
        let nums: Vec<usize> = toml.match_indices("= ").map(|(i, _)| i + 2).collect();
        let at = nums[k % nums.len()];
        let end = at + toml[at..].find(['\n', ',' , ']']).unwrap_or(0);
        let changed = format!("{}{v:?}{}", &toml[..at], &toml[end..]);
        let _ = amble_scenario::from_walkway_str(&changed, "n.toml");
    }
}
