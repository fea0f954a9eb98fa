//! What the task asks of the speed, shared by every method: the desired
//! pace (the device's, arriving inside a goal's time window; or the peer's
//! rule), the stop at a destination and the baseline's stopping
//! candidates, and the route's hard end.

use amble_device::{DeviceKind, DeviceModel};
use amble_sampling::{CandidateSpec, FrenetStart, Longitudinal, SamplingConfig};
use amble_world::{GoalKind, StopProfile, Task, World};

/// How the desired speed `v_des` of a cycle is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesiredSpeedRule {
    /// The device's nominal pace (for a vehicle the larger of its profile's
    /// `desired_speed` and the task's initial speed, so that recorded
    /// traffic behind it is not made to run into it), changed only as far
    /// as needed to arrive inside the goal's time window (10 % inside each
    /// end, at most 1 s) and, for a vehicle, inside the goal's speed window, within
    /// ±5 m/s of the current speed (as the peer). A window of `[0, 1000]` s
    /// gives the pace, not a crawl.
    #[default]
    Pace,
    /// The peer's (Frenetix) rule: for a vehicle, the remaining distance to
    /// the goal over the remaining time to the middle of its time window,
    /// within ±5 m/s of the current speed (`configs/peer_compat.toml`).
    Peer,
}

/// The task side of the planner's configuration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// How the desired speed is chosen. Default [`DesiredSpeedRule::Pace`].
    pub desired_speed: DesiredSpeedRule,
    /// Share `∈ (0, 1]` of the device's braking limit used to come to rest
    /// at a destination or before the route's end (the stop's `a_b`,
    /// [`StopProfile`]); its jerk is the same share of the longitudinal
    /// jerk limit (twice `a_b` per second without one). Default 0.4 (was
    /// 0.5), chosen on the tuning set: the walker stops at 0.2 m/s²; with
    /// 0.5 the proposed method's `jerk_long` p95 on campus_walkway /
    /// corridor_pedestrians / junction_turn was 0.192 / 0.126 / 0.155 m/s³
    /// and its acceleration peak on corridor_pedestrians 0.236 m/s² (its
    /// braking into the stop), with 0.4 0.181 / 0.112 / 0.122 and 0.207;
    /// the baseline's within ±0.007, every goal reached at most 0.3 s later.
    pub stop_decel_share: f64,
    /// Add stopping candidates (`(s_stop, 0, 0)` at every horizon) to the
    /// baseline's grid while a stop is within reach: the peer's grid has
    /// only velocity-keeping ends and cannot put the device at rest at a
    /// point. Default true.
    pub stop_candidates: bool,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            desired_speed: DesiredSpeedRule::Pace,
            stop_decel_share: 0.4,
            stop_candidates: true,
        }
    }
}

/// The desired speed at arc length `s`, speed `v` and time `t` for `task`
/// (see [`DesiredSpeedRule`]), within `[0, v_max]` of the device. The stop
/// at a destination is not part of it: the planner caps the speed it aims
/// for with the stop's profile ([`stop_profile`]).
#[must_use]
pub fn desired_speed(
    rule: DesiredSpeedRule,
    device: &DeviceModel,
    task: &Task,
    s: f64,
    v: f64,
    t: f64,
) -> f64 {
    let vehicle = device.kind == DeviceKind::Vehicle;
    let pace = device.desired_speed;
    let goal = &task.goal;
    let region = goal.kind == GoalKind::Region;
    let out = match (rule, vehicle, goal.time) {
        (DesiredSpeedRule::Peer, true, Some(window)) if region => {
            let remaining_t = window.mid() - t;
            let remaining_s = goal.s_goal - s;
            let v_des = if remaining_t > 0.1 && remaining_s > 0.0 {
                remaining_s / remaining_t
            } else {
                pace
            };
            speed_window(goal.velocity, v_des).clamp(v - 5.0, v + 5.0)
        }
        (DesiredSpeedRule::Peer, _, _) => pace,
        (DesiredSpeedRule::Pace, _, _) => {
            let pace = if vehicle {
                pace.max(task.initial.v)
            } else {
                pace
            };
            let mut v_des = pace;
            if let (true, Some(w)) = (region, goal.time) {
                let remaining = goal.s_goal - s;
                // 10 % inside each end, at most a second: a [0, 1000] s
                // window must not hold the device back for 100 s
                let margin = (0.1 * (w.end - w.start).max(0.0)).min(1.0);
                let (early, late) = (w.start + margin, w.end - margin);
                if remaining > 0.0 {
                    // fast enough not to arrive after the window, slow
                    // enough not to arrive before it
                    if late - t > 0.1 {
                        v_des = v_des.max(remaining / (late - t));
                    }
                    if early - t > 0.1 {
                        v_des = v_des.min(remaining / (early - t));
                    }
                }
            }
            if vehicle && !goal.asks_for_stop() {
                // inside the goal's speed window, changed by at most 5 m/s
                // a cycle (as the peer's rule: without that step limit a
                // window of [-5, 5] m/s braked a car at 20 m/s at once and
                // it never reached the goal region, OSC_CutIn-1_2_T-1)
                v_des = speed_window(goal.velocity, v_des).clamp(v - 5.0, v + 5.0);
            }
            v_des
        }
    };
    out.clamp(0.0, device.limits.v_max)
}

