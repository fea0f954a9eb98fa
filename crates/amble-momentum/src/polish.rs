//! Polishing one candidate with the inequality constraints: the same
//! objective as a sparse QP in `(ξ_0..ξ_N, u_0..u_{N−1})`, solved by clarabel.
//! A failed solve keeps the candidate and reports the status.

use amble_sampling::{CandidateBatch, LateralMode};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus as ClarabelStatus, SupportedConeT,
};

use crate::config::LowSpeedLateral;
use crate::env::Environment;
use crate::error::{Error, Result};
use crate::inputs::{SharedInputs, TerminalTarget, Trajectory, check_batch};
use crate::model::Axis;
use crate::objective::{ObjectiveTerms, Problem, Weights};
use crate::refine::Refiner;

/// Kinematic limits of the polish QP: the admissible region `R(t)` of the
/// output `y = Cξ + Du` (paper eq. 7). An infinite limit is not imposed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolishLimits {
    /// `v_max`: `0 ≤ ṡ_k ≤ v_max`, m/s.
    pub v_max: f64,
    /// `a_max`: `|s̈_k| ≤ a_max`, m/s².
    pub a_max: f64,
    /// `|s⃛| = |u_s,k| ≤ j_max_long`, m/s³.
    pub j_max_long: f64,
    /// `|d⃛| = |u_d,k| ≤ j_max_lat`, m/s³.
    pub j_max_lat: f64,
}

/// Outcome of a polish QP, mirroring clarabel's `SolverStatus`, plus
/// [`SetupFailed`](Self::SetupFailed) for a problem clarabel refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum SolverStatus {
    /// Not solved (the solver did not run).
    Unsolved,
    /// Solved to full accuracy.
    Solved,
    /// Solved to reduced accuracy (the candidate is kept unpolished).
    AlmostSolved,
    /// Certificate of primal infeasibility: the limits cannot all hold.
    PrimalInfeasible,
    /// Certificate of dual infeasibility (unbounded objective).
    DualInfeasible,
    /// Primal infeasible, reduced accuracy.
    AlmostPrimalInfeasible,
    /// Dual infeasible, reduced accuracy.
    AlmostDualInfeasible,
    /// Iteration cap reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// Numerical error in the interior-point iteration.
    NumericalError,
    /// No progress.
    InsufficientProgress,
    /// Stopped by a callback.
    CallbackTerminated,
    /// The QP data were rejected before solving (non-finite data, settings).
    SetupFailed,
}

impl SolverStatus {
    /// Whether the polished trajectory was accepted.
    #[must_use]
    pub fn is_solved(self) -> bool {
        self == Self::Solved
    }

    /// Whether the solver proved (or nearly proved) infeasibility.
    #[must_use]
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            Self::PrimalInfeasible
                | Self::DualInfeasible
                | Self::AlmostPrimalInfeasible
                | Self::AlmostDualInfeasible
        )
    }
}

impl From<ClarabelStatus> for SolverStatus {
    fn from(s: ClarabelStatus) -> Self {
        match s {
            ClarabelStatus::Unsolved => Self::Unsolved,
            ClarabelStatus::Solved => Self::Solved,
            ClarabelStatus::PrimalInfeasible => Self::PrimalInfeasible,
            ClarabelStatus::DualInfeasible => Self::DualInfeasible,
            ClarabelStatus::AlmostSolved => Self::AlmostSolved,
            ClarabelStatus::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            ClarabelStatus::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            ClarabelStatus::MaxIterations => Self::MaxIterations,
            ClarabelStatus::MaxTime => Self::MaxTime,
            ClarabelStatus::NumericalError => Self::NumericalError,
            ClarabelStatus::InsufficientProgress => Self::InsufficientProgress,
            ClarabelStatus::CallbackTerminated => Self::CallbackTerminated,
        }
    }
}

/// What [`Refiner::polish`] did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PolishResult {
    /// Status of the last QP solved (the first one that failed, if any).
    pub status: SolverStatus,
    /// Interior-point iterations, summed over the polish passes.
    pub iterations: u32,
    /// `J` and its terms at the candidate's row after polishing (the
    /// polished plan if [`Solved`](SolverStatus::Solved), else unchanged).
    pub terms: ObjectiveTerms,
}

