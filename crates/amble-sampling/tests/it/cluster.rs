//! Baseline cluster: the peer's candidate counts per density level.

use amble_sampling::{BaselineInputs, SamplingConfig, baseline_terminals};

#[test]
fn candidate_counts_match_the_peer_levels() {
    let inputs = BaselineInputs {
        speed: 8.3,
        s_d0: 8.27,
        d0: 0.137,
        v_limit: 36.0,
        a_max: 11.5,
    };
    for (level, want, n_t) in [(0, 48, 3), (1, 180, 5), (2, 800, 8), (3, 3564, 11)] {
        let cfg = SamplingConfig {
            level,
            ..SamplingConfig::default()
        };
        assert_eq!(cfg.terminal_times().len(), n_t, "level {level}");
        let terms = baseline_terminals(&cfg, &inputs).unwrap();
        assert_eq!(terms.len(), want, "level {level}");
    }
}

#[test]
fn default_config_round_trips_through_serde_and_fills_defaults() {
    let cfg: SamplingConfig = serde_json::from_str(r#"{"level": 3}"#).unwrap();
    assert_eq!(cfg.level, 3);
    approx::assert_relative_eq!(cfg.horizon, 3.0);
    assert!(serde_json::from_str::<SamplingConfig>(r#"{"levle": 3}"#).is_err());
}
