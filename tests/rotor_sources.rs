//! The blade-element sources and loads of docs/theory/blade-element.md: conservation, the closed-form
//! blade-element integral, mirror and frame symmetry, cyclic sign and phase, tip loss, layers.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use nalgebra::{Rotation3, Vector3};
use serde_json::json;
use vbm::Model;

fn model(dir: &std::path::Path, rotors: Vec<serde_json::Value>) -> Model {
    Model::from_json(&config(rotors), dir, Some(2)).unwrap_or_else(|e| panic!("{e}"))
}

/// Sources on a polar mesh of `rings × sectors × layers` with velocity `vel(centre)`.
fn run(
    m: &mut Model,
    centres: &[f64],
    volumes: &[f64],
    vel: impl Fn([f64; 3]) -> [f64; 3],
) -> Vec<f64> {
    m.set_cells(centres, volumes).unwrap();
    let velocity: Vec<f64> = centres
        .chunks(3)
        .flat_map(|c| vel([c[0], c[1], c[2]]))
        .collect();
    let mut source = vec![0.0; centres.len()];
    m.compute_sources(&velocity, None, &mut source, None)
        .unwrap();
    source
}

#[test]
fn sources_sum_to_minus_the_rotor_force_and_moment() {
    let dir = scratch("conservation");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut r = rotor_json(&foil, 0.1);
    patch(
        &mut r,
        json!({"centre": [0.3, -0.2, 0.5], "pitch_deg": 12.0, "bank_deg": -7.0,
        "pitch": {"collective_deg": 6.0, "cyclic_cos_deg": 1.5, "cyclic_sin_deg": -2.0},
        "flapping": {"coning_deg": 3.0, "cos_deg": 1.0, "sin_deg": -0.5},
        "tip_loss": {"model": "prandtl", "tuning": 1.2, "root_loss": true}}),
    );
    for velocity_at in ["cell", "plane"] {
        patch(&mut r, json!({"coupling": {"velocity": velocity_at}}));
        let mut m = model(&dir, vec![r.clone()]);
        // A box of cells around the tilted disk.
        let (mut centres, mut volumes) = (Vec::new(), Vec::new());
        let h = 0.05;
        for i in 0..50 {
            for j in 0..50 {
                for k in 0..6 {
                    centres.extend([
                        -1.0 + 0.3 + (i as f64 + 0.5) * h,
                        -1.25 - 0.2 + (j as f64 + 0.5) * h,
                        0.5 - 0.15 + (k as f64 + 0.5) * h,
                    ]);
                    volumes.push(h * h * h);
                }
            }
        }
        let source = run(&mut m, &centres, &volumes, |x| {
            [8.0 + x[1], -1.0 + 0.5 * x[0], -3.0 + x[2]]
        });
        let state = m.rotor_state(0).unwrap();
        assert!(
            state.loads.disk_cells > 500.0,
            "the disk holds {} cells",
            state.loads.disk_cells
        );
        let hub = Vector3::new(0.3, -0.2, 0.5);
        let n = m.disk(0).unwrap().frame().normal;
        let (mut f, mut mom, mut arm_bound) = (Vector3::zeros(), Vector3::zeros(), 0.0);
        for (i, v) in volumes.iter().enumerate() {
            let s = Vector3::new(source[3 * i], source[3 * i + 1], source[3 * i + 2]) * *v;
            let x = Vector3::new(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]);
            f += s;
            // About the blade element: the cell centre projected on the disk plane.
            let arm = x - hub;
            mom += (arm - n * arm.dot(&n)).cross(&s);
            arm_bound += 0.5 * h * s.norm();
        }
        let force = Vector3::from(state.loads.force);
        let moment = Vector3::from(state.loads.moment);
        assert!(
            (f + force).norm() <= 1e-12 * force.norm(),
            "Σ S·V = {f}, rotor force {force}"
        );
        // Read and loaded at its cell, each blade element's force acts at its own arm: exact. At
        // the plane a share goes to the neighbour across it, up to half a cell to the side of the
        // blade element on this tilted disk: within Σ |S V| h/2 (1.52 N m; measured 0.0055 of a
        // 6.1 N m moment).
        let tolerance = if velocity_at == "cell" {
            1e-12 * moment.norm()
        } else {
            arm_bound
        };
        assert!(
            (mom + moment).norm() <= tolerance,
            "{velocity_at}: Σ r × S·V = {mom}, rotor moment {moment}"
        );
        // Thrust and hub moments are the components of those vectors in the disk frame.
        let n = Rotation3::from_axis_angle(&Vector3::y_axis(), 12.0 * DEG)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), -7.0 * DEG)
            * Vector3::z();
        assert!(rel(state.loads.thrust, force.dot(&n)) < 1e-14);
        assert!(state.loads.thrust > 0.0);
    }
}

