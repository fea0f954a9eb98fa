//! A planning session for a device: one [`Planner`] and the previous plan,
//! fed a [`Measurement`] each cycle. It continues from the previous plan
//! while the device tracks it and re-initialises from the measurement when
//! it does not, and says which it did ([`StartMode`]).
//!
//! The closed loop of `amble-eval` plans each cycle from the previous plan's
//! sample at the cycle's time (ALGORITHM.md §0: "state ξ0 (measured or
//! previous plan at t0)"), which keeps position, velocity and acceleration
//! continuous across replans. A session does the same while the measured
//! state lies within the [`Tolerance`] of that sample; past it the plan no
//! longer describes the device, and the cycle starts from the measurement,
//! projected onto the path, without a previous plan (as a first cycle).

use amble_path::CartesianState;
use amble_world::{GoalKind, GoalRegion, Task, World};

use crate::error::PlanError;
use crate::plan::{Plan, PlanningState, TrajectoryPoint};
use crate::planner::Planner;

/// What the device measured at one instant (odometry, localisation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Time, s (the clock of the world's agents and of the plans).
    pub t: f64,
    /// Position x, m (world frame).
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Speed along the heading, m/s.
    pub speed: f64,
    /// Tangential acceleration, m/s².
    pub accel: f64,
}

/// How far the measured state may lie from the previous plan's sample at
/// the same time for the session to continue from the plan.
///
/// The defaults each let the device drift about 0.2 m, the default safety
/// margin ([`FeasibilityConfig::safety_margin`](amble_feasibility::FeasibilityConfig)),
/// from the plan within a second at a walker's pace: beyond that the
/// clearance the plan kept is used up and it no longer describes the
/// device.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tolerance {
    /// Position error, m (Euclidean). Default 0.2.
    pub position: f64,
    /// Heading error, rad (wrapped). Default 0.2 (≈ 11°: 0.2 m sideways
    /// after a metre).
    pub heading: f64,
    /// Speed error, m/s. Default 0.2 (0.2 m along the path after a
    /// second).
    pub speed: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            position: 0.2,
            heading: 0.2,
            speed: 0.2,
        }
    }
}

impl Tolerance {
    /// Checks that every bound is finite and `> 0`.
    ///
    /// # Errors
    /// [`SessionError::Tolerance`] naming the field.
    pub fn validate(&self) -> Result<(), SessionError> {
        for (field, value) in [
            ("tolerance.position", self.position),
            ("tolerance.heading", self.heading),
            ("tolerance.speed", self.speed),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SessionError::Tolerance { field, value });
            }
        }
        Ok(())
    }
}

/// Why a cycle started from the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Reinit {
    /// No previous plan: the session's first cycle, or the first after
    /// [`Session::reset`] or after a refused cycle.
    NoPlan,
    /// The measurement's time lies outside the previous plan's span.
    OutsidePlan {
        /// The measurement's time, s.
        t: f64,
        /// The plan's first time, s.
        start: f64,
        /// The plan's last time, s.
        end: f64,
    },
    /// The position error exceeds [`Tolerance::position`].
    Position {
        /// The error, m.
        error: f64,
        /// The tolerance, m.
        tolerance: f64,
    },
    /// The heading error exceeds [`Tolerance::heading`].
    Heading {
        /// The error, rad.
        error: f64,
        /// The tolerance, rad.
        tolerance: f64,
    },
    /// The speed error exceeds [`Tolerance::speed`].
    Speed {
        /// The error, m/s.
        error: f64,
        /// The tolerance, m/s.
        tolerance: f64,
    },
    /// The world's reference path is not the one the previous plan was
    /// made on (its Frenet coordinates mean nothing on the new one).
    PathChanged,
}

/// Where a cycle started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StartMode {
    /// From the previous plan's sample at the measurement's time (the
    /// measured state was within the tolerance): position, velocity and
    /// acceleration continue the plan, and the plan is the cycle's
    /// previous plan.
    Continued,
    /// From the measurement, projected onto the path (curvature and
    /// lateral acceleration taken as 0), with no previous plan.
    Reinitialised(Reinit),
}

/// A session could not be set up or a cycle was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// A tracking tolerance is not finite and positive.
    #[error("session `{field}` = {value} is invalid: must be finite and > 0")]
    Tolerance {
        /// Dotted name of the field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The planner refused the cycle's state (a measurement field NaN or
    /// out of range, the device off the path or facing away from it).
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// The outcome of [`Session::cycle`].
#[derive(Debug, Clone, Copy)]
pub struct CycleReport<'a> {
    /// The new plan (also the next cycle's previous plan).
    pub plan: &'a Plan,
    /// Whether the cycle continued the previous plan or started afresh.
    pub mode: StartMode,
    /// The start state the cycle planned from.
    pub start: TrajectoryPoint,
}

