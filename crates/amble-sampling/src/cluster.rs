//! Sampling configuration, the generic candidate description shared by both
//! methods, and the baseline's terminal grid (ALGORITHM.md §2a).

use crate::batch::{Grid, LateralMode};
use crate::error::{Error, Result, finite};

/// Tolerance for comparing terminal times with the horizon, s.
const T_EPS: f64 = 1e-9;

/// Highest density level accepted (`2^(level+1)+1 = 513` values per axis).
pub const MAX_LEVEL: u32 = 8;

/// Sampling settings shared by the baseline and the proposed cluster.
///
/// Defaults are the peer's (Frenetix): `dt = 0.1 s`, `horizon = 3 s`,
/// `t_min = 1.1 s`, density level 2 (800 candidates), `d ∈ [−3, 3] m`,
/// low-speed lateral mode below 2 m/s.
///
/// **Density levels** follow the peer's numbering (0, 1, 2, 3 → 48, 180, 800,
/// 3564 baseline candidates):
/// - terminal speeds and offsets: `n = 2^(level+1) + 1` linspace values per
///   axis (3, 5, 9, 17), plus the current value: `n + 1` (4, 6, 10, 18);
/// - terminal times: `T ∈ {t_min + k·Δt_T} ∪ {horizon}`, `T ≤ horizon`, with
///   the peer's step `Δt_T = ⌊1/((level+1)·dt)⌋·dt` (1.0, 0.5, 0.3, 0.2 s at
///   dt = 0.1): 3, 5, 8, 11 values.
///
/// Totals `n_T (n+1)²`: 3·16 = 48, 5·36 = 180, 8·100 = 800, 11·324 = 3564.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SamplingConfig {
    /// Grid step dt, s.
    pub dt: f64,
    /// Planning horizon H, s (`N = H/dt` steps).
    pub horizon: f64,
    /// Shortest terminal time `t_min`, s.
    pub t_min: f64,
    /// Step between terminal times, s; `None` = the peer's level-dependent
    /// step `⌊1/((level+1)·dt)⌋·dt` (0.3 s at the default level).
    pub t_step: Option<f64>,
    /// Density level (the peer's numbering, 0–3 in its configs; at most
    /// [`MAX_LEVEL`]).
    pub level: u32,
    /// Lowest terminal lateral offset, m (vehicles −3; a walker passes
    /// corridor-derived bounds).
    pub d_min: f64,
    /// Highest terminal lateral offset, m.
    pub d_max: f64,
    /// Below this speed (m/s) the lateral motion is `d(s)` (low-speed mode).
    pub low_speed_threshold: f64,
}

