//! Blade motion (docs/theory/flapping.md): the flap velocity in the velocity triangle, the hinged and gimbal
//! flap equations solved on the frozen flow, pitch–flap coupling, hub loads and trim to zero
//! flapping — against closed forms and an independent quadrature of the same integrals.
//!
//! The rotor is a disk of R = 1 m on a polar mesh (root to tip), an embedded slab one cell
//! thick, so every cell is a blade element of known r, ψ and ΔS; the flow is frozen and uniform
//! (hover or edgewise flight with a uniform inflow), the airfoil is Cl = 2πα, Cd = 0.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use serde_json::{json, Value};
use vbm::Model;

const THICKNESS: f64 = 0.05;
const RINGS: usize = 60;
const SECTORS: usize = 120;
/// Ω [rad/s] of 600 rpm.
const OMEGA: f64 = 20.0 * PI;
const RHO: f64 = 1.225;
const CHORD: f64 = 0.08;

/// A four-bladed, R = 1 m rotor from the root (r = 0) with θ = θ0 + x·θtw, Cl = 2πα, Cd = 0;
/// `extra` is merged in.
fn rotor(dir: &std::path::Path, extra: Value) -> Value {
    let foil = linear_airfoil(dir, "flat", TAU, 0.0);
    let mut r = json!({
        "name": "flap",
        "centre": [0.0, 0.0, 0.0],
        "tip_radius": 1.0, "root_radius": 0.0, "thickness": THICKNESS,
        "blades": 4, "rpm": 600.0,
        "blade": {"stations": [
            {"r_over_R": 0.0, "chord": CHORD, "twist_deg": 0.0, "airfoil": "foil"},
            {"r_over_R": 1.0, "chord": CHORD, "twist_deg": 0.0, "airfoil": "foil"}
        ]},
        "airfoils": {"foil": foil},
        "trim": {"mode": "none", "update_frequency": 1, "relaxation": 1.0,
                 "tolerance": 1e-13, "max_step_deg": 5.0}
    });
    patch(&mut r, extra);
    r
}

/// A model of `rotor` on the polar mesh, with the mesh's cell count.
fn model(dir: &std::path::Path, rotor: Value) -> (Model, usize) {
    let text = config(vec![rotor]);
    let mut model = Model::from_json(&text, dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.0, 1.0, RINGS, SECTORS, 1, THICKNESS);
    model.set_cells(&centres, &volumes).unwrap();
    (model, volumes.len())
}

