//! The other agents' terms of the momentum objective: the interaction
//! force `F_int` (paper eq. (int_main) and (int_compact_aligned)) on the
//! device at one sample, from the agents placed in the Frenet frame at that
//! grid step, and the proximity weight with which a moving agent's
//! prediction variance enters the robustness term's `σ²(t_k)` (paper eq.
//! (uncertainty_proxy), ALGORITHM.md §3).
//!
//! Pure Frenet-frame math: the caller places each agent at each grid step
//! ([`FrenetAgent::new`] from its projection on the reference path and its
//! world-frame velocity) and hands the list to an [`Environment`]
//! implementation, which calls [`ForceLaw::force`].
//!
//! [`Environment`]: crate::Environment

use crate::error::{Error, Result};

/// Argument of the interaction ramp's exponential past which the force is
/// dropped: `σ((r0 − r)/σ_r) < e^−10 ≈ 4.5·10⁻⁵`, so the force changes by
/// less than `4.5·10⁻⁵ ᾱ (1 + c Δv)` per agent (a test checks the bound);
/// with the defaults the cut-off is `r0 + 10 σ_r` = 3.3 m of gap. Measured
/// on campus_walkway, proposed, 854 candidates: the interaction was 38 % of
/// the cycle, most of it `hypot` and `exp` for obstacles metres away. Was
/// 20 (2·10⁻⁹, 5.8 m of gap), where 88 % of the agent tests of a 50-agent
/// crowd fell inside the cut-off; with 10 the report and tuning sets'
/// tables are unchanged (10 of 28 report runs differ in the 6th decimal of
/// a position), the crowd outcomes too, and the proposed crowd_50 cycle
/// median fell by 13 % (docs/PERFORMANCE.md, round 6).
pub const RAMP_CUTOFF: f64 = 10.0;

/// Agents in a list that [`ForceLaw::force`] sums in one loop; longer lists
/// go in chunks of [`CHUNK`], their geometry first (see there).
const SHORT_LIST: usize = 3;

/// Agents per chunk of a long list in [`ForceLaw::force`].
const CHUNK: usize = 8;

/// Bounded interaction force (paper eq. (int_main)):
/// `α(r, Δv) = ᾱ · σ((r0 − r)/σ_r) · (1 + c·max(Δv, 0))`, clipped to ᾱ,
/// with r the gap between the device's bounding disc and the obstacle's;
/// its longitudinal component is scaled by
/// [`longitudinal_share`](Self::longitudinal_share). Also holds the
/// proximity ramp of the robustness term's uncertainty `σ²(t_k)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteractionConfig {
    /// Bound ᾱ of the specific force, m/s². Default 0.1 (was 0.5): the
    /// force is on for every pass at the clearances the corridors allow
    /// (a bollard passed with a 0.25 m gap gets half of ᾱ), and with 0.5
    /// its lateral push made the walker weave: `jerk_lat` median 0.057 m/s³
    /// on campus_walkway (the baseline's 0.053) and `jerk_jump_mean` 0.011
    /// on junction_turn (the baseline's 0.0042), against 0.024 and 0.0037
    /// with 0.1; it widens the clearances (0.37 m vs 0.23 m on campus).
    pub alpha_max: f64,
    /// Gap at which the force is half its bound, m.
    pub r0: f64,
    /// Width of the logistic ramp, m.
    pub sigma_r: f64,
    /// Closing-speed gain c, s/m.
    pub closing_gain: f64,
    /// Obstacles farther than this are ignored, m.
    pub radius: f64,
    /// Gap `r_u` between the device's expected position and a moving
    /// agent's predicted one at which the agent's prediction uncertainty
    /// counts half in `σ²(t_k)` of the robustness term, m: `σ²(t_k) =
    /// (σ0 + σ̇ t_k)² · max_j σ((r_u − gap_jk)/σ_u)`. Default 1 (not tuned):
    /// an agent counts once
    /// its disc comes within about a metre of the device's, a little beyond
    /// the interaction's `r0`.
    pub uncertainty_r0: f64,
    /// Width of that logistic ramp, m. Default 0.25 (as `sigma_r`).
    pub uncertainty_sigma_r: f64,
    /// Share `∈ [0, 1]` of the force's longitudinal component that acts
    /// (1: eq. (int_main) as written; 0: the force only steers). Default 0:
    /// the longitudinal part brakes toward every obstacle ahead and pushes
    /// past it, though the candidates' collision check already keeps the
    /// gap; slowing near agents is the robustness term's job. With 1 the
    /// walker's speed swung 0.75–0.95 m/s around each bollard (ᾱ = 0.5) and
    /// even with ᾱ = 0.1 the `jerk_long` median on campus_walkway was
    /// 0.0042 m/s³ (0.00002 with 0; the baseline's 0.0004).
    pub longitudinal_share: f64,
}

