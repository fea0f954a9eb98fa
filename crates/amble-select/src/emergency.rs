//! The emergency stop (ALGORITHM.md §5: "if none is feasible, an emergency
//! stop within the device limits"): a ladder of stopping manoeuvres, the
//! least violating of the limits taken, and full braking where the gentler
//! stop would collide.

use amble_device::Limits;
use amble_feasibility::{Checker, Reason};
use amble_sampling::{
    CandidateBatch, CandidateSpec, FrenetStart, LateralMode, Longitudinal, SamplingConfig,
};
use amble_world::World;

use crate::evade::{Checked, Evasion};
use crate::trajectory::{TrajectoryPoint, write_row};

/// How much a metre past the route's hard end counts against an emergency
/// stop, against one m/s² over the brake limit (or m/s³ over the jerk
/// limit): leaving the walkway is worse than braking a little harder.
pub const PAST_END_WEIGHT: f64 = 100.0;

/// Options of the ladder: the stop, six longer ones, three partial stops
/// and three to rest at the route's hard end.
const OPTIONS: usize = 13;

/// The emergency stop's reused buffers (its options and their batch), so
/// that a stop allocates nothing once reserved.
#[derive(Debug, Default, Clone)]
pub struct EmergencyStop {
    specs: Vec<CandidateSpec>,
    scratch: CandidateBatch,
    /// The cycle's latest-hit candidate ([`keep_evasion`](Self::keep_evasion)).
    evasion: Evasion,
}

/// What a stop is planned from: the cycle's start and the device.
#[derive(Debug, Clone, Copy)]
pub struct StopInput<'a> {
    /// The cycle's start in the Frenet frame.
    pub start: &'a FrenetStart,
    /// The lateral parameterisation of the cycle.
    pub mode: LateralMode,
    /// Grid, horizon and `t_min`.
    pub sampling: &'a SamplingConfig,
    /// The device's limits (brake and longitudinal jerk).
    pub limits: &'a Limits,
    /// The route's hard end, m.
    pub hard_end: f64,
    /// Start time of the plan, s.
    pub t0: f64,
}

impl EmergencyStop {
    /// Buffers for grids of `samples` samples.
    #[must_use]
    pub fn with_samples(samples: usize) -> Self {
        let mut scratch = CandidateBatch::default();
        scratch.reserve(OPTIONS, samples);
        Self {
            specs: Vec::with_capacity(OPTIONS),
            scratch,
            evasion: Evasion::with_samples(samples),
        }
    }

    /// Keeps the latest-hit candidate of a cycle in which every candidate
    /// failed ([`Evasion::find`], with the cycle's `t0`), for
    /// [`plan`](Self::plan) to take over a stop that collides sooner.
    /// Returns whether one was found.
    pub fn keep_evasion(
        &mut self,
        checker: &Checker,
        set: Checked<'_>,
        world: &World,
        hard_end: f64,
        t0: f64,
    ) -> bool {
        self.evasion.find(checker, set, world, hard_end, t0)
    }

    /// A stopping manoeuvre within the device's brake limit `a_b`, written
    /// to `out`: velocity keeping to `ṡ = 0` over `T = max(2ṡ0/a_b, t_min)`
    /// (peak deceleration 0.75 a_b), or, if that exceeds the horizon H, to
    /// `ṡ1 = ṡ0 − 0.95 a_b H/1.5` at H; the lateral offset is held.
    ///
    /// From a start with acceleration that stop can brake harder than
    /// `a_b`, exceed the jerk limit or roll backwards, so it is the first of
    /// a few options (the same stop over longer times up to H, then gentler
    /// partial stops at H); the first that keeps `s̈ ≥ −a_b`, `|s⃛| ≤ j_max`
    /// and `ṡ ≥ 0` and stays short of the route's hard end is taken (two
    /// more options come to rest exactly at that end, for a stop the others
    /// would carry past it). When none does (a start outside the limits,
    /// or standing with a negative acceleration), the options are tried
    /// again from the start with `s̈0 = 0`, and the least violating of all
    /// is taken (the violation: the largest excess over `a_b` or `j_max`
    /// in m/s² or m/s³, backward speed in m/s, or distance past the end in
    /// m, [`PAST_END_WEIGHT`]). Where that stop collides (against the world
    /// the checker was prepared for) and full braking does not, full
    /// braking is taken (`hard_brake`).
    ///
    /// Where that stop collides too, the candidate
    /// [`keep_evasion`](Self::keep_evasion) kept for this cycle (the same
    /// `t0`) is written instead when it meets its first obstacle later
    /// ([`Evasion::beats`]); returns whether it was.
    pub fn plan(
        &mut self,
        input: &StopInput<'_>,
        checker: &Checker,
        world: &World,
        out: &mut Vec<TrajectoryPoint>,
    ) -> bool {
        let contact = self.stop(input, checker, world, out);
        let evade = self.evasion.is_for(input.t0) && self.evasion.beats(contact);
        if evade {
            out.clone_from(&self.evasion.trajectory);
        }
        evade
    }