/// Runs `calls` evaluations at the uniform velocity μΩR x̂ − λΩR ẑ (air along +x', so ψ = 0
/// points downstream and ψ = 90° is the advancing side).
fn run(model: &mut Model, n: usize, mu: f64, lambda: f64, calls: usize) {
    let velocity = uniform([mu * OMEGA, 0.0, -lambda * OMEGA], n);
    let mut source = vec![0.0; 3 * n];
    for _ in 0..calls {
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
}

fn degrees(model: &Model) -> [f64; 3] {
    let f = model.rotor_state(0).unwrap().flapping;
    [f.coning, f.cos, f.sin].map(f64::to_degrees)
}

/// A tip-path plane tilted by β1c with the cyclic θ1s = −β1c that makes it the blade's free
/// response (feathering–flapping equivalence: the same as the shaft tilted by β1c): with the
/// flap velocity the thrust tilts by the whole angle, Fx/T = −β1c. Without the flap velocity
/// (Fluent's VBM) a tilt without cyclic turns only the blade normal: half of it.
#[test]
fn a_prescribed_tilt_with_the_flap_velocity_tilts_the_thrust_by_the_whole_angle() {
    let dir = scratch("blade_motion_tilt");
    let beta = 2.0 * DEG;
    let ratio = |cyclic_sin: f64, velocity: bool| {
        let (mut m, n) = model(
            &dir,
            rotor(
                &dir,
                json!({"pitch": {"collective_deg": 8.0, "cyclic_sin_deg": cyclic_sin},
                       "flapping": {"cos_deg": 2.0, "velocity": velocity}}),
            ),
        );
        run(&mut m, n, 0.0, 0.05, 1);
        let l = m.rotor_state(0).unwrap().loads;
        (l.force[0] / l.thrust, l.h_force, l.thrust)
    };
    let (full, h, thrust) = ratio(-2.0, true);
    let (half, _, _) = ratio(0.0, false);
    // The same rotor unflapped with its shaft tilted by β1c (its normal turned toward −x).
    let (mut tilted, n) = model(
        &dir,
        rotor(
            &dir,
            json!({"pitch_deg": -2.0, "pitch": {"collective_deg": 8.0}}),
        ),
    );
    run(&mut tilted, n, 0.0, 0.05, 1);
    let l = tilted.rotor_state(0).unwrap().loads;
    let shaft = l.force[0] / l.force[2];
    // Against the tilted shaft, what differs is O(β²) = 1.2e-3 (the flapped element's distance
    // from the hinge, r/cos β, against r; sin β against β): measured 2.1e-3, bound 3e-3.
    assert!(
        rel(full, shaft) < 3e-3,
        "Fx/T = {full}, tilted shaft {shaft}"
    );
    // Against −β1c, also what the small angles neglect: U_P² in U² and φ for tan φ, relative
    // (λ/x)² ≈ 0.5 % at 0.75 R: 1 %.
    assert!(rel(full, -beta) < 1e-2, "Fx/T = {full}, −β1c = {}", -beta);
    // Without the flap velocity only the blade normal turns (lift the same all round): β1c/2
    // to O(β²).
    assert!(
        rel(half, -0.5 * beta) < 1e-3,
        "Fx/T = {half} without the flap velocity"
    );
    // H is the in-plane force along −x'.
    assert!(rel(h, -full * thrust) < 1e-12, "H = {h}");
}

/// θ1s = −β1c is the free response of a centrally hinged blade in hover: with the flap velocity
/// the blade sees no 1/rev angle of attack and the hub moment vanishes; without it the cyclic's
/// moment stays as if the blade did not flap.
#[test]
fn the_free_flap_response_to_cyclic_leaves_no_hub_moment() {
    let dir = scratch("blade_motion_free_response");
    let cmx = |flapping: Value| {
        let (mut m, n) = model(
            &dir,
            rotor(
                &dir,
                json!({"pitch": {"collective_deg": 8.0, "cyclic_sin_deg": -2.0}, "flapping": flapping}),
            ),
        );
        run(&mut m, n, 0.0, 0.05, 1);
        m.rotor_state(0).unwrap().loads.cmx
    };
    let rigid = cmx(json!({}));
    let free = cmx(json!({"cos_deg": 2.0}));
    let neglected = cmx(json!({"cos_deg": 2.0, "velocity": false}));
    assert!(
        rigid.abs() > 1e-5,
        "the cyclic alone gives a moment: {rigid}"
    );
    assert!(
        free.abs() < 0.01 * rigid.abs(),
        "CMx {free} vs {rigid} rigid"
    );
    assert!(rel(neglected, rigid) < 0.01, "{neglected} vs {rigid}");
}

/// The flap-moment harmonics of one blade, computed here from the same cells with the full
/// blade-element formulas (an independent implementation of docs/theory/blade-element.md and flapping.md for this rotor).
fn flap_moments(beta: [f64; 3], theta: [f64; 2], mu: f64, lambda: f64) -> [f64; 3] {
    let (centres, volumes) = polar_mesh(0.0, 1.0, RINGS, SECTORS, 1, THICKNESS);
    let u = [mu * OMEGA, 0.0, -lambda * OMEGA];
    let mut m = [0.0; 3];
    for (c, v) in centres.chunks(3).zip(&volumes) {
        let r = c[0].hypot(c[1]);
        let psi = c[1].atan2(c[0]);
        let (s, co) = psi.sin_cos();
        let area = v / THICKNESS;
        let b = beta[0] + beta[1] * co + beta[2] * s;
        let slope = beta[2] * co - beta[1] * s;
        let (u_r, u_psi, u_n) = (u[0] * co + u[1] * s, -u[0] * s + u[1] * co, u[2]);
        let u_nb = b.cos() * u_n - b.sin() * u_r;
        let (ut, up) = (OMEGA * r - u_psi, r * OMEGA * slope - u_nb);
        let phi = up.atan2(ut);
        let alpha = theta[0] + theta[1] * r - phi;
        // The test table: 2πα up to ±20°, then linear to 0 at ±180°.
        let a = (alpha.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        let cl20 = TAU * 20.0 * DEG;
        let cl = if a.abs() <= 20.0 {
            TAU * a * DEG
        } else {
            a.signum() * cl20 * (180.0 - a.abs()) / 160.0
        };
        let dt = 0.5 * RHO * (ut * ut + up * up) * CHORD * cl * phi.cos();
        let moment = r * dt * area / (TAU * r);
        for (k, w) in [1.0, 2.0 * co, 2.0 * s].into_iter().enumerate() {
            m[k] += moment * w;
        }
    }
    m
}

/// The rigid central-hinge balance in the test's own Newton: IβΩ²β0 = M0, M1c = M1s = 0.
fn independent_solution(inertia: f64, theta: [f64; 2], mu: f64, lambda: f64) -> [f64; 3] {
    let residual = |b: [f64; 3]| {
        let m = flap_moments(b, theta, mu, lambda);
        [m[0] - inertia * OMEGA * OMEGA * b[0], m[1], m[2]]
    };
    let mut b = [0.0; 3];
    for _ in 0..20 {
        let r = residual(b);
        let h = 1e-6;
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let (mut up, mut down) = (b, b);
            up[k] += h;
            down[k] -= h;
            let (a, c) = (residual(up), residual(down));
            for i in 0..3 {
                j[(i, k)] = (a[i] - c[i]) / (2.0 * h);
            }
        }
        let step = j.lu().solve(&nalgebra::Vector3::from(r)).unwrap();
        for k in 0..3 {
            b[k] -= step[k];
        }
        if step.norm() < 1e-14 {
            break;
        }
    }
    b.map(f64::to_degrees)
}

/// The closed forms of docs/theory/flapping.md eq. 6 (γ = 8, μ = 0.2, λ = 0.05, θ0 = 12°, θtw = −8°) against the hinged
/// model on the frozen flow, and that solution against an independent quadrature.
#[test]
fn a_central_hinge_flaps_as_the_closed_forms_and_transmits_no_moment() {
    let dir = scratch("blade_motion_closed_form");
    let (gamma, mu, lambda) = (8.0, 0.2, 0.05);
    let (theta0, twist) = (12.0 * DEG, -8.0 * DEG);
    let mut r = rotor(
        &dir,
        json!({"pitch": {"collective_deg": 12.0},
               "flapping": {"model": "hinged", "lock_number": gamma}}),
    );
    r["blade"]["stations"][1]["twist_deg"] = json!(-8.0);
    let (mut m, n) = model(&dir, r);
    run(&mut m, n, mu, lambda, 12);
    let state = m.rotor_state(0).unwrap();
    let got = degrees(&m);
    assert_eq!(state.trim_status, vbm::physics::trim::TrimStatus::Converged);
    // Newton from zero flapping: converged at the fourth update (three steps).
    let history = m.trim_history(0).unwrap();
    let first = history
        .iter()
        .position(|r| r.status == vbm::physics::trim::TrimStatus::Converged);
    assert_eq!(first, Some(3));
    // A central hinge without spring transmits no moment, whatever the flapping.
    assert_eq!((state.loads.cmx, state.loads.cmy), (0.0, 0.0));

    // The same integrals, quadrature and Newton written here: agreement to round-off.
    let inertia = RHO * TAU * CHORD / gamma;
    let own = independent_solution(inertia, [theta0, twist], mu, lambda);
    for k in 0..3 {
        assert!(
            (got[k] - own[k]).abs() < 1e-6,
            "β{k}: {} vs {}",
            got[k],
            own[k]
        );
    }

    // The small-angle closed forms.
    let beta0 = gamma
        * (theta0 * (1.0 + mu * mu) / 8.0 + twist * (1.0 + 5.0 * mu * mu / 6.0) / 10.0
            - lambda / 6.0);
    let beta1c =
        -((8.0 / 3.0) * mu * theta0 + 2.0 * mu * twist - 2.0 * mu * lambda) / (1.0 - mu * mu / 2.0);
    let beta1s = -(4.0 / 3.0) * mu * beta0 / (1.0 + mu * mu / 2.0);
    let closed = [beta0, beta1c, beta1s].map(f64::to_degrees);
    assert!((closed[0] - 2.047).abs() < 5e-4 && (closed[1] + 2.096).abs() < 5e-4);
    assert!((closed[2] + 0.535).abs() < 5e-4, "{closed:?}");
    // What the closed forms neglect: U_P² in U² and φ for tan φ (relative (λ/x)² ≈ 0.4 % at
    // 0.75 R, more inboard where the moment arm is small), the reverse-flow circle (r < μR
    // sin ψ on the retreating side, O(μ⁴)) and sin β for β (β² ≈ 1e-3): a few hundredths of a
    // degree.
    for k in 0..3 {
        assert!(
            (got[k] - closed[k]).abs() < 0.03,
            "β{k}: {} vs closed {}",
            got[k],
            closed[k]
        );
    }
}

/// The 1/rev flap response to a cosine cyclic θ1c in hover lags it by less than 90° with a
/// spring or δ3: the harmonic balance β'' + (γ/8)β' + ν²β = (γ/8)(θ − tan δ3·β) gives
/// K β1c + g β1s = g θ1c and K β1s − g β1c = 0 with g = γ/8, K = ν² − 1 + g tan δ3, so
/// tan(lag) = β1s/β1c = g/K and the amplitude is g θ1c/√(K² + g²).
#[test]
fn the_flap_response_to_cyclic_lags_as_the_spring_and_delta3_say() {
    let dir = scratch("blade_motion_lag");
    let gamma = 8.0;
    let inertia = RHO * TAU * CHORD / gamma;
    let g = gamma / 8.0;
    for (spring_nu2, delta3_deg) in [(0.15, 0.0), (0.0, 30.0), (0.1, -15.0)] {
        let spring = spring_nu2 * inertia * OMEGA * OMEGA;
        let (mut m, n) = model(
            &dir,
            rotor(
                &dir,
                json!({"pitch": {"collective_deg": 6.0, "cyclic_cos_deg": 1.0},
                       "flapping": {"model": "hinged", "lock_number": gamma, "spring": spring,
                                    "delta3_deg": delta3_deg}}),
            ),
        );
        run(&mut m, n, 0.0, 0.02, 12);
        let [_, b1c, b1s] = degrees(&m);
        let k = spring_nu2 + g * (delta3_deg * DEG).tan();
        let lag = b1s.atan2(b1c).to_degrees();
        let expected_lag = g.atan2(k).to_degrees();
        let amplitude = b1c.hypot(b1s);
        let expected_amplitude = g / k.hypot(g);
        // The linear theory takes U ≈ Ωr and φ ≈ 0 in the lift's response to β': the terms it
        // drops are of relative order 2αφ ≈ 0.3 % here (α ≈ 4°, λ = 0.02 ⇒ φ ≈ 1.5° at 0.75 R).
        assert!(
            (lag - expected_lag).abs() < 0.5,
            "ν² − 1 = {spring_nu2}, δ3 = {delta3_deg}°: lag {lag}° vs {expected_lag}°"
        );
        assert!(
            rel(amplitude, expected_amplitude) < 0.01,
            "amplitude {amplitude}° vs {expected_amplitude}° per degree of cyclic"
        );
    }
}

/// A gimbal's hub spring transmits K_g × tilt: with the rotor turning counter-clockwise about
/// +z, a tilt down at ψ = 0 (β1c < 0) is a moment about +y' (My = −K_g β1c) and a tilt up at
/// ψ = 90° (β1s > 0) one about +x' (Mx = K_g β1s). At the flap equilibrium that is also the
/// aerodynamic moment Σ r × F of the applied sources. Two and three blades (teetering and
/// gimballed).
#[test]
fn a_gimbal_spring_transmits_its_stiffness_times_the_tilt() {
    let dir = scratch("blade_motion_gimbal");
    for blades in [2, 3] {
        let hub_spring = 2000.0;
        let (mut m, n) = model(
            &dir,
            rotor(
                &dir,
                json!({"blades": blades, "pitch": {"collective_deg": 8.0},
                       "flapping": {"model": "gimbal", "spring": hub_spring, "precone_deg": 1.5,
                                    "delta3_deg": -15.0}}),
            ),
        );
        run(&mut m, n, 0.2, 0.04, 12);
        let state = m.rotor_state(0).unwrap();
        assert_eq!(state.trim_status, vbm::physics::trim::TrimStatus::Converged);
        let f = state.flapping;
        assert_eq!(f.coning, 1.5 * DEG, "a gimbal's coning is its precone");
        assert!(f.cos < -0.1 * DEG && f.sin.abs() > 0.01 * DEG, "{f:?}");
        let l = state.loads;
        assert!(
            rel(l.my, -hub_spring * f.cos) < 1e-12,
            "My {} vs {}",
            l.my,
            -hub_spring * f.cos
        );
        assert!(
            rel(l.mx, hub_spring * f.sin) < 1e-12,
            "Mx {} vs {}",
            l.mx,
            hub_spring * f.sin
        );
        // The aerodynamic moment about the hub (x', y' = x, y here) at equilibrium: equal up to
        // the flap equation's O(β²) geometry (the moment arm r of a flapped element against
        // r/cos β about the gimbal): 0.5 %.
        let aero = (l.moment[0], l.moment[1]);
        assert!(
            rel(aero.1, l.my) < 5e-3,
            "{blades} blades: My {} vs Σ r×F {}",
            l.my,
            aero.1
        );
        assert!(
            rel(aero.0, l.mx) < 5e-3,
            "{blades} blades: Mx {} vs Σ r×F {}",
            l.mx,
            aero.0
        );
    }
}

/// With a hinge offset and a spring the hub transmits eR·(shear + Sβ Ω² β1) + Kβ β1 per blade
/// 1/rev harmonic; at the flap equilibrium that equals the aerodynamic moment Σ r × F (the
/// blades' 1/rev inertial moments cancel).
#[test]
fn an_offset_hinge_transmits_the_aerodynamic_moment_at_equilibrium() {
    let dir = scratch("blade_motion_offset");
    let (mut m, n) = model(
        &dir,
        rotor(
            &dir,
            json!({"pitch": {"collective_deg": 8.0, "cyclic_sin_deg": -3.0}, "root_radius": 0.05,
                   "flapping": {"model": "hinged", "hinge_offset": 0.05, "spring": 3000.0,
                                "flap_inertia": 0.08, "flap_moment": 0.12, "precone_deg": 2.0}}),
        ),
    );
    run(&mut m, n, 0.2, 0.04, 12);
    let state = m.rotor_state(0).unwrap();
    assert_eq!(state.trim_status, vbm::physics::trim::TrimStatus::Converged);
    let l = state.loads;
    assert!(
        l.cmx.abs() > 1e-5 && l.cmy.abs() > 1e-5,
        "{} {}",
        l.cmx,
        l.cmy
    );
    assert!(
        rel(l.moment[0], l.mx) < 5e-3,
        "Mx {} vs Σ r×F {}",
        l.mx,
        l.moment[0]
    );
    assert!(
        rel(l.moment[1], l.my) < 5e-3,
        "My {} vs Σ r×F {}",
        l.my,
        l.moment[1]
    );
}

/// An articulated rotor in forward flight trimmed to a thrust and zero flapping, as wind
/// tunnels trim: collective and cyclic and the flapping solved together.
#[test]
fn an_articulated_rotor_trims_to_thrust_and_zero_flapping() {
    let dir = scratch("blade_motion_trim");
    let (mut m, n) = model(
        &dir,
        rotor(
            &dir,
            json!({"pitch": {"collective_deg": 6.0}, "root_radius": 0.04,
                   "flapping": {"model": "hinged", "hinge_offset": 0.04, "lock_number": 8.0},
                   "trim": {"mode": "full", "relaxation": 0.9, "tolerance": 1e-10,
                            "target": {"ct": 0.006, "beta_1c_deg": 0.0, "beta_1s_deg": 0.0}}}),
        ),
    );
    run(&mut m, n, 0.2, 0.04, 40);
    let state = m.rotor_state(0).unwrap();
    assert_eq!(state.trim_status, vbm::physics::trim::TrimStatus::Converged);
    assert!(rel(state.loads.ct, 0.006) < 1e-7, "CT {}", state.loads.ct);
    let [_, b1c, b1s] = degrees(&m);
    assert!(
        b1c.abs() < 1e-6 && b1s.abs() < 1e-6,
        "β1c {b1c}°, β1s {b1s}°"
    );
    // Zero flapping in forward flight needs forward cyclic (θ1s < 0) and some lateral.
    assert!(state.pitch.cyclic_sin < -DEG, "{:?}", state.pitch);
    let history = m.trim_history(0).unwrap();
    let first = history
        .iter()
        .position(|r| r.status == vbm::physics::trim::TrimStatus::Converged)
        .unwrap();
    assert!(first <= 15, "converged after {first} updates");
}

/// Bad blade-motion input names the key and says what to give.
#[test]
fn bad_flapping_input_names_the_key() {
    let dir = scratch("blade_motion_errors");
    let problem = |flapping: Value| {
        let r = rotor(&dir, json!({"flapping": flapping}));
        match Model::from_json(&config(vec![r]), &dir, Some(1)) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted {flapping}"),
        }
    };
    let cases = [
        (
            json!({"model": "hinged"}),
            "rotors[0].flapping",
            "needs its inertia",
        ),
        (
            json!({"model": "hinged", "lock_number": 8, "hinge_offset": 0.35}),
            "rotors[0].flapping.hinge_offset",
            "[0, 0.3)",
        ),
        (
            json!({"model": "hinged", "lock_number": 8, "spring": -1}),
            "rotors[0].flapping.spring",
            "≥ 0",
        ),
        (
            json!({"model": "hinged", "lock_number": 8, "delta3_deg": 80}),
            "rotors[0].flapping.delta3_deg",
            "< 75",
        ),
        (
            json!({"model": "gimbal", "hinge_offset": 0.05}),
            "rotors[0].flapping.hinge_offset",
            "must be 0 for a gimbal",
        ),
        (
            json!({"model": "hinged", "flap_inertia": 1.0}),
            "rotors[0].flapping.flap_moment",
            "is required",
        ),
        (
            json!({"spring": 100}),
            "rotors[0].flapping.spring",
            "computed flapping model",
        ),
        (
            json!({"model": "teeter"}),
            "rotors[0].flapping.model",
            "unknown variant",
        ),
    ];
    for (flapping, key, what) in cases {
        let message = problem(flapping.clone());
        assert!(
            message.contains(key) && message.contains(what),
            "{flapping}: {message}"
        );
    }
}

