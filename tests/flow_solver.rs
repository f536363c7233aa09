//! The built-in flow solver on its own: a uniform free stream stays uniform, and an actuator
//! disk of uniform loading in axial flow reproduces 1-D momentum theory.

use std::f64::consts::PI;

use vbm::flow::{Axis, CellForcing, FlowSettings, FlowSolver, Grid};

/// A grid with a uniform core of spacing h around the disk, stretched by 1.15 per cell to
/// sides at ±12R, an inlet 12R upstream and an outlet 24R downstream (a domain of ±3.5R with
/// the inlet 3R upstream held the inlet pressure far from 0 and lowered the induced velocity).
fn grid(h: f64) -> Grid {
    let axis = |lo, hi, clo, chi| Axis::stretched(lo, hi, clo, chi, h, 1.15).unwrap();
    Grid {
        axes: [
            axis(-12.0, 12.0, -1.25, 1.25),
            axis(-12.0, 12.0, -1.25, 1.25),
            axis(-24.0, 12.0, -2.0, 1.0),
        ],
    }
}

#[test]
fn a_uniform_free_stream_stays_uniform() {
    let g = grid(0.25);
    let v = [0.3, -0.2, -1.0];
    let mut s = FlowSolver::new(
        g.clone(),
        FlowSettings {
            freestream: v,
            viscosity: 1e-3,
            cfl: 0.5,
            pressure_tolerance: 1e-10,
            reference_speed: 2.0,
        },
    )
    .unwrap();
    let n = g.cell_count();
    let zeros3 = vec![0.0; 3 * n];
    let zeros = vec![0.0; n];
    let forcing = CellForcing {
        force: &zeros3,
        implicit: &zeros,
        direction: &zeros3,
    };
    for _ in 0..10 {
        s.step(&forcing).unwrap();
    }
    for (d, (component, expected)) in s.u.iter().zip(v).enumerate() {
        let worst = component
            .iter()
            .map(|u| (u - expected).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "component {d} drifted by {worst}");
    }
    assert!(s.p.iter().all(|p| p.abs() < 1e-12));
}

/// Runs an actuator disk (radius 1, |z| < t/2) of total thrust `thrust` [N] (ρ = 1) in axial
/// flow V = 2 m/s along −z; returns (disk-average induced velocity, wake induced velocity on
/// the axis at z = −4, the disk's discrete area Σ V / t).
fn actuator_disk(h: f64, thrust: f64, steps: usize) -> (f64, f64, f64) {
    let g = grid(h);
    let speed = 2.0;
    let mut s = FlowSolver::new(
        g.clone(),
        FlowSettings {
            freestream: [0.0, 0.0, -speed],
            viscosity: 2e-3,
            cfl: 0.5,
            pressure_tolerance: 1e-3,
            reference_speed: 2.0,
        },
    )
    .unwrap();
    let n = g.cell_count();
    let (centres, volumes, _, _) = g.cell_arrays();
    let t = 2.0 * h;
    let disk: Vec<usize> = (0..n)
        .filter(|&c| {
            let (x, y, z) = (centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]);
            x.hypot(y) < 1.0 && z.abs() < 0.5 * t
        })
        .collect();
    let disk_volume: f64 = disk.iter().map(|&c| volumes[c]).sum();
    let mut force = vec![0.0; 3 * n];
    for &c in &disk {
        force[3 * c + 2] = -thrust / disk_volume; // on the fluid: along −z (thrust on the rotor +z)
    }
    let zeros = vec![0.0; n];
    let zeros3 = vec![0.0; 3 * n];
    let forcing = CellForcing {
        force: &force,
        implicit: &zeros,
        direction: &zeros3,
    };
    for _ in 0..steps {
        s.step(&forcing).unwrap();
    }
    let mut velocity = vec![0.0; 3 * n];
    s.cell_velocity(&mut velocity);
    let disk_mean = disk
        .iter()
        .map(|&c| (-velocity[3 * c + 2] - speed) * volumes[c])
        .sum::<f64>()
        / disk_volume;
    let wake = (0..n)
        .filter(|&c| {
            centres[3 * c].hypot(centres[3 * c + 1]) < 0.75 * h
                && (centres[3 * c + 2] + 4.0).abs() < h
        })
        .map(|c| -velocity[3 * c + 2] - speed)
        .fold(f64::NAN, f64::max);
    (disk_mean, wake, disk_volume / t)
}

/// Takes about 4 minutes on 2 cores, so it is not yet in the default suite (issue 7: the solver
/// needs to get faster). Measured: h = R/4, A_d = 3.25: v_i 0.4932 vs 0.4860 (1.5 %), wake at 4R
/// 0.9655 vs 0.9721 (0.7 %); h = R/6, A_d = 3.083: 0.5122 vs 0.5079 (0.9 %), 1.0071 vs 1.0157
/// (0.8 %). Run with `cargo test --release --test flow_solver -- --ignored`.
#[test]
#[ignore = "about 4 minutes: run with --ignored (issue 7)"]
fn actuator_disk_reproduces_momentum_theory_and_converges_with_the_grid() {
    // T = 2ρA v_i (V + v_i): with v_i = 0.5 m/s, V = 2 m/s, ρ = 1, A = π: T = 2.5π N. The disk
    // the grid resolves has the area A_d = Σ V / t of its staircase cells, so theory on each grid
    // is v_i = −V/2 + √(V²/4 + T/(2ρA_d)), and the far wake 2v_i.
    let (speed, vi) = (2.0f64, 0.5f64);
    let thrust = 2.0 * PI * vi * (speed + vi);
    let mut errors = Vec::new();
    for (h, steps) in [(1.0 / 4.0, 300), (1.0 / 6.0, 450)] {
        let (disk, wake, area) = actuator_disk(h, thrust, steps);
        let theory = -speed / 2.0 + (speed * speed / 4.0 + thrust / (2.0 * area)).sqrt();
        println!("h = {h}: disk area {area:.4}, disk-average induced {disk:.4} (theory {theory:.4}), wake {wake:.4} (theory {:.4})", 2.0 * theory);
        errors.push((
            (disk - theory).abs() / theory,
            (wake - 2.0 * theory).abs() / (2.0 * theory),
        ));
    }
    println!("relative errors {errors:?}");
    assert!(
        errors[1].0 < 0.05,
        "disk induced velocity off by {:.1} %",
        100.0 * errors[1].0
    );
    assert!(
        errors[1].1 < 0.10,
        "wake velocity off by {:.1} %",
        100.0 * errors[1].1
    );
    assert!(
        errors[1].0 < errors[0].0,
        "the finer grid is not closer: {errors:?}"
    );
}
