//! Table interpolation: exact at the nodes, linear between (α, Mach, ln Re), periodic at ±180°,
//! clamped and counted outside the range; blending; post-stall continuity.

mod common;

use proptest::prelude::*;

use vbm::airfoil::post_stall::{Coefficient, PostStall};
use vbm::airfoil::{Airfoil, ClampCounts, Clamped, Curve, Provenance, SectionCoefficients};

/// Cl(α, M, Re) = f(α)·(1 + M)·(1 + 0.1·log10(Re/1e5)) on a grid of 2 Re × 3 Mach, with a
/// non-uniform α grid over the full circle; Cd on grids of its own (2 Re × 2 Mach, 3 angles).
fn grid_airfoil() -> Airfoil {
    let alphas = vec![-180.0, -90.0, -12.0, -4.0, 0.0, 1.0, 4.0, 12.0, 90.0, 180.0];
    let f = |a: f64| if a.abs() == 180.0 { 0.0 } else { 0.1 * a };
    let mut cl = Vec::new();
    for re in [1e5, 1e7] {
        for m in [0.0, 0.4, 0.8] {
            let scale = (1.0 + m) * (1.0 + 0.1 * (re / 1e5_f64).log10());
            cl.push(Curve {
                reynolds: Some(re),
                mach: Some(m),
                alpha_deg: alphas.clone(),
                value: alphas.iter().map(|&a| f(a) * scale).collect(),
            });
        }
    }
    let cd = [(1e5, 0.0), (1e5, 0.8), (1e7, 0.0), (1e7, 0.8)]
        .map(|(re, m)| Curve {
            reynolds: Some(re),
            mach: Some(m),
            alpha_deg: vec![-180.0, 0.0, 180.0],
            value: vec![0.1, 0.01, 0.1],
        })
        .to_vec();
    Airfoil::new("grid", cl, cd, Vec::new(), Provenance::default()).unwrap()
}

/// The shipped NACA 0012 (XFOIL, 4 Re × 5 Mach).
fn naca0012() -> Airfoil {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/airfoils/naca0012.json");
    vbm::airfoil::format::load(std::path::Path::new(path), None).unwrap()
}

#[test]
fn exact_at_every_node() {
    let a = grid_airfoil();
    for curve in a.cl().curves() {
        for (&alpha, &value) in curve.alpha_deg.iter().zip(curve.value) {
            let s = a.lookup_deg(alpha, curve.reynolds.unwrap(), curve.mach.unwrap());
            assert_eq!(s.cl, value, "at {alpha} deg, {:?}", curve.mach);
        }
    }
}

#[test]
fn linear_in_alpha_mach_and_log_reynolds() {
    let a = grid_airfoil();
    // α: between the nodes 1° and 4° at Re = 1e5, M = 0: 0.1·2.5 = 0.25.
    assert!((a.lookup_deg(2.5, 1e5, 0.0).cl - 0.25).abs() < 1e-15);
    // Mach: midway between 0.4 and 0.8 at α = 4°, Re = 1e5: 0.4·(1.4 + 1.8)/2.
    assert!((a.lookup_deg(4.0, 1e5, 0.6).cl - 0.4 * 1.6).abs() < 1e-15);
    // ln Re: at Re = 1e6 (the geometric mean of 1e5 and 1e7) the mean of the two levels.
    let expected = 0.4 * 0.5 * (1.0 + 1.2);
    assert!((a.lookup_deg(4.0, 1e6, 0.0).cl - expected).abs() < 1e-14);
    // Not linear in Re itself: at the arithmetic mean the weight is ln(5.05e6/1e5)/ln(100).
    let w = (5.05e6f64 / 1e5).ln() / 100f64.ln();
    let at_mean = 0.4 * ((1.0 - w) * 1.0 + w * 1.2);
    assert!((a.lookup_deg(4.0, 5.05e6, 0.0).cl - at_mean).abs() < 1e-14);
    // Radians and degrees agree.
    assert_eq!(
        a.lookup(4f64.to_radians(), 1e5, 0.0).cl,
        a.lookup_deg(4f64.to_radians().to_degrees(), 1e5, 0.0).cl
    );
}

