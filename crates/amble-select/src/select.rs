//! Selection (ALGORITHM.md §5): the cheapest feasible candidate, found by
//! checking every candidate, by checking in ascending cost until one
//! passes, or under a time budget by a lower bound; and the route's hard
//! end as a collision.

use std::time::Instant;

use amble_feasibility::{Checker, FeasibilityReport, Reason};
use amble_sampling::CandidateBatch;
use amble_world::World;

use crate::cost::{CostContext, CostTerms, PredictionField};

/// The prediction field and the device's bounding radius, m: what a
/// candidate's prediction cost is read from ([`PredictionField::cost`]).
pub type Prediction<'a> = (&'a PredictionField, f64);

/// Fills `costs` with every candidate's terms ([`CostContext::terms`]),
/// with its prediction cost from `prediction` (`None`: 0, the lower bound
/// that [`budgeted_selection`] starts from); returns the cheapest
/// candidate that `feasible` passes and its total (lowest index on ties;
/// `None` without a report or without a feasible finite one).
///
/// With a report, a candidate that failed a check gets no prediction
/// cost (its terms are the lower bound above): it cannot be selected, and
/// the term is the costliest to evaluate (every sample against the
/// agents near it; at 50 pedestrians 8.3 of a 46 ms proposed cycle, 6 % of
/// the candidates feasible: docs/PERFORMANCE.md, round 5). The selection
/// is the same.
pub fn cost_every(
    batch: &CandidateBatch,
    ctx: &CostContext<'_>,
    prediction: Option<Prediction<'_>>,
    feasible: Option<&FeasibilityReport>,
    costs: &mut Vec<CostTerms>,
) -> Option<(usize, f64)> {
    costs.clear();
    let mut best: Option<(usize, f64)> = None;
    for i in 0..batch.len() {
        let passes = feasible.map(|r| r.per_candidate[i].is_empty());
        let pred = match (prediction, passes) {
            (Some((field, radius)), None | Some(true)) => field.cost(batch, i, radius),
            _ => 0.0,
        };
        let terms = ctx.terms(batch, i, pred);
        costs.push(terms);
        if passes == Some(true)
            && terms.total.is_finite()
            && best.is_none_or(|(_, b)| terms.total < b)
        {
            best = Some((i, terms.total));
        }
    }
    best
}

/// Whether candidate `c` reaches past `hard_end` (the route's hard end,
/// [`crate::task::hard_end`]) anywhere on the grid, padding included.
#[must_use]
pub fn beyond(batch: &CandidateBatch, c: usize, hard_end: f64) -> bool {
    batch.s[batch.row(c)].iter().any(|&s| s > hard_end + 1e-9)
}

/// Records that candidate `i` leaves the mapped route (counted as a
/// collision with the corridor's end) in a report filled by the checker.
pub fn mark_beyond(report: &mut FeasibilityReport, i: usize) {
    let set = &mut report.per_candidate[i];
    if set.is_empty() {
        report.feasible -= 1;
    }
    if !set.contains(Reason::Collision) {
        set.insert(Reason::Collision);
        report.counts[Reason::Collision.index()] += 1;
    }
}

/// [`mark_beyond`] for every candidate of a fully checked batch that
/// reaches past `hard_end`.
pub fn mark_all_beyond(batch: &CandidateBatch, report: &mut FeasibilityReport, hard_end: f64) {
    for i in 0..batch.len() {
        if beyond(batch, i, hard_end) {
            mark_beyond(report, i);
        }
    }
}

/// Checks candidate `i` alone (its reasons, and reaching past the hard end
/// as a collision), records it in `report` and `checked`; `true` if it is
/// feasible.
pub fn check_one(
    checker: &Checker,
    batch: &CandidateBatch,
    world: &World,
    i: usize,
    hard_end: f64,
    report: &mut FeasibilityReport,
    checked: &mut [bool],
) -> bool {
    let mut set = checker.check_candidate(batch, world, i);
    if beyond(batch, i, hard_end) {
        set.insert(Reason::Collision);
    }
    report.per_candidate[i] = set;
    checked[i] = true;
    for r in set.iter() {
        report.counts[r.index()] += 1;
    }
    let feasible = set.is_empty();
    if feasible {
        report.feasible += 1;
    }
    feasible
}

