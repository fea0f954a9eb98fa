//! `cargo xtask experiments` at scale (issue 11): a file that does not
//! load is recorded with its reason and the batch goes on (status 1 only
//! with `--strict`); two shards merged by `cargo xtask report` give the
//! same summary, tables, figures and outcome table as one unsharded run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf()
}

/// Two bundled walkways, one CommonRoad T-junction, one file that does not
/// load (NaN coordinate) and `copy`, a file holding the first walkway under
/// another file name (the same scenario name: shard 1/2 holds the first,
/// 2/2 the copy), in list order.
fn files(copy: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = [
        "scenarios/walkway/campus_walkway.toml",
        "scenarios/commonroad/ZAM_Tjunction-1_100_T-1.xml",
        "tests/malformed/scenarios/nan_coordinate.xml",
        "scenarios/walkway/junction_turn.toml",
    ]
    .iter()
    .map(|f| root().join(f))
    .collect();
    v.insert(3, copy.to_path_buf());
    v
}

fn xtask(args: &[&str], paths: &[&Path]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_xtask"));
    cmd.args(args);
    for p in paths {
        cmd.arg(p);
    }
    cmd.output().expect("xtask runs")
}

/// `experiments` on `files()` with a step cap, into `out`, with extra arguments.
fn experiments(out: &Path, copy: &Path, extra: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_xtask"));
    cmd.arg("experiments").arg("--scenarios");
    cmd.args(files(copy));
    cmd.args(["--max-steps", "12", "--out"])
        .arg(out)
        .args(extra);
    let o = cmd.output().expect("xtask runs");
    assert!(
        o.status.success(),
        "experiments {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `summary.json` with every `timing` object removed (wall-clock figures).
fn summary_without_timing(dir: &Path) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(o) => {
                o.remove("timing");
                o.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: Value = serde_json::from_str(&read(&dir.join("summary.json"))).expect("json");
    strip(&mut v);
    v
}

/// Every table line of `report.md` outside the timing table.
fn report_tables(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_timing = false;
    for l in read(&dir.join("report.md")).lines() {
        if l.starts_with('#') {
            in_timing = l == "### Timing";
        }
        if l.starts_with('|') && !in_timing {
            out.push(l.to_string());
        }
    }
    out
}

/// Figure files by name.
fn figures(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir.join("figures"))
        .expect("figures")
        .map(|e| {
            let p = e.expect("entry").path();
            (
                p.file_name().expect("name").to_string_lossy().into_owned(),
                read(&p),
            )
        })
        .collect();
    v.sort();
    v
}

fn indices(dir: &Path) -> Vec<u64> {
    let v: Value = serde_json::from_str(&read(&dir.join("summary.json"))).expect("json");
    v["files"]
        .as_array()
        .expect("files")
        .iter()
        .map(|f| f["index"].as_u64().expect("index"))
        .collect()
}

#[test]
fn two_shards_merged_equal_one_unsharded_run() {
    let tmp = std::env::temp_dir().join(format!("amble-xtask-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("temp folder");
    let copy = tmp.join("campus_copy.toml");
    std::fs::copy(root().join("scenarios/walkway/campus_walkway.toml"), &copy).expect("copy");
    let whole = tmp.join("whole");
    let table = tmp.join("whole_table.md");
    let o = experiments(&whole, &copy, &["--table", table.to_str().expect("utf-8")]);
    // the file that does not load is a failure, not the end of the batch
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("1 failure"), "{stderr}");
    let s = summary_without_timing(&whole);
    let failures = s["failures"].as_array().expect("failures");
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert_eq!(failures[0]["stage"], "load");
    assert_eq!(failures[0]["index"], 2);
    assert!(
        failures[0]["reason"]
            .as_str()
            .is_some_and(|r| r.contains("NaN")),
        "{failures:?}"
    );
    assert_eq!(s["runs"].as_array().map(Vec::len), Some(8));
    // the copy's runs have a folder of their own
    assert!(
        whole
            .join("campus_walkway~campus_copy/proposed/metrics.json")
            .is_file()
    );
    let md = read(&whole.join("report.md"));
    assert!(md.contains("## Failures"), "no failures section");
    assert!(
        md.lines()
            .any(|l| l.contains("nan_coordinate.xml") && l.contains("load failure")),
        "failure not in the report"
    );

    let s1 = tmp.join("s1");
    let s2 = tmp.join("s2");
    experiments(&s1, &copy, &["--shard", "1/2"]);
    experiments(&s2, &copy, &["--shard", "2/2"]);
    assert_eq!(indices(&s1), [0, 2, 4]);
    assert_eq!(indices(&s2), [1, 3]);
    assert!(read(&s1.join("report.md")).contains("covers shard 1/2"));

    let merged = tmp.join("merged");
    let merged_table = tmp.join("merged_table.md");
    let o = xtask(
        &[
            "report",
            "--table",
            merged_table.to_str().expect("utf-8"),
            "--out",
        ],
        &[&merged, &s2, &s1],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    assert_eq!(summary_without_timing(&merged), s);
    let (a, b) = (report_tables(&whole), report_tables(&merged));
    assert!(a.len() > 40, "few table lines: {}", a.len());
    assert_eq!(a, b);
    let (fa, fb) = (figures(&whole), figures(&merged));
    assert!(fa.len() > 8, "few figures: {}", fa.len());
    assert_eq!(
        fa.iter().map(|f| &f.0).collect::<Vec<_>>(),
        fb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x.1 == y.1, "figure {} differs", x.0);
    }
    // the outcome table pages differ only in the command they name
    let body = |p: &Path| -> Vec<String> {
        read(p)
            .lines()
            .filter(|l| !l.starts_with("Written by"))
            .map(str::to_string)
            .collect()
    };
    let (ta, tb) = (body(&table), body(&merged_table));
    assert_eq!(ta, tb);
    // one row per file and method
    let rows: Vec<&String> = ta
        .iter()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| File"))
        .collect();
    assert_eq!(rows.len(), 10, "{rows:?}");
    assert!(
        rows.iter()
            .any(|r| r.starts_with("| nan_coordinate.xml | — | proposed | load failure | line ")),
        "{rows:?}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn strict_fails_on_a_failure_but_still_writes_the_report() {
    let tmp = std::env::temp_dir().join(format!("amble-xtask-strict-{}", std::process::id()));
    let bad = root().join("tests/malformed/scenarios/nan_coordinate.xml");
    let o = xtask(
        &["experiments", "--strict", "--scenarios"],
        &[&bad, Path::new("--out"), &tmp],
    );
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("1 failure") && stderr.contains("--strict"),
        "{stderr}"
    );
    let md = read(&tmp.join("report.md"));
    assert!(md.contains("1 file did not load and 0 runs stopped with an error"));
    // without --strict the same batch succeeds
    let o = xtask(
        &["experiments", "--scenarios"],
        &[&bad, Path::new("--out"), &tmp],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn a_shard_outside_its_range_is_refused_naming_the_flag() {
    for (shard, says) in [
        ("3/2", "I counts from 1 to N = 2"),
        ("0/2", "I counts from 1 to N = 2"),
        ("1/0", "N must be at least 1"),
        ("half", "is not I/N"),
    ] {
        let o = xtask(&["experiments", "--shard", shard], &[]);
        assert!(!o.status.success(), "{shard} accepted");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            stderr.contains("--shard") && stderr.contains(says),
            "{shard}: {stderr}"
        );
    }
}

#[test]
fn report_refuses_an_incomplete_set_of_shards() {
    let tmp = std::env::temp_dir().join(format!("amble-xtask-partial-{}", std::process::id()));
    let bad = root().join("tests/malformed/scenarios/nan_coordinate.xml");
    // three files, shards 1/3 and 2/3 only (each holds one failing file: quick)
    for (k, out) in ["a", "b"].iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let o = xtask(
            &["experiments", "--shard", &shard, "--scenarios"],
            &[&bad, &bad, &bad, Path::new("--out"), &tmp.join(out)],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = xtask(
        &["report", "--out"],
        &[&tmp.join("m"), &tmp.join("a"), &tmp.join("b")],
    );
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("hold 2 of the list's 3 files (shards 1/3, 2/3)"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}
