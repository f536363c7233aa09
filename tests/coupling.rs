//! How a disk meets the host's cells (`vbm::coupling`): the spread force keeps the total and
//! follows the kernel exactly, the velocity read at the plane is exact for a field linear along
//! the normal and the force read there is shared the same way, the sparse path still gives the
//! dense sources bit for bit, and a halo makes it partition-invariant.

mod common;

use common::*;
use serde_json::json;
use vbm::Model;

/// A Cartesian box of `side`² × `layers` cells of size h around a floating disk of radius 1 m
/// in the plane z = 0, the layers shifted by `shift` \[m] (0 with `layers` even: the plane lies
/// on cell faces): centres, volumes, boxes.
fn box_mesh(side: usize, layers: usize, shift: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let h = 2.4 / side as f64;
    let (mut centres, mut volumes, mut lo, mut hi) = (vec![], vec![], vec![], vec![]);
    for k in 0..layers {
        for j in 0..side {
            for i in 0..side {
                let min = [
                    -1.2 + i as f64 * h,
                    -1.2 + j as f64 * h,
                    (k as f64 - layers as f64 / 2.0) * h + shift,
                ];
                centres.extend(min.map(|x| x + 0.5 * h));
                lo.extend(min);
                hi.extend(min.map(|x| x + h));
                volumes.push(h * h * h);
            }
        }
    }
    (centres, volumes, lo, hi)
}

/// The rotor on the box mesh with the coupling `coupling`, evaluated once in the velocity
/// `velocity(x)`: the model and the dense sources; the implicit coefficients in `IMPLICIT`
/// of the thread (read with [`implicit_of_last`]).
fn evaluated(
    coupling: serde_json::Value,
    mesh: &(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
    velocity: impl Fn(&[f64]) -> [f64; 3],
) -> (Model, Vec<f64>) {
    // A folder per call: the tests run in parallel, and `scratch` empties its folder.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch(&format!("coupling_{call}"));
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"mode": "floating", "coupling": coupling, "blade": {"stations": [
            {"r_over_R": 0.2, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"},
            {"r_over_R": 1.0, "chord": 0.08, "twist_deg": -8.0, "airfoil": "foil"}]}}),
    );
    let mut model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
    let (centres, volumes, lo, hi) = mesh;
    model.set_cells(centres, volumes).unwrap();
    model.set_cell_boxes(lo, hi).unwrap();
    let u: Vec<f64> = centres.chunks(3).flat_map(&velocity).collect();
    let mut source = vec![0.0; centres.len()];
    let mut implicit = vec![0.0; volumes.len()];
    model
        .compute_sources(&u, None, &mut source, Some(&mut implicit))
        .unwrap();
    IMPLICIT.with(|i| *i.borrow_mut() = implicit);
    (model, source)
}

thread_local! {
    static IMPLICIT: std::cell::RefCell<Vec<f64>> = Default::default();
}

/// The implicit coefficients of the last [`evaluated`] call on this thread.
fn implicit_of_last() -> Vec<f64> {
    IMPLICIT.with(|i| i.borrow().clone())
}

/// Σ S_z V over the cells whose centre lies at height `z` (one layer of the box mesh).
fn axial_in_layer(source: &[f64], centres: &[f64], volumes: &[f64], z: f64) -> f64 {
    (0..volumes.len())
        .filter(|&c| (centres[3 * c + 2] - z).abs() < 1e-9)
        .map(|c| source[3 * c + 2] * volumes[c])
        .sum()
}

/// Asserts that the layer at height `z` carries `share` of the axial force `force_z` (its source
/// −share × force_z), for each (z, share), to `tolerance` relative.
fn assert_layer_shares(
    source: &[f64],
    (centres, volumes): (&[f64], &[f64]),
    force_z: f64,
    shares: &[(f64, f64)],
    tolerance: f64,
) {
    for &(z, share) in shares {
        let got = axial_in_layer(source, centres, volumes, z);
        assert!(
            (got + share * force_z).abs() < tolerance * force_z.abs(),
            "z {z}: {got} vs {}",
            -share * force_z
        );
    }
}

/// Σ S V over the cells, and the first moment Σ S_z V z along the normal.
fn totals(source: &[f64], centres: &[f64], volumes: &[f64]) -> ([f64; 3], f64) {
    let mut sum = [0.0; 3];
    let mut moment = 0.0;
    for (c, v) in volumes.iter().enumerate() {
        for k in 0..3 {
            sum[k] += source[3 * c + k] * v;
        }
        moment += source[3 * c + 2] * v * centres[3 * c + 2];
    }
    (sum, moment)
}

