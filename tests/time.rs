//! Time-accurate runs (docs/theory/time.md): the Pitt–Peters dynamic inflow of a standalone run against
//! its hover closed form and its steady fixed point, its order in the time step, and bad time
//! steps.

mod common;

use std::f64::consts::{PI, TAU};
use std::path::Path;

use common::*;
use serde_json::json;
use vbm::standalone::{DiskGrid, InflowModel, Standalone};
use vbm::Model;

const GRID: DiskGrid = DiskGrid {
    radial: 12,
    azimuthal: 16,
};
/// Ω of the test rotors (600 rpm) [rad/s].
const OMEGA: f64 = 600.0 * TAU / 60.0;

fn pitt_peters(dir: &Path, rotor: serde_json::Value, freestream: [f64; 3]) -> Standalone {
    let model = Model::from_json(&config(vec![rotor]), dir, Some(1)).unwrap();
    Standalone::new(model, InflowModel::PittPeters, freestream, GRID).unwrap()
}

/// A rotor whose thrust is prescribed: CT = `ct` however the air moves through it.
fn thrust_step(name: &str, ct: f64) -> Standalone {
    let dir = scratch(name);
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"loading": "prescribed", "prescribed": {"uniform_ct": ct}}),
    );
    pitt_peters(&dir, rotor, [0.0; 3])
}

/// The largest |λ0 − λ0_exact| over `turns` radians of Ωt in steps of `step` radians, for a
/// hover thrust step from rest: M λ̇0 + 2λ0 λ0 = CT (L = 1/(2v_T), v_T = λ0 in hover) with
/// M = 128/(75π Ω) integrates to λ0 = √(CT/2) tanh(√(2CT) · Ωt · 75π/128).
fn thrust_step_error(step: f64, turns: f64) -> f64 {
    let ct = 0.0046;
    let mut run = thrust_step("time_step", ct);
    let rate = (2.0 * ct).sqrt() * 75.0 * PI / 128.0;
    let mut worst: f64 = 0.0;
    let steps = (turns / step).round() as usize;
    for n in 1..=steps {
        run.advance(step / OMEGA).unwrap();
        let exact = (0.5 * ct).sqrt() * (rate * n as f64 * step).tanh();
        let state = run.inflow_state(0).unwrap();
        worst = worst.max((state.lambda0 - exact).abs());
        assert!(
            state.lambda1s.abs() < 1e-12 && state.lambda1c.abs() < 1e-12,
            "a uniform disk in hover has no harmonics: {} {}",
            state.lambda1s,
            state.lambda1c
        );
    }
    assert!((run.time() - turns / OMEGA).abs() < 1e-12);
    worst
}

#[test]
fn a_hover_thrust_step_follows_the_pitt_peters_closed_form_at_fourth_order() {
    // λ∞ = √(CT/2) = 0.048; the rise takes about 1/(√(2CT) 75π/128) = 18 radians of Ωt.
    let lambda_inf = (0.5f64 * 0.0046).sqrt();
    let (coarse, fine) = (thrust_step_error(2.0, 80.0), thrust_step_error(1.0, 80.0));
    assert!(
        fine < 1e-4 * lambda_inf,
        "Ω dt = 1 rad: λ0 off by {fine:e} (λ∞ = {lambda_inf})"
    );
    let order = (coarse / fine).log2();
    assert!(
        (3.5..4.6).contains(&order),
        "the classical Runge–Kutta scheme is fourth order: errors {coarse:e}, {fine:e} give {order}"
    );
}

