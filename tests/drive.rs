//! Rotor-speed dynamics in time (docs/theory/drive.md): J Ω̇ = Q_aero − Q_shaft on a frozen
//! flow against an independent integration of the model's own steady torques, the host's
//! torque, a restart in the middle of a spin-down, and the configuration's checks.

mod common;

use std::f64::consts::TAU;

use common::*;
use serde_json::{json, Value};
use vbm::Model;

const RPM: f64 = TAU / 60.0;

/// The test rotor (R = 1 m, 3 blades, 8° untwisted, 600 rpm) on a polar mesh of its slab,
/// with drive `drive`, and the frozen velocity of a 2 m/s descent through it.
fn rotor(dir: &str, drive: Value) -> (Model, Vec<f64>) {
    let dir = scratch(dir);
    let foil = linear_airfoil(&dir, "foil", 5.7, 0.011);
    let mut r = rotor_json(&foil, 0.1);
    patch(&mut r, json!({ "drive": drive }));
    let mut m = Model::from_json(&config(vec![r]), &dir, Some(1)).unwrap_or_else(|e| panic!("{e}"));
    let (centres, volumes) = polar_mesh(0.2, 1.0, 8, 16, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    let u = uniform([0.0, 0.0, -2.0], volumes.len());
    (m, u)
}

/// The shaft torque the rotor absorbs at `rpm` on the frozen flow, steady [N·m].
fn torque_at(m: &mut Model, u: &[f64], rpm: f64) -> f64 {
    let mut s = vec![0.0; u.len()];
    m.set_rotor_speed(0, rpm).unwrap();
    m.compute_sources(u, None, &mut s, None).unwrap();
    m.rotor_state(0).unwrap().loads.torque
}

/// Steps `m` by `steps` of `dt` on the frozen flow `u`; the rotor speed after each [rpm].
fn spin(m: &mut Model, u: &[f64], dt: f64, steps: usize) -> Vec<f64> {
    let mut s = vec![0.0; u.len()];
    (0..steps)
        .map(|_| {
            m.advance(dt).unwrap();
            m.compute_sources(u, None, &mut s, None).unwrap();
            m.rotor_state(0).unwrap().speed / RPM
        })
        .collect()
}

#[test]
fn a_free_wheeling_rotor_slows_as_its_own_torque_curve_integrated_independently() {
    // J = 0.05 kg·m² and no shaft torque: J Ω̇ = −Q(Ω), Q the steady torque the blades absorb.
    let drive = json!({"inertia": 0.05});
    let (mut m, u) = rotor("drive_free_wheel", drive.clone());
    // The independent solution: Q(Ω) tabulated from steady evaluations (a cubic in Ω fits the
    // blade element's torque to 1e-6 here), integrated by RK4 in steps of 0.1 ms.
    let speeds = [300.0, 400.0, 500.0, 600.0];
    let torques: Vec<f64> = speeds.iter().map(|&r| torque_at(&mut m, &u, r)).collect();
    let q = |w: f64| lagrange(&speeds.map(|r| r * RPM), &torques, w);
    let (mut w, h) = (600.0 * RPM, 1e-4);
    for _ in 0..(0.5 / h) as usize {
        let f = |w: f64| -q(w) / 0.05;
        let k1 = f(w);
        let k2 = f(w + 0.5 * h * k1);
        let k3 = f(w + 0.5 * h * k2);
        let k4 = f(w + h * k3);
        w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    let reference = w / RPM;
    // vbm: Heun's steps of 10 ms and 5 ms; second order.
    let errors: Vec<f64> = [0.01, 0.005]
        .iter()
        .map(|&dt| {
            let (mut m, u) = rotor("drive_free_wheel", drive.clone());
            let end = *spin(&mut m, &u, dt, (0.5 / dt) as usize).last().unwrap();
            println!("dt {dt}: {end:.9} rpm vs {reference:.9}");
            (end - reference).abs()
        })
        .collect();
    assert!(reference < 590.0 && reference > 300.0, "{reference} rpm");
    assert!(errors[1] < 4e-3, "{errors:?} rpm");
    let order = (errors[0] / errors[1]).log2();
    assert!((1.8..2.3).contains(&order), "order {order}: {errors:?}");
}

/// The Lagrange polynomial through (xs, ys) at x.
fn lagrange(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    (0..xs.len())
        .map(|i| {
            let l: f64 = (0..xs.len())
                .filter(|&j| j != i)
                .map(|j| (x - xs[j]) / (xs[i] - xs[j]))
                .product();
            l * ys[i]
        })
        .sum()
}

#[test]
fn a_motor_torque_equal_to_the_rotors_holds_its_speed_and_the_host_can_set_it() {
    let (mut m, u) = rotor("drive_host", json!({"inertia": 0.05, "torque": "host"}));
    let absorbed = torque_at(&mut m, &u, 600.0);
    // A motor drives the rotor: the shaft takes −Q from it.
    m.set_rotor_drive_torque(0, -absorbed).unwrap();
    let held = spin(&mut m, &u, 0.01, 20);
    for rpm in &held {
        assert!((rpm - 600.0).abs() < 1e-9, "{rpm}");
    }
    assert_eq!(m.rotor_state(0).unwrap().shaft_torque, -absorbed);
    // Twice the torque spins it up; the first step's gain is close to ΔQ dt / J.
    m.set_rotor_drive_torque(0, -2.0 * absorbed).unwrap();
    let up = spin(&mut m, &u, 0.001, 1)[0];
    let expected = 600.0 + absorbed * 0.001 / 0.05 / RPM;
    assert!(
        up > 600.0 && rel(up - 600.0, expected - 600.0) < 0.02,
        "{up} vs {expected}"
    );
    for bad in [f64::NAN, f64::INFINITY] {
        let e = m.set_rotor_drive_torque(0, bad).unwrap_err().to_string();
        assert!(
            e.contains("finite") && e.contains("set_rotor_drive_torque"),
            "{e}"
        );
    }
    // A drive of another law does not take the host's torque.
    let (mut other, _) = rotor("drive_host_refused", json!({"inertia": 0.05}));
    let e = other
        .set_rotor_drive_torque(0, 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"torque\": \"host\""), "{e}");
}

#[test]
fn a_spin_down_restarted_half_way_ends_where_a_straight_one_does() {
    let drive = json!({"inertia": 0.05, "shaft_torque": 0.5});
    let (mut straight, u) = rotor("drive_restart", drive.clone());
    let whole = spin(&mut straight, &u, 0.01, 40);
    let (mut first, _) = rotor("drive_restart", drive.clone());
    spin(&mut first, &u, 0.01, 20);
    let state = first.save_state();
    let (mut second, _) = rotor("drive_restart", drive);
    second.restore_state(&state).unwrap();
    let rest = spin(&mut second, &u, 0.01, 20);
    assert_eq!(rest.last(), whole.last());
    assert!(whole[39] < whole[0], "{whole:?}");
}

#[test]
fn a_drive_that_conflicts_with_the_trim_or_misses_its_law_is_refused_by_key() {
    let dir = scratch("drive_checks");
    let foil = linear_airfoil(&dir, "foil", 5.7, 0.011);
    let cases = [
        (
            json!({"drive": {"inertia": 0.0}}),
            "rotors[0].drive.inertia",
        ),
        (
            json!({"drive": {"inertia": 1.0, "torque": "generator"}}),
            "rotors[0].drive.generator",
        ),
        (
            json!({"drive": {"inertia": 1.0, "torque": "host", "shaft_torque": 2.0}}),
            "rotors[0].drive.shaft_torque",
        ),
        (
            json!({"drive": {"inertia": 1.0},
                "trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 10}}}),
            "an rpm trim",
        ),
        (
            json!({"drive": {"inertia": 1.0, "torque": "generator",
                "generator": {"cut_in_rpm": 10, "region2_rpm": 20, "optimal_gain": 1.0,
                    "rated_rpm": 30, "rated_power": 1000},
                "pitch_control": {"reference_rpm": 30, "kp": 0.01, "ki": 0.01}},
                "trim": {"mode": "thrust", "target": {"ct": 0.005}}}),
            "both move the collective",
        ),
    ];
    for (change, expected) in cases {
        let mut r = rotor_json(&foil, 0.1);
        patch(&mut r, change);
        let e = Model::from_json(&config(vec![r]), &dir, Some(1))
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains(expected), "{expected}: {e}");
    }
    // The generator's gain above rated torque (k·30² = 900 N·m > 1000 W / π rad/s).
    let mut r = rotor_json(&foil, 0.1);
    patch(
        &mut r,
        json!({"drive": {"inertia": 1.0, "torque": "generator",
        "generator": {"cut_in_rpm": 10, "region2_rpm": 20, "optimal_gain": 1.0,
            "rated_rpm": 30, "rated_power": 1000}}}),
    );
    let e = Model::from_json(&config(vec![r]), &dir, Some(1))
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("optimal_gain") && e.contains("rated torque"),
        "{e}"
    );
}
