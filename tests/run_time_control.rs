//! Run-time control (docs/integration/run-time-control.md): the rotor speed as a host sets
//! it, the rpm trim of a fixed-pitch propeller to a thrust (on BEMT and on a frozen flow),
//! dimensional targets for the collective, and `update_rotor` as a host drives it.

mod common;

use std::f64::consts::{PI, TAU};
use std::path::Path;

use common::*;
use serde_json::json;
use vbm::physics::trim::TrimStatus;
use vbm::standalone::{DiskGrid, InflowModel, Standalone};
use vbm::Model;

/// The fixed-pitch propeller of `examples/propeller.json` (R = 0.75 m, 2 blades, NACA 0012
/// from XFOIL, 18° at 0.75R, Prandtl tip loss) at 2400 rpm, as a rotor of a test
/// configuration; `trim` its trim section.
fn propeller(trim: serde_json::Value) -> serde_json::Value {
    let foil = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let station = |x: f64, c: f64, twist: f64| json!({"r_over_R": x, "chord": c, "twist_deg": twist, "airfoil": "naca0012"});
    json!({
        "name": "propeller", "centre": [0, 0, 0], "normal": [1, 0, 0],
        "tip_radius": 0.75, "root_radius": 0.15, "blades": 2, "rpm": 2400, "mode": "floating",
        "blade": {"stations": [station(0.2, 0.09, 30.898), station(0.5, 0.11, 7.199),
            station(0.75, 0.1, 0.0), station(1.0, 0.07, -3.818)]},
        "airfoils": {"naca0012": foil},
        "pitch": {"collective_deg": 18.0, "collective_reference_r_over_R": 0.75},
        "tip_loss": {"model": "prandtl"}, "propeller": true, "trim": trim
    })
}

const GRID: DiskGrid = DiskGrid {
    radial: 24,
    azimuthal: 4,
};

/// The propeller as an embedded disk of thickness 0.05 m (for a host's polar mesh).
fn embedded(trim: serde_json::Value) -> String {
    let mut rotor = propeller(trim);
    patch(&mut rotor, json!({"mode": "embedded", "thickness": 0.05}));
    config(vec![rotor])
}

/// The propeller on BEMT in a 20 m/s flight, with trim section `trim`.
fn on_bemt(trim: serde_json::Value) -> Standalone {
    let model = Model::from_json(&config(vec![propeller(trim)]), Path::new("."), Some(1))
        .unwrap_or_else(|e| panic!("{e}"));
    let inflow = InflowModel::Bemt {
        tip_loss: true,
        swirl: true,
    };
    Standalone::new(model, inflow, [-20.0, 0.0, 0.0], GRID).unwrap_or_else(|e| panic!("{e}"))
}

/// The propeller's converged BEMT loads at `rpm`, no trim.
fn loads_at(rpm: f64) -> vbm::physics::loads::RotorLoads {
    let mut run = on_bemt(json!({"mode": "none"}));
    run.update_rotor(0, &json!({ "rpm": rpm }).to_string())
        .unwrap();
    run.run(0).unwrap();
    run.model().rotor_state(0).unwrap().loads
}

#[test]
fn an_rpm_trim_reaches_a_thrust_on_bemt_in_at_most_eight_updates() {
    // The thrust the propeller gives at 2700 rpm, asked for from 2400 rpm.
    let goal = loads_at(2700.0).thrust;
    let trim = json!({"mode": "thrust", "controls": ["rpm"], "target": {"thrust": goal},
        "relaxation": 1.0, "tolerance": 1e-9});
    let mut run = on_bemt(trim);
    let updates = run.run(20).unwrap();
    let state = run.model().rotor_state(0).unwrap();
    let rpm = state.speed * 60.0 / TAU;
    let history = run.model().trim_history(0).unwrap();
    for h in history {
        println!(
            "update {}: {:.6} rpm, residual {:.3e}",
            h.iteration, h.rpm, h.residual
        );
    }
    assert!(updates <= 8, "{updates} updates");
    assert_eq!(state.trim_status, TrimStatus::Converged);
    // Residual in CT units at the configured speed: below 1e-6 means T within
    // 1e-6·ρπR²(Ω₀R)² ≈ 0.07 N; the tolerance asked is 1e-9.
    assert!(state.trim_residual < 1e-9, "{}", state.trim_residual);
    assert!(
        rel(state.loads.thrust, goal) < 1e-6,
        "{} vs {goal} N",
        state.loads.thrust
    );
    assert!((rpm - 2700.0).abs() < 1e-3, "{rpm} rpm");
    // The collective stayed where it was: only the speed moved.
    assert_eq!(state.pitch.collective, 18f64.to_radians());
}

