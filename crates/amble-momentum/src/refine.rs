//! Batched refinement of every candidate: one Cholesky factor of the
//! candidate-independent condensed Hessian (faer), all candidates as the
//! columns of one multi-right-hand-side solve, a fixed number of
//! relinearisation passes.

use amble_sampling::{CandidateBatch, LateralMode};
use faer::dyn_stack::MemStack;
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, Par};
use rayon::prelude::*;

use crate::config::{LowSpeedLateral, MomentumConfig};
use crate::env::Environment;
use crate::error::{Error, Result};
use crate::inputs::{SharedInputs, TerminalTarget, Trajectory, check_batch, write_row};
use crate::model::{Axis, Condensed};
use crate::objective::{Hessian, LongCache, ObjectiveTerms, Problem, Weights};

/// What one call of [`Refiner::refine_batch`] did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RefineStats {
    /// The Hessian was (re)factored in this call (its key changed).
    pub refactored: bool,
    /// Relinearisation passes run.
    pub passes: usize,
    /// Per candidate, in batch order: `J` (`total`), `R_ep` (`r_ep`) and every
    /// term, at the refined trajectory.
    pub terms: Vec<ObjectiveTerms>,
}

/// What the cached factorisation depends on: N, dt, m and the shared
/// `σ²_k` (the weights are fixed per [`Refiner`]).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Key {
    samples: usize,
    dt: u64,
    mass: u64,
    /// Whether the jerk-continuity weight is on the first jerk.
    continuity: bool,
    sigma2: Vec<u64>,
}

#[derive(Debug, Clone)]
struct Factor {
    key: Key,
    cond: Condensed,
    hess: Hessian,
    /// Lower Cholesky factors of the condensed Hessians `GᵀQG + R·I` (only
    /// the lower triangle is meaningful).
    l_s: Mat<f64>,
    l_d: Mat<f64>,
}

/// Reused buffers: per axis stacked states `X` (`3(N+1) × C`) and jerks /
/// right-hand sides `U` (`N × C`).
#[derive(Debug, Clone)]
struct Scratch {
    xs: Mat<f64>,
    xd: Mat<f64>,
    us: Mat<f64>,
    ud: Mat<f64>,
    /// `σ²_k` of the current solve.
    sigma2: Vec<f64>,
    /// Free responses `F ξ_0`, per axis.
    fs: Vec<f64>,
    fd: Vec<f64>,
    /// Linear terms of [`LANES`] columns, per axis.
    b: [[Vec<f64>; 2]; LANES],
    /// faer's Cholesky workspace.
    chol: Vec<std::mem::MaybeUninit<u8>>,
    /// Columns of the candidates that get the relinearised passes
    /// ([`MomentumConfig::relinearise_best`]), ascending.
    active: Vec<usize>,
    /// Columns refined when [`MomentumConfig::refine_best`] screens the
    /// batch before the refinement, ascending.
    refined: Vec<usize>,
    /// Their jerks / right-hand sides, compact (`N × K`) per axis.
    us_k: Mat<f64>,
    ud_k: Mat<f64>,
    /// The longitudinal environment of the last column, for the right-hand
    /// sides and for the scoring ([`LongCache`]).
    rhs_cache: LongCache,
    score_cache: LongCache,
}

/// One worker's buffers for right-hand sides: the linear terms of up to
/// [`LANES`] columns per axis and the longitudinal environment of the
/// column before.
struct RhsBuf {
    b: [[Vec<f64>; 2]; LANES],
    cache: LongCache,
}

/// The sampled polynomials' positions of the last refined batch, kept for
/// the pull term of a later [`Refiner::polish`].
#[derive(Debug, Clone, Default)]
struct Sampled {
    samples: usize,
    s: Vec<f64>,
    d: Vec<f64>,
    /// `d′`, `d″` of the sampled rows (the low-speed path `d(s)`).
    d_p: Vec<f64>,
    d_pp: Vec<f64>,
    valid: Vec<bool>,
}

impl Default for Scratch {
    fn default() -> Self {
        let z = || Mat::zeros(0, 0);
        Self {
            xs: z(),
            xd: z(),
            us: z(),
            ud: z(),
            sigma2: Vec::new(),
            fs: Vec::new(),
            fd: Vec::new(),
            b: Default::default(),
            chol: Vec::new(),
            active: Vec::new(),
            refined: Vec::new(),
            us_k: z(),
            ud_k: z(),
            rhs_cache: LongCache::default(),
            score_cache: LongCache::default(),
        }
    }
}

impl Sampled {
    fn reset(&mut self, candidates: usize, samples: usize) {
        if self.samples != samples || self.valid.len() != candidates {
            self.samples = samples;
            self.valid.clear();
            self.valid.resize(candidates, false);
            self.s.resize(candidates * samples, 0.0);
            self.d.resize(candidates * samples, 0.0);
            self.d_p.resize(candidates * samples, 0.0);
            self.d_pp.resize(candidates * samples, 0.0);
        }
    }

    fn reserve(&mut self, candidates: usize, samples: usize) {
        self.valid.reserve(candidates);
        for v in [&mut self.s, &mut self.d, &mut self.d_p, &mut self.d_pp] {
            v.reserve(candidates * samples);
        }
    }

    fn store(&mut self, batch: &CandidateBatch, c: usize) {
        let r = batch.row(c);
        let o = c * self.samples;
        self.s[o..o + self.samples].copy_from_slice(&batch.s[r.clone()]);
        self.d[o..o + self.samples].copy_from_slice(&batch.d[r.clone()]);
        self.d_p[o..o + self.samples].copy_from_slice(&batch.d_p[r.clone()]);
        self.d_pp[o..o + self.samples].copy_from_slice(&batch.d_pp[r]);
        self.valid[c] = true;
    }

    /// The sampled path `(s_k, d_k, d′_k, d″_k)` of candidate `c`.
    fn path(&self, c: usize) -> PathTable<'_> {
        let o = c * self.samples;
        let r = o..o + self.samples;
        PathTable {
            s: &self.s[r.clone()],
            d: &self.d[r.clone()],
            d_p: &self.d_p[r.clone()],
            d_pp: &self.d_pp[r],
        }
    }

    pub(crate) fn get(&self, c: usize, samples: usize) -> Option<(&[f64], &[f64])> {
        (self.samples == samples && self.valid.get(c) == Some(&true)).then(|| {
            let o = c * samples;
            (&self.s[o..o + samples], &self.d[o..o + samples])
        })
    }
}

/// The momentum-aware local optimiser (paper §III, eq. (mto_u_opt)):
///
/// $$ u^* = \arg\min_u J(u), \qquad \nabla_u J = 0 \text{ (discrete (EL))} $$
///
/// over the condensed model `X = F ξ_0 + G U` (eq. 7, exact discretisation).
/// Without inequality constraints, `J`'s quadratic model has the Hessian
/// `H = GᵀQG + R` per axis, which depends only on N, dt, m, the weights and
/// the shared `σ²_k` — never on the candidate. `H` is factored once
/// (`LLᵀ`, faer, sequential) and cached while that key is unchanged; each
/// candidate is a column of the right-hand side `−Gᵀ(Q F ξ_0 + q)`. The
/// saturation of the assistive cues, `v_des(β(s))`, `d_c(s)` and `F_int`
/// are frozen at the iterate and relinearised for
/// [`passes`](MomentumConfig::passes) passes. Because the quadratic part of
/// each log-cosh potential bounds its curvature from above, each pass is a
/// majorise–minimise step: `J` does not increase from pass to pass (for
/// state-independent `v_des`, `d_c`, `F_int`), and the fixed point is a
/// stationary point of `J`.
///
/// "Discretised backtracking along the horizon" (paper §III-C) is read as
/// this condensed LQ solve, equivalent to the Riccati backward sweep.
///
/// # References
/// Paper eq. (mto_obj), (mto_u_opt), (EL); ALGORITHM.md §3 "Solving".
#[derive(Debug, Clone)]
pub struct Refiner {
    config: MomentumConfig,
    factor: Option<Factor>,
    scratch: Scratch,
    sampled: Sampled,
    /// Candidate columns on the current rayon pool ([`set_parallel`](Refiner::set_parallel)).
    parallel: bool,
    /// Buffers of [`polish`](Refiner::polish), kept between cycles.
    pub(crate) polish_scratch: crate::polish::PolishScratch,
}