/// Thrust and torque of the closed-form case: uniform axial inflow v, constant chord c,
/// Cl = 2πα, constant Cd, no tip loss. Per blade and unit span, with U_T = Ωr, U_P = v,
/// φ = atan(v/Ωr), α = θ0 − φ, U² = U_T² + U_P²:
///   T = N_b ∫_root^R ½ρU²c (Cl cos φ − Cd sin φ) dr,  Q = N_b ∫_root^R ½ρU²c (Cl sin φ + Cd cos φ) r dr.
fn closed_form(v: f64) -> (f64, f64) {
    let (rho, c, nb, omega, theta, cd) = (1.225, 0.08, 3.0, 600.0 * TAU / 60.0, 8.0 * DEG, 0.01);
    let element = |r: f64| {
        let (ut, up) = (omega * r, v);
        let phi = up.atan2(ut);
        let cl = 2.0 * PI * (theta - phi);
        let q = 0.5 * rho * (ut * ut + up * up) * c;
        (
            q * (cl * phi.cos() - cd * phi.sin()),
            q * (cl * phi.sin() + cd * phi.cos()),
        )
    };
    let t = nb * integrate(|r| element(r).0, 0.2, 1.0, 400);
    let q = nb * integrate(|r| element(r).1 * r, 0.2, 1.0, 400);
    (t, q)
}

#[test]
fn uniform_axial_inflow_matches_the_blade_element_integral_and_converges() {
    let dir = scratch("closed_form");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let v = 4.0;
    let (t_exact, q_exact) = closed_form(v);
    let mut errors = Vec::new();
    let mut values = Vec::new();
    for rings in [10, 20, 40] {
        let mut m = model(&dir, vec![rotor_json(&foil, 0.1)]);
        let (centres, volumes) = polar_mesh(0.2, 1.0, rings, 24, 1, 0.1);
        run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -v]);
        let loads = m.rotor_state(0).unwrap().loads;
        errors.push((rel(loads.thrust, t_exact), rel(loads.torque, q_exact)));
        values.push((loads.thrust, loads.torque));
        assert!(rel(loads.power, loads.torque * 600.0 * TAU / 60.0) < 1e-14);
    }
    // Midpoint rule in r: the error falls by ~4 per halving of the ring width...
    for w in errors.windows(2) {
        assert!(
            w[1].0 < w[0].0 / 3.5 && w[1].1 < w[0].1 / 3.5,
            "errors {errors:?}"
        );
    }
    assert!(
        errors[2].0 < 3e-4 && errors[2].1 < 3e-4,
        "errors {errors:?}"
    );
    // ...and the limit is the integral: Richardson extrapolation of the two finest meshes.
    let thrust = (4.0 * values[2].0 - values[1].0) / 3.0;
    let torque = (4.0 * values[2].1 - values[1].1) / 3.0;
    assert!(
        rel(thrust, t_exact) < 1e-6 && rel(torque, q_exact) < 1e-6,
        "{thrust} vs {t_exact}, {torque} vs {q_exact}"
    );
    assert!(t_exact > 0.0 && q_exact > 0.0);
}

#[test]
fn coefficients_follow_the_spec_definitions() {
    let dir = scratch("coefficients");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut r = rotor_json(&foil, 0.1);
    patch(&mut r, json!({"propeller": true, "advance_speed": 4.0}));
    let mut m = model(&dir, vec![r]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 24, 1, 0.1);
    run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -4.0]);
    let l = m.rotor_state(0).unwrap().loads;
    let (rho, radius, omega) = (1.225, 1.0, 600.0 * TAU / 60.0);
    let (area, vtip) = (PI * radius * radius, omega * radius);
    assert!(rel(l.ct, l.thrust / (rho * area * vtip * vtip)) < 1e-14);
    assert!(rel(l.cq, l.torque / (rho * area * vtip * vtip * radius)) < 1e-14);
    assert!(rel(l.cp, l.power / (rho * area * vtip.powi(3))) < 1e-14);
    assert!(rel(l.cq, l.cp) < 1e-14, "CQ = CP with these definitions");
    let p = l.propeller.unwrap();
    let (n, d): (f64, f64) = (10.0, 2.0);
    assert!(rel(p.ct, l.thrust / (rho * n * n * d.powi(4))) < 1e-14);
    assert!(rel(p.cp, l.power / (rho * n.powi(3) * d.powi(5))) < 1e-14);
    assert!(rel(p.advance_ratio.unwrap(), 4.0 / (n * d)) < 1e-15);
    assert!(rel(p.efficiency.unwrap(), l.thrust * 4.0 / l.power) < 1e-14);
    assert_eq!(l.density, 1.225);
    // ΔS = V/t sums to the annulus area on this mesh.
    assert!(rel(l.disk_area, PI * (1.0 - 0.04)) < 1e-12);
}