#[test]
fn a_torque_or_power_target_trims_the_collective() {
    // At 2400 rpm, the collective that absorbs a given power: the power read at 19°.
    let mut at19 = on_bemt(json!({"mode": "none"}));
    at19.update_rotor(0, r#"{"pitch": {"collective_deg": 19}}"#)
        .unwrap();
    at19.run(0).unwrap();
    let power = at19.model().rotor_state(0).unwrap().loads.power;
    let trim = json!({"mode": "thrust", "target": {"power": power}, "relaxation": 1.0,
        "tolerance": 1e-10});
    let mut run = on_bemt(trim);
    run.run(20).unwrap();
    let state = run.model().rotor_state(0).unwrap();
    assert_eq!(state.trim_status, TrimStatus::Converged);
    assert!(
        rel(state.loads.power, power) < 1e-7,
        "{} vs {power} W",
        state.loads.power
    );
    assert!(
        (state.pitch.collective.to_degrees() - 19.0).abs() < 1e-4,
        "{}°",
        state.pitch.collective.to_degrees()
    );
}

#[test]
fn thrust_on_a_prescribed_disk_goes_with_the_square_of_the_speed_set_at_run_time() {
    // A uniform-CT actuator disk: T = CT ρπR²(ΩR)² exactly, whatever the flow.
    let rotor = json!({"name": "disk", "centre": [0, 0, 0], "tip_radius": 1.0, "blades": 3,
        "rpm": 600, "thickness": 0.1, "loading": "prescribed",
        "prescribed": {"uniform_ct": 0.008}});
    let mut m = Model::from_json(&config(vec![rotor]), Path::new("."), Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.0, 1.0, 8, 16, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    let n = volumes.len();
    let u = uniform([0.0, 0.0, -2.0], n);
    let mut s = vec![0.0; 3 * n];
    let thrust_at = |m: &mut Model, s: &mut Vec<f64>| {
        m.compute_sources(&u, None, s, None).unwrap();
        m.rotor_state(0).unwrap().loads.thrust
    };
    let t600 = thrust_at(&mut m, &mut s);
    let tip = 600.0 * TAU / 60.0;
    assert!(rel(t600, 0.008 * 1.225 * PI * tip * tip) < 1e-12, "{t600}");
    m.set_rotor_speed(0, 900.0).unwrap();
    let t900 = thrust_at(&mut m, &mut s);
    assert!(rel(t900, t600 * 2.25) < 1e-12, "{t900} vs {}", 2.25 * t600);
    assert!(rel(m.rotor_state(0).unwrap().loads.ct, 0.008) < 1e-12);
    // A bad speed is refused and changes nothing.
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let e = m.set_rotor_speed(0, bad).unwrap_err().to_string();
        assert!(
            e.contains("rev/min") && e.contains("set_rotor_speed"),
            "{e}"
        );
    }
    assert_eq!(thrust_at(&mut m, &mut s), t900);
}

#[test]
fn an_rpm_trim_on_a_frozen_flow_converges_inside_a_host_loop() {
    // A host with a frozen uniform inflow of 20 m/s through the disk plus 3 m/s induced: the
    // model's own controller moves the rpm every call.
    let trim = json!({"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 300.0},
        "update_frequency": 1, "relaxation": 1.0, "tolerance": 1e-10});
    let mut m = Model::from_json(&embedded(trim), Path::new("."), Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.15, 0.75, 24, 36, 1, 0.05);
    // The mesh lies in z = 0; the propeller's normal is x: turn the cells about y.
    let centres: Vec<f64> = centres
        .chunks(3)
        .flat_map(|c| [-c[2], c[1], c[0]])
        .collect();
    m.set_cells(&centres, &volumes).unwrap();
    let n = volumes.len();
    let u = uniform([-23.0, 0.0, 0.0], n);
    let mut s = vec![0.0; 3 * n];
    let mut calls = 0;
    while calls < 12 {
        m.compute_sources(&u, None, &mut s, None).unwrap();
        calls += 1;
        if m.rotor_state(0).unwrap().trim_status == TrimStatus::Converged {
            break;
        }
    }
    let state = m.rotor_state(0).unwrap();
    assert_eq!(
        state.trim_status,
        TrimStatus::Converged,
        "after {calls} calls"
    );
    assert!(calls <= 8, "{calls} calls");
    assert!(
        rel(state.loads.thrust, 300.0) < 1e-6,
        "{} N",
        state.loads.thrust
    );
    // Sources sum to the rotor force at the trimmed speed.
    let sum: f64 = (0..n).map(|c| s[3 * c] * volumes[c]).sum();
    assert!(rel(-sum, state.loads.force[0]) < 1e-12, "{sum}");
    println!(
        "frozen-flow rpm trim: {:.3} rpm after {calls} calls",
        state.speed * 60.0 / TAU
    );
}

#[test]
fn the_rotor_speed_goes_with_a_saved_state() {
    let trim = json!({"mode": "none"});
    let text = embedded(trim);
    let build = || {
        let mut m = Model::from_json(&text, Path::new("."), Some(1)).unwrap();
        let (centres, volumes) = polar_mesh(0.15, 0.75, 6, 12, 1, 0.05);
        let centres: Vec<f64> = centres
            .chunks(3)
            .flat_map(|c| [-c[2], c[1], c[0]])
            .collect();
        m.set_cells(&centres, &volumes).unwrap();
        (m, volumes.len())
    };
    let (mut a, n) = build();
    a.set_rotor_speed(0, 3100.0).unwrap();
    let saved = a.save_state();
    let (mut b, _) = build();
    b.restore_state(&saved).unwrap();
    let u = uniform([-20.0, 0.0, 0.0], n);
    let (mut sa, mut sb) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
    a.compute_sources(&u, None, &mut sa, None).unwrap();
    b.compute_sources(&u, None, &mut sb, None).unwrap();
    assert_eq!(sa, sb);
    assert_eq!(b.rotor_state(0).unwrap().speed, 3100.0 * TAU / 60.0);
}

#[test]
fn a_speed_moved_beyond_the_airfoil_tables_is_a_warning_while_it_lasts() {
    // The propeller's NACA 0012 tables end at M = 0.7: at 2400 rpm every section is inside,
    // at 3600 rpm the tip (ΩR = 283 m/s, M = 0.83) is not.
    let mut run = on_bemt(json!({"mode": "none"}));
    run.run(0).unwrap();
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
    run.update_rotor(0, r#"{"rpm": 3600}"#).unwrap();
    run.run(0).unwrap();
    let warnings = run.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("3600.0 rpm") && warnings[0].contains("Mach range"),
        "{}",
        warnings[0]
    );
    run.update_rotor(0, r#"{"rpm": 2400}"#).unwrap();
    run.run(0).unwrap();
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
}
