//! Candidate costs: the peer's weighted sum (baseline), the shared
//! prediction term, and what each method adds to them.

use amble_sampling::CandidateBatch;
use amble_world::{StopProfile, World};

use crate::task::GoalWindow;

/// The peer's cost weights (Frenetix default configuration).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostWeights {
    /// Squared longitudinal jerk integral `∫ s⃛² dt`.
    pub jerk_long: f64,
    /// Squared lateral jerk integral `∫ d⃛² dt`.
    pub jerk_lat: f64,
    /// `‖v_tail − v_des‖₂ + (v_N − v_des)²`, `v_tail` the last ⌊(N+1)/2⌋
    /// samples (Eigen's `tail(n/2)` in the peer).
    pub velocity_offset: f64,
    /// `(Σ|d_k| + 5|d_N|)/(N + 1 + 4)`, d measured from the reference path.
    pub distance_to_reference: f64,
    /// Collision-probability proxy against predicted obstacles.
    pub prediction: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        Self {
            jerk_long: 0.2,
            jerk_lat: 0.2,
            velocity_offset: 1.0,
            distance_to_reference: 5.0,
            prediction: 0.2,
        }
    }
}

/// The prediction (collision-probability) cost, shared by all methods.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PredictionConfig {
    /// Position uncertainty of a prediction at t0, m.
    pub sigma0: f64,
    /// Its growth rate, m/s.
    pub sigma_rate: f64,
    /// Obstacles farther than this from the device are ignored, m.
    pub radius: f64,
}

impl Default for PredictionConfig {
    fn default() -> Self {
        Self {
            sigma0: 0.2,
            sigma_rate: 0.3,
            radius: 15.0,
        }
    }
}

/// The cost terms of the selected candidate (weighted values).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct CostTerms {
    /// Longitudinal jerk term.
    pub jerk_long: f64,
    /// Lateral jerk term.
    pub jerk_lat: f64,
    /// Velocity offset term.
    pub velocity_offset: f64,
    /// Distance-to-reference term.
    pub distance_to_reference: f64,
    /// Prediction (collision-probability proxy) term.
    pub prediction: f64,
    /// Momentum objective J (proposed method).
    pub momentum: f64,
    /// λ_ep R_ep.
    pub endpoint_regulation: f64,
    /// Passing the destination by ([`goal_miss`]).
    pub goal_miss: f64,
    /// Sum.
    pub total: f64,
}

/// The cost of a plan that passes a region goal by: `GOAL_MISS_COST·(1 +
/// miss)`, `miss` in metres outside the goal's lateral window
/// ([`goal_miss`]) or away from the goal through its time window
/// ([`deadline_miss`]). Far above any other term of either method (their
/// totals are of order 1–10 on the bundled scenarios), so that a plan
/// into the destination is preferred whenever one passes the checks, and
/// among plans that all miss, the one that misses least.
pub const GOAL_MISS_COST: f64 = 100.0;

/// How far candidate `c` passes the goal `window` by, m: where its `s`
/// first reaches `window.s` (interpolated between samples), the distance
/// of its `d` outside `[d_lo + m, d_hi − m]`, `m = min(0.1, width/4)` a
/// small inset so that a plan does not aim at the goal's edge; a
/// candidate that ends short of `window.s` is judged by its last `d`. Only
/// once the cycle's start (the candidate's first sample, the same for every
/// candidate) is within `approach` of `window.s`, and short of it: 0
/// otherwise, for every candidate alike, so that no candidate escapes the
/// cost by slowing down short of the goal off to its side (a cost that
/// depended on how far each candidate gets would reward dawdling).
#[must_use]
pub fn goal_miss(batch: &CandidateBatch, c: usize, window: &GoalWindow, approach: f64) -> f64 {
    let row = batch.row(c);
    let (s, d) = (&batch.s[row.clone()], &batch.d[row]);
    let (Some(&s0), Some(&d1)) = (s.first(), d.last()) else {
        return 0.0;
    };
    if s0 >= window.s || window.s - s0 > approach {
        return 0.0;
    }
    let d_cross = match s.iter().position(|&v| v >= window.s) {
        Some(k) => {
            let w = (s[k] - s[k - 1]).max(1e-12);
            let f = ((window.s - s[k - 1]) / w).clamp(0.0, 1.0);
            d[k - 1] + f * (d[k] - d[k - 1])
        }
        None => d1,
    };
    let inset = (0.25 * (window.d_hi - window.d_lo)).clamp(0.0, 0.1);
    let miss = (window.d_lo + inset - d_cross).max(d_cross - window.d_hi + inset);
    if miss.is_nan() { 0.0 } else { miss.max(0.0) }
}