#[test]
fn mirrored_rotor_gives_the_same_thrust_and_the_opposite_torque_vector() {
    let dir = scratch("mirror");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.012);
    let mut ccw = rotor_json(&foil, 0.1);
    patch(
        &mut ccw,
        json!({"pitch": {"collective_deg": 7.0, "cyclic_cos_deg": 1.0, "cyclic_sin_deg": 2.0}, "tip_loss": {"model": "prandtl"}}),
    );
    let mut cw = ccw.clone();
    patch(&mut cw, json!({"rotation": "cw"}));
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 36, 1, 0.1);
    let mirrored: Vec<f64> = centres
        .chunks(3)
        .flat_map(|c| [c[0], -c[1], c[2]])
        .collect();
    // Forward-flight-like inflow, and its mirror image (y → −y).
    let flow = |x: [f64; 3]| [10.0 + 2.0 * x[1], 1.5 + x[0], -3.0 - 0.5 * x[0]];
    let mut a = model(&dir, vec![ccw]);
    let mut b = model(&dir, vec![cw]);
    let sa = run(&mut a, &centres, &volumes, flow);
    let sb = run(&mut b, &mirrored, &volumes, |x| {
        let u = flow([x[0], -x[1], x[2]]);
        [u[0], -u[1], u[2]]
    });
    let (la, lb) = (
        a.rotor_state(0).unwrap().loads,
        b.rotor_state(0).unwrap().loads,
    );
    assert!(
        rel(lb.thrust, la.thrust) < 1e-12,
        "{} vs {}",
        lb.thrust,
        la.thrust
    );
    assert!(
        rel(lb.torque, la.torque) < 1e-12,
        "shaft torque (positive for both senses)"
    );
    // The aerodynamic moment about the axis is opposite; the roll moment flips, pitch stays.
    assert!(rel(lb.moment[2], -la.moment[2]) < 1e-12);
    assert!(
        rel(lb.mx, -la.mx) < 1e-12 && rel(lb.my, la.my) < 1e-12,
        "Mx {} {}, My {} {}",
        la.mx,
        lb.mx,
        la.my,
        lb.my
    );
    // Sources are mirror images cell by cell.
    for i in 0..volumes.len() {
        let (x, y, z) = (sa[3 * i], sa[3 * i + 1], sa[3 * i + 2]);
        let scale = x.abs() + y.abs() + z.abs() + 1e-9;
        assert!(
            (sb[3 * i] - x).abs() < 1e-12 * scale
                && (sb[3 * i + 1] + y).abs() < 1e-12 * scale
                && (sb[3 * i + 2] - z).abs() < 1e-12 * scale
        );
    }
}

#[test]
fn rotating_the_whole_setup_rotates_the_sources_and_keeps_the_loads() {
    let dir = scratch("frame");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let rot = Rotation3::from_euler_angles(0.4, -1.1, 2.3);
    let centre = Vector3::new(0.7, -0.3, 1.2);
    let mut base = rotor_json(&foil, 0.1);
    patch(
        &mut base,
        json!({"centre": [0.7, -0.3, 1.2], "normal": [0.0, 0.0, 1.0], "tip_loss": {"model": "prandtl"}}),
    );
    let mut turned = base.clone();
    let n = rot * Vector3::z();
    let c2 = rot * centre;
    patch(
        &mut turned,
        json!({"centre": [c2.x, c2.y, c2.z], "normal": [n.x, n.y, n.z]}),
    );
    let (local, volumes) = polar_mesh(0.2, 1.0, 12, 30, 2, 0.1);
    let centres: Vec<f64> = local
        .chunks(3)
        .flat_map(|c| [c[0] + centre.x, c[1] + centre.y, c[2] + centre.z])
        .collect();
    let rotated: Vec<f64> = centres
        .chunks(3)
        .flat_map(|c| {
            let p = rot * Vector3::new(c[0], c[1], c[2]);
            [p.x, p.y, p.z]
        })
        .collect();
    let flow = |x: Vector3<f64>| Vector3::new(3.0 + x.y, -2.0 + 0.3 * x.z, -4.0 + x.x);
    let mut a = model(&dir, vec![base]);
    let mut b = model(&dir, vec![turned]);
    let sa = run(&mut a, &centres, &volumes, |x| {
        flow(Vector3::from(x)).into()
    });
    let sb = run(&mut b, &rotated, &volumes, |x| {
        let back = rot.inverse() * Vector3::from(x);
        (rot * flow(back)).into()
    });
    let (la, lb) = (
        a.rotor_state(0).unwrap().loads,
        b.rotor_state(0).unwrap().loads,
    );
    for (x, y) in [
        (la.thrust, lb.thrust),
        (la.torque, lb.torque),
        (la.power, lb.power),
        (la.ct, lb.ct),
    ] {
        assert!(rel(y, x) < 1e-12, "{x} vs {y}");
    }
    let (fa, fb) = (Vector3::from(la.force), Vector3::from(lb.force));
    let (ma, mb) = (Vector3::from(la.moment), Vector3::from(lb.moment));
    assert!((rot * fa - fb).norm() < 1e-12 * fa.norm());
    assert!((rot * ma - mb).norm() < 1e-12 * ma.norm());
    for i in 0..volumes.len() {
        let s = Vector3::new(sa[3 * i], sa[3 * i + 1], sa[3 * i + 2]);
        let t = Vector3::new(sb[3 * i], sb[3 * i + 1], sb[3 * i + 2]);
        assert!(
            (rot * s - t).norm() <= 1e-11 * (s.norm() + 1e-9),
            "cell {i}: {s} vs {t}"
        );
    }
}