impl Default for InteractionConfig {
    fn default() -> Self {
        Self {
            alpha_max: 0.1,
            r0: 0.8,
            sigma_r: 0.25,
            closing_gain: 0.5,
            radius: 8.0,
            uncertainty_r0: 1.0,
            uncertainty_sigma_r: 0.25,
            longitudinal_share: 0.0,
        }
    }
}

impl InteractionConfig {
    /// Checks every field: the bound, the gain and the radius finite and
    /// `≥ 0`; `r0` and `uncertainty_r0` finite within ±1000 m; the two ramp
    /// widths finite and `≥ 1e-6` (the ramps divide by them); the
    /// longitudinal share in `[0, 1]`. The error names the field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for the first field out of range.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &'static str, value: f64, ok: bool, expected: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    name,
                    value,
                    expected,
                })
            }
        };
        for (name, value) in [
            ("alpha_max", self.alpha_max),
            ("closing_gain", self.closing_gain),
            ("radius", self.radius),
        ] {
            check(
                name,
                value,
                value.is_finite() && value >= 0.0,
                "must be finite and >= 0",
            )?;
        }
        for (name, value) in [("r0", self.r0), ("uncertainty_r0", self.uncertainty_r0)] {
            check(
                name,
                value,
                value.is_finite() && value.abs() <= 1e3,
                "must be finite, within ±1000 m",
            )?;
        }
        for (name, value) in [
            ("sigma_r", self.sigma_r),
            ("uncertainty_sigma_r", self.uncertainty_sigma_r),
        ] {
            check(
                name,
                value,
                value.is_finite() && value >= 1e-6,
                "must be finite and >= 1e-6 (the ramp divides by it)",
            )?;
        }
        let share = self.longitudinal_share;
        check(
            "longitudinal_share",
            share,
            share.is_finite() && (0.0..=1.0).contains(&share),
            "must be in [0, 1]",
        )
    }

    /// Whether an agent of bounding radius `agent_radius` whose centre is
    /// `offset = [dx, dy]` from the device's (world frame, m) is within the
    /// interaction [`radius`](Self::radius) of it (`|offset| ≤ radius +
    /// agent_radius`): the agents placed for `F_int` at one step.
    #[must_use]
    pub fn reaches(&self, offset: [f64; 2], agent_radius: f64) -> bool {
        offset[0].hypot(offset[1]) <= self.radius + agent_radius
    }

    /// The force law `α(r, Δv)` of these settings, with `1/σ_r` computed
    /// once.
    #[must_use]
    pub fn force_law(&self) -> ForceLaw {
        ForceLaw {
            alpha_max: self.alpha_max,
            closing_gain: self.closing_gain,
            longitudinal_share: self.longitudinal_share,
            inv_sigma_r: 1.0 / self.sigma_r,
        }
    }

    /// Weight `w ∈ (0, 1)` of a moving agent's prediction uncertainty at
    /// one step, from the `gap` (m) between the device's bounding disc at
    /// its expected position and the agent's at its predicted one: the
    /// logistic `σ((r_u − gap)/σ_u)` with `r_u` =
    /// [`uncertainty_r0`](Self::uncertainty_r0) and `σ_u` =
    /// [`uncertainty_sigma_r`](Self::uncertainty_sigma_r). The robustness
    /// term (paper eq. (uncertainty_proxy)) uses `σ²(t_k) = (σ0 + σ̇ t_k)² ·
    /// max_j w_jk` (ALGORITHM.md §3: the prediction covariance of *nearby*
    /// agents), so an agent that stays metres away does not slow the device
    /// down.
    #[must_use]
    pub fn uncertainty_weight(&self, gap: f64) -> f64 {
        1.0 / (1.0 + ((gap - self.uncertainty_r0) / self.uncertainty_sigma_r.max(1e-6)).exp())
    }
}

