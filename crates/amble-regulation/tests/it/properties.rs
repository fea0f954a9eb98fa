//! Property tests over random states, limits, corridors and configurations:
//! endpoints inside their ellipse, even gaps bounded by Δ0, the reference on
//! the lattice, the fixed lateral grid, and drops exactly for impossible
//! speeds.

use amble_path::FrenetState;
use amble_regulation::{
    CycleInput, HorizonInfo, Limits, PreviousPlan, RegulatedCluster, RegulationConfig, Regulator,
    SPEED_TOL, regulate_eta,
};
use amble_sampling::{Longitudinal, Quintic};
use amble_world::Corridor;
use proptest::prelude::*;

/// A random cycle: everything the regulator reads, plus a previous plan
/// (straight, constant speed, from an earlier start) that may be absent.
#[derive(Debug, Clone)]
struct Case {
    cfg: RegulationConfig,
    start: FrenetState,
    v_des: f64,
    limits: Limits,
    right: f64,
    left: f64,
    prev: Option<(f64, f64, f64)>, // (s offset, speed, d) of the previous plan at t0
    blocked_half: f64,             // nominal paths with |d − d_c| < this are blocked
}

impl Case {
    fn corridor(&self) -> Corridor {
        Corridor::constant(self.right, self.left).unwrap()
    }
}

/// The previous plan's samples (dt = 0.1 s, 31 samples, started 0.1 s ago).
struct PrevBuf {
    s: Vec<f64>,
    s_d: Vec<f64>,
    zeros: Vec<f64>,
    d: Vec<f64>,
}

impl PrevBuf {
    fn new(s0: f64, (ds, v, d): (f64, f64, f64)) -> Self {
        let s = (0..31)
            .map(|k| s0 + ds + v * (f64::from(k) * 0.1 - 0.1))
            .collect();
        Self {
            s,
            s_d: vec![v; 31],
            zeros: vec![0.0; 31],
            d: vec![d; 31],
        }
    }

    fn plan(&self) -> PreviousPlan<'_> {
        PreviousPlan {
            dt: 0.1,
            elapsed: 0.1,
            s: &self.s,
            s_d: &self.s_d,
            s_dd: &self.zeros,
            d: &self.d,
            d_d: &self.zeros,
            d_dd: &self.zeros,
        }
    }
}

fn run(case: &Case) -> RegulatedCluster {
    let corridor = case.corridor();
    let buf = case.prev.map(|p| PrevBuf::new(case.start.s, p));
    let d_c = 0.5 * (case.right + case.left);
    let blocked = case.blocked_half;
    let free = move |d: f64, _: f64, _: f64| (d - d_c).abs() >= blocked;
    let mut reg = Regulator::new(case.cfg.clone()).unwrap();
    let input = CycleInput {
        start: case.start,
        previous: buf.as_ref().map(PrevBuf::plan),
        v_des: case.v_des,
        limits: case.limits,
        corridor: &corridor,
        stop: None,
    };
    reg.regulate(&input, &free).clone()
}

fn odd(lo: usize, hi: usize) -> impl Strategy<Value = usize> {
    (lo / 2..=hi / 2).prop_map(|k| 2 * k + 1)
}

prop_compose! {
    fn config()(
        rho in 0.0..=1.0f64,
        comfort_accel in 0.1..2.0f64,
        comfort_share in 0.05..=1.0f64,
        share_s in 0.05..=1.0f64,
        share_d in 0.05..=1.0f64,
        delta0_s in 0.02..2.0f64,
        delta0_d in 0.02..1.0f64,
        n_s in odd(1, 17),
        n_d in odd(1, 17),
        lambda_ep in 0.0..5.0f64,
        w_ep in proptest::array::uniform4(0.0..3.0f64),
        clip_to_corridor in any::<bool>(),
    ) -> RegulationConfig {
        RegulationConfig {
            rho, comfort_accel, comfort_share, share_s, share_d, delta0_s, delta0_d, n_s, n_d,
            lambda_ep, w_ep, clip_to_corridor, ..RegulationConfig::default()
        }
    }
}