#[test]
fn the_slopes_are_those_of_the_interpolant_above_each_angle() {
    let a = grid_airfoil();
    let per_rad = 180.0 / std::f64::consts::PI;
    // Between the nodes 1° and 4° at Re = 1e5, M = 0: Cl = 0.1 α[deg], so ∂Cl/∂α = 0.1/deg.
    let (_, [dcl, _]) = a.sample(2.5f64.to_radians(), 1e5, 0.0);
    assert!((dcl - 0.1 * per_rad).abs() < 1e-12, "{dcl}");
    // Blended in Mach and ln Re like the values: at M 0.6, Re 1e6 the factor is 1.6 × 1.1.
    let (_, [dcl, _]) = a.sample(2.5f64.to_radians(), 1e6, 0.6);
    assert!((dcl - 0.1 * 1.6 * 1.1 * per_rad).abs() < 1e-11, "{dcl}");
    // Everywhere (the shipped NACA 0012 too) a forward difference inside the interval.
    let naca = naca0012();
    for foil in [&a, &naca] {
        for k in 0..400 {
            let alpha = (-30.0 + 0.1503 * k as f64).to_radians();
            let (re, mach) = (2e5 + 1e4 * k as f64, 0.001 * k as f64);
            let (c, slope) = foil.sample(alpha, re, mach);
            let h = 1e-7;
            let up = foil.lookup(alpha + h, re, mach);
            for (got, numeric) in slope.iter().zip([(up.cl - c.cl) / h, (up.cd - c.cd) / h]) {
                // Round-off of the difference: 1e-16 × |C| / h ≤ 1e-8.
                assert!(
                    (got - numeric).abs() < 1e-6 * got.abs() + 1e-8,
                    "{} at α {alpha} rad: slope {got} vs {numeric}",
                    foil.name()
                );
            }
        }
    }
    // Zero where α is clamped (a table that ends at ±20°).
    let curve = |value: Vec<f64>| Curve {
        reynolds: None,
        mach: None,
        alpha_deg: vec![-20.0, 20.0],
        value,
    };
    let (cl, cd) = (curve(vec![-2.0, 2.0]), curve(vec![0.01, 0.01]));
    let short = Airfoil::new(
        "short",
        vec![cl],
        vec![cd],
        Vec::new(),
        Provenance::default(),
    )
    .unwrap();
    assert_eq!(short.sample(0.5, 1e6, 0.1).1, [0.0, 0.0]);
    assert!((short.sample(0.1, 1e6, 0.1).1[0] - 0.1 * per_rad).abs() < 1e-12);
}

