//! The actuator line against the disk of the same rotor, its time staggering, and its force
//! kernel's totals on any mesh and partition (`docs/theory/actuator-line.md`).

mod common;

use std::sync::{Arc, Barrier, Mutex};

use common::{config, linear_airfoil, patch, polar_mesh, rel, rotor_json, scratch, uniform};
use serde_json::json;
use vbm::Model;

const RPM: f64 = 600.0;
const OMEGA: f64 = RPM * std::f64::consts::TAU / 60.0;

/// The test rotor (R 1 m, root 0.2 m, 3 blades, 600 rpm) with cyclic pitch and prescribed
/// coning and flapping, as a disk or (with `line`) an actuator line of 40 elements per blade.
fn rotor(dir: &std::path::Path, line: Option<serde_json::Value>) -> serde_json::Value {
    let foil = linear_airfoil(dir, "foil", 5.7, 0.011);
    let mut r = rotor_json(&foil, 0.05);
    patch(
        &mut r,
        json!({
            "pitch": {"collective_deg": 8.0, "cyclic_cos_deg": 1.5, "cyclic_sin_deg": -2.0},
            "flapping": {"coning_deg": 3.0, "cos_deg": -1.0, "sin_deg": 0.5},
            "tip_loss": {"model": "prandtl"}
        }),
    );
    if let Some(l) = line {
        patch(&mut r, json!({"actuator": "line", "line": l}));
    }
    r
}

/// A one-thread model of configuration `text` whose airfoils lie in `dir`.
fn model(text: &str, dir: &std::path::Path) -> Model {
    Model::from_json(text, dir, Some(1)).unwrap()
}

/// Thrust (along n = z) and shaft torque of `model`'s rotor averaged over `steps` steps of one
/// revolution on the frozen `velocity`, and the thrust of every step.
fn revolution_average(model: &mut Model, velocity: &[f64], steps: usize) -> (f64, f64, Vec<f64>) {
    let n = velocity.len() / 3;
    let mut source = vec![0.0; 3 * n];
    let dt = std::f64::consts::TAU / OMEGA / steps as f64;
    let (mut thrust, mut torque, mut history) = (0.0, 0.0, Vec::new());
    for _ in 0..steps {
        model.advance(dt).unwrap();
        model
            .compute_sources(velocity, None, &mut source, None)
            .unwrap();
        let loads = model.rotor_loads(0).unwrap();
        thrust += loads.thrust / steps as f64;
        torque += loads.torque / steps as f64;
        history.push(loads.thrust);
    }
    (thrust, torque, history)
}

/// The amplitude of harmonic `k` (per revolution) of `history`, one revolution in equal steps.
fn harmonic(history: &[f64], k: usize) -> f64 {
    let n = history.len() as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for (i, v) in history.iter().enumerate() {
        let a = std::f64::consts::TAU * k as f64 * (i as f64 + 0.5) / n;
        c += v * a.cos() * 2.0 / n;
        s += v * a.sin() * 2.0 / n;
    }
    c.hypot(s)
}

#[test]
fn on_a_frozen_uniform_flow_the_revolution_average_of_the_line_is_the_disk() {
    let dir = scratch("actuator_line");
    // A polar mesh whose rings sit at the line's 40 element stations: the disk's radial
    // quadrature is the line's, so the two differ only in how they average over the azimuth.
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 120, 1, 0.05);
    let n = volumes.len();
    // Climb with an edgewise component: loads vary round the azimuth.
    let velocity = uniform([6.0, -2.0, -4.0], n);
    let mut disk = model(&config(vec![rotor(&dir, None)]), &dir);
    disk.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    disk.compute_sources(&velocity, None, &mut source, None)
        .unwrap();
    let reference = disk.rotor_loads(0).unwrap();
    let line = json!({"points": 40, "tip_loss": true});
    let mut lines = model(&config(vec![rotor(&dir, Some(line))]), &dir);
    lines.set_cells(&centres, &volumes).unwrap();
    // 1° per step.
    let (thrust, torque, history) = revolution_average(&mut lines, &velocity, 360);
    println!(
        "disk: T {:.6} N, Q {:.6} N·m; line average: T {thrust:.6} N, Q {torque:.6} N·m",
        reference.thrust, reference.torque
    );
    assert!(reference.thrust > 40.0, "{}", reference.thrust);
    assert!(
        rel(thrust, reference.thrust) < 1e-4,
        "{thrust} vs {}",
        reference.thrust
    );
    assert!(
        rel(torque, reference.torque) < 1e-4,
        "{torque} vs {}",
        reference.torque
    );
    // In edgewise flow each blade's thrust varies once per revolution and more; the three
    // blades' sum keeps only the multiples of 3/rev (6/rev is 1.5e-7 of the mean here).
    let amplitudes: Vec<f64> = (1..=6).map(|k| harmonic(&history, k) / thrust).collect();
    println!("thrust harmonics 1–6/rev over the mean: {amplitudes:?}");
    for (k, a) in amplitudes.iter().enumerate().map(|(k, a)| (k + 1, *a)) {
        match k {
            3 => assert!(a > 5e-3, "{k}/rev: {a}"),
            6 => assert!(a < 1e-5, "{k}/rev: {a}"),
            _ => assert!(a < 1e-12, "{k}/rev: {a}"),
        }
    }
}

