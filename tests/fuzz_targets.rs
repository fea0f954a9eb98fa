//! The bodies of the fuzz targets in `fuzz/` (docs/RELIABILITY.md), as plain
//! functions so that `cargo test` replays every committed corpus file
//! (`fuzz/corpus/<target>/*`) through the same code: the seed corpus and
//! every crash found become regression tests.
//!
//! Each function panics exactly when an invariant of the issue "never
//! crash, never output NaN, never silently drop what could not be read" is
//! broken; any other input is simply refused or planned.

use std::cell::RefCell;

use amble::device::{DeviceModel, Profile};
use amble::path::{CartesianState, ReferencePath};
use amble::world::{Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, TimedPose, World};
use amble::{
    Method, Plan, PlanError, PlanStatus, Planner, PlannerConfig, PlanningState, TrajectoryPoint,
};
use arbitrary::{Result as ArbResult, Unstructured};

/// The source name the readers are given; every error must name it.
pub const SOURCE_XML: &str = "fuzz-input.xml";
/// As [`SOURCE_XML`], for TOML inputs.
pub const SOURCE_TOML: &str = "fuzz-input.toml";
/// Separates the profile TOML from the URDF text in the `device` target.
pub const DEVICE_SEPARATOR: u8 = 0;

/// A target body: one input, a panic on a broken invariant.
pub type Target = fn(&[u8]);

/// The four targets, by the name of their `fuzz/corpus/` folder.
pub const TARGETS: [(&str, Target); 4] = [
    ("commonroad", commonroad),
    ("walkway", walkway),
    ("device", device),
    ("planner", planner),
];

/// The CommonRoad reader: never panics; an error names the source; a loaded
/// scenario's obstacles and path are finite.
pub fn commonroad(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match amble::scenario::from_commonroad_str(text, SOURCE_XML) {
        Ok(sc) => check_scenario(&sc),
        Err(e) => assert_names_source(&e.to_string(), SOURCE_XML),
    }
}

/// The walkway reader: as [`commonroad`].
pub fn walkway(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match amble::scenario::from_walkway_str(text, SOURCE_TOML) {
        Ok(sc) => check_scenario(&sc),
        Err(e) => assert_names_source(&e.to_string(), SOURCE_TOML),
    }
}

fn assert_names_source(message: &str, source: &str) {
    assert!(
        message.contains(source),
        "error does not name the file: {message}"
    );
}

fn check_scenario(sc: &amble::scenario::Scenario) {
    let path = &sc.world.reference;
    assert!(path.length().is_finite() && path.length() > 0.0);
    for o in &sc.world.obstacles {
        assert!(!o.shapes.is_empty(), "obstacle {} has no shape", o.id);
        for shape in &o.shapes {
            for p in shape.vertices() {
                assert!(p[0].is_finite() && p[1].is_finite(), "obstacle {}", o.id);
            }
        }
    }
    let c = &sc.task.initial;
    for v in [c.x, c.y, c.theta, c.v, c.a] {
        assert!(v.is_finite(), "initial state {c:?}");
    }
}

/// The URDF + profile loader. The input is the profile TOML, then
/// optionally [`DEVICE_SEPARATOR`] and URDF text. A profile naming a URDF
/// is built from the URDF part (never from the file system). Never panics;
/// an error names a source; a loaded model validates and builds a planner.
pub fn device(data: &[u8]) {
    let (profile_bytes, urdf_bytes) = match data.iter().position(|&b| b == DEVICE_SEPARATOR) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let Ok(profile_text) = std::str::from_utf8(profile_bytes) else {
        return;
    };
    let urdf_text = urdf_bytes.map(String::from_utf8_lossy);
    let model = match Profile::from_toml_str(profile_text, SOURCE_TOML) {
        Err(e) => {
            assert_names_source(&e.to_string(), SOURCE_TOML);
            return;
        }
        Ok(profile) if profile.urdf.is_some() => {
            DeviceModel::from_urdf_str(urdf_text.as_deref().unwrap_or(""), &profile)
        }
        // no `urdf` key: the profile alone, without touching the file system
        Ok(_) => DeviceModel::from_profile_str(profile_text, "", SOURCE_TOML),
    };
    let Ok(model) = model else {
        return;
    };
    model.validate().expect("a loaded model validates");
    assert!(
        model.footprint.len() >= 3,
        "footprint {:?}",
        model.footprint
    );
    assert!(model.total_mass() > 0.0 && model.total_mass().is_finite());
    let limits = &model.limits;
    for v in [limits.v_max, limits.a_max, limits.brake_limit()] {
        assert!(v.is_finite() && v > 0.0, "{limits:?}");
    }
    let config = PlannerConfig::for_method(Method::Baseline);
    if let Err(e) = Planner::new(config, model) {
        panic!("a loaded device is refused by the planner: {e}");
    }
}

