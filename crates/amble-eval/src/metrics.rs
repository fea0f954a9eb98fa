//! The figures of METRICS.md computed from a run's records. The key names of
//! [`Metrics`] are a contract read by outside scripts: never rename or drop
//! one; add new ones beside them.

use serde::Serialize;

/// `median`, `iqr`, `p95`, `max_abs` of |x| (METRICS.md `jerk_long`,
/// `jerk_lat`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct AbsStats {
    /// Median of |x|.
    pub median: f64,
    /// p75 − p25 of |x|.
    pub iqr: f64,
    /// 95th percentile of |x|.
    pub p95: f64,
    /// max |x|.
    pub max_abs: f64,
}

impl AbsStats {
    /// Statistics of the absolute values (0 for an empty input).
    #[must_use]
    pub fn of(values: &[f64]) -> Self {
        let mut a: Vec<f64> = values
            .iter()
            .map(|v| v.abs())
            .filter(|v| v.is_finite())
            .collect();
        if a.is_empty() {
            return Self::default();
        }
        a.sort_by(f64::total_cmp);
        Self {
            median: quantile_sorted(&a, 0.5),
            iqr: quantile_sorted(&a, 0.75) - quantile_sorted(&a, 0.25),
            p95: quantile_sorted(&a, 0.95),
            max_abs: a[a.len() - 1],
        }
    }
}

/// Linear-interpolation quantile (numpy's default) of sorted data.
#[must_use]
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let w = pos - lo as f64;
    sorted[lo] * (1.0 - w) + sorted[hi] * w
}

/// Median of unsorted data.
#[must_use]
pub fn median(values: &[f64]) -> f64 {
    let mut a: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    a.sort_by(f64::total_cmp);
    quantile_sorted(&a, 0.5)
}

/// METRICS.md `boundary_jump`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct BoundaryJump {
    /// Mean |a_new(t0) − a_old(t0)| over replanning steps, m/s².
    pub accel_jump_mean: f64,
    /// Mean |j_new(t0) − j_old(t0)|, m/s³.
    pub jerk_jump_mean: f64,
    /// Max |j_new(t0) − j_old(t0)|, m/s³.
    pub jerk_jump_max: f64,
}

/// METRICS.md `plan_consistency`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct PlanConsistency {
    /// Mean over cycles of the mean distance between new and previous plan
    /// at the same times, m.
    pub position_gap_mean: f64,
    /// Mean |d_new − d_prev| at the previous plan's terminal time, m.
    pub terminal_d_jump_mean: f64,
    /// Cycles whose plan passes an obstacle on the other side than the
    /// previous plan (or flips the sign of the terminal offset by > 0.3 m).
    pub side_flips: u64,
}

/// METRICS.md `endpoint_nn`: nearest-neighbour distance of candidate
/// endpoints, pooled over cycles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct EndpointNn {
    /// Mean, m.
    pub mean: f64,
    /// Standard deviation (population), m.
    pub std: f64,
    /// Minimum, m.
    pub min: f64,
    /// Maximum, m.
    pub max: f64,
    /// std / mean.
    pub cv: f64,
}

impl EndpointNn {
    /// Statistics of pooled distances.
    #[must_use]
    pub fn of(d: &[f64]) -> Self {
        if d.is_empty() {
            return Self::default();
        }
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
        let std = var.sqrt();
        Self {
            mean,
            std,
            min: d.iter().copied().fold(f64::INFINITY, f64::min),
            max: d.iter().copied().fold(0.0, f64::max),
            cv: if mean > 0.0 { std / mean } else { 0.0 },
        }
    }
}