    /// The stop of [`plan`](Self::plan) written to `out`; its first contact
    /// with an obstacle, s after the start (`None` when it meets none, or
    /// no stop could be written).
    fn stop(
        &mut self,
        input: &StopInput<'_>,
        checker: &Checker,
        world: &World,
        out: &mut Vec<TrajectoryPoint>,
    ) -> Option<f64> {
        let (cfg, start, mode) = (input.sampling, input.start, input.mode);
        let a = input.limits.brake_limit().max(1e-3);
        self.push_options(input, a);
        let Some((level, c)) = self.least_violating(input, a) else {
            out.clear();
            return None;
        };
        let level_start = FrenetStart {
            s_dd: 0.0,
            ..*start
        };
        let from = if level { &level_start } else { start };
        let spec = [self.specs[c]];
        if amble_sampling::fill(&mut self.scratch, cfg.grid(), from, &spec, mode).is_ok() {
            amble_sampling::to_cartesian(&mut self.scratch, &world.reference);
            let collides = checker
                .check_candidate(&self.scratch, world, 0)
                .contains(Reason::Collision);
            if collides && self.hard_brake(input, checker, world, a, out) {
                return None;
            }
            write_row(&self.scratch, 0, input.t0, out);
            checker.first_contact(&self.scratch, 0)
        } else {
            out.clear();
            None
        }
    }