#[test]
fn the_spread_force_keeps_the_total_and_follows_the_kernel() {
    let mesh = box_mesh(24, 6, 0.0);
    let flow = |_: &[f64]| [0.3, -0.2, -2.0];
    let (single, alone) = evaluated(json!({"spread_cells": 0, "velocity": "cell"}), &mesh, flow);
    let alone_implicit = implicit_of_last();
    let (spread, wide) = evaluated(json!({"spread_cells": 2, "velocity": "cell"}), &mesh, flow);
    let wide_implicit = implicit_of_last();
    let (centres, volumes, ..) = &mesh;
    // The same blade elements at the same velocities: the same forces, the same total source.
    let force = single.rotor_state(0).unwrap().loads.force;
    assert_eq!(force, spread.rotor_state(0).unwrap().loads.force);
    let (a, _) = totals(&alone, centres, volumes);
    let (b, moment) = totals(&wide, centres, volumes);
    for k in 0..3 {
        assert!(
            (a[k] + force[k]).abs() < 1e-12 * force[2].abs(),
            "{a:?} {force:?}"
        );
        assert!(
            (b[k] + force[k]).abs() < 1e-12 * force[2].abs(),
            "{b:?} {force:?}"
        );
    }
    // The implicit coefficient follows the force: Σ a V is unchanged (and a ≤ 0 everywhere).
    let damping = |a: &[f64]| a.iter().zip(volumes).map(|(a, v)| a * v).sum::<f64>();
    let (d0, d2) = (damping(&alone_implicit), damping(&wide_implicit));
    assert!(d0 < 0.0 && (d2 - d0).abs() < 1e-12 * d0.abs(), "{d0} {d2}");
    assert!(wide_implicit.iter().all(|&a| a <= 0.0));
    let loaded = |a: &[f64]| a.iter().filter(|&&a| a < 0.0).count();
    assert!(loaded(&wide_implicit) >= 3 * loaded(&alone_implicit));
    // The plane lies on faces: the disk cells sit on one side at d = ±h/2, and the kernel
    // cos²(πd/(2·2h)) puts 0.4268 of each force in the cells at ±h/2 and 0.0732 in those at
    // ±3h/2, a symmetric spread (no first moment along the normal); the unspread force sits
    // half a cell off the plane.
    let h = 0.1;
    let (w1, w3) = (
        (std::f64::consts::PI / 8.0).cos().powi(2),
        (3.0 * std::f64::consts::PI / 8.0).cos().powi(2),
    );
    let (w1, w3) = (w1 / (2.0 * (w1 + w3)), w3 / (2.0 * (w1 + w3)));
    assert!((w1 - 0.4268).abs() < 1e-4 && (w3 - 0.0732).abs() < 1e-4);
    assert!(moment.abs() < 1e-12 * force[2].abs() * h, "{moment}");
    let (_, single_moment) = totals(&alone, centres, volumes);
    assert!((single_moment.abs() - (0.5 * h * force[2]).abs()).abs() < 1e-9 * force[2].abs());
    let shares = [
        (-0.5 * h, w1),
        (0.5 * h, w1),
        (-1.5 * h, w3),
        (1.5 * h, w3),
        (2.5 * h, 0.0),
    ];
    assert_layer_shares(&wide, (centres, volumes), force[2], &shares, 1e-9);
}