/// For each point, the distance to its nearest other point (exact). Points
/// are `(s, d)`, m. The nearest is the point of least squared distance
/// (the lowest index among equals), its distance then taken by `hypot`:
/// the same figures as `hypot` on every pair, at a fraction of the cost.
/// The points are swept in order of `s`, each looking outward until the
/// gap in `s` alone exceeds its nearest so far (a cycle's few thousand
/// endpoints: was every pair, 12 % of a closed loop's whole run); with
/// fewer than [`SWEEP_MIN`] points, or coordinates whose squares could
/// overflow, every pair is compared instead. Both give the same bits (a
/// test compares them).
#[must_use]
pub fn nearest_neighbour_distances(points: &[[f64; 2]]) -> Vec<f64> {
    let n = points.len();
    let sweepable = points
        .iter()
        .all(|p| p[0].abs() < SWEEP_LIMIT && p[1].abs() < SWEEP_LIMIT);
    if n < SWEEP_MIN || !sweepable {
        return nearest_by_all_pairs(points);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&a, &b| points[a][0].total_cmp(&points[b][0]).then(a.cmp(&b)));
    let mut out = vec![0.0; n];
    for (r, &i) in order.iter().enumerate() {
        let [xi, yi] = points[i];
        let mut best = (f64::INFINITY, usize::MAX);
        // false once the gap in s alone is past the nearest so far: every
        // point farther along the order has at least that gap (rounding
        // is monotone), and its squared distance at least its square
        let mut look = |j: usize| {
            let dx = xi - points[j][0];
            let dx2 = dx * dx;
            if dx2 > best.0 {
                return false;
            }
            let dy = yi - points[j][1];
            let d2 = dx2 + dy * dy;
            if (d2, j) < best {
                best = (d2, j);
            }
            true
        };
        for &j in &order[r + 1..] {
            if !look(j) {
                break;
            }
        }
        for &j in order[..r].iter().rev() {
            if !look(j) {
                break;
            }
        }
        let q = points[best.1];
        out[i] = (xi - q[0]).hypot(yi - q[1]);
    }
    out
}

/// Fewest points [`nearest_neighbour_distances`] sweeps (below, every pair
/// costs less than the sort).
pub const SWEEP_MIN: usize = 32;

/// Largest coordinate magnitude the sweep takes (m): below it no square
/// or sum of two squares overflows.
const SWEEP_LIMIT: f64 = 1e150;

/// [`nearest_neighbour_distances`] by every pair: all pairs by squared
/// distance, then one `hypot` per point for its nearest.
fn nearest_by_all_pairs(points: &[[f64; 2]]) -> Vec<f64> {
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    let mut best = vec![(f64::INFINITY, 0usize); n];
    for i in 0..n {
        let [xi, yi] = points[i];
        for j in i + 1..n {
            let (dx, dy) = (xi - points[j][0], yi - points[j][1]);
            let d2 = dx * dx + dy * dy;
            if d2 < best[i].0 {
                best[i] = (d2, j);
            }
            if d2 < best[j].0 {
                best[j] = (d2, i);
            }
        }
    }
    let dist = |p: &[f64; 2], q: &[f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    best.iter()
        .enumerate()
        .map(|(i, &(d2, j))| {
            if d2.is_finite() {
                dist(&points[i], &points[j])
            } else {
                // squares overflowed or a coordinate is not finite: every
                // pair by hypot, as before (never on a planner's endpoints)
                (0..n)
                    .filter(|&k| k != i)
                    .map(|k| dist(&points[i], &points[k]))
                    .fold(f64::INFINITY, |a, b| if b < a { b } else { a })
            }
        })
        .collect()
}

/// Per-reason infeasibility rates (METRICS.md `feasibility.infeasible_rate`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct InfeasibleRate {
    /// Speed outside `[0, v_max]`.
    pub velocity: f64,
    /// Tangential acceleration beyond its limit.
    pub acceleration: f64,
    /// Jerk beyond its limit.
    pub jerk: f64,
    /// Curvature beyond κ_max.
    pub curvature: f64,
    /// Yaw rate beyond its limit.
    pub yaw_rate: f64,
    /// Curvature rate beyond κ̇_max.
    pub curvature_rate: f64,
    /// Lateral acceleration beyond its limit.
    pub lateral_acceleration: f64,
    /// Collision with an obstacle or the corridor bounds.
    pub collision: f64,
}

impl InfeasibleRate {
    /// From counts in the order of `amble::feasibility::Reason::ALL`.
    #[must_use]
    pub fn from_counts(counts: &[u64; 8], total: u64) -> Self {
        let r = |i: usize| {
            if total > 0 {
                counts[i] as f64 / total as f64
            } else {
                0.0
            }
        };
        Self {
            velocity: r(0),
            acceleration: r(1),
            jerk: r(2),
            curvature: r(3),
            yaw_rate: r(4),
            curvature_rate: r(5),
            lateral_acceleration: r(6),
            collision: r(7),
        }
    }
}

/// METRICS.md `feasibility`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Feasibility {
    /// Candidates over all cycles.
    pub candidates: u64,
    /// Feasible share of all candidates.
    pub feasible_ratio: f64,
    /// Share of all candidates failing each check.
    pub infeasible_rate: InfeasibleRate,
}