thread_local! {
    static PLANNERS: RefCell<Option<[Planner; 2]>> = const { RefCell::new(None) };
}

/// A small, fast configuration for `method`: density level 0 (48
/// baseline candidates) and a 3 × 3 regulation lattice on the same three
/// terminal times (27 proposed candidates instead of ~1200).
#[must_use]
pub fn small_config(method: Method) -> PlannerConfig {
    let mut config = PlannerConfig::for_method(method);
    config.sampling.level = 0;
    config.regulation.n_s = 3;
    config.regulation.n_d = 3;
    config.regulation.horizons = config.sampling.terminal_times();
    config
}

/// A number: usually a modest finite value in `[-scale, scale]`, sometimes
/// any `f64` (huge, NaN, ±∞, subnormal).
fn number(u: &mut Unstructured<'_>, scale: f64) -> ArbResult<f64> {
    Ok(match u.int_in_range(0u8..=15)? {
        0 => u.arbitrary::<f64>()?,
        1 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300]
            [usize::from(u.int_in_range(0u8..=4)?)],
        _ => scale * f64::from(u.int_in_range(-1000i16..=1000)?) / 1000.0,
    })
}

/// A path coordinate: modest, or now and then NaN, ±∞ or ±1e300 (refused
/// fast). Never "any f64": a finite 10⁶ m path is valid but takes seconds to
/// build, and would starve the fuzzer.
fn path_coordinate(u: &mut Unstructured<'_>) -> ArbResult<f64> {
    Ok(if u.int_in_range(0u8..=31)? == 0 {
        [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300]
            [usize::from(u.int_in_range(0u8..=4)?)]
    } else {
        30.0 * f64::from(u.int_in_range(-1000i16..=1000)?) / 1000.0
    })
}

/// A reference path of 2–6 points, possibly short, doubled back or sharply bent.
fn path(u: &mut Unstructured<'_>) -> ArbResult<Option<ReferencePath>> {
    let n = u.int_in_range(2usize..=6)?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        points.push([path_coordinate(u)?, path_coordinate(u)?]);
    }
    Ok(ReferencePath::from_polyline(&points).ok())
}

fn shape(u: &mut Unstructured<'_>) -> ArbResult<Shape> {
    Ok(match u.int_in_range(0u8..=2)? {
        0 => Shape::Circle {
            radius: number(u, 2.0)?,
            center: [number(u, 1.0)?, number(u, 1.0)?],
        },
        1 => Shape::Rectangle {
            length: number(u, 4.0)?,
            width: number(u, 4.0)?,
            center: [number(u, 1.0)?, number(u, 1.0)?],
            orientation: number(u, 4.0)?,
        },
        _ => {
            let n = u.int_in_range(0usize..=5)?;
            let mut points = Vec::with_capacity(n);
            for _ in 0..n {
                points.push([number(u, 2.0)?, number(u, 2.0)?]);
            }
            Shape::Polygon { points }
        }
    })
}

fn pose(u: &mut Unstructured<'_>) -> ArbResult<Pose> {
    Ok(Pose {
        x: number(u, 30.0)?,
        y: number(u, 30.0)?,
        theta: number(u, 4.0)?,
    })
}

