//! Trim and the built-in inflow models (docs/theory/trim.md, inflow-models.md): hover trim against the
//! blade-element integral and its small-angle limit, forward-flight trim, stall, two rotors,
//! BEMT closed forms, Pitt–Peters' axial limit, frozen-flow trim inside a host loop.

mod common;

use std::f64::consts::{PI, TAU};
use std::path::Path;

use common::*;
use serde_json::json;
use vbm::physics::trim::TrimStatus;
use vbm::standalone::{DiskGrid, InflowModel, Standalone};
use vbm::Model;

const A: f64 = 2.0 * PI; // lift slope of the analytic table [1/rad]

fn hover_rotor(foil: &str) -> serde_json::Value {
    // R = 1 m from the axis (no cut-out), 3 blades, c = 0.08 m (σ = 0.0764), 600 rpm.
    let mut r = rotor_json(foil, 0.1);
    patch(
        &mut r,
        json!({"root_radius": 0.0, "pitch": {"collective_deg": 4.0},
        "blade": {"stations": [{"r_over_R": 0.0, "chord": 0.08, "airfoil": "foil"}, {"r_over_R": 1.0, "chord": 0.08, "airfoil": "foil"}]}}),
    );
    r
}

fn standalone(
    dir: &Path,
    rotors: Vec<serde_json::Value>,
    inflow: InflowModel,
    freestream: [f64; 3],
    grid: DiskGrid,
) -> Standalone {
    let model = Model::from_json(&config(rotors), dir, Some(1)).unwrap_or_else(|e| panic!("{e}"));
    Standalone::new(model, inflow, freestream, grid).unwrap_or_else(|e| panic!("{e}"))
}

/// Cl(α) of the analytic table: aα for |α| ≤ 20°, then linear to 0 at ±180°.
fn table_cl(alpha: f64) -> f64 {
    let limit = 20f64.to_radians();
    if alpha.abs() <= limit {
        A * alpha
    } else {
        A * limit * alpha.signum() * (PI - alpha.abs()) / (PI - limit)
    }
}

/// CT of the blade-element integral at collective θ0 with uniform inflow ratio λ (hover):
/// CT = N_b/(ρπR²(ΩR)²) ∫_0^R ½ρU²c (Cl cos φ − Cd sin φ) dr, U_T = Ωr, U_P = λΩR,
/// φ = atan2(U_P, U_T), Cl = Cl(θ0 − φ) (aα in the attached range; near the axis, where φ
/// nears 90°, the table's outer part).
fn ct_integral(theta0: f64, lambda: f64, cd: f64) -> f64 {
    let (nb, c, omega, radius) = (3.0, 0.08, 600.0 * TAU / 60.0, 1.0);
    let tip = omega * radius;
    let dt = |r: f64| {
        let (ut, up) = (omega * r, lambda * tip);
        let phi = up.atan2(ut);
        let cl = table_cl(theta0 - phi);
        0.5 * (ut * ut + up * up) * c * (cl * phi.cos() - cd * phi.sin())
    };
    nb * integrate(dt, 0.0, radius, 400) / (PI * radius * radius * tip * tip)
}