#[test]
fn a_line_needs_time_and_its_forces_add_up_to_its_loads() {
    let dir = scratch("actuator_line_time");
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 60, 3, 0.15);
    let n = volumes.len();
    let velocity = uniform([3.0, 1.0, -5.0], n);
    let mut m = model(
        &config(vec![rotor(&dir, Some(json!({"points": 25})))]),
        &dir,
    );
    m.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    let e = m
        .compute_sources(&velocity, None, &mut source, None)
        .unwrap_err();
    assert!(
        e.to_string().contains("actuator line") && e.to_string().contains("advance"),
        "{e}"
    );
    m.advance(1e-3).unwrap();
    m.compute_sources(&velocity, None, &mut source, None)
        .unwrap();
    // A second call without a step is refused too.
    assert!(m
        .compute_sources(&velocity, None, &mut source, None)
        .is_err());
    let loads = m.rotor_loads(0).unwrap();
    // The sources (per unit volume, on the fluid) add up to minus the force on the blades.
    let mut total = [0.0; 3];
    for c in 0..n {
        for k in 0..3 {
            total[k] -= source[3 * c + k] * volumes[c];
        }
    }
    let norm = loads.force.iter().map(|f| f * f).sum::<f64>().sqrt();
    for k in 0..3 {
        assert!(
            (total[k] - loads.force[k]).abs() < 1e-10 * norm,
            "{total:?} vs {:?}",
            loads.force
        );
    }
    // The element forces (the records' rows) add up to the rotor's force.
    let elements = m.cell_forces(0).unwrap();
    assert_eq!((elements.len(), m.records(0).unwrap().len()), (75, 75));
    let sum: nalgebra::Vector3<f64> = elements.iter().sum();
    assert!(
        (sum.z - loads.force[2]).abs() < 1e-12 * norm,
        "{sum} vs {:?}",
        loads.force
    );
    // The blades' root loads add up to the rotor's thrust and (without a hinge offset) torque.
    let (positions, blades) = m.line_elements(0).unwrap();
    assert_eq!((positions.len(), blades.len()), (75, 3));
    let thrust: f64 = blades.iter().map(|b| b.thrust).sum();
    let lag: f64 = blades.iter().map(|b| b.lag_moment).sum();
    assert!(
        rel(thrust, loads.thrust) < 1e-12,
        "{thrust} vs {}",
        loads.thrust
    );
    assert!(rel(lag, loads.torque) < 1e-12, "{lag} vs {}", loads.torque);
    // Blade 0 sits at the azimuth of the step's middle: Ω·dt/2 from x' (ccw about z).
    let psi = 0.5e-3 * OMEGA;
    let tip = positions[24];
    assert!((tip.y.atan2(tip.x) - psi).abs() < 1e-12, "{tip:?}");
    // Raised by its flapping β(ψ) at r − e = 0.984 m.
    let beta = (3.0 - psi.cos() + 0.5 * psi.sin()).to_radians();
    assert!((tip.z - 0.984 * beta.sin()).abs() < 1e-12, "{tip:?}");
}

/// Each cell's impulse Σ Δt·F over the steps that cover `angle` \[rad] of azimuth in `steps`
/// steps, on the frozen `velocity`.
fn impulses(
    (text, dir): (&str, &std::path::Path),
    mesh: &(Vec<f64>, Vec<f64>),
    velocity: &[f64],
    angle: f64,
    steps: usize,
) -> Vec<f64> {
    let mut m = model(text, dir);
    m.set_cells(&mesh.0, &mesh.1).unwrap();
    let n = mesh.1.len();
    let mut source = vec![0.0; 3 * n];
    let mut impulse = vec![0.0; 3 * n];
    let dt = angle / OMEGA / steps as f64;
    for _ in 0..steps {
        m.advance(dt).unwrap();
        m.compute_sources(velocity, None, &mut source, None)
            .unwrap();
        for (i, s) in impulse.iter_mut().zip(&source) {
            *i += dt * s;
        }
    }
    impulse
}