/// The standalone inflow models host computed flapping like any other: an articulated rotor
/// (e = 4 %, γ = 8) at μ = 0.2 on Pitt–Peters and on uniform inflow, trimmed to CT = 0.006 and
/// zero flapping, each trial angle with the inflow re-converged.
#[test]
fn standalone_inflow_models_trim_an_articulated_rotor_to_zero_flapping() {
    use vbm::standalone::{DiskGrid, InflowModel, Standalone};
    let dir = scratch("blade_motion_standalone");
    let r = rotor(
        &dir,
        json!({"pitch": {"collective_deg": 6.0}, "root_radius": 0.04,
               "flapping": {"model": "hinged", "hinge_offset": 0.04, "lock_number": 8.0},
               "trim": {"mode": "full", "tolerance": 1e-9,
                        "target": {"ct": 0.006, "beta_1c_deg": 0.0, "beta_1s_deg": 0.0}}}),
    );
    for inflow in [
        InflowModel::PittPeters,
        InflowModel::Uniform {
            longitudinal: Some(vbm::standalone::Glauert::Coleman),
        },
    ] {
        let model = Model::from_json(&config(vec![r.clone()]), &dir, Some(1)).unwrap();
        let grid = DiskGrid {
            radial: 30,
            azimuthal: 48,
        };
        let mut run = Standalone::new(model, inflow, [0.2 * OMEGA, 0.0, 0.0], grid).unwrap();
        let updates = run.run(30).unwrap();
        let state = run.model().rotor_state(0).unwrap();
        assert_eq!(
            state.trim_status,
            vbm::physics::trim::TrimStatus::Converged,
            "{inflow:?}"
        );
        assert!(updates < 15, "{inflow:?}: {updates} updates");
        assert!(
            rel(state.loads.ct, 0.006) < 1e-6,
            "{inflow:?}: CT {}",
            state.loads.ct
        );
        let f = state.flapping;
        assert!(
            f.cos.abs() < 1e-6 * DEG && f.sin.abs() < 1e-6 * DEG,
            "{inflow:?}: {f:?}"
        );
        assert!(f.coning > 1.0 * DEG, "{inflow:?}: coning {}", f.coning);
    }
}

