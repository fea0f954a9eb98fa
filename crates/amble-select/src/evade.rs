//! The evasive choice when every candidate collides (issue 16): a plan
//! that meets its first obstacle later than the emergency stop would.
//!
//! Agents that do not avoid the device (a crowd walking on) can walk into
//! a device that has stopped in their path, so where every candidate and
//! the stop collide within the horizon, standing still is not the safe
//! choice. Among the candidates that fail the collision check alone (every
//! limit kept, inside the corridor and short of the route's hard end), the
//! one whose first contact with an obstacle comes latest is kept; the
//! cycle takes it instead of the stop when the stop also collides, and
//! sooner ([`Evasion::beats`]). The next cycle plans again from it, so a
//! contact predicted seconds ahead is a reason to keep looking, not one to
//! stand in the way.

use amble_feasibility::{Checker, FeasibilityReport, Reason, ReasonSet};
use amble_sampling::CandidateBatch;
use amble_world::World;

use crate::cost::CostTerms;
use crate::select::beyond;
use crate::trajectory::{TrajectoryPoint, write_row};

/// A cycle's candidates as checked: the batch, every candidate's failed
/// reasons and its costs (indexed alike).
#[derive(Debug, Clone, Copy)]
pub struct Checked<'a> {
    /// The candidates.
    pub batch: &'a CandidateBatch,
    /// Their failed reasons (an unchecked candidate's set is empty).
    pub report: &'a FeasibilityReport,
    /// Their costs.
    pub costs: &'a [CostTerms],
}

impl<'a> Checked<'a> {
    /// The three, indexed alike.
    #[must_use]
    pub fn new(
        batch: &'a CandidateBatch,
        report: &'a FeasibilityReport,
        costs: &'a [CostTerms],
    ) -> Self {
        Self {
            batch,
            report,
            costs,
        }
    }
}

/// The latest-hit candidate of a cycle, kept as plan samples so that a
/// later pass over the batch (the unrefined fallback) may reuse it.
#[derive(Debug, Default, Clone)]
pub struct Evasion {
    /// Its samples (empty when none qualified).
    pub trajectory: Vec<TrajectoryPoint>,
    /// Time from the plan's start to its first contact, s (`None` when
    /// none qualified).
    pub first_contact: Option<f64>,
    /// Its index in the batch it was found in.
    pub candidate: Option<usize>,
}

impl Evasion {
    /// Buffers for plans of `samples` samples.
    #[must_use]
    pub fn with_samples(samples: usize) -> Self {
        Self {
            trajectory: Vec::with_capacity(samples),
            first_contact: None,
            candidate: None,
        }
    }

    /// Forgets the last cycle's choice (the buffer is kept).
    pub fn clear(&mut self) {
        self.trajectory.clear();
        self.first_contact = None;
        self.candidate = None;
    }

    /// Looks for the latest-hit candidate of `set` (checked by `checker`,
    /// which must still be prepared for its batch): among the candidates whose only failed
    /// reason is [`Reason::Collision`], that stay inside the corridor and
    /// short of `hard_end`, the one whose footprint first meets an
    /// obstacle latest; the cheaper (`total`) of those meeting it at the
    /// same instant. Its samples from `t0` go to `trajectory`. Returns
    /// whether one was found.
    pub fn find(
        &mut self,
        checker: &Checker,
        set: Checked<'_>,
        world: &World,
        hard_end: f64,
        t0: f64,
    ) -> bool {
        self.clear();
        let Checked {
            batch,
            report,
            costs,
        } = set;
        // an unchecked candidate's set is empty, never collision alone
        let only_collision = ReasonSet::only(Reason::Collision);
        let mut best: Option<(f64, f64, usize)> = None;
        // the contacts the check recorded (a report filled row by row has
        // none: then they are looked for again)
        let recorded = report.first_contact.len() == report.per_candidate.len();
        for c in 0..batch.len().min(report.per_candidate.len()) {
            if report.per_candidate[c] != only_collision || beyond(batch, c, hard_end) {
                continue;
            }
            let hit = if recorded {
                report.first_contact[c]
            } else {
                checker.contact_in_corridor(batch, world, c)
            };
            let Some(hit) = hit else {
                continue;
            };
            let cost = costs.get(c).map_or(f64::INFINITY, |t| t.total);
            let cost = if cost.is_nan() { f64::INFINITY } else { cost };
            // later contact first, then the cheaper
            let better =
                best.is_none_or(|(h, k, _)| hit.total_cmp(&h).then(k.total_cmp(&cost)).is_gt());
            if better {
                best = Some((hit, cost, c));
            }
        }
        let Some((hit, _, c)) = best else {
            return false;
        };
        self.first_contact = Some(hit);
        self.candidate = Some(c);
        write_row(batch, c, t0, &mut self.trajectory);
        true
    }

    /// Whether the kept candidate is to be taken over a stop whose first
    /// contact is `stop_contact` (s from the start, `None`: the stop meets
    /// nothing): only when the stop collides and the candidate's contact
    /// comes later.
    #[must_use]
    pub fn beats(&self, stop_contact: Option<f64>) -> bool {
        match (self.first_contact, stop_contact) {
            (Some(mine), Some(stop)) => !self.trajectory.is_empty() && mine > stop,
            _ => false,
        }
    }