fn obstacle(u: &mut Unstructured<'_>, id: i64) -> ArbResult<Obstacle> {
    let n_shapes = u.int_in_range(0usize..=2)?;
    let mut shapes = Vec::with_capacity(n_shapes);
    for _ in 0..n_shapes {
        shapes.push(shape(u)?);
    }
    let (kind, motion) = if u.arbitrary::<bool>()? {
        (ObstacleKind::Static, Motion::Static(pose(u)?))
    } else {
        let n = u.int_in_range(0usize..=4)?;
        let mut samples = Vec::with_capacity(n);
        let mut t = number(u, 2.0)?;
        for _ in 0..n {
            samples.push(TimedPose {
                t,
                pose: pose(u)?,
                v: number(u, 2.0)?,
            });
            t += number(u, 1.0)?;
        }
        (ObstacleKind::Pedestrian, Motion::Trajectory(samples))
    };
    Ok(Obstacle {
        id,
        kind,
        label: "fuzz".into(),
        shapes,
        motion,
    })
}

fn world(u: &mut Unstructured<'_>) -> ArbResult<Option<World>> {
    let Some(reference) = path(u)? else {
        return Ok(None);
    };
    let Ok(corridor) = Corridor::constant(number(u, 3.0)?, number(u, 3.0)?) else {
        return Ok(None);
    };
    let n = u.int_in_range(0usize..=4)?;
    let mut obstacles = Vec::with_capacity(n);
    for id in 0..n {
        obstacles.push(obstacle(u, id as i64)?);
    }
    let speed_limit = if u.arbitrary::<bool>()? {
        Some(number(u, 3.0)?)
    } else {
        None
    };
    Ok(Some(World {
        name: "fuzz".into(),
        reference,
        corridor,
        obstacles,
        surface: amble::world::SurfaceProfile::default(),
        speed_limit,
        dt: 0.1,
    }))
}

fn state(u: &mut Unstructured<'_>, world: &World, planner: &Planner) -> ArbResult<PlanningState> {
    let cartesian = CartesianState {
        x: number(u, 30.0)?,
        y: number(u, 30.0)?,
        theta: number(u, 4.0)?,
        kappa: number(u, 2.0)?,
        v: number(u, 2.0)?,
        a: number(u, 1.0)?,
    };
    let frenet = if u.arbitrary::<bool>()? {
        // the exact Frenet point when there is one, then perturbed
        let mut p = planner
            .initial_point(&cartesian, 0.0, world)
            .unwrap_or_default();
        for field in [
            &mut p.s,
            &mut p.s_d,
            &mut p.s_dd,
            &mut p.d,
            &mut p.d_d,
            &mut p.d_dd,
            &mut p.d_p,
            &mut p.d_pp,
        ] {
            if u.int_in_range(0u8..=3)? == 0 {
                *field = number(u, 10.0)?;
            }
        }
        Some(p)
    } else {
        None
    };
    Ok(PlanningState {
        t: number(u, 10.0)?,
        cartesian,
        frenet,
        desired_speed: number(u, 2.0)?,
        stop_at: None,
        goal: None,
    })
}

/// Every state field the planner must check, with its name.
fn state_fields(s: &PlanningState) -> Vec<(&'static str, f64)> {
    let c = &s.cartesian;
    let mut fields = vec![
        ("t", s.t),
        ("x", c.x),
        ("y", c.y),
        ("theta", c.theta),
        ("kappa", c.kappa),
        ("v", c.v),
        ("a", c.a),
        ("desired_speed", s.desired_speed),
    ];
    if let Some(p) = &s.frenet {
        fields.extend([
            ("s", p.s),
            ("s_d", p.s_d),
            ("s_dd", p.s_dd),
            ("d", p.d),
            ("d_d", p.d_d),
            ("d_dd", p.d_dd),
            ("d_p", p.d_p),
            ("d_pp", p.d_pp),
        ]);
    }
    fields
}

/// Every number of a trajectory point.
#[must_use]
pub fn point_values(p: &TrajectoryPoint) -> [f64; 17] {
    [
        p.t, p.s, p.s_d, p.s_dd, p.s_ddd, p.d, p.d_d, p.d_dd, p.d_ddd, p.d_p, p.d_pp, p.x, p.y,
        p.theta, p.kappa, p.v, p.a,
    ]
}

