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
use crate::inputs::{SharedInputs, TerminalTarget, Trajectory, check_batch, write_row};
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

impl SolverStatus {
    /// The variant's name (`"Solved"`, `"PrimalInfeasible"`, …), as its
    /// `Debug` form, without allocating.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Unsolved => "Unsolved",
            Self::Solved => "Solved",
            Self::AlmostSolved => "AlmostSolved",
            Self::PrimalInfeasible => "PrimalInfeasible",
            Self::DualInfeasible => "DualInfeasible",
            Self::AlmostPrimalInfeasible => "AlmostPrimalInfeasible",
            Self::AlmostDualInfeasible => "AlmostDualInfeasible",
            Self::MaxIterations => "MaxIterations",
            Self::MaxTime => "MaxTime",
            Self::NumericalError => "NumericalError",
            Self::InsufficientProgress => "InsufficientProgress",
            Self::CallbackTerminated => "CallbackTerminated",
            Self::SetupFailed => "SetupFailed",
        }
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
    /// Passes solved by clarabel. A pass whose unconstrained minimiser
    /// already satisfies every limit takes that minimiser (it is the QP's
    /// unique solution) without a QP solve.
    pub qp_solves: u32,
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
        check_batch(batch, shared)?;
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
        let mut ws = std::mem::take(&mut self.polish_scratch);
        let result = self.polish_with(&mut ws, batch, c, target, shared, env, limits, false);
        self.polish_scratch = ws;
        result
    }

    /// [`polish`](Self::polish) with its buffers in `ws`, once the inputs
    /// are checked; `force_qp` solves every pass with clarabel even where
    /// the unconstrained step is admissible (the reference in tests).
    #[expect(clippy::too_many_arguments, reason = "polish's inputs, passed through")]
    pub(crate) fn polish_with<E: Environment + ?Sized>(
        &mut self,
        ws: &mut PolishScratch,
        batch: &mut CandidateBatch,
        c: usize,
        target: &TerminalTarget,
        shared: &SharedInputs,
        env: &E,
        limits: &PolishLimits,
        force_qp: bool,
    ) -> Result<PolishResult> {
        let n1 = batch.samples;
        ws.sigma2.clear();
        ws.sigma2.extend((0..n1).map(|k| env.sigma2(k)));
        if let Some(&v) = ws.sigma2.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(Error::NonFinite {
                what: "sigma2",
                value: v,
            });
        }
        let PolishScratch {
            sigma2,
            ps,
            pd,
            xs,
            xd,
            us,
            ud,
            next_xs,
            next_xd,
            next_us,
            next_ud,
            b_s,
            b_d,
        } = ws;
        let dt = batch.dt;
        let problem = Problem {
            w: Weights::new(self.config(), shared.mass()),
            dt,
            shared,
            sigma2,
            env,
        };
        ps.clear();
        pd.clear();
        match self.sampled(c, n1) {
            Some((s, d)) => {
                ps.extend_from_slice(s);
                pd.extend_from_slice(d);
            }
            None => {
                let r = batch.row(c);
                ps.extend_from_slice(&batch.s[r.clone()]);
                pd.extend_from_slice(&batch.d[r]);
            }
        }
        read_row(batch, c, [xs, xd], [us, ud]);
        let mut status = SolverStatus::Solved;
        let mut iterations = 0;
        let mut qp_solves = 0;
        // the QP re-times the lateral motion as d(t): with the sampled path
        // d(s) kept, the row stays as refined
        let keep_path = self.config().low_speed_lateral == LowSpeedLateral::KeepPath
            && batch.mode == Some(LateralMode::LowSpeed);
        let passes = if keep_path {
            status = SolverStatus::Unsolved;
            0
        } else {
            self.config().polish_passes
        };
        for _ in 0..passes {
            // The QP is strictly convex; where the minimiser of its
            // objective without the inequalities satisfies them all, it is
            // the QP's solution, and clarabel is not needed.
            if !force_qp {
                self.unconstrained_step(
                    &problem,
                    target,
                    [ps, pd],
                    [xs, xd],
                    [&mut *next_xs, &mut *next_xd],
                    [&mut *next_us, &mut *next_ud],
                    [&mut *b_s, &mut *b_d],
                )?;
                if admissible(env, limits, [xs, next_xs, next_xd], [next_us, next_ud]) {
                    std::mem::swap(xs, next_xs);
                    std::mem::swap(xd, next_xd);
                    std::mem::swap(us, next_us);
                    std::mem::swap(ud, next_ud);
                    continue;
                }
            }
            let iterate = Trajectory::from_stacked(dt, [xs, xd], [us, ud]);
            let (st, it, jerk) = solve_qp(
                &problem,
                target,
                ps,
                pd,
                &iterate,
                limits,
                self.config().polish_max_iter,
            );
            qp_solves += 1;
            iterations += it;
            status = st;
            match jerk {
                Some(jerk) if st.is_solved() => {
                    let next = Trajectory::from_jerk(*shared.xi0(), &jerk, dt);
                    let (s, d) = next.stacked();
                    (*xs, *xd) = (s, d);
                    us.clear();
                    us.extend(jerk.iter().map(|u| u[0]));
                    ud.clear();
                    ud.extend(jerk.iter().map(|u| u[1]));
                }
                _ => break,
            }
        }
        if status.is_solved() && passes > 0 {
            write_row(batch, c, xs, xd, us, ud);
        }
        read_row(batch, c, [xs, xd], [us, ud]);
        let terms = problem.terms(target, ps, pd, xs, xd, us, ud, None);
        Ok(PolishResult {
            status,
            iterations,
            qp_solves,
            terms,
        })
    }
}

