//! Inputs of one refinement: what all candidates share (`ξ_0`, `v̄`, `m`),
//! what each has on its own (terminal targets), and a plain trajectory type.

use amble_path::FrenetState;
use amble_sampling::CandidateBatch;

use crate::error::{Error, Result};
use crate::model::Axis;

/// Below this longitudinal speed (m/s) the lateral derivatives in `s` are held
/// at zero (`d′ = d″ = 0`): the low-speed guard of ALGORITHM.md §3.
pub const SPEED_EPS: f64 = 1e-3;

/// What every candidate of a cycle shares: the initial state `ξ_0`, the
/// velocity `v̄_k` of the previously committed plan at the same absolute
/// times (the local motion frame of the kinetic term) and the mass `m`.
///
/// # References
/// Paper §III-A (momentum consistency across segments), eq.
/// (mto_lagrangian_compact); ALGORITHM.md §3 "Decision (local motion frame)".
#[derive(Debug, Clone, PartialEq)]
pub struct SharedInputs {
    xi0: FrenetState,
    v_bar: Vec<[f64; 2]>,
    mass: f64,
    /// `ū_0 = [s⃛̄_0, d⃛̄_0]`: the previous plan's jerk at `t_0`, if any.
    u_bar0: Option<[f64; 2]>,
}

impl SharedInputs {
    /// `xi0`: state at `t_0` (the previous plan at `t_0`), which every refined
    /// plan starts at exactly; `v_bar`: `[ṡ̄_k, ḋ̄_k]` for `k = 0..=N` (m/s);
    /// `mass`: device (plus user) mass `m`, kg.
    ///
    /// # Errors
    /// [`Error::InvalidMass`], [`Error::NonFinite`] for a NaN or infinite
    /// state or velocity, [`Error::ShapeMismatch`] for fewer than 2 samples.
    pub fn new(xi0: FrenetState, v_bar: Vec<[f64; 2]>, mass: f64) -> Result<Self> {
        Self::check(&xi0, &v_bar, mass)?;
        Ok(Self {
            xi0,
            v_bar,
            mass,
            u_bar0: None,
        })
    }

    /// [`new`](Self::new) in place: the same checks, `v_bar` refilled from
    /// `v_bar` into the existing buffer (no allocation once it has held as
    /// many samples). On an error `self` holds the rejected values.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn reset(
        &mut self,
        xi0: FrenetState,
        v_bar: impl IntoIterator<Item = [f64; 2]>,
        mass: f64,
    ) -> Result<()> {
        self.xi0 = xi0;
        self.mass = mass;
        self.u_bar0 = None;
        self.v_bar.clear();
        self.v_bar.extend(v_bar);
        Self::check(&self.xi0, &self.v_bar, mass)
    }

    fn check(xi0: &FrenetState, v_bar: &[[f64; 2]], mass: f64) -> Result<()> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(Error::InvalidMass { value: mass });
        }
        for (what, value) in [
            ("xi0.s", xi0.s),
            ("xi0.s_d", xi0.s_d),
            ("xi0.s_dd", xi0.s_dd),
            ("xi0.d", xi0.d),
            ("xi0.d_d", xi0.d_d),
            ("xi0.d_dd", xi0.d_dd),
        ] {
            if !value.is_finite() {
                return Err(Error::NonFinite { what, value });
            }
        }
        if v_bar.len() < 2 {
            return Err(Error::ShapeMismatch {
                what: "v_bar",
                expected: 2,
                found: v_bar.len(),
            });
        }
        if let Some(v) = v_bar.iter().flatten().find(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "v_bar",
                value: *v,
            });
        }
        Ok(())
    }

    /// The first cycle (or after an emergency): `v̄_k` = the current velocity.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn holding_velocity(xi0: FrenetState, samples: usize, mass: f64) -> Result<Self> {
        Self::new(xi0, vec![[xi0.s_d, xi0.d_d]; samples], mass)
    }

    /// `ξ_0`.
    #[must_use]
    pub fn xi0(&self) -> &FrenetState {
        &self.xi0
    }

    /// `v̄_k`, `k = 0..=N`, m/s.
    #[must_use]
    pub fn v_bar(&self) -> &[[f64; 2]] {
        &self.v_bar
    }

    /// `m`, kg.
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Sets `ū_0`, the previous plan's jerk `[s⃛, d⃛]` at `t_0` (m/s³), that
    /// the jerk-continuity term pulls the first jerk of every refined plan
    /// toward ([`MomentumConfig::jerk_continuity`](crate::MomentumConfig::jerk_continuity));
    /// `None` (the default, and after every [`reset`](Self::reset)) or a
    /// non-finite value switches the term off.
    pub fn set_previous_jerk(&mut self, jerk: Option<[f64; 2]>) {
        self.u_bar0 = jerk.filter(|j| j.iter().all(|v| v.is_finite()));
    }

    /// `ū_0`, if set.
    #[must_use]
    pub fn previous_jerk(&self) -> Option<[f64; 2]> {
        self.u_bar0
    }

    pub(crate) fn x0_axes(&self) -> ([f64; 3], [f64; 3]) {
        let x = &self.xi0;
        ([x.s, x.s_d, x.s_dd], [x.d, x.d_d, x.d_dd])
    }
}