impl Refiner {
    /// Polishes candidate `c` of `batch` (paper eq. (mto_u_opt) with the
    /// admissible region of eq. 7): the objective of
    /// [`refine_batch`](Self::refine_batch), relinearised at the current row,
    /// as the sparse QP
    ///
    /// $$
    /// \min_{z} \tfrac12 z^\top P z + q^\top z \ \text{s.t.}\
    /// \xi_0 = \xi_0^{given},\ \xi_{k+1} = A\xi_k + B u_k,\
    /// 0 \le \dot s_k \le v_{max},\ |\ddot s_k| \le a_{max},\
    /// |u_{s,k}| \le j_{lon},\ |u_{d,k}| \le j_{lat},\
    /// d_{lo}(s_k) \le d_k \le d_{hi}(s_k)
    /// $$
    ///
    /// (`k ≥ 1` for states, `k ≥ 0` for jerks; `P` diagonal; the corridor
    /// bounds `env.d_bounds` at the row's `s_k`), solved with clarabel
    /// (`verbose(false)`), scaled by `1/m`. The row is overwritten only if
    /// every pass is [`Solved`](SolverStatus::Solved); it is then the exact
    /// forward simulation of the solved jerks from `ξ_0`. The pull term uses
    /// the sampled polynomial kept by the last refinement of this batch shape
    /// (the row itself if there is none). Never panics on solver failure.
    /// With [`LowSpeedLateral::KeepPath`] on a low-speed batch no QP is
    /// solved (it would re-time the kept path `d(s)` as `d(t)`): the row is
    /// left as refined and the status is [`Unsolved`](SolverStatus::Unsolved).
    ///
    /// # Errors
    /// Only for unusable inputs: [`Error::NoSuchCandidate`],
    /// [`Error::ShapeMismatch`], [`Error::InvalidGrid`],
    /// [`Error::InvalidParameter`] (a NaN or negative limit),
    /// [`Error::NonFinite`] (`σ²`).
    pub fn polish<E: Environment + ?Sized>(
        &mut self,
        batch: &mut CandidateBatch,
        c: usize,
        target: &TerminalTarget,
        shared: &SharedInputs,
        env: &E,
        limits: &PolishLimits,
    ) -> Result<PolishResult> {
        let n1 = check_batch(batch, shared)?;
        if c >= batch.len() {
            return Err(Error::NoSuchCandidate {
                index: c,
                len: batch.len(),
            });
        }
        for (name, value) in [
            ("v_max", limits.v_max),
            ("a_max", limits.a_max),
            ("j_max_long", limits.j_max_long),
            ("j_max_lat", limits.j_max_lat),
        ] {
            if value.is_nan() || value < 0.0 {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    expected: "≥ 0 (may be +inf)",
                });
            }
        }
        let sigma2: Vec<f64> = (0..n1).map(|k| env.sigma2(k)).collect();
        if let Some(&v) = sigma2.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(Error::NonFinite {
                what: "sigma2",
                value: v,
            });
        }
        let dt = batch.dt;
        let problem = Problem {
            w: Weights::new(self.config(), shared.mass()),
            dt,
            shared,
            sigma2: &sigma2,
            env,
        };
        let (ps, pd): (Vec<f64>, Vec<f64>) = match self.sampled(c, n1) {
            Some((s, d)) => (s.to_vec(), d.to_vec()),
            None => {
                let r = batch.row(c);
                (batch.s[r.clone()].to_vec(), batch.d[r].to_vec())
            }
        };
        let mut iterate = Trajectory::from_row(batch, c);
        let mut status = SolverStatus::Solved;
        let mut iterations = 0;
        // the QP re-times the lateral motion as d(t): with the sampled path
        // d(s) kept, the row stays as refined
        let keep_path = self.config().low_speed_lateral == LowSpeedLateral::KeepPath
            && batch.mode == Some(LateralMode::LowSpeed);
        if keep_path {
            status = SolverStatus::Unsolved;
        }
        for _ in 0..if keep_path {
            0
        } else {
            self.config().polish_passes
        } {
            let (st, it, jerk) = solve_qp(
                &problem,
                target,
                &ps,
                &pd,
                &iterate,
                limits,
                self.config().polish_max_iter,
            );
            iterations += it;
            status = st;
            match jerk {
                Some(jerk) if st.is_solved() => {
                    iterate = Trajectory::from_jerk(*shared.xi0(), &jerk, dt)
                }
                _ => break,
            }
        }
        if status.is_solved() {
            iterate.write_row(batch, c);
        }
        let row = Trajectory::from_row(batch, c);
        let (xs, xd) = row.stacked();
        let us: Vec<f64> = row.jerk.iter().map(|u| u[0]).collect();
        let ud: Vec<f64> = row.jerk.iter().map(|u| u[1]).collect();
        let terms = problem.terms(target, &ps, &pd, &xs, &xd, &us, &ud);
        Ok(PolishResult {
            status,
            iterations,
            terms,
        })
    }
}