impl Refiner {
    /// A refiner with validated weights.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] from [`MomentumConfig::validate`].
    pub fn new(config: MomentumConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            factor: None,
            scratch: Scratch::default(),
            sampled: Sampled::default(),
            parallel: false,
            polish_scratch: crate::polish::PolishScratch::default(),
        })
    }

    /// Whether the per-candidate parts of a batch solve (right-hand sides,
    /// forward simulation, scoring) run on the current rayon pool (call
    /// the refiner inside `ThreadPool::install` to choose the pool). Each
    /// candidate column is computed alone, so the result is bit-identical
    /// either way; off by default (and then nothing is allocated per call
    /// once warmed up).
    pub fn set_parallel(&mut self, parallel: bool) {
        self.parallel = parallel;
    }

    /// The weights in use.
    #[must_use]
    pub fn config(&self) -> &MomentumConfig {
        &self.config
    }

    /// Refines every candidate of `batch` in place (rows `s … d_ddd`, `d_p`,
    /// `d_pp`; the Cartesian columns are left stale: convert again), starting
    /// exactly at `shared.xi0()`. `targets[c]` belongs to candidate `c`. The
    /// sampled rows serve as the first linearisation point and as
    /// `p_poly` of the pull term; their positions are kept for
    /// [`polish`](Self::polish).
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] / [`Error::InvalidGrid`] if the batch, the
    /// targets and `shared` disagree; [`Error::NonFinite`] for a NaN or
    /// negative `σ²`; [`Error::NotPositiveDefinite`] if the factorisation
    /// fails.
    pub fn refine_batch<E: Environment + ?Sized>(
        &mut self,
        batch: &mut CandidateBatch,
        targets: &[TerminalTarget],
        shared: &SharedInputs,
        env: &E,
    ) -> Result<RefineStats> {
        if targets.len() != batch.len() {
            return Err(Error::ShapeMismatch {
                what: "targets",
                expected: batch.len(),
                found: targets.len(),
            });
        }
        let mut terms = Vec::new();
        let refactored = self.solve(batch, 0, targets, shared, env, &mut terms)?;
        Ok(RefineStats {
            refactored,
            passes: self.config.passes,
            terms,
        })
    }

    /// [`refine_batch`](Self::refine_batch) with the terms written into
    /// `terms` (cleared first), so that a warm cycle allocates nothing;
    /// returns whether the Hessian was refactored.
    ///
    /// # Errors
    /// As [`refine_batch`](Self::refine_batch).
    pub fn refine_batch_into<E: Environment + ?Sized>(
        &mut self,
        batch: &mut CandidateBatch,
        targets: &[TerminalTarget],
        shared: &SharedInputs,
        env: &E,
        terms: &mut Vec<ObjectiveTerms>,
    ) -> Result<bool> {
        if targets.len() != batch.len() {
            return Err(Error::ShapeMismatch {
                what: "targets",
                expected: batch.len(),
                found: targets.len(),
            });
        }
        self.solve(batch, 0, targets, shared, env, terms)
    }

    /// The same problem for candidate `c` alone (a one-column solve with the
    /// same cached factor): the reference for the batched solve in tests and
    /// benchmarks.
    ///
    /// # Errors
    /// As [`refine_batch`](Self::refine_batch), and
    /// [`Error::NoSuchCandidate`].
    pub fn refine_one<E: Environment + ?Sized>(
        &mut self,
        batch: &mut CandidateBatch,
        c: usize,
        target: &TerminalTarget,
        shared: &SharedInputs,
        env: &E,
    ) -> Result<ObjectiveTerms> {
        if c >= batch.len() {
            return Err(Error::NoSuchCandidate {
                index: c,
                len: batch.len(),
            });
        }
        let mut terms = Vec::with_capacity(1);
        self.solve(
            batch,
            c,
            std::slice::from_ref(target),
            shared,
            env,
            &mut terms,
        )?;
        Ok(terms[0])
    }

    /// Every term of `J` for `traj` (paper eq. (mto_obj)), with `sampled`
    /// the candidate's sampled polynomial (its positions enter the pull
    /// term) and the environment evaluated on `traj`.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] if the lengths of `traj`, `sampled` and
    /// `shared.v_bar()` differ; [`Error::NonFinite`] for a bad `σ²`.
    pub fn objective<E: Environment + ?Sized>(
        &self,
        traj: &Trajectory,
        sampled: &Trajectory,
        target: &TerminalTarget,
        shared: &SharedInputs,
        env: &E,
    ) -> Result<ObjectiveTerms> {
        let sigma2 = check_trajectories(traj, sampled, shared, env)?;
        let p = Problem {
            w: Weights::new(&self.config, shared.mass()),
            dt: traj.dt,
            shared,
            sigma2: &sigma2,
            env,
        };
        let (xs, xd) = traj.stacked();
        let (ps, pd) = positions(sampled);
        let (us, ud) = jerks(traj);
        Ok(p.terms(target, &ps, &pd, &xs, &xd, &us, &ud, None))
    }

    /// Residual of the discrete Euler–Lagrange conditions (paper eq. (EL)):
    /// `∂J/∂u_k`, `k = 0..N`, by the backward costate recursion
    /// `λ_N = ∂J/∂ξ_N`, `λ_k = ∂J/∂ξ_k + Aᵀλ_{k+1}`,
    /// `∂J/∂u_k = 2 dt λ_j u_k + Bᵀλ_{k+1}` — computed from the exact
    /// (saturated) terms, independently of the condensed solve. `v_des`,
    /// `d_c` and `F_int` are frozen at `traj`, so the residual vanishes at a
    /// converged fixed point of the refinement.
    ///
    /// # Errors
    /// As [`objective`](Self::objective).
    pub fn gradient<E: Environment + ?Sized>(
        &self,
        traj: &Trajectory,
        sampled: &Trajectory,
        target: &TerminalTarget,
        shared: &SharedInputs,
        env: &E,
    ) -> Result<Vec<[f64; 2]>> {
        let sigma2 = check_trajectories(traj, sampled, shared, env)?;
        let p = Problem {
            w: Weights::new(&self.config, shared.mass()),
            dt: traj.dt,
            shared,
            sigma2: &sigma2,
            env,
        };
        let (xs, xd) = traj.stacked();
        let (ps, pd) = positions(sampled);
        let (us, ud) = jerks(traj);
        Ok(p.gradient(target, &ps, &pd, &xs, &xd, &us, &ud))
    }

    /// Positions `(s_k, d_k)` of candidate `c`'s sampled polynomial, as kept
    /// by the last refinement of a batch with `samples` samples per row.
    pub(crate) fn sampled(&self, c: usize, samples: usize) -> Option<(&[f64], &[f64])> {
        self.sampled.get(c, samples)
    }

    /// Refines candidates `first .. first + targets.len()` as the columns of
    /// one solve, their terms into `terms` (cleared first); returns whether
    /// the Hessian was refactored.
    fn solve<E: Environment + ?Sized>(
        &mut self,
        batch: &mut CandidateBatch,
        first: usize,
        targets: &[TerminalTarget],
        shared: &SharedInputs,
        env: &E,
        terms: &mut Vec<ObjectiveTerms>,
    ) -> Result<bool> {
        terms.clear();
        let n1 = check_batch(batch, shared)?;
        let dt = batch.dt;
        let mut sigma2 = std::mem::take(&mut self.scratch.sigma2);
        let checked = sigma2_profile(env, n1, &mut sigma2);
        let result = checked.and_then(|()| {
            let problem = Problem {
                w: Weights::new(&self.config, shared.mass()),
                dt,
                shared,
                sigma2: &sigma2,
                env,
            };
            self.solve_with(&problem, batch, first, targets, shared, terms)
        });
        self.scratch.sigma2 = sigma2;
        result
    }

    /// [`solve`](Self::solve) once `σ²` is known.
    fn solve_with<E: Environment + ?Sized>(
        &mut self,
        problem: &Problem<'_, E>,
        batch: &mut CandidateBatch,
        first: usize,
        targets: &[TerminalTarget],
        shared: &SharedInputs,
        terms: &mut Vec<ObjectiveTerms>,
    ) -> Result<bool> {
        let n1 = problem.sigma2.len();
        let n = n1 - 1;
        let dt = batch.dt;
        let refactored = self.ensure_factor(problem, n1)?;
        let Self {
            config,
            factor,
            scratch,
            sampled,
            parallel,
            ..
        } = self;
        let Some(fac) = factor.as_ref() else {
            unreachable!("ensure_factor leaves a factor")
        };
        let count = targets.len();
        if count == 0 {
            return Ok(refactored);
        }
        let rows = 3 * n1;
        for m in [&mut scratch.xs, &mut scratch.xd] {
            m.resize_with(rows, count, |_, _| 0.0);
        }
        for m in [&mut scratch.us, &mut scratch.ud] {
            m.resize_with(n, count, |_, _| 0.0);
        }

        // The sampled rows: pull targets and first linearisation point.
        sampled.reset(batch.len(), n1);
        for j in 0..count {
            let c = first + j;
            sampled.store(batch, c);
            let r = batch.row(c);
            let (xs, xd) = (
                scratch.xs.col_as_slice_mut(j),
                scratch.xd.col_as_slice_mut(j),
            );
            for (k, i) in r.enumerate() {
                xs[3 * k..3 * k + 3].copy_from_slice(&[batch.s[i], batch.s_d[i], batch.s_dd[i]]);
                xd[3 * k..3 * k + 3].copy_from_slice(&[batch.d[i], batch.d_d[i], batch.d_dd[i]]);
            }
        }

        // Shared free response F ξ_0 per axis.
        let (x0s, x0d) = shared.x0_axes();
        let free = |x0: &[f64; 3], out: &mut Vec<f64>| {
            out.clear();
            out.extend((0..rows).map(|i| (0..3).map(|c| fac.cond.f[(i, c)] * x0[c]).sum::<f64>()));
        };
        let (mut fs_buf, mut fd_buf) = (
            std::mem::take(&mut scratch.fs),
            std::mem::take(&mut scratch.fd),
        );
        free(&x0s, &mut fs_buf);
        free(&x0d, &mut fd_buf);
        let (fs, fd) = (&fs_buf, &fd_buf);

        let axis = Axis::new(dt);
        let sampled_ref = &*sampled;
        // The terms `Q F ξ_0 + q` of candidate column j, per axis into
        // (b_s, b_d): `Rhs` turns them into the right-hand side
        // −Gᵀ(Q F ξ_0 + q).
        let lin = |j: usize,
                   [xs, xd]: [&[f64]; 2],
                   [b_s, b_d]: [&mut [f64]; 2],
                   cache: &mut LongCache| {
            let (ps, pd) = sampled_ref.get(first + j, n1).expect("stored above");
            problem.linear(&targets[j], ps, pd, xs, xd, b_s, b_d, Some(cache));
            for (b, (q, f)) in b_s.iter_mut().zip(fac.hess.qs.iter().zip(fs)) {
                *b += q * f;
            }
            for (b, (q, f)) in b_d.iter_mut().zip(fac.hess.qd.iter().zip(fd)) {
                *b += q * f;
            }
        };
        let rhs = Rhs {
            lin: &lin,
            axis: &axis,
            c0: problem.first_jerk_rhs(),
        };
        let mut b = RhsBuf {
            b: std::mem::take(&mut scratch.b),
            cache: std::mem::take(&mut scratch.rhs_cache),
        };
        for v in b.b.iter_mut().flatten() {
            v.resize(rows, 0.0);
        }
        // this problem's environment: nothing kept from the last one
        b.cache.invalidate();
        let mut score_cache = std::mem::take(&mut scratch.score_cache);
        score_cache.invalidate();
        let score =
            |scratch: &Scratch, terms: &mut Vec<ObjectiveTerms>, how, cache: &mut LongCache| {
                score_into(
                    problem,
                    targets,
                    sampled_ref,
                    first,
                    scratch,
                    terms,
                    how,
                    cache,
                );
            };
        // Screening. Before the refinement (`refine_best`): `J` of every
        // candidate as sampled, and only the best are refined; the others
        // keep their rows and that `J`. After the first pass
        // (`relinearise_best`): the relinearised passes run on the best by
        // `J` of the columns refined so far; the others keep the first
        // pass's solution. `subset`: the passes run on `scratch.active`
        // alone, not on every column.
        let keep_path = config.low_speed_lateral == LowSpeedLateral::KeepPath
            && batch.mode == Some(LateralMode::LowSpeed);
        let prescreen = config.refine_best > 0 && config.refine_best < count && !keep_path;
        let mut subset = false;
        if prescreen {
            for j in 0..count {
                let r = batch.row(first + j);
                let (us, ud) = (
                    scratch.us.col_as_slice_mut(j),
                    scratch.ud.col_as_slice_mut(j),
                );
                for (k, i) in r.take(n).enumerate() {
                    us[k] = batch.s_ddd[i];
                    ud[k] = batch.d_ddd[i];
                }
            }
            let how = Scoring::All {
                parallel: *parallel,
            };
            score(scratch, terms, how, &mut score_cache);
            select_best(terms, config.refine_best, &mut scratch.active);
            scratch.refined.clone_from(&scratch.active);
            subset = true;
        }
        for pass in 0..config.passes {
            let width = if subset { scratch.active.len() } else { count };
            if pass == 1
                && config.relinearise_best > 0
                && config.relinearise_best < width
                && !keep_path
            {
                score(
                    scratch,
                    terms,
                    Scoring::new(subset, *parallel),
                    &mut score_cache,
                );
                if subset {
                    keep_best(terms, config.relinearise_best, &mut scratch.active);
                } else {
                    select_best(terms, config.relinearise_best, &mut scratch.active);
                }
                subset = true;
            }
            if subset {
                relinearise_subset(
                    scratch,
                    [&fac.l_s, &fac.l_d],
                    &axis,
                    [x0s, x0d],
                    &rhs,
                    &mut b,
                );
                continue;
            }
            // Right-hand sides, one column per candidate.
            if *parallel {
                par_columns(
                    [&mut scratch.us, &mut scratch.ud],
                    [&scratch.xs, &scratch.xd],
                )
                .for_each_init(
                    || ([vec![0.0; rows], vec![0.0; rows]], LongCache::default()),
                    |(lane, cache), (j, u, x)| rhs.one(j, x, u, lane, cache),
                );
            } else {
                let x = cols(&scratch.xs).zip(cols(&scratch.xd));
                let u = cols_mut(&mut scratch.us).zip(cols_mut(&mut scratch.ud));
                rhs.columns(
                    x.zip(u)
                        .enumerate()
                        .map(|(j, ((xs, xd), (us, ud)))| (j, [xs, xd], [us, ud])),
                    &mut b,
                );
            }
            // One multi-right-hand-side solve per axis: H U = −Gᵀ(…).
            for (l, u) in [(&fac.l_s, &mut scratch.us), (&fac.l_d, &mut scratch.ud)] {
                solve_lower_triangular_in_place(l.as_ref(), u.as_mut(), Par::Seq);
                solve_upper_triangular_in_place(l.transpose(), u.as_mut(), Par::Seq);
            }
            // X = F ξ_0 + G U, by the exact recursion (ξ_0 exactly).
            let forward = |[us, ud]: [&[f64]; 2], [xs, xd]: [&mut [f64]; 2]| {
                simulate(&axis, x0s, us, xs);
                simulate(&axis, x0d, ud, xd);
            };
            if *parallel {
                par_columns(
                    [&mut scratch.xs, &mut scratch.xd],
                    [&scratch.us, &scratch.ud],
                )
                .for_each(|(_, x, u)| forward(u, x));
            } else {
                simulate_all(&axis, x0s, cols(&scratch.us), cols_mut(&mut scratch.xs));
                simulate_all(&axis, x0d, cols(&scratch.ud), cols_mut(&mut scratch.xd));
            }
        }
        scratch.b = b.b;
        scratch.rhs_cache = b.cache;
        (scratch.fs, scratch.fd) = (fs_buf, fd_buf);

        // Low-speed batches with the sampled path kept: the lateral state is
        // d(s(t)) of the refined s(t).
        if keep_path {
            for j in 0..count {
                let table = sampled.path(first + j);
                let (xs, us) = (scratch.xs.col_as_slice(j), scratch.us.col_as_slice(j));
                let (xd, ud) = (
                    scratch.xd.col_as_slice_mut(j),
                    scratch.ud.col_as_slice_mut(j),
                );
                for k in 0..n1 {
                    let (s, s_d, s_dd) = (xs[3 * k], xs[3 * k + 1], xs[3 * k + 2]);
                    let [l0, l1, l2, l3] = table.eval(s);
                    xd[3 * k] = l0;
                    xd[3 * k + 1] = l1 * s_d;
                    xd[3 * k + 2] = l2 * s_d * s_d + l1 * s_dd;
                    if k < n {
                        ud[k] = l3 * s_d * s_d * s_d + 3.0 * l2 * s_d * s_dd + l1 * us[k];
                    }
                }
            }
        }

        // Write back, ξ_0 exactly, and score (screened out before the
        // refinement: the rows stay as sampled).
        let written = if prescreen {
            scratch.refined.len()
        } else {
            count
        };
        for w in 0..written {
            let j = if prescreen { scratch.refined[w] } else { w };
            scratch.xs.col_as_slice_mut(j)[..3].copy_from_slice(&x0s);
            scratch.xd.col_as_slice_mut(j)[..3].copy_from_slice(&x0d);
            let (xs, xd) = (scratch.xs.col_as_slice(j), scratch.xd.col_as_slice(j));
            let (us, ud) = (scratch.us.col_as_slice(j), scratch.ud.col_as_slice(j));
            write_row(batch, first + j, xs, xd, us, ud);
        }
        // with a subset, the terms scored before stand for the others
        score(
            scratch,
            terms,
            Scoring::new(subset, *parallel),
            &mut score_cache,
        );
        scratch.score_cache = score_cache;
        Ok(refactored)
    }

    /// The minimiser of `problem`'s quadratic model linearised at the
    /// iterate `(xs, xd)` (stacked states), without inequality constraints:
    /// one relinearisation pass of one column with the cached factor,
    /// exactly as [`refine_batch`](Self::refine_batch) computes it; the jerks
    /// into `out_u` and the exact forward simulation from `ξ_0` into `out_x`
    /// (per axis `[s, d]`). `b` holds the linear terms (resized).
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if a refactorisation fails.
    #[expect(clippy::too_many_arguments, reason = "one column's slices")]
    pub(crate) fn unconstrained_step<E: Environment + ?Sized>(
        &mut self,
        problem: &Problem<'_, E>,
        target: &TerminalTarget,
        [ps, pd]: [&[f64]; 2],
        [xs, xd]: [&[f64]; 2],
        [out_xs, out_xd]: [&mut Vec<f64>; 2],
        [out_us, out_ud]: [&mut Vec<f64>; 2],
        [b_s, b_d]: [&mut Vec<f64>; 2],
    ) -> Result<()> {
        let n1 = problem.sigma2.len();
        let (n, rows) = (n1 - 1, 3 * n1);
        self.ensure_factor(problem, n1)?;
        let Some(fac) = self.factor.as_ref() else {
            unreachable!("ensure_factor leaves a factor")
        };
        for v in [&mut *b_s, &mut *b_d, &mut *out_xs, &mut *out_xd] {
            v.clear();
            v.resize(rows, 0.0);
        }
        for v in [&mut *out_us, &mut *out_ud] {
            v.clear();
            v.resize(n, 0.0);
        }
        problem.linear(target, ps, pd, xs, xd, b_s, b_d, None);
        let (x0s, x0d) = problem.shared.x0_axes();
        for (b, q, x0) in [
            (&mut *b_s, &fac.hess.qs, x0s),
            (&mut *b_d, &fac.hess.qd, x0d),
        ] {
            for (i, (b, q)) in b.iter_mut().zip(q).enumerate() {
                let f: f64 = (0..3).map(|c| fac.cond.f[(i, c)] * x0[c]).sum();
                *b += q * f;
            }
        }
        let axis = Axis::new(problem.dt);
        adjoint(&axis, b_s, out_us);
        adjoint(&axis, b_d, out_ud);
        let c0 = problem.first_jerk_rhs();
        if let (Some(a), Some(b)) = (out_us.first_mut(), out_ud.first_mut()) {
            *a += c0[0];
            *b += c0[1];
        }
        for (l, u) in [(&fac.l_s, &mut *out_us), (&fac.l_d, &mut *out_ud)] {
            let mut u = faer::MatMut::from_column_major_slice_mut(u.as_mut_slice(), n, 1);
            solve_lower_triangular_in_place(l.as_ref(), u.as_mut(), Par::Seq);
            solve_upper_triangular_in_place(l.transpose(), u.as_mut(), Par::Seq);
        }
        simulate(&axis, x0s, out_us, out_xs);
        simulate(&axis, x0d, out_ud, out_xd);
        Ok(())
    }

    /// Builds and factors the condensed Hessians unless the cached key
    /// matches; returns whether it refactored. A refactor reuses the
    /// previous factor's buffers (and its condensed model when N and dt
    /// are unchanged), so it allocates nothing once warmed up: near moving
    /// agents `σ²` changes every cycle.
    fn ensure_factor<E: Environment + ?Sized>(
        &mut self,
        problem: &Problem<'_, E>,
        samples: usize,
    ) -> Result<bool> {
        let (dt, mass) = (problem.dt.to_bits(), problem.shared.mass().to_bits());
        let continuity = problem.shared.previous_jerk().is_some();
        if self.factor.as_ref().is_some_and(|f| {
            f.key.samples == samples
                && f.key.dt == dt
                && f.key.mass == mass
                && f.key.continuity == continuity
                && f.key.sigma2.len() == problem.sigma2.len()
                && f.key
                    .sigma2
                    .iter()
                    .zip(problem.sigma2)
                    .all(|(a, b)| *a == b.to_bits())
        }) {
            return Ok(false);
        }
        let n = samples - 1;
        let fresh = || Condensed::new(&Axis::new(problem.dt), n);
        let empty = || Mat::zeros(0, 0);
        let (cond, mut sigma2, mut hess, mut l_s, mut l_d) = match self.factor.take() {
            Some(Factor {
                key,
                cond,
                hess,
                l_s,
                l_d,
            }) => {
                let cond = if key.samples == samples && key.dt == dt {
                    cond
                } else {
                    fresh()
                };
                (cond, key.sigma2, hess, l_s, l_d)
            }
            None => (
                fresh(),
                Vec::new(),
                Hessian {
                    qs: Vec::new(),
                    qd: Vec::new(),
                    r: 0.0,
                    r0: 0.0,
                },
                empty(),
                empty(),
            ),
        };
        sigma2.clear();
        sigma2.extend(problem.sigma2.iter().map(|v| v.to_bits()));
        problem.hessian_into(&mut hess);
        let chol = &mut self.scratch.chol;
        if !condensed_factor(&cond.g, &hess.qs, [hess.r, hess.r0], &mut l_s, chol) {
            return Err(Error::NotPositiveDefinite {
                axis: "longitudinal",
            });
        }
        if !condensed_factor(&cond.g, &hess.qd, [hess.r, hess.r0], &mut l_d, chol) {
            return Err(Error::NotPositiveDefinite { axis: "lateral" });
        }
        self.factor = Some(Factor {
            key: Key {
                samples,
                dt,
                mass,
                continuity,
                sigma2,
            },
            cond,
            hess,
            l_s,
            l_d,
        });
        Ok(true)
    }

    /// Reserves the solve's buffers for batches of up to `candidates`
    /// candidates of `samples` samples, so that no later refinement of at
    /// most that size allocates.
    pub fn reserve(&mut self, candidates: usize, samples: usize) {
        let rows = 3 * samples;
        let steps = samples.saturating_sub(1);
        for m in [&mut self.scratch.xs, &mut self.scratch.xd] {
            m.reserve(rows, candidates);
        }
        for m in [&mut self.scratch.us, &mut self.scratch.ud] {
            m.reserve(steps, candidates);
        }
        let best = self
            .config
            .relinearise_best
            .max(self.config.refine_best)
            .min(candidates);
        for m in [&mut self.scratch.us_k, &mut self.scratch.ud_k] {
            m.reserve(steps, best);
        }
        self.scratch.active.reserve(candidates);
        self.scratch.refined.reserve(candidates);
        self.sampled.reserve(candidates, samples);
    }
}