/// A planner that keeps its previous plan and chooses each cycle's start
/// state itself.
///
/// The closed loop of `amble-eval` plans each cycle from the previous
/// plan's sample at the cycle's time (ALGORITHM.md §0: "state ξ0 (measured
/// or previous plan at t0)"), which keeps position, velocity and
/// acceleration continuous across replans. A session does the same while
/// the measured state lies within the [`Tolerance`] of that sample
/// ([`StartMode::Continued`]); past it, on a new reference path, or outside
/// the plan's span the plan no longer describes the device, and the cycle
/// starts from the measurement, projected onto the path, without a previous
/// plan, as a first cycle does ([`StartMode::Reinitialised`]).
#[derive(Debug)]
pub struct Session {
    planner: Planner,
    tolerance: Tolerance,
    goal: GoalRegion,
    /// Latest plan; valid when `has_plan`.
    current: Plan,
    /// Buffer the next plan is written into.
    next: Plan,
    has_plan: bool,
    /// Control points and length of the path `current` was made on.
    path_key: (Vec<[f64; 2]>, f64),
}

/// A goal that asks for nothing: the device keeps its pace until the
/// route's end, where the planner stops it.
fn open_goal() -> GoalRegion {
    GoalRegion {
        kind: GoalKind::Region,
        shapes: Vec::new(),
        time: None,
        velocity: None,
        orientation: None,
        s_goal: f64::INFINITY,
    }
}

impl Session {
    /// A session with the default [`Tolerance`] and no goal (the device
    /// keeps its pace and stops before the route's end).
    #[must_use]
    pub fn new(planner: Planner) -> Self {
        Self {
            planner,
            tolerance: Tolerance::default(),
            goal: open_goal(),
            current: Plan::default(),
            next: Plan::default(),
            has_plan: false,
            path_key: (Vec::new(), f64::NAN),
        }
    }

    /// A session with the given tolerance.
    ///
    /// # Errors
    /// [`SessionError::Tolerance`] for a bound that is not finite and > 0.
    pub fn with_tolerance(planner: Planner, tolerance: Tolerance) -> Result<Self, SessionError> {
        tolerance.validate()?;
        Ok(Self {
            tolerance,
            ..Self::new(planner)
        })
    }

    /// Sets the goal ([`amble_world::goal_region`]; `None`: no goal). A
    /// goal that asks for a stop brings the device to rest in it; its time
    /// window, if any, sets the pace ([`Planner::desired_speed`]).
    pub fn set_goal(&mut self, goal: Option<GoalRegion>) {
        self.goal = goal.unwrap_or_else(open_goal);
    }

    /// The tracking tolerance.
    #[must_use]
    pub fn tolerance(&self) -> Tolerance {
        self.tolerance
    }

    /// The planner.
    #[must_use]
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// The latest plan (`None` before the first cycle and after
    /// [`reset`](Self::reset)).
    #[must_use]
    pub fn plan(&self) -> Option<&Plan> {
        self.has_plan.then_some(&self.current)
    }

    /// Forgets the previous plan: the next cycle starts from its
    /// measurement ([`Reinit::NoPlan`]).
    pub fn reset(&mut self) {
        self.has_plan = false;
    }

    /// Where the next cycle would start for `m` on `world`: the previous
    /// plan's sample (continued) or the measurement (re-initialised).
    ///
    /// # Errors
    /// [`PlanError::NonFiniteState`] naming a measurement field that is
    /// NaN or infinite; a measurement the path cannot express
    /// ([`PlanError::OffPath`]).
    pub fn start_for(
        &self,
        m: &Measurement,
        world: &World,
    ) -> Result<(TrajectoryPoint, StartMode), PlanError> {
        for (field, value) in [
            ("t", m.t),
            ("x", m.x),
            ("y", m.y),
            ("heading", m.heading),
            ("speed", m.speed),
            ("accel", m.accel),
        ] {
            if !value.is_finite() {
                return Err(PlanError::NonFiniteState { field, value });
            }
        }
        let reinit = match self.continuation(m, world) {
            Ok(p) => return Ok((p, StartMode::Continued)),
            Err(why) => why,
        };
        let c = CartesianState {
            x: m.x,
            y: m.y,
            theta: m.heading,
            kappa: 0.0,
            v: m.speed,
            a: m.accel,
        };
        let p = self.planner.initial_point(&c, m.t, world)?;
        Ok((p, StartMode::Reinitialised(reinit)))
    }

