//! Integration tests of `amble-sampling`: cluster counts, batch evaluation
//! and the batched conversion against `amble-path`.

mod batch;
mod cluster;

use amble_path::ReferencePath;

/// A curved path (max |κr| ≈ 0.07 1/m), long enough for every candidate.
pub fn wavy() -> ReferencePath {
    let pts: Vec<[f64; 2]> = (0..120)
        .map(|i| [i as f64, 3.0 * (i as f64 * 0.15).sin()])
        .collect();
    ReferencePath::from_polyline(&pts).unwrap()
}
