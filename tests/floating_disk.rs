//! Floating disks (docs/theory/floating-disk.md): exact disk areas on box, perturbed-hexahedron and tetrahedral
//! meshes; partial cells at the tip and root; coverage; moving disks; loads against the
//! embedded disk and between meshes.

mod common;

use std::f64::consts::PI;

use common::*;
use proptest::prelude::*;
use serde_json::json;
use vbm::Model;

/// A floating rotor of radius 1, root 0.2, at `centre`, turned by `pitch`/`bank` [deg].
fn floating_rotor(foil: &str, centre: [f64; 3], pitch: f64, bank: f64) -> serde_json::Value {
    let mut r = rotor_json(foil, 0.1);
    r.as_object_mut().unwrap().remove("thickness");
    patch(
        &mut r,
        json!({"mode": "floating", "centre": centre, "pitch_deg": pitch, "bank_deg": bank}),
    );
    r
}

/// Nodes of a structured grid over [lo, hi]³ with `n` cells per side, each node moved by up to
/// `jitter` × spacing (boundary nodes stay on the boundary planes).
fn grid_nodes(lo: f64, hi: f64, n: usize, jitter: f64, seed: u64) -> Vec<[f64; 3]> {
    let h = (hi - lo) / n as f64;
    let mut state = seed;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut nodes = Vec::with_capacity((n + 1).pow(3));
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                let mut p = [lo + i as f64 * h, lo + j as f64 * h, lo + k as f64 * h];
                for (axis, idx) in [i, j, k].into_iter().enumerate() {
                    if idx > 0 && idx < n {
                        p[axis] += 2.0 * jitter * h * rand();
                    }
                }
                nodes.push(p);
            }
        }
    }
    nodes
}

struct Polyhedra {
    cell_faces: Vec<usize>,
    face_nodes: Vec<usize>,
    nodes: Vec<usize>,
    vertices: Vec<f64>,
    centres: Vec<f64>,
    volumes: Vec<f64>,
}

/// Hexahedral cells (6 quads each) of the grid, or each hexahedron split into the 6 tetrahedra
/// around its main diagonal (a conforming tetrahedral mesh).
fn polyhedra(points: &[[f64; 3]], n: usize, tets: bool) -> Polyhedra {
    let id = |i: usize, j: usize, k: usize| i + (n + 1) * (j + (n + 1) * k);
    let mut out = Polyhedra {
        cell_faces: vec![0],
        face_nodes: vec![0],
        nodes: vec![],
        vertices: points.iter().flatten().copied().collect(),
        centres: vec![],
        volumes: vec![],
    };
    let push_cell = |faces: &[Vec<usize>], corners: &[usize], out: &mut Polyhedra| {
        for f in faces {
            out.nodes.extend(f);
            out.face_nodes.push(out.nodes.len());
        }
        out.cell_faces.push(out.face_nodes.len() - 1);
        let c = corners.iter().fold([0.0; 3], |a, &v| {
            [
                a[0] + points[v][0],
                a[1] + points[v][1],
                a[2] + points[v][2],
            ]
        });
        let m = corners.len() as f64;
        out.centres.extend([c[0] / m, c[1] / m, c[2] / m]);
        out.volumes.push(1e-3); // volumes do not enter the disk areas
    };
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let v = |a: usize, b: usize, c: usize| id(i + a, j + b, k + c);
                if tets {
                    let (v0, v7) = (v(0, 0, 0), v(1, 1, 1));
                    let paths = [
                        [v(1, 0, 0), v(1, 1, 0)],
                        [v(1, 0, 0), v(1, 0, 1)],
                        [v(0, 1, 0), v(1, 1, 0)],
                        [v(0, 1, 0), v(0, 1, 1)],
                        [v(0, 0, 1), v(1, 0, 1)],
                        [v(0, 0, 1), v(0, 1, 1)],
                    ];
                    for [a, b] in paths {
                        let t = [v0, a, b, v7];
                        let faces = vec![
                            vec![t[0], t[1], t[2]],
                            vec![t[0], t[1], t[3]],
                            vec![t[0], t[2], t[3]],
                            vec![t[1], t[2], t[3]],
                        ];
                        push_cell(&faces, &t, &mut out);
                    }
                } else {
                    let c = [
                        v(0, 0, 0),
                        v(1, 0, 0),
                        v(1, 1, 0),
                        v(0, 1, 0),
                        v(0, 0, 1),
                        v(1, 0, 1),
                        v(1, 1, 1),
                        v(0, 1, 1),
                    ];
                    let faces = vec![
                        vec![c[0], c[3], c[2], c[1]],
                        vec![c[4], c[5], c[6], c[7]],
                        vec![c[0], c[1], c[5], c[4]],
                        vec![c[1], c[2], c[6], c[5]],
                        vec![c[2], c[3], c[7], c[6]],
                        vec![c[3], c[0], c[4], c[7]],
                    ];
                    push_cell(&faces, &c, &mut out);
                }
            }
        }
    }
    out
}