/// Which columns [`score_into`] scores.
#[derive(Clone, Copy)]
enum Scoring {
    /// Every column, `terms` replaced; on the current rayon pool if
    /// `parallel` (each column alone: the same result).
    All { parallel: bool },
    /// The columns of `scratch.active` only, in order; the others keep
    /// their terms.
    Active,
}

impl Scoring {
    /// `Active` on a subset, else `All`.
    fn new(subset: bool, parallel: bool) -> Self {
        if subset {
            Self::Active
        } else {
            Self::All { parallel }
        }
    }
}

/// The terms of the columns `how` names into `terms`.
#[expect(clippy::too_many_arguments, reason = "one solve's pieces")]
fn score_into<E: Environment + ?Sized>(
    problem: &Problem<'_, E>,
    targets: &[TerminalTarget],
    sampled: &Sampled,
    first: usize,
    scratch: &Scratch,
    terms: &mut Vec<ObjectiveTerms>,
    how: Scoring,
    cache: &mut LongCache,
) {
    let n1 = problem.sigma2.len();
    // `J` and its terms of column `j` (candidate `first + j`) at the
    // iterate, with the longitudinal environment of the column scored
    // before in `cache`
    let one = |j: usize, cache: &mut LongCache| {
        let (xs, xd) = (scratch.xs.col_as_slice(j), scratch.xd.col_as_slice(j));
        let (us, ud) = (scratch.us.col_as_slice(j), scratch.ud.col_as_slice(j));
        let (ps, pd) = sampled.get(first + j, n1).expect("stored by solve_with");
        problem.terms(&targets[j], ps, pd, xs, xd, us, ud, Some(cache))
    };
    let count = targets.len();
    match how {
        Scoring::Active => {
            for &j in &scratch.active {
                terms[j] = one(j, cache);
            }
        }
        Scoring::All { parallel: true } => {
            terms.clear();
            terms.resize(count, ObjectiveTerms::default());
            terms
                .par_iter_mut()
                .enumerate()
                .for_each_init(LongCache::default, |cache, (j, t)| *t = one(j, cache));
        }
        Scoring::All { parallel: false } => {
            terms.clear();
            terms.extend((0..count).map(|j| one(j, cache)));
        }
    }
}

