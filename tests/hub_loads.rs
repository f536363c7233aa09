//! The loads the hub transmits (docs/theory/flapping.md eqs. 8–11), checked blade by blade.
//!
//! vbm assembles the hub moment and thrust of a hinged rotor from multi-blade harmonics. Here
//! each of the four blades is followed in its own rotating frame instead: at its azimuth ψ_k
//! its flap angle, rate and acceleration (individual-blade coordinates), its aerodynamic
//! normal force from the disk cells at ψ_k, the inertial force of its flapping and of the
//! hub's turning (the hub's body rate ω dotted with the blade's own radial vector), its weight
//! and its spring; its hinge shear times the offset is a moment about r̂_k × n, summed over the
//! blades as vectors in the fixed frame, and averaged over the rotor's phase (all azimuths of
//! the mesh). The sum must be vbm's hub moment and thrust to 1e-6 of the moment scale, in a
//! steady pitch and roll rate and during a collective step in time.
//!
//! The rotor: R = 1 m, four blades hinged at e = 0.05 R with the loaded span from the hinge, a
//! uniform blade of 0.25 kg (Iβ = m L²/3, Sβ = m L/2, L = R − eR), Cl = 2πα, Cd = 0, on a
//! polar mesh of 60 rings × 120 sectors and a frozen uniform inflow.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use serde_json::json;
use vbm::math::Vector3;
use vbm::Model;

const RINGS: usize = 60;
const SECTORS: usize = 120;
const BLADES: usize = 4;
const OMEGA: f64 = 20.0 * PI;
const HINGE: f64 = 0.05;
const MASS: f64 = 0.25;
const LENGTH: f64 = 1.0 - HINGE;
const THICKNESS: f64 = 0.05;

fn inertia() -> f64 {
    MASS * LENGTH * LENGTH / 3.0
}

fn mass_moment() -> f64 {
    MASS * LENGTH / 2.0
}

