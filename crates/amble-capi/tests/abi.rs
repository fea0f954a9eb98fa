//! The C ABI fed what a C caller can get wrong: null pointers, NaN and
//! infinite values, bad strings, a short buffer. Each call must return its
//! error code with a message naming the argument, never crash.

use std::ffi::{CStr, c_char};
use std::ptr;

use amble_capi::{
    AMBLE_MAX_TRAJECTORY_POINTS, AmbleCircle, AmbleCode, AmblePlanStatus, AmblePlanner,
    AmblePolygon, AmbleState, AmbleTrajectoryPoint, AmbleWorld, AmbleWorldSpec, amble_last_error,
    amble_plan, amble_planner_free, amble_planner_new, amble_planner_reset, amble_world_free,
    amble_world_new,
};

const PATH: [f64; 6] = [0.0, 0.0, 10.0, 0.0, 20.0, 3.0];

fn last_error() -> String {
    // SAFETY: the library returns a NUL-terminated string valid until the
    // next call on this thread
    unsafe { CStr::from_ptr(amble_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn spec(path: &[f64], circles: &[AmbleCircle]) -> AmbleWorldSpec {
    AmbleWorldSpec {
        path: path.as_ptr(),
        n_points: path.len() / 2,
        left: 1.3,
        right: 1.3,
        t: 0.0,
        circles: circles.as_ptr(),
        n_circles: circles.len(),
        polygons: ptr::null(),
        n_polygons: 0,
    }
}

fn planner() -> *mut AmblePlanner {
    let mut p = ptr::null_mut();
    // SAFETY: NUL-terminated literals, a valid out pointer
    let code = unsafe {
        amble_planner_new(
            c"proposed".as_ptr(),
            c"walker".as_ptr(),
            ptr::null(),
            &mut p,
        )
    };
    assert_eq!(code, AmbleCode::Ok, "{}", last_error());
    assert!(!p.is_null());
    p
}

fn world(spec: &AmbleWorldSpec) -> Result<*mut AmbleWorld, (AmbleCode, String)> {
    let mut w = ptr::null_mut();
    // SAFETY: the spec's arrays hold their counts; a valid out pointer
    let code = unsafe { amble_world_new(spec, &mut w) };
    if code == AmbleCode::Ok {
        Ok(w)
    } else {
        assert!(w.is_null(), "an out pointer written on failure");
        Err((code, last_error()))
    }
}

const START: AmbleState = AmbleState {
    t: 0.0,
    x: 0.5,
    y: 0.0,
    heading: 0.0,
    speed: 0.5,
    accel: 0.0,
};

/// One `amble_plan` call with a full-size buffer: code, points, status.
fn plan(
    p: *mut AmblePlanner,
    w: *const AmbleWorld,
    state: &AmbleState,
) -> (AmbleCode, Vec<AmbleTrajectoryPoint>, AmblePlanStatus) {
    let mut buf = vec![AmbleTrajectoryPoint::default(); AMBLE_MAX_TRAJECTORY_POINTS];
    let (mut n, mut status) = (0usize, AmblePlanStatus::Emergency);
    // SAFETY: live planner and world, a buffer of its stated capacity
    let code = unsafe {
        amble_plan(
            p,
            w,
            state,
            buf.as_mut_ptr(),
            buf.len(),
            &mut n,
            &mut status,
        )
    };
    buf.truncate(if code == AmbleCode::Ok { n } else { 0 });
    (code, buf, status)
}

#[test]
fn a_plan_through_the_abi_is_finite_and_continues() {
    let p = planner();
    let w = world(&spec(
        &PATH,
        &[AmbleCircle {
            x: 12.0,
            y: -3.0,
            radius: 0.3,
            vx: 0.0,
            vy: 0.5,
        }],
    ))
    .expect("world");
    let (code, first, status) = plan(p, w, &START);
    assert_eq!(code, AmbleCode::Ok, "{}", last_error());
    assert_eq!(status, AmblePlanStatus::Ok);
    assert!(first.len() > 10, "{} points", first.len());
    assert!(first.iter().all(|q| {
        [q.t, q.x, q.y, q.heading, q.v, q.a, q.kappa]
            .iter()
            .all(|v| v.is_finite())
    }));
    assert_eq!(last_error(), "", "no message after a success");
    // the next cycle from the plan's own sample continues it
    let q = first[1];
    let next = AmbleState {
        t: q.t,
        x: q.x,
        y: q.y,
        heading: q.heading,
        speed: q.v,
        accel: q.a,
    };
    let (code, second, _) = plan(p, w, &next);
    assert_eq!(code, AmbleCode::Ok, "{}", last_error());
    assert!(
        (second[0].v - q.v).abs() < 1e-9,
        "the start speed continues the plan"
    );
    // SAFETY: live pointers from this library, freed once
    unsafe {
        assert_eq!(amble_planner_reset(p), AmbleCode::Ok);
        amble_world_free(w);
        amble_planner_free(p);
    }
}

#[test]
fn null_pointers_are_error_codes_naming_the_argument() {
    let p = planner();
    let w = world(&spec(&PATH, &[])).expect("world");
    let mut buf = [AmbleTrajectoryPoint::default(); 4];
    let (mut n, mut status) = (0usize, AmblePlanStatus::Ok);
    // SAFETY: every pointer is null or valid; nulls are what is tested
    unsafe {
        let mut out = ptr::null_mut();
        assert_eq!(
            amble_planner_new(ptr::null(), ptr::null(), ptr::null(), ptr::null_mut()),
            AmbleCode::NullPointer
        );
        assert!(last_error().contains("`out`"), "{}", last_error());
        // null strings are the defaults: proposed, walker, default configuration
        assert_eq!(
            amble_planner_new(ptr::null(), ptr::null(), ptr::null(), &mut out),
            AmbleCode::Ok
        );
        amble_planner_free(out);

        let mut wout = ptr::null_mut();
        assert_eq!(
            amble_world_new(ptr::null(), &mut wout),
            AmbleCode::NullPointer
        );
        assert!(last_error().contains("`spec`"), "{}", last_error());
        let mut s = spec(&PATH, &[]);
        s.path = ptr::null();
        assert_eq!(amble_world_new(&s, &mut wout), AmbleCode::NullPointer);
        assert!(last_error().contains("`spec.path`"), "{}", last_error());
        let mut s = spec(&PATH, &[]);
        s.n_circles = 2; // and circles null
        s.circles = ptr::null();
        assert_eq!(amble_world_new(&s, &mut wout), AmbleCode::NullPointer);
        assert!(last_error().contains("`spec.circles`"), "{}", last_error());
        let poly = [AmblePolygon {
            points: ptr::null(),
            n_points: 3,
        }];
        let mut s = spec(&PATH, &[]);
        s.polygons = poly.as_ptr();
        s.n_polygons = 1;
        assert_eq!(amble_world_new(&s, &mut wout), AmbleCode::NullPointer);
        assert!(
            last_error().contains("`spec.polygons[0].points`"),
            "{}",
            last_error()
        );
        assert!(wout.is_null());

        let cases: [(&str, AmbleCode); 5] = [
            (
                "planner",
                amble_plan(
                    ptr::null_mut(),
                    w,
                    &START,
                    buf.as_mut_ptr(),
                    4,
                    &mut n,
                    &mut status,
                ),
            ),
            (
                "world",
                amble_plan(
                    p,
                    ptr::null(),
                    &START,
                    buf.as_mut_ptr(),
                    4,
                    &mut n,
                    &mut status,
                ),
            ),
            (
                "state",
                amble_plan(p, w, ptr::null(), buf.as_mut_ptr(), 4, &mut n, &mut status),
            ),
            (
                "buffer",
                amble_plan(p, w, &START, ptr::null_mut(), 4, &mut n, &mut status),
            ),
            (
                "written",
                amble_plan(
                    p,
                    w,
                    &START,
                    buf.as_mut_ptr(),
                    4,
                    ptr::null_mut(),
                    &mut status,
                ),
            ),
        ];
        for (name, code) in cases {
            assert_eq!(code, AmbleCode::NullPointer, "{name}");
        }
        assert_eq!(
            amble_plan(p, w, &START, buf.as_mut_ptr(), 4, &mut n, ptr::null_mut()),
            AmbleCode::NullPointer
        );
        assert!(last_error().contains("`status`"), "{}", last_error());
        assert_eq!(amble_planner_reset(ptr::null_mut()), AmbleCode::NullPointer);
        // freeing null is a no-op
        amble_planner_free(ptr::null_mut());
        amble_world_free(ptr::null_mut());
        amble_world_free(w);
        amble_planner_free(p);
    }
}

#[test]
fn nan_and_infinite_values_are_error_codes_naming_the_field() {
    let mut path = PATH;
    path[3] = f64::NAN; // path[1].y
    let (code, msg) = world(&spec(&path, &[])).expect_err("a NaN path point");
    assert_eq!(code, AmbleCode::InvalidArgument);
    assert!(msg.contains("path[1].y"), "{msg}");

    let mut s = spec(&PATH, &[]);
    s.left = f64::INFINITY;
    let (code, msg) = world(&s).expect_err("an infinite width");
    assert_eq!(code, AmbleCode::InvalidArgument);
    assert!(msg.contains("left"), "{msg}");

    let nan_radius = [AmbleCircle {
        x: 5.0,
        y: 0.5,
        radius: f64::NAN,
        vx: 0.0,
        vy: 0.0,
    }];
    let (code, msg) = world(&spec(&PATH, &nan_radius)).expect_err("a NaN radius");
    assert_eq!(code, AmbleCode::InvalidArgument);
    assert!(
        msg.contains("static_shapes[0]") && msg.contains("radius"),
        "{msg}"
    );
    let nan_velocity = [AmbleCircle {
        x: 5.0,
        y: 0.5,
        radius: 0.3,
        vx: f64::NAN,
        vy: 0.0,
    }];
    let (code, msg) = world(&spec(&PATH, &nan_velocity)).expect_err("a NaN velocity");
    assert_eq!(code, AmbleCode::InvalidArgument);
    assert!(msg.contains("agents[0]"), "{msg}");

    let p = planner();
    let w = world(&spec(&PATH, &[])).expect("world");
    for (field, set) in [
        (
            "x",
            (|s: &mut AmbleState| s.x = f64::NAN) as fn(&mut AmbleState),
        ),
        ("speed", |s| s.speed = f64::NAN),
        ("heading", |s| s.heading = f64::INFINITY),
        ("t", |s| s.t = f64::NEG_INFINITY),
    ] {
        let mut state = START;
        set(&mut state);
        let (code, points, _) = plan(p, w, &state);
        assert_eq!(code, AmbleCode::InvalidArgument, "{field}");
        assert!(points.is_empty());
        let msg = last_error();
        assert!(msg.contains(&format!("`{field}`")), "{field}: {msg}");
    }
    // a state far off the path is the planner's refusal, not a crash
    let far = AmbleState { x: 1e8, ..START };
    let (code, _, _) = plan(p, w, &far);
    assert_eq!(code, AmbleCode::Plan, "{}", last_error());
    // and a good state plans again afterwards
    let (code, points, _) = plan(p, w, &START);
    assert_eq!(code, AmbleCode::Ok, "{}", last_error());
    assert!(!points.is_empty());
    // SAFETY: live pointers, freed once
    unsafe {
        amble_world_free(w);
        amble_planner_free(p);
    }
}

#[test]
fn bad_strings_files_and_buffers_are_named() {
    let mut out = ptr::null_mut();
    let bytes: [u8; 3] = [0xff, 0xfe, 0];
    // SAFETY: NUL-terminated strings, a valid out pointer
    unsafe {
        assert_eq!(
            amble_planner_new(c"fastest".as_ptr(), ptr::null(), ptr::null(), &mut out),
            AmbleCode::InvalidArgument
        );
        assert!(
            last_error().contains("unknown method `fastest`"),
            "{}",
            last_error()
        );
        assert_eq!(
            amble_planner_new(
                bytes.as_ptr().cast::<c_char>(),
                ptr::null(),
                ptr::null(),
                &mut out
            ),
            AmbleCode::InvalidArgument
        );
        assert!(
            last_error().contains("`method` is not UTF-8"),
            "{}",
            last_error()
        );
        let device = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/malformed/devices/negative_limits.toml\0"
        );
        assert_eq!(
            amble_planner_new(ptr::null(), device.as_ptr().cast(), ptr::null(), &mut out),
            AmbleCode::Load
        );
        let msg = last_error();
        assert!(
            msg.contains("negative_limits.toml") && msg.contains("limits.a_max"),
            "{msg}"
        );
        assert_eq!(
            amble_planner_new(
                ptr::null(),
                ptr::null(),
                c"/nonexistent/amble.toml".as_ptr(),
                &mut out
            ),
            AmbleCode::Load
        );
        assert!(
            last_error().contains("/nonexistent/amble.toml"),
            "{}",
            last_error()
        );
    }
    assert!(out.is_null(), "no planner on failure");

    let p = planner();
    let w = world(&spec(&PATH, &[])).expect("world");
    let mut buf = [AmbleTrajectoryPoint::default(); 3];
    let (mut n, mut status) = (0usize, AmblePlanStatus::Ok);
    // SAFETY: a buffer of 3 points stated as 3
    let code = unsafe {
        amble_plan(
            p,
            w,
            &START,
            buf.as_mut_ptr(),
            buf.len(),
            &mut n,
            &mut status,
        )
    };
    assert_eq!(code, AmbleCode::BufferTooSmall);
    assert!(n > 3, "the points needed: {n}");
    assert!(
        last_error().contains(&format!("{n} points")),
        "{}",
        last_error()
    );
    // SAFETY: live pointers, freed once
    unsafe {
        amble_world_free(w);
        amble_planner_free(p);
    }
}

#[test]
fn the_buffer_bound_is_the_planners_step_bound() {
    assert_eq!(AMBLE_MAX_TRAJECTORY_POINTS, amble::MAX_STEPS as usize + 1);
}