    /// The previous plan's sample at `m.t` if the device tracks it.
    fn continuation(&self, m: &Measurement, world: &World) -> Result<TrajectoryPoint, Reinit> {
        if !self.has_plan {
            return Err(Reinit::NoPlan);
        }
        let (Some(first), Some(last)) = (
            self.current.trajectory.first(),
            self.current.trajectory.last(),
        ) else {
            return Err(Reinit::NoPlan);
        };
        if m.t < first.t - 1e-9 || m.t > last.t + 1e-9 {
            return Err(Reinit::OutsidePlan {
                t: m.t,
                start: first.t,
                end: last.t,
            });
        }
        let path = &world.reference;
        if path.control_points() != self.path_key.0.as_slice()
            || path.length().to_bits() != self.path_key.1.to_bits()
        {
            return Err(Reinit::PathChanged);
        }
        let mut p = self.current.sample_at(m.t).ok_or(Reinit::NoPlan)?;
        p.t = m.t;
        let tol = &self.tolerance;
        let position = (m.x - p.x).hypot(m.y - p.y);
        if position > tol.position {
            return Err(Reinit::Position {
                error: position,
                tolerance: tol.position,
            });
        }
        let heading = amble_path::wrap_angle(m.heading - p.theta).abs();
        if heading > tol.heading {
            return Err(Reinit::Heading {
                error: heading,
                tolerance: tol.heading,
            });
        }
        let speed = (m.speed - p.v).abs();
        if speed > tol.speed {
            return Err(Reinit::Speed {
                error: speed,
                tolerance: tol.speed,
            });
        }
        Ok(p)
    }