/// Box cells of a uniform grid over [lo, hi]³: (centres, volumes, min, max).
fn box_mesh(lo: [f64; 3], hi: [f64; 3], n: [usize; 3]) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let h: [f64; 3] = std::array::from_fn(|a| (hi[a] - lo[a]) / n[a] as f64);
    let (mut c, mut v, mut mn, mut mx) = (vec![], vec![], vec![], vec![]);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                // Neighbours share their face coordinates exactly, as in a real mesh.
                let a = [
                    lo[0] + i as f64 * h[0],
                    lo[1] + j as f64 * h[1],
                    lo[2] + k as f64 * h[2],
                ];
                let b = [
                    lo[0] + (i + 1) as f64 * h[0],
                    lo[1] + (j + 1) as f64 * h[1],
                    lo[2] + (k + 1) as f64 * h[2],
                ];
                mn.extend(a);
                mx.extend(b);
                c.extend([
                    0.5 * (a[0] + b[0]),
                    0.5 * (a[1] + b[1]),
                    0.5 * (a[2] + b[2]),
                ]);
                v.push(h[0] * h[1] * h[2]);
            }
        }
    }
    (c, v, mn, mx)
}

/// A model of one floating rotor (see `floating_rotor`) on `threads` threads.
fn floating_model(
    dir: &std::path::Path,
    foil: &str,
    centre: [f64; 3],
    pitch: f64,
    bank: f64,
    threads: usize,
) -> Model {
    Model::from_json(
        &config(vec![floating_rotor(foil, centre, pitch, bank)]),
        dir,
        Some(threads),
    )
    .unwrap()
}

const ANNULUS: f64 = PI * (1.0 - 0.04);

fn located_area(m: &Model) -> f64 {
    m.disk(0).unwrap().coverage().unwrap().area
}

#[test]
fn disk_areas_sum_to_the_annulus_on_a_tilted_offset_disk_in_a_box_mesh() {
    let dir = scratch("float_box");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = Model::from_json(
        &config(vec![floating_rotor(
            &foil,
            [0.137, -0.071, 0.043],
            23.0,
            -11.0,
        )]),
        &dir,
        Some(2),
    )
    .unwrap();
    let (c, v, mn, mx) = box_mesh([-1.5; 3], [1.5; 3], [30, 30, 30]);
    m.set_cells(&c, &v).unwrap();
    m.set_cell_boxes(&mn, &mx).unwrap();
    let area = located_area(&m);
    assert!(
        rel(area, ANNULUS) < 1e-9,
        "Σ ΔS = {area}, annulus {ANNULUS}"
    );
    assert!(m.warnings().is_empty(), "{:?}", m.warnings());
    // The same disk exactly on a grid plane (z = 0 is a node plane of a 30-cell grid over
    // [-1.5, 1.5]): every section belongs to exactly one of the two cells sharing the face.
    let mut flat = floating_model(&dir, &foil, [0.0, 0.0, 0.0], 0.0, 0.0, 2);
    flat.set_cells(&c, &v).unwrap();
    flat.set_cell_boxes(&mn, &mx).unwrap();
    assert!(
        rel(located_area(&flat), ANNULUS) < 1e-9,
        "{}",
        located_area(&flat)
    );
    // Boxes as some hosts compute them, centre ± h/2 with the centres lo + (k + ½)h: the two
    // layers either side of z = 0 then overlap by round-off (7e-18 m here) and both take the
    // disk. The areas are exact, so more than the annulus means overlapping cells: a warning
    // that says so and how to make the boxes.
    let h = 0.1;
    let (mut centres, mut lower, mut upper) = (vec![], vec![], vec![]);
    for k in 0..4 {
        for j in 0..30 {
            for i in 0..30 {
                let c = [
                    -1.5 + (i as f64 + 0.5) * h,
                    -1.5 + (j as f64 + 0.5) * h,
                    -0.2 + (k as f64 + 0.5) * h,
                ];
                centres.extend(c);
                lower.extend(c.map(|x| x - 0.5 * h));
                upper.extend(c.map(|x| x + 0.5 * h));
            }
        }
    }
    let mut rounded = floating_model(&dir, &foil, [0.0, 0.0, 0.0], 0.0, 0.0, 2);
    rounded.set_cells(&centres, &vec![h * h * h; 3600]).unwrap();
    rounded.set_cell_boxes(&lower, &upper).unwrap();
    assert!(
        rel(located_area(&rounded), 2.0 * ANNULUS) < 1e-9,
        "{}",
        located_area(&rounded)
    );
    let warnings = rounded.warnings();
    assert!(
        warnings.len() == 1
            && warnings[0].contains("200.000000% of the disk area")
            && warnings[0].contains("from its vertices"),
        "{warnings:?}"
    );
}