/// An agent seen in the Frenet frame at one grid step, as the force law
/// reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrenetAgent {
    /// Arc length of its centre on the reference path, m.
    pub s: f64,
    /// Lateral offset of its centre, m.
    pub d: f64,
    /// Its velocity in the path frame at its projection, `[along, across]`,
    /// m/s.
    pub v: [f64; 2],
    /// Squared centre distance beyond which its force is dropped
    /// ([`RAMP_CUTOFF`]), m².
    pub cutoff2: f64,
    /// `radius + r_device + r0`: the centre distance where the ramp is ½, m.
    pub offset: f64,
    /// Its bounding radius, m.
    pub radius: f64,
    /// The device's bounding radius, m.
    pub device_radius: f64,
}

impl FrenetAgent {
    /// An agent of bounding radius `radius` whose centre projects to
    /// `(s, d)` where the reference path's heading is `theta`, moving at
    /// `velocity` (world frame), seen by a device of bounding radius
    /// `device_radius` under `config`.
    #[must_use]
    pub fn new(
        (s, d): (f64, f64),
        theta: f64,
        velocity: [f64; 2],
        radius: f64,
        device_radius: f64,
        config: &InteractionConfig,
    ) -> Self {
        let (sn, cs) = theta.sin_cos();
        let v = [
            velocity[0] * cs + velocity[1] * sn,
            -velocity[0] * sn + velocity[1] * cs,
        ];
        let cutoff = (config.r0 + RAMP_CUTOFF * config.sigma_r + radius + device_radius).max(0.0);
        Self {
            s,
            d,
            v,
            cutoff2: cutoff * cutoff,
            offset: radius + device_radius + config.r0,
            radius,
            device_radius,
        }
    }

    /// The gap (m) between the device at `(s, d) = at` and this agent:
    /// their centre distance in the `(s, d)` plane less both bounding
    /// radii.
    #[must_use]
    pub fn gap_to(&self, at: [f64; 2]) -> f64 {
        (self.s - at[0]).hypot(self.d - at[1]) - self.radius - self.device_radius
    }
}

/// The interaction force law of an [`InteractionConfig`], ready to
/// evaluate ([`InteractionConfig::force_law`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLaw {
    alpha_max: f64,
    closing_gain: f64,
    longitudinal_share: f64,
    inv_sigma_r: f64,
}