impl Default for SamplingConfig {
    fn default() -> Self {
        Self {
            dt: 0.1,
            horizon: 3.0,
            t_min: 1.1,
            t_step: None,
            level: 2,
            d_min: -3.0,
            d_max: 3.0,
            low_speed_threshold: 2.0,
        }
    }
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> Error {
    Error::InvalidConfig {
        name,
        value,
        expected,
    }
}

impl SamplingConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first field out of range.
    pub fn validate(&self) -> Result<()> {
        let pos = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "finite and > 0"))
            }
        };
        pos("dt", self.dt)?;
        pos("horizon", self.horizon)?;
        pos("t_min", self.t_min)?;
        if self.horizon < self.dt {
            return Err(invalid("horizon", self.horizon, ">= dt"));
        }
        if self.t_min > self.horizon + T_EPS {
            return Err(invalid("t_min", self.t_min, "<= horizon"));
        }
        if let Some(step) = self.t_step {
            pos("t_step", step)?;
        }
        if self.level > MAX_LEVEL {
            return Err(invalid("level", f64::from(self.level), "<= 8"));
        }
        if !self.d_min.is_finite() {
            return Err(invalid("d_min", self.d_min, "finite"));
        }
        if !(self.d_max.is_finite() && self.d_max >= self.d_min) {
            return Err(invalid("d_max", self.d_max, "finite and >= d_min"));
        }
        if !(self.low_speed_threshold.is_finite() && self.low_speed_threshold >= 0.0) {
            return Err(invalid(
                "low_speed_threshold",
                self.low_speed_threshold,
                "finite and >= 0",
            ));
        }
        let n_t = (self.horizon - self.t_min) / self.terminal_time_step() + 2.0;
        if n_t >= f64::from(u16::MAX) {
            return Err(invalid(
                "t_step",
                self.terminal_time_step(),
                "at most 65534 terminal times",
            ));
        }
        Ok(())
    }

    /// The common time grid.
    #[must_use]
    pub fn grid(&self) -> Grid {
        Grid::new(self.dt, self.horizon)
    }

    /// Lateral mode at a given speed: [`LateralMode::LowSpeed`] below
    /// `low_speed_threshold`.
    #[must_use]
    pub fn lateral_mode(&self, speed: f64) -> LateralMode {
        if speed < self.low_speed_threshold {
            LateralMode::LowSpeed
        } else {
            LateralMode::HighSpeed
        }
    }

    /// Linspace values per axis, `n = 2^(level+1) + 1`.
    #[must_use]
    pub fn points_per_axis(&self) -> usize {
        (1usize << (self.level.min(MAX_LEVEL) + 1)) + 1
    }

    /// Step between terminal times, s (`t_step` or the peer's rule).
    #[must_use]
    pub fn terminal_time_step(&self) -> f64 {
        self.t_step.unwrap_or_else(|| {
            let per_level = 1.0 / (f64::from(self.level + 1) * self.dt);
            (per_level + 1e-9).floor().max(1.0) * self.dt
        })
    }

    /// Terminal times `{t_min + k·Δt_T ≤ horizon} ∪ {horizon}`, ascending.
    #[must_use]
    pub fn terminal_times(&self) -> Vec<f64> {
        let mut out = Vec::new();
        self.terminal_times_into(&mut out);
        out
    }

    /// [`terminal_times`](Self::terminal_times) into `out` (cleared first).
    pub fn terminal_times_into(&self, out: &mut Vec<f64>) {
        out.clear();
        let step = self.terminal_time_step();
        let mut k = 0u32;
        loop {
            let t = self.t_min + f64::from(k) * step;
            if t > self.horizon + T_EPS || !t.is_finite() {
                break;
            }
            out.push(t.min(self.horizon));
            k += 1;
        }
        if out.last().is_none_or(|&t| (t - self.horizon).abs() > T_EPS) {
            out.push(self.horizon);
        }
    }
}

/// The longitudinal part of a candidate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Longitudinal {
    /// Velocity keeping: quartic `(s0, ṡ0, s̈0) → (ṡ1, s̈1)` at T, end
    /// position free (the baseline).
    VelocityKeeping {
        /// Terminal speed ṡ1, m/s.
        s_d1: f64,
        /// Terminal acceleration s̈1, m/s².
        s_dd1: f64,
    },
    /// Position target: quintic `(s0, ṡ0, s̈0) → (s1, ṡ1, s̈1)` at T
    /// (paper eq. (`quintic_long`); the proposed method).
    Position {
        /// Terminal arc length s1, m.
        s1: f64,
        /// Terminal speed ṡ1, m/s.
        s_d1: f64,
        /// Terminal acceleration s̈1, m/s².
        s_dd1: f64,
    },
}

impl Longitudinal {
    /// Terminal speed target ṡ1, m/s.
    #[must_use]
    pub fn s_d1(&self) -> f64 {
        match *self {
            Self::VelocityKeeping { s_d1, .. } | Self::Position { s_d1, .. } => s_d1,
        }
    }

    /// Terminal acceleration target s̈1, m/s².
    #[must_use]
    pub fn s_dd1(&self) -> f64 {
        match *self {
            Self::VelocityKeeping { s_dd1, .. } | Self::Position { s_dd1, .. } => s_dd1,
        }
    }
}

/// One candidate to evaluate, whichever method produced it: terminal time,
/// longitudinal target and lateral target `d1` (terminal `d′ = d″ = 0`, or
/// `ḋ = d̈ = 0` at high speed).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CandidateSpec {
    /// Terminal time T, s (`0 < T ≤ horizon`).
    pub t_end: f64,
    /// Longitudinal target.
    pub longitudinal: Longitudinal,
    /// Terminal lateral offset d1, m.
    pub d_end: f64,
    /// Indices in the generator's grid (copied to
    /// [`CandidateMeta::index`](crate::CandidateMeta::index)).
    pub index: [u16; 3],
}