#[test]
fn disk_areas_sum_to_the_annulus_on_perturbed_hexahedra_and_on_tetrahedra() {
    let dir = scratch("float_poly");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let n = 14;
    let points = grid_nodes(-1.4, 1.4, n, 0.2, 0x1234_5678_9abc_def1);
    for tets in [false, true] {
        let mesh = polyhedra(&points, n, tets);
        let mut m = Model::from_json(
            &config(vec![floating_rotor(
                &foil,
                [0.05, 0.11, -0.07],
                -31.0,
                17.0,
            )]),
            &dir,
            Some(2),
        )
        .unwrap();
        m.set_cells(&mesh.centres, &mesh.volumes).unwrap();
        m.set_cell_polyhedra(
            &mesh.cell_faces,
            &mesh.face_nodes,
            &mesh.nodes,
            &mesh.vertices,
        )
        .unwrap();
        let area = located_area(&m);
        assert!(
            rel(area, ANNULUS) < 1e-9,
            "tets = {tets}: Σ ΔS = {area}, annulus {ANNULUS}"
        );
        assert!(m.disk(0).unwrap().coverage().unwrap().cells > 100);
    }
}

#[test]
fn cells_straddling_the_tip_and_root_get_the_exact_partial_area() {
    // A disk of radius R = 1, root 0.2, in the plane z = 0, and two box cells:
    //  - [0.9, 1.1] × [−0.1, 0.1]: inside the tip circle lies ∫_{−b}^{b} (√(R² − y²) − 0.9) dy
    //    = b√(R² − b²) + R² asin(b/R) − 2b·0.9 with b = 0.1 (the circle leaves through the
    //    cell's right side nowhere: √(R² − b²) = 0.99499 > 0.9 and R < 1.1);
    //  - [0.15, 0.25] × [−0.05, 0.05]: outside the root circle r₀ = 0.2 lies the cell's area 0.01
    //    minus ∫_{−b}^{b} (√(r₀² − y²) − 0.15) dy = b√(r₀² − b²) + r₀² asin(b/r₀) − 2b·0.15, b = 0.05.
    let dir = scratch("float_partial");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = floating_model(&dir, &foil, [0.0; 3], 0.0, 0.0, 1);
    let min = [0.9, -0.1, -0.05, 0.15, -0.05, -0.05];
    let max = [1.1, 0.1, 0.05, 0.25, 0.05, 0.05];
    let centres = [1.0, 0.0, 0.0, 0.2, 0.0, 0.0];
    m.set_cells(&centres, &[0.004, 0.001]).unwrap();
    m.set_cell_boxes(&min, &max).unwrap();
    let tip = {
        let (r, b, x0): (f64, f64, f64) = (1.0, 0.1, 0.9);
        b * (r * r - b * b).sqrt() + r * r * (b / r).asin() - 2.0 * b * x0
    };
    let root = {
        let (r0, b, x0): (f64, f64, f64) = (0.2, 0.05, 0.15);
        0.01 - (b * (r0 * r0 - b * b).sqrt() + r0 * r0 * (b / r0).asin() - 2.0 * b * x0)
    };
    assert!((tip - 0.019_666_164_9).abs() < 1e-9, "hand value {tip}");
    let cells = m.disk(0).unwrap().cells();
    assert_eq!(cells.len(), 2);
    let by_cell = |i: usize| cells.iter().find(|c| c.cell == i).unwrap();
    assert!(
        rel(by_cell(0).area, tip) < 1e-12,
        "{} vs {tip}",
        by_cell(0).area
    );
    assert!(
        rel(by_cell(1).area, root) < 1e-12,
        "{} vs {root}",
        by_cell(1).area
    );
    // The blade element of the tip cell sits at its area centroid, inside the tip.
    assert!(by_cell(0).r > 0.9 && by_cell(0).r < 1.0);
    // Coverage: the two cells hold a tiny part of the disk: a warning with the fraction.
    let warning = &m.warnings()[0];
    let covered = (tip + root) / ANNULUS;
    assert!(
        warning.contains(&format!("{:.6}%", 100.0 * (1.0 - covered))),
        "{warning}"
    );
}

