//! Rotors on the built-in flow solver, through the same path as `vbm run` (a generated grid,
//! cells registered as boxes with the model): an actuator disk against 1-D momentum theory on
//! two grids, a blade-element propeller against the BEMT inflow model, and hover thrust against
//! the hover boundary treatment (the co-flow).

use std::f64::consts::PI;
use std::path::Path;

use serde_json::{json, Value};
use vbm::config::Source;
use vbm::model::Model;
use vbm_cli::case_file::Case;
use vbm_cli::flow::Coupled;

fn coupled(case: &Value) -> Coupled {
    let text = serde_json::to_string_pretty(case).unwrap();
    let source = Source {
        origin: "<test>".into(),
        base_dir: Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples"),
    };
    let case = Case::parse(&text, source).unwrap();
    let model = Model::from_config(&case.config, &case.source, None).unwrap();
    Coupled::new(model, case.flow().unwrap()).unwrap()
}

fn example(name: &str) -> Value {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("examples")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Actuator disk: radius 1 m, uniform loading, ρ = 1, axial flow V = 2 m/s along −z. With
/// Ω R = 10 m/s the thrust T = 2ρπR² v (V + v) of an induced velocity v = 0.5 m/s is
/// CT = T / (ρ π R² (ΩR)²) = 2 · 0.5 · 2.5 / 100 = 0.025.
fn actuator_disk(cells_per_radius: f64) -> (f64, f64) {
    let case = json!({
        "fluid": {"density": 1.0, "viscosity": 1e-9},
        "rotors": [{
            "name": "disk", "centre": [0.0, 0.0, 0.0], "tip_radius": 1.0,
            "blades": 1, "rpm": 10.0 * 30.0 / PI, "mode": "floating",
            "loading": "prescribed", "prescribed": {"uniform_ct": 0.025}
        }],
        "flow": {
            "model": "cfd", "freestream": [0.0, 0.0, -2.0],
            "grid": {"extent_radii": [[-12, 12], [-12, 12], [-24, 12]],
                     "cells_per_radius": cells_per_radius},
            "eddy_viscosity": 2e-3, "max_iterations": 600, "tolerance": 3e-6
        }
    });
    let mut run = coupled(&case);
    let outcome = run.run(|_| {}).unwrap();
    assert!(outcome.converged, "{outcome:?}");
    let model = run.model();
    let thrust = model.rotor_state(0).unwrap().loads.thrust;
    assert!((thrust - 2.5 * PI).abs() < 1e-9 * thrust, "thrust {thrust}");
    // Disk average of the induced velocity, weighted by each cell's disk area.
    let velocity = run.velocity();
    let (mut sum, mut area) = (0.0, 0.0);
    for record in model.records(0).unwrap() {
        sum += (-velocity[3 * record.cell + 2] - 2.0) * record.area;
        area += record.area;
    }
    assert!((area - PI).abs() < 1e-9, "disk area {area}");
    // The rotor's own mean inflow is the same average (plus the flight speed).
    let inflow = model.rotor_state(0).unwrap().loads.inflow;
    assert!(
        (inflow - 2.0 - sum / area).abs() < 1e-12,
        "inflow {inflow} vs {}",
        2.0 + sum / area
    );
    // Far wake: on the axis 4 R downstream.
    let grid = &run.solver().grid;
    let (centres, ..) = grid.cell_arrays();
    let h = 1.0 / cells_per_radius;
    let wake = (0..grid.cell_count())
        .filter(|&c| {
            centres[3 * c].hypot(centres[3 * c + 1]) < h && (centres[3 * c + 2] + 4.0).abs() < h
        })
        .map(|c| -velocity[3 * c + 2] - 2.0)
        .fold(f64::NAN, f64::max);
    (sum / area, wake)
}

/// Momentum theory: v = 0.5 m/s at the disk, 2v = 1 m/s in the far wake. Measured (`cargo test
/// --release --test flow_cases -- --nocapture`): R/4: disk 0.4897 (−2.1 %), wake 0.9967 (−0.3 %);
/// R/6: 0.4935 (−1.3 %), 0.9968 (−0.3 %).
#[test]
fn actuator_disk_matches_momentum_theory_better_on_the_finer_grid() {
    let mut errors = Vec::new();
    for cells in [4.0, 6.0] {
        let (disk, wake) = actuator_disk(cells);
        println!("R/{cells}: disk-average induced velocity {disk:.4} m/s, far wake {wake:.4} m/s");
        errors.push(((disk - 0.5).abs() / 0.5, (wake - 1.0).abs()));
    }
    println!("relative errors (disk, wake): {errors:?}");
    assert!(
        errors[1].0 < 0.03,
        "disk off by {:.1} %",
        100.0 * errors[1].0
    );
    assert!(
        errors[1].1 < 0.05,
        "wake off by {:.1} %",
        100.0 * errors[1].1
    );
    assert!(
        errors[1].0 < errors[0].0 && errors[1].1 < errors[0].1,
        "{errors:?}"
    );
}

/// The propeller example (axial flight at 20 m/s, J = 1/3) on the built-in solver against
/// the BEMT inflow model of the same blade. Measured: CFD T = 565.3 N, BEMT 582.9 N (−3.0 %).
#[test]
fn propeller_thrust_on_the_flow_solver_agrees_with_bemt() {
    let case = example("propeller.json");
    let mut run = coupled(&case);
    let outcome = run.run(|_| {}).unwrap();
    assert!(outcome.converged, "{outcome:?}");
    let cfd = run.model().rotor_state(0).unwrap().loads;
    let mut bemt_case = case.clone();
    bemt_case["flow"] = json!({"model": "bemt", "freestream": [-20.0, 0.0, 0.0],
                               "rings": 60, "points_per_ring": 36});
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("flow_cases_propeller");
    std::fs::create_dir_all(&dir).unwrap();
    bemt_case["rotors"][0]["airfoils"]["naca0012"] = Value::from(
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .join("airfoils/naca0012.json")
            .to_string_lossy()
            .into_owned(),
    );
    bemt_case["output"] = json!({"dir": dir.join("out").to_string_lossy()});
    let path = dir.join("propeller_bemt.json");
    std::fs::write(&path, serde_json::to_string_pretty(&bemt_case).unwrap()).unwrap();
    let bemt = vbm_cli::case::run(&path, None, false).unwrap();
    let (t_bemt, q_bemt) = (bemt.rotors[0].thrust, bemt.rotors[0].torque);
    println!(
        "CFD T {:.2} N Q {:.3} N·m; BEMT T {t_bemt:.2} N Q {q_bemt:.3} N·m",
        cfd.thrust, cfd.torque
    );
    assert!(
        (cfd.thrust - t_bemt).abs() < 0.05 * t_bemt,
        "thrust {} vs {t_bemt}",
        cfd.thrust
    );
    assert!(
        (cfd.torque - q_bemt).abs() < 0.05 * q_bemt,
        "torque {} vs {q_bemt}",
        cfd.torque
    );
}

/// Hover runs with open boundaries (p = 0 on every side); the thrust must not depend on where
/// they are: sides and top at 6 R or 10 R from the hub, the bottom at 10 R or 15 R. Fixed
/// collective (no trim), 6 cells per radius.
#[test]
fn hover_thrust_is_insensitive_to_the_open_boundaries() {
    let mut thrusts = Vec::new();
    for (side, bottom) in [(6.0, 10.0), (10.0, 15.0)] {
        let mut case = example("hover.json");
        case["rotors"][0]["trim"] = json!({"mode": "none"});
        case["rotors"][0]["pitch"]["collective_deg"] = Value::from(7.0);
        case["flow"]["grid"] = json!({
            "extent_radii": [[-side, side], [-side, side], [-bottom, side]],
            "cells_per_radius": 6.0
        });
        let mut run = coupled(&case);
        let outcome = run.run(|_| {}).unwrap();
        assert!(outcome.converged, "domain {side} R: {outcome:?}");
        thrusts.push(run.model().rotor_state(0).unwrap().loads.thrust);
    }
    println!("hover thrust, open boundaries at 6 R and 10 R: {thrusts:?} N");
    let change = (thrusts[1] - thrusts[0]).abs() / thrusts[0];
    assert!(change < 0.01, "thrust changed by {:.2} %", 100.0 * change);
}

/// The steady answer must not depend on the pseudo-time step (the peer solver's thrust moved
/// by 4.8 % with its relaxation factor): the propeller at CFL 0.5 and 0.25, 5 cells per radius.
#[test]
fn converged_loads_do_not_depend_on_the_pseudo_time_step() {
    let mut loads = Vec::new();
    for cfl in [0.5, 0.25] {
        let mut case = example("propeller.json");
        case["flow"]["cfl"] = Value::from(cfl);
        case["flow"]["tolerance"] = Value::from(2e-6);
        case["flow"]["grid"]["cells_per_radius"] = Value::from(5.0);
        let mut run = coupled(&case);
        let outcome = run.run(|_| {}).unwrap();
        assert!(outcome.converged, "CFL {cfl}: {outcome:?}");
        let l = run.model().rotor_state(0).unwrap().loads;
        loads.push((l.thrust, l.torque, outcome.iterations));
    }
    println!("(thrust, torque, iterations) at CFL 0.5 and 0.25: {loads:?}");
    let (a, b) = (loads[0], loads[1]);
    assert!((a.0 - b.0).abs() < 5e-4 * a.0, "thrust {} vs {}", a.0, b.0);
    assert!((a.1 - b.1).abs() < 5e-4 * a.1, "torque {} vs {}", a.1, b.1);
}