/// How far candidate `c` stays from the goal through its time window, m,
/// when the window closes within the candidate's samples: over the samples
/// `k` with `t0 + k·dt` in the window, the least of `(entry − s_k)⁺ + (s_k
/// − exit)⁺ + δ(d_k)`, `δ` the distance of `d_k` outside the lateral
/// window `[d_lo + m, d_hi − m]` of [`goal_miss`] (the window across the
/// goal's centre, taken for its whole stretch `[entry, exit]`). 0 for a
/// candidate inside the goal at one of those samples; `None` when the
/// window is not given, has closed by `t0`, or closes after the last
/// sample (then every candidate alike is judged by [`goal_miss`] alone).
/// CommonRoad's goal is a state inside the region during the window: a
/// plan that is still on its way when the window closes misses it however
/// it crosses `s`.
#[must_use]
pub fn deadline_miss(
    batch: &CandidateBatch,
    c: usize,
    window: &GoalWindow,
    t0: f64,
) -> Option<f64> {
    let time = window.time?;
    let last = batch.samples.checked_sub(1)?;
    let dt = batch.dt;
    if dt.is_nan() || dt <= 0.0 || time.end < t0 || time.end > t0 + last as f64 * dt + 1e-9 {
        return None;
    }
    let k_a = ((time.start - t0) / dt - 1e-9).ceil().max(0.0) as usize;
    let k_b = (((time.end - t0) / dt + 1e-9).floor() as usize).min(last);
    if k_a > k_b {
        return None;
    }
    let row = batch.row(c);
    let (s, d) = (&batch.s[row.clone()], &batch.d[row]);
    let inset = (0.25 * (window.d_hi - window.d_lo)).clamp(0.0, 0.1);
    let miss = (k_a..=k_b)
        .map(|k| {
            let along = (window.entry - s[k]).max(0.0) + (s[k] - window.exit).max(0.0);
            let across = (window.d_lo + inset - d[k])
                .max(d[k] - window.d_hi + inset)
                .max(0.0);
            along + across
        })
        .fold(f64::INFINITY, f64::min);
    Some(if miss.is_finite() { miss } else { 0.0 })
}

/// The peer's cost terms of candidate `c` (Frenetix `CostFunctions`):
/// $$ J_B = w_{jl}\!\int_0^T \dddot s^2 dt + w_{jd}\!\int_0^T \dddot d^2 dt +
///   w_v\big(\lVert v_{tail} - v_{des}\rVert_2 + (v_N - v_{des})^2\big) +
///   w_d\,\frac{\sum_k |d_k| + 5|d_N|}{N + 5} + w_p\,P_c. $$
/// The jerk integrals run over the un-padded part `[0, T]` (the padding has
/// zero jerk), as the rectangle rule on the grid. With a `stop` to make
/// (a destination, the route's end) `v_des` at each sample is capped by the
/// stop's profile at the sample's `s`, `min(v_des, v_cap(s_k))`
/// ([`StopProfile::speed_cap`]); without one it is the peer's constant.
#[must_use]
pub fn baseline_terms(
    batch: &CandidateBatch,
    c: usize,
    v_des: f64,
    stop: Option<&StopProfile>,
    w: &CostWeights,
    prediction: f64,
) -> CostTerms {
    let r = batch.row(c);
    let dt = batch.dt;
    let valid = batch.meta[c].valid_samples.min(batch.samples);
    let jl: f64 = batch.s_ddd[r.start..r.start + valid]
        .iter()
        .map(|j| j * j)
        .sum::<f64>()
        * dt;
    let jd: f64 = batch.d_ddd[r.start..r.start + valid]
        .iter()
        .map(|j| j * j)
        .sum::<f64>()
        * dt;
    let v = &batch.v[r.clone()];
    let n = v.len();
    // the target at each sample: v_des, capped by the stop's profile at the
    // sample's own s where the task asks for a stop
    let s = &batch.s[r.clone()];
    let target = |k: usize| stop.map_or(v_des, |p| v_des.min(p.speed_cap(s[k])));
    let tail: f64 = (n - n / 2..n)
        .map(|k| (v[k] - target(k)) * (v[k] - target(k)))
        .sum::<f64>()
        .sqrt();
    let vo = tail + (v[n - 1] - target(n - 1)).powi(2);
    let d = &batch.d[r];
    let dist = (d.iter().map(|x| x.abs()).sum::<f64>() + 5.0 * d[n - 1].abs()) / (n + 4) as f64;
    let mut t = CostTerms {
        jerk_long: w.jerk_long * jl,
        jerk_lat: w.jerk_lat * jd,
        velocity_offset: w.velocity_offset * vo,
        distance_to_reference: w.distance_to_reference * dist,
        prediction: w.prediction * prediction,
        ..CostTerms::default()
    };
    t.total = t.jerk_long + t.jerk_lat + t.velocity_offset + t.distance_to_reference + t.prediction;
    t
}