#[test]
fn partly_outside_warns_with_the_fraction_and_entirely_outside_is_an_error() {
    let dir = scratch("float_coverage");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    // Mesh over x ≥ −0.5 only: the circular segment beyond x = −0.5 is uncovered,
    // R² acos(d/R) − d√(R² − d²) with d = 0.5 (the root circle lies inside the mesh).
    let (c, v, mn, mx) = box_mesh([-0.5, -1.2, -0.2], [1.2, 1.2, 0.2], [34, 48, 4]);
    let segment = (0.5f64).acos() - 0.5 * (0.75f64).sqrt();
    let fraction = segment / ANNULUS;
    let mut m = floating_model(&dir, &foil, [0.0, 0.0, 0.013], 0.0, 0.0, 1);
    m.set_cells(&c, &v).unwrap();
    m.set_cell_boxes(&mn, &mx).unwrap();
    let cov = m.disk(0).unwrap().coverage().unwrap();
    assert!(
        (cov.uncovered_fraction() - fraction).abs() < 1e-9,
        "{} vs {fraction}",
        cov.uncovered_fraction()
    );
    assert_eq!(m.warnings().len(), 1);
    assert!(
        m.warnings()[0].contains(&format!(
            "{:.6}% of the disk area lies outside the mesh",
            100.0 * fraction
        )),
        "{}",
        m.warnings()[0]
    );
    // The warning describes where the disk is now: pose changes replace it (a host moving a
    // disk for days must not pile them up). Moved 0.1 along x, the segment beyond x = −0.5
    // has d = 0.6.
    for _ in 0..3 {
        m.set_rotor_pose(0, [0.0, 0.0, 0.013], 0.0, 0.0).unwrap();
    }
    assert_eq!(m.warnings().len(), 1, "{:?}", m.warnings());
    m.set_rotor_pose(0, [0.1, 0.0, 0.013], 0.0, 0.0).unwrap();
    let moved = ((0.6f64).acos() - 0.6 * (0.64f64).sqrt()) / ANNULUS;
    assert_eq!(m.warnings().len(), 1, "{:?}", m.warnings());
    assert!(
        m.warnings()[0].contains(&format!("{:.6}% of the disk area", 100.0 * moved)),
        "{}",
        m.warnings()[0]
    );
    // The same with "coverage": "error".
    let mut strict = floating_rotor(&foil, [0.0, 0.0, 0.013], 0.0, 0.0);
    patch(&mut strict, json!({"coverage": "error"}));
    let mut m = Model::from_json(&config(vec![strict]), &dir, Some(1)).unwrap();
    m.set_cells(&c, &v).unwrap();
    let err = m.set_cell_boxes(&mn, &mx).unwrap_err().to_string();
    assert!(err.contains("lies outside the mesh"), "{err}");
    // Entirely outside: an error, whatever the policy.
    let mut m = floating_model(&dir, &foil, [5.0, 0.0, 0.0], 0.0, 0.0, 1);
    m.set_cells(&c, &v).unwrap();
    let err = m.set_cell_boxes(&mn, &mx).unwrap_err().to_string();
    assert!(
        err.contains("cuts no cell: it lies entirely outside the mesh"),
        "{err}"
    );
}