/// Buffers of one [`Refiner::polish`] (one candidate's rows), reused.
#[derive(Debug, Clone, Default)]
pub(crate) struct PolishScratch {
    sigma2: Vec<f64>,
    /// The sampled positions (pull term).
    ps: Vec<f64>,
    pd: Vec<f64>,
    /// The iterate: stacked states per axis and jerks.
    xs: Vec<f64>,
    xd: Vec<f64>,
    us: Vec<f64>,
    ud: Vec<f64>,
    /// The unconstrained step from the iterate.
    next_xs: Vec<f64>,
    next_xd: Vec<f64>,
    next_us: Vec<f64>,
    next_ud: Vec<f64>,
    /// Linear terms of one column.
    b_s: Vec<f64>,
    b_d: Vec<f64>,
}

/// Candidate `c`'s row as stacked states per axis and its `N` jerks.
fn read_row(
    batch: &CandidateBatch,
    c: usize,
    [xs, xd]: [&mut Vec<f64>; 2],
    [us, ud]: [&mut Vec<f64>; 2],
) {
    let r = batch.row(c);
    for v in [&mut *xs, &mut *xd, &mut *us, &mut *ud] {
        v.clear();
    }
    for i in r.clone() {
        xs.extend([batch.s[i], batch.s_d[i], batch.s_dd[i]]);
        xd.extend([batch.d[i], batch.d_d[i], batch.d_dd[i]]);
    }
    for i in r.take(batch.samples - 1) {
        us.push(batch.s_ddd[i]);
        ud.push(batch.d_ddd[i]);
    }
}