/// Obstacle discs per grid step, rebuilt every cycle into reused buffers:
/// the input of the prediction cost.
#[derive(Debug, Default, Clone)]
pub struct PredictionField {
    /// Per step k: start index into `discs`.
    offsets: Vec<usize>,
    /// `[x, y, radius, sigma]`.
    discs: Vec<[f64; 4]>,
    /// The agents the last build visited (its broad phase).
    near: Vec<usize>,
}

/// Gap, in prediction standard deviations, beyond which an agent's disc is
/// left out of the prediction cost at a step ([`PredictionField::build_near`]):
/// its Gaussian term there is below `exp(−9²/2)` ≈ 2.6·10⁻¹⁸.
pub const PREDICTION_CUTOFF: f64 = 9.0;

impl PredictionField {
    /// Collects the obstacles within `cfg.radius` of `origin` at each of
    /// `samples` grid times `t0 + k·dt`, behind the agents' broad phase:
    /// only the obstacles whose motion over the horizon comes within
    /// `cfg.radius` of the origin are visited ([`amble_feasibility::agents_within`]: the
    /// same discs), and with `swept` = (the candidates' swept region, the
    /// device's bounding radius) a disc is also left out at a step where
    /// its gap to the box of every candidate sample at that step exceeds
    /// [`PREDICTION_CUTOFF`]`·σ_k`: each of its terms in [`cost`](Self::cost)
    /// would be below `exp(−PREDICTION_CUTOFF²/2)` ≈ 2.6·10⁻¹⁸.
    #[expect(
        clippy::too_many_arguments,
        reason = "one cycle's inputs, passed through"
    )]
    pub fn build_near(
        &mut self,
        world: &World,
        t0: f64,
        dt: f64,
        samples: usize,
        origin: [f64; 2],
        cfg: &PredictionConfig,
        swept: Option<(&amble_feasibility::SweptRegion, f64)>,
    ) {
        self.offsets.clear();
        self.offsets.reserve(samples);
        self.discs.clear();
        self.discs.reserve(samples * world.obstacles.len());
        let t1 = t0 + samples.saturating_sub(1) as f64 * dt;
        amble_feasibility::agents_within(world, t0, t1, origin, cfg.radius, &mut self.near);
        for k in 0..samples {
            self.offsets.push(self.discs.len());
            let t = t0 + k as f64 * dt;
            let sigma = cfg.sigma0 + cfg.sigma_rate * k as f64 * dt;
            for o in self.near.iter().map(|&i| &world.obstacles[i]) {
                if o.is_static() {
                    continue;
                }
                let Some(st) = o.state_at(t) else { continue };
                let r = o.bounding_radius();
                if (st.pose.x - origin[0]).hypot(st.pose.y - origin[1]) - r > cfg.radius {
                    continue;
                }
                if let Some((region, device_radius)) = swept {
                    let gap = region.gap_at(k, [st.pose.x, st.pose.y]) - r - device_radius;
                    if gap > PREDICTION_CUTOFF * sigma {
                        continue;
                    }
                }
                self.discs.push([st.pose.x, st.pose.y, r, sigma]);
            }
        }
        self.offsets.push(self.discs.len());
    }

    /// Number of discs collected by the last build, over all steps.
    #[cfg(test)]
    #[must_use]
    pub fn discs(&self) -> usize {
        self.discs.len()
    }

    /// Collision-probability proxy of candidate `c`: a Gaussian of the gap
    /// between the device's bounding disc and each predicted obstacle disc,
    /// summed over steps and multiplied by dt:
    /// $$ P_c = \sum_k \sum_j \exp\!\Big(-\frac{\max(0, |p_k - o_{j,k}| - r_j - r_{dev})^2}{2\sigma_k^2}\Big)\,dt. $$
    /// (The peer integrates its predictions' Gaussian over the vehicle's
    /// shape; with ground-truth prediction both are ≈ 0 unless close.)
    #[must_use]
    pub fn cost(&self, batch: &CandidateBatch, c: usize, device_radius: f64) -> f64 {
        if self.discs.is_empty() {
            return 0.0;
        }
        let r = batch.row(c);
        let mut sum = 0.0;
        for k in 0..batch.samples.min(self.offsets.len().saturating_sub(1)) {
            let (x, y) = (batch.x[r.start + k], batch.y[r.start + k]);
            for disc in &self.discs[self.offsets[k]..self.offsets[k + 1]] {
                let gap = ((x - disc[0]).hypot(y - disc[1]) - disc[2] - device_radius).max(0.0);
                sum += (-0.5 * gap * gap / (disc[3] * disc[3])).exp();
            }
        }
        sum * batch.dt
    }
}