/// METRICS.md `outcome`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Outcome {
    /// The goal region was reached.
    pub goal_reached: bool,
    /// The device footprint touched an obstacle.
    pub collision: bool,
    /// Executed steps.
    pub steps: u64,
    /// Executed time, s.
    pub time_s: f64,
    /// Cycles with no feasible candidate.
    pub emergency_cycles: u64,
    /// Smallest footprint–obstacle distance along the executed path, m
    /// (a large sentinel, 1e9, where there are no obstacles).
    pub min_clearance: f64,
    /// Mean executed speed, m/s.
    pub mean_speed: f64,
    /// The goal's kind: `"region"`, or `"survival"` for a goal with only a
    /// time window (then `goal_reached` means the window's end was reached
    /// on the road, inside the corridor, with no collision). An added key.
    #[serde(default)]
    pub goal_kind: amble::world::GoalKind,
    /// The device's speed was below 0.05 m/s
    /// ([`AT_REST_SPEED`](crate::AT_REST_SPEED)) at the moment of
    /// contact: something ran into a device standing (nearly) still.
    /// `false` without a collision. A collision at rest is still a
    /// collision (`collision` is `true`). An added key.
    #[serde(default)]
    pub collision_at_rest: bool,
    /// Id of the obstacle touched at the first contact (the scenario file's
    /// obstacle id); `null` without a collision. An added key.
    #[serde(default)]
    pub collision_obstacle: Option<i64>,
}

/// An obstacle of the scenario file left out of the world
/// (`metrics.json` `excluded_obstacles`): the record `inspect --json`
/// writes too.
pub type ExcludedObstacle = amble::scenario::ExcludedSummary;

/// METRICS.md `timing`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Timing {
    /// Threads the planner used.
    pub threads: u32,
    /// Median wall time per planning cycle, ms.
    pub cycle_ms_median: f64,
    /// 95th percentile, ms.
    pub cycle_ms_p95: f64,
    /// Median candidates per cycle.
    pub candidates_median: f64,
    /// Median over cycles of candidates / cycle wall time, 1/s.
    pub candidates_per_s: f64,
}

/// The whole `metrics.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Metrics {
    /// Scenario name.
    pub scenario: String,
    /// Planner method.
    pub method: String,
    /// Device name.
    pub device: String,
    /// Hash of the planner configuration (hex).
    pub config_hash: String,
    /// Outcome.
    pub outcome: Outcome,
    /// Executed longitudinal jerk s⃛.
    pub jerk_long: AbsStats,
    /// Executed lateral jerk d⃛.
    pub jerk_lat: AbsStats,
    /// max |a| (Cartesian, tangential and normal combined), m/s².
    pub accel_peak: f64,
    /// max |a_tangential|, m/s².
    pub accel_long_peak: f64,
    /// max |v²κ|, m/s².
    pub accel_lat_peak: f64,
    /// RMS of the second difference of the executed speed, m/s.
    pub velocity_roughness: f64,
    /// Boundary jumps at replanning.
    pub boundary_jump: BoundaryJump,
    /// Plan-to-plan consistency.
    pub plan_consistency: PlanConsistency,
    /// Endpoint nearest-neighbour distances of the sampled endpoints (each
    /// candidate's `(s, d)` at its own terminal time, pooled over cycles).
    pub endpoint_nn: EndpointNn,
    /// The same for the refined endpoints (momentum-refined methods only;
    /// an added key, absent for the baseline).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub endpoint_nn_refined: Option<EndpointNn>,
    /// Feasibility.
    pub feasibility: Feasibility,
    /// Timing.
    pub timing: Timing,
    /// Obstacles of the scenario file left out of the world (the ego
    /// recorded among the obstacles); always written, `[]` when none. An
    /// added key.
    #[serde(default)]
    pub excluded_obstacles: Vec<ExcludedObstacle>,
}