/// Whether the trajectory `(xs, xd, us, ud)` satisfies every inequality of
/// the polish QP linearised at the iterate whose longitudinal states are
/// `lin_s` (the corridor bounds are taken at the iterate's `s_k`, as the QP
/// takes them): the same rows, with the same treatment of infinite limits.
fn admissible<E: Environment + ?Sized>(
    env: &E,
    limits: &PolishLimits,
    [lin_s, xs, xd]: [&[f64]; 3],
    [us, ud]: [&[f64]; 2],
) -> bool {
    let within = |x: f64, lo: f64, hi: f64| {
        (!lo.is_finite() || x >= lo) && (!hi.is_finite() || x <= hi) && x.is_finite()
    };
    let n1 = xs.len() / 3;
    (1..n1).all(|k| {
        let (lo, hi) = env.d_bounds(lin_s[3 * k]);
        within(xs[3 * k + 1], 0.0, limits.v_max)
            && within(xs[3 * k + 2], -limits.a_max, limits.a_max)
            && within(xd[3 * k], lo, hi)
            && xs[3 * k].is_finite()
    }) && us
        .iter()
        .all(|&u| within(u, -limits.j_max_long, limits.j_max_long))
        && ud
            .iter()
            .all(|&u| within(u, -limits.j_max_lat, limits.j_max_lat))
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
    problem.linear(target, ps, pd, &xs, &xd, &mut qs, &mut qd, None);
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
    if n > 0 {
        let c0 = problem.first_jerk_rhs();
        for ax in 0..2 {
            p_diag[ui(0, ax)] += hess.r0 * scale;
            q[ui(0, ax)] = -c0[ax] * scale;
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MomentumConfig;
    use crate::env::UniformEnvironment;
    use amble_sampling::{CandidateSpec, FrenetStart, Grid, Longitudinal};

    /// A time-form batch from `start` to each `(T, ṡ_1, d_1)` (velocity
    /// keeping), refined, with its targets and shared inputs.
    fn refined(
        r: &mut Refiner,
        env: &UniformEnvironment,
        ends: &[(f64, f64, f64)],
    ) -> (CandidateBatch, Vec<TerminalTarget>, SharedInputs) {
        let start = FrenetStart {
            s: 0.0,
            s_d: 1.0,
            s_dd: 0.0,
            d: 0.1,
            d_d: 0.0,
            d_dd: 0.0,
            d_p: 0.0,
            d_pp: 0.0,
        };
        let specs: Vec<CandidateSpec> = ends
            .iter()
            .map(|&(t_end, s_d1, d_end)| CandidateSpec {
                t_end,
                longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: 0.0 },
                d_end,
                index: [0; 3],
            })
            .collect();
        let mut batch = CandidateBatch::default();
        amble_sampling::fill(
            &mut batch,
            Grid::new(0.1, 3.0),
            &start,
            &specs,
            LateralMode::HighSpeed,
        )
        .unwrap();
        let shared =
            SharedInputs::holding_velocity(start.time_form(), batch.samples, 12.0).unwrap();
        let targets: Vec<TerminalTarget> = (0..batch.len())
            .map(|c| TerminalTarget::from_row(&batch, c, [1.0, 0.0, 0.0, 0.0]))
            .collect();
        r.refine_batch(&mut batch, &targets, &shared, env).unwrap();
        (batch, targets, shared)
    }

    #[test]
    fn admissible_unconstrained_step_is_the_qp_solution() {
        // Gentle and aggressive ends: some refined candidates' next step
        // stays inside the limits (no QP), others leave them (clarabel).
        let ends = [
            (3.0, 1.0, 0.1),
            (3.0, 1.1, 0.3),
            (2.5, 0.9, -0.2),
            (1.2, 2.5, 1.0),
            (1.5, 0.1, -1.0),
            (2.0, 1.8, 0.6),
        ];
        let env = UniformEnvironment {
            v_des: 1.1,
            d_bounds: (-0.6, 0.8),
            sigma2: 0.02,
            ..UniformEnvironment::default()
        };
        let limits = PolishLimits {
            v_max: 1.5,
            a_max: 0.8,
            j_max_long: 1.5,
            j_max_lat: 1.5,
        };
        let mut r = Refiner::new(MomentumConfig::default()).unwrap();
        let (batch, targets, shared) = refined(&mut r, &env, &ends);
        let (mut shortcuts, mut solved_by_qp) = (0, 0);
        for (c, target) in targets.iter().enumerate() {
            let mut fast = batch.clone();
            let mut reference = batch.clone();
            let mut ws = PolishScratch::default();
            let got = r
                .polish_with(&mut ws, &mut fast, c, target, &shared, &env, &limits, false)
                .unwrap();
            let want = r
                .polish_with(
                    &mut ws,
                    &mut reference,
                    c,
                    target,
                    &shared,
                    &env,
                    &limits,
                    true,
                )
                .unwrap();
            assert_eq!(want.qp_solves, 1);
            assert!(want.iterations > 0);
            assert_eq!(got.status, want.status, "candidate {c}");
            let rows = |b: &CandidateBatch| {
                let r = b.row(c);
                [
                    &b.s, &b.s_d, &b.s_dd, &b.s_ddd, &b.d, &b.d_d, &b.d_dd, &b.d_ddd,
                ]
                .iter()
                .flat_map(|col| col[r.clone()].to_vec())
                .collect::<Vec<f64>>()
            };
            if got.qp_solves == 0 {
                shortcuts += 1;
                assert_eq!(got.iterations, 0);
                // clarabel's tolerance, after the exact forward simulation
                for (a, b) in rows(&fast).iter().zip(rows(&reference)) {
                    assert!((a - b).abs() < 1e-6 * (1.0 + b.abs()), "{c}: {a} vs {b}");
                }
                assert!(
                    (got.terms.total - want.terms.total).abs()
                        < 1e-6 * (1.0 + want.terms.total.abs())
                );
            } else {
                solved_by_qp += 1;
                // the same QP at the same iterate: the same answer
                assert_eq!(rows(&fast), rows(&reference), "candidate {c}");
            }
        }
        assert!(shortcuts > 0, "no candidate took the unconstrained step");
        assert!(solved_by_qp > 0, "no candidate needed the QP");
    }

    #[test]
    fn status_names_are_the_debug_names() {
        for st in [
            SolverStatus::Unsolved,
            SolverStatus::Solved,
            SolverStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible,
            SolverStatus::DualInfeasible,
            SolverStatus::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations,
            SolverStatus::MaxTime,
            SolverStatus::NumericalError,
            SolverStatus::InsufficientProgress,
            SolverStatus::CallbackTerminated,
            SolverStatus::SetupFailed,
        ] {
            assert_eq!(st.name(), format!("{st:?}"));
        }
    }

    #[test]
    fn a_step_outside_any_limit_is_not_admissible() {
        let env = UniformEnvironment {
            d_bounds: (-0.5, 0.5),
            ..UniformEnvironment::default()
        };
        let limits = PolishLimits {
            v_max: 1.5,
            a_max: 1.0,
            j_max_long: 2.0,
            j_max_lat: 2.0,
        };
        let n1 = 4;
        let xs: Vec<f64> = (0..n1).flat_map(|k| [k as f64, 1.0, 0.0]).collect();
        let xd = vec![0.0; 3 * n1];
        let u = vec![0.0; n1 - 1];
        assert!(admissible(&env, &limits, [&xs, &xs, &xd], [&u, &u]));
        let bad = |i: usize, v: f64, axis: usize| {
            let (mut s, mut d) = (xs.clone(), xd.clone());
            if axis == 0 {
                s[i] = v
            } else {
                d[i] = v
            }
            admissible(&env, &limits, [&xs, &s, &d], [&u, &u])
        };
        assert!(!bad(4, 1.6, 0), "ṡ above v_max");
        assert!(!bad(4, -0.1, 0), "ṡ below 0");
        assert!(!bad(5, -1.1, 0), "|s̈| above a_max");
        assert!(!bad(6, 0.6, 1), "d above the corridor");
        assert!(!bad(9, -0.6, 1), "d below the corridor");
        assert!(!bad(3, f64::NAN, 0), "a NaN position");
        let mut j = u.clone();
        j[1] = -2.5;
        assert!(
            !admissible(&env, &limits, [&xs, &xs, &xd], [&j, &u]),
            "longitudinal jerk"
        );
        assert!(
            !admissible(&env, &limits, [&xs, &xs, &xd], [&u, &j]),
            "lateral jerk"
        );
        // the state at k = 0 is ξ_0 (an equality of the QP), not checked
        let mut s0 = xs.clone();
        s0[1] = 9.0;
        assert!(admissible(&env, &limits, [&xs, &s0, &xd], [&u, &u]));
        // an infinite limit is not imposed
        let open = PolishLimits {
            v_max: f64::INFINITY,
            ..limits
        };
        let mut fast = xs.clone();
        fast[4] = 40.0;
        assert!(admissible(&env, &open, [&xs, &fast, &xd], [&u, &u]));
    }
}
