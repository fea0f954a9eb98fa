//! The candidate batch: every candidate of a cycle sampled on the common time
//! grid, as a structure of arrays (one contiguous `f64` vector per quantity).

use amble_path::{CartesianState, FrenetState, FrenetStateLowSpeed};

/// The common time grid `t_k = k·dt`, `k = 0..=steps` (ALGORITHM.md §2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    /// Step, s.
    pub dt: f64,
    /// Number of steps N (`horizon = N·dt`); each row has `N + 1` samples.
    pub steps: usize,
}

impl Grid {
    /// Grid for a horizon: `N = round(horizon/dt)`.
    #[must_use]
    pub fn new(dt: f64, horizon: f64) -> Self {
        Self {
            dt,
            steps: (horizon / dt).round().max(1.0) as usize,
        }
    }

    /// Samples per row, `N + 1`.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.steps + 1
    }

    /// Horizon `N·dt`, s.
    #[must_use]
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

/// How the lateral motion of a candidate is parameterised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LateralMode {
    /// `d(s)`: a quintic in the longitudinal displacement (walking speed).
    LowSpeed,
    /// `d(t)`: a quintic in time.
    HighSpeed,
}

/// What a candidate was sampled from (one row of the batch).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CandidateMeta {
    /// Terminal time T of the polynomials, s (`T ≤ horizon`).
    pub t_end: f64,
    /// Terminal arc length `s(T)`, m.
    pub s_end: f64,
    /// Terminal longitudinal speed target `ṡ1`, m/s.
    pub s_d_end: f64,
    /// Terminal longitudinal acceleration target `s̈1`, m/s².
    pub s_dd_end: f64,
    /// Terminal lateral offset target `d1`, m.
    pub d_end: f64,
    /// Samples up to and including T (the un-padded part), `≤ N + 1`.
    pub valid_samples: usize,
    /// Indices of the sample in its generator's grid (T, speed or s, d);
    /// `u16::MAX` where a dimension does not apply.
    pub index: [u16; 3],
}

/// All candidates of one cycle, row-major: quantity `q` of candidate `c` at
/// step `k` is `q[c·(N+1) + k]`. Frenet quantities are time derivatives;
/// `d_p`, `d_pp` are lateral derivatives in `s` (low-speed form). Cartesian
/// quantities come from the exact conversion of `amble-path`.
///
/// Buffers are reused across cycles: [`clear`](Self::clear) keeps capacity.
#[derive(Debug, Clone, Default)]
pub struct CandidateBatch {
    /// Samples per row, `N + 1`.
    pub samples: usize,
    /// Grid step, s.
    pub dt: f64,
    /// Lateral parameterisation used for the Cartesian conversion.
    pub mode: Option<LateralMode>,
    /// Per candidate: what it was sampled from.
    pub meta: Vec<CandidateMeta>,
    /// Per candidate: the Frenet → Cartesian conversion succeeded at every
    /// sample (false where `1 − κr d ≤ 1e-6` or a value is not finite: the
    /// row's Cartesian values are then finite placeholders; also false for
    /// a row a time budget left unconverted
    /// ([`to_cartesian_while`](crate::to_cartesian_while)): its Cartesian
    /// values are then whatever the batch held before, and no check or
    /// cost may read them).
    pub converted: Vec<bool>,
    /// s, m.
    pub s: Vec<f64>,
    /// ṡ, m/s.
    pub s_d: Vec<f64>,
    /// s̈, m/s².
    pub s_dd: Vec<f64>,
    /// s⃛, m/s³.
    pub s_ddd: Vec<f64>,
    /// d, m.
    pub d: Vec<f64>,
    /// ḋ, m/s.
    pub d_d: Vec<f64>,
    /// d̈, m/s².
    pub d_dd: Vec<f64>,
    /// d⃛, m/s³.
    pub d_ddd: Vec<f64>,
    /// d′ = dd/ds.
    pub d_p: Vec<f64>,
    /// d″ = d²d/ds², 1/m.
    pub d_pp: Vec<f64>,
    /// x, m.
    pub x: Vec<f64>,
    /// y, m.
    pub y: Vec<f64>,
    /// Heading θ, rad.
    pub theta: Vec<f64>,
    /// Curvature κ, 1/m.
    pub kappa: Vec<f64>,
    /// Curvature rate κ̇ = Δκ/dt on the grid (the peer's form), 1/(m·s).
    pub kappa_dot: Vec<f64>,
    /// Speed v, m/s.
    pub v: Vec<f64>,
    /// Tangential acceleration a, m/s².
    pub a: Vec<f64>,
    /// Heading relative to the reference path, `θ − θr(s)` wrapped to
    /// `[−π, π]`, rad (written by the conversion; the corridor check turns
    /// the footprint into the path frame with it, without a path look-up).
    pub heading_offset: Vec<f64>,
}