/// θ0 with ct_integral(θ0, λ) = ct, by bisection.
fn collective_for(ct: f64, lambda: f64, cd: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.5);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if ct_integral(m, lambda, cd) < ct {
            lo = m
        } else {
            hi = m
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn hover_trim_matches_the_blade_element_integral_and_the_small_angle_limit() {
    let dir = scratch("trim_hover");
    let foil = linear_airfoil(&dir, "lin", A, 0.0);
    let target = 0.006;
    let mut rotor = hover_rotor(&foil);
    patch(
        &mut rotor,
        json!({"trim": {"mode": "thrust", "target": {"ct": target}, "relaxation": 1.0, "tolerance": 1e-9}}),
    );
    let mut run = standalone(
        &dir,
        vec![rotor],
        InflowModel::Uniform { longitudinal: None },
        [0.0; 3],
        DiskGrid {
            radial: 200,
            azimuthal: 4,
        },
    );
    let updates = run.run(20).unwrap();
    let state = run.model().rotor_state(0).unwrap();
    // Independent: uniform momentum inflow λ = √(CT/2), and θ0 from the integral.
    let lambda = (target / 2.0f64).sqrt();
    let expected = collective_for(target, lambda, 0.0);
    let got = state.pitch.collective;
    println!(
        "trimmed θ0 = {:.6}°, integral {:.6}°, updates {updates}",
        got.to_degrees(),
        expected.to_degrees()
    );
    assert!(
        (got - expected).abs().to_degrees() < 0.01,
        "θ0 {} vs {} deg",
        got.to_degrees(),
        expected.to_degrees()
    );
    assert!(updates <= 6, "{updates} updates");
    assert!(
        (state.loads.ct - target).abs() < 1e-8,
        "CT {}",
        state.loads.ct
    );
    assert!((run.inflow_state(0).unwrap().lambda0 - lambda).abs() < 1e-6 * lambda);
    // Small-angle closed form for a blade from r = 0: θ0 = 6CT/(σa) + (3/2)√(CT/2). Its error
    // is of second order in the inflow angle, ~λ² = CT/2 = 0.003 rad; allow that.
    let sigma = 3.0 * 0.08 / PI;
    let closed = 6.0 * target / (sigma * A) + 1.5 * lambda;
    assert!(
        (got - closed).abs() < target / 2.0,
        "θ0 {got} vs closed form {closed}"
    );
    assert_eq!(state.trim_status, TrimStatus::Converged);
}

#[test]
fn forward_flight_trim_converges_with_the_expected_cyclic_signs() {
    // μ = 0.2, free stream along +x (the rotor flies toward −x): ψ = 0 is downstream and the
    // advancing blade is at ψ = 90° (ccw). Zero hub moments need less pitch on the advancing
    // side (θ1s < 0) and, with the inflow growing toward the rear (longitudinal variation),
    // more pitch at the rear ψ = 0 (θ1c > 0).
    let dir = scratch("trim_forward");
    let foil = linear_airfoil(&dir, "lin", A, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"trim": {"mode": "full", "target": {"ct": 0.005, "cmx": 0.0, "cmy": 0.0}, "relaxation": 1.0, "tolerance": 1e-7}}),
    );
    let v = 0.2 * 600.0 * TAU / 60.0;
    for inflow in [
        InflowModel::Uniform {
            longitudinal: Some(vbm::standalone::Glauert::Coleman),
        },
        InflowModel::PittPeters,
    ] {
        let mut run = standalone(
            &dir,
            vec![rotor.clone()],
            inflow,
            [v, 0.0, 0.0],
            DiskGrid {
                radial: 30,
                azimuthal: 48,
            },
        );
        let updates = run.run(15).unwrap();
        let state = run.model().rotor_state(0).unwrap();
        println!(
            "{inflow:?}: {updates} updates, θ0 {:.4}°, θ1c {:.4}°, θ1s {:.4}°, residual {:.2e}",
            state.pitch.collective.to_degrees(),
            state.pitch.cyclic_cos.to_degrees(),
            state.pitch.cyclic_sin.to_degrees(),
            state.trim_residual
        );
        assert!(
            updates <= 15 && state.trim_residual <= 1e-6,
            "{inflow:?}: {updates} updates, residual {}",
            state.trim_residual
        );
        assert!(
            state.pitch.cyclic_sin < -0.5f64.to_radians(),
            "θ1s {}",
            state.pitch.cyclic_sin.to_degrees()
        );
        assert!(
            state.pitch.cyclic_cos > 0.1f64.to_radians(),
            "θ1c {}",
            state.pitch.cyclic_cos.to_degrees()
        );
        let history = run.model().trim_history(0).unwrap();
        assert!(history.iter().all(|h| h.residual.is_finite()));
        // The history as CSV: a header and one line per update.
        let csv = dir.join("trim_history.csv");
        vbm::model::output::write_trim_history_csv(&csv, history.iter().map(|h| ("main", h)))
            .unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.starts_with("rotor,iteration,collective_deg,cyclic_cos_deg,cyclic_sin_deg,ct,cmx,cmy,beta0_deg,beta1c_deg,beta1s_deg,rpm,residual,flap_residual,status\n"), "{text}");
        assert!(
            text.lines().nth(1).unwrap().starts_with("test,1,")
                || text.lines().nth(1).unwrap().starts_with("main,1,"),
            "{text}"
        );
        assert_eq!(text.lines().count(), history.len() + 1);
        let disk = dir.join("disk_loading.csv");
        vbm::model::output::write_disk_loading_csv(
            &disk,
            run.model().records(0).unwrap().iter().map(|r| ("main", r)),
        )
        .unwrap();
        assert_eq!(
            std::fs::read_to_string(&disk).unwrap().lines().count(),
            30 * 48 + 1
        );
    }
}

