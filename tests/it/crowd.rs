//! Behaviour under load (issue 16): collisions told apart (at rest or in
//! motion, and with whom).

use amble::Method;
use amble_eval::{SimConfig, StopReason};

use crate::common::run;

/// A 1.4 m wide corridor closed by a wall just ahead of a walker at rest
/// (its near face 0.7 m ahead of the reference point): it cannot move
/// forward, and a pedestrian (id 2: the wall is 1) walks into it from
/// behind at 1 m/s. (With the wall 1.2 m ahead, the proposed method's
/// evasive choice creeps into the room left and is hit at 0.06 m/s.)
const RUN_INTO_STANDING: &str = r#"
name = "run_into_standing"
dt = 0.1
time_limit = 12.0

[path]
centre = [[0, 0], [20, 0]]
width = 1.4

[[static_obstacles]]
kind = "wall"
shape = "rectangle"
length = 0.2
width = 3.0
s = 3.8

[[pedestrians]]
waypoints = [[-3.0, 0.0], [10.0, 0.0]]
speed = 1.0
radius = 0.3

[start]
s = 3.0
speed = 0.0

[goal]
s = 15.0
"#;

#[test]
fn an_agent_walking_into_a_standing_walker_is_a_collision_at_rest_with_its_id() {
    let sc = amble::scenario::from_walkway_str(RUN_INTO_STANDING, "run_into_standing.toml")
        .expect("scenario loads");
    for method in [Method::Baseline, Method::Proposed] {
        let r = run(&sc, method, &SimConfig::default());
        let o = &r.metrics.outcome;
        assert_eq!(r.stop, StopReason::Collision, "{}", method.name());
        assert!(o.collision, "{}", method.name());
        assert!(o.collision_at_rest, "{}: {o:?}", method.name());
        assert_eq!(o.collision_obstacle, Some(2), "{}", method.name());
        let json = serde_json::to_value(&r.metrics).expect("metrics serialise");
        assert_eq!(json["outcome"]["collision_at_rest"], true);
        assert_eq!(json["outcome"]["collision_obstacle"], 2);
    }
}

/// The corridor without the wall: a walker at 1 m/s and a pedestrian
/// coming at 2 m/s from 5 m ahead, too close to stop for (2 s of braking
/// at 0.5 m/s²), so the contact happens in motion.
fn without_wall(pedestrian: &str, speed: &str, time_limit: &str) -> String {
    let wall = "[[static_obstacles]]\nkind = \"wall\"\nshape = \"rectangle\"\nlength = 0.2\nwidth = 3.0\ns = 3.8\n";
    assert!(RUN_INTO_STANDING.contains(wall));
    RUN_INTO_STANDING
        .replace(wall, "")
        .replace(
            "waypoints = [[-3.0, 0.0], [10.0, 0.0]]\nspeed = 1.0",
            pedestrian,
        )
        .replace("s = 3.0\nspeed = 0.0", speed)
        .replace("time_limit = 12.0", time_limit)
}

#[test]
fn a_collision_in_motion_is_not_at_rest() {
    let text = without_wall(
        "waypoints = [[8.0, 0.0], [-3.0, 0.0]]\nspeed = 2.0",
        "s = 3.0\nspeed = 1.0",
        "time_limit = 12.0",
    );
    let sc = amble::scenario::from_walkway_str(&text, "head_on.toml").expect("scenario loads");
    let r = run(&sc, Method::Baseline, &SimConfig::default());
    let o = &r.metrics.outcome;
    assert!(o.collision, "{o:?}");
    let contact = r.executed.last().expect("steps");
    assert!(contact.point.v >= amble_eval::AT_REST_SPEED, "{contact:?}");
    assert!(!o.collision_at_rest, "{o:?}");
    assert_eq!(o.collision_obstacle, Some(1));
}