/// A registration or a move that fails changes nothing: the disk cells, the warning and the
/// sources stay those of the last successful call.
#[test]
fn a_failed_registration_or_move_leaves_the_model_as_it_was() {
    let dir = scratch("float_unchanged");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let (c, v, mn, mx) = box_mesh([-0.5, -1.2, -0.2], [1.2, 1.2, 0.2], [34, 48, 4]);
    let mut m = floating_model(&dir, &foil, [0.0, 0.0, 0.013], 0.0, 0.0, 1);
    m.set_cells(&c, &v).unwrap();
    m.set_cell_boxes(&mn, &mx).unwrap();
    let velocity: Vec<f64> = (0..c.len()).map(|k| [0.5, -0.2, -3.0][k % 3]).collect();
    let mut before = vec![0.0; c.len()];
    m.compute_sources(&velocity, None, &mut before, None)
        .unwrap();
    let disk = m.disk(0).unwrap().cells().to_vec();
    let warnings: Vec<String> = m.warnings().iter().map(|w| w.to_string()).collect();
    // A move off the mesh, degenerate boxes, new cells with a bad volume: all refused.
    assert!(m.set_rotor_pose(0, [9.0, 0.0, 0.0], 0.0, 0.0).is_err());
    let mut flat = mx.clone();
    flat[5] = mn[5];
    assert!(m.set_cell_boxes(&mn, &flat).is_err());
    let mut bad = v.clone();
    bad[7] = -1.0;
    assert!(m.set_cells(&c, &bad).is_err());
    assert_eq!(m.disk(0).unwrap().cells(), disk);
    assert_eq!(m.warnings(), warnings);
    let mut after = vec![0.0; c.len()];
    m.compute_sources(&velocity, None, &mut after, None)
        .unwrap();
    assert_eq!(before, after);
}

#[test]
fn a_moved_disk_locates_the_same_cells_as_a_fresh_build() {
    let dir = scratch("float_move");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let (c, v, mn, mx) = box_mesh([-1.6; 3], [1.6; 3], [24, 24, 24]);
    let mut moving = floating_model(&dir, &foil, [0.0; 3], 0.0, 0.0, 2);
    moving.set_cells(&c, &v).unwrap();
    moving.set_cell_boxes(&mn, &mx).unwrap();
    for (centre, pitch, bank) in [
        ([0.1, 0.2, -0.1], 40.0, 0.0),
        ([0.0, -0.15, 0.3], -90.0, 12.0),
        ([0.02, 0.0, 0.0], 65.0, -33.0),
    ] {
        moving
            .set_rotor_pose(0, centre, f64::to_radians(pitch), f64::to_radians(bank))
            .unwrap();
        let mut fresh = floating_model(&dir, &foil, centre, pitch, bank, 2);
        fresh.set_cells(&c, &v).unwrap();
        fresh.set_cell_boxes(&mn, &mx).unwrap();
        let (a, b) = (
            moving.disk(0).unwrap().cells(),
            fresh.disk(0).unwrap().cells(),
        );
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.cell, y.cell);
            assert!(
                (x.area - y.area).abs() <= 1e-15 * y.area.max(1e-12),
                "cell {}: {} vs {}",
                x.cell,
                x.area,
                y.area
            );
        }
        assert!(rel(located_area(&moving), ANNULUS) < 1e-9);
    }
}