prop_compose! {
    fn case()(
        cfg in config(),
        v_max in 0.5..15.0f64,
        a_max in 0.2..5.0f64,
        half_width in 0.0..1.0f64,
        margin in 0.0..0.5f64,
        centre in -1.0..1.0f64,
        half in 0.3..4.0f64,
        s0 in -20.0..50.0f64,
        v_frac in 0.0..=1.0f64,
        s_dd0 in -0.5..0.5f64,
        d_frac in -1.0..1.0f64,
        v_des_frac in 0.0..1.5f64,
        prev in proptest::option::of((-0.5..0.5f64, 0.0..=1.0f64, -1.0..1.0f64)),
        blocked_frac in 0.0..1.2f64,
    ) -> Case {
        let limits = Limits::new(v_max, a_max, half_width, margin).unwrap();
        let start = FrenetState {
            s: s0, s_d: v_frac * v_max, s_dd: s_dd0,
            d: centre + d_frac * half, d_d: 0.0, d_dd: 0.0,
        };
        Case {
            cfg, start, v_des: v_des_frac * v_max, limits,
            right: centre - half, left: centre + half,
            prev: prev.map(|(ds, vf, df)| (ds, vf * v_max, centre + df * half)),
            blocked_half: blocked_frac * half,
        }
    }
}

fn s1_of(l: &Longitudinal) -> f64 {
    match *l {
        Longitudinal::Position { s1, .. } => s1,
        Longitudinal::VelocityKeeping { .. } => panic!("regulation emits position targets"),
    }
}

fn centre_index(n: usize) -> f64 {
    ((n - 1) / 2) as f64
}

