//! A planning cycle allocates nothing once warmed up (issues 6 and 13):
//! every buffer of the planner, and the caller's [`Plan`], is reused, the
//! default configuration included (the proposed method's polish on).
//!
//! The polish of the winner takes the minimiser of its QP's objective
//! without clarabel wherever that minimiser already satisfies every limit
//! (it is then the QP's solution); only a cycle whose winner would leave a
//! limit builds a clarabel solver, which allocates (about 90 blocks per
//! solve, seen with `valgrind --tool=dhat`). Such a cycle reports its
//! interior-point iterations in `Plan::polish`; the test asserts zero
//! allocations in every other warm cycle, and that these are the great
//! majority.
//!
//! The counting allocator is `stats_alloc`'s instrumented system
//! allocator; it counts for the whole process, which is why this test is
//! a binary of its own with a single test function that runs the cases
//! one after the other.

use std::alloc::System;

use amble::prelude::*;
use amble::scenario::Scenario;
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn load(rel: &str) -> Scenario {
    let path = format!("{}/../scenarios/{rel}", env!("CARGO_MANIFEST_DIR"));
    amble::scenario::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// One warm cycle: heap allocations counted, whether the polish ran
/// clarabel, and whether the plan is the unrefined set's choice
/// (`Plan::fallback`: the emergency fallback or the second look for the
/// goal, both of which swap or refill the candidate set).
#[derive(Debug, Clone, Copy)]
struct Warm {
    allocations: usize,
    qp: bool,
    fallback: bool,
}

/// Closed loop over `steps` cycles of `sc`; returns each cycle after
/// the first two (the first fills the buffers; the second is the first
/// with a previous plan).
fn allocations_per_cycle(
    sc: &Scenario,
    config: PlannerConfig,
    device: DeviceModel,
    steps: usize,
) -> Vec<Warm> {
    let mut planner = Planner::new(config, device).expect("planner");
    let dt = planner.config().sampling.dt;
    let mut t = sc.task.t0;
    let p0 = planner
        .initial_point(&sc.task.initial, t, &sc.world)
        .expect("initial state on the path");
    let mut state = PlanningState {
        t,
        cartesian: p0.cartesian(),
        frenet: Some(p0),
        desired_speed: planner.desired_speed(&sc.task, &p0, t),
        stop_at: planner.stop_at(&sc.task),
        goal: planner.goal_window(&sc.task, &sc.world),
    };
    let (mut previous, mut out) = (Plan::default(), Plan::default());
    let mut counts = Vec::new();
    for step in 0..steps {
        let region = Region::new(GLOBAL);
        planner
            .plan_into(&state, &sc.world, (step > 0).then_some(&previous), &mut out)
            .expect("cycle");
        let stats = region.change();
        if step >= 2 {
            counts.push(Warm {
                allocations: stats.allocations + stats.reallocations,
                qp: out.polish.as_ref().is_some_and(|p| p.iterations > 0),
                fallback: out.fallback,
            });
        }
        assert!(!out.trajectory.is_empty(), "{}: empty plan", sc.name);
        std::mem::swap(&mut previous, &mut out);
        t += dt;
        let mut next = previous.sample_at(t).expect("plan covers the next step");
        next.t = t;
        state = PlanningState {
            t,
            cartesian: next.cartesian(),
            frenet: Some(next),
            desired_speed: planner.desired_speed(&sc.task, &next, t),
            stop_at: planner.stop_at(&sc.task),
            goal: planner.goal_window(&sc.task, &sc.world),
        };
    }
    counts
}

#[test]
fn a_warm_cycle_allocates_nothing() {
    let walkway = load("walkway/corridor_pedestrians.toml");
    let junction = load("commonroad/ZAM_Tjunction-1_100_T-1.xml");
    let statics = load("commonroad/scenario2.xml");
    // a parked car and a goal with a time window: the proposed method's
    // second look for the goal takes the unrefined set there (asserted
    // below), swapping in the planner's second set of buffers
    let deadline = {
        let path = format!(
            "{}/commonroad/deadline_lane_return.xml",
            env!("CARGO_MANIFEST_DIR")
        );
        amble::scenario::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
    };
    let cases = [
        (&walkway, amble::device::bundled_walker(), 25),
        (&junction, amble::device::bundled_vehicle(), 25),
        (&statics, amble::device::bundled_vehicle(), 25),
        (&deadline, amble::device::bundled_vehicle(), 40),
    ];
    let mut failures = Vec::new();
    let (mut warm, mut with_qp, mut second_looks) = (0, 0, 0);
    for method in [Method::Baseline, Method::Proposed] {
        for (sc, device, steps) in &cases {
            for polish in [true, false] {
                if !polish && method == Method::Baseline {
                    continue;
                }
                let mut config = PlannerConfig::for_method(method);
                config.polish = polish;
                let counts = allocations_per_cycle(sc, config, device.clone(), *steps);
                assert_eq!(counts.len(), steps - 2);
                warm += counts.len();
                with_qp += counts.iter().filter(|c| c.qp).count();
                if std::ptr::eq(*sc, &deadline) && method == Method::Proposed {
                    second_looks += counts.iter().filter(|c| c.fallback).count();
                }
                // Zero in every warm cycle that did not run clarabel, also on
                // the T-junction, where cars enter the collision region
                // during the run (its bin buffer is reserved for every
                // obstacle from the first cycle on).
                if counts.iter().any(|c| c.allocations > 0 && !c.qp) {
                    failures.push(format!(
                        "{} {} (polish {polish}): {counts:?}",
                        sc.name,
                        method.name()
                    ));
                }
            }
        }
    }
    // the screen before the refinement (`momentum.refine_best`, off by
    // default) keeps its columns in buffers reserved with the batch
    for (sc, device, steps) in &cases[..2] {
        let mut config = PlannerConfig::for_method(Method::Proposed);
        config.momentum.refine_best = 128;
        let counts = allocations_per_cycle(sc, config, device.clone(), *steps);
        if counts.iter().any(|c| c.allocations > 0 && !c.qp) {
            failures.push(format!(
                "{} proposed (refine_best 128): {counts:?}",
                sc.name
            ));
        }
    }
    eprintln!("{with_qp} of {warm} warm cycles ran the polish QP (clarabel)");
    assert!(
        second_looks > 0,
        "deadline_lane_return: the proposed method never took its unrefined set"
    );
    assert!(
        failures.is_empty(),
        "allocations per warm cycle:\n{}",
        failures.join("\n")
    );
    assert!(
        with_qp * 10 <= warm,
        "{with_qp} of {warm} warm cycles needed clarabel"
    );
}