/// One QP linearised at `iterate`; returns the status, the iterations and,
/// if solved, the jerks.
fn solve_qp<E: Environment + ?Sized>(
    problem: &Problem<'_, E>,
    target: &TerminalTarget,
    ps: &[f64],
    pd: &[f64],
    iterate: &Trajectory,
    limits: &PolishLimits,
    max_iter: u32,
) -> (SolverStatus, u32, Option<Vec<[f64; 2]>>) {
    let n1 = iterate.states.len();
    let n = n1 - 1;
    let nx = 6 * n1;
    let nz = nx + 2 * n;
    let xi = |k: usize, comp: usize| 6 * k + comp;
    let ui = |k: usize, ax: usize| nx + 2 * k + ax;
    let scale = 1.0 / problem.shared.mass();

    // Objective: diagonal P, linear q (both ÷ m).
    let hess = problem.hessian();
    let (xs, xd) = iterate.stacked();
    let (mut qs, mut qd) = (vec![0.0; 3 * n1], vec![0.0; 3 * n1]);
    problem.linear(target, ps, pd, &xs, &xd, &mut qs, &mut qd);
    let mut p_diag = vec![0.0; nz];
    let mut q = vec![0.0; nz];
    for k in 0..n1 {
        for i in 0..3 {
            p_diag[xi(k, i)] = hess.qs[3 * k + i] * scale;
            p_diag[xi(k, 3 + i)] = hess.qd[3 * k + i] * scale;
            q[xi(k, i)] = qs[3 * k + i] * scale;
            q[xi(k, 3 + i)] = qd[3 * k + i] * scale;
        }
    }
    for k in 0..n {
        p_diag[ui(k, 0)] = hess.r * scale;
        p_diag[ui(k, 1)] = hess.r * scale;
    }

    // Constraints A z + s = b: equalities first (zero cone), then A z ≤ b.
    let (mut rows, mut cols, mut vals, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut push = |entries: &[(usize, f64)], rhs: f64| {
        let r = b.len();
        for &(col, v) in entries {
            rows.push(r);
            cols.push(col);
            vals.push(v);
        }
        b.push(rhs);
    };
    let x0 = problem.shared.xi0();
    for (i, v) in [x0.s, x0.s_d, x0.s_dd, x0.d, x0.d_d, x0.d_dd]
        .into_iter()
        .enumerate()
    {
        push(&[(xi(0, i), 1.0)], v);
    }
    let axis = Axis::new(problem.dt);
    for k in 0..n {
        for ax in 0..2 {
            for i in 0..3 {
                let mut e = vec![(xi(k + 1, 3 * ax + i), 1.0), (ui(k, ax), -axis.b[i])];
                for j in 0..3 {
                    if axis.a[i][j] != 0.0 {
                        e.push((xi(k, 3 * ax + j), -axis.a[i][j]));
                    }
                }
                push(&e, 0.0);
            }
        }
    }
    let n_eq = 6 * n1;
    let mut upper = |col: usize, sign: f64, bound: f64| {
        if bound.is_finite() {
            push(&[(col, sign)], bound);
        }
    };
    for k in 1..n1 {
        upper(xi(k, 1), 1.0, limits.v_max);
        upper(xi(k, 1), -1.0, 0.0);
        upper(xi(k, 2), 1.0, limits.a_max);
        upper(xi(k, 2), -1.0, limits.a_max);
        let (lo, hi) = problem.env.d_bounds(iterate.states[k].s);
        upper(xi(k, 3), 1.0, hi);
        upper(xi(k, 3), -1.0, -lo);
    }
    for k in 0..n {
        upper(ui(k, 0), 1.0, limits.j_max_long);
        upper(ui(k, 0), -1.0, limits.j_max_long);
        upper(ui(k, 1), 1.0, limits.j_max_lat);
        upper(ui(k, 1), -1.0, limits.j_max_lat);
    }
    let m = b.len();
    if !(p_diag
        .iter()
        .chain(&q)
        .chain(&vals)
        .chain(&b)
        .all(|v| v.is_finite()))
    {
        return (SolverStatus::SetupFailed, 0, None);
    }
    let (p_rows, p_vals): (Vec<usize>, Vec<f64>) = p_diag
        .iter()
        .enumerate()
        .filter(|(_, v)| **v != 0.0)
        .map(|(i, v)| (i, *v))
        .unzip();
    let p = CscMatrix::new_from_triplets(nz, nz, p_rows.clone(), p_rows, p_vals);
    let a = CscMatrix::new_from_triplets(m, nz, rows, cols, vals);
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(m - n_eq),
    ];
    let Ok(settings) = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        .build()
    else {
        return (SolverStatus::SetupFailed, 0, None);
    };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings) else {
        return (SolverStatus::SetupFailed, 0, None);
    };
    solver.solve();
    let status = SolverStatus::from(solver.solution.status);
    let iterations = solver.solution.iterations;
    let jerk = status.is_solved().then(|| {
        (0..n)
            .map(|k| [solver.solution.x[ui(k, 0)], solver.solution.x[ui(k, 1)]])
            .collect()
    });
    (status, iterations, jerk)
}
