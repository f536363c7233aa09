//! The built-in BEMT with swirl and hub loss (docs/theory/inflow-models.md eqs. 3–5): the
//! ideal (drag-free) rotor's relation between a and a′, an independent annulus solution, and
//! what the swirl does to a propeller.

mod common;

use std::f64::consts::{FRAC_2_PI, PI, TAU};
use std::path::Path;

use common::*;
use serde_json::json;
use vbm::standalone::{DiskGrid, InflowModel, Standalone};
use vbm::Model;

const SLOPE: f64 = 2.0 * PI;
const RPM: f64 = 600.0;
const CLIMB: f64 = 10.0;
const RINGS: usize = 24;

/// Cl(α) of the analytic table: 2πα for |α| ≤ 20°, then linear to 0 at ±180°.
fn table_cl(alpha: f64) -> f64 {
    let limit = 20f64.to_radians();
    if alpha.abs() <= limit {
        SLOPE * alpha
    } else {
        SLOPE * limit * alpha.signum() * (PI - alpha.abs()) / (PI - limit)
    }
}

/// Blade pitch at r [m]: 5° collective plus a twist from 40° at the root (0.2 m) to 10° at the
/// tip (1 m), linear.
fn pitch(r: f64) -> f64 {
    (5.0 + 40.0 - 30.0 * (r - 0.2) / 0.8).to_radians()
}

/// The test propeller (R = 1 m, root 0.2 m, 3 blades, c = 0.08 m, 600 rpm, the twist of
/// `pitch`) on BEMT in a 10 m/s climb, the analytic table with Cd = `cd`.
fn climbing(dir: &Path, cd: f64, tip_loss: bool, swirl: bool) -> Standalone {
    let foil = linear_airfoil(dir, "lin", SLOPE, cd);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_deg": 5.0},
        "blade": {"stations": [
            {"r_over_R": 0.2, "chord": 0.08, "twist_deg": 40.0, "airfoil": "foil"},
            {"r_over_R": 1.0, "chord": 0.08, "twist_deg": 10.0, "airfoil": "foil"}]}}),
    );
    let model = Model::from_json(&config(vec![rotor]), dir, Some(1)).unwrap();
    let grid = DiskGrid {
        radial: RINGS,
        azimuthal: 4,
    };
    let inflow = InflowModel::Bemt { tip_loss, swirl };
    let mut run = Standalone::new(model, inflow, [0.0, 0.0, -CLIMB], grid).unwrap();
    run.run(0).unwrap();
    run
}

/// The ring radii [m].
fn radii() -> Vec<f64> {
    let dr = 0.8 / RINGS as f64;
    (0..RINGS).map(|i| 0.2 + (i as f64 + 0.5) * dr).collect()
}

