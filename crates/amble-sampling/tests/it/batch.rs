//! Batch evaluation: boundary values, padding, the batched conversion
//! against `amble-path`, and standstill in low-speed mode.

use amble_path::{FrenetState, FrenetStateLowSpeed, ReferencePath};
use amble_sampling::{
    BaselineInputs, CandidateBatch, CandidateSpec, Error, FrenetStart, LateralMode, Longitudinal,
    Quartic, Quintic, SamplingConfig, baseline_terminals, fill, low_speed_cartesian_at, row_frenet,
    time_cartesian_at, to_cartesian,
};
use approx::assert_relative_eq;
use proptest::prelude::*;

use crate::wavy;

fn start() -> FrenetStart {
    FrenetStart::from_time_form(&FrenetState {
        s: 10.0,
        s_d: 1.2,
        s_dd: 0.3,
        d: 0.4,
        d_d: -0.1,
        d_dd: 0.05,
    })
}

fn baseline_specs(cfg: &SamplingConfig, st: &FrenetStart) -> Vec<CandidateSpec> {
    let inputs = BaselineInputs {
        speed: st.s_d,
        s_d0: st.s_d,
        d0: st.d,
        v_limit: 2.5,
        a_max: 1.5,
    };
    baseline_terminals(cfg, &inputs)
        .unwrap()
        .into_iter()
        .map(Into::into)
        .collect()
}

fn filled(mode: LateralMode, st: &FrenetStart, path: &ReferencePath) -> CandidateBatch {
    let cfg = SamplingConfig::default();
    let specs = baseline_specs(&cfg, st);
    let mut batch = CandidateBatch::default();
    fill(&mut batch, cfg.grid(), st, &specs, mode).unwrap();
    to_cartesian(&mut batch, path);
    batch
}

fn angle_diff(a: f64, b: f64) -> f64 {
    amble_path::wrap_angle(a - b).abs()
}

#[test]
fn batch_cartesian_matches_amble_path_sample_by_sample() {
    let path = wavy();
    for mode in [LateralMode::LowSpeed, LateralMode::HighSpeed] {
        let batch = filled(mode, &start(), &path);
        assert_eq!(batch.len(), 800);
        assert!(batch.converted.iter().all(|&ok| ok), "{mode:?}");
        for i in 0..batch.s.len() {
            let got = batch.cartesian_at(i);
            let want = match mode {
                LateralMode::LowSpeed => path.low_speed_to_cartesian(&batch.low_speed_at(i)),
                LateralMode::HighSpeed => path.to_cartesian(&batch.frenet_at(i)),
            }
            .unwrap();
            assert_relative_eq!(got.x, want.x, epsilon = 1e-9);
            assert_relative_eq!(got.y, want.y, epsilon = 1e-9);
            assert!(angle_diff(got.theta, want.theta) < 1e-9);
            assert_relative_eq!(got.kappa, want.kappa, epsilon = 1e-9, max_relative = 1e-9);
            assert_relative_eq!(got.v, want.v, epsilon = 1e-9, max_relative = 1e-9);
            assert_relative_eq!(got.a, want.a, epsilon = 1e-9, max_relative = 1e-9);
        }
    }
}

/// The chain rule of low-speed mode: its time derivatives, converted with
/// the time-form formulas, give the same Cartesian state as `d′, d″`.
#[test]
fn low_speed_time_derivatives_agree_with_s_derivatives() {
    let path = wavy();
    let batch = filled(LateralMode::LowSpeed, &start(), &path);
    let mut checked = 0;
    for i in 0..batch.s.len() {
        if batch.s_d[i] < 0.05 {
            continue;
        }
        let t = path.to_cartesian(&batch.frenet_at(i)).unwrap();
        let l = batch.cartesian_at(i);
        assert!(angle_diff(t.theta, l.theta) < 1e-9);
        assert_relative_eq!(t.v, l.v, epsilon = 1e-9, max_relative = 1e-9);
        assert_relative_eq!(t.kappa, l.kappa, epsilon = 1e-7, max_relative = 1e-7);
        assert_relative_eq!(t.a, l.a, epsilon = 1e-7, max_relative = 1e-7);
        checked += 1;
    }
    assert!(checked > 10_000);
}

#[test]
fn kappa_dot_is_the_forward_difference() {
    let batch = filled(LateralMode::LowSpeed, &start(), &wavy());
    let r = batch.row(17);
    let (k, kd) = (&batch.kappa[r.clone()], &batch.kappa_dot[r]);
    let n = k.len();
    assert_relative_eq!(kd[3], (k[4] - k[3]) / 0.1, epsilon = 1e-12);
    assert_relative_eq!(kd[n - 1], kd[n - 2], epsilon = 1e-15);
}

