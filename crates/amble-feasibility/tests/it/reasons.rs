//! One hand-made candidate per reason, each caught by exactly that reason;
//! the peer-compatible mode; stopping at the first failed check.

use amble_feasibility::{Checker, FeasibilityConfig, FeasibilityReport, Reason, ReasonSet};

use crate::common::{HALF_L, SAMPLES, circle, device, fixed, reasons, run, straight, world};

/// A candidate that breaks only `reason` (sample 12, or a stretch for the
/// collision and corridor cases).
fn violating(reason: Reason) -> (amble_sampling::CandidateBatch, amble_world::World) {
    let mut b = straight(1.0, 0.0);
    let mut w = world(vec![]);
    let k = 12;
    match reason {
        Reason::Velocity => b.v[k] = 1.6,
        Reason::Acceleration => b.a[k] = 1.5,
        Reason::Jerk => b.d_ddd[k] = -3.0,
        Reason::Curvature => {
            // slow enough that yaw rate (0.75) and v²κ (0.225) stay legal,
            // fast enough (above the 0.2 m/s pivot speed) to be checked
            b.v[k] = 0.3;
            b.kappa[k] = 2.5;
        }
        Reason::YawRate => {
            // κv = 1.2 > 1 rad/s; κ = 1.5 ≤ 2; v²κ = 0.96 ≤ 1
            b.v[k] = 0.8;
            b.kappa[k] = 1.5;
        }
        Reason::CurvatureRate => b.kappa_dot[k] = 3.0,
        Reason::LateralAcceleration => {
            // v²κ = 1.176 > 1; κv = 0.84 ≤ 1 (κ over the whole row, so
            // the peer's Δκ/dt stays 0)
            b.v[k] = 1.4;
            b.kappa.fill(0.6);
        }
        Reason::Collision => w.obstacles.push(fixed(circle(0.3), 2.0, 0.0)),
    }
    (b, w)
}

#[test]
fn a_feasible_candidate_passes() {
    let report = run(
        FeasibilityConfig::default(),
        &straight(1.0, 0.0),
        &world(vec![]),
        0.0,
    );
    assert_eq!(report.feasible, 1);
    assert!(report.is_feasible(0));
    assert_eq!(report.counts, [0; 8]);
}

#[test]
fn each_reason_is_caught_alone() {
    for reason in Reason::ALL {
        let (b, w) = violating(reason);
        let report = run(FeasibilityConfig::default(), &b, &w, 0.0);
        assert_eq!(report.per_candidate[0], ReasonSet::only(reason), "{reason}");
        assert_eq!(report.count(reason), 1, "{reason}");
        assert_eq!(report.counts.iter().sum::<usize>(), 1, "{reason}");
        assert_eq!(report.feasible, 0, "{reason}");
    }
}

#[test]
fn negative_progress_and_braking_are_caught() {
    let mut b = straight(1.0, 0.0);
    b.s_d[5] = -0.01;
    assert_eq!(
        reasons(&b, &world(vec![])),
        ReasonSet::only(Reason::Velocity)
    );
    let mut b = straight(1.0, 0.0);
    b.a[5] = -1.2;
    assert_eq!(
        reasons(&b, &world(vec![])),
        ReasonSet::only(Reason::Acceleration)
    );
    // a stronger brake limit lets it through
    let mut dev = device();
    dev.limits.a_brake_max = Some(1.5);
    let mut checker = Checker::new(FeasibilityConfig::default(), &dev).unwrap();
    let mut report = FeasibilityReport::default();
    checker.check(&b, &world(vec![]), 0.0, &mut report);
    assert!(report.is_feasible(0));
}

#[test]
fn limits_pass_within_the_tolerance() {
    let mut b = straight(1.0, 0.0);
    b.v[3] = 1.5 * (1.0 + 1e-10);
    b.a[4] = 1.0;
    assert!(reasons(&b, &world(vec![])).is_empty());
}

#[test]
fn failed_conversion_is_a_curvature_failure() {
    let mut b = straight(1.0, 0.0);
    b.converted[0] = false;
    b.x[7] = f64::NAN;
    let w = world(vec![fixed(circle(0.3), 2.0, 0.0)]);
    assert_eq!(reasons(&b, &w), ReasonSet::only(Reason::Curvature));
}