/// The columns of the `k` smallest `J` (ties by column), in ascending column
/// order, into `active`.
fn select_best(terms: &[ObjectiveTerms], k: usize, active: &mut Vec<usize>) {
    active.clear();
    active.extend(0..terms.len());
    keep_best(terms, k, active);
}

/// Keeps the `k` columns of `active` with the smallest `J` (ties by
/// column), in ascending column order.
fn keep_best(terms: &[ObjectiveTerms], k: usize, active: &mut Vec<usize>) {
    let key = |&j: &usize| (terms[j].total, j);
    let order = |a: &usize, b: &usize| {
        let (ta, ja) = key(a);
        let (tb, jb) = key(b);
        ta.total_cmp(&tb).then(ja.cmp(&jb))
    };
    if k < active.len() {
        active.select_nth_unstable_by(k, order);
        active.truncate(k);
    }
    active.sort_unstable();
}

/// One relinearised pass of the columns in `scratch.active` only: their
/// right-hand sides into the compact `K`-column matrices, one
/// multi-right-hand-side solve per axis, the forward simulation back into
/// their columns of `xs`, `xd`, and their jerks into `us`, `ud`.
fn relinearise_subset(
    scratch: &mut Scratch,
    [l_s, l_d]: [&Mat<f64>; 2],
    axis: &Axis,
    [x0s, x0d]: [[f64; 3]; 2],
    rhs: &Rhs<'_, impl Fn(usize, [&[f64]; 2], [&mut [f64]; 2], &mut LongCache)>,
    b: &mut RhsBuf,
) {
    let (k, n) = (scratch.active.len(), scratch.us.nrows());
    for m in [&mut scratch.us_k, &mut scratch.ud_k] {
        m.resize_with(n, k, |_, _| 0.0);
    }
    let active = &scratch.active;
    let x = picked(cols(&scratch.xs).zip(cols(&scratch.xd)), active);
    let u = cols_mut(&mut scratch.us_k).zip(cols_mut(&mut scratch.ud_k));
    rhs.columns(
        active
            .iter()
            .zip(x.zip(u))
            .map(|(&j, ((xs, xd), (us, ud)))| (j, [xs, xd], [us, ud])),
        b,
    );
    for (l, u) in [(l_s, &mut scratch.us_k), (l_d, &mut scratch.ud_k)] {
        solve_lower_triangular_in_place(l.as_ref(), u.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(l.transpose(), u.as_mut(), Par::Seq);
    }
    let active = &scratch.active;
    simulate_all(
        axis,
        x0s,
        cols(&scratch.us_k),
        picked(cols_mut(&mut scratch.xs), active),
    );
    simulate_all(
        axis,
        x0d,
        cols(&scratch.ud_k),
        picked(cols_mut(&mut scratch.xd), active),
    );
    for (a, &j) in scratch.active.iter().enumerate() {
        let (us, ud) = (scratch.us_k.col_as_slice(a), scratch.ud_k.col_as_slice(a));
        scratch.us.col_as_slice_mut(j).copy_from_slice(us);
        scratch.ud.col_as_slice_mut(j).copy_from_slice(ud);
    }
}

/// The items `active` (ascending indices) of `items`, in that order.
fn picked<'a, T>(
    items: impl Iterator<Item = T> + 'a,
    active: &'a [usize],
) -> impl Iterator<Item = T> + 'a {
    debug_assert!(active.is_sorted_by(|a, b| a < b), "ascending columns");
    let mut next = active.iter().copied().peekable();
    items
        .enumerate()
        .filter_map(move |(j, c)| next.next_if_eq(&j).map(|_| c))
}