#[test]
fn stall_everywhere_reports_limited_and_keeps_angles_within_limits() {
    let dir = scratch("trim_stall");
    let foil = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let mut rotor = hover_rotor(foil.to_str().unwrap());
    patch(
        &mut rotor,
        json!({"trim": {"mode": "thrust", "target": {"ct": 0.05}, "relaxation": 1.0, "collective_limits_deg": [-5.0, 25.0]}}),
    );
    let mut run = standalone(
        &dir,
        vec![rotor],
        InflowModel::Uniform { longitudinal: None },
        [0.0; 3],
        DiskGrid {
            radial: 40,
            azimuthal: 4,
        },
    );
    run.run(12).unwrap();
    let state = run.model().rotor_state(0).unwrap();
    let theta = state.pitch.collective.to_degrees();
    assert!((-5.0..=25.0).contains(&theta), "θ0 = {theta}");
    assert!(
        matches!(
            state.trim_status,
            TrimStatus::Limited | TrimStatus::Damped | TrimStatus::Converging
        ),
        "{:?}",
        state.trim_status
    );
    assert!(
        state.trim_residual.is_finite() && state.trim_residual > 0.01,
        "the target cannot be reached: {}",
        state.trim_residual
    );
    for h in run.model().trim_history(0).unwrap() {
        assert!(h.collective_deg.is_finite() && h.ct.is_finite() && h.residual.is_finite());
    }
    assert!(state.loads.thrust.is_finite() && state.loads.ct < 0.05);
}

#[test]
fn two_rotors_trim_independently_to_their_own_targets() {
    let dir = scratch("trim_two");
    let foil = linear_airfoil(&dir, "lin", A, 0.01);
    let mut left = rotor_json(&foil, 0.1);
    patch(
        &mut left,
        json!({"name": "left", "centre": [0.0, -3.0, 0.0], "trim": {"mode": "thrust", "target": {"ct": 0.004}, "tolerance": 1e-9}}),
    );
    let mut right = rotor_json(&foil, 0.1);
    patch(
        &mut right,
        json!({"name": "right", "centre": [0.0, 3.0, 0.0], "rotation": "cw", "trim": {"mode": "thrust", "target": {"ct": 0.007}, "tolerance": 1e-9}}),
    );
    let mut run = standalone(
        &dir,
        vec![left, right],
        InflowModel::Uniform { longitudinal: None },
        [0.0, 0.0, -2.0],
        DiskGrid {
            radial: 30,
            azimuthal: 8,
        },
    );
    run.run(20).unwrap();
    let (a, b) = (
        run.model().rotor_state(0).unwrap(),
        run.model().rotor_state(1).unwrap(),
    );
    assert!(
        (a.loads.ct - 0.004).abs() < 1e-8 && (b.loads.ct - 0.007).abs() < 1e-8,
        "{} {}",
        a.loads.ct,
        b.loads.ct
    );
    assert!(b.pitch.collective > a.pitch.collective + 1f64.to_radians());
}

/// A rotor from r = 0.1R twisted for uniform inflow ratio `lambda` in hover with the exact
/// velocity triangle (Cd = 0): annulus momentum 4πρr v² = N_b ½ρU²c a (θ − φ) cos φ per unit
/// span, so θ(x) = φ + 8πxλ² / (N_b (c/R) a (x² + λ²) cos φ), φ = atan(λ/x); 91 stations.
fn ideal_rotor(foil: &str, lambda: f64) -> serde_json::Value {
    let stations: Vec<serde_json::Value> = (0..=90)
        .map(|k| {
            let x = 0.1 + 0.9 * k as f64 / 90.0;
            let phi = lambda.atan2(x);
            let theta = phi + 8.0 * PI * x * lambda * lambda / (3.0 * 0.08 * A * (x * x + lambda * lambda) * phi.cos());
            json!({"r_over_R": x, "chord": 0.08, "twist_deg": theta.to_degrees(), "airfoil": "foil"})
        })
        .collect();
    let mut r = rotor_json(foil, 0.1);
    patch(
        &mut r,
        json!({"root_radius": 0.1, "pitch": {"collective_deg": 0.0}}),
    );
    r["blade"]["stations"] = serde_json::Value::Array(stations);
    r
}