/// A floating disk on Cartesian boxes flaps as the embedded one: the gimbal's hub moment is
/// K_g × tilt and the controller converges (the disk cells carry their exact areas).
#[test]
fn a_floating_disk_on_boxes_solves_its_flapping_too() {
    let dir = scratch("blade_motion_floating");
    let mut r = rotor(
        &dir,
        json!({"mode": "floating", "pitch": {"collective_deg": 8.0},
               "flapping": {"model": "gimbal", "spring": 2000.0}}),
    );
    r.as_object_mut().unwrap().remove("thickness");
    let mut model = Model::from_json(&config(vec![r]), &dir, Some(1)).unwrap();
    let (n_side, h) = (44, 2.2 / 44.0);
    let (mut centres, mut volumes, mut lo, mut hi) = (vec![], vec![], vec![], vec![]);
    for k in 0..2 {
        for j in 0..n_side {
            for i in 0..n_side {
                let min = [-1.1 + i as f64 * h, -1.1 + j as f64 * h, -h + k as f64 * h];
                let max = [min[0] + h, min[1] + h, min[2] + h];
                centres.extend((0..3).map(|d| 0.5 * (min[d] + max[d])));
                volumes.push(h * h * h);
                lo.extend(min);
                hi.extend(max);
            }
        }
    }
    model.set_cells(&centres, &volumes).unwrap();
    model.set_cell_boxes(&lo, &hi).unwrap();
    run(&mut model, volumes.len(), 0.2, 0.04, 12);
    let state = model.rotor_state(0).unwrap();
    assert_eq!(state.trim_status, vbm::physics::trim::TrimStatus::Converged);
    assert!(
        rel(state.loads.disk_area, PI) < 1e-9,
        "{}",
        state.loads.disk_area
    );
    let (f, l) = (state.flapping, state.loads);
    assert!(f.cos < -0.1 * DEG, "{f:?}");
    assert!(rel(l.my, -2000.0 * f.cos) < 1e-12 && rel(l.mx, 2000.0 * f.sin) < 1e-12);
}