impl ForceLaw {
    /// `F_int` (paper eq. (int_main)) on a device at `p = (s, d)` moving at
    /// `v = (ṡ, ḋ)` from `agents`: `Σ_j α(r_j, Δv_j) n_j`, with `n_j` the
    /// unit vector from agent `j` to the device, `Δv_j` the closing speed
    /// along it and `α(r, Δv) = min(ᾱ, ᾱ · σ((r0 − r)/σ_r) · (1 + c ·
    /// max(Δv, 0)))` (eq. (int_compact_aligned): `0 ≤ α ≤ ᾱ`, falling with
    /// the gap `r`, growing with the closing speed). The sum is clipped to
    /// `|F| ≤ ᾱ`, and its longitudinal component scaled by
    /// [`InteractionConfig::longitudinal_share`]. Agents past their
    /// [`cutoff2`](FrenetAgent::cutoff2) are skipped.
    #[must_use]
    pub fn force(&self, agents: &[FrenetAgent], p: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        let mut f = [0.0, 0.0];
        // Long lists in two loops per chunk, for the same values in the same
        // order: the geometry of each agent inside its cut-off first (no
        // call, so the square roots and divisions of several agents
        // overlap), then the ramps' `exp` and the sum in the agents' order.
        // One loop spills and reloads every value around each `exp` call:
        // criterion `interaction_force_1024_points`, crowd_16_agents −13 %;
        // for a short list the chunk's set-up costs more than it saves
        // (free_2_agents +26 % in chunks, −4 % as is), so those keep the
        // one loop.
        if agents.len() <= SHORT_LIST {
            for o in agents {
                if let Some((x, n, g)) = self.geometry(o, p, v) {
                    self.add(&mut f, x, n, g);
                }
            }
        } else {
            for chunk in agents.chunks(CHUNK) {
                let mut inside = [(0.0, [0.0; 2], 0.0); CHUNK];
                let mut m = 0;
                for o in chunk {
                    if let Some(a) = self.geometry(o, p, v) {
                        inside[m] = a;
                        m += 1;
                    }
                }
                for &(x, n, g) in &inside[..m] {
                    self.add(&mut f, x, n, g);
                }
            }
        }
        let norm2 = f[0] * f[0] + f[1] * f[1];
        let f = if norm2 > self.alpha_max * self.alpha_max {
            let k = self.alpha_max / norm2.sqrt();
            [f[0] * k, f[1] * k]
        } else {
            f
        };
        [self.longitudinal_share * f[0], f[1]]
    }

    /// Agent `o`'s part of [`force`](Self::force) that needs no `exp`, at
    /// the device's `p` and `v`: the ramp's argument `(gap − r0)/σ_r`, the
    /// unit vector `n` from the agent to the device and the closing-speed
    /// factor `1 + c·max(Δv, 0)`; `None` past the cut-off, where the ramp
    /// is below `e^−RAMP_CUTOFF` (4.5e-5): skipped without a square root
    /// or an exponential.
    #[inline]
    fn geometry(&self, o: &FrenetAgent, p: [f64; 2], v: [f64; 2]) -> Option<(f64, [f64; 2], f64)> {
        let (ds, dd) = (p[0] - o.s, p[1] - o.d);
        let dist2 = ds * ds + dd * dd;
        if dist2 > o.cutoff2 {
            return None;
        }
        let dist = dist2.sqrt().max(1e-6);
        let inv = 1.0 / dist;
        let n = [ds * inv, dd * inv];
        let closing = -((v[0] - o.v[0]) * n[0] + (v[1] - o.v[1]) * n[1]);
        // gap = dist − r_obstacle − r_device
        let x = (dist - o.offset) * self.inv_sigma_r;
        Some((x, n, 1.0 + self.closing_gain * closing.max(0.0)))
    }