/// What a method adds to the peer's terms when it ranks its candidates.
#[derive(Debug, Clone, Copy)]
pub enum Ranking<'a> {
    /// The peer's terms alone: the baseline, and a refining method whose
    /// refinement did not run this cycle.
    Peer,
    /// The refined objective `J/m` per candidate in place of the peer's
    /// terms, plus the prediction term: `J_c/m + w_p P_c` (the proposed
    /// method and momentum_only; the peer's terms are still reported).
    Refined(&'a [f64]),
    /// The peer's terms plus `λ_ep R_ep` per candidate (regulation_only,
    /// and the proposed method's fallback to its unrefined set).
    Regulated {
        /// `λ_ep`.
        lambda_ep: f64,
        /// `R_ep` per candidate.
        r_ep: &'a [f64],
    },
}

/// What a candidate's cost depends on besides the candidate itself: one
/// cycle's desired speed, stop, weights and the method's [`Ranking`].
#[derive(Debug, Clone, Copy)]
pub struct CostContext<'a> {
    /// Desired speed `v_des`, m/s.
    pub desired_speed: f64,
    /// The task's stop, capping `v_des` at each sample ([`baseline_terms`]).
    pub stop: Option<&'a StopProfile>,
    /// The peer's weights.
    pub weights: &'a CostWeights,
    /// What the method adds.
    pub ranking: Ranking<'a>,
    /// The destination's lateral window: a plan that passes it by
    /// ([`goal_miss`]), or stays outside the goal through its time window
    /// ([`deadline_miss`]), costs [`GOAL_MISS_COST`]`·(1 + miss)` more, the
    /// larger miss of the two (both methods).
    pub goal: Option<GoalWindow>,
    /// The cycle's start time (absolute, s), against which the goal's time
    /// window is read ([`deadline_miss`]).
    pub t0: f64,
}