/// One baseline terminal configuration `(T, ṡ1, d1)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Terminal {
    /// Terminal time T, s.
    pub t_end: f64,
    /// Terminal speed ṡ1, m/s.
    pub s_d_end: f64,
    /// Terminal lateral offset d1, m.
    pub d_end: f64,
    /// `[i_T, i_v, i_d]`; the appended current value has index `n`.
    pub index: [u16; 3],
}

impl From<Terminal> for CandidateSpec {
    /// The baseline candidate: velocity keeping to `(ṡ1, 0)`.
    fn from(t: Terminal) -> Self {
        Self {
            t_end: t.t_end,
            longitudinal: Longitudinal::VelocityKeeping {
                s_d1: t.s_d_end,
                s_dd1: 0.0,
            },
            d_end: t.d_end,
            index: t.index,
        }
    }
}

/// What the baseline grid depends on in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineInputs {
    /// Current speed v, m/s (the peer bounds its speed range with the
    /// Cartesian speed).
    pub speed: f64,
    /// Current ṡ0, m/s (appended to the terminal speeds).
    pub s_d0: f64,
    /// Current d0, m (appended to the terminal offsets).
    pub d0: f64,
    /// Speed limit, m/s (the peer: `min(36, v_max_vehicle)`, and its
    /// velocity limit).
    pub v_limit: f64,
    /// Acceleration limit `a_max`, m/s².
    pub a_max: f64,
}

/// `n` evenly spaced values from `a` to `b` inclusive (`a` alone if `n = 1`).
fn linspace(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    let den = n.saturating_sub(1).max(1) as f64;
    (0..n).map(move |i| {
        if i + 1 == n && n > 1 {
            b
        } else {
            a + (b - a) * (i as f64 / den)
        }
    })
}

/// Linspace values followed by `extra`, exact repeats dropped (the peer
/// builds each axis as a Python set, `set(linspace) ∪ {current}`);
/// near-duplicates are kept.
fn axis(a: f64, b: f64, n: usize, extra: f64, out: &mut Vec<f64>) {
    out.clear();
    for v in linspace(a, b, n).chain(std::iter::once(extra)) {
        let repeat = out.contains(&v);
        if !repeat {
            out.push(v);
        }
    }
}

/// Reusable buffers of [`baseline_terminals_into`].
#[derive(Debug, Clone, Default)]
pub struct TerminalScratch {
    times: Vec<f64>,
    speeds: Vec<f64>,
    offsets: Vec<f64>,
}

/// The baseline's terminal grid, exactly as the peer (ALGORITHM.md §2a): the
/// full product, in this order (T outer, d inner),
/// $$ T \in \{t_{min} + k\,\Delta t_{T}\} \cup \{H\},\quad
///    \dot s_{1} \in \operatorname{linspace}(v_{min}, v_{max}, n) \cup \{\dot s_{0}\},\quad
///    d_{1} \in \operatorname{linspace}(d_{min}, d_{max}, n) \cup \{d_{0}\}, $$
/// $$ v_{min} = \max(0.001,\; v - a_{max} H),\qquad
///    v_{max} = \min(v + \tfrac{a_{max}}{6} H,\; v_{limit}), $$
/// with `H` the horizon and `n = 2^(level+1)+1` (see [`SamplingConfig`]).
/// The appended current values make near-duplicate endpoints; they are kept.
/// An exact repeat (bit-equal, e.g. `d0 = 0.0` on a symmetric lateral range)
/// is dropped, as the peer's set union does, so a cycle can have fewer than
/// `n_T (n+1)²` candidates.
///
/// # Errors
/// [`Error::InvalidConfig`] for an invalid config or a negative or
/// non-finite `a_max`/`v_limit`; [`Error::NonFinite`] for a non-finite state.
pub fn baseline_terminals(cfg: &SamplingConfig, inp: &BaselineInputs) -> Result<Vec<Terminal>> {
    let mut out = Vec::new();
    baseline_terminals_into(cfg, inp, &mut TerminalScratch::default(), &mut out)?;
    Ok(out)
}