    /// Whether the kept candidate was found for a plan starting at `t0`
    /// (a cycle that skipped [`find`](Self::find) must not take the choice
    /// of an earlier one).
    #[must_use]
    pub fn is_for(&self, t0: f64) -> bool {
        // the first sample's time is `t0 + 0·dt`, `t0` itself
        self.trajectory
            .first()
            .is_some_and(|p| (p.t - t0).abs() <= 1e-9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_feasibility::FeasibilityConfig;
    use amble_sampling::{CandidateSpec, Longitudinal, SamplingConfig};
    use amble_world::{Motion, Obstacle, ObstacleKind, Pose, Shape};

    /// A straight walkway (|d| ≤ 1.1 m) with a post at `x = 3`, and three
    /// candidates from `s = 0` at 1 m/s: 0 keeps its speed, 1 slows to
    /// 0.4 m/s (meets the post later), 2 swerves out of the corridor (meets
    /// nothing but leaves the walkway).
    fn scene() -> (World, Checker, CandidateBatch, FeasibilityReport) {
        let device = amble_device::bundled_walker();
        let post = Obstacle {
            id: 7,
            kind: ObstacleKind::Static,
            label: "post".into(),
            shapes: vec![Shape::Circle {
                radius: 0.3,
                center: [0.0, 0.0],
            }],
            motion: Motion::Static(Pose {
                x: 3.0,
                y: 0.0,
                theta: 0.0,
            }),
        };
        let world = crate::fixture::walkway(1.1, vec![post]);
        let sampling = SamplingConfig::default();
        let spec = |s_d1: f64, d_end: f64| CandidateSpec {
            t_end: sampling.horizon,
            longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: 0.0 },
            d_end,
            index: [0; 3],
        };
        let specs = [spec(1.0, 0.0), spec(0.4, 0.0), spec(1.0, 3.0)];
        let mut batch = crate::fixture::sampled(&specs);
        amble_sampling::to_cartesian(&mut batch, &world.reference);
        // only the collision check, so that every candidate fails it alone
        let config = FeasibilityConfig {
            checks: amble_feasibility::Checks::from_set(ReasonSet::only(Reason::Collision)),
            ..FeasibilityConfig::default()
        };
        let mut checker = Checker::new(config, &device).unwrap();
        let mut report = FeasibilityReport::default();
        checker.check(&batch, &world, 0.0, &mut report);
        (world, checker, batch, report)
    }

    #[test]
    fn the_candidate_meeting_the_obstacle_latest_is_kept() {
        let (world, checker, batch, report) = scene();
        let only = ReasonSet::only(Reason::Collision);
        assert!(report.per_candidate.iter().all(|s| *s == only));
        let costs = vec![CostTerms::default(); 3];
        let mut ev = Evasion::with_samples(batch.samples);
        let found = ev.find(
            &checker,
            Checked::new(&batch, &report, &costs),
            &world,
            40.0,
            5.0,
        );
        assert!(found);
        // the slower one, not the swerve out of the corridor
        assert_eq!(ev.candidate, Some(1));
        let hit = |c| checker.first_contact(&batch, c).unwrap();
        assert!(hit(1) > hit(0), "{} vs {}", hit(1), hit(0));
        assert_eq!(ev.first_contact, Some(hit(1)));
        // its samples, from the plan's start time
        assert_eq!(ev.trajectory.len(), batch.samples);
        assert!((ev.trajectory[0].t - 5.0).abs() < 1e-12);
        // it beats a stop that collides sooner, not one that collides later
        // or not at all
        assert!(ev.beats(Some(hit(0))));
        assert!(!ev.beats(Some(hit(1))));
        assert!(!ev.beats(None));
    }

    #[test]
    fn unchecked_beyond_the_end_or_otherwise_failing_candidates_are_not_kept() {
        let (world, checker, batch, mut report) = scene();
        let costs = vec![CostTerms::default(); 3];
        let mut ev = Evasion::with_samples(batch.samples);
        // not checked (a lazy cycle's unchecked candidates have no reason)
        let unchecked = FeasibilityReport {
            per_candidate: vec![ReasonSet::EMPTY; 3],
            ..FeasibilityReport::default()
        };
        assert!(!ev.find(
            &checker,
            Checked::new(&batch, &unchecked, &costs),
            &world,
            40.0,
            0.0
        ));
        assert!(ev.trajectory.is_empty() && ev.first_contact.is_none());
        assert!(!ev.beats(Some(0.0)) && !ev.is_for(0.0));
        // past the route's hard end (both in-corridor candidates pass 1 m)
        assert!(!ev.find(
            &checker,
            Checked::new(&batch, &report, &costs),
            &world,
            1.0,
            0.0
        ));
        // failing a limit as well
        report.per_candidate[1].insert(Reason::Jerk);
        assert!(ev.find(
            &checker,
            Checked::new(&batch, &report, &costs),
            &world,
            40.0,
            2.0
        ));
        assert_eq!(ev.candidate, Some(0));
        assert!(ev.is_for(2.0) && !ev.is_for(2.1));
    }
}