#[test]
fn rows_start_at_the_start_state_and_reach_their_targets() {
    let st = start();
    for mode in [LateralMode::LowSpeed, LateralMode::HighSpeed] {
        let batch = filled(mode, &st, &wavy());
        for (c, m) in batch.meta.iter().enumerate() {
            let r = batch.row(c);
            let i0 = r.start;
            assert_relative_eq!(batch.s[i0], st.s, epsilon = 1e-12);
            assert_relative_eq!(batch.s_d[i0], st.s_d, epsilon = 1e-12);
            assert_relative_eq!(batch.d[i0], st.d, epsilon = 1e-12);
            assert_relative_eq!(batch.d_d[i0], st.d_d, epsilon = 1e-9);
            assert_relative_eq!(batch.d_dd[i0], st.d_dd, epsilon = 1e-9);
            // Past T everything is padding: d at its target, ṡ at its target.
            let last = r.end - 1;
            assert_relative_eq!(batch.d[last], m.d_end, epsilon = 1e-9);
            assert_relative_eq!(batch.s_d[last], m.s_d_end, epsilon = 1e-9);
            assert!(m.valid_samples >= 12 && m.valid_samples <= 31);
        }
    }
}

#[test]
fn row_frenet_yields_every_sample() {
    let batch = filled(LateralMode::HighSpeed, &start(), &wavy());
    let row: Vec<_> = row_frenet(&batch, 5).collect();
    assert_eq!(row.len(), 31);
    let i = batch.row(5).start + 7;
    assert_eq!(row[7].0, batch.frenet_at(i));
    assert_eq!(row[7].1, batch.cartesian_at(i));
}

#[test]
fn standstill_in_low_speed_mode_is_finite_and_holds_the_lateral_state() {
    let st = FrenetStart {
        s: 10.0,
        d: 0.5,
        d_p: 0.2,
        d_pp: 0.1,
        ..FrenetStart::default()
    };
    let cfg = SamplingConfig::default();
    let mut specs = baseline_specs(&cfg, &st);
    // The exact stop: s stays at s0.
    specs.push(CandidateSpec {
        t_end: 2.0,
        longitudinal: Longitudinal::VelocityKeeping {
            s_d1: 0.0,
            s_dd1: 0.0,
        },
        d_end: -1.0,
        index: [0; 3],
    });
    let path = wavy();
    for mode in [LateralMode::LowSpeed, LateralMode::HighSpeed] {
        let mut batch = CandidateBatch::default();
        fill(&mut batch, cfg.grid(), &st, &specs, mode).unwrap();
        to_cartesian(&mut batch, &path);
        for v in batch.per_sample_mut() {
            assert!(v.iter().all(|x| x.is_finite()), "{mode:?}");
        }
        assert!(batch.converted.iter().all(|&ok| ok));
        if mode == LateralMode::LowSpeed {
            let c = batch.len() - 1;
            for i in batch.row(c) {
                assert_relative_eq!(batch.d[i], 0.5);
                assert_relative_eq!(batch.d_p[i], 0.0);
                assert_relative_eq!(batch.d_pp[i], 0.0);
                assert_relative_eq!(batch.v[i], 0.0);
            }
        }
    }
}