fn ring_ratios(run: &Standalone) -> Vec<f64> {
    let omega_r = 600.0 * TAU / 60.0;
    run.inflow_state(0)
        .unwrap()
        .ring_velocity
        .iter()
        .map(|v| v / omega_r)
        .collect()
}

#[test]
fn bemt_ideal_twist_hover_is_uniform_with_figure_of_merit_near_one() {
    let dir = scratch("bemt_ideal");
    let foil = linear_airfoil(&dir, "lin", A, 1e-7);
    // The ideal twist makes the axial balance uniform; the swirl (a′ ≈ λ²/x² in hover, a third
    // at the innermost ring) is left out, as in the classical result (Leishman 2006, § 3.3).
    let mut run = standalone(
        &dir,
        vec![ideal_rotor(&foil, 0.04)],
        InflowModel::Bemt {
            tip_loss: false,
            swirl: false,
        },
        [0.0; 3],
        DiskGrid {
            radial: 60,
            azimuthal: 4,
        },
    );
    run.run(0).unwrap();
    let loads = run.model().rotor_state(0).unwrap().loads;
    // Momentum over the whole disk: λ = √(CT/2) (over the swept annulus it is 0.5 % higher).
    let lambda = (loads.ct / 2.0).sqrt();
    let ratios = ring_ratios(&run);
    let spread = ratios
        .iter()
        .map(|l| (l - lambda).abs() / lambda)
        .fold(0.0, f64::max);
    println!(
        "CT {:.6}, λ = √(CT/2) = {lambda:.6}, rings {:.6}..{:.6}, largest deviation {:.3} %",
        loads.ct,
        ratios.iter().cloned().fold(f64::INFINITY, f64::min),
        ratios.iter().cloned().fold(0.0, f64::max),
        100.0 * spread
    );
    assert!(spread < 0.01, "inflow not uniform within 1 %: {spread}");
    // Figure of merit CT^1.5/(√2 CP) → √(1 − 0.1²) = 0.995 (momentum over the annulus) as Cd → 0.
    let fm = loads.ct.powf(1.5) / (2f64.sqrt() * loads.cp);
    assert!(fm > 0.99 && fm < 1.0, "FM {fm}");
}

#[test]
fn bemt_climb_reproduces_the_momentum_induced_velocity() {
    let dir = scratch("bemt_climb");
    let foil = linear_airfoil(&dir, "lin", A, 1e-7);
    let climb = 3.0;
    let mut run = standalone(
        &dir,
        vec![ideal_rotor(&foil, 0.06)],
        InflowModel::Bemt {
            tip_loss: false,
            swirl: true,
        },
        [0.0, 0.0, -climb],
        DiskGrid {
            radial: 60,
            azimuthal: 4,
        },
    );
    run.run(0).unwrap();
    let loads = run.model().rotor_state(0).unwrap().loads;
    // v_h² = T/(2ρA) over the annulus the blade sweeps; v_i = −Vc/2 + √((Vc/2)² + v_h²).
    let area = PI * (1.0 - 0.01);
    let vh2 = loads.thrust / (2.0 * 1.225 * area);
    let expected = -climb / 2.0 + ((climb / 2.0).powi(2) + vh2).sqrt();
    let velocities = &run.inflow_state(0).unwrap().ring_velocity;
    // Area-weighted mean over the rings (uniform in r: weight ∝ r).
    let rings = velocities.len();
    let (mut num, mut den) = (0.0, 0.0);
    for (i, v) in velocities.iter().enumerate() {
        let r = 0.1 + 0.9 * (i as f64 + 0.5) / rings as f64;
        num += v * r;
        den += r;
    }
    let mean = num / den;
    println!("climb {climb} m/s: mean v_i {mean:.5}, momentum {expected:.5}");
    assert!(rel(mean, expected) < 0.01, "{mean} vs {expected}");
}

