//! Candidate counts at the defaults: about the baseline's 800 at density
//! level 2 (±15 %) on a typical walker and a typical car state.

use amble_regulation::RegulationConfig;
use amble_world::Corridor;

use crate::{car_limits, run_free, start, walker_limits};

const BASELINE: f64 = 800.0;

fn report(name: &str, c: &amble_regulation::RegulatedCluster) {
    println!(
        "{name}: kept {} of {} lattice points ({} outside the ellipse, {} outside the corridor, {} impossible speed); per T: {:?}",
        c.counts.kept,
        c.counts.lattice,
        c.counts.outside_ellipse,
        c.counts.outside_corridor,
        c.counts.impossible_speed,
        c.horizons.iter().map(|h| h.counts.kept).collect::<Vec<_>>()
    );
}

#[test]
fn walker_count_is_near_the_baseline() {
    let corridor = Corridor::constant(-1.2, 1.2).unwrap();
    let c = run_free(
        &RegulationConfig::default(),
        start(1.0, 0.0),
        1.0,
        walker_limits(),
        &corridor,
    );
    report("walker", &c);
    let n = c.len() as f64;
    assert!(
        (n - BASELINE).abs() <= 0.15 * BASELINE,
        "walker: {n} candidates"
    );
}

#[test]
fn car_count_is_near_the_baseline() {
    let corridor = Corridor::constant(-3.5, 3.5).unwrap();
    let c = run_free(
        &RegulationConfig::default(),
        start(3.0, 0.0),
        3.0,
        car_limits(),
        &corridor,
    );
    report("car", &c);
    let n = c.len() as f64;
    assert!(
        (n - BASELINE).abs() <= 0.15 * BASELINE,
        "car: {n} candidates"
    );
}

/// Not a check: prints counts over the parameters that set them
/// (`cargo test -p amble-regulation --test it tune -- --ignored --nocapture`).
#[test]
#[ignore = "tuning table, prints only"]
fn tune() {
    let walker = Corridor::constant(-1.2, 1.2).unwrap();
    let car = Corridor::constant(-3.5, 3.5).unwrap();
    for n in [13usize] {
        for share_s in [0.4, 0.5, 0.6, 0.7, 0.8] {
            for delta0_s in [0.5, 0.75, 1.0, 1.25] {
                let cfg = RegulationConfig {
                    n_s: n,
                    n_d: n,
                    share_s,
                    delta0_s,
                    ..RegulationConfig::default()
                };
                let mut row = format!("n {n} share_s {share_s} d0_s {delta0_s}:");
                for (v, vd) in [(1.0, 1.0), (1.0, 1.2), (0.8, 1.0), (0.5, 0.5), (1.2, 1.2)] {
                    let c = run_free(&cfg, start(v, 0.0), vd, walker_limits(), &walker);
                    row += &format!(" W{v}/{vd} {}", c.len());
                }
                for (v, vd) in [(3.0, 3.0), (2.0, 2.0), (3.0, 5.0), (5.0, 5.0), (10.0, 10.0)] {
                    let c = run_free(&cfg, start(v, 0.0), vd, car_limits(), &car);
                    row += &format!(" C{v}/{vd} {}", c.len());
                }
                println!("{row}");
            }
        }
    }
}