#[test]
fn no_collision_writes_false_and_null() {
    let text = without_wall(
        "waypoints = [[30.0, 0.0], [29.0, 0.0]]\nspeed = 1.0",
        "s = 3.0\nspeed = 0.0",
        "time_limit = 40.0",
    );
    let sc = amble::scenario::from_walkway_str(&text, "free.toml").expect("scenario loads");
    let r = run(&sc, Method::Baseline, &SimConfig::default());
    let o = &r.metrics.outcome;
    assert!(o.goal_reached && !o.collision, "{o:?}");
    assert!(!o.collision_at_rest);
    assert_eq!(o.collision_obstacle, None);
    let json = serde_json::to_value(&r.metrics).expect("metrics serialise");
    assert_eq!(json["outcome"]["collision_at_rest"], false);
    assert!(json["outcome"]["collision_obstacle"].is_null());
}

/// The agents' broad phase changes no plan where the culled agents could
/// not matter: the 10-pedestrian crowd with 40 more pedestrians walking
/// 20–60 m beside the plaza gives the same trajectory, cycle by cycle and
/// bit for bit, for both methods.
#[test]
fn far_agents_change_no_plan() {
    let sc = crate::common::scenario("walkway/crowd/crowd_10.toml");
    let mut crowded = sc.clone();
    let template = sc.world.obstacles[0].clone();
    for i in 0..40 {
        let mut o = template.clone();
        o.id = 100 + i;
        let offset = 20.0 + f64::from(u8::try_from(i).expect("small"));
        if let amble::world::Motion::Trajectory(states) = &mut o.motion {
            for p in states {
                p.pose.y += if i % 2 == 0 { offset } else { -offset };
            }
        }
        crowded.world.obstacles.push(o);
    }
    let sim = SimConfig {
        replan_every: 1,
        max_steps: Some(60),
    };
    for method in [Method::Baseline, Method::Proposed] {
        let a = run(&sc, method, &sim);
        let b = run(&crowded, method, &sim);
        assert_eq!(a.executed.len(), b.executed.len(), "{}", method.name());
        for (p, q) in a.executed.iter().zip(&b.executed) {
            let bits = |e: &amble_eval::ExecutedStep| {
                [
                    e.point.x,
                    e.point.y,
                    e.point.v,
                    e.point.s_ddd,
                    e.point.d_ddd,
                ]
                .map(f64::to_bits)
            };
            assert_eq!(bits(p), bits(q), "{} step {}", method.name(), p.step);
        }
    }
}

/// Re-checks a returned plan from scratch: its Frenet columns put into a
/// one-row batch, converted to Cartesian again, and every check of a fresh
/// checker with the planner's settings run on it.
fn recheck(
    planner: &amble::Planner,
    world: &amble::world::World,
    plan: &amble::Plan,
) -> amble::feasibility::ReasonSet {
    recheck_corridor(planner, world, plan).0
}

/// [`recheck`], and whether the plan leaves the corridor.
fn recheck_corridor(
    planner: &amble::Planner,
    world: &amble::world::World,
    plan: &amble::Plan,
) -> (amble::feasibility::ReasonSet, bool) {
    use amble::sampling::{CandidateBatch, CandidateMeta, LateralMode};
    let tr = &plan.trajectory;
    let n = tr.len();
    let mut b = CandidateBatch {
        dt: planner.config().sampling.dt,
        mode: Some(if plan.low_speed {
            LateralMode::LowSpeed
        } else {
            LateralMode::HighSpeed
        }),
        ..CandidateBatch::default()
    };
    b.resize(1, n);
    let last = tr.last().expect("a plan has points");
    b.meta.push(CandidateMeta {
        t_end: last.t - plan.t0,
        s_end: last.s,
        s_d_end: last.s_d,
        s_dd_end: last.s_dd,
        d_end: last.d,
        valid_samples: n,
        index: [0; 3],
    });
    for (k, p) in tr.iter().enumerate() {
        b.s[k] = p.s;
        b.s_d[k] = p.s_d;
        b.s_dd[k] = p.s_dd;
        b.s_ddd[k] = p.s_ddd;
        b.d[k] = p.d;
        b.d_d[k] = p.d_d;
        b.d_dd[k] = p.d_dd;
        b.d_ddd[k] = p.d_ddd;
        b.d_p[k] = p.d_p;
        b.d_pp[k] = p.d_pp;
    }
    amble::sampling::to_cartesian(&mut b, &world.reference);
    let mut checker =
        amble::feasibility::Checker::new(planner.config().feasibility, planner.device())
            .expect("checker");
    let mut report = amble::feasibility::FeasibilityReport::default();
    checker.check(&b, world, plan.t0, &mut report);
    (
        report.per_candidate[0],
        checker.leaves_corridor(&b, world, 0),
    )
}