#[test]
fn cyclic_pitch_in_axial_flow_gives_hub_moments_of_the_expected_sign_and_phase() {
    // ψ is measured from x' in the sense of rotation. For a ccw rotor ψ = 90° lies on +y':
    // θ1s > 0 raises the pitch there, the extra thrust (along n) at +y' gives a moment
    // y' × n = +x', so Mx > 0 and My ≈ 0. θ1c > 0 raises the pitch at ψ = 0 (+x'): the moment
    // x' × n = −y', so My < 0 and Mx ≈ 0. For a cw rotor ψ = 90° lies on −y': θ1s > 0 gives
    // Mx < 0; θ1c > 0 still gives My < 0.
    let dir = scratch("cyclic");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 72, 1, 0.1);
    let moments = |rotation: &str, cos_deg: f64, sin_deg: f64| {
        let mut r = rotor_json(&foil, 0.1);
        patch(
            &mut r,
            json!({"rotation": rotation, "pitch": {"collective_deg": 6.0, "cyclic_cos_deg": cos_deg, "cyclic_sin_deg": sin_deg}}),
        );
        let mut m = model(&dir, vec![r]);
        run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -3.0]);
        let l = m.rotor_state(0).unwrap().loads;
        (l.mx, l.my, l.thrust)
    };
    let (mx0, my0, _) = moments("ccw", 0.0, 0.0);
    assert!(
        mx0.abs() < 1e-9 && my0.abs() < 1e-9,
        "no cyclic, no hub moment: {mx0} {my0}"
    );
    let (mx, my, t) = moments("ccw", 0.0, 2.0);
    assert!(
        mx > 0.0 && my.abs() < 1e-9 * mx,
        "ccw θ1s: Mx {mx}, My {my}"
    );
    // Size: the first harmonic of thrust per area, ∫ r·dT/dθ·θ1s·sin²ψ ... is of order T·R·θ1s/θ0.
    assert!(
        mx > 0.01 * t * 1.0 * (2.0 / 6.0),
        "Mx {mx} too small for T = {t}"
    );
    let (mx, my, _) = moments("ccw", 2.0, 0.0);
    assert!(
        my < 0.0 && mx.abs() < 1e-9 * my.abs(),
        "ccw θ1c: Mx {mx}, My {my}"
    );
    let (mx, my, _) = moments("cw", 0.0, 2.0);
    assert!(
        mx < 0.0 && my.abs() < 1e-9 * mx.abs(),
        "cw θ1s: Mx {mx}, My {my}"
    );
    let (mx, my, _) = moments("cw", 2.0, 0.0);
    assert!(
        my < 0.0 && mx.abs() < 1e-9 * my.abs(),
        "cw θ1c: Mx {mx}, My {my}"
    );
}

#[test]
fn tip_loss_factors_match_hand_computed_values() {
    use vbm::rotor::tip_loss::{root_loss_factor, TipLoss};
    assert_eq!(TipLoss::None.factor(0.99, 1.0, 4, 0.1), 1.0);
    let q = TipLoss::Quadratic { limit: 0.9 };
    assert_eq!(q.factor(0.85, 1.0, 4, 0.1), 1.0);
    // r/R = 0.95: 1 − (0.05/0.1)² = 0.75.
    assert!((q.factor(0.95, 1.0, 4, 0.1) - 0.75).abs() < 1e-12);
    assert_eq!(q.factor(1.0, 1.0, 4, 0.1), 0.0);
    // Prandtl, N_b = 4, R = 1, r = 0.9, φ = 0.1 rad, C = 1:
    // f = 4·0.1/(2·0.9·sin 0.1) = 2.2259302514743940, F = (2/π) acos(e^−f) = 0.93113187184657.
    let p = TipLoss::Prandtl { tuning: 1.0 };
    assert!((p.factor(0.9, 1.0, 4, 0.1f64.sin()) - 0.931_131_871_846_574_8).abs() < 1e-14);
    // C = 1.5, N_b = 3, R = 2, r = 1.8, φ = −0.2 rad (|sin φ|): f = 1.2583723869180858,
    // F = 0.8165997802808319.
    let p = TipLoss::Prandtl { tuning: 1.5 };
    assert!((p.factor(1.8, 2.0, 3, (-0.2f64).sin()) - 0.816_599_780_280_831_9).abs() < 1e-14);
    // φ → 0: F → 1, without NaN; at the tip F = 0.
    assert_eq!(p.factor(1.8, 2.0, 3, 0.0), 1.0);
    assert_eq!(p.factor(2.0, 2.0, 3, 0.2f64.sin()), 0.0);
    // Root loss: r = 0.25, r₀ = 0.2, N_b = 2, C = 1, φ = 0.3: f = 0.8459658404560305,
    // F = 0.7176315064465777.
    assert!(
        (root_loss_factor(0.25, 0.2, 2, 1.0, 0.3f64.sin()) - 0.717_631_506_446_577_7).abs() < 1e-14
    );
    assert_eq!(root_loss_factor(0.5, 0.0, 2, 1.0, 0.3), 1.0);
}