/// What the lazy selections read and fill: the cycle's checker, batch and
/// buffers (the checker prepared for this batch, `report.per_candidate`
/// and `checked` sized to it).
#[derive(Debug)]
pub struct Lazy<'a> {
    /// The checker, prepared for this cycle's world.
    pub checker: &'a Checker,
    /// The candidates.
    pub batch: &'a CandidateBatch,
    /// The world.
    pub world: &'a World,
    /// The route's hard end, m ([`beyond`]).
    pub hard_end: f64,
    /// Each checked candidate's reasons, and the counts.
    pub report: &'a mut FeasibilityReport,
    /// Per candidate: checked.
    pub checked: &'a mut [bool],
    /// Candidate indices in ascending cost (reused).
    pub order: &'a mut Vec<usize>,
}

impl Lazy<'_> {
    /// `order` = the candidates of finite cost, ascending, ties by index.
    fn sort(&mut self, costs: &[CostTerms]) {
        self.order.clear();
        self.order
            .extend((0..costs.len()).filter(|&i| costs[i].total.is_finite()));
        self.order
            .sort_unstable_by(|&a, &b| costs[a].total.total_cmp(&costs[b].total).then(a.cmp(&b)));
    }

    fn check(&mut self, i: usize) -> bool {
        check_one(
            self.checker,
            self.batch,
            self.world,
            i,
            self.hard_end,
            self.report,
            self.checked,
        )
    }
}

/// Checks the candidates in ascending cost (ties by index, so the winner
/// is the one a check of every candidate selects) until one passes,
/// recording each checked one; returns the winner and its cost.
pub fn cheapest_feasible(mut lazy: Lazy<'_>, costs: &[CostTerms]) -> Option<(usize, f64)> {
    lazy.sort(costs);
    for n in 0..lazy.order.len() {
        let i = lazy.order[n];
        if lazy.check(i) {
            return Some((i, costs[i].total));
        }
    }
    None
}