/// Where every candidate and the stop collide, the cycle takes the
/// candidate that meets its first obstacle latest when the stop would meet
/// one sooner (crowd_25, proposed, from about 20 s: a pedestrian walks at
/// the braking walker). Every such plan keeps every limit, stays in the
/// corridor and short of the route's end; it is reported as an emergency
/// cycle, with `Plan::evasive` set.
#[test]
fn an_evasive_plan_keeps_every_limit_and_the_corridor() {
    let sc = crate::common::scenario("walkway/crowd/crowd_25.toml");
    let sim = SimConfig {
        replan_every: 1,
        max_steps: Some(225),
    };
    let cfg = amble::PlannerConfig::for_method(Method::Proposed);
    let mut planner = amble::Planner::new(cfg, amble::device::bundled_walker()).expect("planner");
    let r = amble_eval::run(&sc, &mut planner, &sim, true, |_, _| {}).expect("runs");
    let hard_end = amble::task::hard_end(
        &sc.world,
        planner.device(),
        planner.config().feasibility.safety_margin,
    );
    let mut evasive = 0;
    for plan in r.plans.iter().filter(|p| p.evasive) {
        evasive += 1;
        assert_eq!(plan.status, amble::PlanStatus::Emergency, "t = {}", plan.t0);
        assert_eq!(plan.selected, None);
        let (failed, leaves) = recheck_corridor(&planner, &sc.world, plan);
        let collision = amble::feasibility::ReasonSet::only(amble::feasibility::Reason::Collision);
        assert_eq!(failed, collision, "t = {}: {failed:?}", plan.t0);
        assert!(!leaves, "t = {}: leaves the corridor", plan.t0);
        assert!(plan.trajectory.iter().all(|p| p.s <= hard_end + 1e-9));
    }
    assert!(evasive > 0, "no evasive cycle in {} plans", r.plans.len());
    // a regular plan is never marked evasive
    assert!(
        r.plans
            .iter()
            .all(|p| !p.evasive || p.status == amble::PlanStatus::Emergency)
    );
}

