//! Rotors on the built-in flow solver, through the same path as `vbm run` (a generated grid,
//! cells registered as boxes with the model): an actuator disk against 1-D momentum theory on
//! two grids, a blade-element propeller against the BEMT inflow model, and hover thrust against
//! the hover boundary treatment (the co-flow).

use std::f64::consts::PI;
use std::path::Path;

use serde_json::{json, Value};
use vbm::config::Source;
use vbm::model::Model;
use vbm_case::case_file::Case;
use vbm_case::flow::Coupled;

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

/// A prescribed-loading disk of radius 1 m (ΩR = 10 m/s) in axial flow V = 2 m/s along −z,
/// ρ = 1, on a grid of `cells_per_radius`, run to convergence.
fn disk_run(cells_per_radius: f64, prescribed: Value) -> Coupled {
    let case = json!({
        "fluid": {"density": 1.0, "viscosity": 1e-9},
        "rotors": [{
            "name": "disk", "centre": [0.0, 0.0, 0.0], "tip_radius": 1.0,
            "blades": 1, "rpm": 10.0 * 30.0 / PI, "mode": "floating",
            "loading": "prescribed", "prescribed": prescribed
        }],
        "flow": {
            "model": "cfd", "freestream": [0.0, 0.0, -2.0],
            "grid": {"extent_radii": [[-12, 12], [-12, 12], [-24, 12]],
                     "cells_per_radius": cells_per_radius},
            "eddy_viscosity": 2e-3, "max_iterations": 600, "tolerance": 1e-5
        }
    });
    let mut run = coupled(&case);
    let outcome = run.run(|_| {}).unwrap();
    assert!(outcome.converged, "{outcome:?}");
    run
}

/// Actuator disk: radius 1 m, uniform loading, ρ = 1, axial flow V = 2 m/s along −z. With
/// Ω R = 10 m/s the thrust T = 2ρπR² v (V + v) of an induced velocity v = 0.5 m/s is
/// CT = T / (ρ π R² (ΩR)²) = 2 · 0.5 · 2.5 / 100 = 0.025.
fn actuator_disk(cells_per_radius: f64) -> (f64, f64) {
    let run = disk_run(cells_per_radius, json!({"uniform_ct": 0.025}));
    let model = run.model();
    let thrust = model.rotor_state(0).unwrap().loads.thrust;
    assert!((thrust - 2.5 * PI).abs() < 1e-9 * thrust, "thrust {thrust}");
    // Disk average of the induced velocity as the rotor reads it (around its cells: the mean
    // of the layers above and below), weighted by each cell's disk area.
    let velocity = run.velocity();
    let [nx, ny, _] = run.solver().grid.dims();
    let (mut sum, mut area) = (0.0, 0.0);
    for record in model.records(0).unwrap() {
        let (above, below) = (record.cell + nx * ny, record.cell - nx * ny);
        let w = 0.5 * (velocity[3 * above + 2] + velocity[3 * below + 2]);
        sum += (-w - 2.0) * record.area;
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
/// --release -p vbm-cli --test flow_cases actuator -- --nocapture`), read around the disk cells
/// (the default): R/4: disk 0.4763 (−4.7 %), wake 1.0008 (+0.1 %); R/6: 0.4840 (−3.2 %), 0.9967
/// (−0.3 %); R/8: 0.4875 (−2.5 %). Read at the cells' centres the disk gives 0.4897 and 0.4935
/// (−2.1 and −1.3 %) on the same flow: the axial velocity still rises through the smeared disk,
/// and its mean over the layers either side lies below the loaded cell's. The stopping tolerance
/// is the solver's default 1e-5: the disk's wake keeps a pseudo-time unsteadiness (momentum
/// residual flat at 1e-2) that the cells around the disk see more of than the loaded cell.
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
        errors[1].0 < 0.035,
        "disk off by {:.1} %",
        100.0 * errors[1].0
    );
    assert!(
        errors.iter().all(|e| e.1 < 0.01),
        "wake off by more than 1 %: {errors:?}"
    );
    assert!(errors[1].0 < errors[0].0, "{errors:?}");
}

