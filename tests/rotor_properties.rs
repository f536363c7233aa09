//! Property tests of the rotor model (docs/validation): conservation for random rotors and flows,
//! invariance under rotation of the whole flow about the rotor axis, and finite output for any
//! finite flow on the shipped airfoil table.

mod common;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::*;
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use serde_json::json;
use vbm::Model;

fn foil_dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("properties");
        linear_airfoil(&dir, "lin", 2.0 * PI, 0.012);
        dir
    })
}

proptest! {
    #![proptest_config(common::properties(24))]

    /// Σ S·V = −F and Σ (x_b − c) × S·V = −M for any rotor attitude, pitch, flapping, loss
    /// model and inflow (including reversed and stalled flow); x_b is the blade element of the
    /// cell, its centre projected on the disk plane (where the force acts). Read and loaded at
    /// the cells, so that each force stays in its cell (at the plane a share moves to the
    /// neighbour across it, half a cell to the side at most: `rotor_sources` bounds that).
    #[test]
    fn sources_conserve_force_and_moment(
        pitch in -90.0f64..90.0, bank in -90.0f64..90.0,
        collective in -5.0f64..25.0, c1 in -5.0f64..5.0, s1 in -5.0f64..5.0,
        coning in -4.0f64..6.0, cw in any::<bool>(), model_kind in 0usize..3,
        u0 in prop::array::uniform3(-60.0f64..60.0), grad in prop::array::uniform3(-20.0f64..20.0),
    ) {
        let tip = [json!({"model": "none"}), json!({"model": "quadratic"}), json!({"model": "prandtl", "tuning": 1.5, "root_loss": true})];
        let mut r = rotor_json("lin.json", 0.15);
        patch(&mut r, json!({"pitch_deg": pitch, "bank_deg": bank, "rotation": if cw { "cw" } else { "ccw" },
            "pitch": {"collective_deg": collective, "cyclic_cos_deg": c1, "cyclic_sin_deg": s1},
            "flapping": {"coning_deg": coning}, "tip_loss": tip[model_kind].clone(),
            "coupling": {"velocity": "cell"}}));
        let mut m = Model::from_json(&config(vec![r]), foil_dir(), Some(1)).unwrap();
        let (mut centres, mut volumes) = (Vec::new(), Vec::new());
        let h = 0.1;
        for i in 0..22 { for j in 0..22 { for k in 0..22 {
            centres.extend([-1.1 + (i as f64 + 0.5) * h, -1.1 + (j as f64 + 0.5) * h, -1.1 + (k as f64 + 0.5) * h]);
            volumes.push(h * h * h);
        }}}
        m.set_cells(&centres, &volumes).unwrap();
        let velocity: Vec<f64> = centres.chunks(3).flat_map(|x| [u0[0] + grad[0] * x[1], u0[1] + grad[1] * x[2], u0[2] + grad[2] * x[0]]).collect();
        let mut source = vec![0.0; centres.len()];
        m.compute_sources(&velocity, None, &mut source, None).unwrap();
        let loads = m.rotor_state(0).unwrap().loads;
        prop_assert!(loads.disk_cells > 50.0);
        let n = m.disk(0).unwrap().frame().normal;
        let (mut f, mut mom) = (Vector3::zeros(), Vector3::zeros());
        for (i, v) in volumes.iter().enumerate() {
            let s = Vector3::new(source[3 * i], source[3 * i + 1], source[3 * i + 2]) * *v;
            prop_assert!(s.iter().all(|x| x.is_finite()));
            f += s;
            let x = Vector3::new(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]);
            mom += (x - n * x.dot(&n)).cross(&s);
        }
        let force = Vector3::from(loads.force);
        let moment = Vector3::from(loads.moment);
        prop_assert!((f + force).norm() <= 1e-12 * force.norm().max(1e-6));
        prop_assert!((mom + moment).norm() <= 1e-12 * moment.norm().max(1e-6));
    }

    /// Turning the cells and the flow about the axis of an axisymmetric rotor (no cyclic, no
    /// flapping) leaves every load unchanged and turns the sources with them.
    #[test]
    fn rotation_about_the_axis_leaves_the_loads_unchanged(
        angle in 0.0f64..(2.0 * PI), u0 in prop::array::uniform3(-20.0f64..20.0), swirl in -5.0f64..5.0,
    ) {
        let mut r = rotor_json("lin.json", 0.1);
        patch(&mut r, json!({"tip_loss": {"model": "prandtl"}}));
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
        let (centres, volumes) = polar_mesh(0.2, 1.0, 8, 20, 1, 0.1);
        let turned: Vec<f64> = centres.chunks(3).flat_map(|c| { let p = turn * Vector3::new(c[0], c[1], c[2]); [p.x, p.y, p.z] }).collect();
        let flow = |x: Vector3<f64>| Vector3::new(u0[0] - swirl * x.y, u0[1] + swirl * x.x, u0[2] + 0.5 * x.x);
        let run = |cells: &[f64], field: &dyn Fn(Vector3<f64>) -> Vector3<f64>| {
            let mut m = Model::from_json(&config(vec![r.clone()]), foil_dir(), Some(1)).unwrap();
            m.set_cells(cells, &volumes).unwrap();
            let velocity: Vec<f64> = cells.chunks(3).flat_map(|c| { let u = field(Vector3::new(c[0], c[1], c[2])); [u.x, u.y, u.z] }).collect();
            let mut source = vec![0.0; cells.len()];
            m.compute_sources(&velocity, None, &mut source, None).unwrap();
            (m.rotor_state(0).unwrap().loads, source)
        };
        let (a, sa) = run(&centres, &flow);
        let (b, sb) = run(&turned, &|x| turn * flow(turn.inverse() * x));
        prop_assert!((a.thrust - b.thrust).abs() <= 1e-11 * a.thrust.abs().max(1.0));
        prop_assert!((a.torque - b.torque).abs() <= 1e-11 * a.torque.abs().max(1.0));
        let (ma, mb) = (Vector3::from(a.moment), Vector3::from(b.moment));
        prop_assert!((turn * ma - mb).norm() <= 1e-11 * ma.norm().max(1.0));
        for i in 0..volumes.len() {
            let s = turn * Vector3::new(sa[3 * i], sa[3 * i + 1], sa[3 * i + 2]);
            let t = Vector3::new(sb[3 * i], sb[3 * i + 1], sb[3 * i + 2]);
            prop_assert!((s - t).norm() <= 1e-10 * s.norm().max(1e-3));
        }
    }
}