#[test]
fn the_flow_slopes_are_those_of_the_interpolant_in_mach_and_log_reynolds() {
    let a = grid_airfoil();
    // Cl = 0.1 α (1 + M)(1 + 0.1 log10(Re/1e5)) at the nodes, linear in M and ln Re between:
    // at α = 4°, Re = 1e6, M = 0.6: ∂Cl/∂M = 0.4 × 1.1, ∂Cl/∂ln Re = 0.4 × 1.6 × 0.2/ln 100.
    let (_, _, flow) = a.sample_with_flow(4f64.to_radians(), 1e6, 0.6);
    assert!((flow.mach[0] - 0.4 * 1.1).abs() < 1e-12, "{flow:?}");
    let by_ln_re = 0.4 * 1.6 * 0.2 / 100f64.ln();
    assert!((flow.ln_reynolds[0] - by_ln_re).abs() < 1e-12, "{flow:?}");
    // Cd is the same at every level: no derivative. Outside the Mach range: none either.
    assert_eq!([flow.mach[1], flow.ln_reynolds[1]], [0.0, 0.0]);
    assert_eq!(a.sample_with_flow(0.1, 1e6, 0.9).2.mach, [0.0, 0.0]);
    // The values and α-slopes are those of `sample`; everywhere (the shipped NACA 0012 too)
    // the flow slopes are forward differences inside the intervals (off the tabulated Mach
    // and Reynolds numbers, where they are the interval's below).
    let naca = naca0012();
    for foil in [&a, &naca] {
        for k in 0..400 {
            let alpha = (-30.0 + 0.1503 * k as f64).to_radians();
            let (re, mach) = (2e5 + 1e4 * k as f64, 0.001 * k as f64);
            let (re, mach) = (re * 1.00037, mach + 1.3e-5);
            let (c, slope, flow) = foil.sample_with_flow(alpha, re, mach);
            assert_eq!((c, slope), foil.sample(alpha, re, mach));
            let h = 1e-7;
            let faster = foil.lookup(alpha, re, mach + h);
            let larger = foil.lookup(alpha, re * h.exp(), mach);
            let numeric = [
                (faster.cl - c.cl) / h,
                (faster.cd - c.cd) / h,
                (larger.cl - c.cl) / h,
                (larger.cd - c.cd) / h,
            ];
            let got = [
                flow.mach[0],
                flow.mach[1],
                flow.ln_reynolds[0],
                flow.ln_reynolds[1],
            ];
            for (got, numeric) in got.iter().zip(numeric) {
                assert!(
                    (got - numeric).abs() < 1e-6 * got.abs() + 1e-8,
                    "{} at α {alpha} rad, Re {re}, M {mach}: {got} vs {numeric}",
                    foil.name()
                );
            }
        }
    }
}

#[test]
fn periodic_wrap_at_plus_minus_180() {
    let a = grid_airfoil();
    for alpha in [-179.0, -100.0, -3.0, 0.5, 7.0, 150.0, 179.9] {
        let base = a.lookup_deg(alpha, 2e5, 0.3);
        for turns in [-2.0, -1.0, 1.0, 3.0] {
            let wrapped = a.lookup_deg(alpha + 360.0 * turns, 2e5, 0.3);
            assert!(
                (wrapped.cl - base.cl).abs() < 1e-12,
                "{alpha} + {turns} turns"
            );
            assert!(wrapped.clamped.is_none());
        }
    }
    // 190° is −170°, between the −180° (0) and −90° (−9) nodes: −9·(10/90) at M = 0, Re = 1e5.
    assert!((a.lookup_deg(190.0, 1e5, 0.0).cl - (-1.0)).abs() < 1e-12);
    // +180 and −180 give the same value.
    assert_eq!(
        a.lookup_deg(180.0, 1e5, 0.0).cl,
        a.lookup_deg(-180.0, 1e5, 0.0).cl
    );
}

#[test]
fn clamped_outside_mach_and_reynolds_and_counted() {
    let a = grid_airfoil();
    let mut counts = ClampCounts::default();
    let inside = a.lookup_deg(4.0, 1e6, 0.5);
    counts.record(inside.clamped);
    assert!(inside.clamped.is_none());

    let high_mach = a.lookup_deg(4.0, 1e5, 0.95);
    assert_eq!(
        high_mach.cl,
        a.lookup_deg(4.0, 1e5, 0.8).cl,
        "clamped to M = 0.8, not extrapolated"
    );
    assert!(high_mach.clamped.contains(Clamped::MACH));
    let low_re = a.lookup_deg(4.0, 1e3, 0.0);
    assert_eq!(low_re.cl, a.lookup_deg(4.0, 1e5, 0.0).cl);
    assert!(low_re.clamped.contains(Clamped::REYNOLDS));
    counts.record(high_mach.clamped);
    counts.record(low_re.clamped);
    assert_eq!(
        counts,
        ClampCounts {
            lookups: 3,
            alpha: 0,
            mach: 1,
            reynolds: 1
        }
    );

    // α is clamped (and flagged) only on curves that do not span the circle.
    let partial = Airfoil::new(
        "partial",
        vec![Curve {
            reynolds: None,
            mach: None,
            alpha_deg: vec![-10.0, 10.0],
            value: vec![-1.0, 1.0],
        }],
        vec![Curve {
            reynolds: None,
            mach: None,
            alpha_deg: vec![-180.0, 180.0],
            value: vec![0.02, 0.02],
        }],
        Vec::new(),
        Provenance::default(),
    )
    .unwrap();
    let s = partial.lookup_deg(25.0, 1e6, 0.3);
    assert_eq!(s.cl, 1.0);
    assert_eq!(
        s.clamped,
        Clamped::ALPHA,
        "no Re/Mach dimension: only α clamps"
    );
    assert!(partial.lookup_deg(5.0, 1e6, 0.3).clamped.is_none());
}