#[test]
fn yaw_rate_is_kappa_times_speed_not_the_heading_difference() {
    // heading that jumps while κ = 0: Amble's exact θ̇ = κv is 0
    let mut b = straight(1.0, 0.0);
    for k in 0..SAMPLES {
        b.theta[k] = 0.05 * k as f64; // Δθ/dt = 0.5 rad/s
    }
    b.theta[10] += 0.2; // Δθ/dt = 2.5 rad/s > κ_max·v = 2
    assert!(reasons(&b, &world(vec![])).is_empty());
    let peer = run(FeasibilityConfig::peer(), &b, &world(vec![]), 0.0);
    assert_eq!(peer.per_candidate[0], ReasonSet::only(Reason::YawRate));
}

#[test]
fn peer_curvature_rate_is_the_backward_difference() {
    let mut b = straight(1.0, 0.0);
    b.kappa[10] = 0.3; // Δκ/dt = 3 > 2, batch kappa_dot left at 0
    assert!(
        !run(FeasibilityConfig::default(), &b, &world(vec![]), 0.0).per_candidate[0]
            .contains(Reason::CurvatureRate)
    );
    let peer = run(FeasibilityConfig::peer(), &b, &world(vec![]), 0.0);
    assert_eq!(
        peer.per_candidate[0],
        ReasonSet::only(Reason::CurvatureRate)
    );
}

#[test]
fn peer_compat_ignores_velocity_jerk_lateral_acceleration() {
    for reason in [Reason::Velocity, Reason::Jerk, Reason::LateralAcceleration] {
        let (b, w) = violating(reason);
        let report = run(FeasibilityConfig::peer(), &b, &w, 0.0);
        assert!(report.is_feasible(0), "{reason}");
    }
    // the rest are still caught (the batch's own kappa_dot is not used)
    for reason in [Reason::Acceleration, Reason::Curvature, Reason::Collision] {
        let (b, w) = violating(reason);
        let report = run(FeasibilityConfig::peer(), &b, &w, 0.0);
        assert!(report.per_candidate[0].contains(reason), "{reason}");
    }
}

#[test]
fn peer_compat_ignores_the_padded_part() {
    let mut b = straight(1.0, 0.0);
    b.meta[0].valid_samples = 20;
    b.kappa[25] = 2.5;
    b.v[25] = 0.3;
    b.a[26] = 5.0;
    let amble = run(FeasibilityConfig::default(), &b, &world(vec![]), 0.0);
    assert_eq!(
        amble.per_candidate[0],
        ReasonSet::only(Reason::Curvature) | Reason::Acceleration
    );
    assert!(run(FeasibilityConfig::peer(), &b, &world(vec![]), 0.0).is_feasible(0));
    // but collision in the padded part still counts
    let mut short = straight(1.0, 0.0);
    short.meta[0].valid_samples = 20;
    let w = world(vec![fixed(circle(0.3), 2.8, 0.0)]);
    let peer = run(FeasibilityConfig::peer(), &short, &w, 0.0);
    assert!(peer.per_candidate[0].contains(Reason::Collision));
}

#[test]
fn switched_off_checks_do_not_flag() {
    let (b, w) = violating(Reason::Jerk);
    let mut config = FeasibilityConfig::default();
    config.checks.jerk = false;
    assert!(run(config, &b, &w, 0.0).is_feasible(0));
}

#[test]
fn first_failure_only_still_flags_the_candidate() {
    let mut b = straight(1.0, 0.0);
    b.v[5] = 1.6;
    b.s_ddd[6] = 5.0;
    b.kappa_dot[7] = 5.0;
    let w = world(vec![fixed(circle(0.3), 2.0, 0.0)]);
    let all = run(FeasibilityConfig::default(), &b, &w, 0.0);
    assert_eq!(all.per_candidate[0].len(), 4);
    let config = FeasibilityConfig {
        count_all_reasons: false,
        ..FeasibilityConfig::default()
    };
    let first = run(config, &b, &w, 0.0);
    assert_eq!(first.per_candidate[0], ReasonSet::only(Reason::Velocity));
    assert_eq!(first.feasible, 0);
}

