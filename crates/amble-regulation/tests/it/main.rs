//! Integration tests of endpoint regulation: invariants of the lattice
//! (property tests), the closed-form regulation against a direct
//! minimisation, the nominal lateral choice, and candidate counts at the
//! defaults on a walker and a car state.

mod counts;
mod lateral;
mod properties;
mod regulation;

use amble_path::FrenetState;
use amble_regulation::{CycleInput, Limits, RegulatedCluster, RegulationConfig, Regulator};
use amble_world::Corridor;

/// A walker: half-width 0.30 m (`devices/README.md`), margin 0.2 m,
/// `v_max` 1.4 m/s, `a_max` 0.5 m/s².
pub fn walker_limits() -> Limits {
    Limits::new(1.4, 0.5, 0.30, 0.2).unwrap()
}

/// The `CommonRoad` car (`devices/vehicle.toml`): half-width 0.805 m, margin
/// 0.3 m, `v_max` 50.8 m/s, `a_max` 11.5 m/s².
pub fn car_limits() -> Limits {
    Limits::new(50.8, 11.5, 0.805, 0.3).unwrap()
}

/// Straight-ahead start at `s = 0`, speed `v`, offset `d`.
pub fn start(v: f64, d: f64) -> FrenetState {
    FrenetState {
        s_d: v,
        d,
        ..FrenetState::default()
    }
}

/// One cycle with no obstacle and no previous plan.
pub fn run_free(
    cfg: &RegulationConfig,
    start: FrenetState,
    v_des: f64,
    limits: Limits,
    corridor: &Corridor,
) -> RegulatedCluster {
    let mut reg = Regulator::new(cfg.clone()).unwrap();
    let input = CycleInput {
        start,
        previous: None,
        v_des,
        limits,
        corridor,
        stop: None,
    };
    reg.regulate(&input, &|_: f64, _: f64, _: f64| true).clone()
}
