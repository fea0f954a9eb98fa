//! Candidate costs: the peer's weighted sum (baseline) and the shared
//! prediction term.

use amble_sampling::CandidateBatch;
use amble_world::World;

use crate::config::{CostWeights, PredictionConfig};
use crate::plan::CostTerms;

/// The peer's cost terms of candidate `c` (Frenetix `CostFunctions`):
/// $$ J_B = w_{jl}\!\int_0^T \dddot s^2 dt + w_{jd}\!\int_0^T \dddot d^2 dt +
///   w_v\big(\lVert v_{N/2..N} - v_{des}\rVert_2 + (v_N - v_{des})^2\big) +
///   w_d\,\frac{\sum_k |d_k| + 5|d_N|}{N + 5} + w_p\,P_c. $$
/// The jerk integrals run over the un-padded part `[0, T]` (the padding has
/// zero jerk), as the rectangle rule on the grid.
#[must_use]
pub fn baseline_terms(
    batch: &CandidateBatch,
    c: usize,
    v_des: f64,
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
    let half = n / 2;
    let tail: f64 = v[half..]
        .iter()
        .map(|x| (x - v_des) * (x - v_des))
        .sum::<f64>()
        .sqrt();
    let vo = tail + (v[n - 1] - v_des).powi(2);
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
}

impl PredictionField {
    /// Collects the obstacles within `cfg.radius` of `(x0, y0)` at each of
    /// `samples` grid times `t0 + k·dt`.
    pub fn build(
        &mut self,
        world: &World,
        t0: f64,
        dt: f64,
        samples: usize,
        origin: [f64; 2],
        cfg: &PredictionConfig,
    ) {
        self.offsets.clear();
        self.discs.clear();
        for k in 0..samples {
            self.offsets.push(self.discs.len());
            let t = t0 + k as f64 * dt;
            let sigma = cfg.sigma0 + cfg.sigma_rate * k as f64 * dt;
            for o in &world.obstacles {
                if o.is_static() {
                    continue;
                }
                let Some(st) = o.state_at(t) else { continue };
                let r = o.bounding_radius();
                if (st.pose.x - origin[0]).hypot(st.pose.y - origin[1]) - r > cfg.radius {
                    continue;
                }
                self.discs.push([st.pose.x, st.pose.y, r, sigma]);
            }
        }
        self.offsets.push(self.discs.len());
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