    /// One planning cycle from measurement `m` on `world` (the world as
    /// perceived now, its agents' times on the measurement's clock).
    ///
    /// # Errors
    /// [`SessionError::Plan`] when the planner refuses the state (a NaN
    /// measurement field, named; the device off the path or facing away
    /// from it). The previous plan is then forgotten.
    pub fn cycle(
        &mut self,
        m: &Measurement,
        world: &World,
    ) -> Result<CycleReport<'_>, SessionError> {
        let (start, mode) = match self.start_for(m, world) {
            Ok(v) => v,
            Err(e) => {
                self.has_plan = false;
                return Err(e.into());
            }
        };
        let task = Task {
            initial: start.cartesian(),
            t0: m.t,
            goal: self.goal.clone(),
            time_limit: f64::INFINITY,
        };
        let continued = mode == StartMode::Continued;
        let input = PlanningState {
            t: m.t,
            cartesian: start.cartesian(),
            // a continued cycle starts exactly on the plan; a re-initialised
            // one is projected by the planner, which also refuses a
            // heading facing away from the path
            frenet: continued.then_some(start),
            desired_speed: self.planner.desired_speed(&task, &start, m.t),
            stop_at: self.planner.stop_at(&task),
            goal: self.planner.goal_window(&task, world),
        };
        let previous = continued.then_some(&self.current);
        if let Err(e) = self
            .planner
            .plan_into(&input, world, previous, &mut self.next)
        {
            self.has_plan = false;
            return Err(e.into());
        }
        std::mem::swap(&mut self.current, &mut self.next);
        self.has_plan = true;
        if !continued {
            let path = &world.reference;
            self.path_key.0.clear();
            self.path_key.0.extend_from_slice(path.control_points());
            self.path_key.1 = path.length();
        }
        Ok(CycleReport {
            plan: &self.current,
            mode,
            start,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Method, PlannerConfig};
    use amble_world::WorldBuilder;

    fn world() -> World {
        WorldBuilder::new(vec![[0.0, 0.0], [30.0, 0.0]])
            .constant_widths(1.2, 1.2)
            .build()
            .unwrap()
    }

    fn session() -> Session {
        let planner = Planner::new(
            PlannerConfig::for_method(Method::Proposed),
            amble_device::bundled_walker(),
        )
        .unwrap();
        Session::new(planner)
    }

    fn at(p: &TrajectoryPoint) -> Measurement {
        Measurement {
            t: p.t,
            x: p.x,
            y: p.y,
            heading: p.theta,
            speed: p.v,
            accel: p.a,
        }
    }

    const START: Measurement = Measurement {
        t: 0.0,
        x: 2.0,
        y: 0.1,
        heading: 0.0,
        speed: 0.5,
        accel: 0.0,
    };

    /// The plan's sample at `t` (the state a device following it exactly
    /// would be in).
    fn on_plan(s: &Session, t: f64) -> TrajectoryPoint {
        let mut p = s.plan().unwrap().sample_at(t).unwrap();
        p.t = t;
        p
    }

    #[test]
    fn continues_under_small_tracking_error_from_the_plan_not_the_measurement() {
        let w = world();
        let mut s = session();
        let r = s.cycle(&START, &w).unwrap();
        assert_eq!(r.mode, StartMode::Reinitialised(Reinit::NoPlan));
        assert!((r.start.x - 2.0).abs() < 1e-9 && (r.start.d - 0.1).abs() < 1e-6);
        assert!((r.start.v - 0.5).abs() < 1e-9);
        for k in 1..=5 {
            let t = 0.1 * f64::from(k);
            let want = on_plan(&s, t);
            let mut m = at(&want);
            // within every bound, not at it
            m.x += 0.1;
            m.y -= 0.05;
            m.heading += 0.1;
            m.speed += 0.1;
            let r = s.cycle(&m, &w).unwrap();
            assert_eq!(r.mode, StartMode::Continued, "cycle {k}");
            // the start is the plan's sample: exact continuity
            assert_eq!(r.start, want, "cycle {k}");
            assert_eq!(r.plan.trajectory[0].s.to_bits(), want.s.to_bits());
        }
    }

    /// A change to a measurement, and the re-initialisation it must cause.
    type Case = (fn(&mut Measurement), fn(&Reinit) -> bool);

    #[test]
    fn reinitialises_past_each_tolerance_from_the_measurement() {
        let w = world();
        let cases: [Case; 3] = [
            (
                |m| m.y += 0.3,
                |r| matches!(r, Reinit::Position { error, .. } if (error - 0.3).abs() < 1e-9),
            ),
            (
                |m| m.heading -= 0.25,
                |r| matches!(r, Reinit::Heading { error, .. } if (error - 0.25).abs() < 1e-9),
            ),
            (
                |m| m.speed += 0.3,
                |r| matches!(r, Reinit::Speed { error, .. } if (error - 0.3).abs() < 1e-9),
            ),
        ];
        for (i, (perturb, want)) in cases.iter().enumerate() {
            let mut s = session();
            s.cycle(&START, &w).unwrap();
            let mut m = at(&on_plan(&s, 0.1));
            perturb(&mut m);
            let r = s.cycle(&m, &w).unwrap();
            let StartMode::Reinitialised(why) = r.mode else {
                panic!("case {i}: continued");
            };
            assert!(want(&why), "case {i}: {why:?}");
            // the start is the measurement, projected
            assert!((r.start.x - m.x).abs() < 1e-12 && (r.start.y - m.y).abs() < 1e-12);
            assert!(
                (r.start.v - m.speed).abs() < 1e-12 && (r.start.theta - m.heading).abs() < 1e-12
            );
            assert!((r.start.d - m.y).abs() < 1e-6, "case {i}");
        }
    }

    #[test]
    fn reset_time_outside_the_plan_and_a_new_path_reinitialise() {
        let w = world();
        let mut s = session();
        s.cycle(&START, &w).unwrap();
        let m = at(&on_plan(&s, 0.1));
        s.reset();
        assert!(s.plan().is_none());
        assert_eq!(
            s.cycle(&m, &w).unwrap().mode,
            StartMode::Reinitialised(Reinit::NoPlan)
        );
        let late = Measurement { t: 10.0, ..m };
        assert!(matches!(
            s.cycle(&late, &w).unwrap().mode,
            StartMode::Reinitialised(Reinit::OutsidePlan { .. })
        ));
        let m = at(&on_plan(&s, 10.1));
        let other = WorldBuilder::new(vec![[0.0, 0.0], [15.0, 0.0], [30.0, 2.0]])
            .constant_widths(1.2, 1.2)
            .build()
            .unwrap();
        assert_eq!(
            s.cycle(&m, &other).unwrap().mode,
            StartMode::Reinitialised(Reinit::PathChanged)
        );
        // the same path rebuilt from the same data is the same path
        let m = at(&on_plan(&s, 10.2));
        let again = WorldBuilder::new(vec![[0.0, 0.0], [15.0, 0.0], [30.0, 2.0]])
            .constant_widths(1.2, 1.2)
            .build()
            .unwrap();
        assert_eq!(s.cycle(&m, &again).unwrap().mode, StartMode::Continued);
    }

    #[test]
    fn refuses_bad_measurements_and_tolerances_naming_them() {
        let w = world();
        let mut s = session();
        let bad = Measurement {
            heading: f64::NAN,
            ..START
        };
        let e = s.cycle(&bad, &w).unwrap_err();
        assert!(
            matches!(
                e,
                SessionError::Plan(PlanError::NonFiniteState {
                    field: "heading",
                    ..
                })
            ),
            "{e}"
        );
        // facing away from the path
        let back = Measurement {
            heading: 3.0,
            ..START
        };
        assert!(matches!(
            s.cycle(&back, &w),
            Err(SessionError::Plan(PlanError::HeadingReversed { .. }))
        ));
        let planner =
            Planner::new(PlannerConfig::default(), amble_device::bundled_walker()).unwrap();
        let e = Session::with_tolerance(
            planner,
            Tolerance {
                speed: 0.0,
                ..Tolerance::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                SessionError::Tolerance {
                    field: "tolerance.speed",
                    ..
                }
            ),
            "{e}"
        );
    }
}