fn horizon(c: &RegulatedCluster, it: u16) -> &HorizonInfo {
    &c.horizons[usize::from(it)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn endpoints_lie_inside_their_ellipse(case in case()) {
        let c = run(&case);
        for spec in &c.specs {
            let h = horizon(&c, spec.index[0]);
            let es = if h.a_s > 0.0 { (s1_of(&spec.longitudinal) - h.reference.s) / h.a_s } else { 0.0 };
            let ed = if h.a_d > 0.0 { (spec.d_end - h.reference.d) / h.a_d } else { 0.0 };
            prop_assert!(es * es + ed * ed <= 1.0 + 1e-9, "{es} {ed}");
            if h.a_s == 0.0 { prop_assert!((s1_of(&spec.longitudinal) - h.reference.s).abs() < 1e-12); }
            if h.a_d == 0.0 { prop_assert!((spec.d_end - h.reference.d).abs() < 1e-12); }
        }
    }

    #[test]
    fn gaps_are_even_and_bounded(case in case()) {
        let c = run(&case);
        let (cs, cd) = (centre_index(case.cfg.n_s), centre_index(case.cfg.n_d));
        for h in &c.horizons {
            prop_assert!(h.gap_s <= case.cfg.delta0_s + 1e-12);
            prop_assert!(h.gap_d <= case.cfg.delta0_d + 1e-12);
            let spans_s = h.gap_s * (case.cfg.n_s - 1) as f64;
            prop_assert!(spans_s <= 2.0 * h.a_s + 1e-9);
        }
        for spec in &c.specs {
            let h = horizon(&c, spec.index[0]);
            let [_, i, j] = spec.index.map(f64::from);
            // the lattice: every point at an integer number of even gaps from the reference
            prop_assert!((s1_of(&spec.longitudinal) - (h.reference.s + (i - cs) * h.gap_s)).abs() < 1e-9);
            prop_assert!((spec.d_end - (h.reference.d + (j - cd) * h.gap_d)).abs() < 1e-9);
        }
        // adjacent kept points along each axis are exactly one gap apart (no holes)
        for (it, h) in c.horizons.iter().enumerate() {
            let idx: Vec<[u16; 3]> = c.specs[h.candidates.clone()].iter().map(|s| s.index).collect();
            prop_assert!(idx.iter().all(|x| usize::from(x[0]) == it));
            for axis in [1usize, 2] {
                let other = 3 - axis;
                let mut lines: std::collections::BTreeMap<u16, Vec<u16>> = Default::default();
                for x in &idx { lines.entry(x[other]).or_default().push(x[axis]); }
                for v in lines.values_mut() {
                    v.sort_unstable();
                    for w in v.windows(2) {
                        prop_assert_eq!(w[1] - w[0], 1, "hole along axis {} in {:?}", axis, v);
                    }
                }
            }
        }
    }

    #[test]
    fn lateral_values_sit_on_the_fixed_grid(case in case(), shift in 0.5..30.0f64) {
        let c1 = run(&case);
        let mut later = case.clone();
        later.start.s += shift;
        let c2 = run(&later);
        for (h1, h2) in c1.horizons.iter().zip(&c2.horizons) {
            // constant corridor: same origin and gap whatever s0
            prop_assert!((h1.d_c - h2.d_c).abs() < 1e-12);
            prop_assert!((h1.gap_d - h2.gap_d).abs() < 1e-12);
        }
        for c in [&c1, &c2] {
            for spec in &c.specs {
                let h = horizon(c, spec.index[0]);
                if h.gap_d > 0.0 {
                    let k = (spec.d_end - h.d_c) / h.gap_d;
                    prop_assert!((k - k.round()).abs() < 1e-6, "k = {k}");
                } else {
                    prop_assert!((spec.d_end - h.d_c).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn the_reference_is_a_lattice_point_when_inside_the_limits(case in case()) {
        let c = run(&case);
        let x0 = case.start;
        let clearance = case.limits.clearance();
        for (it, h) in c.horizons.iter().enumerate() {
            let t = h.t_end;
            let r = h.reference;
            let s_d_nat = 2.0 * (r.s - x0.s) / t - x0.s_d;
            let eta = regulate_eta([s_d_nat, 0.0, 0.0, 0.0], [r.s_d, r.s_dd, r.d_d, r.d_dd], case.cfg.lambda_ep, case.cfg.w_ep);
            let q = Quintic::new([x0.s, x0.s_d, x0.s_dd], [r.s, eta[0], eta[1]], t).unwrap();
            let min_speed = (0..=4000).map(|k| q.eval(t * f64::from(k) / 4000.0)[1]).fold(f64::INFINITY, f64::min);
            let in_corridor = !case.cfg.clip_to_corridor
                || (r.d >= case.right + clearance - 1e-9 && r.d <= case.left - clearance + 1e-9);
            let inside = (0.0..=case.limits.v_max()).contains(&s_d_nat) && min_speed >= 0.0 && in_corridor;
            if inside {
                let centre = [it as u16, ((case.cfg.n_s - 1) / 2) as u16, ((case.cfg.n_d - 1) / 2) as u16];
                let found = c.specs.iter().find(|s| s.index == centre);
                prop_assert!(found.is_some(), "reference of T = {t} missing");
                let f = found.unwrap();
                prop_assert!((s1_of(&f.longitudinal) - r.s).abs() < 1e-12);
                prop_assert!((f.d_end - r.d).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn dropped_points_are_exactly_those_with_impossible_speed(case in case()) {
        let c = run(&case);
        let x0 = case.start;
        let cfg = &case.cfg;
        let clearance = case.limits.clearance();
        let (cs, cd) = (centre_index(cfg.n_s), centre_index(cfg.n_d));
        let mut impossible = 0usize;
        for (it, h) in c.horizons.iter().enumerate() {
            let t = h.t_end;
            let r = h.reference;
            let eta_ref = [r.s_d, r.s_dd, r.d_d, r.d_dd];
            let kept: std::collections::HashSet<[u16; 3]> =
                c.specs[h.candidates.clone()].iter().map(|s| s.index).collect();
            for i in 0..cfg.n_s {
                for j in 0..cfg.n_d {
                    let (ds, dd) = ((i as f64 - cs) * h.gap_s, (j as f64 - cd) * h.gap_d);
                    let (hs, hd) = ((cfg.n_s - 1) / 2, (cfg.n_d - 1) / 2);
                    if (h.gap_s <= 0.0 && i != hs) || (h.gap_d <= 0.0 && j != hd) {
                        continue;
                    }
                    let es = if h.a_s > 0.0 { ds / h.a_s } else { 0.0 };
                    let ed = if h.a_d > 0.0 { dd / h.a_d } else { 0.0 };
                    let (s1, d1) = (r.s + ds, r.d + dd);
                    let outside = es * es + ed * ed > 1.0 + 1e-9
                        || (cfg.clip_to_corridor
                            && (d1 < case.right + clearance - 1e-9 || d1 > case.left - clearance + 1e-9));
                    let key = [it as u16, i as u16, j as u16];
                    if outside {
                        prop_assert!(!kept.contains(&key));
                        continue;
                    }
                    let s_d_nat = 2.0 * (s1 - x0.s) / t - x0.s_d;
                    let eta = regulate_eta([s_d_nat, 0.0, 0.0, 0.0], eta_ref, cfg.lambda_ep, cfg.w_ep);
                    let q = Quintic::new([x0.s, x0.s_d, x0.s_dd], [s1, eta[0], eta[1]], t).unwrap();
                    let min_speed = (0..=4000)
                        .map(|k| q.eval(t * f64::from(k) / 4000.0)[1])
                        .fold(f64::INFINITY, f64::min);
                    let nat_ok = (-SPEED_TOL..=case.limits.v_max() + SPEED_TOL).contains(&s_d_nat);
                    if nat_ok && (min_speed + SPEED_TOL).abs() < 1e-5 {
                        // on the tolerance boundary: dense sampling cannot decide
                        impossible += usize::from(!kept.contains(&key));
                        continue;
                    }
                    let possible = nat_ok && min_speed >= -SPEED_TOL;
                    prop_assert_eq!(kept.contains(&key), possible, "T {} i {} j {} ṡ_nat {} min ṡ {}", t, i, j, s_d_nat, min_speed);
                    impossible += usize::from(!possible);
                }
            }
        }
        prop_assert_eq!(impossible, c.counts.impossible_speed);
        let k = c.counts;
        prop_assert_eq!(k.lattice, k.kept + k.outside_ellipse + k.outside_corridor + k.impossible_speed);
        prop_assert_eq!(k.kept, c.len());
        prop_assert_eq!(c.eta.len(), c.len());
        prop_assert_eq!(c.r_ep.len(), c.len());
    }

    #[test]
    fn with_rho_one_the_reference_is_the_nominal_motion(mut case in case()) {
        case.cfg.rho = 1.0;
        if case.prev.is_none() {
            case.prev = Some((0.3, 0.5 * case.limits.v_max(), case.right));
        }
        let with_prev = run(&case);
        case.prev = None;
        let without = run(&case);
        let x0 = case.start;
        let a_c = case.cfg.comfort_accel_for(case.limits.a_max());
        let v_des = case.v_des.min(case.limits.v_max());
        for c in [&with_prev, &without] {
            prop_assert!((c.rho - 1.0).abs() < 1e-15);
            for h in &c.horizons {
                let t = h.t_end;
                let v = x0.s_d + (v_des - x0.s_d).clamp(-a_c * t, a_c * t);
                let s = x0.s + 0.5 * (x0.s_d + v) * t;
                let (r, n) = (h.reference, h.nominal);
                prop_assert!((n.s_d - v).abs() < 1e-12 && (n.s - s).abs() < 1e-9);
                prop_assert!((r.s - n.s).abs() < 1e-12 && (r.s_d - n.s_d).abs() < 1e-12);
                prop_assert!(r.s_dd.abs() < 1e-15 && r.d_d.abs() < 1e-15 && r.d_dd.abs() < 1e-15);
                // d_nom is a grid value, so snapping leaves it
                prop_assert!((r.d - n.d).abs() < 1e-9, "{} vs {}", r.d, n.d);
            }
        }
    }
}

#[test]
fn the_previous_plan_is_blended_with_rho() {
    let case = Case {
        cfg: RegulationConfig::default(),
        start: FrenetState {
            s_d: 1.0,
            ..FrenetState::default()
        },
        v_des: 1.0,
        limits: crate::walker_limits(),
        right: -1.2,
        left: 1.2,
        prev: Some((0.2, 0.8, 0.35)),
        blocked_half: 0.0,
    };
    let c = run(&case);
    approx::assert_abs_diff_eq!(c.rho, 0.4);
    for h in &c.horizons {
        let t = h.t_end;
        // previous plan at t0 + T: s = 0.2 + 0.8·T, ṡ = 0.8, d = 0.35
        let s_prev = 0.2 + 0.8 * t;
        approx::assert_abs_diff_eq!(
            h.reference.s,
            0.6 * s_prev + 0.4 * h.nominal.s,
            epsilon = 1e-9
        );
        approx::assert_abs_diff_eq!(h.reference.s_d, 0.6 * 0.8 + 0.4 * 1.0, epsilon = 1e-9);
        // d blended 0.6·0.35 + 0.4·0 = 0.21, then snapped to the grid
        let k = (0.21 - h.d_c) / h.gap_d;
        approx::assert_abs_diff_eq!(h.reference.d, h.d_c + k.round() * h.gap_d, epsilon = 1e-12);
    }
}