#[test]
fn blend_by_span_weight() {
    let a = SectionCoefficients {
        cl: 1.0,
        cd: 0.01,
        clamped: Clamped::NONE,
    };
    let b = SectionCoefficients {
        cl: 0.5,
        cd: 0.03,
        clamped: Clamped::MACH,
    };
    let m = SectionCoefficients::blend(&a, &b, 0.25);
    for (got, expected) in [(m.cl, 0.875), (m.cd, 0.015)] {
        assert!((got - expected).abs() < 1e-15, "{got} vs {expected}");
    }
    assert_eq!(m.clamped, Clamped::MACH);
    assert_eq!(SectionCoefficients::blend(&a, &b, 0.0), a);
    assert_eq!(SectionCoefficients::blend(&a, &b, 1.0).cl, 0.5);
}

#[test]
fn rejects_bad_curves_with_a_reason() {
    let c = |alpha: Vec<f64>, value: Vec<f64>| Curve {
        reynolds: Some(1e6),
        mach: Some(0.0),
        alpha_deg: alpha,
        value,
    };
    let err = |cl: Vec<Curve>| {
        Airfoil::new(
            "x",
            cl,
            vec![c(vec![0.0, 1.0], vec![0.01, 0.01])],
            Vec::new(),
            Provenance::default(),
        )
        .unwrap_err()
    };
    assert!(err(vec![c(vec![0.0, 0.0], vec![0.0, 0.1])]).contains("does not increase"));
    assert!(err(vec![c(vec![0.0, 1.0], vec![0.0, f64::NAN])]).contains("not finite"));
    assert!(err(vec![c(vec![0.0, 200.0], vec![0.0, 0.1])]).contains("outside [-180, 180]"));
    assert!(err(vec![
        c(vec![0.0, 1.0], vec![0.0, 0.1]),
        c(vec![0.0, 1.0], vec![0.0, 0.2])
    ])
    .contains("tabulated twice"));
    let no_mach = Curve {
        mach: None,
        ..c(vec![0.0, 1.0], vec![0.0, 0.1])
    };
    let mixed = err(vec![
        c(vec![0.0, 1.0], vec![0.0, 0.1]),
        Curve {
            reynolds: Some(2e6),
            ..no_mach
        },
    ]);
    assert!(mixed.contains("Mach number and others do not"), "{mixed}");
}

proptest! {
    #![proptest_config(common::properties(256))]
    /// Exactness at nodes and boundedness between them on random non-uniform grids.
    #[test]
    fn random_tables_are_exact_at_nodes_and_bounded_between(
        steps in prop::collection::vec(0.01f64..20.0, 2..60),
        values in prop::collection::vec(-3.0f64..3.0, 61),
        probe in 0.0f64..1.0,
    ) {
        let mut alpha = vec![-30.0];
        for s in &steps {
            let next = alpha.last().unwrap() + s;
            if next > 170.0 { break; }
            alpha.push(next);
        }
        let value: Vec<f64> = values[..alpha.len()].to_vec();
        let curve = Curve { reynolds: None, mach: None, alpha_deg: alpha.clone(), value: value.clone() };
        let a = Airfoil::new("p", vec![curve.clone()], vec![curve], Vec::new(), Provenance::default()).unwrap();
        for (x, y) in alpha.iter().zip(&value) {
            prop_assert_eq!(a.lookup_deg(*x, 1e6, 0.0).cl, *y);
        }
        for w in 0..alpha.len() - 1 {
            let x = alpha[w] + probe * (alpha[w + 1] - alpha[w]);
            let v = a.lookup_deg(x, 1e6, 0.0).cl;
            let (lo, hi) = (value[w].min(value[w + 1]), value[w].max(value[w + 1]));
            prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12);
            let expected = value[w] + (x - alpha[w]) / (alpha[w + 1] - alpha[w]) * (value[w + 1] - value[w]);
            prop_assert!((v - expected).abs() < 1e-9);
        }
    }
}