#[test]
fn pitt_peters_reduces_to_uniform_momentum_in_axial_flight() {
    let dir = scratch("pitt_axial");
    let foil = linear_airfoil(&dir, "lin", A, 0.01);
    let rotor = rotor_json(&foil, 0.1);
    let grid = DiskGrid {
        radial: 30,
        azimuthal: 24,
    };
    let mut uniform = standalone(
        &dir,
        vec![rotor.clone()],
        InflowModel::Uniform { longitudinal: None },
        [0.0, 0.0, -2.0],
        grid,
    );
    let mut pitt = standalone(
        &dir,
        vec![rotor],
        InflowModel::PittPeters,
        [0.0, 0.0, -2.0],
        grid,
    );
    uniform.run(0).unwrap();
    pitt.run(0).unwrap();
    let (u, p) = (
        uniform.inflow_state(0).unwrap(),
        pitt.inflow_state(0).unwrap(),
    );
    assert!(
        rel(p.lambda0, u.lambda0) < 1e-9,
        "{} vs {}",
        p.lambda0,
        u.lambda0
    );
    assert!(
        p.lambda1s.abs() < 1e-9 && p.lambda1c.abs() < 1e-9,
        "{} {}",
        p.lambda1s,
        p.lambda1c
    );
    let (tu, tp) = (
        uniform.model().rotor_state(0).unwrap().loads.thrust,
        pitt.model().rotor_state(0).unwrap().loads.thrust,
    );
    assert!(rel(tp, tu) < 1e-9);
}

#[test]
fn bemt_collective_sweep_is_smooth_and_monotonic_in_the_attached_range() {
    let dir = scratch("bemt_sweep");
    let foil = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let mut cts = Vec::new();
    for k in 0..=20 {
        let theta = 0.5 * k as f64;
        let mut rotor = hover_rotor(foil.to_str().unwrap());
        patch(
            &mut rotor,
            json!({"root_radius": 0.15, "pitch": {"collective_deg": theta},
            "blade": {"stations": [{"r_over_R": 0.15, "chord": 0.08, "airfoil": "foil"}, {"r_over_R": 1.0, "chord": 0.08, "airfoil": "foil"}]}}),
        );
        let mut run = standalone(
            &dir,
            vec![rotor],
            InflowModel::Bemt {
                tip_loss: true,
                swirl: true,
            },
            [0.0; 3],
            DiskGrid {
                radial: 40,
                azimuthal: 2,
            },
        );
        run.run(0).unwrap();
        cts.push(run.model().rotor_state(0).unwrap().loads.ct);
    }
    println!("CT(θ0 = 0..10°): {cts:?}");
    let steps: Vec<f64> = cts.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(steps.iter().all(|&d| d > 0.0), "not monotonic: {steps:?}");
    // Smooth: no step differs from its neighbour by more than a third of it.
    for w in steps[2..].windows(2) {
        assert!((w[1] - w[0]).abs() < w[0] / 3.0, "not smooth: {steps:?}");
    }
}

#[test]
fn frozen_flow_trim_in_a_host_loop_reaches_the_target() {
    let dir = scratch("trim_frozen");
    let foil = linear_airfoil(&dir, "lin", A, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"trim": {"mode": "full", "target": {"ct": 0.0045, "cmx": 1e-5, "cmy": -2e-5}, "update_frequency": 3, "tolerance": 1e-12}}),
    );
    let mut m = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 36, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    let velocity: Vec<f64> = centres
        .chunks(3)
        .flat_map(|x| [4.0 + 0.5 * x[1], 0.0, -2.5 - 0.3 * x[0]])
        .collect();
    let mut source = vec![0.0; centres.len()];
    for _ in 0..90 {
        m.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let s = m.rotor_state(0).unwrap();
    assert_eq!(s.trim_iterations, 30, "one update every 3 calls");
    assert!(
        (s.loads.ct - 0.0045).abs() < 1e-8
            && (s.loads.cmx - 1e-5).abs() < 1e-8
            && (s.loads.cmy + 2e-5).abs() < 1e-8,
        "CT {} CMx {} CMy {}",
        s.loads.ct,
        s.loads.cmx,
        s.loads.cmy
    );
    // With ω = 0.8 each update removes ~80 % of the error: the history shows it.
    let h = m.trim_history(0).unwrap();
    assert!(
        h[3].residual < 0.05 * h[0].residual,
        "{:?}",
        h.iter().map(|r| r.residual).collect::<Vec<_>>()
    );
}