impl CandidateBatch {
    /// Number of candidates.
    #[must_use]
    pub fn len(&self) -> usize {
        self.meta.len()
    }

    /// Whether the batch is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.meta.is_empty()
    }

    /// Range of candidate `c`'s samples in every per-sample vector.
    #[must_use]
    pub fn row(&self, c: usize) -> std::ops::Range<usize> {
        c * self.samples..(c + 1) * self.samples
    }

    /// Empties the batch, keeping its allocations.
    pub fn clear(&mut self) {
        self.meta.clear();
        self.converted.clear();
        for v in self.per_sample_mut() {
            v.clear();
        }
    }

    /// An empty batch with the room of [`reserve`](Self::reserve).
    #[must_use]
    pub fn with_capacity(n: usize, samples: usize) -> Self {
        let mut batch = Self::default();
        batch.reserve(n, samples);
        batch
    }

    /// Reserves room for `n` candidates of `samples` samples each, so that
    /// filling up to that size does not allocate; the room is written once
    /// (zeros, then truncated back), so that the first fill does not pay
    /// for faulting its pages in either (a planner's first cycle under a
    /// time budget).
    pub fn reserve(&mut self, n: usize, samples: usize) {
        self.meta.reserve(n);
        self.converted.reserve(n);
        for v in self.per_sample_mut() {
            v.reserve(n * samples);
            let len = v.len();
            v.resize(v.capacity(), 0.0);
            v.truncate(len);
        }
    }

    /// Resizes every buffer for `n` candidates of `samples` samples each
    /// (new values are 0; `meta` is left to the caller).
    pub fn resize(&mut self, n: usize, samples: usize) {
        self.samples = samples;
        self.converted.resize(n, false);
        for v in self.per_sample_mut() {
            v.resize(n * samples, 0.0);
        }
    }

    /// Time-form Frenet state of sample `i` (an index into a per-sample
    /// vector, e.g. from [`row`](Self::row)).
    #[must_use]
    pub fn frenet_at(&self, i: usize) -> FrenetState {
        FrenetState {
            s: self.s[i],
            s_d: self.s_d[i],
            s_dd: self.s_dd[i],
            d: self.d[i],
            d_d: self.d_d[i],
            d_dd: self.d_dd[i],
        }
    }

    /// Low-speed Frenet state (`d′`, `d″`) of sample `i`.
    #[must_use]
    pub fn low_speed_at(&self, i: usize) -> FrenetStateLowSpeed {
        FrenetStateLowSpeed {
            s: self.s[i],
            s_d: self.s_d[i],
            s_dd: self.s_dd[i],
            d: self.d[i],
            d_p: self.d_p[i],
            d_pp: self.d_pp[i],
        }
    }

    /// Cartesian state of sample `i`.
    #[must_use]
    pub fn cartesian_at(&self, i: usize) -> CartesianState {
        CartesianState {
            x: self.x[i],
            y: self.y[i],
            theta: self.theta[i],
            kappa: self.kappa[i],
            v: self.v[i],
            a: self.a[i],
        }
    }

    /// Every per-sample vector, for bulk operations.
    pub fn per_sample_mut(&mut self) -> [&mut Vec<f64>; 18] {
        [
            &mut self.s,
            &mut self.s_d,
            &mut self.s_dd,
            &mut self.s_ddd,
            &mut self.d,
            &mut self.d_d,
            &mut self.d_dd,
            &mut self.d_ddd,
            &mut self.d_p,
            &mut self.d_pp,
            &mut self.x,
            &mut self.y,
            &mut self.theta,
            &mut self.kappa,
            &mut self.kappa_dot,
            &mut self.v,
            &mut self.a,
            &mut self.heading_offset,
        ]
    }
}