// ---------------------------------------------------------------- post-stall model

#[test]
fn post_stall_is_continuous_at_the_joins_at_90_and_across_180() {
    let model = PostStall::default();
    let joins: [(Coefficient, f64, f64); 9] = [
        (Coefficient::Lift, 15.0, 1.4),
        (Coefficient::Drag, 15.0, 0.03),
        (Coefficient::Moment, 15.0, -0.02),
        (Coefficient::Lift, -14.0, -1.3),
        (Coefficient::Drag, -14.0, 0.028),
        (Coefficient::Moment, -14.0, 0.01),
        (Coefficient::Lift, 3.0, 0.3),
        (Coefficient::Lift, 120.0, -0.5),
        (Coefficient::Drag, -100.0, 1.5),
    ];
    for (kind, alpha_s, value_s) in joins {
        let side = alpha_s.signum();
        // At the join the model reproduces the tabulated value (continuity there).
        let at_join = model.beyond(kind, alpha_s, value_s, alpha_s);
        assert!(
            (at_join - value_s).abs() < 1e-12,
            "{kind:?} at {alpha_s}: {at_join}"
        );
        let near = model.beyond(kind, alpha_s, value_s, alpha_s + side * 1e-7);
        assert!(
            (near - value_s).abs() < 1e-5,
            "{kind:?} just beyond {alpha_s}: {near}"
        );
        // Both sides of ±90° meet (where the join is inside it).
        if alpha_s.abs() < 90.0 {
            let below = model.beyond(kind, alpha_s, value_s, side * (90.0 - 1e-9));
            let above = model.beyond(kind, alpha_s, value_s, side * (90.0 + 1e-9));
            assert!(
                (below - above).abs() < 1e-6,
                "{kind:?} at 90: {below} vs {above}"
            );
        }
        // Flat plate at ±180°: Cl = 0, Cd = Cd_reverse, Cm = 0, the same from both sides.
        let at_180 = model.beyond(kind, alpha_s, value_s, side * 180.0);
        let expected = match kind {
            Coefficient::Drag => model.cd_reverse,
            _ => 0.0,
        };
        assert_eq!(at_180, expected, "{kind:?} at 180");
    }
}

#[test]
fn post_stall_matches_hand_computed_viterna_values() {
    // Join at α_s = 15°, Cl_s = 1.4, Cd_s = 0.03, Cd_max = 2:
    // A2 = (1.4 − 2 sin15 cos15)·sin15 / cos²15 = (1.4 − 0.5)·0.258819/0.933013 = 0.249662,
    // Cl(45°) = 1·sin90 + A2·cos²45/sin45 = 1 + 0.249662·0.707107 = 1.176537.
    // B2 = (0.03 − 2 sin²15)/cos15 = (0.03 − 0.133975)/0.965926 = −0.107643,
    // Cd(45°) = 2·0.5 + B2·0.707107 = 0.923885.
    let model = PostStall::default();
    assert!((model.beyond(Coefficient::Lift, 15.0, 1.4, 45.0) - 1.176537).abs() < 1e-6);
    assert!((model.beyond(Coefficient::Drag, 15.0, 0.03, 45.0) - 0.923885).abs() < 1e-6);
    // Flat plate beyond 90°: Cl(135°) = 2·sin135·cos135 = −1, Cd(135°) = 2·0.5 + 0.05·0.5.
    assert!((model.beyond(Coefficient::Lift, 15.0, 1.4, 135.0) - (-1.0)).abs() < 1e-12);
    assert!((model.beyond(Coefficient::Drag, 15.0, 0.03, 135.0) - 1.025).abs() < 1e-12);
}