impl CostContext<'_> {
    /// The cost terms of candidate `i` as the cycle ranks it: the peer's
    /// terms ([`baseline_terms`]) with prediction cost `prediction`, then
    /// the method's own ([`Ranking`]).
    #[must_use]
    pub fn terms(&self, batch: &CandidateBatch, i: usize, prediction: f64) -> CostTerms {
        let mut terms = baseline_terms(
            batch,
            i,
            self.desired_speed,
            self.stop,
            self.weights,
            prediction,
        );
        match self.ranking {
            Ranking::Refined(j) => {
                terms.momentum = j[i];
                terms.total = j[i] + terms.prediction;
            }
            Ranking::Regulated { lambda_ep, r_ep } => {
                terms.endpoint_regulation = lambda_ep * r_ep[i];
                terms.total += terms.endpoint_regulation;
            }
            Ranking::Peer => {}
        }
        if let Some(window) = &self.goal {
            // the approach: what the desired speed covers over the horizon
            let horizon = batch.samples.saturating_sub(1) as f64 * batch.dt;
            let approach = (self.desired_speed * horizon).max(1.0);
            let miss = goal_miss(batch, i, window, approach)
                .max(deadline_miss(batch, i, window, self.t0).unwrap_or(0.0));
            if miss > 0.0 {
                terms.goal_miss = GOAL_MISS_COST * (1.0 + miss);
                terms.total += terms.goal_miss;
            }
        }
        terms
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_path::ReferencePath;
    use amble_sampling::CandidateMeta;
    use amble_world::{
        Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile, TimedPose,
    };
    use approx::assert_relative_eq;

    /// One candidate of 5 samples at dt = 0.1 s, T at the 4th sample (the
    /// 5th is padding), filled by hand.
    fn one_candidate() -> CandidateBatch {
        let mut b = CandidateBatch {
            dt: 0.1,
            ..CandidateBatch::default()
        };
        b.resize(1, 5);
        b.meta.push(CandidateMeta {
            t_end: 0.3,
            s_end: 0.0,
            s_d_end: 1.0,
            s_dd_end: 0.0,
            d_end: 0.5,
            valid_samples: 4,
            index: [0; 3],
        });
        b.s_ddd.copy_from_slice(&[1.0, 2.0, 3.0, 4.0, 100.0]);
        b.d_ddd.copy_from_slice(&[0.5, -0.5, 1.0, 0.0, 7.0]);
        b.v.copy_from_slice(&[0.5, 0.8, 1.0, 1.2, 1.5]);
        b.d.copy_from_slice(&[0.1, -0.2, 0.3, -0.4, 0.5]);
        b
    }

    #[test]
    fn baseline_terms_equal_hand_computed_values() {
        let b = one_candidate();
        let w = CostWeights::default();
        let t = baseline_terms(&b, 0, 1.0, None, &w, 0.7);
        // ∫ s⃛² dt over the 4 un-padded samples: (1 + 4 + 9 + 16)·0.1
        assert_relative_eq!(t.jerk_long, 0.2 * 3.0, epsilon = 1e-12);
        // (0.25 + 0.25 + 1 + 0)·0.1
        assert_relative_eq!(t.jerk_lat, 0.2 * 0.15, epsilon = 1e-12);
        // ‖v[2..5] − 1‖₂ + (v_N − 1)² = √(0 + 0.04 + 0.25) + 0.25
        assert_relative_eq!(t.velocity_offset, 0.29f64.sqrt() + 0.25, epsilon = 1e-12);
        // (Σ|d| + 5|d_N|)/(N + 5) with N = 4 steps: (1.5 + 2.5)/9
        assert_relative_eq!(t.distance_to_reference, 5.0 * 4.0 / 9.0, epsilon = 1e-12);
        assert_relative_eq!(t.prediction, 0.2 * 0.7, epsilon = 1e-12);
        assert_relative_eq!(
            t.total,
            0.6 + 0.03 + 0.29f64.sqrt() + 0.25 + 20.0 / 9.0 + 0.14,
            epsilon = 1e-12
        );
        assert_relative_eq!(t.momentum, 0.0);
        assert_relative_eq!(t.endpoint_regulation, 0.0);
    }

    #[test]
    fn baseline_terms_scale_with_their_weights() {
        let b = one_candidate();
        let unit = CostWeights {
            jerk_long: 1.0,
            jerk_lat: 1.0,
            velocity_offset: 1.0,
            distance_to_reference: 1.0,
            prediction: 1.0,
        };
        let zero = CostWeights {
            jerk_long: 0.0,
            jerk_lat: 0.0,
            velocity_offset: 0.0,
            distance_to_reference: 0.0,
            prediction: 0.0,
        };
        let u = baseline_terms(&b, 0, 1.0, None, &unit, 0.7);
        assert_relative_eq!(u.jerk_long, 3.0, epsilon = 1e-12);
        assert_relative_eq!(u.distance_to_reference, 4.0 / 9.0, epsilon = 1e-12);
        assert_relative_eq!(baseline_terms(&b, 0, 1.0, None, &zero, 0.7).total, 0.0);
    }

    #[test]
    fn each_ranking_adds_its_own_term_to_the_peers() {
        let b = one_candidate();
        let w = CostWeights::default();
        let peer = baseline_terms(&b, 0, 1.0, None, &w, 0.7);
        let ctx = |ranking| CostContext {
            desired_speed: 1.0,
            stop: None,
            weights: &w,
            ranking,
            goal: None,
            t0: 0.0,
        };
        assert_eq!(ctx(Ranking::Peer).terms(&b, 0, 0.7), peer);
        // the refined objective replaces the peer's sum, the prediction stays
        let refined = ctx(Ranking::Refined(&[2.5])).terms(&b, 0, 0.7);
        assert_relative_eq!(refined.momentum, 2.5);
        assert_relative_eq!(refined.total, 2.5 + peer.prediction, epsilon = 1e-12);
        assert_relative_eq!(refined.jerk_long, peer.jerk_long);
        let regulated = ctx(Ranking::Regulated {
            lambda_ep: 0.5,
            r_ep: &[3.0],
        })
        .terms(&b, 0, 0.7);
        assert_relative_eq!(regulated.endpoint_regulation, 1.5);
        assert_relative_eq!(regulated.total, peer.total + 1.5, epsilon = 1e-12);
    }

    #[test]
    fn prediction_cost_is_the_gaussian_of_the_gap_to_moving_obstacles() {
        let circle = |r: f64| Shape::Circle {
            radius: r,
            center: [0.0, 0.0],
        };
        let pose = |x: f64| Pose {
            x,
            y: 0.0,
            theta: 0.0,
        };
        let standing = |x: f64| {
            Motion::Trajectory(
                [0.0, 10.0]
                    .map(|t| TimedPose {
                        t,
                        pose: pose(x),
                        v: 0.0,
                    })
                    .to_vec(),
            )
        };
        let world = World {
            name: "straight".into(),
            reference: ReferencePath::from_polyline(&[[0.0, 0.0], [10.0, 0.0]]).unwrap(),
            corridor: Corridor::constant(-2.0, 2.0).unwrap(),
            obstacles: vec![
                Obstacle {
                    id: 1,
                    kind: ObstacleKind::Pedestrian,
                    label: "pedestrian".into(),
                    shapes: vec![circle(0.3)],
                    motion: standing(3.0),
                },
                // static obstacles are the collision check's business only
                Obstacle {
                    id: 2,
                    kind: ObstacleKind::Static,
                    label: "bollard".into(),
                    shapes: vec![circle(0.1)],
                    motion: Motion::Static(pose(1.0)),
                },
            ],
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        let mut b = one_candidate();
        b.x.copy_from_slice(&[0.0, 1.0, 2.0, 2.5, 2.6]);
        let cfg = PredictionConfig::default();
        let mut field = PredictionField::default();
        field.build_near(&world, 0.0, 0.1, 5, [0.0, 0.0], &cfg, None);
        let radius = 0.5;
        let expected: f64 = (0..5)
            .map(|k| {
                let gap = ((3.0 - b.x[k]).abs() - 0.3 - radius).max(0.0);
                let sigma = cfg.sigma0 + cfg.sigma_rate * 0.1 * k as f64;
                (-0.5 * gap * gap / (sigma * sigma)).exp()
            })
            .sum::<f64>()
            * 0.1;
        // the last two samples overlap the pedestrian: exp(0) each
        assert!(expected > 0.2);
        assert_relative_eq!(field.cost(&b, 0, radius), expected, epsilon = 1e-12);
        // nothing within the prediction radius: no cost
        let far = PredictionConfig { radius: 1.0, ..cfg };
        field.build_near(&world, 0.0, 0.1, 5, [0.0, 0.0], &far, None);
        assert_relative_eq!(field.cost(&b, 0, radius), 0.0);

        // the broad phase: a pedestrian 12 m ahead, inside the prediction
        // radius but metres beyond 9 σ of every candidate sample, is left
        // out at every step; the cost does not change beyond rounding
        let mut crowded = world.clone();
        crowded.obstacles.push(Obstacle {
            id: 3,
            motion: standing(12.0),
            ..crowded.obstacles[0].clone()
        });
        b.converted[0] = true;
        let mut swept = amble_feasibility::SweptRegion::default();
        swept.build(&b);
        field.build_near(&crowded, 0.0, 0.1, 5, [0.0, 0.0], &cfg, None);
        assert_eq!(field.discs(), 10);
        let all = field.cost(&b, 0, radius);
        field.build_near(
            &crowded,
            0.0,
            0.1,
            5,
            [0.0, 0.0],
            &cfg,
            Some((&swept, radius)),
        );
        // the far one at every step, and the near one at k = 0 (2.2 m > 9 σ0
        // from the first sample: a term of e^−60)
        assert_eq!(field.discs(), 4);
        assert_relative_eq!(field.cost(&b, 0, radius), all, max_relative = 1e-15);
        assert_relative_eq!(field.cost(&b, 0, radius), expected, epsilon = 1e-12);

        // `cost_every` with a report: a candidate that passed carries the
        // prediction term and is selected; one that failed gets none (its
        // total is the lower bound) and is not; without a report the term
        // is always there
        let w = CostWeights::default();
        let ctx = peer_context(&w, None, 0.0);
        let report = |reasons: amble_feasibility::ReasonSet| amble_feasibility::FeasibilityReport {
            per_candidate: vec![reasons],
            ..amble_feasibility::FeasibilityReport::default()
        };
        let mut costs = Vec::new();
        let pass = report(amble_feasibility::ReasonSet::default());
        let best = crate::cost_every(&b, &ctx, Some((&field, radius)), Some(&pass), &mut costs);
        let full = costs[0];
        assert_eq!(best, Some((0, full.total)));
        assert_relative_eq!(full.prediction, w.prediction * expected, epsilon = 1e-12);
        assert!(full.prediction > 0.0);
        let mut failed = amble_feasibility::ReasonSet::default();
        failed.insert(amble_feasibility::Reason::Collision);
        let best = crate::cost_every(
            &b,
            &ctx,
            Some((&field, radius)),
            Some(&report(failed)),
            &mut costs,
        );
        assert_eq!(best, None);
        assert_relative_eq!(costs[0].prediction, 0.0);
        assert_relative_eq!(
            costs[0].total,
            full.total - full.prediction,
            epsilon = 1e-12
        );
        let best = crate::cost_every(&b, &ctx, Some((&field, radius)), None, &mut costs);
        assert_eq!(best, None);
        assert_eq!(costs[0], full);
    }

    /// The peer's ranking at 1 m/s, no stop.
    fn peer_context(w: &CostWeights, goal: Option<GoalWindow>, t0: f64) -> CostContext<'_> {
        CostContext {
            desired_speed: 1.0,
            stop: None,
            weights: w,
            ranking: Ranking::Peer,
            goal,
            t0,
        }
    }

    /// A straight candidate at `d` along `y = d` from `s0`, 31 samples at
    /// 1 m/s.
    fn along(s0: f64, d: f64) -> CandidateBatch {
        let mut b = CandidateBatch {
            dt: 0.1,
            ..CandidateBatch::default()
        };
        b.resize(1, 31);
        b.meta.push(CandidateMeta {
            t_end: 3.0,
            s_end: s0 + 3.0,
            s_d_end: 1.0,
            s_dd_end: 0.0,
            d_end: d,
            valid_samples: 31,
            index: [0; 3],
        });
        for k in 0..31 {
            b.s[k] = s0 + 0.1 * k as f64;
            b.s_d[k] = 1.0;
            b.d[k] = d;
        }
        b
    }

    /// The miss is measured where the candidate crosses the goal's arc
    /// length (or at its end, short of it) once the start is within the
    /// approach, outside the window shrunk by the inset; nothing before the
    /// approach or past the goal; and the cost context adds
    /// `GOAL_MISS_COST·(1 + miss)` to the total.
    #[test]
    fn a_plan_that_passes_the_goal_by_costs_more() {
        let window = GoalWindow {
            s: 58.0,
            d_lo: -0.6,
            d_hi: 0.6,
            entry: 57.4,
            exit: 58.6,
            time: None,
        };
        // crossing at d = 0.84: 0.84 − (0.6 − 0.1)
        assert_relative_eq!(
            goal_miss(&along(56.0, 0.84), 0, &window, 3.0),
            0.34,
            epsilon = 1e-12
        );
        // inside the inset window, or on the other side
        assert!(goal_miss(&along(56.0, 0.4), 0, &window, 3.0).abs() < 1e-15);
        assert_relative_eq!(
            goal_miss(&along(56.0, -0.9), 0, &window, 3.0),
            0.4,
            epsilon = 1e-12
        );
        // ending short of the goal within the approach: judged at its end,
        // whatever its speed (a plan cannot escape by dawdling)
        let mut slow = along(54.5, 0.84);
        for k in 0..31 {
            slow.s[k] = 54.5 + 0.01 * k as f64;
        }
        assert_relative_eq!(goal_miss(&slow, 0, &window, 3.6), 0.34, epsilon = 1e-12);
        // the start farther than the approach, or past the goal
        assert!(goal_miss(&along(50.0, 0.84), 0, &window, 3.0).abs() < 1e-15);
        assert!(goal_miss(&along(58.5, 0.84), 0, &window, 3.0).abs() < 1e-15);
        // the context adds it (desired speed 1 m/s over the 3 s horizon)
        let w = CostWeights::default();
        let ctx = |goal| peer_context(&w, goal, 0.0);
        let b = along(56.0, 0.84);
        let plain = ctx(None).terms(&b, 0, 0.0);
        let with = ctx(Some(window)).terms(&b, 0, 0.0);
        assert!(plain.goal_miss.abs() < 1e-15);
        assert_relative_eq!(with.goal_miss, GOAL_MISS_COST * 1.34, epsilon = 1e-9);
        assert_relative_eq!(with.total, plain.total + with.goal_miss, epsilon = 1e-9);
    }

    /// A goal with a time window that closes within the horizon: a
    /// candidate is judged by how far from the goal it stays through the
    /// window (0 if inside at one of its samples there), not only by where
    /// it crosses `s`; before the window is within reach, after it has
    /// closed, or without one, the rule is silent.
    #[test]
    fn a_plan_still_outside_the_goal_when_its_window_closes_costs_more() {
        // a lane goal: s in [75, 150], d in [-2, 2]; window t in [3.5, 4.0]
        let window = GoalWindow {
            s: 112.5,
            d_lo: -2.0,
            d_hi: 2.0,
            entry: 75.0,
            exit: 150.0,
            time: Some(amble_world::Interval {
                start: 3.5,
                end: 4.0,
            }),
        };
        // t0 = 1.5: samples 20..=25 lie in the window; along() moves 1 m/s
        let b = along(70.0, 2.4);
        // at k = 25, s = 72.5: 2.5 m short, 0.5 m outside [-1.9, 1.9]
        let miss = deadline_miss(&b, 0, &window, 1.5).expect("the window closes in reach");
        assert_relative_eq!(miss, 2.5 + 0.5, epsilon = 1e-9);
        // inside the goal at one sample of the window: no miss
        let inside = along(80.0, 1.0);
        assert_relative_eq!(deadline_miss(&inside, 0, &window, 1.5).unwrap(), 0.0);
        // past its far end
        let past = along(150.0, 0.0);
        assert_relative_eq!(
            deadline_miss(&past, 0, &window, 1.5).unwrap(),
            2.0,
            epsilon = 1e-9
        );
        // the window closes after the last sample (t0 + 3 s), has closed,
        // or is not given
        assert_eq!(deadline_miss(&b, 0, &window, 0.5), None);
        assert_eq!(deadline_miss(&b, 0, &window, 4.1), None);
        let untimed = GoalWindow {
            time: None,
            ..window
        };
        assert_eq!(deadline_miss(&b, 0, &untimed, 1.5), None);
        // inside the window already (t0 = 3.8): samples 0..=2 count
        assert_relative_eq!(
            deadline_miss(&along(76.0, 2.4), 0, &window, 3.8).unwrap(),
            0.5,
            epsilon = 1e-9
        );
        // the context charges the larger of the two misses
        let w = CostWeights::default();
        let ctx = peer_context(&w, Some(window), 1.5);
        let with = ctx.terms(&b, 0, 0.0);
        assert_relative_eq!(with.goal_miss, GOAL_MISS_COST * 4.0, epsilon = 1e-9);
    }
}