#[test]
fn report_is_reused_across_cycles() {
    let mut checker = Checker::new(FeasibilityConfig::default(), &device()).unwrap();
    let mut report = FeasibilityReport::default();
    let (bad, w) = violating(Reason::Jerk);
    checker.check(&bad, &w, 0.0, &mut report);
    assert_eq!(report.count(Reason::Jerk), 1);
    let cap = report.per_candidate.capacity();
    checker.check(&straight(1.0, 0.0), &w, 0.0, &mut report);
    assert_eq!(report.counts, [0; 8]);
    assert_eq!(report.feasible, 1);
    assert_eq!(report.per_candidate.capacity(), cap);
}

#[test]
fn invalid_inputs_are_refused_at_construction() {
    let bad_margin = FeasibilityConfig {
        safety_margin: f64::NAN,
        ..FeasibilityConfig::default()
    };
    assert!(Checker::new(bad_margin, &device()).is_err());
    let mut flat = device();
    flat.footprint = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    assert!(matches!(
        Checker::new(FeasibilityConfig::default(), &flat),
        Err(amble_feasibility::Error::Footprint { .. })
    ));
    let mut bad_limit = device();
    bad_limit.limits.kappa_max = -1.0;
    assert!(matches!(
        Checker::new(FeasibilityConfig::default(), &bad_limit),
        Err(amble_feasibility::Error::Device(_))
    ));
}

/// Below the pivot speed a walker (which turns on the spot) is held to its
/// yaw rate only: a sharp curvature and curvature rate at 0.1 m/s pass,
/// the same at 0.3 m/s do not, and a vehicle is held to both at any speed.
#[test]
fn a_walker_pivots_below_the_pivot_speed_and_a_vehicle_never_does() {
    let sharp = |v: f64| {
        let mut b = straight(1.0, 0.0);
        b.v[12] = v;
        b.kappa[12] = 8.0; // κv = 0.8 ≤ 1 rad/s at 0.1 m/s
        b.kappa_dot[13] = 30.0;
        b.v[13] = v;
        b
    };
    let w = world(vec![]);
    let slow = run(FeasibilityConfig::default(), &sharp(0.1), &w, 0.0);
    assert!(slow.is_feasible(0), "{:?}", slow.per_candidate[0]);
    let fast = run(FeasibilityConfig::default(), &sharp(0.3), &w, 0.0);
    assert!(fast.per_candidate[0].contains(Reason::Curvature));
    assert!(fast.per_candidate[0].contains(Reason::CurvatureRate));
    let off = FeasibilityConfig {
        pivot_speed: 0.0,
        ..FeasibilityConfig::default()
    };
    assert!(run(off, &sharp(0.1), &w, 0.0).per_candidate[0].contains(Reason::Curvature));
    let mut car = device();
    car.kind = amble_device::DeviceKind::Vehicle;
    let mut checker = Checker::new(FeasibilityConfig::default(), &car).expect("checker");
    let mut report = FeasibilityReport::default();
    checker.check(&sharp(0.1), &w, 0.0, &mut report);
    assert!(report.per_candidate[0].contains(Reason::Curvature));
}

/// The first sample's speed, acceleration and curvature are the present
/// state's, which no candidate can change: a limit they leave fails no
/// candidate (a braking state a hair past the brake limit would otherwise
/// fail them all). The same violation one sample later fails. The jerk and
/// the curvature rate at the first sample are the candidate's own and are
/// checked there; so are the peer's checks, and a collision at the first
/// sample is still a collision.
#[test]
fn the_present_state_fails_no_kinematic_check() {
    let set_by_start = [
        Reason::Velocity,
        Reason::Acceleration,
        Reason::Curvature,
        Reason::YawRate,
        Reason::LateralAcceleration,
    ];
    for reason in Reason::ALL {
        if reason == Reason::Collision {
            continue;
        }
        let (mut b, w) = violating(reason);
        // move the violation from sample 12 to sample 0 (the lateral
        // acceleration case sets κ on every sample: keep it there)
        let (v, a, j, k, kd) = (b.v[12], b.a[12], b.d_ddd[12], b.kappa[12], b.kappa_dot[12]);
        let mut clean = straight(1.0, 0.0);
        if reason == Reason::LateralAcceleration {
            clean.kappa.fill(0.6);
        }
        let (cv, ca, cj, ck, ckd) = (
            clean.v[12],
            clean.a[12],
            clean.d_ddd[12],
            clean.kappa[12],
            clean.kappa_dot[12],
        );
        (b.v[12], b.a[12], b.d_ddd[12], b.kappa[12], b.kappa_dot[12]) = (cv, ca, cj, ck, ckd);
        (b.v[0], b.a[0], b.d_ddd[0], b.kappa[0], b.kappa_dot[0]) = (v, a, j, k, kd);
        let expected = if set_by_start.contains(&reason) {
            ReasonSet::EMPTY
        } else {
            ReasonSet::only(reason)
        };
        assert_eq!(reasons(&b, &w), expected, "{reason} at sample 0");
        // one sample later it fails
        let mut later = b.clone();
        (
            later.v[1],
            later.a[1],
            later.d_ddd[1],
            later.kappa[1],
            later.kappa_dot[1],
        ) = (v, a, j, k, kd);
        assert!(reasons(&later, &w).contains(reason), "{reason} at sample 1");
    }
    // the peer's checks look at the first sample too
    let mut b = straight(1.0, 0.0);
    b.a[0] = 1.5;
    let peer = FeasibilityConfig {
        peer_compat: true,
        ..FeasibilityConfig::default()
    };
    let report = run(peer, &b, &world(vec![]), 0.0);
    assert!(!report.is_feasible(0));
    // an obstacle on the present position is a collision
    let b = straight(0.0, 0.0);
    let w = world(vec![fixed(circle(0.3), 0.0, 0.0)]);
    assert_eq!(reasons(&b, &w), ReasonSet::only(Reason::Collision));
}