/// How a column's right-hand side `−Gᵀ(Q F ξ_0 + q)` is made: `lin` writes
/// its terms `Q F ξ_0 + q` per axis (with the longitudinal environment of
/// the column before in the cache), then the costate recursion
/// ([`adjoint`]) and the first jerk's constant `c0`.
struct Rhs<'a, L> {
    lin: &'a L,
    axis: &'a Axis,
    c0: [f64; 2],
}

impl<L: Fn(usize, [&[f64]; 2], [&mut [f64]; 2], &mut LongCache)> Rhs<'_, L> {
    /// The right-hand side of column `j`, at its stacked states `x`, into
    /// its jerks `u` (per axis), with `b` for the terms.
    fn one(
        &self,
        j: usize,
        x: [&[f64]; 2],
        [us, ud]: [&mut [f64]; 2],
        [b_s, b_d]: &mut [Vec<f64>; 2],
        cache: &mut LongCache,
    ) {
        (self.lin)(j, x, [b_s, b_d], cache);
        adjoint(self.axis, b_s, us);
        adjoint(self.axis, b_d, ud);
        self.first(us, ud);
    }

    /// [`one`](Self::one) of every column of `items` (`(j, x, u)`, in
    /// order), the costate recursions of [`LANES`] columns interleaved
    /// ([`adjoint_lanes`]: the same bits as one at a time).
    fn columns<'c>(
        &self,
        items: impl Iterator<Item = (usize, [&'c [f64]; 2], [&'c mut [f64]; 2])>,
        buf: &mut RhsBuf,
    ) {
        let mut items = items.peekable();
        while items.peek().is_some() {
            let mut us: [&mut [f64]; LANES] = Default::default();
            let mut ud: [&mut [f64]; LANES] = Default::default();
            let mut m = 0;
            while m < LANES {
                let Some((j, x, [s, d])) = items.next() else {
                    break;
                };
                let [b_s, b_d] = &mut buf.b[m];
                (self.lin)(j, x, [b_s, b_d], &mut buf.cache);
                (us[m], ud[m]) = (s, d);
                m += 1;
            }
            if m == LANES {
                let axis = |i: usize| std::array::from_fn(|c| buf.b[c][i].as_slice());
                adjoint_lanes(self.axis, axis(0), &mut us);
                adjoint_lanes(self.axis, axis(1), &mut ud);
            } else {
                for ((b, s), d) in buf.b.iter().zip(&mut us).zip(&mut ud).take(m) {
                    adjoint(self.axis, &b[0], s);
                    adjoint(self.axis, &b[1], d);
                }
            }
            for (s, d) in us.into_iter().zip(ud).take(m) {
                self.first(s, d);
            }
        }
    }

    /// The first jerk's constant, added after the recursion.
    fn first(&self, us: &mut [f64], ud: &mut [f64]) {
        if let (Some(a), Some(b)) = (us.first_mut(), ud.first_mut()) {
            *a += self.c0[0];
            *b += self.c0[1];
        }
    }
}