#[test]
fn pitt_peters_in_time_settles_on_the_steady_solution() {
    // μ = 0.15 with a small descent: all three states non-zero.
    let dir = scratch("time_fixed_point");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_deg": 8.0, "cyclic_sin_deg": -2.0}}),
    );
    let freestream = [-0.15 * OMEGA, 0.0, 0.5];
    let mut steady = pitt_peters(&dir, rotor.clone(), freestream);
    steady.converge_inflow().unwrap();
    let target = steady.inflow_state(0).unwrap().clone();
    assert!(target.lambda0 > 0.01 && target.lambda1s.abs() > 1e-4 && target.lambda1c > 1e-3);

    let mut unsteady = pitt_peters(&dir, rotor, freestream);
    for _ in 0..400 {
        unsteady.advance(0.5 / OMEGA).unwrap();
    }
    let state = unsteady.inflow_state(0).unwrap();
    for (got, want) in [
        (state.lambda0, target.lambda0),
        (state.lambda1s, target.lambda1s),
        (state.lambda1c, target.lambda1c),
    ] {
        assert!((got - want).abs() < 1e-8, "{got} against steady {want}");
    }
    let (a, b) = (
        unsteady.model().rotor_loads(0).unwrap().thrust,
        steady.model().rotor_loads(0).unwrap().thrust,
    );
    assert!(rel(a, b) < 1e-7, "thrust {a} against steady {b}");
}

#[test]
fn a_bad_time_step_is_an_error_and_changes_nothing() {
    let mut run = thrust_step("time_bad", 0.0046);
    run.advance(0.01).unwrap();
    let (state, time) = (run.inflow_state(0).unwrap().clone(), run.time());
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let e = run.advance(dt).unwrap_err().to_string();
        assert!(e.contains("positive number of seconds"), "{e}");
        assert_eq!(run.inflow_state(0).unwrap(), &state);
        assert_eq!(run.time(), time);
    }
}

/// A hinged rotor on Pitt–Peters inflow at μ = 0.15 (trim none; the runner solves the flapping
/// on the converged inflow).
fn articulated(name: &str, collective_deg: f64) -> Standalone {
    let dir = scratch(name);
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_deg": collective_deg, "cyclic_sin_deg": -2.0},
               "flapping": {"model": "hinged", "hinge_offset": 0.05, "lock_number": 6.0},
               "trim": {"mode": "none", "tolerance": 1e-13}}),
    );
    let mut run = pitt_peters(&dir, rotor, [-0.15 * OMEGA, 0.0, 0.5]);
    run.run(30).unwrap();
    run
}

/// [β0, β1c, β1s, λ0, λ1s, λ1c] of rotor 0.
fn blade_and_inflow(run: &Standalone) -> [f64; 6] {
    let f = run.model().rotor_state(0).unwrap().flapping;
    let s = run.inflow_state(0).unwrap();
    [f.coning, f.cos, f.sin, s.lambda0, s.lambda1s, s.lambda1c]
}

/// Blades and inflow together (the Strang split of `Standalone::advance`): the steady state of
/// both stays, and a collective step converges at second order.
#[test]
fn flapping_blades_on_dynamic_inflow_keep_their_steady_state_and_step_at_second_order() {
    let mut steady = articulated("time_flap_fixed_point", 8.0);
    let start = blade_and_inflow(&steady);
    assert!(
        start[0] > 0.01 && start[1].abs() > 1e-3 && start[5] > 1e-3,
        "{start:?}"
    );
    for _ in 0..20 {
        steady.advance(0.5 / OMEGA).unwrap();
    }
    let kept = blade_and_inflow(&steady);
    for k in 0..6 {
        assert!(
            (kept[k] - start[k]).abs() < 1e-9,
            "state {k}: {kept:?} from {start:?}"
        );
    }
    // From the 8° state, the collective to 10°, one revolution.
    let after = |steps: usize| {
        let mut run = articulated("time_flap_order", 8.0);
        let pitch = run.model().rotor_state(0).unwrap().pitch;
        run.set_rotor_pitch(
            0,
            vbm::rotor::Pitch {
                collective: 10f64.to_radians(),
                ..pitch
            },
        )
        .unwrap();
        for _ in 0..steps {
            run.advance(TAU / OMEGA / steps as f64).unwrap();
        }
        blade_and_inflow(&run)
    };
    let reference = after(256);
    let error = |s: [f64; 6]| {
        (0..6)
            .map(|k| (s[k] - reference[k]).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (error(after(16)), error(after(32)));
    let order = (coarse / fine).log2();
    assert!(
        (1.8..2.4).contains(&order),
        "order {order}: errors {coarse:e}, {fine:e}"
    );
    // The coning has risen by most of γ/8 · 2° (the inflow takes some back).
    assert!(
        reference[0] - start[0] > 0.5f64.to_radians(),
        "{reference:?}"
    );
}