/// Under a time budget small enough to cut the cycle, every returned plan
/// passes every feasibility check again (from scratch) or is the emergency
/// stop; with a budget no cycle reaches, the plans are those of the
/// unbudgeted cheapest-first cycle.
#[test]
fn every_plan_under_a_time_budget_is_feasible_or_the_emergency_stop() {
    let sc = crate::common::scenario("walkway/crowd/crowd_25.toml");
    let sim = SimConfig {
        replan_every: 1,
        max_steps: Some(60),
    };
    let (mut ok, mut cut, mut emergency) = (0, 0, 0);
    for method in [Method::Baseline, Method::Proposed] {
        // 1 µs cuts every cycle; 3 ms some of them on this machine
        for budget in [1e-6, 3e-3] {
            let mut cfg = amble::PlannerConfig::for_method(method);
            cfg.time_budget = Some(budget);
            let mut planner =
                amble::Planner::new(cfg, amble::device::bundled_walker()).expect("planner");
            let r = amble_eval::run(&sc, &mut planner, &sim, true, |_, _| {}).expect("runs");
            for plan in &r.plans {
                cut += usize::from(plan.budget_cut);
                match plan.status {
                    amble::PlanStatus::Ok => {
                        ok += 1;
                        let i = plan.selected.expect("an Ok plan has a winner");
                        assert!(plan.candidates[i].checked && plan.candidates[i].failed.is_empty());
                        let failed = recheck(&planner, &sc.world, plan);
                        assert!(
                            failed.is_empty(),
                            "{} budget {budget}: t = {} fails {failed:?}",
                            method.name(),
                            plan.t0
                        );
                    }
                    amble::PlanStatus::Emergency => {
                        emergency += 1;
                        assert_eq!(plan.selected, None);
                        // a stop: never faster than where it starts
                        let v0 = plan.trajectory[0].s_d;
                        assert!(plan.trajectory.iter().all(|p| p.s_d <= v0.max(0.0) + 0.2));
                    }
                }
            }
            if budget < 1e-3 {
                assert!(r.plans.iter().all(|p| p.budget_cut), "{}", method.name());
            }
        }
    }
    assert!(
        ok > 0 && cut > 0 && emergency > 0,
        "ok {ok} cut {cut} emergency {emergency}"
    );
}

#[test]
fn a_budget_no_cycle_reaches_selects_as_cheapest_first() {
    let sc = crate::common::scenario("walkway/crowd/crowd_10.toml");
    let sim = SimConfig {
        replan_every: 1,
        max_steps: Some(40),
    };
    for method in [Method::Baseline, Method::Proposed] {
        let mut plain = amble::PlannerConfig::for_method(method);
        plain.feasibility_mode = amble::FeasibilityMode::CheapestFirst;
        let mut budgeted = amble::PlannerConfig::for_method(method);
        budgeted.time_budget = Some(60.0);
        let mut runs = [plain, budgeted].map(|cfg| {
            let mut planner =
                amble::Planner::new(cfg, amble::device::bundled_walker()).expect("planner");
            amble_eval::run(&sc, &mut planner, &sim, true, |_, _| {}).expect("runs")
        });
        let [a, b] = &mut runs;
        assert!(b.plans.iter().all(|p| !p.budget_cut));
        for (p, q) in a.plans.iter().zip(&b.plans) {
            assert_eq!(p.selected, q.selected, "{} t = {}", method.name(), p.t0);
            let bits = |pl: &amble::Plan| {
                pl.trajectory
                    .iter()
                    .map(|x| [x.x, x.y, x.v].map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(p), bits(q), "{} t = {}", method.name(), p.t0);
        }
    }
}

#[test]
fn a_time_budget_reads_from_toml_and_a_bad_one_is_refused_naming_it() {
    let dir = crate::common::temp_dir("budget");
    let good = dir.join("good.toml");
    std::fs::write(&good, "method = \"baseline\"\ntime_budget = 0.005\n").expect("write");
    let cfg = amble::PlannerConfig::from_file(&good).expect("parses");
    assert_eq!(cfg.time_budget, Some(0.005));
    // off by default, and then not in the configuration hash
    let plain = amble::PlannerConfig::for_method(Method::Baseline);
    assert_eq!(plain.time_budget, None);
    assert!(
        !serde_json::to_string(&plain)
            .expect("json")
            .contains("time_budget")
    );
    assert_ne!(cfg.hash(), plain.hash());
    for bad in ["0.0", "-1.0", "nan", "100.0"] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, format!("time_budget = {bad}\n")).expect("write");
        let err = amble::PlannerConfig::from_file(&path)
            .map(|c| c.validate(&path.display().to_string()))
            .and_then(|r| r)
            .expect_err(bad)
            .to_string();
        assert!(
            err.contains("time_budget") && err.contains("bad.toml"),
            "{err}"
        );
    }
    crate::common::remove(&dir);
}
