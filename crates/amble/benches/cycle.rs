//! One planning cycle at the default density (level 2), baseline and
//! proposed, each checking every candidate and only the cheapest first, on a walkway (bundled walker, s ≈ 10 m, 1 m/s) and on a
//! CommonRoad T-junction (bundled car, its initial state). Each measured
//! cycle is a closed-loop one: the state one step along the first cycle's
//! plan, with that plan as the previous one.

use std::hint::black_box;
use std::time::Duration;

use amble::FeasibilityMode;
use amble::path::CartesianState;
use amble::prelude::*;
use amble::scenario::Scenario;
use criterion::{Criterion, criterion_group, criterion_main};

fn load(rel: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{rel}", env!("CARGO_MANIFEST_DIR"));
    amble::scenario::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The walkway state: on the centre line at `s`, heading along it at `v`.
fn on_path(sc: &Scenario, s: f64, v: f64) -> CartesianState {
    let p = sc.world.reference.eval(s);
    CartesianState {
        x: p.x,
        y: p.y,
        theta: p.theta,
        kappa: p.kappa,
        v,
        a: 0.0,
    }
}

/// A planner, the input of a steady-state cycle and its previous plan.
fn setup(
    sc: &Scenario,
    method: Method,
    mode: FeasibilityMode,
    device: DeviceModel,
    start: &CartesianState,
) -> (Planner, PlanningState, Plan) {
    let mut config = PlannerConfig::for_method(method);
    config.feasibility_mode = mode;
    let mut planner = Planner::new(config, device).expect("planner");
    let t0 = sc.task.t0;
    let p0 = planner
        .initial_point(start, t0, &sc.world)
        .expect("start on the path");
    let first = PlanningState {
        t: t0,
        cartesian: p0.cartesian(),
        frenet: Some(p0),
        desired_speed: planner.desired_speed(&sc.task, &p0, t0),
        stop_at: planner.stop_at(&sc.task),
        goal: planner.goal_window(&sc.task, &sc.world),
    };
    let plan = planner.plan(&first, &sc.world, None).expect("first cycle");
    let t1 = t0 + planner.config().sampling.dt;
    let mut p1 = plan.sample_at(t1).expect("non-empty plan");
    p1.t = t1;
    let state = PlanningState {
        t: t1,
        cartesian: p1.cartesian(),
        frenet: Some(p1),
        desired_speed: planner.desired_speed(&sc.task, &p1, t1),
        stop_at: planner.stop_at(&sc.task),
        goal: planner.goal_window(&sc.task, &sc.world),
    };
    let check = planner.plan(&state, &sc.world, Some(&plan)).expect("cycle");
    eprintln!(
        "{} {}: {:?}, {} candidates, {} feasible",
        sc.name,
        method.name(),
        check.status,
        check.candidates.len(),
        check.feasible
    );
    (planner, state, plan)
}

fn cycle(c: &mut Criterion) {
    let walkway = load("walkway/campus_walkway.toml");
    let junction = load("commonroad/ZAM_Tjunction-1_100_T-1.xml");
    let cases = [
        (
            &walkway,
            amble::device::bundled_walker(),
            on_path(&walkway, 10.0, 1.0),
        ),
        (
            &junction,
            amble::device::bundled_vehicle(),
            junction.task.initial,
        ),
    ];
    let mut group = c.benchmark_group("cycle");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for (sc, device, start) in &cases {
        for (method, mode, tag) in [
            (Method::Baseline, FeasibilityMode::All, "baseline"),
            (Method::Proposed, FeasibilityMode::All, "proposed"),
            (
                Method::Baseline,
                FeasibilityMode::CheapestFirst,
                "baseline_cheapest_first",
            ),
            (
                Method::Proposed,
                FeasibilityMode::CheapestFirst,
                "proposed_cheapest_first",
            ),
        ] {
            let (mut planner, state, previous) = setup(sc, method, mode, device.clone(), start);
            let mut out = Plan::default();
            group.bench_function(format!("{}/{tag}", sc.name), |b| {
                b.iter(|| {
                    planner
                        .plan_into(black_box(&state), &sc.world, Some(&previous), &mut out)
                        .expect("cycle");
                    black_box(out.selected)
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