/// [`baseline_terminals`] into `out` (cleared first), with reused buffers:
/// no allocation once `out` and `scratch` have held a grid of this size.
///
/// # Errors
/// As [`baseline_terminals`].
pub fn baseline_terminals_into(
    cfg: &SamplingConfig,
    inp: &BaselineInputs,
    scratch: &mut TerminalScratch,
    out: &mut Vec<Terminal>,
) -> Result<()> {
    out.clear();
    cfg.validate()?;
    finite(&[("speed", inp.speed), ("s_d0", inp.s_d0), ("d0", inp.d0)])?;
    if !(inp.a_max.is_finite() && inp.a_max >= 0.0) {
        return Err(invalid("a_max", inp.a_max, "finite and >= 0"));
    }
    if !(inp.v_limit.is_finite() && inp.v_limit > 0.0) {
        return Err(invalid("v_limit", inp.v_limit, "finite and > 0"));
    }
    let h = cfg.horizon;
    let v_min = (inp.speed - inp.a_max * h).max(0.001);
    let v_max = (inp.speed + inp.a_max / 6.0 * h).min(inp.v_limit);
    let n = cfg.points_per_axis();
    let TerminalScratch {
        times,
        speeds,
        offsets,
    } = scratch;
    cfg.terminal_times_into(times);
    axis(v_min, v_max, n, inp.s_d0, speeds);
    axis(cfg.d_min, cfg.d_max, n, inp.d0, offsets);
    out.reserve(times.len() * speeds.len() * offsets.len());
    for (it, &t_end) in times.iter().enumerate() {
        for (iv, &s_d_end) in speeds.iter().enumerate() {
            for (id, &d_end) in offsets.iter().enumerate() {
                out.push(Terminal {
                    t_end,
                    s_d_end,
                    d_end,
                    index: [it as u16, iv as u16, id as u16],
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn default_terminal_times_are_the_peers() {
        let t = SamplingConfig::default().terminal_times();
        let want = [1.1, 1.4, 1.7, 2.0, 2.3, 2.6, 2.9, 3.0];
        assert_eq!(t.len(), want.len());
        for (a, b) in t.iter().zip(want) {
            assert_relative_eq!(*a, b, epsilon = 1e-9);
        }
    }

    #[test]
    fn explicit_step_landing_on_the_horizon_is_not_repeated() {
        let cfg = SamplingConfig {
            t_min: 1.0,
            t_step: Some(0.5),
            ..SamplingConfig::default()
        };
        assert_eq!(cfg.terminal_times(), vec![1.0, 1.5, 2.0, 2.5, 3.0]);
    }

    #[test]
    fn speed_range_as_the_peer() {
        let cfg = SamplingConfig::default();
        let inp = BaselineInputs {
            speed: 5.0,
            s_d0: 4.9,
            d0: 0.3,
            v_limit: 6.0,
            a_max: 2.0,
        };
        let ts = baseline_terminals(&cfg, &inp).unwrap();
        let speeds: Vec<f64> = ts.iter().take(100).step_by(10).map(|t| t.s_d_end).collect();
        assert_relative_eq!(speeds[0], 0.001);
        assert_relative_eq!(speeds[8], 6.0);
        assert_relative_eq!(speeds[9], 4.9);
        assert_eq!(ts[9].index, [0, 0, 9]);
        assert_relative_eq!(ts[9].d_end, 0.3);
    }

    #[test]
    fn exact_repeat_of_current_offset_is_merged() {
        let cfg = SamplingConfig::default();
        let inp = BaselineInputs {
            speed: 1.0,
            s_d0: 1.0,
            d0: 0.0,
            v_limit: 2.0,
            a_max: 1.0,
        };
        assert_eq!(baseline_terminals(&cfg, &inp).unwrap().len(), 8 * 10 * 9);
    }

    #[test]
    fn invalid_config_is_refused() {
        let bad = SamplingConfig {
            d_max: -4.0,
            ..SamplingConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::InvalidConfig { name: "d_max", .. })
        ));
        let bad = SamplingConfig {
            level: 9,
            ..SamplingConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}