/// The columns of `m`, as slices.
fn cols(m: &Mat<f64>) -> impl Iterator<Item = &[f64]> {
    m.as_ref().col_iter().map(|c| {
        c.try_as_col_major()
            .expect("a Mat's columns are contiguous")
            .as_slice()
    })
}

/// The columns of `m`, as mutable slices.
fn cols_mut(m: &mut Mat<f64>) -> impl Iterator<Item = &mut [f64]> {
    m.as_mut().col_iter_mut().map(|c| {
        c.try_as_col_major_mut()
            .expect("a Mat's columns are contiguous")
            .as_slice_mut()
    })
}

/// A sampled low-speed path `d(s)` on the grid: `d`, `d′`, `d″` at
/// non-decreasing `s_k`.
struct PathTable<'a> {
    s: &'a [f64],
    d: &'a [f64],
    d_p: &'a [f64],
    d_pp: &'a [f64],
}

impl PathTable<'_> {
    /// `[d, d′, d″, d‴]` at `s`: the quintic Hermite interpolant of
    /// `(d, d′, d″)` on the bracketing interval (exact for the sampled
    /// quintic `d(σ)`); constant `d` outside the table (as the padding).
    fn eval(&self, s: f64) -> [f64; 4] {
        let n = self.s.len();
        if n == 0 {
            return [0.0; 4];
        }
        if n == 1 || s < self.s[0] {
            return [self.d[0], 0.0, 0.0, 0.0];
        }
        if s > self.s[n - 1] {
            return [self.d[n - 1], 0.0, 0.0, 0.0];
        }
        let i = self.s.partition_point(|&x| x <= s).clamp(1, n - 1) - 1;
        let h = self.s[i + 1] - self.s[i];
        if h <= 1e-12 {
            return [self.d[i], self.d_p[i], self.d_pp[i], 0.0];
        }
        let x = (s - self.s[i]) / h;
        let (p0, v0, a0) = (self.d[i], self.d_p[i] * h, self.d_pp[i] * h * h);
        let (p1, v1, a1) = (self.d[i + 1], self.d_p[i + 1] * h, self.d_pp[i + 1] * h * h);
        // q(x) = Σ c_m x^m on [0, 1] with q, q′, q″ given at both ends
        let c0 = p0;
        let c1 = v0;
        let c2 = 0.5 * a0;
        let c3 = 10.0 * (p1 - p0) - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
        let c4 = -15.0 * (p1 - p0) + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
        let c5 = 6.0 * (p1 - p0) - 3.0 * (v0 + v1) - 0.5 * (a0 - a1);
        let q = c0 + x * (c1 + x * (c2 + x * (c3 + x * (c4 + x * c5))));
        let q1 = c1 + x * (2.0 * c2 + x * (3.0 * c3 + x * (4.0 * c4 + x * 5.0 * c5)));
        let q2 = 2.0 * c2 + x * (6.0 * c3 + x * (12.0 * c4 + x * 20.0 * c5));
        let q3 = 6.0 * c3 + x * (24.0 * c4 + x * 60.0 * c5);
        [q, q1 / h, q2 / (h * h), q3 / (h * h * h)]
    }
}

/// `σ²_k`, `k = 0..=N`, into `out`, checked finite and ≥ 0.
fn sigma2_profile<E: Environment + ?Sized>(
    env: &E,
    samples: usize,
    out: &mut Vec<f64>,
) -> Result<()> {
    out.clear();
    out.extend((0..samples).map(|k| env.sigma2(k)));
    if let Some(&v) = out.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(Error::NonFinite {
            what: "sigma2",
            value: v,
        });
    }
    Ok(())
}

fn check_trajectories<E: Environment + ?Sized>(
    traj: &Trajectory,
    sampled: &Trajectory,
    shared: &SharedInputs,
    env: &E,
) -> Result<Vec<f64>> {
    let n1 = shared.v_bar().len();
    if !(traj.dt.is_finite() && traj.dt > 0.0) {
        return Err(Error::InvalidGrid {
            dt: traj.dt,
            samples: traj.states.len(),
        });
    }
    for (what, len, want) in [
        ("traj.states", traj.states.len(), n1),
        ("traj.jerk", traj.jerk.len(), n1 - 1),
        ("sampled.states", sampled.states.len(), n1),
    ] {
        if len != want {
            return Err(Error::ShapeMismatch {
                what,
                expected: want,
                found: len,
            });
        }
    }
    let mut sigma2 = Vec::with_capacity(n1);
    sigma2_profile(env, n1, &mut sigma2)?;
    Ok(sigma2)
}

fn positions(t: &Trajectory) -> (Vec<f64>, Vec<f64>) {
    (
        t.states.iter().map(|x| x.s).collect(),
        t.states.iter().map(|x| x.d).collect(),
    )
}

fn jerks(t: &Trajectory) -> (Vec<f64>, Vec<f64>) {
    (
        t.jerk.iter().map(|u| u[0]).collect(),
        t.jerk.iter().map(|u| u[1]).collect(),
    )
}