/// A gimbal's tilt answers cyclic as a hinged blade does, with Iβ cancelled: per blade the
/// 1/rev balance is Kβ β1 = A(θ1 − tan δ3 β1 ∓ β1'), A = ρ·2π·c·R⁴Ω²/8, Kβ = 2K_g/N_b, so
/// tan(lag) = A/(Kβ + A tan δ3) and the amplitude is A θ1c/√((Kβ + A tan δ3)² + A²).
#[test]
fn a_gimbal_tilt_lags_cyclic_as_its_spring_and_delta3_say() {
    let dir = scratch("blade_motion_gimbal_lag");
    let aero = RHO * TAU * CHORD * OMEGA * OMEGA / 8.0;
    for (blades, stiffness, delta3_deg) in [(3, 0.2, 20.0), (2, 0.5, -15.0)] {
        let hub_spring = stiffness * aero * blades as f64 / 2.0;
        let (mut m, n) = model(
            &dir,
            rotor(
                &dir,
                json!({"blades": blades,
                       "pitch": {"collective_deg": 6.0, "cyclic_cos_deg": 1.0},
                       "flapping": {"model": "gimbal", "spring": hub_spring,
                                    "delta3_deg": delta3_deg}}),
            ),
        );
        run(&mut m, n, 0.0, 0.02, 12);
        let [_, b1c, b1s] = degrees(&m);
        let k = stiffness + (delta3_deg * DEG).tan();
        let lag = b1s.atan2(b1c).to_degrees();
        let expected = 1f64.atan2(k).to_degrees();
        assert!(
            (lag - expected).abs() < 0.5,
            "{blades} blades: lag {lag}° vs {expected}°"
        );
        let amplitude = b1c.hypot(b1s);
        assert!(
            rel(amplitude, 1.0 / k.hypot(1.0)) < 0.01,
            "amplitude {amplitude}"
        );
        // The hub moment is K_g × tilt, in both directions.
        let l = m.rotor_state(0).unwrap().loads;
        assert!(rel(l.my, -hub_spring * b1c * DEG) < 1e-12);
        assert!(rel(l.mx, hub_spring * b1s * DEG) < 1e-12);
    }
}