    /// Adds `α n` to `f`, with `α = min(ᾱ σ(−x) g, ᾱ)` from
    /// [`geometry`](Self::geometry)'s `(x, n, g)`.
    #[inline]
    fn add(&self, f: &mut [f64; 2], x: f64, n: [f64; 2], g: f64) {
        let ramp = 1.0 / (1.0 + x.exp());
        let a = (self.alpha_max * ramp * g).min(self.alpha_max);
        f[0] += a * n[0];
        f[1] += a * n[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `F_int` of one agent at `(s, d)` moving at `v` (path frame, the
    /// path along +x), seen by a device at `p` moving at `v_dev`, with the
    /// default configuration except the longitudinal share (1, eq.
    /// (int_main) as written).
    fn force(agent: [f64; 2], v: [f64; 2], p: [f64; 2], v_dev: [f64; 2]) -> [f64; 2] {
        let ic = InteractionConfig {
            longitudinal_share: 1.0,
            ..InteractionConfig::default()
        };
        let (radius, device_radius) = (0.3, 0.4);
        let agents = [FrenetAgent::new(
            (agent[0], agent[1]),
            0.0,
            v,
            radius,
            device_radius,
            &ic,
        )];
        ic.force_law().force(&agents, p, v_dev)
    }

    /// What the cut-off drops is within its bound: just inside it the
    /// force of one agent is at most `ᾱ e^(−RAMP_CUTOFF) (1 + c Δv)`, and
    /// just past it exactly 0, for closing speeds up to 3 m/s.
    #[test]
    fn the_force_dropped_at_the_cut_off_is_below_its_bound() {
        let ic = InteractionConfig::default();
        let cutoff = ic.r0 + RAMP_CUTOFF * ic.sigma_r + 0.3 + 0.4;
        for closing in [0.0, 0.5, 1.0, 3.0] {
            let bound = ic.alpha_max * (-RAMP_CUTOFF).exp() * (1.0 + ic.closing_gain * closing);
            let inside = force([0.0, 0.0], [closing, 0.0], [cutoff - 1e-9, 0.0], [0.0, 0.0]);
            let f = inside[0].hypot(inside[1]);
            assert!(
                f > 0.0 && f <= bound * (1.0 + 1e-6),
                "{closing}: {f} > {bound}"
            );
            let past = force([0.0, 0.0], [closing, 0.0], [cutoff + 1e-9, 0.0], [0.0, 0.0]);
            assert!(past[0] == 0.0 && past[1] == 0.0, "{closing}: {past:?}");
        }
    }

    /// The force of a list of any length, one loop or in chunks, is bit for
    /// bit the plain sum of eq. (int_main) over the agents in their order
    /// (then clipped to ᾱ): the chunked loop reorders no addition.
    #[test]
    fn a_long_list_sums_bit_for_bit_as_one_loop() {
        let ic = InteractionConfig {
            longitudinal_share: 1.0,
            alpha_max: 0.3,
            ..InteractionConfig::default()
        };
        let law = ic.force_law();
        let reference = |agents: &[FrenetAgent], p: [f64; 2], v: [f64; 2]| {
            let mut f = [0.0, 0.0];
            for o in agents {
                let (ds, dd) = (p[0] - o.s, p[1] - o.d);
                let dist2 = ds * ds + dd * dd;
                if dist2 > o.cutoff2 {
                    continue;
                }
                let dist = dist2.sqrt().max(1e-6);
                let inv = 1.0 / dist;
                let n = [ds * inv, dd * inv];
                let closing = -((v[0] - o.v[0]) * n[0] + (v[1] - o.v[1]) * n[1]);
                let ramp = 1.0 / (1.0 + ((dist - o.offset) * (1.0 / ic.sigma_r)).exp());
                let a = (ic.alpha_max * ramp * (1.0 + ic.closing_gain * closing.max(0.0)))
                    .min(ic.alpha_max);
                f[0] += a * n[0];
                f[1] += a * n[1];
            }
            let norm2 = f[0] * f[0] + f[1] * f[1];
            if norm2 > ic.alpha_max * ic.alpha_max {
                let k = ic.alpha_max / norm2.sqrt();
                [f[0] * k, f[1] * k]
            } else {
                f
            }
        };
        let mut x = 7_u64;
        let mut next = || {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut checked = 0;
        for count in [0, 1, 2, 3, 4, 7, 8, 9, 17, 30] {
            let agents: Vec<FrenetAgent> = (0..count)
                .map(|_| {
                    let (s, d) = (6.0 * next(), 4.0 * next() - 2.0);
                    let v = [2.0 * next() - 1.0, 2.0 * next() - 1.0];
                    FrenetAgent::new((s, d), 0.0, v, 0.3, 0.4, &ic)
                })
                .collect();
            for _ in 0..200 {
                let p = [6.0 * next(), 3.0 * next() - 1.5];
                let v = [1.4 * next(), 0.4 * next() - 0.2];
                let (got, want) = (law.force(&agents, p, v), reference(&agents, p, v));
                assert_eq!(
                    (got[0].to_bits(), got[1].to_bits()),
                    (want[0].to_bits(), want[1].to_bits()),
                    "{count} agents at {p:?}"
                );
                checked += usize::from(want != [0.0, 0.0]);
            }
        }
        assert!(checked > 1000, "{checked} points with a force");
    }

    /// Paper eq. (int_main)-(int_compact_aligned): the force points from
    /// the agent to the device, is bounded by ᾱ, vanishes past the cut-off,
    /// falls with the gap and grows with the closing speed.
    #[test]
    fn interaction_force_points_away_is_bounded_and_grows_with_closing_speed() {
        let alpha_max = InteractionConfig::default().alpha_max;
        let norm = |f: [f64; 2]| f[0].hypot(f[1]);
        // away from the agent: device ahead-left of it
        let f = force([10.0, 0.0], [0.0, 0.0], [11.0, 0.5], [0.0, 0.0]);
        assert!(f[0] > 0.0 && f[1] > 0.0, "{f:?}");
        let cross = f[0] * 0.5 - f[1] * 1.0;
        assert!(cross.abs() < 1e-12, "not along the separation: {f:?}");
        // bounded by ᾱ, even at contact and closing fast
        for gap in [0.0, 0.2, 0.5, 1.0] {
            let f = force(
                [10.0, 0.0],
                [0.0, 0.0],
                [10.0 - 0.001 - gap, 0.0],
                [5.0, 0.0],
            );
            assert!(norm(f) <= alpha_max * (1.0 + 1e-12), "{gap}: {f:?}");
        }
        // zero past the cut-off (r0 + RAMP_CUTOFF σ_r + radii = 4.0 m)
        let past = force([10.0, 0.0], [0.0, 0.0], [3.4, 0.0], [1.0, 0.0]);
        assert!(past[0] == 0.0 && past[1] == 0.0, "{past:?}");
        // falls with the distance
        let mut last = f64::INFINITY;
        for k in 0..30 {
            let f = norm(force(
                [10.0, 0.0],
                [0.0, 0.0],
                [8.9 - 0.1 * f64::from(k), 0.0],
                [0.0, 0.0],
            ));
            assert!(f < last, "not falling at step {k}");
            last = f;
        }
        // grows with the closing speed (below the bound), not with opening
        let at = |v: f64| norm(force([10.0, 0.0], [0.0, 0.0], [7.5, 0.0], [v, 0.0]));
        assert!(
            at(0.5) > at(0.0) && at(1.0) > at(0.5),
            "{} {} {}",
            at(0.0),
            at(0.5),
            at(1.0)
        );
        assert!((at(-1.0) - at(0.0)).abs() < 1e-15);
        // the agent's own motion counts the same way: an agent walking
        // toward a standing device
        let toward = norm(force([10.0, 0.0], [-1.0, 0.0], [7.5, 0.0], [0.0, 0.0]));
        assert!((toward - at(1.0)).abs() < 1e-12);
    }

    /// Two agents on either side at the same gap: the sum is clipped to ᾱ
    /// only when it exceeds it, and with the default longitudinal share
    /// (0) only the lateral part acts.
    #[test]
    fn the_sum_is_clipped_and_the_longitudinal_share_scales_only_along() {
        let ic = InteractionConfig::default();
        let law = ic.force_law();
        let behind = FrenetAgent::new((9.0, 0.0), 0.0, [0.0, 0.0], 0.3, 0.4, &ic);
        let right = FrenetAgent::new((10.0, -1.0), 0.0, [0.0, 0.0], 0.3, 0.4, &ic);
        let f = law.force(&[behind, right], [10.0, 0.0], [1.0, 0.0]);
        assert!(f[0].abs() < 1e-300, "longitudinal share 0: {f:?}");
        assert!(f[1] > 0.0, "pushed away from the agent on the right: {f:?}");
        let full = InteractionConfig {
            longitudinal_share: 1.0,
            ..ic
        };
        let g = full
            .force_law()
            .force(&[behind, right], [10.0, 0.0], [1.0, 0.0]);
        assert!(g[0] > 0.0 && (g[1] - f[1]).abs() < 1e-15, "{g:?} {f:?}");
        assert!(g[0].hypot(g[1]) <= ic.alpha_max * (1.0 + 1e-12));
    }

    /// The agent's velocity enters in the path frame: on a path heading
    /// +y, a world velocity +y is along the path.
    #[test]
    fn velocity_is_rotated_into_the_path_frame() {
        let ic = InteractionConfig::default();
        let a = FrenetAgent::new(
            (1.0, 2.0),
            std::f64::consts::FRAC_PI_2,
            [0.0, 1.5],
            0.3,
            0.4,
            &ic,
        );
        assert!(
            (a.v[0] - 1.5).abs() < 1e-12 && a.v[1].abs() < 1e-12,
            "{:?}",
            a.v
        );
        let b = FrenetAgent::new(
            (1.0, 2.0),
            std::f64::consts::FRAC_PI_2,
            [1.5, 0.0],
            0.3,
            0.4,
            &ic,
        );
        assert!(
            b.v[0].abs() < 1e-12 && (b.v[1] + 1.5).abs() < 1e-12,
            "{:?}",
            b.v
        );
        // the cut-off and the half-ramp distance include both radii
        assert!((a.offset - (0.3 + 0.4 + ic.r0)).abs() < 1e-15);
        assert!((a.cutoff2.sqrt() - (ic.r0 + RAMP_CUTOFF * ic.sigma_r + 0.7)).abs() < 1e-12);
        assert!((a.gap_to([1.0, 0.0]) - 1.3).abs() < 1e-12);
    }

    /// Each field out of its range is refused by its own name; the
    /// defaults pass.
    #[test]
    fn validate_names_each_bad_field() {
        assert!(InteractionConfig::default().validate().is_ok());
        type Spoil = fn(&mut InteractionConfig);
        let cases: [(&str, Spoil); 8] = [
            ("alpha_max", |c| c.alpha_max = -0.1),
            ("closing_gain", |c| c.closing_gain = f64::NAN),
            ("radius", |c| c.radius = f64::INFINITY),
            ("r0", |c| c.r0 = 2e3),
            ("uncertainty_r0", |c| c.uncertainty_r0 = f64::NAN),
            ("sigma_r", |c| c.sigma_r = 0.0),
            ("uncertainty_sigma_r", |c| c.uncertainty_sigma_r = 1e-9),
            ("longitudinal_share", |c| c.longitudinal_share = 1.5),
        ];
        for (field, spoil) in cases {
            let mut c = InteractionConfig::default();
            spoil(&mut c);
            match c.validate() {
                Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    #[test]
    fn reaches_is_the_radius_plus_the_agent() {
        let ic = InteractionConfig::default();
        assert!(ic.reaches([ic.radius + 0.29, 0.0], 0.3));
        assert!(!ic.reaches([ic.radius + 0.31, 0.0], 0.3));
    }

    #[test]
    fn uncertainty_weight_is_a_falling_ramp_half_at_r0() {
        let ic = InteractionConfig {
            uncertainty_r0: 1.0,
            uncertainty_sigma_r: 0.25,
            ..InteractionConfig::default()
        };
        assert!((ic.uncertainty_weight(1.0) - 0.5).abs() < 1e-12);
        assert!(ic.uncertainty_weight(-1.0) > 0.99);
        assert!(ic.uncertainty_weight(4.0) < 1e-5);
        let mut last = 1.0;
        for k in 0..40 {
            let w = ic.uncertainty_weight(-1.0 + 0.1 * f64::from(k));
            assert!(w < last && w > 0.0);
            last = w;
        }
    }
}