#[test]
fn forces_placed_at_the_middle_of_the_step_give_the_impulse_to_second_order_in_dt() {
    let dir = scratch("actuator_line_order");
    let mesh = polar_mesh(0.2, 1.0, 16, 48, 2, 0.1);
    let velocity = uniform([0.0, 0.0, -4.0], mesh.1.len());
    let text = config(vec![rotor(
        &dir,
        Some(json!({"points": 16, "epsilon": 0.12})),
    )]);
    // Over 24° of azimuth: the cells' impulses against 1/64 of the finest step.
    let angle = 24f64.to_radians();
    let exact = impulses((&text, &dir), &mesh, &velocity, angle, 256);
    let norm = |a: &[f64]| a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let errors: Vec<f64> = [4, 8, 16]
        .iter()
        .map(|&steps| {
            let i = impulses((&text, &dir), &mesh, &velocity, angle, steps);
            let diff: Vec<f64> = i.iter().zip(&exact).map(|(a, b)| a - b).collect();
            norm(&diff) / norm(&exact)
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("relative impulse errors at 6°, 3°, 1.5° per step: {errors:?}; orders {orders:?}");
    for order in orders {
        assert!((order - 2.0).abs() < 0.15, "{order}");
    }
}

/// A box mesh stretched geometrically away from the disk plane and the axis: n × n × m cells.
fn stretched_mesh() -> (Vec<f64>, Vec<f64>) {
    let edges = |count: usize, half: f64, ratio: f64| {
        // Symmetric about 0, cells growing by `ratio` outward.
        let mut widths: Vec<f64> = (0..count / 2).map(|i| ratio.powi(i as i32)).collect();
        let scale = half / widths.iter().sum::<f64>();
        widths.iter_mut().for_each(|w| *w *= scale);
        let mut e = vec![0.0];
        for w in &widths {
            e.push(e.last().unwrap() + w);
        }
        let mut all: Vec<f64> = e.iter().rev().map(|v| -v).collect();
        all.extend(&e[1..]);
        all
    };
    let (xy, z) = (edges(36, 1.6, 1.06), edges(14, 0.5, 1.2));
    let mut centres = Vec::new();
    let mut volumes = Vec::new();
    for k in 0..z.len() - 1 {
        for j in 0..xy.len() - 1 {
            for i in 0..xy.len() - 1 {
                let (dx, dy, dz) = (xy[i + 1] - xy[i], xy[j + 1] - xy[j], z[k + 1] - z[k]);
                centres.extend([xy[i] + 0.5 * dx, xy[j] + 0.5 * dy, z[k] + 0.5 * dz]);
                volumes.push(dx * dy * dz);
            }
        }
    }
    (centres, volumes)
}

/// Runs `rank` (0 or 1) of a two-rank host on threads, with a reducer that sums through shared
/// memory; returns what each rank's closure returns.
fn two_ranks<T: Send + 'static>(
    run: impl Fn(usize, vbm::Reducer) -> T + Send + Sync + 'static,
) -> Vec<T> {
    let shared = Arc::new((Mutex::new(Vec::<f64>::new()), Barrier::new(2)));
    let run = Arc::new(run);
    let handles: Vec<_> = (0..2)
        .map(|rank| {
            let (shared, run) = (shared.clone(), run.clone());
            std::thread::spawn(move || {
                let reducer: vbm::Reducer = Box::new(move |buffer: &mut [f64]| {
                    let (sum, barrier) = (&shared.0, &shared.1);
                    {
                        let mut s = sum.lock().unwrap();
                        if s.len() != buffer.len() {
                            *s = vec![0.0; buffer.len()];
                        }
                        for (a, b) in s.iter_mut().zip(buffer.iter()) {
                            *a += b;
                        }
                    }
                    barrier.wait();
                    buffer.copy_from_slice(&sum.lock().unwrap());
                    barrier.wait();
                    if rank == 0 {
                        sum.lock().unwrap().clear();
                    }
                    barrier.wait();
                    Ok(())
                });
                run(rank, reducer)
            })
        })
        .collect();
    handles.into_iter().map(|h| h.join().unwrap()).collect()
}

#[test]
fn the_kernel_spreads_exact_totals_on_a_stretched_mesh_and_across_a_partition() {
    let dir = scratch("actuator_line_partition");
    let text = config(vec![rotor(&dir, Some(json!({"points": 30})))]);
    let (centres, volumes) = stretched_mesh();
    let n = volumes.len();
    // A sheared flow, so that the kernel-averaged velocities depend on the cells read.
    let velocity: Vec<f64> = (0..n)
        .flat_map(|c| {
            let (x, y) = (centres[3 * c], centres[3 * c + 1]);
            [2.0 + 0.5 * y, 1.0 - 0.3 * x, -5.0 + 0.8 * x * y]
        })
        .collect();
    let steps = 7;
    let dt = 2.5f64.to_radians() / OMEGA;
    // Serial.
    let mut serial = model(&text, &dir);
    serial.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    for _ in 0..steps {
        serial.advance(dt).unwrap();
        serial
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let loads = serial.rotor_loads(0).unwrap();
    let force = nalgebra::Vector3::from(loads.force);
    let mut total = nalgebra::Vector3::zeros();
    for c in 0..n {
        total -= nalgebra::Vector3::new(source[3 * c], source[3 * c + 1], source[3 * c + 2])
            * volumes[c];
    }
    assert!(
        (total - force).norm() < 1e-11 * force.norm(),
        "{total} vs {force}"
    );
    // Two ranks: the cells split by a wavy plane through the disk, each rank in its own order.
    let owner: Vec<usize> = (0..n)
        .map(|c| (centres[3 * c] + 0.3 * (3.0 * centres[3 * c + 1]).sin() > 0.1) as usize)
        .collect();
    let (centres, volumes, velocity) = (Arc::new(centres), Arc::new(volumes), Arc::new(velocity));
    let owner = Arc::new(owner);
    let ranks = two_ranks(move |rank, reducer| {
        let cells: Vec<usize> = (0..n).filter(|&c| owner[c] == rank).rev().collect();
        let pick = |v: &[f64], per: usize| -> Vec<f64> {
            cells
                .iter()
                .flat_map(|&c| v[per * c..per * (c + 1)].to_vec())
                .collect()
        };
        let mut m = Model::from_json(&text, &dir, Some(1)).unwrap();
        m.set_reducer(Some(reducer));
        m.set_cells(&pick(&centres, 3), &pick(&volumes, 1)).unwrap();
        let u = pick(&velocity, 3);
        let mut s = vec![0.0; 3 * cells.len()];
        for _ in 0..steps {
            m.advance(dt).unwrap();
            m.compute_sources(&u, None, &mut s, None).unwrap();
        }
        (cells, s, m.rotor_loads(0).unwrap())
    });
    let mut parallel = vec![0.0; 3 * n];
    for (cells, s, rank_loads) in &ranks {
        let f = nalgebra::Vector3::from(rank_loads.force);
        assert!((f - force).norm() < 1e-12 * force.norm(), "{f} vs {force}");
        assert!(rel(rank_loads.torque, loads.torque) < 1e-12);
        for (i, &c) in cells.iter().enumerate() {
            parallel[3 * c..3 * c + 3].copy_from_slice(&s[3 * i..3 * i + 3]);
        }
    }
    let scale = source.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = parallel
        .iter()
        .zip(&source)
        .fold(0.0f64, |a, (p, s)| a.max((p - s).abs()));
    println!(
        "largest cell difference between 1 and 2 ranks: {:.2e} of the largest source",
        worst / scale
    );
    assert!(worst < 1e-12 * scale, "{worst} of {scale}");
}

#[test]
fn the_cell_reading_sees_the_velocity_at_the_element_and_the_kernel_average_reaches_past_it() {
    let dir = scratch("actuator_line_reading");
    // A slipstream: 5 m/s down inside r < 1 m, still air outside, on cells of 5 cm.
    let h = 0.05;
    let (mut centres, mut volumes, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..20 {
        for j in 0..60 {
            for i in 0..60 {
                let x = [
                    -1.5 + (i as f64 + 0.5) * h,
                    -1.5 + (j as f64 + 0.5) * h,
                    -0.5 + (k as f64 + 0.5) * h,
                ];
                centres.extend(x);
                volumes.push(h * h * h);
                let inside = x[0].hypot(x[1]) < 1.0;
                velocity.extend([0.0, 0.0, if inside { -5.0 } else { 0.0 }]);
            }
        }
    }
    // The inflow each element read, from its inflow angle: U_P = Ωr tan φ (no flapping).
    let inflow = |reading: &str| -> Vec<(f64, f64)> {
        let mut r = rotor(&dir, Some(json!({"points": 40, "velocity": reading})));
        patch(
            &mut r,
            json!({"flapping": {"coning_deg": 0.0, "cos_deg": 0.0, "sin_deg": 0.0}}),
        );
        let mut m = model(&config(vec![r]), &dir);
        m.set_cells(&centres, &volumes).unwrap();
        let mut source = vec![0.0; velocity.len()];
        m.advance(1e-4).unwrap();
        m.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        let records = m.records(0).unwrap();
        records[..40]
            .iter()
            .map(|e| (e.r, OMEGA * e.r * e.phi.tan()))
            .collect()
    };
    let (cell, kernel) = (inflow("cell"), inflow("kernel"));
    // Element 15 at r = 0.51 m, element 34 at r = 0.89 m: 0.11 m inside the slipstream's edge.
    for j in [15, 34] {
        println!(
            "r = {:.2} m: cell reads {:.4} m/s, kernel {:.4} m/s",
            cell[j].0, cell[j].1, kernel[j].1
        );
        assert!((cell[j].1 - 5.0).abs() < 1e-6, "{:?}", cell[j]);
    }
    assert!((kernel[15].1 - 5.0).abs() < 1e-9, "{:?}", kernel[15]);
    // The kernel (ε = 2h = 0.1 m, reaching 0.3 m) takes in the still air beyond r = 1 m.
    assert!(kernel[34].1 < 4.8, "{:?}", kernel[34]);
}

#[test]
fn a_line_restarted_from_its_saved_state_goes_on_bit_for_bit() {
    let dir = scratch("actuator_line_restart");
    // Two hinged blades, each its own flap equation, a trim on revolution averages and the
    // filtered correction: the blades' angles and rates, the trim's average so far and the
    // correction are saved too. Five steps
    // per revolution: the trim updates at steps 5 and 10, the state is saved after step 4.
    let mut hinged = rotor(&dir, Some(json!({"points": 12, "correction": "filtered"})));
    patch(
        &mut hinged,
        json!({"blades": 2, "flapping": {"model": "hinged", "lock_number": 6.0},
               "trim": {"mode": "thrust", "target": {"ct": 0.004}}}),
    );
    let text = config(vec![hinged]);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 8, 36, 2, 0.1);
    let velocity = uniform([2.0, 1.0, -4.0], volumes.len());
    let mut source = vec![0.0; velocity.len()];
    let step = |m: &mut Model, source: &mut [f64]| {
        m.advance(0.02).unwrap();
        m.compute_sources(&velocity, None, source, None).unwrap();
    };
    let mut straight = model(&text, &dir);
    straight.set_cells(&centres, &volumes).unwrap();
    let mut saved = String::new();
    for k in 0..10 {
        if k == 4 {
            saved = straight.save_state();
        }
        step(&mut straight, &mut source);
    }
    let mut restarted = model(&text, &dir);
    restarted.set_cells(&centres, &volumes).unwrap();
    restarted.restore_state(&saved).unwrap();
    let mut again = vec![0.0; velocity.len()];
    for _ in 4..10 {
        step(&mut restarted, &mut again);
    }
    assert_eq!(again, source);
    let (a, b) = (
        straight.line_elements(0).unwrap(),
        restarted.line_elements(0).unwrap(),
    );
    assert_eq!(a.0, b.0);
    assert!(
        saved.contains("azimuth_rad") && saved.contains("blade_flaps"),
        "{saved}"
    );
    let (a, b) = (
        straight.rotor_state(0).unwrap(),
        restarted.rotor_state(0).unwrap(),
    );
    assert_eq!(a.flapping, b.flapping);
    assert!(a.flapping.coning > 0.01, "{:?}", a.flapping);
}

/// Rotor `extra` as a disk (its flapping solved by the steady controller) and as an actuator
/// line of 40 elements per blade stepped six revolutions at 1° per step on the same frozen
/// edgewise flow: the multi-blade flapping and the thrust averaged over the last revolution,
/// the disk's and the line's.
fn flapping_against_the_disk(name: &str, extra: serde_json::Value) -> ([f64; 4], [f64; 4]) {
    let dir = scratch(name);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 120, 1, 0.05);
    let n = volumes.len();
    let velocity = uniform([8.0, 0.0, -3.0], n);
    let trim = json!({"trim": {"mode": "none", "update_frequency": 1, "relaxation": 1.0,
                               "tolerance": 1e-13, "max_step_deg": 5.0}});
    let mut disk_rotor = rotor(&dir, None);
    patch(&mut disk_rotor, extra.clone());
    patch(&mut disk_rotor, trim.clone());
    let mut disk = model(&config(vec![disk_rotor]), &dir);
    disk.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    for _ in 0..40 {
        disk.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let f = disk.rotor_state(0).unwrap().flapping;
    let reference = [f.coning, f.cos, f.sin, disk.rotor_loads(0).unwrap().thrust];
    let mut line_rotor = rotor(&dir, Some(json!({"points": 40, "tip_loss": true})));
    patch(&mut line_rotor, extra);
    patch(&mut line_rotor, trim);
    let mut lines = model(&config(vec![line_rotor]), &dir);
    lines.set_cells(&centres, &volumes).unwrap();
    let steps = 360;
    let dt = std::f64::consts::TAU / OMEGA / steps as f64;
    let mut average = [0.0; 4];
    for revolution in 0..6 {
        for _ in 0..steps {
            lines.advance(dt).unwrap();
            lines
                .compute_sources(&velocity, None, &mut source, None)
                .unwrap();
            if revolution == 5 {
                let f = lines.rotor_state(0).unwrap().flapping;
                let thrust = lines.rotor_loads(0).unwrap().thrust;
                for (a, v) in average.iter_mut().zip([f.coning, f.cos, f.sin, thrust]) {
                    *a += v / steps as f64;
                }
            }
        }
    }
    println!("{name}: disk β0, β1c, β1s [rad], T [N] {reference:?}; line {average:?}");
    (reference, average)
}

#[test]
fn hinged_blades_and_a_gimbal_on_lines_flap_as_the_disk_s_harmonic_balance() {
    // Each blade's own flap equation, stepped in time: over a revolution the three blades'
    // multi-blade coordinates average to the disk's harmonic balance (which keeps only the
    // mean and 1/rev of β), to the 2/rev and higher harmonics the balance leaves out.
    let hinged = json!({"flapping": {"model": "hinged", "lock_number": 6.0,
                                     "hinge_offset": 0.04, "spring": 400.0}});
    let gimbal = json!({"flapping": {"model": "gimbal", "lock_number": 6.0, "spring": 900.0,
                                     "precone_deg": 2.0, "coning_deg": 0.0}});
    for (name, extra) in [("line_hinged", hinged), ("line_gimbal", gimbal)] {
        let (disk, line) = flapping_against_the_disk(name, extra);
        assert!(
            disk[0].abs() > 0.02 && disk[1].abs().max(disk[2].abs()) > 5e-3,
            "{disk:?}"
        );
        for k in 0..3 {
            assert!(
                (disk[k] - line[k]).abs() < 1e-4,
                "{name} β{k}: line {} vs disk {}",
                line[k],
                disk[k]
            );
        }
        assert!(
            rel(line[3], disk[3]) < 2e-3,
            "{name}: T {} vs {}",
            line[3],
            disk[3]
        );
    }
}

#[test]
fn a_line_trims_on_its_revolution_averages_to_the_disk_s_angles() {
    // The same full trim (CT, CMx = CMy = 0) on the frozen edgewise flow: the disk converges
    // call by call, the line once per revolution on its averages (its Jacobian from its
    // elements at the trial angles, step by step, on the flows they read); the line's
    // average equals the disk at fixed angles, so their trimmed angles agree.
    let dir = scratch("actuator_line_trim");
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 120, 1, 0.05);
    let n = volumes.len();
    let velocity = uniform([6.0, -2.0, -4.0], n);
    let trim = json!({"trim": {"mode": "full", "target": {"ct": 0.006, "cmx": 0.0, "cmy": 0.0},
                               "tolerance": 1e-9, "relaxation": 1.0}});
    let mut disk_rotor = rotor(&dir, None);
    patch(&mut disk_rotor, trim.clone());
    let mut disk = model(&config(vec![disk_rotor]), &dir);
    disk.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    for _ in 0..60 {
        disk.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let pitch = |m: &Model| {
        let p = m.rotor_state(0).unwrap().pitch;
        [p.collective, p.cyclic_cos, p.cyclic_sin].map(f64::to_degrees)
    };
    let trimmed = pitch(&disk);
    assert!((disk.rotor_loads(0).unwrap().ct - 0.006).abs() < 1e-9);
    let mut line_rotor = rotor(&dir, Some(json!({"points": 40, "tip_loss": true})));
    patch(&mut line_rotor, trim);
    let mut lines = model(&config(vec![line_rotor]), &dir);
    lines.set_cells(&centres, &volumes).unwrap();
    let (mut ct, mut cmx, mut cmy) = (0.0, 0.0, 0.0);
    let mut updates = Vec::new();
    for revolution in 0..8 {
        let (thrust, _, _) = revolution_average(&mut lines, &velocity, 180);
        updates.push((revolution, pitch(&lines), thrust));
        if revolution == 7 {
            // The latest update's outputs: the average over the last revolution.
            let last = *lines.trim_history(0).unwrap().last().unwrap();
            (ct, cmx, cmy) = (last.ct, last.cmx, last.cmy);
        }
    }
    println!("disk angles {trimmed:?}; line: {updates:?}; last CT {ct}, CMx {cmx}, CMy {cmy}");
    let flown = pitch(&lines);
    for k in 0..3 {
        assert!(
            (flown[k] - trimmed[k]).abs() < 1e-6,
            "θ{k}: line {} vs disk {}",
            flown[k],
            trimmed[k]
        );
    }
    assert!((ct - 0.006).abs() < 1e-9 && cmx.abs() < 1e-9 && cmy.abs() < 1e-9);
    // One update per revolution: the first limited to the largest step (2° of collective),
    // the second on the averages of the first's angles lands (the loads are linear in the
    // pitch on a frozen flow with a linear airfoil), the rest confirm.
    assert_eq!(lines.trim_history(0).unwrap().len(), 8);
    assert!((updates[0].1[0] - 10.0).abs() < 1e-12, "{:?}", updates[0]);
}

#[test]
fn a_driven_line_settles_on_the_disk_s_speed() {
    // A motor supplying 4 N·m to a rotor that absorbs 4.38 N·m at 600 rpm: J Ω̇ = Q_motor −
    // Q_aero(Ω) slows it to where they balance. The line's speed over its last revolution
    // averages to the disk's settled speed (its 3/rev torque ripple makes it wobble about it).
    let dir = scratch("actuator_line_drive");
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 120, 1, 0.05);
    let n = volumes.len();
    let velocity = uniform([6.0, -2.0, -4.0], n);
    let drive = json!({"drive": {"inertia": 0.01, "shaft_torque": -4.0}});
    let speed = |m: &Model| m.rotor_state(0).unwrap().speed;
    let mut disk_rotor = rotor(&dir, None);
    patch(&mut disk_rotor, drive.clone());
    let mut disk = model(&config(vec![disk_rotor]), &dir);
    disk.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    let dt = std::f64::consts::TAU / OMEGA / 180.0;
    for _ in 0..2000 {
        disk.advance(dt).unwrap();
        disk.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let settled = speed(&disk);
    let torque = disk.rotor_loads(0).unwrap().torque;
    assert!((torque - 4.0).abs() < 1e-6, "{torque}");
    assert!(settled < 0.97 * OMEGA, "{settled}");
    let mut line_rotor = rotor(&dir, Some(json!({"points": 40, "tip_loss": true})));
    patch(&mut line_rotor, drive);
    let mut lines = model(&config(vec![line_rotor]), &dir);
    lines.set_cells(&centres, &volumes).unwrap();
    let (mut turned, mut time, mut torque) = (0.0, 0.0, 0.0);
    for step in 0..2000 {
        let before = speed(&lines);
        lines.advance(dt).unwrap();
        lines
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        if step >= 1000 {
            turned += 0.5 * dt * (before + speed(&lines));
            torque += lines.rotor_loads(0).unwrap().torque * dt;
            time += dt;
        }
    }
    let (mean, torque) = (turned / time, torque / time);
    println!("disk settles at {settled} rad/s; line's mean {mean} rad/s, torque {torque} N·m");
    assert!(rel(mean, settled) < 1e-4, "{mean} vs {settled}");
    assert!((torque - 4.0).abs() < 1e-3, "{torque}");
}

#[test]
fn the_filtered_correction_settles_on_the_downwash_its_own_loads_induce() {
    // Axial flow, frozen: each step's loads give the next step's correction, relaxed; it
    // settles where the correction is the one its own loads induce (the lifting line's fixed
    // point), with the most downwash at the tip, and lowers the thrust the wide kernel (ε = 2h
    // of the 0.05 m cells, 0.1 m, 1.25 chords) would leave too high.
    let dir = scratch("actuator_line_correction");
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 60, 3, 0.15);
    let n = volumes.len();
    let velocity = uniform([0.0, 0.0, -3.0], n);
    let run = |line: serde_json::Value| {
        let mut r = rotor(&dir, Some(line));
        patch(
            &mut r,
            json!({"pitch": {"cyclic_cos_deg": 0.0, "cyclic_sin_deg": 0.0},
                   "flapping": {"coning_deg": 0.0, "cos_deg": 0.0, "sin_deg": 0.0}}),
        );
        let mut m = model(&config(vec![r]), &dir);
        m.set_cells(&centres, &volumes).unwrap();
        let mut source = vec![0.0; 3 * n];
        let mut thrusts = Vec::new();
        for _ in 0..120 {
            m.advance(2e-3).unwrap();
            m.compute_sources(&velocity, None, &mut source, None)
                .unwrap();
            thrusts.push(m.rotor_loads(0).unwrap().thrust);
        }
        (m, thrusts)
    };
    let (_, plain) = run(json!({"points": 20}));
    let (corrected, thrusts) = run(json!({"points": 20, "correction": "filtered"}));
    let (last, before) = (thrusts[119], thrusts[118]);
    println!(
        "thrust without the correction {} N, with it {last} N",
        plain[119]
    );
    assert!(rel(last, before) < 1e-9, "{last} vs {before}");
    assert!(
        last < 0.97 * plain[119] && last > 0.7 * plain[119],
        "{last} vs {}",
        plain[119]
    );
    // The elements' readings carry the correction: along the blade normal (up, +z), the
    // tip element's the largest downwash; the root elements, at negative incidence in this
    // untwisted blade's steep inflow there, shed a root vortex of the other sense: upwash.
    let state = corrected.save_state();
    let saved: serde_json::Value = serde_json::from_str(&state).unwrap();
    let du: Vec<f64> = saved["rotors"][0]["line_correction"]
        .as_array()
        .unwrap()
        .iter()
        .take(20)
        .map(|v| v[2].as_f64().unwrap())
        .collect();
    let tip = du[19];
    assert!(tip < -0.5 && du.iter().all(|w| *w >= tip), "{du:?}");
    assert!(du[0] > 0.0, "{du:?}");
}

#[test]
fn hinged_lines_trim_to_thrust_and_flapping_targets_as_the_disk_does() {
    // CT and β1c = β1s = 0 on the frozen edgewise flow: the disk's steady controller solves
    // pitch and flapping together; the lines' blades flap on their own, and their controller,
    // once per revolution on the averages, steps the pitch with the joint Jacobian of the
    // trim and the flap equations (with the flapping frozen the cyclic would not move β1c,
    // β1s at all). Both land on the same angles.
    let dir = scratch("actuator_line_flap_trim");
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 120, 1, 0.05);
    let n = volumes.len();
    let velocity = uniform([8.0, 0.0, -3.0], n);
    let extra = json!({
        "flapping": {"model": "hinged", "lock_number": 6.0, "hinge_offset": 0.04,
                     "spring": 400.0},
        "trim": {"mode": "full", "relaxation": 1.0, "tolerance": 1e-10,
                 "update_frequency": 1,
                 "target": {"ct": 0.005, "beta_1c_deg": 0.0, "beta_1s_deg": 0.0}}
    });
    let pitch = |m: &Model| {
        let p = m.rotor_state(0).unwrap().pitch;
        [p.collective, p.cyclic_cos, p.cyclic_sin].map(f64::to_degrees)
    };
    let mut disk_rotor = rotor(&dir, None);
    patch(&mut disk_rotor, extra.clone());
    let mut disk = model(&config(vec![disk_rotor]), &dir);
    disk.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 3 * n];
    for _ in 0..80 {
        disk.compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let trimmed = pitch(&disk);
    let f = disk.rotor_state(0).unwrap().flapping;
    assert!(f.cos.abs() < 1e-9 && f.sin.abs() < 1e-9, "{f:?}");
    let mut line_rotor = rotor(&dir, Some(json!({"points": 40, "tip_loss": true})));
    patch(&mut line_rotor, extra);
    let mut lines = model(&config(vec![line_rotor]), &dir);
    lines.set_cells(&centres, &volumes).unwrap();
    for _ in 0..13 {
        revolution_average(&mut lines, &velocity, 180);
    }
    // The last revolution: the blades' multi-blade flapping averages to the targets.
    let (mut cos, mut sin) = (0.0, 0.0);
    let dt = std::f64::consts::TAU / OMEGA / 180.0;
    for _ in 0..180 {
        lines.advance(dt).unwrap();
        lines
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        let f = lines.rotor_state(0).unwrap().flapping;
        (cos, sin) = (cos + f.cos / 180.0, sin + f.sin / 180.0);
    }
    let flown = pitch(&lines);
    let history: Vec<_> = lines
        .trim_history(0)
        .unwrap()
        .iter()
        .map(|r| (r.ct, r.status))
        .collect();
    println!("disk {trimmed:?}; lines {flown:?}; history {history:?}");
    for k in 0..3 {
        assert!(
            (flown[k] - trimmed[k]).abs() < 5e-3,
            "θ{k}: lines {} vs disk {}",
            flown[k],
            trimmed[k]
        );
    }
    let ct = lines.trim_history(0).unwrap().last().unwrap().ct;
    assert!((ct - 0.005).abs() < 1e-7, "{ct}");
    println!("lines' flapping over the last revolution: β1c {cos:e}, β1s {sin:e} rad");
    assert!(cos.abs() < 1e-4 && sin.abs() < 1e-4, "{cos} {sin}");
}

#[test]
fn a_bad_correction_relaxation_names_its_key() {
    let dir = scratch("actuator_line_bad_relaxation");
    for bad in [0.0, 1.5] {
        let line = json!({"points": 10, "correction": "filtered", "correction_relaxation": bad});
        let text = config(vec![rotor(&dir, Some(line))]);
        let e = Model::from_json(&text, &dir, Some(1))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("line.correction_relaxation") && e.contains("(0, 1]"),
            "{e}"
        );
    }
    let unknown = json!({"points": 10, "correction": "sharp"});
    let e = Model::from_json(&config(vec![rotor(&dir, Some(unknown))]), &dir, Some(1))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("sharp") && e.contains("filtered"), "{e}");
}
