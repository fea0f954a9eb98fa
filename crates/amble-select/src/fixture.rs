//! Test fixtures shared by the selection's unit tests: a straight walkway
//! and candidates sampled on it from `s = 0` at 1 m/s.

use amble_path::ReferencePath;
use amble_sampling::{CandidateBatch, CandidateSpec, FrenetStart, LateralMode, SamplingConfig};
use amble_world::{Corridor, Obstacle, SurfaceProfile, World};

/// A straight 40 m walkway along x, `|d| ≤ half_width`, with `obstacles`.
pub(crate) fn walkway(half_width: f64, obstacles: Vec<Obstacle>) -> World {
    World {
        name: "walkway".into(),
        reference: ReferencePath::from_polyline(&[[0.0, 0.0], [40.0, 0.0]]).unwrap(),
        corridor: Corridor::constant(-half_width, half_width).unwrap(),
        obstacles,
        surface: SurfaceProfile::default(),
        speed_limit: None,
        dt: 0.1,
    }
}

/// `specs` sampled from `s = 0`, `ṡ = 1` m/s on the default grid, `d(s)`
/// lateral form; not converted.
pub(crate) fn sampled(specs: &[CandidateSpec]) -> CandidateBatch {
    let sampling = SamplingConfig::default();
    let start = FrenetStart {
        s: 0.0,
        s_d: 1.0,
        ..FrenetStart::default()
    };
    let mut batch = CandidateBatch::default();
    amble_sampling::fill(
        &mut batch,
        sampling.grid(),
        &start,
        specs,
        LateralMode::LowSpeed,
    )
    .unwrap();
    batch
}