/// RMS of the second difference of a sequence.
#[must_use]
pub fn second_difference_rms(v: &[f64]) -> f64 {
    if v.len() < 3 {
        return 0.0;
    }
    let n = v.len() - 2;
    (v.windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn abs_stats_match_numpy() {
        // numpy: np.percentile(abs(x), [25, 50, 75, 95]) of 1..=10 with signs
        let x: Vec<f64> = (1..=10)
            .map(|i| if i % 2 == 0 { i as f64 } else { -(i as f64) })
            .collect();
        let s = AbsStats::of(&x);
        assert_relative_eq!(s.median, 5.5);
        assert_relative_eq!(s.iqr, 7.75 - 3.25);
        assert_relative_eq!(s.p95, 9.55, epsilon = 1e-12);
        assert_relative_eq!(s.max_abs, 10.0);
    }

    #[test]
    fn nearest_neighbours_are_exact() {
        let p = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [3.0, 4.0]];
        assert_eq!(nearest_neighbour_distances(&p), vec![1.0, 1.0, 2.0, 4.0]);
        let e = EndpointNn::of(&[1.0, 1.0, 2.0, 4.0]);
        assert_relative_eq!(e.mean, 2.0);
        assert_relative_eq!(e.std, (1.5f64).sqrt());
        assert_relative_eq!(e.cv, (1.5f64).sqrt() / 2.0);
    }

    proptest::proptest! {
        /// The squared-distance search gives bit for bit what `hypot` on
        /// every pair gives, grid-like ties and huge coordinates included.
        #[test]
        fn nearest_neighbours_equal_pairwise_hypot(
            pts in proptest::collection::vec(
                (proptest::prop_oneof![-5i32..5, -1000i32..1000], -5i32..5, proptest::bool::ANY),
                0..40,
            )
        ) {
            let points: Vec<[f64; 2]> = pts
                .iter()
                .map(|&(a, b, huge)| {
                    let scale = if huge { 1e200 } else { 0.25 };
                    [f64::from(a) * scale, f64::from(b) * 0.5]
                })
                .collect();
            let n = points.len();
            let reference: Vec<f64> = (0..n)
                .map(|i| {
                    (0..n)
                        .filter(|&k| k != i)
                        .map(|k| (points[i][0] - points[k][0]).hypot(points[i][1] - points[k][1]))
                        .fold(f64::INFINITY, f64::min)
                })
                .collect();
            let got = nearest_neighbour_distances(&points);
            if n < 2 {
                proptest::prop_assert!(got.is_empty());
            } else {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                proptest::prop_assert_eq!(bits(&got), bits(&reference));
            }
        }
    }

    proptest::proptest! {
        /// The sweep gives the bits of every pair's search on lattices
        /// (the regulated endpoints' shape: columns of equal `s`, rows of
        /// equal `d`, many equal distances), jittered or not, with repeated
        /// points, signed zeros and sizes past [`SWEEP_MIN`].
        #[test]
        fn the_sweep_equals_every_pair(
            cells in proptest::collection::vec((-6i32..6, -6i32..6, 0u8..4), 0..300),
            ds in 0.05f64..2.0,
            dd in 0.05f64..2.0,
            jitter in 0.0f64..1e-3,
        ) {
            let points: Vec<[f64; 2]> = cells
                .iter()
                .enumerate()
                .map(|(k, &(a, b, kind))| {
                    let wobble = jitter * ((k * 7919 % 13) as f64 - 6.0);
                    match kind {
                        0 => [f64::from(a) * ds, f64::from(b) * dd],
                        1 => [f64::from(a) * ds + wobble, f64::from(b) * dd - wobble],
                        2 => [-0.0 * f64::from(a), f64::from(b) * dd],
                        _ => [f64::from(a) * ds * 1e-3, 0.0],
                    }
                })
                .collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            proptest::prop_assert_eq!(
                bits(&nearest_neighbour_distances(&points)),
                bits(&nearest_by_all_pairs(&points))
            );
        }
    }

    #[test]
    fn roughness_of_linear_is_zero() {
        assert_relative_eq!(second_difference_rms(&[1.0, 2.0, 3.0, 4.0]), 0.0);
        assert_relative_eq!(second_difference_rms(&[0.0, 1.0, 0.0]), 2.0);
    }

    #[test]
    fn infeasible_rate_from_counts_follows_reason_order() {
        let counts = [1, 2, 3, 4, 5, 6, 7, 8];
        let r = InfeasibleRate::from_counts(&counts, 16);
        let json = serde_json::to_value(r).unwrap();
        // each rate lands under the METRICS.md key of its reason
        for (i, reason) in amble::feasibility::Reason::ALL.iter().enumerate() {
            let rate = json[reason.name()].as_f64().unwrap();
            assert_relative_eq!(rate, counts[i] as f64 / 16.0);
        }
        assert_eq!(json.as_object().unwrap().len(), 8);
        assert_relative_eq!(r.velocity, 1.0 / 16.0);
        assert_relative_eq!(r.collision, 0.5);
        // no candidates: every rate 0, not NaN
        assert_eq!(
            InfeasibleRate::from_counts(&counts, 0),
            InfeasibleRate::default()
        );
    }
}