fn shipped_foil() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("airfoils/naca0012.json")
        .to_string_lossy()
        .into_owned()
}

proptest! {
    #![proptest_config(common::properties(32))]

    /// Never NaN out: the shipped XFOIL table (with its post-stall extension) at any finite
    /// flow — zero, reversed, edgewise, far above the tip speed — and tip Mach numbers up to 1.6
    /// gives finite sources, a finite implicit coefficient ≤ 0, finite loads, and sources that
    /// still sum to minus the rotor force.
    #[test]
    fn sources_stay_finite_for_any_finite_flow(
        rpm in 0.5f64..9000.0, collective in -30.0f64..60.0,
        scale in prop::sample::select(vec![0.0, 1e-6, 1.0, 30.0, 300.0, 3000.0]),
        direction in prop::array::uniform3(-1.0f64..1.0), swirl in -2.0f64..2.0,
        tip in 0usize..2,
    ) {
        let mut r = rotor_json(&shipped_foil(), 0.15);
        let tip_loss = [json!({"model": "none"}), json!({"model": "prandtl", "root_loss": true})];
        patch(&mut r, json!({"rpm": rpm, "pitch": {"collective_deg": collective},
                             "tip_loss": tip_loss[tip].clone()}));
        let mut m = Model::from_json(&config(vec![r]), Path::new("/"), Some(1)).unwrap();
        let (centres, volumes) = polar_mesh(0.2, 1.0, 8, 24, 1, 0.15);
        m.set_cells(&centres, &volumes).unwrap();
        let velocity: Vec<f64> = centres
            .chunks(3)
            .flat_map(|x| {
                let d = Vector3::from(direction) * scale;
                [d.x - swirl * scale * x[1], d.y + swirl * scale * x[0], d.z]
            })
            .collect();
        let mut source = vec![f64::NAN; centres.len()];
        let mut implicit = vec![f64::NAN; volumes.len()];
        m.compute_sources(&velocity, None, &mut source, Some(&mut implicit)).unwrap();
        prop_assert!(source.iter().all(|s| s.is_finite()));
        prop_assert!(implicit.iter().all(|a| a.is_finite() && *a <= 0.0));
        let loads = m.rotor_state(0).unwrap().loads;
        let force = Vector3::from(loads.force);
        prop_assert!(force.iter().chain(&loads.moment).all(|v| v.is_finite()));
        prop_assert!([loads.thrust, loads.torque, loads.power, loads.ct, loads.cq].iter().all(|v| v.is_finite()));
        let mut sum = Vector3::zeros();
        for (i, v) in volumes.iter().enumerate() {
            sum += Vector3::new(source[3 * i], source[3 * i + 1], source[3 * i + 2]) * *v;
        }
        prop_assert!((sum + force).norm() <= 1e-11 * force.norm().max(1e-9), "{sum} vs {force}");
    }
}
