//! The nominal lateral choice `d_nom`: the lateral grid value nearest the
//! corridor centre whose nominal path is free, so that the reference does
//! not aim at an obstacle on the centre line; and buffer reuse.

use amble_regulation::{CycleInput, RegulationConfig, Regulator};
use amble_world::Corridor;

use crate::{start, walker_limits};

#[test]
fn d_nom_avoids_an_obstacle_on_the_centre_line() {
    let corridor = Corridor::constant(-1.2, 1.2).unwrap();
    // an obstacle of half-width 0.1 m on the centre line: a nominal path at
    // d is blocked while |d| < 0.1 + device half-width 0.3 + margin 0.2
    let calls = std::cell::Cell::new(0usize);
    let free = |d: f64, s_from: f64, s_to: f64| {
        calls.set(calls.get() + 1);
        assert!(s_to > s_from);
        d.abs() >= 0.6
    };
    let mut reg = Regulator::new(RegulationConfig::default()).unwrap();
    // drifting slightly right: the tie between ±0.6 goes to the right
    let input = CycleInput {
        start: start(1.0, -0.05),
        previous: None,
        v_des: 1.0,
        limits: walker_limits(),
        corridor: &corridor,
        stop: None,
    };
    let c = reg.regulate(&input, &free);
    for h in &c.horizons {
        assert!(h.nominal_free);
        assert!(
            h.nominal.d <= -0.6 && h.nominal.d > -0.6 - h.gap_d,
            "d_nom = {}",
            h.nominal.d
        );
        // ρ = 1 (first cycle): the reference is the nominal offset
        approx::assert_abs_diff_eq!(h.reference.d, h.nominal.d, epsilon = 1e-12);
        // the reference point itself is a candidate
        let centre = c.specs[h.candidates.clone()]
            .iter()
            .find(|s| s.index[1] == 6 && s.index[2] == 6)
            .expect("reference candidate");
        approx::assert_abs_diff_eq!(centre.d_end, h.nominal.d, epsilon = 1e-12);
    }
    // constant corridor: one query set for all horizons (cached)
    let per_cycle = calls.get();
    assert!(per_cycle <= 1 + 2 * 6, "{per_cycle} predicate calls");
    // drifting left instead: the left side
    let input = CycleInput {
        start: start(1.0, 0.05),
        ..input
    };
    let c = reg.regulate(&input, &free);
    assert!(c.horizons.iter().all(|h| h.nominal.d >= 0.6));
    // nothing blocked: the centre
    let c = reg.regulate(&input, &|_: f64, _: f64, _: f64| true);
    assert!(c.horizons.iter().all(|h| h.nominal.d.abs() < 1e-12));
    // everything blocked: falls back to the centre and says so
    let c = reg.regulate(&input, &|_: f64, _: f64, _: f64| false);
    assert!(
        c.horizons
            .iter()
            .all(|h| !h.nominal_free && h.nominal.d.abs() < 1e-12)
    );
}

#[test]
fn buffers_are_reused_after_warm_up() {
    let corridor = Corridor::constant(-1.2, 1.2).unwrap();
    let mut reg = Regulator::new(RegulationConfig::default()).unwrap();
    let free = |_: f64, _: f64, _: f64| true;
    let mut input = CycleInput {
        start: start(1.0, 0.0),
        previous: None,
        v_des: 1.0,
        limits: walker_limits(),
        corridor: &corridor,
        stop: None,
    };
    let _ = reg.regulate(&input, &free);
    let c = reg.cluster();
    let ptrs = (
        c.specs.as_ptr(),
        c.eta.as_ptr(),
        c.r_ep.as_ptr(),
        c.horizons.as_ptr(),
    );
    let n = c.len();
    for k in 1..20 {
        input.start.s = 0.1 * f64::from(k);
        let c = reg.regulate(&input, &free);
        assert_eq!(c.len(), n);
        let now = (
            c.specs.as_ptr(),
            c.eta.as_ptr(),
            c.r_ep.as_ptr(),
            c.horizons.as_ptr(),
        );
        assert_eq!(now, ptrs, "a buffer was reallocated");
    }
}