#[test]
fn quadratic_tip_loss_scales_the_lift_of_the_outer_cells() {
    let dir = scratch("tip_loss_rotor");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.0);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 8, 1, 0.1);
    let cl_at = |tip: serde_json::Value| {
        let mut r = rotor_json(&foil, 0.1);
        patch(&mut r, json!({"tip_loss": tip}));
        let mut m = model(&dir, vec![r]);
        run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -2.0]);
        m.records(0)
            .unwrap()
            .iter()
            .map(|rec| (rec.r, rec.cl, rec.loss_factor))
            .collect::<Vec<_>>()
    };
    let plain = cl_at(json!({"model": "none"}));
    let lossy = cl_at(json!({"model": "quadratic", "limit": 0.9}));
    for ((r, cl, _), (_, cl_loss, f)) in plain.iter().zip(&lossy) {
        let expected = if *r <= 0.9 {
            1.0
        } else {
            1.0 - ((r - 0.9) / 0.1).powi(2)
        };
        assert!(
            (f - expected).abs() < 1e-12 && (cl_loss - cl * expected).abs() < 1e-12,
            "r = {r}"
        );
    }
}

/// The loss factor multiplies Cl only by default (it stands for the tip's loss of circulation;
/// the profile drag stays); `apply_to_drag` multiplies Cd too, down to the table's minimum.
#[test]
fn tip_loss_acts_on_the_lift_and_on_the_drag_only_when_asked() {
    let dir = scratch("tip_loss_drag");
    // A drag that grows with α (the minimum 0.01 at α = 0), so that F·Cd can be above it.
    let text = json!({"format": "vbm-airfoil", "version": 1, "name": "drag",
        "tables": [{"cl": [[-180.0, 0.0], [-10.0, -1.0], [10.0, 1.0], [180.0, 0.0]],
                    "cd": [[-180.0, 0.05], [0.0, 0.01], [180.0, 0.05]]}]});
    let foil = dir.join("drag.json");
    std::fs::write(&foil, text.to_string()).unwrap();
    let foil = foil.display().to_string();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 8, 1, 0.1);
    let cd_at = |on_drag: bool| {
        let mut r = rotor_json(&foil, 0.1);
        patch(
            &mut r,
            json!({"pitch": {"collective_deg": 12.0},
                   "tip_loss": {"model": "quadratic", "limit": 0.8, "apply_to_drag": on_drag}}),
        );
        let mut m = model(&dir, vec![r]);
        run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -2.0]);
        m.records(0).unwrap().to_vec()
    };
    let (lift_only, both) = (cd_at(false), cd_at(true));
    let tip = lift_only.iter().zip(&both).filter(|(a, _)| a.r > 0.85);
    let mut checked = 0;
    for (a, b) in tip {
        // The same angle of attack (a disk model's inflow is the host's); the table's Cd.
        assert!((a.alpha - b.alpha).abs() < 1e-15);
        let table = 0.01 + 0.04 * a.alpha.to_degrees().abs() / 180.0;
        assert!(
            (a.cd - table).abs() < 1e-12,
            "r = {}: {} vs {table}",
            a.r,
            a.cd
        );
        assert!(
            (b.cd - (b.loss_factor * table).max(0.01)).abs() < 1e-12,
            "r = {}",
            b.r
        );
        checked += usize::from(b.cd < a.cd);
    }
    assert!(checked > 0);
}

#[test]
fn one_and_four_layers_give_the_same_loads() {
    let dir = scratch("layers");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let loads = |layers: usize, vary: f64, velocity: &str| {
        let mut r = rotor_json(&foil, 0.2);
        patch(&mut r, json!({"coupling": {"velocity": velocity}}));
        let mut m = model(&dir, vec![r]);
        let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 24, layers, 0.2);
        run(&mut m, &centres, &volumes, |x| {
            [0.0, 0.0, -3.0 * (1.0 + vary * x[2] / 0.2)]
        });
        m.rotor_state(0).unwrap().loads
    };
    // Uniform inflow: the same to round-off (each layer holds a quarter of the area).
    let (one, four) = (loads(1, 0.0, "plane"), loads(4, 0.0, "plane"));
    assert!(rel(four.thrust, one.thrust) < 1e-12 && rel(four.torque, one.torque) < 1e-12);
    assert!(rel(four.disk_area, one.disk_area) < 1e-12);
    // Inflow varying linearly through the slab. Read at the plane (the default), every layer
    // sees the middle value (a one-layer slab reads its centre, which is on the plane).
    let (one, four) = (loads(1, 0.3, "plane"), loads(4, 0.3, "plane"));
    assert!(rel(four.thrust, one.thrust) < 1e-12 && rel(four.torque, one.torque) < 1e-12);
    // Read at the cells, 4 layers average it: linear variation averages to the middle value
    // up to the nonlinearity of the loads.
    let (one, four) = (loads(1, 0.3, "cell"), loads(4, 0.3, "cell"));
    assert!(
        rel(four.thrust, one.thrust) < 2e-3,
        "{} vs {}",
        four.thrust,
        one.thrust
    );
    assert!(
        rel(four.thrust, one.thrust) > 1e-9,
        "the layers did see different inflow"
    );
}