// ---- Blade motion in time and body rates (docs/theory/time.md) ----

/// The §14 closed-form rotor (γ = 8, central hinge, θ0 = 12°, θtw = −8°) at `collective_deg`.
fn closed_form_rotor(dir: &std::path::Path, collective_deg: f64) -> (Model, usize) {
    let mut r = rotor(
        dir,
        json!({"pitch": {"collective_deg": collective_deg},
               "flapping": {"model": "hinged", "lock_number": 8.0}}),
    );
    r["blade"]["stations"][1]["twist_deg"] = json!(-8.0);
    model(dir, r)
}

/// Marches `steps` steps of Ω dt = `omega_dt` [rad] at the uniform flow of [`run`].
fn march(model: &mut Model, n: usize, (mu, lambda): (f64, f64), omega_dt: f64, steps: usize) {
    for _ in 0..steps {
        model.advance(omega_dt / OMEGA).unwrap();
        run(model, n, mu, lambda, 1);
    }
}

fn radians(model: &Model) -> [f64; 3] {
    model.rotor_state(0).unwrap().flapping.to_array()
}

/// The flap equations in time settle on the harmonic balance the steady controller solves
/// (their fixed point), from zero flapping and at rest; a step that starts there stays.
#[test]
fn a_long_run_in_time_settles_on_the_steady_flapping() {
    let dir = scratch("blade_motion_time_fixed_point");
    let (mu, lambda) = (0.2, 0.05);
    let (mut steady, n) = closed_form_rotor(&dir, 12.0);
    run(&mut steady, n, mu, lambda, 12);
    let balance = radians(&steady);
    let (mut timed, _) = closed_form_rotor(&dir, 12.0);
    // The flap modes decay at about γΩ/16 = Ω/2: 60 radians of azimuth leave e^-30.
    march(&mut timed, n, (mu, lambda), 0.5, 120);
    let settled = radians(&timed);
    for k in 0..3 {
        assert!(
            (settled[k] - balance[k]).abs() < 1e-8,
            "β{k}: {} in time, {} steady",
            settled[k],
            balance[k]
        );
    }
    let rates = timed.rotor_state(0).unwrap().rates.flap;
    assert!(rates.iter().all(|r| r.abs() < 1e-8 * OMEGA), "{rates:?}");
    assert!((timed.time() - 60.0 / OMEGA).abs() < 1e-12);
    // The steady controller's converged state, stepped once, stays to its tolerance.
    steady.advance(0.5 / OMEGA).unwrap();
    run(&mut steady, n, mu, lambda, 1);
    let kept = radians(&steady);
    for k in 0..3 {
        assert!((kept[k] - balance[k]).abs() < 1e-11, "β{k}: {kept:?}");
    }
}