/// One candidate's terminal targets at the end of the common horizon
/// `t_N = N·dt`: position `(s1, d1)`, rates `η1 = [ṡ1, s̈1, ḋ1, d̈1]` (the
/// regulated terminal state of ALGORITHM.md §2b item 4) and the reference
/// `η_ref` of its horizon, against which `R_ep` is measured.
///
/// For a candidate with `T < N·dt`, the targets are its padded continuation
/// at `t_N` (what [`from_row`](Self::from_row) reads), so every candidate is
/// scored over the same N steps and the Hessian stays candidate-independent.
///
/// # References
/// Paper eq. (endpoint_reg_energy), (mto_obj).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TerminalTarget {
    /// `s1`, m.
    pub s1: f64,
    /// `d1`, m.
    pub d1: f64,
    /// `η1 = [ṡ1, s̈1, ḋ1, d̈1]` (m/s, m/s², m/s, m/s²).
    pub eta1: [f64; 4],
    /// `η_ref`, same units.
    pub eta_ref: [f64; 4],
}

impl TerminalTarget {
    /// Targets from the last sample of candidate `c`'s (sampled) row, with the
    /// reference `eta_ref` of its horizon. Call before refining the row.
    ///
    /// # Panics
    /// If `c` is out of range or the batch has no samples.
    #[must_use]
    pub fn from_row(batch: &CandidateBatch, c: usize, eta_ref: [f64; 4]) -> Self {
        let i = batch.row(c).end - 1;
        Self {
            s1: batch.s[i],
            d1: batch.d[i],
            eta1: [batch.s_d[i], batch.s_dd[i], batch.d_d[i], batch.d_dd[i]],
            eta_ref,
        }
    }
}

/// A trajectory on the grid: states `ξ_k`, `k = 0..=N`, and piecewise
/// constant jerks `u_k = [s⃛_k, d⃛_k]` on `[t_k, t_{k+1})`, `k = 0..N`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Step `dt`, s.
    pub dt: f64,
    /// `ξ_k`, `N + 1` of them.
    pub states: Vec<FrenetState>,
    /// `u_k`, `N` of them, m/s³.
    pub jerk: Vec<[f64; 2]>,
}

impl Trajectory {
    /// Simulates the exact discrete model (eq. 7) from `xi0`.
    #[must_use]
    pub fn from_jerk(xi0: FrenetState, jerk: &[[f64; 2]], dt: f64) -> Self {
        let axis = Axis::new(dt);
        let mut xs = [xi0.s, xi0.s_d, xi0.s_dd];
        let mut xd = [xi0.d, xi0.d_d, xi0.d_dd];
        let mut states = Vec::with_capacity(jerk.len() + 1);
        states.push(xi0);
        for u in jerk {
            xs = axis.step(xs, u[0]);
            xd = axis.step(xd, u[1]);
            states.push(FrenetState {
                s: xs[0],
                s_d: xs[1],
                s_dd: xs[2],
                d: xd[0],
                d_d: xd[1],
                d_dd: xd[2],
            });
        }
        Self {
            dt,
            states,
            jerk: jerk.to_vec(),
        }
    }

    /// Candidate `c`'s row as a trajectory (jerks `s_ddd[k]`, `d_ddd[k]`,
    /// `k < N`).
    ///
    /// # Panics
    /// If `c` is out of range.
    #[must_use]
    pub fn from_row(batch: &CandidateBatch, c: usize) -> Self {
        let r = batch.row(c);
        let states = r
            .clone()
            .map(|i| FrenetState {
                s: batch.s[i],
                s_d: batch.s_d[i],
                s_dd: batch.s_dd[i],
                d: batch.d[i],
                d_d: batch.d_d[i],
                d_dd: batch.d_dd[i],
            })
            .collect();
        let jerk = r
            .take(batch.samples - 1)
            .map(|i| [batch.s_ddd[i], batch.d_ddd[i]])
            .collect();
        Self {
            dt: batch.dt,
            states,
            jerk,
        }
    }

    /// Writes the trajectory into candidate `c`'s row (see
    /// [`write_row`](crate::write_row)).
    ///
    /// # Panics
    /// If `c` is out of range or the lengths differ from the batch's.
    pub fn write_row(&self, batch: &mut CandidateBatch, c: usize) {
        let (xs, xd) = self.stacked();
        let us: Vec<f64> = self.jerk.iter().map(|u| u[0]).collect();
        let ud: Vec<f64> = self.jerk.iter().map(|u| u[1]).collect();
        write_row(batch, c, &xs, &xd, &us, &ud);
    }