/// Loads of a rotor in uniform axial inflow (3 m/s down) on a box mesh of `n` cells per metre.
fn loads_on(
    dir: &std::path::Path,
    rotor: serde_json::Value,
    n: usize,
    shift: f64,
) -> vbm::physics::RotorLoads {
    let cells = (2.6 * n as f64).round() as usize;
    let (c, v, mn, mx) = box_mesh(
        [-1.3 + shift, -1.3 + shift, -0.25 + shift],
        [1.3 + shift, 1.3 + shift, 0.25 + shift],
        [cells, cells, (0.5 * n as f64).round() as usize],
    );
    let mut m = Model::from_json(&config(vec![rotor]), dir, Some(2)).unwrap();
    m.set_cells(&c, &v).unwrap();
    m.set_cell_boxes(&mn, &mx).unwrap();
    let mut source = vec![0.0; c.len()];
    m.compute_sources(&uniform([0.0, 0.0, -3.0], v.len()), None, &mut source, None)
        .unwrap();
    m.rotor_state(0).unwrap().loads
}

#[test]
fn floating_and_embedded_agree_and_floating_loads_are_mesh_independent() {
    let dir = scratch("float_loads");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let floating = floating_rotor(&foil, [0.0, 0.0, 0.0], 0.0, 0.0);
    let mut embedded = rotor_json(&foil, 0.1);
    patch(&mut embedded, json!({"thickness": 0.1}));
    let fine = 40;
    let f_fine = loads_on(&dir, floating.clone(), fine, 0.0);
    let e_fine = loads_on(&dir, embedded, fine, 0.0125 / 2.0);
    assert!(
        rel(f_fine.thrust, e_fine.thrust) < 0.01,
        "floating {} vs embedded {}",
        f_fine.thrust,
        e_fine.thrust
    );
    assert!(rel(f_fine.torque, e_fine.torque) < 0.01);
    // Coarse and shifted: the floating disk area is exact on both, the loads within 1 %.
    let f_coarse = loads_on(&dir, floating, 17, 0.031);
    println!(
        "thrust: floating fine {} embedded fine {} floating coarse {}; torque: {} {} {}",
        f_fine.thrust,
        e_fine.thrust,
        f_coarse.thrust,
        f_fine.torque,
        e_fine.torque,
        f_coarse.torque
    );
    assert!(rel(f_coarse.disk_area, ANNULUS) < 1e-9 && rel(f_fine.disk_area, ANNULUS) < 1e-9);
    assert!(
        rel(f_coarse.thrust, f_fine.thrust) < 0.01,
        "coarse {} vs fine {}",
        f_coarse.thrust,
        f_fine.thrust
    );
    assert!(rel(f_coarse.torque, f_fine.torque) < 0.01);
}

#[test]
fn floating_disk_without_geometry_is_a_call_order_error() {
    let dir = scratch("float_order");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = floating_model(&dir, &foil, [0.0; 3], 0.0, 0.0, 1);
    let (c, v, mn, _) = box_mesh([-1.2; 3], [1.2; 3], [6, 6, 6]);
    m.set_cells(&c, &v).unwrap();
    let mut s = vec![0.0; c.len()];
    let err = m
        .compute_sources(&uniform([0.0, 0.0, -1.0], v.len()), None, &mut s, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("is a floating disk: register the cells' geometry"),
        "{err}"
    );
    let err = m.set_cell_boxes(&mn, &mn).unwrap_err().to_string();
    assert!(
        err.contains("cell 0 has min") && err.contains("each max must exceed its min"),
        "{err}"
    );
}

proptest! {
    #![proptest_config(common::properties(12))]

    /// Mesh independence of the floating-disk area: any pose, any offset of a box mesh.
    #[test]
    fn floating_disk_area_is_exact_for_any_pose(
        pitch in -90.0f64..90.0, bank in -90.0f64..90.0,
        centre in prop::array::uniform3(-0.2f64..0.2), cells in 9usize..20,
    ) {
        let dir = scratch("float_prop");
        let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
        let mut m = floating_model(&dir, &foil, centre, pitch, bank, 1);
        let (c, v, mn, mx) = box_mesh([-1.45, -1.5, -1.55], [1.55, 1.5, 1.45], [cells, cells + 1, cells + 2]);
        m.set_cells(&c, &v).unwrap();
        m.set_cell_boxes(&mn, &mx).unwrap();
        prop_assert!(rel(located_area(&m), ANNULUS) < 1e-9, "{}", located_area(&m));
    }
}