#[test]
fn the_velocity_read_at_the_plane_is_exact_for_a_linear_field() {
    // The plane a quarter cell above a face: the disk cells' centres at z = −h/4, the cells
    // above at 3h/4; the plane's velocity is 3/4 of the one and 1/4 of the other.
    let mesh = box_mesh(24, 4, 0.025);
    // Air through the disk at 2 m/s + 3 /s × z: 2 m/s at the plane, 1.925 m/s at the disk
    // cells' centres.
    let flow = |x: &[f64]| [0.0, 0.0, -(2.0 + 3.0 * x[2])];
    let (cell, _) = evaluated(json!({"velocity": "cell"}), &mesh, flow);
    let (plane, _) = evaluated(json!({"velocity": "plane"}), &mesh, flow);
    let (centres, volumes, ..) = &mesh;
    let side = centres[3 * cell.disk(0).unwrap().cells()[0].cell + 2];
    assert!((side + 0.025).abs() < 1e-12, "{side}");
    let inflow = |m: &Model| m.rotor_state(0).unwrap().loads.inflow;
    assert!(
        (inflow(&cell) - (2.0 + 3.0 * side)).abs() < 1e-12,
        "{}",
        inflow(&cell)
    );
    assert!((inflow(&plane) - 2.0).abs() < 1e-12, "{}", inflow(&plane));
    // A NaN in a cell read only for the plane (above it, not a disk cell) names that cell.
    let mut model = plane;
    let mut u: Vec<f64> = centres.chunks(3).flat_map(flow).collect();
    let r = |c: usize| centres[3 * c].hypot(centres[3 * c + 1]);
    let above = (0..volumes.len())
        .find(|&c| (centres[3 * c + 2] - 0.075).abs() < 1e-9 && r(c) > 0.3 && r(c) < 0.9)
        .unwrap();
    u[3 * above] = f64::NAN;
    let mut source = vec![7.0; centres.len()];
    let err = model
        .compute_sources(&u, None, &mut source, None)
        .unwrap_err()
        .to_string();
    assert!(err.contains(&format!("velocity of cell {above} ")), "{err}");
    assert!(source.iter().all(|&s| s == 7.0));
}

/// Read around its disk cell, a blade element sees the mean of the cells upstream and
/// downstream of it, interpolated to the cell's centre: exact for a field linear along the
/// normal, and half of a jump that an upwind host puts in the loaded cell and below it (the
/// swirl behind a thin disk: momentum theory's a' at the disk is half its wake value). Its
/// force stays in the disk cell.
#[test]
fn the_velocity_read_around_the_cell_is_linear_and_halves_a_jump() {
    // The plane a quarter cell above a face: disk cells at z = −h/4, their neighbours at 3h/4
    // and −5h/4.
    let mesh = box_mesh(24, 4, 0.025);
    let (centres, volumes, ..) = &mesh;
    let state = |m: &Model| m.rotor_state(0).unwrap().loads;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * b.abs();
    let linear = |x: &[f64]| [0.5 + 2.0 * x[2], -0.3 * x[2], -(2.0 + 3.0 * x[2])];
    let (around, source) = evaluated(json!({"velocity": "around"}), &mesh, linear);
    let (cell, _) = evaluated(json!({"velocity": "cell"}), &mesh, linear);
    let (a, c) = (state(&around), state(&cell));
    assert!(
        (a.inflow - (2.0 - 3.0 * 0.025)).abs() < 1e-12,
        "{}",
        a.inflow
    );
    assert!(
        close(a.thrust, c.thrust) && close(a.torque, c.torque),
        "{a:?} {c:?}"
    );
    assert_layer_shares(
        &source,
        (centres, volumes),
        a.force[2],
        &[(-0.025, 1.0)],
        1e-12,
    );
    // 0 in-plane and 2 m/s down entering, 0.8 m/s in-plane and 3 m/s down in the loaded layer
    // and below it: read as 0.4 and 2.5 m/s, where the cell reads 0.8 and 3.
    let jump = |x: &[f64]| {
        if x[2] < 0.0 {
            [0.8, 0.0, -3.0]
        } else {
            [0.0, 0.0, -2.0]
        }
    };
    let (around, _) = evaluated(json!({"velocity": "around"}), &mesh, jump);
    let (mean, _) = evaluated(json!({"velocity": "cell"}), &mesh, |_| [0.4, 0.0, -2.5]);
    let (leaving, _) = evaluated(json!({"velocity": "cell"}), &mesh, jump);
    let (a, m, l) = (state(&around), state(&mean), state(&leaving));
    assert!((a.inflow - 2.5).abs() < 1e-12, "{}", a.inflow);
    assert!(
        close(a.thrust, m.thrust) && close(a.torque, m.torque),
        "{a:?} {m:?}"
    );
    assert!((l.inflow - 3.0).abs() < 1e-12, "{}", l.inflow);
}