    /// The ladder's options into `specs` (see [`plan`](Self::plan)).
    fn push_options(&mut self, input: &StopInput<'_>, a: f64) {
        let (cfg, start, hard_end) = (input.sampling, input.start, input.hard_end);
        // the quartic's peak deceleration is 1.5·Δv/T (for s̈0 = 0): stop in
        // T = 2ṡ0/a (0.75 a), or, when that is longer than the horizon, shed
        // as much speed as 0.95 a allows within it
        let t_full = 2.0 * start.s_d / a;
        let (t_stop, s_d1) = if t_full <= cfg.horizon {
            (t_full.max(cfg.t_min.min(cfg.horizon)), 0.0)
        } else {
            (
                cfg.horizon,
                (start.s_d - 0.95 * a * cfg.horizon / 1.5).max(0.0),
            )
        };
        let spec = |t_end: f64, s_d1: f64| CandidateSpec {
            t_end,
            longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: 0.0 },
            d_end: start.d,
            index: [u16::MAX; 3],
        };
        self.specs.clear();
        self.specs.push(spec(t_stop, s_d1));
        for k in 1..=6 {
            let t_end = t_stop + (cfg.horizon - t_stop) * f64::from(k) / 6.0;
            self.specs.push(spec(t_end, s_d1));
        }
        for f in [0.75, 0.5, 0.25] {
            let shed = f * 0.95 * a * cfg.horizon / 1.5;
            self.specs
                .push(spec(cfg.horizon, (start.s_d - shed).max(0.0)));
        }
        // and to rest exactly at the route's hard end, for a stop that the
        // free stops would carry past it
        if start.s < hard_end && hard_end.is_finite() {
            // the quintic to rest over the gap at about the mean speed of a
            // free stop, and over the free stop's and the horizon's times
            let t_gap = (2.5 * (hard_end - start.s) / start.s_d.max(1e-3))
                .clamp(cfg.t_min.min(cfg.horizon), cfg.horizon);
            for t_end in [t_gap, t_stop, cfg.horizon] {
                self.specs.push(CandidateSpec {
                    t_end,
                    longitudinal: Longitudinal::Position {
                        s1: hard_end,
                        s_d1: 0.0,
                        s_dd1: 0.0,
                    },
                    d_end: start.d,
                    index: [u16::MAX; 3],
                });
            }
        }
    }

    /// The option that leaves the limits least, from the start as it is
    /// (`false`) or levelled to `s̈0 = 0` (`true`, tried only when no option
    /// from the start keeps every limit), and its index in `specs`.
    fn least_violating(&mut self, input: &StopInput<'_>, a: f64) -> Option<(bool, usize)> {
        let (cfg, start, mode, hard_end) =
            (input.sampling, input.start, input.mode, input.hard_end);
        let jerk = input.limits.j_long_max.unwrap_or(f64::INFINITY);
        // how far a row leaves the limits (0 within them)
        let violation = |b: &CandidateBatch, c: usize| {
            b.row(c).fold(0.0_f64, |v, i| {
                let over = (-b.s_dd[i] - a)
                    .max(b.s_ddd[i].abs() - jerk)
                    .max(-b.s_d[i])
                    .max(PAST_END_WEIGHT * (b.s[i] - hard_end));
                if over.is_nan() {
                    f64::INFINITY
                } else {
                    v.max(over)
                }
            })
        };
        let level_start = FrenetStart {
            s_dd: 0.0,
            ..*start
        };
        let mut best: Option<(f64, bool, usize)> = None;
        for (level, from) in [(false, start), (true, &level_start)] {
            if best.is_some_and(|(v, _, _)| v <= 1e-9) {
                break;
            }
            if amble_sampling::fill(&mut self.scratch, cfg.grid(), from, &self.specs, mode).is_ok()
            {
                for c in 0..self.scratch.len() {
                    let v = violation(&self.scratch, c);
                    if best.is_none_or(|(b, _, _)| v < b - 1e-9) {
                        best = Some((v, level, c));
                    }
                }
            }
        }
        best.map(|(_, level, c)| (level, c))
    }

    /// Full braking when the comfort-shaped stop collides (issue 11): the
    /// deceleration steps to the brake limit `a_b` at once and stays there
    /// to rest, `ṡ(t) = ṡ0 − a_b t` (the quartic from `s̈0 = −a_b` to
    /// `(0, −a_b)` at `T = ṡ0/a_b`, or to `ṡ0 − a_b H` at the horizon),
    /// half the distance of the quartic stop with a peak of 0.75 `a_b`. It
    /// jumps the acceleration and the jerk at `t0`, so it is taken only when
    /// it does not collide (checked against the prepared world) while the
    /// gentler stop does. Returns whether it was written to `out`.
    fn hard_brake(
        &mut self,
        input: &StopInput<'_>,
        checker: &Checker,
        world: &World,
        a: f64,
        out: &mut Vec<TrajectoryPoint>,
    ) -> bool {
        let (cfg, start) = (input.sampling, input.start);
        let v0 = start.s_d.max(0.0);
        if v0 <= 1e-3 {
            return false;
        }
        let (t_end, s_d1) = if v0 / a <= cfg.horizon {
            ((v0 / a).max(1e-3), 0.0)
        } else {
            (cfg.horizon, v0 - a * cfg.horizon)
        };
        let from = FrenetStart { s_dd: -a, ..*start };
        let spec = [CandidateSpec {
            t_end,
            longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: -a },
            d_end: start.d,
            index: [u16::MAX; 3],
        }];
        if amble_sampling::fill(&mut self.scratch, cfg.grid(), &from, &spec, input.mode).is_err() {
            return false;
        }
        amble_sampling::to_cartesian(&mut self.scratch, &world.reference);
        let set = checker.check_candidate(&self.scratch, world, 0);
        if set.contains(Reason::Collision) || set.contains(Reason::Velocity) {
            return false;
        }
        write_row(&self.scratch, 0, input.t0, out);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_feasibility::FeasibilityConfig;
    use amble_path::ReferencePath;
    use amble_world::{Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile};

    /// A straight walkway with a wall across it `gap` m ahead of the
    /// walker's front at `x = 5`, and the checker prepared for it.
    fn blocked(gap: f64) -> (World, Checker, amble_device::DeviceModel) {
        let device = amble_device::bundled_walker();
        let wall = Obstacle {
            id: 1,
            kind: ObstacleKind::Static,
            label: "wall".into(),
            shapes: vec![Shape::Rectangle {
                length: 0.2,
                width: 4.0,
                center: [0.0, 0.0],
                orientation: 0.0,
            }],
            motion: Motion::Static(Pose {
                x: 5.0 + device.front_extent() + gap + 0.1,
                y: 0.0,
                theta: 0.0,
            }),
        };
        let world = World {
            name: "wall".into(),
            reference: ReferencePath::from_polyline(&[[0.0, 0.0], [40.0, 0.0]]).unwrap(),
            corridor: Corridor::constant(-1.1, 1.1).unwrap(),
            obstacles: vec![wall],
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        let checker = Checker::new(FeasibilityConfig::default(), &device).unwrap();
        (world, checker, device)
    }

    fn stop(gap: f64, s_d: f64, s_dd: f64) -> (Vec<TrajectoryPoint>, amble_device::DeviceModel) {
        let (world, mut checker, device) = blocked(gap);
        let sampling = SamplingConfig::default();
        let start = FrenetStart {
            s: 5.0,
            s_d,
            s_dd,
            ..FrenetStart::default()
        };
        let mut probe = CandidateBatch::default();
        let spec = [CandidateSpec {
            t_end: sampling.horizon,
            longitudinal: Longitudinal::VelocityKeeping {
                s_d1: s_d,
                s_dd1: 0.0,
            },
            d_end: 0.0,
            index: [0; 3],
        }];
        let mode = LateralMode::LowSpeed;
        amble_sampling::fill(&mut probe, sampling.grid(), &start, &spec, mode).unwrap();
        amble_sampling::to_cartesian(&mut probe, &world.reference);
        checker.prepare(&probe, &world, 0.0);
        let input = StopInput {
            start: &start,
            mode,
            sampling: &sampling,
            limits: &device.limits,
            hard_end: f64::INFINITY,
            t0: 0.0,
        };
        let mut out = Vec::new();
        EmergencyStop::with_samples(sampling.grid().samples())
            .plan(&input, &checker, &world, &mut out);
        assert_eq!(out.len(), sampling.grid().samples());
        (out, device)
    }

    /// The stop never speeds up or reverses, keeps its lateral offset and
    /// brakes within the device's limit; from rest-reachable speeds it
    /// ends at rest.
    #[test]
    fn the_stop_is_monotone_and_within_the_brake_limit() {
        for (s_d, s_dd) in [(0.3, 0.0), (0.8, 0.0), (1.3, 0.0)] {
            let (traj, device) = stop(0.1, s_d, s_dd);
            let brake = device.limits.brake_limit();
            for w in traj.windows(2) {
                assert!(w[1].s_d <= w[0].s_d + 1e-9, "{s_d}/{s_dd}: speeds up");
                assert!(w[1].s >= w[0].s - 1e-9, "{s_d}/{s_dd}: reverses");
            }
            for p in &traj {
                assert!(p.s_dd >= -brake - 1e-9, "{s_d}/{s_dd}: {} m/s²", p.s_dd);
                assert!(p.d.abs() < 1e-9 && p.x.is_finite() && p.v.is_finite());
            }
            if s_d < 1.0 {
                assert!(traj.last().unwrap().s_d.abs() < 1e-6, "{s_d}/{s_dd}");
            }
        }
    }

    /// Where the gentle stop (from 1 m/s over the 3 s horizon, about
    /// 1.6 m) reaches a wall that full braking (1 m at 0.5 m/s²) stops
    /// short of, full braking is taken.
    #[test]
    fn full_braking_where_the_gentle_stop_collides() {
        let (free, _) = stop(5.0, 1.0, 0.0);
        let (walled, device) = stop(1.45, 1.0, 0.0);
        let travel = |t: &[TrajectoryPoint]| t.last().unwrap().s - t[0].s;
        assert!(
            travel(&walled) < travel(&free) - 0.1,
            "{} vs {}",
            travel(&walled),
            travel(&free)
        );
        let brake = device.limits.brake_limit();
        assert!((walled[0].s_dd + brake).abs() < 1e-9, "{}", walled[0].s_dd);
    }
}
