//! The built-in flow solver on its own: a uniform free stream stays uniform (the rotor cases
//! on the solver are in `flow_cases.rs`).

use vbm_case::flow::{Axis, CellForcing, FlowSettings, FlowSolver, Grid};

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