/// Lower Cholesky factor of `Gᵀ diag(q) G + r I` (faer, sequential).
///
/// `H` is formed by plain loops rather than faer's `matmul`: on x86-64 with
/// AVX-512, faer 0.24 dispatches such shapes to `private-gemm-x86`, whose
/// kernels return without `vzeroupper`; every legacy-SSE instruction in the
/// process then runs ~20× slower until something clears the upper state
/// (measured in this crate's bench). The triangular solves do not do this.
fn condensed_factor(
    g: &Mat<f64>,
    q: &[f64],
    [r, r0]: [f64; 2],
    h: &mut Mat<f64>,
    scratch: &mut Vec<std::mem::MaybeUninit<u8>>,
) -> bool {
    let n = g.ncols();
    h.resize_with(n, n, |_, _| 0.0);
    for j in 0..n {
        let gj = g.col_as_slice(j);
        for i in j..n {
            let gi = g.col_as_slice(i);
            let v: f64 = gi.iter().zip(gj).zip(q).map(|((a, b), w)| a * w * b).sum();
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
        h[(j, j)] += r;
    }
    if n > 0 {
        h[(0, 0)] += r0;
    }
    let req = cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default());
    // room for the request and its worst-case alignment padding
    let bytes = req.size_bytes() + req.align_bytes();
    if scratch.len() < bytes {
        scratch.resize(bytes, std::mem::MaybeUninit::new(0));
    }
    let stack = MemStack::new(scratch.as_mut_slice());
    cholesky_in_place(
        h.as_mut(),
        Default::default(),
        Par::Seq,
        stack,
        Default::default(),
    )
    .is_ok()
}

/// `out = −Gᵀ b` for one axis by the backward (costate) recursion
/// `λ_N = b_N`, `λ_k = b_k + Aᵀλ_{k+1}`, `(Gᵀb)_k = Bᵀλ_{k+1}`: O(N) instead
/// of the dense product.
fn adjoint(axis: &Axis, b: &[f64], out: &mut [f64]) {
    let n = out.len();
    let (a, bb) = (&axis.a, &axis.b);
    let mut lam = [b[3 * n], b[3 * n + 1], b[3 * n + 2]];
    for k in (0..n).rev() {
        out[k] = -(bb[0] * lam[0] + bb[1] * lam[1] + bb[2] * lam[2]);
        if k > 0 {
            let o = 3 * k;
            lam = [
                b[o] + a[0][0] * lam[0],
                b[o + 1] + a[0][1] * lam[0] + a[1][1] * lam[1],
                b[o + 2] + a[0][2] * lam[0] + a[1][2] * lam[1] + a[2][2] * lam[2],
            ];
        }
    }
}

/// [`adjoint`] of [`LANES`] columns at once, step by step: the same
/// operations per column (the same bits), the recursions interleaved as in
/// [`simulate_lanes`].
fn adjoint_lanes(axis: &Axis, b: [&[f64]; LANES], out: &mut [&mut [f64]; LANES]) {
    let n = out[0].len();
    assert!(
        out.iter().all(|c| c.len() == n) && b.iter().all(|c| c.len() >= 3 * (n + 1)),
        "columns of one batch"
    );
    let (a, bb) = (&axis.a, &axis.b);
    let mut lam = b.map(|b| [b[3 * n], b[3 * n + 1], b[3 * n + 2]]);
    for k in (0..n).rev() {
        for ((l, bc), oc) in lam.iter_mut().zip(&b).zip(out.iter_mut()) {
            oc[k] = -(bb[0] * l[0] + bb[1] * l[1] + bb[2] * l[2]);
            if k > 0 {
                let o = 3 * k;
                *l = [
                    bc[o] + a[0][0] * l[0],
                    bc[o + 1] + a[0][1] * l[0] + a[1][1] * l[1],
                    bc[o + 2] + a[0][2] * l[0] + a[1][2] * l[1] + a[2][2] * l[2],
                ];
            }
        }
    }
}

/// Stacked states `x = [x_0; …; x_N]` of one axis from `x0` and the jerks.
fn simulate(axis: &Axis, x0: [f64; 3], u: &[f64], x: &mut [f64]) {
    let mut s = x0;
    x[..3].copy_from_slice(&s);
    for (k, uk) in u.iter().enumerate() {
        s = axis.step(s, *uk);
        x[3 * (k + 1)..3 * (k + 2)].copy_from_slice(&s);
    }
}

/// [`simulate`] of `LANES` columns at once, step by step: the same
/// operations per column (so the same bits), with the columns' recursions
/// interleaved. One column's recursion is a chain of dependent
/// multiply-adds, so the core waits on each step; independent columns
/// fill those waits.
fn simulate_lanes(axis: &Axis, x0: [f64; 3], u: [&[f64]; LANES], mut x: [&mut [f64]; LANES]) {
    let n = u[0].len();
    assert!(
        u.iter().all(|c| c.len() == n) && x.iter().all(|c| c.len() >= 3 * (n + 1)),
        "columns of one batch"
    );
    let mut s = [x0; LANES];
    for (xc, sc) in x.iter_mut().zip(&s) {
        xc[..3].copy_from_slice(sc);
    }
    for k in 0..n {
        for ((sc, uc), xc) in s.iter_mut().zip(&u).zip(x.iter_mut()) {
            *sc = axis.step(*sc, uc[k]);
            xc[3 * (k + 1)..3 * (k + 2)].copy_from_slice(sc);
        }
    }
}

/// Columns interleaved by [`simulate_lanes`].
const LANES: usize = 4;

/// [`simulate`] of every column pair `(u[i], x[i])`, [`LANES`] at a time.
fn simulate_all<'a>(
    axis: &Axis,
    x0: [f64; 3],
    u: impl IntoIterator<Item = &'a [f64]>,
    x: impl IntoIterator<Item = &'a mut [f64]>,
) {
    let mut u = u.into_iter();
    let mut x = x.into_iter();
    loop {
        let mut us: [&[f64]; LANES] = [&[]; LANES];
        let mut xs: [&mut [f64]; LANES] = Default::default();
        let mut m = 0;
        while m < LANES {
            let (Some(uc), Some(xc)) = (u.next(), x.next()) else {
                break;
            };
            (us[m], xs[m]) = (uc, xc);
            m += 1;
        }
        if m == LANES {
            simulate_lanes(axis, x0, us, xs);
        } else {
            for (uc, xc) in us.into_iter().zip(xs).take(m) {
                simulate(axis, x0, uc, xc);
            }
            return;
        }
    }
}