    /// The inverse of [`stacked`](Self::stacked): states from per axis
    /// stacked `[p_k, ṗ_k, p̈_k]` and jerks per axis.
    pub(crate) fn from_stacked(dt: f64, [xs, xd]: [&[f64]; 2], [us, ud]: [&[f64]; 2]) -> Self {
        let states = xs
            .chunks_exact(3)
            .zip(xd.chunks_exact(3))
            .map(|(a, b)| FrenetState {
                s: a[0],
                s_d: a[1],
                s_dd: a[2],
                d: b[0],
                d_d: b[1],
                d_dd: b[2],
            })
            .collect();
        let jerk = us.iter().zip(ud).map(|(a, b)| [*a, *b]).collect();
        Self { dt, states, jerk }
    }

    /// Per axis stacked states `[p_0, ṗ_0, p̈_0, p_1, …]`.
    pub(crate) fn stacked(&self) -> (Vec<f64>, Vec<f64>) {
        let mut xs = Vec::with_capacity(3 * self.states.len());
        let mut xd = Vec::with_capacity(3 * self.states.len());
        for x in &self.states {
            xs.extend([x.s, x.s_d, x.s_dd]);
            xd.extend([x.d, x.d_d, x.d_dd]);
        }
        (xs, xd)
    }
}

/// Writes a trajectory given per axis as stacked states `xs`, `xd`
/// (`[p_k, ṗ_k, p̈_k]`, `k = 0..=N`) and jerks `us`, `ud` (`k = 0..N`) into
/// candidate `c`'s row: `s, s_d, s_dd, s_ddd, d, d_d, d_dd, d_ddd` (the jerk
/// at `k = N` holds `u_{N−1}`), and the low-speed form
/// `d′ = ḋ/ṡ`, `d″ = (d̈ − d′ s̈)/ṡ²`, held at 0 where `ṡ < SPEED_EPS`.
/// The Cartesian columns are left as they were: convert again afterwards.
///
/// # Panics
/// If `c` is out of range or a length differs from the batch's.
pub fn write_row(
    batch: &mut CandidateBatch,
    c: usize,
    xs: &[f64],
    xd: &[f64],
    us: &[f64],
    ud: &[f64],
) {
    let n1 = batch.samples;
    assert!(
        xs.len() == 3 * n1 && xd.len() == 3 * n1,
        "state length != 3·samples"
    );
    assert!(
        us.len() + 1 == n1 && ud.len() + 1 == n1,
        "jerk length != samples − 1"
    );
    let base = batch.row(c).start;
    for k in 0..n1 {
        let i = base + k;
        let (s_d, s_dd) = (xs[3 * k + 1], xs[3 * k + 2]);
        let (d_d, d_dd) = (xd[3 * k + 1], xd[3 * k + 2]);
        batch.s[i] = xs[3 * k];
        batch.s_d[i] = s_d;
        batch.s_dd[i] = s_dd;
        batch.s_ddd[i] = us[k.min(n1 - 2)];
        batch.d[i] = xd[3 * k];
        batch.d_d[i] = d_d;
        batch.d_dd[i] = d_dd;
        batch.d_ddd[i] = ud[k.min(n1 - 2)];
        if s_d < SPEED_EPS {
            batch.d_p[i] = 0.0;
            batch.d_pp[i] = 0.0;
        } else {
            let d_p = d_d / s_d;
            batch.d_p[i] = d_p;
            batch.d_pp[i] = (d_dd - d_p * s_dd) / (s_d * s_d);
        }
    }
}

/// Checks that the batch is usable with `shared` and returns `N + 1`.
pub(crate) fn check_batch(batch: &CandidateBatch, shared: &SharedInputs) -> Result<usize> {
    let n1 = batch.samples;
    if !(batch.dt.is_finite() && batch.dt > 0.0) || n1 < 2 {
        return Err(Error::InvalidGrid {
            dt: batch.dt,
            samples: n1,
        });
    }
    if shared.v_bar.len() != n1 {
        return Err(Error::ShapeMismatch {
            what: "v_bar",
            expected: n1,
            found: shared.v_bar.len(),
        });
    }
    let want = batch.len() * n1;
    for (what, len) in [
        ("s", batch.s.len()),
        ("s_d", batch.s_d.len()),
        ("s_dd", batch.s_dd.len()),
        ("s_ddd", batch.s_ddd.len()),
        ("d", batch.d.len()),
        ("d_d", batch.d_d.len()),
        ("d_dd", batch.d_dd.len()),
        ("d_ddd", batch.d_ddd.len()),
        ("d_p", batch.d_p.len()),
        ("d_pp", batch.d_pp.len()),
    ] {
        if len < want {
            return Err(Error::ShapeMismatch {
                what,
                expected: want,
                found: len,
            });
        }
    }
    Ok(n1)
}