#[test]
fn implicit_coefficient_matches_a_finite_difference_of_the_normal_source() {
    let dir = scratch("implicit");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = model(&dir, vec![rotor_json(&foil, 0.1)]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 6, 6, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    let n = volumes.len();
    let base = uniform([1.0, 0.5, -3.0], n);
    let mut s0 = vec![0.0; 3 * n];
    let mut imp = vec![0.0; n];
    m.compute_sources(&base, None, &mut s0, Some(&mut imp))
        .unwrap();
    let du = 1e-5;
    let mut bumped = base.clone();
    for i in 0..n {
        bumped[3 * i + 2] += du;
    }
    let mut s1 = vec![0.0; 3 * n];
    m.compute_sources(&bumped, None, &mut s1, None).unwrap();
    for i in 0..n {
        let fd = (s1[3 * i + 2] - s0[3 * i + 2]) / du;
        assert!(imp[i] < 0.0, "cell {i}: {}", imp[i]);
        // The linearisation neglects ∂Cd/∂α (Cd is constant here) — it should match closely.
        assert!(
            (imp[i] - fd).abs() < 1e-3 * fd.abs(),
            "cell {i}: implicit {} vs finite difference {fd}",
            imp[i]
        );
    }
}

#[test]
fn a_cell_in_two_disks_gets_both_sources() {
    let dir = scratch("two_rotors");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut second = rotor_json(&foil, 0.1);
    patch(
        &mut second,
        json!({"name": "second", "rotation": "cw", "pitch": {"collective_deg": 4.0}}),
    );
    let (centres, volumes) = polar_mesh(0.2, 1.0, 8, 12, 1, 0.1);
    let single = |r: serde_json::Value| {
        let mut m = model(&dir, vec![r]);
        run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -2.0])
    };
    let a = single(rotor_json(&foil, 0.1));
    let b = single(second.clone());
    let mut both = model(&dir, vec![rotor_json(&foil, 0.1), second]);
    let s = run(&mut both, &centres, &volumes, |_| [0.0, 0.0, -2.0]);
    for k in 0..s.len() {
        assert!((s[k] - (a[k] + b[k])).abs() <= 1e-12 * (a[k].abs() + b[k].abs() + 1e-9));
    }
    assert_eq!(both.rotor_count(), 2);
}

#[test]
fn results_are_bitwise_identical_for_one_two_and_four_threads_and_run_to_run() {
    let dir = scratch("threads");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut r = rotor_json(&foil, 0.1);
    patch(
        &mut r,
        json!({"tip_loss": {"model": "prandtl"}, "pitch": {"cyclic_sin_deg": 1.0}}),
    );
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 90, 2, 0.1);
    let mut out = Vec::new();
    for threads in [1, 2, 4, 1, 4] {
        let mut m = Model::from_json(&config(vec![r.clone()]), &dir, Some(threads)).unwrap();
        let s = run(&mut m, &centres, &volumes, |x| [5.0 + x[0], x[1], -2.0]);
        out.push((s, m.rotor_state(0).unwrap().loads));
    }
    for other in &out[1..] {
        assert_eq!(out[0].0, other.0);
        assert_eq!(out[0].1, other.1);
    }
}

/// A prescribed-loading rotor (an actuator disk) of radius 1, root 0.2: no blade, no airfoils.
fn actuator(prescribed: serde_json::Value) -> serde_json::Value {
    json!({"name": "disk", "centre": [0.0, 0.0, 0.0], "tip_radius": 1.0, "root_radius": 0.2,
           "thickness": 0.1, "blades": 3, "rpm": 600.0, "loading": "prescribed", "prescribed": prescribed})
}

#[test]
fn prescribed_uniform_ct_spreads_the_thrust_evenly_over_the_annulus() {
    let dir = scratch("prescribed_uniform");
    let mut m = model(&dir, vec![actuator(json!({"uniform_ct": 0.005}))]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 12, 24, 1, 0.1);
    let s = run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -2.0]);
    let l = m.rotor_state(0).unwrap().loads;
    assert!(rel(l.ct, 0.005) < 1e-12 && l.torque == 0.0, "CT {}", l.ct);
    // Δp = CT ρπR²(ΩR)² / (π(R² − r₀²)) on every cell: S_z V / ΔS = −Δp (ΔS = V/t).
    let omega_r = 600.0 * TAU / 60.0;
    let dp = 0.005 * 1.225 * PI * omega_r * omega_r / (PI * (1.0 - 0.04));
    for (i, v) in volumes.iter().enumerate() {
        let per_area = s[3 * i + 2] * v / (v / 0.1);
        assert!(
            rel(per_area, -dp) < 1e-12,
            "cell {i}: {per_area} vs {}",
            -dp
        );
    }
}