/// The columns `j` of two mutable and two read-only matrices of the same
/// width, in parallel: `(j, [a_j, b_j], [c_j, d_j])` as slices.
fn par_columns<'a>(
    [a, b]: [&'a mut Mat<f64>; 2],
    [c, d]: [&'a Mat<f64>; 2],
) -> impl IndexedParallelIterator<Item = (usize, [&'a mut [f64]; 2], [&'a [f64]; 2])> {
    let slice = |col: faer::ColRef<'a, f64>| {
        col.try_as_col_major()
            .expect("a Mat's columns are contiguous")
            .as_slice()
    };
    let slice_mut = |col: faer::ColMut<'a, f64>| {
        col.try_as_col_major_mut()
            .expect("a Mat's columns are contiguous")
            .as_slice_mut()
    };
    a.as_mut()
        .par_col_iter_mut()
        .zip(b.as_mut().par_col_iter_mut())
        .zip(c.as_ref().par_col_iter().zip(d.as_ref().par_col_iter()))
        .enumerate()
        .map(move |(j, ((a, b), (c, d)))| (j, [slice_mut(a), slice_mut(b)], [slice(c), slice(d)]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::UniformEnvironment;
    use amble_sampling::{CandidateSpec, FrenetStart, Grid, Longitudinal, Quintic};
    use approx::assert_relative_eq;

    #[test]
    fn path_table_reproduces_a_sampled_quintic() {
        let q = Quintic::new([0.1, 0.2, -0.3], [0.6, 0.0, 0.0], 2.5).unwrap();
        // uneven, non-decreasing knots with a repeated one (standstill)
        let knots = [0.0, 0.2, 0.2, 0.55, 1.1, 1.6, 2.5];
        let ev: Vec<[f64; 4]> = knots.iter().map(|&x| q.eval(x)).collect();
        let d: Vec<f64> = ev.iter().map(|e| e[0]).collect();
        let d_p: Vec<f64> = ev.iter().map(|e| e[1]).collect();
        let d_pp: Vec<f64> = ev.iter().map(|e| e[2]).collect();
        let table = PathTable {
            s: &knots,
            d: &d,
            d_p: &d_p,
            d_pp: &d_pp,
        };
        for k in 0..=100 {
            let x = 2.5 * f64::from(k) / 100.0;
            let (got, want) = (table.eval(x), q.eval(x));
            for i in 0..4 {
                assert_relative_eq!(got[i], want[i], epsilon = 1e-9, max_relative = 1e-9);
            }
        }
        // outside the table: the padding (constant d)
        for (x, want) in [(3.0, [d[6], 0.0, 0.0, 0.0]), (-0.1, [d[0], 0.0, 0.0, 0.0])] {
            let got = table.eval(x);
            for i in 0..4 {
                assert_relative_eq!(got[i], want[i], epsilon = 1e-15);
            }
        }
        assert_relative_eq!(d[6], 0.6, epsilon = 1e-12);
    }

    #[test]
    fn keep_path_keeps_the_sampled_lateral_path() {
        let start = FrenetStart {
            s: 2.0,
            s_d: 0.8,
            s_dd: 0.1,
            d: 0.1,
            d_d: 0.04,
            d_dd: 0.0,
            d_p: 0.05,
            d_pp: 0.0,
        };
        let specs: Vec<CandidateSpec> = [(2.0, 3.8, -0.3), (3.0, 5.0, 0.4)]
            .iter()
            .map(|&(t_end, s1, d_end)| CandidateSpec {
                t_end,
                longitudinal: Longitudinal::Position {
                    s1,
                    s_d1: 1.0,
                    s_dd1: 0.0,
                },
                d_end,
                index: [0; 3],
            })
            .collect();
        let grid = Grid::new(0.1, 3.0);
        let mut batch = CandidateBatch::default();
        amble_sampling::fill(&mut batch, grid, &start, &specs, LateralMode::LowSpeed).unwrap();
        let sampled = batch.clone();
        let xi0 = start.time_form();
        let shared = SharedInputs::holding_velocity(xi0, batch.samples, 12.0).unwrap();
        let targets: Vec<TerminalTarget> = (0..batch.len())
            .map(|c| TerminalTarget::from_row(&batch, c, [1.0, 0.0, 0.0, 0.0]))
            .collect();
        let env = UniformEnvironment {
            v_des: 1.3,
            ..UniformEnvironment::default()
        };
        let mut r = Refiner::new(MomentumConfig {
            low_speed_lateral: LowSpeedLateral::KeepPath,
            ..MomentumConfig::default()
        })
        .unwrap();
        r.refine_batch(&mut batch, &targets, &shared, &env).unwrap();
        let mut moved = 0.0_f64;
        for (c, spec) in specs.iter().enumerate() {
            let span = sampled.meta[c].s_end - start.s;
            let q = Quintic::new(
                [start.d, start.d_p, start.d_pp],
                [spec.d_end, 0.0, 0.0],
                span,
            )
            .unwrap();
            for i in batch.row(c) {
                let x = batch.s[i] - start.s;
                let want = if x <= span {
                    q.eval(x)
                } else {
                    [spec.d_end, 0.0, 0.0, 0.0]
                };
                assert_relative_eq!(batch.d[i], want[0], epsilon = 1e-9);
                assert_relative_eq!(batch.d_d[i], want[1] * batch.s_d[i], epsilon = 1e-9);
                moved = moved.max((batch.s[i] - sampled.s[i]).abs());
            }
        }
        // the longitudinal motion was refined (v_des ≠ the sampled pace)
        assert!(moved > 1e-3, "s(t) unchanged: {moved}");
    }

    #[test]
    fn structured_products_match_the_dense_condensed_matrices() {
        let axis = Axis::new(0.1);
        let n = 9;
        let cond = Condensed::new(&axis, n);
        let b: Vec<f64> = (0..3 * (n + 1)).map(|i| (i as f64 * 0.37).cos()).collect();
        let mut g = vec![0.0; n];
        adjoint(&axis, &b, &mut g);
        for (j, gj) in g.iter().enumerate() {
            let dense: f64 = (0..3 * (n + 1)).map(|i| cond.g[(i, j)] * b[i]).sum();
            assert_relative_eq!(*gj, -dense, epsilon = 1e-12);
        }
        let x0 = [0.2, -0.4, 0.9];
        let u: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
        let mut x = vec![0.0; 3 * (n + 1)];
        simulate(&axis, x0, &u, &mut x);
        for (i, xi) in x.iter().enumerate() {
            let dense: f64 = (0..3).map(|c| cond.f[(i, c)] * x0[c]).sum::<f64>()
                + (0..n).map(|j| cond.g[(i, j)] * u[j]).sum::<f64>();
            assert_relative_eq!(*xi, dense, epsilon = 1e-12);
        }
    }

    /// The interleaved recursions are the one-column ones, bit for bit, for
    /// every count of columns (full groups of `LANES` and the rest), and
    /// `picked` walks the chosen columns in order.
    #[test]
    fn interleaved_recursions_match_one_column_at_a_time_bit_for_bit() {
        let axis = Axis::new(0.1);
        let n = 30;
        let x0 = [0.3, -1.1, 0.45];
        for count in 0..=2 * LANES + 1 {
            let u: Vec<Vec<f64>> = (0..count)
                .map(|c| {
                    (0..n)
                        .map(|k| ((k * 7 + c * 13) as f64 * 0.31).sin())
                        .collect()
                })
                .collect();
            let b: Vec<Vec<f64>> = (0..count)
                .map(|c| {
                    (0..3 * (n + 1))
                        .map(|i| ((i + 5 * c) as f64 * 0.23).cos())
                        .collect()
                })
                .collect();
            let mut x = vec![vec![0.0; 3 * (n + 1)]; count];
            simulate_all(
                &axis,
                x0,
                u.iter().map(Vec::as_slice),
                x.iter_mut().map(Vec::as_mut_slice),
            );
            for (uc, xc) in u.iter().zip(&x) {
                let mut one = vec![0.0; 3 * (n + 1)];
                simulate(&axis, x0, uc, &mut one);
                assert!(one.iter().zip(xc).all(|(a, b)| a.to_bits() == b.to_bits()));
            }
            for group in b.chunks_exact(LANES) {
                let mut out = vec![vec![0.0; n]; LANES];
                let mut lanes: [&mut [f64]; LANES] = Default::default();
                for (l, o) in lanes.iter_mut().zip(&mut out) {
                    *l = o;
                }
                adjoint_lanes(
                    &axis,
                    std::array::from_fn(|c| group[c].as_slice()),
                    &mut lanes,
                );
                for (bc, oc) in group.iter().zip(&out) {
                    let mut one = vec![0.0; n];
                    adjoint(&axis, bc, &mut one);
                    assert!(one.iter().zip(oc).all(|(a, b)| a.to_bits() == b.to_bits()));
                }
            }
        }
        let chosen: Vec<usize> = picked(10..20, &[0, 3, 4, 9]).collect();
        assert_eq!(chosen, [10, 13, 14, 19]);
    }
}