/// `v` moved inside a goal's speed window, 10 % inside its ends.
fn speed_window(window: Option<amble_world::Interval>, v: f64) -> f64 {
    match window {
        Some(w) => {
            let margin = 0.1 * (w.end - w.start);
            v.clamp(w.start + margin, (w.end - margin).max(w.start + margin))
        }
        None => v,
    }
}

/// Where a task asks the device to be at rest: the goal's `s_goal` when the
/// goal asks for a stop ([`amble_world::GoalRegion::asks_for_stop`]).
#[must_use]
pub fn stop_at(task: &Task) -> Option<f64> {
    task.goal.asks_for_stop().then_some(task.goal.s_goal)
}

/// Where a region goal lies across the path: the lateral interval
/// `[d_lo, d_hi]` of its shapes along the normal at the arc length `s` of
/// its centre, the stretch `[entry, exit]` of the path along which the
/// normal crosses them, and the goal's time window ([`goal_window`]). A
/// plan that passes `s` outside the lateral interval, or that is outside
/// the goal all through the time window when the window closes within its
/// horizon, passes the destination by ([`crate::CostContext::goal`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalWindow {
    /// Arc length of the goal's centre on the reference path, m.
    pub s: f64,
    /// Lowest lateral offset inside the goal there, m.
    pub d_lo: f64,
    /// Highest lateral offset inside the goal there, m.
    pub d_hi: f64,
    /// Smallest arc length `≤ s` from which on the normal crosses the goal
    /// (to within [`GOAL_SCAN_STEP`]), m; `s` when `time` is `None`.
    pub entry: f64,
    /// Largest arc length `≥ s` up to which the normal crosses the goal, m;
    /// `s` when `time` is `None`.
    pub exit: f64,
    /// The goal's time window (absolute time, s); `None`: any time.
    pub time: Option<amble_world::Interval>,
}

/// Step of the lateral scan of [`goal_window`], and the precision of its
/// `entry` and `exit`, m.
pub const GOAL_SCAN_STEP: f64 = 0.05;