#[test]
fn singular_rows_are_flagged_and_stay_finite() {
    // Circle of radius 2: d = 2.5 lies beyond the centre of curvature.
    let circle: Vec<[f64; 2]> = (0..=120)
        .map(|i| {
            let a = i as f64 * 0.04;
            [2.0 * a.sin(), 2.0 * (1.0 - a.cos())]
        })
        .collect();
    let path = ReferencePath::from_polyline(&circle).unwrap();
    let st = FrenetStart {
        s: 1.0,
        s_d: 1.0,
        ..FrenetStart::default()
    };
    let spec = |d_end| CandidateSpec {
        t_end: 3.0,
        longitudinal: Longitudinal::VelocityKeeping {
            s_d1: 1.0,
            s_dd1: 0.0,
        },
        d_end,
        index: [0; 3],
    };
    let mut batch = CandidateBatch::default();
    let grid = SamplingConfig::default().grid();
    fill(
        &mut batch,
        grid,
        &st,
        &[spec(0.3), spec(2.5)],
        LateralMode::LowSpeed,
    )
    .unwrap();
    to_cartesian(&mut batch, &path);
    assert_eq!(batch.converted, vec![true, false]);
    for v in batch.per_sample_mut() {
        assert!(v.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn invalid_specs_are_refused_and_leave_the_batch_empty() {
    let cfg = SamplingConfig::default();
    let mut specs = baseline_specs(&cfg, &start());
    let mut batch = CandidateBatch::default();
    specs[3].t_end = 3.5;
    let e = fill(
        &mut batch,
        cfg.grid(),
        &start(),
        &specs,
        LateralMode::LowSpeed,
    );
    assert!(matches!(e, Err(Error::BeyondHorizon { .. })));
    assert!(batch.is_empty() && batch.s.is_empty());
    specs[3].t_end = 0.0;
    let e = fill(
        &mut batch,
        cfg.grid(),
        &start(),
        &specs,
        LateralMode::LowSpeed,
    );
    assert!(matches!(e, Err(Error::InvalidDuration { .. })));
    let bad = FrenetStart {
        s_d: f64::NAN,
        ..start()
    };
    let e = fill(
        &mut batch,
        cfg.grid(),
        &bad,
        &specs[..1],
        LateralMode::LowSpeed,
    );
    assert!(matches!(e, Err(Error::NonFinite { .. })));
}

fn arb_start() -> impl Strategy<Value = FrenetStart> {
    (
        0.0..3.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -0.3..0.3f64,
        -0.1..0.1f64,
    )
        .prop_map(|(s_d, s_dd, d, d_p, d_pp)| {
            FrenetStart::from_low_speed(&FrenetStateLowSpeed {
                s: 20.0,
                s_d,
                s_dd,
                d,
                d_p,
                d_pp,
            })
        })
}

fn arb_spec() -> impl Strategy<Value = CandidateSpec> {
    (
        0.5..3.0f64,
        0.0..3.0f64,
        -0.5..0.5f64,
        0.0..8.0f64,
        -2.0..2.0f64,
        any::<bool>(),
    )
        .prop_map(|(t_end, s_d1, s_dd1, ds, d_end, quintic)| CandidateSpec {
            t_end,
            longitudinal: if quintic {
                Longitudinal::Position {
                    s1: 20.0 + ds,
                    s_d1,
                    s_dd1,
                }
            } else {
                Longitudinal::VelocityKeeping { s_d1, s_dd1 }
            },
            d_end,
            index: [0; 3],
        })
}

proptest! {
    #[test]
    fn padding_continues_s_and_s_d_from_t(
        st in arb_start(), spec in arb_spec(), low in any::<bool>(),
    ) {
        let mode = if low { LateralMode::LowSpeed } else { LateralMode::HighSpeed };
        let grid = SamplingConfig::default().grid();
        let mut batch = CandidateBatch::default();
        fill(&mut batch, grid, &st, &[spec], mode).unwrap();
        let m = batch.meta[0];
        let s0 = [st.s, st.s_d, st.s_dd];
        let [s_t, s_d_t, _, _] = match spec.longitudinal {
            Longitudinal::VelocityKeeping { s_d1, s_dd1 } =>
                Quartic::new(s0, [s_d1, s_dd1], spec.t_end).unwrap().eval(spec.t_end),
            Longitudinal::Position { s1, s_d1, s_dd1 } =>
                Quintic::new(s0, [s1, s_d1, s_dd1], spec.t_end).unwrap().eval(spec.t_end),
        };
        prop_assert!((m.s_end - s_t).abs() < 1e-9);
        // The padded line s(T) + ṡ(T)(t − T) meets s and ṡ at T (continuity),
        // and every padded sample lies on it; d stays at d(T).
        let held = matches!(mode, LateralMode::LowSpeed) && s_t - st.s < 1e-3;
        let d_t = if held { st.d } else { spec.d_end };
        for k in m.valid_samples..batch.samples {
            let t = k as f64 * grid.dt;
            prop_assert!((batch.s[k] - (s_t + s_d_t * (t - spec.t_end))).abs() < 1e-9);
            prop_assert!((batch.s_d[k] - s_d_t).abs() < 1e-9);
            prop_assert!(batch.s_dd[k].abs() < 1e-15 && batch.d_d[k].abs() < 1e-15);
            prop_assert!((batch.d[k] - d_t).abs() < 1e-9, "{} vs {d_t}", batch.d[k]);
        }
        prop_assert!(batch.d.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn inline_conversions_match_amble_path(
        s in 0.0..100.0f64, s_d in 0.0..5.0f64, s_dd in -2.0..2.0f64,
        d in -3.0..3.0f64, d_p in -1.0..1.0f64, d_pp in -0.5..0.5f64,
        d_d in -2.0..2.0f64, d_dd in -2.0..2.0f64,
    ) {
        let path = wavy();
        let r = path.eval(s);
        let l = FrenetStateLowSpeed { s, s_d, s_dd, d, d_p, d_pp };
        let (got, want) = (low_speed_cartesian_at(&r, &l).unwrap(),
            path.low_speed_to_cartesian(&l).unwrap());
        for (a, b) in [(got.x, want.x), (got.y, want.y), (got.kappa, want.kappa),
            (got.v, want.v), (got.a, want.a)] {
            prop_assert!((a - b).abs() <= 1e-10 * (1.0 + b.abs()), "{a} vs {b}");
        }
        prop_assert!(angle_diff(got.theta, want.theta) < 1e-12);
        let f = FrenetState { s, s_d, s_dd, d, d_d, d_dd };
        let (got, want) = (time_cartesian_at(&r, &f).unwrap(), path.to_cartesian(&f).unwrap());
        for (a, b) in [(got.x, want.x), (got.y, want.y), (got.kappa, want.kappa),
            (got.v, want.v), (got.a, want.a)] {
            prop_assert!((a - b).abs() <= 1e-10 * (1.0 + b.abs()), "{a} vs {b}");
        }
        prop_assert!(angle_diff(got.theta, want.theta) < 1e-12);
    }
}

/// Rows that copy the previous row's longitudinal profile (and share its
/// path look-ups), and in the time form the lateral row one longitudinal
/// profile back, equal a row filled on its own, bit for bit in every
/// column and record, for every row of the baseline's grid.
#[test]
fn shared_longitudinal_rows_equal_rows_filled_alone() {
    let (cfg, st, path) = (SamplingConfig::default(), start(), wavy());
    let specs = baseline_specs(&cfg, &st);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for mode in [LateralMode::LowSpeed, LateralMode::HighSpeed] {
        let mut all = filled(mode, &st, &path);
        let mut one = CandidateBatch::default();
        for (c, spec) in specs.iter().enumerate() {
            fill(&mut one, cfg.grid(), &st, std::slice::from_ref(spec), mode).unwrap();
            to_cartesian(&mut one, &path);
            assert_eq!(one.meta[0], all.meta[c], "{mode:?} row {c}");
            let r = all.row(c);
            for (k, (a, b)) in one
                .per_sample_mut()
                .into_iter()
                .zip(all.per_sample_mut())
                .enumerate()
            {
                assert_eq!(bits(a), bits(&b[r.clone()]), "{mode:?} row {c} column {k}");
            }
        }
    }
}

proptest! {
    /// `time_form` undoes `from_time_form` exactly, and `from_low_speed`
    /// keeps the time derivatives it derived.
    #[test]
    fn time_form_round_trips(
        s in -100.0f64..100.0, s_d in 0.0f64..3.0, s_dd in -2.0f64..2.0,
        d in -2.0f64..2.0, d_d in -1.0f64..1.0, d_dd in -1.0f64..1.0,
    ) {
        let f = FrenetState { s, s_d, s_dd, d, d_d, d_dd };
        prop_assert_eq!(FrenetStart::from_time_form(&f).time_form(), f);
        let low = FrenetStateLowSpeed { s, s_d, s_dd, d, d_p: d_d, d_pp: d_dd };
        let start = FrenetStart::from_low_speed(&low);
        prop_assert_eq!(start.time_form(), low.to_time_form());
    }
}

/// The budget's partial conversion: stopped after its first chunk, the
/// rows converted are bit for bit those of the whole conversion, the rest
/// are flagged unconverted, and never asked to stop it converts every row
/// as `to_cartesian` does.
#[test]
fn a_partial_conversion_converts_whole_chunks_in_order_and_flags_the_rest() {
    use amble_sampling::{CONVERT_CHUNK, to_cartesian_while};
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let path = wavy();
    for mode in [LateralMode::LowSpeed, LateralMode::HighSpeed] {
        let whole = filled(mode, &start(), &path);
        let cfg = SamplingConfig::default();
        let specs = baseline_specs(&cfg, &start());
        let mut part = CandidateBatch::default();
        fill(&mut part, cfg.grid(), &start(), &specs, mode).unwrap();
        // stop at the second question: two chunks
        let mut asked = 0;
        let n = to_cartesian_while(&mut part, &path, || {
            asked += 1;
            asked < 2
        });
        assert_eq!(n, 2 * CONVERT_CHUNK, "{mode:?}");
        assert_eq!(asked, 2);
        assert!(part.converted[..n].iter().all(|&ok| ok));
        assert!(part.converted[n..].iter().all(|&ok| !ok));
        let rows = 0..whole.row(n - 1).end;
        for (a, b) in [
            (&part.x, &whole.x),
            (&part.theta, &whole.theta),
            (&part.kappa_dot, &whole.kappa_dot),
            (&part.v, &whole.v),
        ] {
            assert_eq!(bits(&a[rows.clone()]), bits(&b[rows.clone()]), "{mode:?}");
        }
        // never stopped: the whole conversion
        let mut all = CandidateBatch::default();
        fill(&mut all, cfg.grid(), &start(), &specs, mode).unwrap();
        assert_eq!(to_cartesian_while(&mut all, &path, || true), all.len());
        assert_eq!(all.converted, whole.converted);
        assert_eq!(bits(&all.y), bits(&whole.y));
        assert_eq!(bits(&all.a), bits(&whole.a));
    }
}