/// Checks what the issue asks of any plan: every number of the trajectory
/// finite; an emergency stop that brakes and jerks within the device's
/// limits and never rolls backwards; the status consistent with the
/// selection.
///
/// # Panics
/// When one of these fails.
pub fn check_plan(planner: &Planner, state: &PlanningState, plan: &Plan) {
    for p in &plan.trajectory {
        for v in point_values(p) {
            assert!(v.is_finite(), "non-finite trajectory point {p:?}");
        }
    }
    assert!(
        !plan.trajectory.is_empty(),
        "empty trajectory ({:?}, state {state:?})",
        plan.status
    );
    match plan.status {
        PlanStatus::Ok => assert!(plan.selected.is_some()),
        PlanStatus::Emergency => {
            assert!(plan.selected.is_none());
            let limits = &planner.device().limits;
            let brake = limits.brake_limit();
            let jerk = limits.j_long_max.unwrap_or(f64::INFINITY);
            let tol = |limit: f64| limit * (1.0 + 1e-9) + 1e-9;
            for p in &plan.trajectory {
                assert!(
                    -p.s_dd <= tol(brake),
                    "emergency deceleration {} beyond the brake limit {brake} ({state:?})",
                    -p.s_dd
                );
                assert!(
                    p.s_ddd.abs() <= tol(jerk),
                    "emergency jerk {} beyond the limit {jerk} ({state:?})",
                    p.s_ddd
                );
                assert!(p.s_d >= -1e-9, "emergency stop reverses ({state:?})");
            }
        }
        #[expect(unreachable_patterns, reason = "PlanStatus is non_exhaustive")]
        _ => {}
    }
}

/// The planner API: arbitrary (finite and non-finite) states in a small,
/// possibly degenerate world, both methods, twice in a row (the second
/// cycle with the first plan as `previous`). A non-finite field must be
/// refused naming it; anything else plans with a finite trajectory
/// ([`check_plan`]) or is refused as off the path.
pub fn planner(data: &[u8]) {
    let mut u = Unstructured::new(data);
    PLANNERS.with(|cell| {
        let mut cell = cell.borrow_mut();
        let planners = cell.get_or_insert_with(|| {
            [Method::Baseline, Method::Proposed].map(|m| {
                Planner::new(small_config(m), amble::device::bundled_walker())
                    .expect("bundled walker")
            })
        });
        let _ = plan_arbitrary(&mut u, planners);
    });
}

fn plan_arbitrary(u: &mut Unstructured<'_>, planners: &mut [Planner; 2]) -> ArbResult<()> {
    let planner = &mut planners[usize::from(u.arbitrary::<bool>()?)];
    let Some(world) = world(u)? else {
        return Ok(());
    };
    let mut previous: Option<Plan> = None;
    for _ in 0..2 {
        let s = state(u, &world, planner)?;
        let fields = state_fields(&s);
        let non_finite = fields.iter().copied().find(|(_, v)| !v.is_finite());
        let value_of = |name: &str| fields.iter().find(|(f, _)| *f == name).map(|(_, v)| *v);
        match (planner.plan(&s, &world, previous.as_ref()), non_finite) {
            (Err(PlanError::NonFiniteState { field, .. }), Some(_)) => {
                let v = value_of(field).expect("a state field is named");
                assert!(!v.is_finite(), "`{field}` = {v} named as non-finite");
                return Ok(());
            }
            // a finite field out of range may be checked before the NaN
            (Err(PlanError::StateOutOfRange { field, max, .. }), _) => {
                let v = value_of(field).expect("a state field is named");
                assert!(
                    v.is_finite() && v.abs() > max,
                    "`{field}` = {v} out of range?"
                );
                return Ok(());
            }
            (Err(e), Some((field, v))) => panic!("{field} = {v} not refused as non-finite: {e}"),
            (Ok(_), Some((field, v))) => panic!("{field} = {v} planned"),
            (Err(e @ PlanError::NonFiniteState { .. }), None) => {
                panic!("finite state refused as non-finite: {e}")
            }
            (Err(_), None) => return Ok(()),
            (Ok(plan), None) => {
                check_plan(planner, &s, &plan);
                previous = Some(plan);
            }
        }
    }
    Ok(())
}