/// The [`GoalWindow`] of a region goal with shapes: the points
/// `r(s) + d·n(s)` for `d` in steps of 5 cm across the corridor (and 1 m
/// beyond each bound) are tested against the goal's shapes; at `s =
/// s_goal`, the run of points inside that lies nearest to the reference
/// (`d = 0`) gives `[d_lo, d_hi]`; for a goal with a time window, `entry`
/// and `exit` are where the normal stops crossing the goal before and
/// after `s_goal`, found by bisection to within [`GOAL_SCAN_STEP`] (the
/// goal taken as one stretch of the path; both `s_goal` without a window,
/// where nothing reads them). `None` for a survival goal, a goal without shapes (any position
/// past `s_goal`), a `s_goal` off the path, or shapes that the normal at
/// `s_goal` does not cross.
#[must_use]
pub fn goal_window(task: &Task, world: &World) -> Option<GoalWindow> {
    let goal = &task.goal;
    let s = goal.s_goal;
    let length = world.reference.length();
    if goal.kind != GoalKind::Region
        || goal.shapes.is_empty()
        || !s.is_finite()
        || s < 0.0
        || s > length
    {
        return None;
    }
    let (d_lo, d_hi) = normal_run(task, world, s)?;
    // the normal crosses the goal at `inside` and not at `outside`: halve
    // the gap until it is below the scan step
    let edge = |mut inside: f64, mut outside: f64| {
        if normal_run(task, world, outside).is_some() {
            return outside;
        }
        while (outside - inside).abs() > GOAL_SCAN_STEP {
            let mid = 0.5 * (inside + outside);
            if normal_run(task, world, mid).is_some() {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    // the stretch is only read with a time window (`deadline_miss`): the
    // bisection's two dozen scans are skipped without one
    let (entry, exit) = match goal.time {
        Some(_) => (edge(s, 0.0), edge(s, length)),
        None => (s, s),
    };
    Some(GoalWindow {
        s,
        d_lo,
        d_hi,
        entry,
        exit,
        time: goal.time,
    })
}

/// The lateral run `[d_lo, d_hi]` of the normal at `s` inside the task's
/// goal shapes that lies nearest to `d = 0` (see [`goal_window`]).
fn normal_run(task: &Task, world: &World, s: f64) -> Option<(f64, f64)> {
    let (right, left) = world.corridor.bounds(s);
    let (lo, hi) = (right.min(0.0) - 1.0, left.max(0.0) + 1.0);
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let steps = ((hi - lo) / GOAL_SCAN_STEP).ceil().min(1e5) as usize;
    let at = world.reference.eval(s);
    let inside = |k: usize| {
        let p = at.offset(lo + k as f64 * GOAL_SCAN_STEP);
        task.goal.shapes.iter().any(|sh| sh.contains(p))
    };
    // the inside point nearest to d = 0, then its run both ways
    let nearest = (0..=steps).filter(|&k| inside(k)).min_by(|&a, &b| {
        let da = (lo + a as f64 * GOAL_SCAN_STEP).abs();
        let db = (lo + b as f64 * GOAL_SCAN_STEP).abs();
        da.total_cmp(&db)
    })?;
    let (mut a, mut b) = (nearest, nearest);
    while a > 0 && inside(a - 1) {
        a -= 1;
    }
    while b < steps && inside(b + 1) {
        b += 1;
    }
    Some((
        lo + a as f64 * GOAL_SCAN_STEP,
        lo + b as f64 * GOAL_SCAN_STEP,
    ))
}

/// The route's hard end: the largest arc length the device's reference
/// point may reach, so that its front (plus the safety margin) stays on the
/// mapped walkway or road, `s_end − front − margin`.
#[must_use]
pub fn hard_end(world: &World, device: &DeviceModel, margin: f64) -> f64 {
    world.corridor.s_end() - device.front_extent() - margin
}

/// The stop this cycle must respect: at `stop_at` (a destination) or
/// before `hard_end`, whichever comes first, braking at `a_b =
/// stop_decel_share · brake limit`. `None` while the stop is out of reach:
/// farther than the horizon at `v_limit` plus the braking distance from
/// `v_limit` (then the cap cannot bind, and the cycle is the one without
/// a stop).
#[must_use]
pub fn stop_profile(
    cfg: &TaskConfig,
    device: &DeviceModel,
    stop_at: Option<f64>,
    hard_end: f64,
    s0: f64,
    v_limit: f64,
    horizon: f64,
) -> Option<StopProfile> {
    let s_stop = stop_at.map_or(hard_end, |s| s.min(hard_end));
    let decel = (cfg.stop_decel_share * device.limits.brake_limit()).max(1e-3);
    let jerk = device
        .limits
        .j_long_max
        .map_or(2.0 * decel, |j| cfg.stop_decel_share * j);
    let reach = v_limit * horizon + v_limit * v_limit / (2.0 * decel) + 1.0;
    (s_stop - s0 < reach).then_some(StopProfile {
        s_stop,
        decel,
        jerk,
    })
}

/// Stopping candidates for the baseline: the position-target quintic to
/// `(s_stop, 0, 0)` at every terminal time of the grid, for each lateral
/// target in `d_ends` (a stop already passed is a hold where the device is).
pub fn push_stop_candidates(
    specs: &mut Vec<CandidateSpec>,
    times: &mut Vec<f64>,
    sampling: &SamplingConfig,
    start: &FrenetStart,
    s_stop: f64,
    d_ends: [f64; 2],
) {
    let s1 = s_stop.max(start.s);
    sampling.terminal_times_into(times);
    for (i, &t_end) in times.iter().enumerate() {
        for (j, d_end) in d_ends.into_iter().enumerate() {
            specs.push(CandidateSpec {
                t_end,
                longitudinal: Longitudinal::Position {
                    s1,
                    s_d1: 0.0,
                    s_dd1: 0.0,
                },
                d_end,
                index: [
                    u16::try_from(i).unwrap_or(u16::MAX),
                    u16::MAX - 1,
                    u16::try_from(j).unwrap_or(u16::MAX),
                ],
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_path::CartesianState;
    use amble_world::{Corridor, GoalRegion, Interval, SurfaceProfile};

    fn task(kind: GoalKind, s_goal: f64, time: Option<(f64, f64)>, v0: f64) -> Task {
        Task {
            initial: CartesianState {
                x: 0.0,
                y: 0.0,
                theta: 0.0,
                kappa: 0.0,
                v: v0,
                a: 0.0,
            },
            t0: 0.0,
            goal: GoalRegion {
                kind,
                shapes: Vec::new(),
                time: time.map(|(start, end)| Interval { start, end }),
                velocity: None,
                orientation: None,
                s_goal,
            },
            time_limit: 100.0,
        }
    }

    /// A far goal with a wide window gives the pace under the default rule
    /// and the peer's crawl under the peer's rule.
    #[test]
    fn a_wide_window_gives_the_pace_not_a_crawl() {
        let car = amble_device::bundled_vehicle();
        let t = task(GoalKind::Region, 500.0, Some((0.0, 1000.0)), 10.0);
        let pace = desired_speed(DesiredSpeedRule::Pace, &car, &t, 0.0, 10.0, 0.0);
        assert!((pace - car.desired_speed).abs() < 1e-12, "{pace}");
        let peer = desired_speed(DesiredSpeedRule::Peer, &car, &t, 0.0, 10.0, 0.0);
        assert!(
            (peer - 5.0).abs() < 1e-12,
            "{peer}: 500 m over 500 s, then ±5 m/s"
        );
    }

    /// The pace changes only as far as the window needs: faster when the
    /// pace would arrive after the window's end (10 % inside it), slower
    /// when it would arrive before its start.
    #[test]
    fn the_pace_is_moved_into_the_time_window() {
        let walker = amble_device::bundled_walker();
        let late = task(GoalKind::Region, 20.0, Some((0.0, 10.0)), 0.0);
        let v = desired_speed(DesiredSpeedRule::Pace, &walker, &late, 0.0, 1.0, 0.0);
        assert!(
            (v - walker.limits.v_max).abs() < 1e-12,
            "{v}: 20 m by 9 s needs 2.2 m/s"
        );
        let late = task(GoalKind::Region, 12.0, Some((0.0, 11.0)), 0.0);
        let v = desired_speed(DesiredSpeedRule::Pace, &walker, &late, 0.0, 1.0, 0.0);
        assert!((v - 1.2).abs() < 1e-9, "{v}: 12 m by 10 s");
        let early = task(GoalKind::Region, 10.0, Some((40.0, 60.0)), 0.0);
        let v = desired_speed(DesiredSpeedRule::Pace, &walker, &early, 0.0, 1.0, 0.0);
        assert!((v - 10.0 / 41.0).abs() < 1e-9, "{v}");
        let survival = task(GoalKind::Survival, f64::INFINITY, Some((0.0, 10.0)), 0.0);
        let v = desired_speed(DesiredSpeedRule::Pace, &walker, &survival, 0.0, 1.0, 0.0);
        assert!((v - walker.desired_speed).abs() < 1e-12);
    }

    /// The hard end keeps the front and the margin on the corridor; the stop
    /// is the nearer of the destination and the hard end, and none is
    /// returned while it is out of reach.
    #[test]
    fn the_stop_is_the_nearer_of_destination_and_route_end() {
        let walker = amble_device::bundled_walker();
        let world = World {
            name: "w".into(),
            reference: amble_path::ReferencePath::from_polyline(&[[0.0, 0.0], [100.0, 0.0]])
                .unwrap(),
            corridor: Corridor::constant(-1.0, 1.0).unwrap().with_end(100.0),
            obstacles: Vec::new(),
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        let end = hard_end(&world, &walker, 0.2);
        assert!((end - (100.0 - walker.front_extent() - 0.2)).abs() < 1e-12);
        let cfg = TaskConfig::default();
        let near = stop_profile(&cfg, &walker, Some(50.0), end, 48.0, 1.4, 3.0).unwrap();
        assert!((near.s_stop - 50.0).abs() < 1e-12);
        assert!((near.decel - cfg.stop_decel_share * walker.limits.brake_limit()).abs() < 1e-12);
        let at_end = stop_profile(&cfg, &walker, Some(150.0), end, 95.0, 1.4, 3.0).unwrap();
        assert!((at_end.s_stop - end).abs() < 1e-12);
        assert!(stop_profile(&cfg, &walker, None, end, 10.0, 1.4, 3.0).is_none());
    }

    /// The goal window of a circle is the chord of the normal through its
    /// centre's arc length (to the scan step), of an offset rectangle its
    /// offset span; none for a survival goal, a goal without shapes, or
    /// shapes the normal does not cross.
    #[test]
    fn the_goal_window_is_where_the_normal_crosses_the_goal() {
        let world = World {
            name: "w".into(),
            reference: amble_path::ReferencePath::from_polyline(&[[0.0, 0.0], [100.0, 0.0]])
                .unwrap(),
            corridor: Corridor::constant(-4.0, 4.0).unwrap(),
            obstacles: Vec::new(),
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        };
        // with a time window (the stretch `[entry, exit]` is found only then)
        let with = |shapes: Vec<amble_world::Shape>, s_goal: f64| {
            let mut tk = task(GoalKind::Region, s_goal, Some((3.5, 4.0)), 1.0);
            tk.goal.shapes = shapes;
            tk
        };
        let circle = amble_world::Shape::Circle {
            radius: 0.6,
            center: [58.0, 0.0],
        };
        let w = goal_window(&with(vec![circle.clone()], 58.0), &world).expect("a window");
        assert!((w.s - 58.0).abs() < 1e-12);
        assert!((w.d_lo + 0.6).abs() <= GOAL_SCAN_STEP + 1e-9, "{w:?}");
        assert!((w.d_hi - 0.6).abs() <= GOAL_SCAN_STEP + 1e-9, "{w:?}");
        // its stretch along the path: 57.4 to 58.6 (the normal meets a
        // 5 cm point of the circle a little inside its ends)
        assert!((w.entry - 57.4).abs() <= 2.0 * GOAL_SCAN_STEP, "{w:?}");
        assert!((w.exit - 58.6).abs() <= 2.0 * GOAL_SCAN_STEP, "{w:?}");
        let window = amble_world::Interval {
            start: 3.5,
            end: 4.0,
        };
        assert_eq!(w.time, Some(window));
        // without a time window the same lateral run, no stretch
        let mut untimed = with(vec![circle.clone()], 58.0);
        untimed.goal.time = None;
        let u = goal_window(&untimed, &world).expect("a window");
        assert_eq!((u.d_lo, u.d_hi), (w.d_lo, w.d_hi));
        assert_eq!((u.entry, u.exit, u.time), (58.0, 58.0, None));
        // a lane to the left of the path: 1.5 to 4.5 m, beyond the corridor
        let lane = amble_world::Shape::Rectangle {
            length: 20.0,
            width: 3.0,
            center: [50.0, 3.0],
            orientation: 0.0,
        };
        let w = goal_window(&with(vec![lane], 50.0), &world).expect("a window");
        assert!((w.d_lo - 1.5).abs() <= GOAL_SCAN_STEP + 1e-9, "{w:?}");
        assert!((w.d_hi - 4.5).abs() <= GOAL_SCAN_STEP + 1e-9, "{w:?}");
        assert!((w.entry - 40.0).abs() <= GOAL_SCAN_STEP, "{w:?}");
        assert!((w.exit - 60.0).abs() <= GOAL_SCAN_STEP, "{w:?}");
        // a goal over the path's start and end: entry 0, exit the length
        let long = amble_world::Shape::Rectangle {
            length: 300.0,
            width: 2.0,
            center: [50.0, 0.0],
            orientation: 0.0,
        };
        let w = goal_window(&with(vec![long], 50.0), &world).expect("a window");
        assert_eq!((w.entry, w.exit, w.time), (0.0, 100.0, Some(window)));
        // none: no shapes, a survival goal, a goal off the normal, off the path
        assert!(goal_window(&with(vec![], 58.0), &world).is_none());
        let mut survival = with(vec![circle.clone()], 58.0);
        survival.goal.kind = GoalKind::Survival;
        assert!(goal_window(&survival, &world).is_none());
        assert!(goal_window(&with(vec![circle.clone()], 40.0), &world).is_none());
        assert!(goal_window(&with(vec![circle], 140.0), &world).is_none());
    }
}