/// One full-trim update from `start` on the frozen edgewise flow of `velocity`: the step the
/// controller took (its Jacobian from the evaluation's pitch tangents), and the step a Newton
/// update with the central-difference Jacobian (±`delta` rad, by the public API) would take.
fn trim_step_against_central_differences(
    dir: &Path,
    foil: &str,
    delta: f64,
) -> ([f64; 3], [f64; 3]) {
    let target = [0.004, 2e-5, -3e-5];
    let mut rotor = rotor_json(foil, 0.1);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_deg": 7.0, "cyclic_cos_deg": 1.0, "cyclic_sin_deg": -1.5},
               "tip_loss": {"model": "prandtl"}}),
    );
    let mut trimmed = rotor.clone();
    patch(
        &mut trimmed,
        json!({"trim": {"mode": "full", "target": {"ct": target[0], "cmx": target[1], "cmy": target[2]},
               "update_frequency": 1, "relaxation": 1.0, "max_step_deg": 30.0}}),
    );
    let (centres, volumes) = polar_mesh(0.2, 1.0, 24, 72, 1, 0.1);
    let velocity: Vec<f64> = centres
        .chunks(3)
        .flat_map(|x| [12.0 + 0.5 * x[1], 0.0, -2.5 - 0.6 * x[0]])
        .collect();
    let mut source = vec![0.0; centres.len()];
    let mut plain = Model::from_json(&config(vec![rotor]), dir, Some(2)).unwrap();
    plain.set_cells(&centres, &volumes).unwrap();
    let start = plain.rotor_state(0).unwrap().pitch;
    let mut outputs = |p: [f64; 3]| {
        let pitch = vbm::rotor::Pitch {
            collective: p[0],
            cyclic_cos: p[1],
            cyclic_sin: p[2],
        };
        plain.set_rotor_pitch(0, pitch).unwrap();
        plain
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        let l = plain.rotor_state(0).unwrap().loads;
        [l.ct, l.cmx, l.cmy]
    };
    let x0 = [start.collective, start.cyclic_cos, start.cyclic_sin];
    let g0 = outputs(x0);
    let mut jacobian = nalgebra::Matrix3::zeros();
    for j in 0..3 {
        let (mut up, mut down) = (x0, x0);
        up[j] += delta;
        down[j] -= delta;
        let (gu, gd) = (outputs(up), outputs(down));
        for i in 0..3 {
            jacobian[(i, j)] = (gu[i] - gd[i]) / (2.0 * delta);
        }
    }
    let residual = nalgebra::Vector3::from_fn(|i, _| target[i] - g0[i]);
    let expected = jacobian.lu().solve(&residual).unwrap();

    let mut m = Model::from_json(&config(vec![trimmed]), dir, Some(2)).unwrap();
    m.set_cells(&centres, &volumes).unwrap();
    m.compute_sources(&velocity, None, &mut source, None)
        .unwrap();
    let p = m.rotor_state(0).unwrap().pitch;
    let taken = [
        p.collective - x0[0],
        p.cyclic_cos - x0[1],
        p.cyclic_sin - x0[2],
    ];
    (taken, [expected[0], expected[1], expected[2]])
}

#[test]
fn the_trim_jacobian_from_the_pitch_tangents_is_the_central_difference_one() {
    let dir = scratch("trim_tangents");
    // A table linear in α (constant Cd): the loads are linear in the pitch at a frozen flow,
    // so central differences are exact and the two steps agree to round-off.
    let linear = linear_airfoil(&dir, "lin", A, 0.01);
    let (taken, expected) = trim_step_against_central_differences(&dir, &linear, 1e-4);
    let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-3, "a real step: {expected:?}");
    for k in 0..3 {
        assert!(
            (taken[k] - expected[k]).abs() < 1e-9 * scale,
            "linear table, angle {k}: step {taken:?} vs central differences {expected:?}"
        );
    }
    // The shipped NACA 0012 (over α, Re and Mach): piecewise linear in α, so the tangents are
    // the slopes of the intervals the cells sit in; central differences over ±1e-5 rad cross
    // a node at a few cells only.
    let naca = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let (taken, expected) =
        trim_step_against_central_differences(&dir, naca.to_str().unwrap(), 1e-5);
    let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for k in 0..3 {
        assert!(
            (taken[k] - expected[k]).abs() < 1e-3 * scale,
            "NACA 0012, angle {k}: step {taken:?} vs central differences {expected:?}"
        );
    }
}