#[test]
fn extended_curves_span_the_circle_and_keep_the_data() {
    let model = PostStall::default();
    let data = Curve {
        reynolds: Some(1e6),
        mach: Some(0.3),
        alpha_deg: vec![-12.0, 0.0, 0.5, 14.0],
        value: vec![-1.1, 0.0, 0.055, 1.3],
    };
    let ext = model.extend_curve(Coefficient::Lift, &data);
    assert_eq!(ext.alpha_deg.first(), Some(&-180.0));
    assert_eq!(ext.alpha_deg.last(), Some(&180.0));
    assert_eq!(ext.value.first(), ext.value.last(), "periodic");
    assert!(ext.alpha_deg.windows(2).all(|w| w[1] > w[0]));
    let k = ext.alpha_deg.iter().position(|&a| a == -12.0).unwrap();
    assert_eq!(&ext.alpha_deg[k..k + 4], &data.alpha_deg[..]);
    assert_eq!(&ext.value[k..k + 4], &data.value[..]);
    // The first generated points lie on the 2° step beyond the joins.
    assert_eq!(ext.alpha_deg[k + 4], 16.0);
    assert_eq!(ext.alpha_deg[k - 1], -14.0);
}

/// Linear interpolation of (x, y) nodes at `x` (inside the nodes), written out for the check.
fn linear(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs
        .windows(2)
        .position(|w| x <= w[1])
        .unwrap_or(xs.len() - 2);
    let t = (x - xs[k]) / (xs[k + 1] - xs[k]);
    ys[k] + t * (ys[k + 1] - ys[k])
}

proptest! {
    #![proptest_config(common::properties(256))]
    /// Across Mach and Reynolds: four curves (2 Re × 2 Mach) on α grids of their own; a lookup
    /// at any (α, M, Re) inside equals each curve interpolated in α, then linearly in Mach and
    /// in ln Re, and nothing is clamped.
    #[test]
    fn random_curves_interpolate_linearly_in_mach_and_log_reynolds(
        grids in prop::collection::vec(prop::collection::vec(0.5f64..15.0, 3..12), 4),
        values in prop::collection::vec(prop::collection::vec(-2.0f64..2.0, 13), 4),
        alpha in -20.0f64..20.0,
        mach_t in 0.0f64..1.0,
        re_t in 0.0f64..1.0,
    ) {
        let corners = [(2e5, 0.1), (2e5, 0.6), (4e6, 0.1), (4e6, 0.6)];
        let curves: Vec<Curve> = corners
            .iter()
            .zip(&grids)
            .zip(&values)
            .map(|((&(re, m), steps), v)| {
                let mut alpha_deg = vec![-25.0];
                for s in steps {
                    alpha_deg.push(alpha_deg.last().unwrap() + s);
                }
                alpha_deg.push(alpha_deg.last().unwrap().max(25.0) + 1.0);
                let value = v[..alpha_deg.len()].to_vec();
                Curve { reynolds: Some(re), mach: Some(m), alpha_deg, value }
            })
            .collect();
        let a = Airfoil::new("p", curves.clone(), curves.clone(), Vec::new(), Provenance::default()).unwrap();
        let mach = 0.1 + mach_t * 0.5;
        let ln_re = 2e5f64.ln() + re_t * (4e6f64.ln() - 2e5f64.ln());
        let at = |k: usize| linear(&curves[k].alpha_deg, &curves[k].value, alpha);
        let low_re = at(0) + mach_t * (at(1) - at(0));
        let high_re = at(2) + mach_t * (at(3) - at(2));
        let expected = low_re + re_t * (high_re - low_re);
        let got = a.lookup_deg(alpha, ln_re.exp(), mach);
        prop_assert!((got.cl - expected).abs() < 1e-9, "{} vs {expected}", got.cl);
        prop_assert!(got.clamped.is_none(), "{:?}", got.clamped);
    }
}