/// `first_contact` is the time of the first sub-step instant whose pose
/// meets an obstacle: a disc ahead on the path is met when the footprint's
/// front reaches it, and a clear path meets nothing.
#[test]
fn the_first_contact_is_where_the_footprint_reaches_the_obstacle() {
    let dev = device();
    let b = straight(1.0, 0.0);
    let mut checker = Checker::new(FeasibilityConfig::default(), &dev).unwrap();
    let w = world(vec![]);
    checker.prepare(&b, &w, 0.0);
    assert_eq!(checker.first_contact(&b, 0), None);
    let x_obstacle = 2.0;
    let w = world(vec![fixed(circle(0.3), x_obstacle, 0.0)]);
    checker.prepare(&b, &w, 0.0);
    let t = checker
        .first_contact(&b, 0)
        .expect("the disc is on the path");
    let n = checker.collision_world().substeps();
    // the device moves at 1 m/s: contact when its front plus the margin
    // reaches the disc's edge, within one sub-step
    let reach = HALF_L + checker.footprint().margin();
    let expected = x_obstacle - 0.3 - reach;
    assert!(
        (t - expected).abs() <= b.dt / n as f64 + 1e-9,
        "contact at {t} s, expected {expected} s"
    );
    // past the batch there is nothing
    assert_eq!(checker.first_contact(&b, 1), None);
    // the check records the same contact (the evasive choice reads it)
    let mut report = amble_feasibility::FeasibilityReport::default();
    checker.check(&b, &w, 0.0, &mut report);
    assert_eq!(report.first_contact, vec![Some(t)]);
    assert_eq!(checker.contact_in_corridor(&b, &w, 0), Some(t));
    assert!(report.per_candidate[0].contains(Reason::Collision));
    assert_eq!(
        checker.check_candidate_with_contact(&b, &w, 0),
        (report.per_candidate[0], Some(t))
    );
    checker.check(&b, &world(vec![]), 0.0, &mut report);
    assert_eq!(report.first_contact, vec![None]);
    // a candidate that leaves the corridor records none, obstacle or not
    let off = straight(1.0, 50.0);
    let w = world(vec![fixed(circle(0.3), x_obstacle, 50.0)]);
    checker.check(&off, &w, 0.0, &mut report);
    assert!(report.per_candidate[0].contains(Reason::Collision));
    assert_eq!(report.first_contact, vec![None]);
    assert_eq!(checker.contact_in_corridor(&off, &w, 0), None);
    // ... though the disc is on its way: it is the corridor that decides
    assert!(
        checker.first_contact(&off, 0).is_some(),
        "the disc is on the candidate's path"
    );
}

/// `Checks::from_set` is the inverse of `Checks::enabled`, over every set.
#[test]
fn checks_from_a_set_enable_exactly_that_set() {
    for bits in 0..=u8::MAX {
        let set = ReasonSet::from_bits(bits);
        assert_eq!(amble_feasibility::Checks::from_set(set).enabled(), set);
    }
}
