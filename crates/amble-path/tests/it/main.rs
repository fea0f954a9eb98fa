//! Property tests of the reference path and the Frenet frame.

use amble_path::{CartesianState, FrenetStateLowSpeed, ReferencePath, wrap_angle};
use proptest::prelude::*;

/// A smooth random path: piecewise-constant curvature with |κ| ≤ 1/r_min,
/// integrated into a polyline with 0.25 m spacing.
fn random_path(kappas: &[f64], seg_len: f64) -> ReferencePath {
    let step = 0.25;
    let mut pts = vec![[0.0, 0.0]];
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.3f64);
    for &k in kappas {
        let n = (seg_len / step) as usize;
        for _ in 0..n {
            th += k * step;
            x += step * th.cos();
            y += step * th.sin();
            pts.push([x, y]);
        }
    }
    ReferencePath::from_polyline(&pts).expect("smooth random path")
}

/// Smallest distance from `q` to the path sampled every 2 mm, plus the exact
/// distance to its straight extensions (rays before the start and past the
/// end), which the projection may land on.
fn brute_distance(path: &ReferencePath, q: [f64; 2]) -> f64 {
    let n = (path.length() / 0.002) as usize;
    let sampled = (0..=n)
        .map(|i| {
            let p = path.point(path.length() * i as f64 / n as f64, 0.0);
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .fold(f64::INFINITY, f64::min);
    let ray = |s_end: f64, dir: f64| {
        let r = path.eval(s_end);
        let (c, sn) = (dir * r.theta.cos(), dir * r.theta.sin());
        let (dx, dy) = (q[0] - r.x, q[1] - r.y);
        let along = (dx * c + dy * sn).max(0.0);
        (dx - along * c).hypot(dy - along * sn)
    };
    sampled.min(ray(0.0, -1.0)).min(ray(path.length(), 1.0))
}

fn path_strategy(r_min: f64) -> impl Strategy<Value = ReferencePath> {
    (
        prop::collection::vec(-1.0 / r_min..1.0 / r_min, 2..6),
        3.0f64..8.0,
    )
        .prop_map(|(k, l)| random_path(&k, l))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Cartesian → Frenet → Cartesian within 1e-9 (position) and 1e-7 (κ, a).
    #[test]
    fn cartesian_frenet_round_trip(
        path in path_strategy(4.0),
        sf in 0.1f64..0.9, d in -1.0f64..1.0, dth in -0.6f64..0.6,
        kappa in -0.4f64..0.4, v in 0.05f64..6.0, a in -2.0f64..2.0,
    ) {
        let s = sf * path.length();
        let r = path.eval(s);
        let p = r.offset(d);
        prop_assume!(brute_distance(&path, p) > d.abs() - 1e-3);
        let c = CartesianState { x: p[0], y: p[1], theta: wrap_angle(r.theta + dth), kappa, v, a };
        let f = path.to_frenet(&c, None).unwrap();
        let back = path.to_cartesian(&f).unwrap();
        prop_assert!((back.x - c.x).abs() < 1e-9 && (back.y - c.y).abs() < 1e-9, "{back:?} vs {c:?}");
        prop_assert!(wrap_angle(back.theta - c.theta).abs() < 1e-9);
        prop_assert!((back.v - c.v).abs() < 1e-9);
        prop_assert!((back.kappa - c.kappa).abs() < 1e-7, "kappa {} vs {}", back.kappa, c.kappa);
        prop_assert!((back.a - c.a).abs() < 1e-7, "a {} vs {}", back.a, c.a);
        // low-speed form, including standstill
        for v in [v, 0.0] {
            let c = CartesianState { v, ..c };
            let l = path.to_frenet_low_speed(&c, Some(s)).unwrap();
            let back = path.low_speed_to_cartesian(&l).unwrap();
            prop_assert!((back.x - c.x).abs() < 1e-9 && (back.y - c.y).abs() < 1e-9);
            prop_assert!(wrap_angle(back.theta - c.theta).abs() < 1e-9);
            prop_assert!((back.kappa - c.kappa).abs() < 1e-7);
            prop_assert!((back.a - c.a).abs() < 1e-7);
            prop_assert!((back.v - c.v).abs() < 1e-9);
        }
    }

    /// Frenet → Cartesian → Frenet for the low-speed form.
    #[test]
    fn frenet_cartesian_round_trip(
        path in path_strategy(3.0),
        sf in 0.1f64..0.9, d in -0.8f64..0.8, d_p in -0.5f64..0.5, d_pp in -0.3f64..0.3,
        s_d in 0.0f64..3.0, s_dd in -1.0f64..1.0,
    ) {
        let f = FrenetStateLowSpeed { s: sf * path.length(), s_d, s_dd, d, d_p, d_pp };
        let c = path.low_speed_to_cartesian(&f).unwrap();
        // (s, d) must be the point's own projection: no other branch closer
        prop_assume!(brute_distance(&path, [c.x, c.y]) > d.abs() - 1e-3);
        let g = path.to_frenet_low_speed(&c, Some(f.s)).unwrap();
        prop_assert!((g.s - f.s).abs() < 1e-9 && (g.d - f.d).abs() < 1e-9);
        prop_assert!((g.d_p - f.d_p).abs() < 1e-9 && (g.d_pp - f.d_pp).abs() < 1e-7);
        prop_assert!((g.s_d - f.s_d).abs() < 1e-9 && (g.s_dd - f.s_dd).abs() < 1e-7);
    }

    /// The projection agrees with a brute-force closest point on curves with
    /// radius down to 2 m, with and without a warm start.
    #[test]
    fn projection_matches_brute_force(
        path in path_strategy(2.0),
        sf in 0.0f64..1.0, d in -1.5f64..1.5, hint_off in -0.5f64..0.5,
    ) {
        let s = sf * path.length();
        let q = path.point(s, d);
        let best = brute_distance(&path, q);
        for hint in [None, Some(s + hint_off)] {
            let pr = path.project(q[0], q[1], hint);
            let foot = path.point(pr.s, 0.0);
            let dist = (foot[0] - q[0]).hypot(foot[1] - q[1]);
            // the projection is never farther than the brute-force minimum
            // (which is sampled, so it may be larger by its resolution)
            prop_assert!(dist <= best + 1e-9, "hint {hint:?}: {dist} > brute {best}");
            prop_assert!(dist >= best - 2e-3, "hint {hint:?}: {dist} < brute {best}");
            prop_assert!((pr.d.abs() - dist).abs() < 1e-9);
            let back = path.point(pr.s, pr.d);
            prop_assert!((back[0] - q[0]).hypot(back[1] - q[1]) < 1e-9);
        }
    }
}