/// Read at the plane, each blade element also loads the plane: its force is shared by the two
/// cells it reads, with the same weights, so that it acts on the disk plane wherever the plane
/// cuts the cells (a quarter cell above a face here: 3/4 in the disk cells, 1/4 above).
#[test]
fn the_force_at_the_plane_is_shared_like_the_velocity() {
    let mesh = box_mesh(24, 4, 0.025);
    let flow = |x: &[f64]| [0.1, -0.2, -(2.0 + 3.0 * x[2])];
    let (model, source) = evaluated(json!({"velocity": "plane"}), &mesh, flow);
    let (centres, volumes, ..) = &mesh;
    let force = model.rotor_state(0).unwrap().loads.force;
    let (sum, moment) = totals(&source, centres, volumes);
    for k in 0..3 {
        assert!(
            (sum[k] + force[k]).abs() < 1e-12 * force[2].abs(),
            "{sum:?} {force:?}"
        );
    }
    // No first moment about the plane z = 0: the force acts on it.
    assert!(moment.abs() < 1e-12 * force[2].abs(), "{moment}");
    let shares = [(-0.025, 0.75), (0.075, 0.25), (-0.125, 0.0), (0.175, 0.0)];
    assert_layer_shares(&source, (centres, volumes), force[2], &shares, 1e-12);
}

/// A disk that crosses a cell face moves its force continuously at the plane, and by a whole
/// cell at the cells: with the mesh 1e-9 m below and above the plane, the force's centroid
/// along the normal (Σ S_z V z / Σ S_z V) and the thrust stay put at the plane; read and loaded
/// at the cells, the centroid jumps by one h (the cut cells jump from one layer to the next)
/// and the thrust with it (the velocity read moves by h through the accelerating flow).
#[test]
fn the_force_at_the_plane_moves_continuously_through_a_face() {
    let flow = |x: &[f64]| [0.0, 0.0, -(2.0 + 3.0 * x[2])];
    let h = 0.1;
    let located = |velocity: &str, shift: f64| {
        let mesh = box_mesh(24, 4, shift);
        let (model, source) = evaluated(json!({"velocity": velocity}), &mesh, flow);
        let (sum, moment) = totals(&source, &mesh.0, &mesh.1);
        (moment / sum[2], model.rotor_state(0).unwrap().loads.thrust)
    };
    for (velocity, jump) in [("plane", 0.0), ("cell", 1.0)] {
        let (centroid_up, thrust_up) = located(velocity, 1e-9);
        let (centroid_down, thrust_down) = located(velocity, -1e-9);
        let moved = (centroid_up - centroid_down) / h;
        assert!(
            (moved.abs() - jump).abs() < 1e-6,
            "{velocity}: the force moved by {moved} cells"
        );
        let change = (thrust_up - thrust_down).abs() / thrust_up;
        assert_eq!(
            change < 1e-6,
            velocity == "plane",
            "{velocity}: thrust changed by {change}"
        );
    }
}

/// A disk cell with no host cell across the plane (here a mesh one layer thick) reads at its
/// centre, and the rotor's warning counts them and names the fix; with the cells on both sides
/// there is no warning.
#[test]
fn disk_cells_that_cannot_read_at_the_plane_are_warned() {
    let flow = |_: &[f64]| [0.0, 0.0, -2.0];
    let (thin, _) = evaluated(json!({"velocity": "plane"}), &box_mesh(24, 1, 0.0), flow);
    let located = thin.disk(0).unwrap().cells().len();
    let warnings = thin.warnings().join("\n");
    assert!(
        warnings.contains(&format!(
            "{located} of its {located} disk cells read the velocity at their centre"
        )) && warnings.contains("set_halo_cells"),
        "{warnings}"
    );
    let (thick, _) = evaluated(json!({"velocity": "plane"}), &box_mesh(24, 4, 0.0), flow);
    assert!(thick.warnings().is_empty(), "{:?}", thick.warnings());
}

#[test]
fn the_sparse_path_covers_every_cell_read_or_loaded() {
    let mesh = box_mesh(24, 6, 0.0);
    let flow = |x: &[f64]| [0.2 * x[1], -0.1, -(2.0 + x[0] * x[0])];
    let (mut dense, source) = evaluated(
        json!({"spread_cells": 2.5, "velocity": "plane"}),
        &mesh,
        flow,
    );
    let (centres, volumes, ..) = &mesh;
    let cells = dense.disk_cells().to_vec();
    let located = dense.disk(0).unwrap().cells().len();
    assert!(cells.len() > 2 * located, "{} of {located}", cells.len());
    let u: Vec<f64> = centres.chunks(3).flat_map(flow).collect();
    let sparse_u: Vec<f64> = cells
        .iter()
        .flat_map(|&c| u[3 * c..3 * c + 3].to_vec())
        .collect();
    let mut sparse = vec![0.0; 3 * cells.len()];
    dense
        .compute_sources_sparse(&cells, &sparse_u, None, &mut sparse, None)
        .unwrap();
    for (i, &c) in cells.iter().enumerate() {
        assert_eq!(sparse[3 * i..3 * i + 3], source[3 * c..3 * c + 3]);
    }
    let outside = (0..volumes.len()).filter(|c| cells.binary_search(c).is_err());
    assert!(outside.clone().count() > 0);
    assert!(outside
        .into_iter()
        .all(|c| source[3 * c..3 * c + 3] == [0.0; 3]));
}