#[test]
fn prescribed_radial_table_integrates_to_its_coefficients() {
    // dCT/dx = 0.01 x and dCQ/dx = 0.001 over x = r/R in [0, 1], the disk from x = 0.2:
    // CT = 0.01 (1 − 0.2²)/2 = 0.0048, CQ = 0.001·0.8 = 0.0008 (the ring midpoint rule is exact
    // for these linear integrands).
    let dir = scratch("prescribed_radial");
    let table = json!({"r_over_R": [0.0, 1.0], "dct_dr": [0.0, 0.01], "dcq_dr": [0.001, 0.001]});
    let mut m = model(&dir, vec![actuator(table)]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 24, 1, 0.1);
    run(&mut m, &centres, &volumes, |_| [0.0, 0.0, -2.0]);
    let l = m.rotor_state(0).unwrap().loads;
    assert!(rel(l.ct, 0.0048) < 1e-12, "CT {}", l.ct);
    assert!(rel(l.cq, 0.0008) < 1e-12, "CQ {}", l.cq);
    assert!(l.thrust > 0.0 && l.torque > 0.0);
}

/// The sum of the sources times the volumes, per component (−the force on the blades).
fn source_sum(source: &[f64], volumes: &[f64]) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for (c, v) in volumes.iter().enumerate() {
        for k in 0..3 {
            sum[k] += source[3 * c + k] * v;
        }
    }
    sum
}

#[test]
fn a_propeller_curve_disk_gives_its_curve_exactly_on_any_mesh_in_goldsteins_shape() {
    // 600 rpm (n = 10/s), D = 2 m, V = 10 m/s: J = 0.5, K_T = 0.3, K_Q = 0.045 from the table:
    // T = ρn²D⁴K_T = 588 N, Q = ρn²D⁵K_Q = 176.4 N·m, on a coarse and a fine polar mesh.
    let dir = scratch("propeller_curve");
    let curve = json!({"propeller_curve": {"advance_ratio": [0.0, 0.5, 1.0],
        "kt": [0.5, 0.3, 0.05], "kq": [0.06, 0.045, 0.015]}});
    let mut rotor = actuator(curve);
    patch(&mut rotor, json!({"advance_speed": 10.0}));
    for (rings, sectors) in [(5, 7), (23, 60)] {
        let mut m = model(&dir, vec![rotor.clone()]);
        let (centres, volumes) = polar_mesh(0.2, 1.0, rings, sectors, 1, 0.1);
        let s = run(&mut m, &centres, &volumes, |x| {
            [0.0, 3.0 * x[0], -12.0 - x[1]]
        });
        let l = m.rotor_state(0).unwrap().loads;
        let (t, q) = (1.225 * 100.0 * 16.0 * 0.3, 1.225 * 100.0 * 32.0 * 0.045);
        assert!(
            rel(l.thrust, t) < 1e-12 && rel(l.torque, q) < 1e-12,
            "{rings} rings: {} N, {} N·m",
            l.thrust,
            l.torque
        );
        assert!(rel(-source_sum(&s, &volumes)[2], l.force[2]) < 1e-12);
        // Goldstein's shape: thrust per area ∝ r*√(1 − r*), r* = (r − 0.2)/0.8.
        let per_area = |c: usize| -s[3 * c + 2] * volumes[c] / (volumes[c] / 0.1);
        let shape = |c: usize| {
            let r = centres[3 * c].hypot(centres[3 * c + 1]);
            let x = (r - 0.2) / 0.8;
            x * (1.0 - x).sqrt()
        };
        let (inner, outer) = (0, (rings - 1) * sectors);
        assert!(
            rel(
                per_area(inner) / per_area(outer),
                shape(inner) / shape(outer)
            ) < 1e-12
        );
    }
}

#[test]
fn a_ct_curve_disk_takes_its_velocity_averaged_over_the_disk() {
    // The air through the disk at 5 + x m/s: U = Σ ΔS (5 + x)/Σ ΔS; C_T 0.8 and C_P from 0.4
    // at 0 to 0.5 at 10 m/s. The thrust ½ρAU²C_T points along the flow (−n), the power
    // ½ρAU³C_P is taken out (negative shaft power).
    let dir = scratch("ct_curve");
    let curve = json!({"ct_curve": {"speed": [0.0, 10.0], "ct": [0.8, 0.8], "cp": [0.4, 0.5]}});
    let mut m = model(&dir, vec![actuator(curve)]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 9, 31, 1, 0.1);
    let s = run(&mut m, &centres, &volumes, |x| [0.0, 0.0, -5.0 - x[0]]);
    let l = m.rotor_state(0).unwrap().loads;
    let area: f64 = volumes.iter().map(|v| v / 0.1).sum();
    let flux: f64 = volumes
        .iter()
        .zip(centres.chunks(3))
        .map(|(v, c)| v / 0.1 * (5.0 + c[0]))
        .sum();
    let u = flux / area;
    let q = 0.5 * 1.225 * PI * u * u;
    let cp = 0.4 + 0.1 * u / 10.0;
    assert!(
        rel(l.thrust, -q * 0.8) < 1e-12,
        "{} vs {}",
        l.thrust,
        -q * 0.8
    );
    assert!(
        rel(l.power, -q * u * cp) < 1e-12,
        "{} vs {}",
        l.power,
        -q * u * cp
    );
    assert!(rel(-source_sum(&s, &volumes)[2], l.force[2]) < 1e-12);
    // Spread evenly: the same thrust per area on every cell.
    let per_area: Vec<f64> = (0..volumes.len()).map(|c| s[3 * c + 2] * 0.1).collect();
    assert!(per_area.iter().all(|p| rel(*p, per_area[0]) < 1e-12));
}