/// Selection under a time budget: the candidates in ascending order of
/// their cost without the prediction term (in `costs`, from
/// [`cost_every`] without a field; a lower bound, the term being ≥ 0),
/// each given its prediction cost (weighted by `weight`) and, if then
/// cheaper than the best feasible one so far, checked (stopping at its
/// first failed check). It ends when the next lower bound is no less than
/// the best feasible total (the cheapest feasible candidate is then found,
/// as without a budget) or at the deadline (returning the best found: late
/// by at most one candidate's work); the second value says whether the
/// deadline cut it. Candidates never reached keep an infinite cost and
/// count as unchecked; so does a candidate the batch has not converted
/// (`converted[c]` false: past the budget's share of the conversion, or
/// singular), which never enters the order: its lower bound may read
/// Cartesian values of an earlier cycle.
pub fn budgeted_selection(
    mut lazy: Lazy<'_>,
    costs: &mut [CostTerms],
    prediction: Prediction<'_>,
    weight: f64,
    deadline: Instant,
) -> (Option<(usize, f64)>, bool) {
    let (field, radius) = prediction;
    for (terms, &converted) in costs.iter_mut().zip(&lazy.batch.converted) {
        if !converted {
            terms.prediction = f64::INFINITY;
            terms.total = f64::INFINITY;
        }
    }
    lazy.sort(costs);
    let mut best: Option<(usize, f64)> = None;
    let mut cut = false;
    let mut reached = 0;
    for n in 0..lazy.order.len() {
        let i = lazy.order[n];
        let bound = costs[i].total;
        if best.is_some_and(|(_, b)| bound >= b) {
            reached = n;
            break;
        }
        if Instant::now() >= deadline {
            cut = true;
            reached = n;
            break;
        }
        reached = n + 1;
        let pred = field.cost(lazy.batch, i, radius);
        let terms = &mut costs[i];
        // the total as `CostContext::terms` forms it (+ w·P last)
        let p = weight * pred;
        terms.prediction = p;
        terms.total += p;
        let total = terms.total;
        if !(total.is_finite() && best.is_none_or(|(_, b)| total < b)) {
            continue;
        }
        if lazy.check(i) {
            best = Some((i, total));
        }
    }
    // the candidates never reached: their total is unknown (and, when
    // the bound ended the loop, no less than the winner's)
    for &i in &lazy.order[reached.min(lazy.order.len())..] {
        costs[i].prediction = f64::INFINITY;
        costs[i].total = f64::INFINITY;
    }
    (best, cut)
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_feasibility::FeasibilityConfig;
    use amble_sampling::{CandidateSpec, Longitudinal, SamplingConfig};

    /// 40 candidates on an empty straight walkway, converted only as far
    /// as the first chunk (a budget's share of the conversion ran out).
    fn partly_converted() -> (World, Checker, CandidateBatch) {
        let device = amble_device::bundled_walker();
        let world = crate::fixture::walkway(2.0, Vec::new());
        let sampling = SamplingConfig::default();
        let specs: Vec<CandidateSpec> = (0..40)
            .map(|k| CandidateSpec {
                t_end: sampling.horizon,
                longitudinal: Longitudinal::VelocityKeeping {
                    s_d1: 1.0,
                    s_dd1: 0.0,
                },
                d_end: -0.2 + 0.01 * f64::from(k),
                index: [0; 3],
            })
            .collect();
        let mut batch = crate::fixture::sampled(&specs);
        let done = amble_sampling::to_cartesian_while(&mut batch, &world.reference, || false);
        assert_eq!(done, amble_sampling::CONVERT_CHUNK);
        let mut checker = Checker::new(FeasibilityConfig::default(), &device).unwrap();
        checker.prepare(&batch, &world, 0.0);
        (world, checker, batch)
    }

    /// The winner and whether the deadline cut the selection; the report
    /// and the checked flags it filled.
    type Selected = ((Option<(usize, f64)>, bool), FeasibilityReport, Vec<bool>);

    fn select(
        world: &World,
        checker: &Checker,
        batch: &CandidateBatch,
        costs: &mut [CostTerms],
        deadline: Instant,
    ) -> Selected {
        let mut report = FeasibilityReport::default();
        report.per_candidate.resize(batch.len(), Default::default());
        let mut checked = vec![false; batch.len()];
        let mut order = Vec::new();
        let mut field = PredictionField::default();
        field.build_near(
            world,
            0.0,
            0.1,
            batch.samples,
            [0.0, 0.0],
            &crate::cost::PredictionConfig::default(),
            None,
        );
        let lazy = Lazy {
            checker,
            batch,
            world,
            hard_end: 40.0,
            report: &mut report,
            checked: &mut checked,
            order: &mut order,
        };
        let found = budgeted_selection(lazy, costs, (&field, 0.5), 1.0, deadline);
        (found, report, checked)
    }

    #[test]
    fn unconverted_candidates_are_never_checked_nor_chosen() {
        let (world, checker, batch) = partly_converted();
        let n = batch.len();
        let chunk = amble_sampling::CONVERT_CHUNK;
        // the unconverted rows the cheapest by their (stale) lower bounds
        let mut costs: Vec<CostTerms> = (0..n)
            .map(|i| CostTerms {
                total: if i < chunk { 1.0 + i as f64 } else { 0.0 },
                ..CostTerms::default()
            })
            .collect();
        let later = Instant::now() + std::time::Duration::from_secs(60);
        let ((best, cut), report, checked) = select(&world, &checker, &batch, &mut costs, later);
        assert!(!cut);
        // the cheapest converted one: every converted one is feasible here
        assert_eq!(best, Some((0, 1.0)));
        assert!(checked[0] && report.per_candidate[0].is_empty());
        for i in chunk..n {
            assert!(!batch.converted[i]);
            assert!(!checked[i], "row {i} checked");
            assert!(costs[i].total.is_infinite(), "row {i}");
        }
        // the bound ended it at the winner: the dearer converted rows are
        // not checked either, and their total is unknown
        assert!((1..chunk).all(|i| !checked[i] && costs[i].total.is_infinite()));

        // a deadline already passed: nothing checked, nothing chosen
        let mut costs = vec![CostTerms::default(); n];
        let ((best, cut), _, checked) =
            select(&world, &checker, &batch, &mut costs, Instant::now());
        assert!(cut && best.is_none());
        assert!(checked.iter().all(|c| !c));
        assert!(costs.iter().all(|c| c.total.is_infinite()));
    }
}