/// Split a mesh between two "ranks" whose border runs through the disk plane (each owns the
/// cells of two diagonal quadrants in x and z): each rank's blade elements read across the
/// plane (or around their cells) from cells the other rank owns. Registered as a halo, those
/// cells make the read partition-invariant: every owned cell gets the one-rank source. Without
/// the halo the cells whose partner is missing fall back to their own velocity, and the
/// sources differ.
#[test]
fn a_halo_makes_the_plane_read_partition_invariant() {
    for velocity in ["plane", "around"] {
        halo_makes_the_read_partition_invariant(json!({ "velocity": velocity }));
    }
}

fn halo_makes_the_read_partition_invariant(plane: serde_json::Value) {
    let mesh = box_mesh(24, 6, 0.025);
    let (centres, volumes, lo, hi) = &mesh;
    // Curved along the normal, so that reading around a cell differs from reading at it.
    let flow = |x: &[f64]| {
        [
            0.1 * x[2] + 20.0 * x[2] * x[2],
            0.2,
            -(2.0 + 3.0 * x[2] + 20.0 * x[2] * x[2] + 0.5 * x[0]),
        ]
    };
    let (_, whole) = evaluated(plane.clone(), &mesh, flow);
    let owner = |c: usize| ((centres[3 * c] < 0.0) ^ (centres[3 * c + 2] < 0.0)) as usize;
    let pick = |cells: &[usize], values: &[f64], per: usize| -> Vec<f64> {
        cells
            .iter()
            .flat_map(|&c| values[per * c..per * c + per].to_vec())
            .collect()
    };
    let n = volumes.len();
    let mut worst = [0.0f64; 2];
    for rank in 0..2 {
        let owned: Vec<usize> = (0..n).filter(|&c| owner(c) == rank).collect();
        let halo: Vec<usize> = (0..n)
            .filter(|&c| owner(c) != rank && centres[3 * c + 2].abs() < 0.2)
            .collect();
        for with_halo in [true, false] {
            let mut cells = owned.clone();
            if with_halo {
                cells.extend(&halo);
            }
            let dir = scratch("coupling_halo");
            let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
            let mut rotor = rotor_json(&foil, 0.1);
            patch(&mut rotor, json!({"mode": "floating", "coupling": plane}));
            rotor["blade"]["stations"][1]["twist_deg"] = json!(-8.0);
            let mut model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
            model
                .set_cells(&pick(&cells, centres, 3), &pick(&cells, volumes, 1))
                .unwrap();
            model
                .set_cell_boxes(&pick(&cells, lo, 3), &pick(&cells, hi, 3))
                .unwrap();
            if with_halo {
                model.set_halo_cells(halo.len()).unwrap();
            }
            let u: Vec<f64> = cells
                .iter()
                .flat_map(|&c| flow(&centres[3 * c..3 * c + 3]))
                .collect();
            let mut source = vec![0.0; 3 * cells.len()];
            model.compute_sources(&u, None, &mut source, None).unwrap();
            let scale = whole.iter().fold(0.0f64, |m, s| m.max(s.abs()));
            let differs = owned
                .iter()
                .enumerate()
                .flat_map(|(i, &c)| (0..3).map(move |k| (i, c, k)))
                .map(|(i, c, k)| (source[3 * i + k] - whole[3 * c + k]).abs() / scale)
                .fold(0.0, f64::max);
            worst[with_halo as usize] = worst[with_halo as usize].max(differs);
            // A halo cell is never loaded.
            if with_halo {
                assert!(source[3 * owned.len()..].iter().all(|&s| s == 0.0));
            }
        }
    }
    assert!(worst[1] < 1e-14, "{plane}, with the halo: {}", worst[1]);
    assert!(
        worst[0] > 1e-3,
        "{plane}: without the halo the sources should differ: {}",
        worst[0]
    );
}