/// A collective step of 2° from the flapping equilibrium: the coning overshoots, and the
/// time integration converges at second order (Ω dt = 2π/16 and 2π/32 against 2π/256 over one
/// revolution).
#[test]
fn a_collective_step_in_time_converges_at_second_order() {
    let dir = scratch("blade_motion_time_order");
    let (mu, lambda) = (0.2, 0.05);
    let (mut base, n) = closed_form_rotor(&dir, 12.0);
    run(&mut base, n, mu, lambda, 12);
    let start = base.rotor_state(0).unwrap().flapping;
    let after = |steps: usize| {
        let (mut m, _) = closed_form_rotor(&dir, 14.0);
        m.set_rotor_flapping(0, start).unwrap();
        march(&mut m, n, (mu, lambda), TAU / steps as f64, steps);
        radians(&m)
    };
    let reference = after(256);
    let error = |b: [f64; 3]| {
        (0..3)
            .map(|k| (b[k] - reference[k]).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (error(after(16)), error(after(32)));
    let order = (coarse / fine).log2();
    assert!(
        (1.8..2.3).contains(&order),
        "order {order}: errors {coarse:e}, {fine:e}"
    );
    // The new equilibrium coning is (γ/8)·2°·(1 + μ²) = 2.08° higher; the coning mode decays
    // as e^{−Ωt/2}, so one revolution later the rise is within a few per cent of it
    // (measured 2.086°).
    assert!(
        ((reference[0] - start.coning) / DEG - 2.08).abs() < 0.1,
        "β0 {} after, {} before",
        reference[0],
        start.coning
    );
}

/// A steady pitch rate q in hover tilts the tip-path plane of a centrally hinged blade by
/// 16(q/Ω)/γ on-axis (β1c) and q/Ω off-axis (β1s); a roll rate p by −16(p/Ω)/γ in β1s and
/// p/Ω in β1c. Derivation (Lagrange, blade in the turning hub, linear lift): the gyroscopic
/// moment −2IβΩ(ω·r̂) balances the aerodynamic damping −(γ/8)IβΩ(β̇ + ω·ψ̂ terms) of the
/// motion of the element, ω × r r̂ plus the flapping. The steady controller and a run in time
/// give the same tilt.
#[test]
fn a_body_rate_in_hover_tilts_the_tip_path_plane_by_the_gyroscopic_balance() {
    let dir = scratch("blade_motion_body_rates");
    let (gamma, lambda, rate) = (8.0, 0.01, 1e-3 * OMEGA);
    let hover = |rates: [f64; 3], in_time: bool| {
        let r = rotor(
            &dir,
            json!({"pitch": {"collective_deg": 2.0},
                   "flapping": {"model": "hinged", "lock_number": gamma}}),
        );
        let (mut m, n) = model(&dir, r);
        m.set_rotor_rates(0, rates).unwrap();
        if in_time {
            march(&mut m, n, (0.0, lambda), 0.5, 120);
        } else {
            run(&mut m, n, 0.0, lambda, 12);
        }
        radians(&m)
    };
    let on_axis = 16.0 * rate / (gamma * OMEGA);
    let off_axis = rate / OMEGA;
    let level = hover([0.0; 3], false);
    let pitch = hover([0.0, rate, 0.0], false);
    let roll = hover([rate, 0.0, 0.0], false);
    let tilt = |b: [f64; 3]| [b[1] - level[1], b[2] - level[2]];
    let (q, p) = (tilt(pitch), tilt(roll));
    // Linear lift in the small angles: what is neglected is O(λθ, (q/Ω)²); measured
    // 3.6e-4 relative (0.0020007 and 0.0010003 rad), bound 2e-3.
    assert!(rel(q[0], on_axis) < 2e-3, "β1c {} vs {on_axis}", q[0]);
    assert!(rel(q[1], off_axis) < 2e-3, "β1s {} vs {off_axis}", q[1]);
    assert!(rel(p[1], -on_axis) < 2e-3, "β1s {} vs {}", p[1], -on_axis);
    assert!(rel(p[0], off_axis) < 2e-3, "β1c {} vs {off_axis}", p[0]);
    // In time, switched on at rest, the same tilt.
    let timed = hover([0.0, rate, 0.0], true);
    for k in 0..3 {
        assert!(
            (timed[k] - pitch[k]).abs() < 1e-8,
            "β{k}: {timed:?} vs {pitch:?}"
        );
    }
}

/// A hub that starts to pitch at q leaves a free blade in its plane in space: its flapping
/// rate relative to the hub jumps to β̇1c = (1 + eR·Sβ/Iβ) q at once (here e = 0: q).
#[test]
fn a_jump_of_the_hub_rate_jumps_the_flapping_rate() {
    let dir = scratch("blade_motion_rate_jump");
    let (mut m, n) = closed_form_rotor(&dir, 12.0);
    m.advance(1e-3).unwrap();
    run(&mut m, n, 0.2, 0.05, 1);
    let before = m.rotor_state(0).unwrap().rates.flap;
    m.set_rotor_rates(0, [0.0, 0.3, 0.0]).unwrap();
    let after = m.rotor_state(0).unwrap().rates.flap;
    assert!(
        (after[1] - before[1] - 0.3).abs() < 1e-15,
        "{before:?} {after:?}"
    );
    assert_eq!((after[0], after[2]), (before[0], before[2]));
}

/// Bad time input is an error that names the value and changes nothing: a time step that is
/// not a positive number of seconds, rates that are not finite, a gimbal in time without its
/// inertia.
#[test]
fn bad_time_input_is_refused_and_changes_nothing() {
    let dir = scratch("blade_motion_time_bad_input");
    let (mut m, n) = closed_form_rotor(&dir, 12.0);
    run(&mut m, n, 0.2, 0.05, 12);
    let before = m.rotor_state(0).unwrap();
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let e = m.advance(dt).unwrap_err().to_string();
        assert!(e.contains("positive number of seconds"), "{e}");
    }
    for rates in [[f64::NAN, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]] {
        let e = m.set_rotor_rates(0, rates).unwrap_err().to_string();
        assert!(e.contains("must be finite"), "{e}");
    }
    assert_eq!(m.time(), 0.0);
    assert_eq!(m.rotor_state(0).unwrap(), before);
    let gimbal = rotor(
        &dir,
        json!({"pitch": {"collective_deg": 8.0},
               "flapping": {"model": "gimbal", "spring": 100.0}}),
    );
    let (mut g, _) = model(&dir, gimbal);
    let e = g.advance(0.01).unwrap_err().to_string();
    assert!(
        e.contains("flap_inertia") && e.contains("lock_number"),
        "{e}"
    );
    let e = g
        .set_rotor_rates(0, [0.0, 0.1, 0.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("flap_inertia"), "{e}");
}