#[test]
fn a_drag_free_rotor_keeps_the_ideal_relation_between_axial_and_swirl_induction() {
    // Without drag the induced velocity is normal to the relative wind: with a = v/V,
    // a′ = w/(Ωr) and λ_r = Ωr/V, a′(1 − a′)λ_r² = a(1 + a) (a propeller; a turbine, whose a
    // slows the wind, has a(1 − a) — Glauert 1935; Burton et al. 2011, § 3.5).
    let dir = scratch("bemt_ideal_swirl");
    let run = climbing(&dir, 0.0, false, true);
    let state = run.inflow_state(0).unwrap();
    let omega = RPM * TAU / 60.0;
    let mut worst: f64 = 0.0;
    for ((r, v), w) in radii()
        .iter()
        .zip(&state.ring_velocity)
        .zip(&state.ring_swirl)
    {
        let (a, a_prime, lambda_r) = (v / CLIMB, w / (omega * r), omega * r / CLIMB);
        let (lhs, rhs) = (
            a_prime * (1.0 - a_prime) * lambda_r * lambda_r,
            a * (1.0 + a),
        );
        assert!(a > 0.01 && a_prime > 1e-3, "r {r}: a {a}, a′ {a_prime}");
        worst = worst.max(rel(lhs, rhs));
    }
    println!("a′(1 − a′)λ_r² against a(1 + a): worst relative difference {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

/// An annulus of the test propeller solved on its own: the induced velocity v and the swirl w
/// [m/s] where N_b ½ρW²c (Cl cos φ − Cd sin φ) = 4πρ r F (V + v) v and
/// N_b ½ρW²c (Cl sin φ + Cd cos φ) r = 4πρ r² F (V + v) w, F Prandtl's tip and hub factors,
/// by nested bisection; returns (v, w, dT/dr, dQ/dr).
fn annulus(r: f64, cd: f64) -> (f64, f64, f64, f64) {
    let (rho, blades, chord, omega) = (1.225, 3.0, 0.08, RPM * TAU / 60.0);
    let (tip, root) = (1.0, 0.2);
    let loads = |v: f64, w: f64| {
        let (ut, up) = (omega * r - w, CLIMB + v);
        let phi = up.atan2(ut);
        let speed2 = ut * ut + up * up;
        let sin_phi = up / speed2.sqrt();
        let f_tip = FRAC_2_PI * (-(blades * (tip - r) / (2.0 * r * sin_phi))).exp().acos();
        let f_hub = FRAC_2_PI
            * (-(blades * (r - root) / (2.0 * root * sin_phi)))
                .exp()
                .acos();
        let f = f_tip * f_hub;
        let cl = table_cl(pitch(r) - phi);
        let q = blades * 0.5 * rho * speed2 * chord;
        let thrust = q * (cl * phi.cos() - cd * phi.sin());
        let torque = q * (cl * phi.sin() + cd * phi.cos()) * r;
        let axial = thrust - 4.0 * PI * rho * r * f * up * v;
        let angular = torque - 4.0 * PI * rho * r * r * f * up * w;
        (axial, angular, thrust, torque)
    };
    let bisect = |g: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64| {
        assert!(g(a) > 0.0 && g(b) < 0.0, "no bracket on [{a}, {b}]");
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if g(m) > 0.0 {
                a = m
            } else {
                b = m
            }
        }
        0.5 * (a + b)
    };
    let v_at = |w: f64| bisect(&|v| loads(v, w).0, 0.0, 30.0);
    let w = bisect(&|w| loads(v_at(w), w).1, 0.0, 0.2 * omega * r);
    let v = v_at(w);
    let (_, _, thrust, torque) = loads(v, w);
    (v, w, thrust, torque)
}

#[test]
fn bemt_with_swirl_and_hub_loss_matches_an_independent_annulus_solution() {
    let dir = scratch("bemt_annulus");
    let cd = 0.012;
    let run = climbing(&dir, cd, true, true);
    let state = run.inflow_state(0).unwrap();
    let loads = run.model().rotor_state(0).unwrap().loads;
    let dr = 0.8 / RINGS as f64;
    let (mut thrust, mut torque) = (0.0, 0.0);
    let mut worst: f64 = 0.0;
    for (ring, r) in radii().into_iter().enumerate() {
        let (v, w, dt, dq) = annulus(r, cd);
        worst = worst
            .max(rel(state.ring_velocity[ring], v))
            .max(rel(state.ring_swirl[ring], w));
        thrust += dt * dr;
        torque += dq * dr;
    }
    println!(
        "rings: worst relative difference of v, w {worst:.2e}; thrust {:.6} vs {thrust:.6} N, torque {:.6} vs {torque:.6} N·m",
        loads.thrust, loads.torque
    );
    assert!(worst < 1e-6, "{worst}");
    assert!(
        rel(loads.thrust, thrust) < 1e-6,
        "{} vs {thrust}",
        loads.thrust
    );
    assert!(
        rel(loads.torque, torque) < 1e-6,
        "{} vs {torque}",
        loads.torque
    );
}

#[test]
fn the_swirl_costs_a_propeller_about_five_percent_of_its_thrust() {
    // The swirl slows the air past the blades (U_T = Ωr − w): at the same pitch, less α, less
    // thrust and torque (5.7 % of the thrust here).
    let dir = scratch("bemt_swirl_effect");
    let loads = |tip_loss, swirl| {
        let run = climbing(&dir, 0.012, tip_loss, swirl);
        run.model().rotor_state(0).unwrap().loads
    };
    let (axial, swirl) = (loads(true, false), loads(true, true));
    let change = swirl.thrust / axial.thrust - 1.0;
    println!(
        "thrust {:.3} N without swirl, {:.3} N with ({:+.2} %); torque {:.3} → {:.3} N·m",
        axial.thrust,
        swirl.thrust,
        100.0 * change,
        axial.torque,
        swirl.torque
    );
    assert!(change < -0.005 && change > -0.2, "{change}");
    assert!(swirl.torque < axial.torque);
}

/// A three-bladed turbine of R = 5 m (hub 0.5 m) designed for λ = 7 after Betz and Glauert
/// (φ = ⅔ atan(1/λ_r), c = 8πr(1 − cos φ)/(N_b Cl), α = 6° on the analytic table), at
/// 60 rpm, its disk normal into the wind; on BEMT with tip and hub loss and swirl in a wind
/// of `wind` m/s. Returns the run.
fn turbine(dir: &Path, wind: f64) -> Standalone {
    let foil = linear_airfoil(dir, "lin", SLOPE, 0.01);
    let (design, alpha, cl) = (7.0, 6f64.to_radians(), SLOPE * 6f64.to_radians());
    let stations: Vec<serde_json::Value> = (1..=10)
        .map(|k| {
            let x = k as f64 / 10.0;
            let phi = (2.0 / 3.0) * (1.0 / (design * x)).atan();
            let chord = 8.0 * PI * 5.0 * x * (1.0 - phi.cos()) / (3.0 * cl);
            json!({"r_over_R": x, "chord": chord, "twist_deg": (phi - alpha).to_degrees(),
                "airfoil": "foil"})
        })
        .collect();
    let rotor = json!({"name": "turbine", "centre": [0, 0, 0], "tip_radius": 5.0,
        "root_radius": 0.5, "blades": 3, "rpm": 60.0, "mode": "floating", "turbine": true,
        "blade": {"stations": stations}, "airfoils": {"foil": foil}});
    let model = Model::from_json(&config(vec![rotor]), dir, Some(1)).unwrap();
    let grid = DiskGrid {
        radial: 30,
        azimuthal: 2,
    };
    let inflow = InflowModel::Bemt {
        tip_loss: true,
        swirl: true,
    };
    let mut run = Standalone::new(model, inflow, [0.0, 0.0, -wind], grid).unwrap();
    run.run(0)
        .unwrap_or_else(|e| panic!("wind {wind} m/s: {e}"));
    run
}

#[test]
fn a_turbine_on_bemt_runs_from_tip_speed_ratio_3_to_10_without_a_jump_at_a_0_4() {
    use vbm::standalone::Branch;
    let dir = scratch("bemt_turbine");
    let tip_speed = 60.0 * TAU / 60.0 * 5.0;
    let mut curve = Vec::new();
    for k in 0..=28 {
        let tsr = 3.0 + 0.25 * k as f64;
        let run = turbine(&dir, tip_speed / tsr);
        let loads = run.model().rotor_state(0).unwrap().loads;
        let t = loads.turbine.expect("a turbine reports its coefficients");
        assert!((t.tip_speed_ratio - tsr).abs() < 1e-12, "{t:?}");
        let turbulent = run
            .inflow_state(0)
            .unwrap()
            .ring_branch
            .iter()
            .filter(|b| **b == Branch::Empirical)
            .count();
        curve.push((tsr, t.cp, t.ct, turbulent));
    }
    for (tsr, cp, ct, turbulent) in &curve {
        println!("λ {tsr:5.2}: CP {cp:.4}, CT {ct:.4}, {turbulent} ring(s) past a = 0.4");
    }
    // The sweep crosses into the turbulent-wake state ring by ring: at λ = 3 only the rings
    // next to the tip and the hub (where F is small) are past a = 0.4, at λ = 10 a third.
    assert!(curve[0].3 <= 3, "{:?}", curve[0]);
    assert!(curve[28].3 >= curve[0].3 + 6, "{:?}", curve[28]);
    // No jump: CT rises smoothly and its second differences stay small.
    for w in curve.windows(3) {
        let (a, b, c) = (w[0].2, w[1].2, w[2].2);
        assert!(b > a && c > b, "CT not rising at λ {}: {a} {b} {c}", w[1].0);
        assert!(
            (c - 2.0 * b + a).abs() < 0.02,
            "CT kinks at λ {}: {a} {b} {c}",
            w[1].0
        );
    }
    // The design point: CP near its maximum, below Betz's 16/27; CT near 8/9.
    let best = curve
        .iter()
        .cloned()
        .fold((0.0, 0.0, 0.0, 0), |m, c| if c.1 > m.1 { c } else { m });
    println!("best CP {:.4} at λ {}", best.1, best.0);
    assert!(best.1 > 0.42 && best.1 < 16.0 / 27.0, "{best:?}");
    assert!(best.0 >= 5.5 && best.0 <= 8.5, "{best:?}");
    let design = curve.iter().find(|c| c.0 == 7.0).unwrap();
    assert!(design.2 > 0.7 && design.2 < 1.0, "{design:?}");
}

#[test]
fn the_bemt_loads_do_not_depend_on_where_the_rotor_axis_points() {
    // The APC 10x7 SF example at 10 m/s with its axis along x, z and two oblique directions:
    // each annulus is solved on its own points, so the loads are the same to round-off. (A
    // disk point that read its neighbour rings' velocity, as the coupling's "around" reading
    // once did where the points' heights along n differed by round-off, fails this.)
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/apc10x7.json");
    let text = std::fs::read_to_string(&case).unwrap();
    let mut loads = Vec::new();
    for normal in [
        [1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.6, 0.0, 0.8],
        [1.0, 2.0, 3.0],
    ] {
        let mut config: serde_json::Value = serde_json::from_str(&text).unwrap();
        config["rotors"][0]["normal"] = json!(normal);
        let config = config.to_string();
        let parsed = vbm::config::Config::parse_for(
            &config,
            "apc10x7",
            vbm::config::Usage { named_cells: true },
        )
        .unwrap();
        let source = vbm::config::Source {
            origin: "apc10x7".into(),
            base_dir: case.parent().unwrap().to_path_buf(),
        };
        let model = Model::from_config(&parsed, &source, Some(1)).unwrap();
        let size = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
        let wind = normal.map(|v| -10.0 * v / size);
        let inflow = InflowModel::Bemt {
            tip_loss: true,
            swirl: true,
        };
        let grid = DiskGrid {
            radial: 30,
            azimuthal: 8,
        };
        let mut run = Standalone::new(model, inflow, wind, grid).unwrap();
        run.run(0).unwrap();
        let l = run.model().rotor_state(0).unwrap().loads;
        println!(
            "n = {normal:?}: T = {:.12} N, Q = {:.12} N·m",
            l.thrust, l.torque
        );
        loads.push((l.thrust, l.torque));
    }
    for (t, q) in &loads[1..] {
        assert!(rel(*t, loads[0].0) < 1e-9, "{t} vs {}", loads[0].0);
        assert!(rel(*q, loads[0].1) < 1e-9, "{q} vs {}", loads[0].1);
    }
}