#[test]
fn prescribed_and_bet_loading_need_their_own_keys() {
    let err =
        vbm::config::Config::parse(&config(vec![actuator(serde_json::Value::Null)]), "c.json")
            .unwrap_err()
            .to_string();
    assert!(
        err.contains("rotors[0].prescribed")
            && err.contains("is required for \"prescribed\" loading"),
        "{err}"
    );
    let mut r = actuator(json!({"r_over_R": [0.0, 1.0], "dct_dr": [0.0]}));
    r.as_object_mut().unwrap().remove("loading");
    let err = vbm::config::Config::parse(&config(vec![r]), "c.json")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rotors[0].blade") && err.contains("is required for \"bet\" loading"),
        "{err}"
    );
    let err = vbm::config::Config::parse(
        &config(vec![actuator(
            json!({"r_over_R": [0.0, 1.0], "dct_dr": [0.0]}),
        )]),
        "c.json",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("rotors[0].prescribed.dct_dr") && err.contains("has 1 values for 2 stations"),
        "{err}"
    );
}

/// Two rotors sharing cells, on a mesh of several write blocks (40 000 cells): the sources and
/// implicit coefficients written for both are those of each rotor alone, added in rotor order
/// (bitwise when each reads and loads its cells); a cell list given unsorted and with repeats selects each cell once, in order.
#[test]
fn overlapping_rotors_add_their_sources_cell_by_cell() {
    let dir = scratch("overlap");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let (centres, volumes) = polar_mesh(0.1, 1.2, 50, 200, 4, 0.1);
    let n = volumes.len();
    for velocity_at in ["cell", "plane"] {
        let mut whole = rotor_json(&foil, 0.1);
        patch(&mut whole, json!({"coupling": {"velocity": velocity_at}}));
        let mut listed = rotor_json(&foil, 0.1);
        // Ring 20 (r = 0.55 m) starts at cell 16 000: repeats there, and cells outside the blade.
        let list: Vec<usize> = (0..n)
            .rev()
            .step_by(7)
            .chain([16_005, 16_005, 16_003, 5, n - 1])
            .collect();
        patch(
            &mut listed,
            json!({"name": "listed", "cells": list, "rpm": 450.0, "rotation": "cw",
               "pitch": {"collective_deg": 5.0}, "coupling": {"velocity": velocity_at}}),
        );
        let velocity: Vec<f64> = centres
            .chunks(3)
            .flat_map(|c| [1.0 + c[1], -0.5 * c[0], -3.0])
            .collect();
        let sources = |rotors: Vec<serde_json::Value>| {
            let mut m = model(&dir, rotors);
            m.set_cells(&centres, &volumes).unwrap();
            let (mut source, mut implicit) = (vec![f64::NAN; 3 * n], vec![f64::NAN; n]);
            m.compute_sources(&velocity, None, &mut source, Some(&mut implicit))
                .unwrap();
            let cells: Vec<Vec<usize>> = (0..m.rotor_count())
                .map(|i| m.disk(i).unwrap().cells().iter().map(|d| d.cell).collect())
                .collect();
            (source, implicit, cells)
        };
        let (both, both_implicit, cells) = sources(vec![whole.clone(), listed.clone()]);
        let (first, first_implicit, _) = sources(vec![whole]);
        let (second, second_implicit, _) = sources(vec![listed]);
        assert_eq!(cells[0].len(), 28_800);
        for disk in &cells {
            assert!(
                disk.windows(2).all(|w| w[0] < w[1]),
                "disk cells sorted, once each"
            );
        }
        assert!(cells[1].contains(&16_005) && cells[1].contains(&16_003));
        assert!(!cells[1].contains(&5) && !cells[1].contains(&(n - 1)));
        // Read and loaded at the cells, each cell gets one value per rotor: bitwise. At the plane a
        // cell gets two per rotor (its own disk cell's and its neighbour's share), summed in
        // another order than rotor by rotor: to round-off.
        let tolerance = if velocity_at == "cell" { 0.0 } else { 1e-15 };
        let scale = both.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let implicit_scale = both_implicit.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..3 * n {
            let sum = first[k] + second[k];
            assert!(
                (both[k] - sum).abs() <= tolerance * scale,
                "{velocity_at}: value {k}: {} vs {sum}",
                both[k]
            );
        }
        for c in 0..n {
            let sum = first_implicit[c] + second_implicit[c];
            assert!(
                (both_implicit[c] - sum).abs() <= tolerance * implicit_scale,
                "{velocity_at}: cell {c}: {} vs {sum}",
                both_implicit[c]
            );
        }
    }
}