/// The propeller example (axial flight at 20 m/s, J = 1/3) on the built-in solver against
/// the BEMT inflow model of the same blade. Measured: CFD T = 579.5 N (565.3 N read at the
/// cells), BEMT 582.9 N (−0.6 %).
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
    let bemt = vbm_case::run(&path, None, &vbm_case::Report::NONE).unwrap();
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
/// collective (no trim), 6 cells per radius. The hover wake keeps a pseudo-time unsteadiness
/// (momentum residual flat at 3.5e-2 from iteration 200, whatever the coupling); read around
/// the disk cells the thrust wobbles by ±0.05 % with it, so the stopping tolerance is 5e-5
/// (measured: 592.73 and 592.71 N, in 158 and 154 iterations).
#[test]
fn hover_thrust_is_insensitive_to_the_open_boundaries() {
    let mut thrusts = Vec::new();
    for (side, bottom) in [(6.0, 10.0), (10.0, 15.0)] {
        let mut case = example("hover.json");
        case["rotors"][0]["trim"] = json!({"mode": "none"});
        case["rotors"][0]["pitch"]["collective_deg"] = Value::from(7.0);
        case["flow"]["tolerance"] = Value::from(5e-5);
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

/// One ring of a prescribed-loading disk, area-weighted over its disk cells: what the solver
/// gives against per-annulus momentum theory.
#[derive(Debug, Clone, Copy)]
struct Ring {
    /// Mean radius [m].
    r: f64,
    /// Induced axial velocity as the rotor reads it [m/s]: solver, momentum theory.
    axial: (f64, f64),
    /// Swirl as the rotor reads it [m/s]: solver, half the momentum-theory jump across the disk.
    swirl: (f64, f64),
    /// Swirl at the disk cells' centres [m/s].
    swirl_in_cell: f64,
    /// Swirl one radius downstream, the whole jump [m/s]: solver, momentum theory.
    wake_swirl: (f64, f64),
}

/// Per-annulus momentum theory at radius r of a disk with dT/dr [N/m] and dQ/dr [N] in axial
/// flow V: the induced velocity v from dT/dr = 4πρ r v (V + v), and the swirl w behind the
/// disk from dQ/dr = 2πρ r² (V + v) w. (Linearised, a thin disk's induced velocity is exactly
/// Δp(r)/(2ρV) at every radius: annulus independence holds for any radial loading.)
fn annulus_momentum(r: f64, dt_dr: f64, dq_dr: f64, rho: f64, speed: f64) -> (f64, f64) {
    let v = 0.5 * (-speed + (speed * speed + dt_dr / (PI * rho * r)).sqrt());
    (v, dq_dr / (2.0 * PI * rho * r * r * (speed + v)))
}

/// A disk of radius 1 m with the radial loading (dCT/dx, dCQ/dx at x = r/R) in axial flow
/// V = 2 m/s along −z (ρ = 1, ΩR = 10 m/s), the default coupling, on a grid of
/// `cells_per_radius`: the rings 0.2–0.4, 0.4–0.6, 0.6–0.8 and 0.8–1.0 R.
fn radial_disk(cells_per_radius: f64, x: &[f64], dct_dx: &[f64], dcq_dx: &[f64]) -> Vec<Ring> {
    let (rho, speed) = (1.0, 2.0);
    let table = json!({"r_over_R": x, "dct_dr": dct_dx, "dcq_dr": dcq_dx});
    let run = disk_run(cells_per_radius, table);
    let u = run.velocity();
    let grid = &run.solver().grid;
    let (centres, ..) = grid.cell_arrays();
    let [nx, ny, _] = grid.dims();
    let layer = nx * ny;
    let h = 1.0 / cells_per_radius;
    let swirl = |c: usize| {
        let (x, y) = (centres[3 * c], centres[3 * c + 1]);
        (x * u[3 * c + 1] - y * u[3 * c]) / x.hypot(y)
    };
    let down = |c: usize| -u[3 * c + 2] - speed;
    let table = |values: &[f64], r: f64| {
        let i = x.windows(2).position(|w| r <= w[1]).unwrap_or(x.len() - 2);
        let t = ((r - x[i]) / (x[i + 1] - x[i])).clamp(0.0, 1.0);
        (1.0 - t) * values[i] + t * values[i + 1]
    };
    let q = rho * PI * 100.0;
    let theory =
        |r: f64| annulus_momentum(r, q * table(dct_dx, r), q * table(dcq_dx, r), rho, speed);
    let ring_of = |r: f64| ((r * 5.0) as usize).checked_sub(1).filter(|&i| i < 4);
    // Per ring: area, Σ a r, axial read and theory, swirl read, half the jump, swirl in the cell.
    let mut sums = [[0.0; 7]; 4];
    let (mut inflow_sum, mut area) = (0.0, 0.0);
    let model = run.model();
    for record in model.records(0).unwrap() {
        let c = record.cell;
        // The disk cells are the layer below the plane z = 0; the rotor reads around them, the
        // mean of the layers above and below (a uniform grid near the disk).
        assert!((centres[3 * c + 2] + 0.5 * h).abs() < 1e-9);
        let read_down = 0.5 * (down(c + layer) + down(c - layer));
        let read_swirl = 0.5 * (swirl(c + layer) + swirl(c - layer));
        inflow_sum += record.area * read_down;
        area += record.area;
        let Some(i) = ring_of(record.r) else { continue };
        let (v, w) = theory(record.r);
        let a = record.area;
        for (sum, value) in
            sums[i]
                .iter_mut()
                .zip([1.0, record.r, read_down, v, read_swirl, 0.5 * w, swirl(c)])
        {
            *sum += a * value;
        }
    }
    // The rotor's own mean inflow is the area average of what it read.
    let inflow = model.rotor_state(0).unwrap().loads.inflow;
    assert!(
        (inflow - speed - inflow_sum / area).abs() < 1e-12,
        "inflow {inflow}"
    );
    // One radius downstream: the layer that holds z = −R, weighted by radius.
    let mut wake = [[0.0; 3]; 4];
    for c in 0..grid.cell_count() {
        if !(-h..0.0).contains(&(centres[3 * c + 2] + 1.0)) {
            continue;
        }
        let r = centres[3 * c].hypot(centres[3 * c + 1]);
        let Some(i) = ring_of(r) else { continue };
        for (sum, value) in wake[i].iter_mut().zip([r, r * swirl(c), r * theory(r).1]) {
            *sum += value;
        }
    }
    sums.iter()
        .zip(&wake)
        .map(|(s, w)| Ring {
            r: s[1] / s[0],
            axial: (s[2] / s[0], s[3] / s[0]),
            swirl: (s[4] / s[0], s[5] / s[0]),
            swirl_in_cell: s[6] / s[0],
            wake_swirl: (w[1] / w[0], w[2] / w[0]),
        })
        .collect()
}

/// A named radial loading: dCT/dx and dCQ/dx at the stations.
type RadialLoading = (&'static str, Vec<f64>, Vec<f64>);

/// The stations and the two radial loadings of the momentum-by-radius cases, dCT/dx: one
/// rising to the tip (0.017 x³) and one falling to zero there (Goldstein-like,
/// 0.03 x² √(1 − x²)), each with dCQ/dx = 0.05 x dCT/dx; lightly loaded (v/V ≤ 0.1).
fn radial_loadings() -> (Vec<f64>, [RadialLoading; 2]) {
    let x: Vec<f64> = (0..=20).map(|i| 0.05 * i as f64).collect();
    let loading = |name, f: &dyn Fn(f64) -> f64| {
        let ct: Vec<f64> = x.iter().map(|&x| f(x)).collect();
        let cq = ct.iter().zip(&x).map(|(c, x)| 0.05 * c * x).collect();
        (name, ct, cq)
    };
    let rising = loading("rising", &|x| 0.017 * x * x * x);
    let goldstein = loading("goldstein", &|x| {
        0.03 * x * x * (1.0 - x * x).max(0.0).sqrt()
    });
    (x, [rising, goldstein])
}

/// Momentum theory by radius: the Goldstein-like loading at R/6. Measured (`cargo
/// test --release -p vbm-cli --test flow_cases radial -- --nocapture --include-ignored`, the
/// table on three grids in the README):
/// - induced axial velocity +1.0, +3.8, +4.3 % of per-annulus momentum theory on the rings
///   0.2–0.8 R, −13 % on the tip ring (the slipstream's edge smeared over cells);
/// - the swirl the rotor reads, around its cells, −6 % of half the jump on the ring 0.4–0.6 R;
///   at the cells' centres it is +76 %: an upwind-biased scheme puts nearly the whole jump in
///   the loaded cell, which is why the default reads around it;
/// - the swirl 1 R downstream +0.9, +1.3, −4.0 % of the whole jump.
#[test]
fn radial_loading_follows_annulus_momentum_theory() {
    let (x, [_, (_, ct, cq)]) = radial_loadings();
    let rings = radial_disk(6.0, &x, &ct, &cq);
    let error = |(got, want): (f64, f64)| got / want - 1.0;
    for ring in &rings {
        println!("{ring:?}");
    }
    for ring in &rings[..3] {
        assert!(error(ring.axial).abs() < 0.06, "{ring:?}");
        assert!(error(ring.wake_swirl).abs() < 0.06, "{ring:?}");
        assert!(ring.swirl_in_cell > 1.6 * ring.swirl.1, "{ring:?}");
    }
    assert!(error(rings[1].swirl).abs() < 0.1, "{:?}", rings[1]);
}

/// The table of the README: both loadings on three grids.
#[test]
#[ignore = "the README's table: minutes"]
fn radial_loading_on_three_grids() {
    let (x, loadings) = radial_loadings();
    let percent = |(got, want): (f64, f64)| 100.0 * (got / want - 1.0);
    for (name, ct, cq) in &loadings {
        for cells in [4.0, 6.0, 8.0] {
            println!("{name}, R/{cells}: ring, axial, swirl read, swirl in the cell, wake swirl [% of momentum theory]");
            for ring in radial_disk(cells, &x, ct, cq) {
                println!(
                    "  {:.3}  {:+.1}  {:+.1}  {:+.1}  {:+.1}",
                    ring.r,
                    percent(ring.axial),
                    percent(ring.swirl),
                    percent((ring.swirl_in_cell, ring.swirl.1)),
                    percent(ring.wake_swirl)
                );
            }
        }
    }
}