/// A model of the hinged rotor on the polar mesh, at collective `collective_deg`, with
/// `fluid` merged into the configuration's fluid.
fn hinged(name: &str, collective_deg: f64, fluid: serde_json::Value) -> (Model, usize) {
    let dir = scratch(name);
    let foil = linear_airfoil(&dir, "flat", TAU, 0.0);
    let rotor = json!({
        "name": "hub", "centre": [0.0, 0.0, 0.0],
        "tip_radius": 1.0, "root_radius": HINGE, "thickness": THICKNESS,
        "blades": BLADES, "rpm": 600.0,
        "blade": {"stations": [
            {"r_over_R": HINGE, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"},
            {"r_over_R": 1.0, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"}]},
        "airfoils": {"foil": foil},
        "pitch": {"collective_deg": collective_deg},
        "flapping": {"model": "hinged", "hinge_offset": HINGE, "spring": 40.0,
                     "precone_deg": 1.0, "flap_inertia": inertia(),
                     "flap_moment": mass_moment(), "blade_mass": MASS},
        "trim": {"mode": "none", "update_frequency": 1, "relaxation": 1.0,
                 "tolerance": 1e-14, "max_step_deg": 5.0}
    });
    let mut text: serde_json::Value = serde_json::from_str(&config(vec![rotor])).unwrap();
    patch(&mut text["fluid"], fluid);
    let mut model = Model::from_json(&text.to_string(), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(HINGE, 1.0, RINGS, SECTORS, 1, THICKNESS);
    model.set_cells(&centres, &volumes).unwrap();
    (model, volumes.len())
}

/// `calls` evaluations at the uniform inflow λΩR along −z.
fn run(model: &mut Model, n: usize, calls: usize) {
    let velocity = uniform([0.0, 0.0, -0.03 * OMEGA], n);
    let mut source = vec![0.0; 3 * n];
    for _ in 0..calls {
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
}

/// The hub moment (x', y' = x, y) and the hub's thrust beyond the aerodynamic one (the blades'
/// inertial force of flapping and their weight), summed blade by blade over the rotor's phases,
/// from the model's state: its flapping, rates and accelerations, its body rate and apparent
/// gravity `gravity_n` (along n = z), and each blade's aerodynamic normal force from the
/// records at its azimuth.
fn blade_by_blade(model: &Model, omega_hub: Vector3, gravity_n: f64) -> (f64, f64, f64) {
    let state = model.rotor_state(0).unwrap();
    let beta = state.flapping.to_array();
    let rate = state.rates.flap;
    let accel = state.loads.flap_accelerations;
    let records = model.records(0).unwrap();
    let dr = LENGTH / RINGS as f64;
    // Each blade's normal force and its first moment per unit span, by sector: a blade at the
    // sector's azimuth carries dT' over the ring widths.
    let mut shear = vec![0.0; SECTORS];
    for (k, record) in records.iter().enumerate() {
        shear[k % SECTORS] += record.dt * dr;
    }
    let (s, m) = (mass_moment(), MASS);
    let spin = OMEGA + omega_hub.z; // ccw: s = 1
    let (mut mx, mut my, mut thrust) = (0.0, 0.0, 0.0);
    // The rotor at each phase: a blade in this sector and its three others.
    let phases = SECTORS / BLADES;
    for phase in 0..phases {
        for blade in 0..BLADES {
            let sector = phase + blade * phases;
            let psi = (sector as f64 + 0.5) * TAU / SECTORS as f64;
            let (sin, cos) = psi.sin_cos();
            // Individual-blade coordinates: β_k, β̇_k, β̈_k of this blade in its own frame,
            // from β0 + β1c cos ψ + β1s sin ψ with ψ = Ωt + ψ_k.
            let beta_k = beta[0] + beta[1] * cos + beta[2] * sin;
            let dd_beta = accel[0]
                + (accel[1] + 2.0 * OMEGA * rate[2] - OMEGA * OMEGA * beta[1]) * cos
                + (accel[2] - 2.0 * OMEGA * rate[1] - OMEGA * OMEGA * beta[2]) * sin;
            // The blade's radial vector and the hub's turning seen along it.
            let radial = Vector3::new(cos, sin, 0.0);
            let turning = omega_hub.dot(&radial);
            // Its hinge shear along n: the aerodynamic normal force less the inertial force of
            // the mass points' normal acceleration ρβ̈ + (Ω + w)(e + ρ)(ω·r̂), plus its weight.
            let inertial = s * dd_beta + (OMEGA + spin) * turning * (s + HINGE * m);
            let shear_k = shear[sector] - inertial + m * gravity_n;
            let spring = 40.0 * (beta_k - 1f64.to_radians());
            // Its moment on the hub, about r̂_k × n, in the fixed frame.
            let moment = radial.cross(&Vector3::z()) * (HINGE * shear_k + spring);
            mx += moment.x;
            my += moment.y;
            thrust += m * gravity_n - s * dd_beta;
        }
    }
    (
        mx / phases as f64,
        my / phases as f64,
        thrust / phases as f64,
    )
}

/// The moment scale: the thrust times the hinge offset.
fn scale(model: &Model) -> f64 {
    model.rotor_state(0).unwrap().loads.thrust.abs() * HINGE
}

/// In a steady pitch rate and a steady roll rate, the hub moment vbm assembles from harmonics
/// is the blades' own hinge shears summed in the fixed frame: the Coriolis shear
/// −(Ω + w)(ω·r̂)(Sβ + eR m_b) included. Removing it from vbm's hub moment fails this test by
/// about 4 % of the scale.
#[test]
fn in_a_steady_pitch_or_roll_rate_the_hub_moment_is_the_blades_hinge_shears() {
    for (what, omega_hub) in [
        ("pitch", Vector3::new(0.0, 0.02 * OMEGA, 0.0)),
        ("roll", Vector3::new(0.02 * OMEGA, 0.0, 0.0)),
    ] {
        let (mut model, n) = hinged(&format!("hub_loads_{what}"), 6.0, json!({}));
        model.set_rotor_rates(0, omega_hub.into()).unwrap();
        run(&mut model, n, 20);
        let l = model.rotor_state(0).unwrap().loads;
        let (mx, my, _) = blade_by_blade(&model, omega_hub, 0.0);
        let scale = scale(&model);
        println!(
            "{what}: vbm Mx {} My {}, blade by blade {mx} {my}, aerodynamic {} {}, scale {scale}",
            l.mx, l.my, l.aero_mx, l.aero_my
        );
        assert!(
            (l.mx - mx).abs() < 1e-6 * scale,
            "{what}: Mx {} vs {mx}",
            l.mx
        );
        assert!(
            (l.my - my).abs() < 1e-6 * scale,
            "{what}: My {} vs {my}",
            l.my
        );
        // A body rate makes the transmitted moment differ from the aerodynamic one.
        let gap = (l.mx - l.aero_mx).hypot(l.my - l.aero_my);
        assert!(gap > 1e-3 * scale, "{what}: {gap}");
    }
}

/// During a collective step in time the hub moment and thrust carry the blades' flap
/// accelerations, blade by blade: −Sβ β̈_k in each hinge shear (the −N_b Sβ β̈0 of the thrust).
#[test]
fn during_a_collective_step_the_hub_loads_carry_the_flap_accelerations() {
    let (mut model, n) = hinged("hub_loads_step", 4.0, json!({}));
    let q = Vector3::new(0.0, 0.01 * OMEGA, 0.0);
    model.set_rotor_rates(0, q.into()).unwrap();
    run(&mut model, n, 20);
    // Then 8° and a quarter of a revolution in steps of Ω dt = 2π/64.
    let pitch = vbm::rotor::Pitch {
        collective: 8f64.to_radians(),
        ..model.rotor_state(0).unwrap().pitch
    };
    model.set_rotor_pitch(0, pitch).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..16 {
        model.advance(TAU / 64.0 / OMEGA).unwrap();
        run(&mut model, n, 1);
        let l = model.rotor_state(0).unwrap().loads;
        let (mx, my, inertial) = blade_by_blade(&model, q, 0.0);
        let scale = scale(&model);
        worst.0 = worst.0.max((l.mx - mx).hypot(l.my - my) / scale);
        worst.1 = worst
            .1
            .max((l.hub_thrust - l.thrust - inertial).abs() / l.thrust);
        // The coning accelerates: the hub's thrust is not the aerodynamic one.
        assert!((l.hub_thrust - l.thrust).abs() > 1e-4 * l.thrust, "{l:?}");
    }
    println!(
        "collective step: worst gaps {:e} of the moment scale, {:e} of the thrust",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-6 && worst.1 < 1e-9, "{worst:?}");
}

/// Gravity lowers the coning of a hovering hinged rotor by g Sβ/(Iβ Ω² ν²) (the weight's
/// moment about the hinge against the centrifugal and spring stiffness), twice as much at a
/// load factor of 2; the hub's thrust loses the blades' weight.
#[test]
fn gravity_lowers_the_coning_by_the_weights_moment_and_a_load_factor_scales_it() {
    let g = 9.81;
    let coning = |fluid: serde_json::Value, load_factor: f64| {
        let (mut model, n) = hinged("hub_loads_gravity", 6.0, fluid);
        model
            .set_rotor_acceleration(0, [0.0, 0.0, (load_factor - 1.0) * g])
            .unwrap();
        run(&mut model, n, 20);
        let s = model.rotor_state(0).unwrap();
        (s.flapping.coning, s.loads)
    };
    let (level, without) = coning(json!({}), 1.0);
    // Without gravity a hub acceleration upward of g is a load factor of 2 on weightless
    // blades: it needs the gravity first.
    let (heavy, with) = coning(json!({"gravity": [0.0, 0.0, -g]}), 1.0);
    let (pulled, _) = coning(json!({"gravity": [0.0, 0.0, -g]}), 2.0);
    let stiffness = OMEGA * OMEGA * (inertia() + HINGE * mass_moment()) + 40.0;
    let expected = -g * mass_moment() / stiffness;
    let change = heavy - level;
    println!("coning change {change} rad, expected {expected}");
    // Small angles: the coning's own aerodynamic stiffness (its cos β in the through-flow) is
    // left out of the closed form; measured 1.6e-3.
    assert!(rel(change, expected) < 5e-3, "{change} vs {expected}");
    assert!(
        rel(pulled - level, 2.0 * change) < 1e-3,
        "{}",
        pulled - level
    );
    // The hub carries the thrust less the blades' weight (N_b m_b g).
    let weight = BLADES as f64 * MASS * g;
    assert!(rel(with.thrust - with.hub_thrust, weight) < 1e-9);
    assert_eq!(without.hub_thrust, without.thrust);
}

/// A flap stop holds the blades near it, says so, and leaves everything finite.
#[test]
fn a_flap_stop_holds_the_flapping_and_warns() {
    let dir = scratch("hub_loads_stop");
    let foil = linear_airfoil(&dir, "flat", TAU, 0.0);
    let tilt = |stop: Option<f64>| {
        let mut flapping = json!({"model": "hinged", "hinge_offset": HINGE, "lock_number": 8.0});
        if let Some(stop) = stop {
            flapping["stop_deg"] = json!(stop);
        }
        let rotor = json!({
            "name": "stopped", "centre": [0.0, 0.0, 0.0],
            "tip_radius": 1.0, "root_radius": HINGE, "thickness": THICKNESS,
            "blades": BLADES, "rpm": 600.0,
            "blade": {"stations": [
                {"r_over_R": HINGE, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"},
                {"r_over_R": 1.0, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"}]},
            "airfoils": {"foil": foil},
            "pitch": {"collective_deg": 6.0, "cyclic_cos_deg": 6.0},
            "flapping": flapping,
            "coupling": {"velocity": "cell"},
            "trim": {"mode": "none", "update_frequency": 1, "tolerance": 1e-13, "max_step_deg": 5.0}
        });
        let mut model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
        let (centres, volumes) = polar_mesh(HINGE, 1.0, RINGS, SECTORS, 1, THICKNESS);
        model.set_cells(&centres, &volumes).unwrap();
        run(&mut model, volumes.len(), 30);
        let s = model.rotor_state(0).unwrap();
        let f = s.flapping;
        let reach = (f.coning.abs() + f.cos.hypot(f.sin)).to_degrees();
        let warnings: Vec<String> = model.warnings().iter().map(|w| w.to_string()).collect();
        (reach, warnings, s.loads)
    };
    let (free, none, _) = tilt(None);
    assert!(none.is_empty(), "{none:?}");
    let stop = 0.6 * free;
    let (held, warnings, loads) = tilt(Some(stop));
    println!("free {free}°, stop {stop}°, held {held}°: {warnings:?}");
    assert!(held < stop + 0.25 * (free - stop), "{held} vs {stop}");
    assert!(held > stop, "the stop is a spring: {held}");
    assert!(
        warnings.len() == 1
            && warnings[0].contains("\"stopped\"")
            && warnings[0].contains("past it"),
        "{warnings:?}"
    );
    assert!([loads.thrust, loads.mx, loads.my, loads.ct]
        .iter()
        .all(|v| v.is_finite()));
}

/// Two blades have no independent multi-blade coordinates: time is refused for their computed
/// flapping, saying why. A root cut-out inside the hinge leaves the span inside it unloaded
/// (it is the hub's) and says so.
#[test]
fn a_two_bladed_rotor_in_time_is_refused_and_a_root_inside_the_hinge_is_the_hubs() {
    let dir = scratch("hub_loads_refused");
    let foil = linear_airfoil(&dir, "flat", TAU, 0.0);
    let rotor = |blades: usize, root: f64| {
        json!({
            "name": "inner", "centre": [0.0, 0.0, 0.0],
            "tip_radius": 1.0, "root_radius": root, "thickness": THICKNESS,
            "blades": blades, "rpm": 600.0,
            "blade": {"stations": [
                {"r_over_R": 0.0, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"},
                {"r_over_R": 1.0, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"}]},
            "airfoils": {"foil": foil},
            "pitch": {"collective_deg": 6.0},
            "coupling": {"velocity": "cell"},
            "flapping": {"model": "hinged", "hinge_offset": HINGE, "lock_number": 8.0}
        })
    };
    let mut model = Model::from_json(&config(vec![rotor(2, HINGE)]), &dir, Some(1)).unwrap();
    let err = model.advance(1e-3).unwrap_err();
    assert_eq!(err.kind(), vbm::ErrorKind::Input);
    assert!(err.to_string().contains("three or more"), "{err}");
    assert_eq!(model.time(), 0.0);
    // A cut-out at 0.01 R inside the hinge at 0.05 R: the loaded span starts at the hinge.
    let mut model = Model::from_json(&config(vec![rotor(4, 0.01)]), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.0, 1.0, RINGS, SECTORS, 1, THICKNESS);
    model.set_cells(&centres, &volumes).unwrap();
    run(&mut model, volumes.len(), 2);
    let inner = model
        .records(0)
        .unwrap()
        .iter()
        .map(|r| r.r)
        .fold(1.0, f64::min);
    assert!(
        inner >= HINGE,
        "a blade element at r = {inner} inside the hinge"
    );
    let warnings = model.warnings();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("\"inner\"") && w.contains("inside the flap hinge")),
        "{warnings:?}"
    );
}
