//! What a new user trips over, each with the old behaviour shown gone: embedded disks
//! whose cells do not cover them, blade tables short of the tip, propeller J and η from the
//! free stream, …

mod common;

use common::*;
use serde_json::json;
use vbm::Model;

/// A rotor on a polar mesh of `layers` cell layers over `mesh_thickness`; returns the result of
/// registering the cells and the model's warnings.
fn embedded(
    thickness: f64,
    layers: usize,
    mesh_thickness: f64,
    coverage: &str,
) -> (vbm::Result<()>, Vec<String>) {
    // One folder per case: the tests run in parallel and `scratch` empties its folder.
    let dir = scratch(&format!(
        "new_user_embedded_{thickness}_{layers}_{mesh_thickness}_{coverage}"
    ));
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, thickness);
    // Each cell reads only itself: the meshes of one or two layers have nothing around them.
    patch(
        &mut rotor,
        json!({"coverage": coverage, "coupling": {"velocity": "cell"}}),
    );
    let mut model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 48, layers, mesh_thickness);
    let result = model.set_cells(&centres, &volumes);
    let warnings = model.warnings().iter().map(|w| w.to_string()).collect();
    (result, warnings)
}

/// A model of the configuration `text` on a polar mesh (`rings` × `sectors`, root 0.2 m to the
/// tip, one 0.1 m layer), evaluated once in a uniform axial flow `down` [m/s] along −z.
fn evaluated_once(
    text: &str,
    dir: &std::path::Path,
    (rings, sectors): (usize, usize),
    down: f64,
) -> Model {
    let mut model = Model::from_json(text, dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, rings, sectors, 1, 0.1);
    model.set_cells(&centres, &volumes).unwrap();
    let n = volumes.len();
    let mut source = vec![0.0; 3 * n];
    model
        .compute_sources(&uniform([0.0, 0.0, -down], n), None, &mut source, None)
        .unwrap();
    model
}

/// A slab thinner than the cells selects nothing: an error that says what to change, instead of
/// a silent zero-thrust run.
#[test]
fn an_embedded_disk_that_selects_no_cell_is_an_error_that_says_what_to_change() {
    // Two layers of 0.1 m: centres at ±0.05 m, outside a 0.04 m slab.
    let (result, _) = embedded(0.04, 2, 0.2, "warn");
    let message = result.unwrap_err().to_string();
    assert!(message.contains("selects no cell"), "{message}");
    assert!(message.contains("thickness t = 0.04 m"), "{message}");
    assert!(message.contains("\"mode\": \"floating\""), "{message}");
}

/// Cells that stand for half the annulus (one 0.1 m layer in a 0.2 m slab: ΔS = V/t is half the
/// ring's area) give a warning with the fraction, or an error with "coverage": "error"; whole
/// layers give neither.
#[test]
fn an_embedded_disk_that_covers_part_of_its_annulus_warns_with_the_fraction() {
    let (result, warnings) = embedded(0.2, 1, 0.1, "warn");
    result.unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("stand for 50.0% of the annulus area"),
        "{warnings:?}"
    );
    assert!(warnings[0].contains("fewer"), "{warnings:?}");
    let (result, _) = embedded(0.2, 1, 0.1, "error");
    assert!(result.unwrap_err().to_string().contains("50.0%"));
    let (result, warnings) = embedded(0.1, 2, 0.1, "error");
    result.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
}

/// A measured blade table that ends at 0.975 R is refused by default with the fix in the
/// message; with `"extrapolate": "constant"` it loads as the same table with its last station
/// repeated at the tip.
#[test]
fn a_blade_table_short_of_the_tip_is_refused_unless_extrapolated_and_then_held_constant() {
    let dir = scratch("new_user_short_blade");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let stations = |last: f64| {
        json!([
            {"r_over_R": 0.2, "chord": 0.08, "twist_deg": 2.0, "airfoil": "foil"},
            {"r_over_R": 0.975, "chord": 0.06, "twist_deg": -4.0, "airfoil": "foil"},
            {"r_over_R": last, "chord": 0.06, "twist_deg": -4.0, "airfoil": "foil"}
        ])
    };
    let rotor = |blade: serde_json::Value| {
        let mut r = rotor_json(&foil, 0.1);
        r["blade"] = blade;
        config(vec![r])
    };
    let short = stations(0.975).as_array().unwrap()[..2].to_vec();
    let refused = Model::from_json(&rotor(json!({"stations": short.clone()})), &dir, Some(1));
    let message = refused.err().unwrap().to_string();
    assert!(
        message.contains("rotors[0].blade.stations[1].r_over_R"),
        "{message}"
    );
    assert!(message.contains("blade.extrapolate"), "{message}");

    let thrust = |text: String| {
        let model = evaluated_once(&text, &dir, (32, 64), 3.0);
        model.rotor_state(0).unwrap().loads.thrust
    };
    let held = thrust(rotor(json!({"stations": short, "extrapolate": "constant"})));
    let repeated = thrust(rotor(json!({"stations": stations(1.0)})));
    assert!(rel(held, repeated) < 1e-14, "{held} vs {repeated}");
}

/// A propeller run on BEMT with a free stream along its axis reports J = V/(nD) and η = TV/P
/// from that free stream (they used to be null without `advance_speed`).
#[test]
fn a_propeller_in_a_free_stream_reports_its_advance_ratio_and_efficiency() {
    use vbm::standalone::{DiskGrid, InflowModel, Standalone};
    let dir = scratch("new_user_propeller");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"propeller": true, "rpm": 3000.0, "normal": [-1.0, 0.0, 0.0],
               "pitch": {"collective_deg": 25.0}}),
    );
    rotor.as_object_mut().unwrap().remove("pitch_deg");
    let model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
    let grid = DiskGrid {
        radial: 20,
        azimuthal: 8,
    };
    // Flying along −x: the air arrives along +x, against n = −x.
    let speed = 40.0;
    let mut run = Standalone::new(
        model,
        InflowModel::Bemt {
            tip_loss: true,
            swirl: true,
        },
        [speed, 0.0, 0.0],
        grid,
    )
    .unwrap();
    run.run(1).unwrap();
    let loads = run.model().rotor_state(0).unwrap().loads;
    let p = loads.propeller.unwrap();
    let (n, d) = (3000.0 / 60.0, 2.0);
    assert!(loads.thrust > 0.0, "T = {}", loads.thrust);
    assert_eq!(p.advance_ratio, Some(speed / (n * d)));
    let efficiency = p.efficiency.unwrap();
    assert!(rel(efficiency, loads.thrust * speed / loads.power) < 1e-12);
    assert!(efficiency > 0.0 && efficiency < 1.0, "η = {efficiency}");
}

/// The effective pitch θ(r, ψ) — collective, twist, cyclic and pitch–flap coupling — is in the
/// records and in `disk_loading.csv` (Fluent saves it as a field).
#[test]
fn the_effective_pitch_is_an_output() {
    let dir = scratch("new_user_pitch");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_deg": 8.0, "cyclic_cos_deg": 2.0, "cyclic_sin_deg": -1.0},
               "flapping": {"coning_deg": 3.0, "cos_deg": 1.0, "delta3_deg": 20.0}}),
    );
    rotor["blade"]["stations"][1]["twist_deg"] = json!(-6.0);
    let model = evaluated_once(&config(vec![rotor]), &dir, (8, 16), 3.0);
    let records = model.records(0).unwrap();
    let tan_delta3 = (20.0 * DEG).tan();
    for r in records {
        let (s, c) = r.psi.sin_cos();
        let twist = -6.0 * DEG * (r.r - 0.2) / 0.8;
        let beta = 3.0 * DEG + 1.0 * DEG * c;
        let theta = 8.0 * DEG + twist + 2.0 * DEG * c - 1.0 * DEG * s - tan_delta3 * beta;
        assert!(
            (r.pitch - theta).abs() < 1e-12,
            "r {} ψ {}: {} vs {theta}",
            r.r,
            r.psi,
            r.pitch
        );
    }
    let csv = dir.join("disk_loading.csv");
    vbm::model::output::write_disk_loading_csv(&csv, records.iter().map(|r| ("test", r))).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.lines().next().unwrap().ends_with(",pitch_deg"),
        "{text}"
    );
    let last: f64 = text
        .lines()
        .nth(1)
        .unwrap()
        .rsplit(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last - records[0].pitch.to_degrees()).abs() < 1e-12);
}

/// The uniform model's longitudinal inflow factor is a choice: Coleman's tan(χ/2), Drees'
/// (4/3)(1 − cos χ − 1.8μ²)/sin χ, or a constant; the converged state has λ1c = K λ0.
#[test]
fn the_longitudinal_inflow_factor_is_a_choice() {
    use vbm::standalone::{DiskGrid, Glauert, InflowModel, Standalone};
    let dir = scratch("new_user_glauert");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let rotor = rotor_json(&foil, 0.1);
    let omega_r = 600.0 / 60.0 * std::f64::consts::TAU;
    let mu = 0.2;
    for k in [Glauert::Coleman, Glauert::Drees, Glauert::Constant(0.8)] {
        let model = Model::from_json(&config(vec![rotor.clone()]), &dir, Some(1)).unwrap();
        let grid = DiskGrid {
            radial: 20,
            azimuthal: 36,
        };
        let inflow = InflowModel::Uniform {
            longitudinal: Some(k),
        };
        let mut run = Standalone::new(model, inflow, [mu * omega_r, 0.0, 0.0], grid).unwrap();
        run.run(0).unwrap();
        let s = run.inflow_state(0).unwrap();
        let chi = mu.atan2(s.lambda0);
        let expected = match k {
            Glauert::Coleman => (0.5 * chi).tan(),
            Glauert::Drees => 4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * mu * mu) / chi.sin(),
            Glauert::Constant(k) => k,
        };
        assert!(rel(s.lambda1c, expected * s.lambda0) < 1e-9, "{k:?}: {s:?}");
    }
    assert_eq!(Glauert::Drees.factor(0.0, 0.0), 0.0, "hover");
}

/// A floating disk's cut cells carry their force at the blade element (the area centroid, in
/// the disk plane), so the hub moments no longer include the arm from there to the host's cell
/// centre (vbm 0.1's moment arm, recomputed here from the same forces). On a tilted disk that
/// change of CMx and CMy is of the order of the cell size: it shrinks on the finer mesh, and
/// the moments of the two meshes agree to their discretisation (0.5 %).
#[test]
fn floating_disk_moments_act_at_the_blade_element() {
    let dir = scratch("new_user_moment_arms");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.02);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"mode": "floating", "pitch_deg": 10.0, "bank_deg": -5.0,
               "pitch": {"collective_deg": 8.0, "cyclic_cos_deg": 2.0, "cyclic_sin_deg": -1.5}}),
    );
    rotor.as_object_mut().unwrap().remove("thickness");
    let moments = |cells: usize| {
        let mut model = Model::from_json(&config(vec![rotor.clone()]), &dir, Some(1)).unwrap();
        let h = 2.4 / cells as f64;
        let (mut centres, mut volumes, mut lo, mut hi) = (vec![], vec![], vec![], vec![]);
        for k in 0..cells / 3 {
            for j in 0..cells {
                for i in 0..cells {
                    let min = [
                        -1.2 + i as f64 * h,
                        -1.2 + j as f64 * h,
                        -0.4 + k as f64 * h,
                    ];
                    centres.extend((0..3).map(|d| min[d] + 0.5 * h));
                    volumes.push(h * h * h);
                    lo.extend(min);
                    hi.extend(min.map(|v| v + h));
                }
            }
        }
        model.set_cells(&centres, &volumes).unwrap();
        model.set_cell_boxes(&lo, &hi).unwrap();
        let n = volumes.len();
        let velocity: Vec<f64> = (0..n).flat_map(|_| [12.0, 3.0, -4.0]).collect();
        let mut source = vec![0.0; 3 * n];
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        let loads = model.rotor_state(0).unwrap().loads;
        let frame = *model.disk(0).unwrap().frame();
        let mut old = nalgebra::Vector3::zeros();
        for (cell, force) in model
            .disk(0)
            .unwrap()
            .cells()
            .iter()
            .zip(model.cell_forces(0).unwrap())
        {
            let c = cell.cell;
            let x = nalgebra::Vector3::new(centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]);
            old += (x - frame.centre.coords).cross(force);
        }
        let q = loads.density * std::f64::consts::PI * (20.0 * std::f64::consts::PI).powi(2);
        let old = [old.dot(&frame.x_axis) / q, old.dot(&frame.y_axis) / q];
        ([loads.cmx, loads.cmy], old)
    };
    let (coarse, coarse_old) = moments(24);
    let (fine, fine_old) = moments(48);
    for k in 0..2 {
        let change_coarse = (coarse[k] - coarse_old[k]).abs();
        let change_fine = (fine[k] - fine_old[k]).abs();
        assert!(
            change_coarse > 1e-3 * coarse[k].abs(),
            "component {k}: {coarse:?} {coarse_old:?}"
        );
        assert!(
            change_fine < 0.5 * change_coarse,
            "component {k}: {change_fine} vs {change_coarse}"
        );
        assert!(
            rel(coarse[k], fine[k]) < 5e-3,
            "component {k}: {coarse:?} vs {fine:?}"
        );
    }
}

/// Compressibility for tables without a Mach axis: the shipped XFOIL NACA 0012 tables' M = 0
/// curves, taken alone and corrected by Prandtl–Glauert to M = 0.5, have the lift slope of the
/// M = 0.5 curves to a few per cent (XFOIL's Kármán–Tsien against linear theory); a rotor with
/// a single-Mach table and the option on gets Cl/√(1 − M²) at every element.
#[test]
fn single_mach_tables_get_an_opt_in_compressibility_correction() {
    use vbm::airfoil::compressibility::Compressibility;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = vbm::airfoil::format::load(&root.join("airfoils/naca0012.json"), None).unwrap();
    let slope = |mach: f64, re: f64| {
        let at = |a: f64| shipped.lookup_deg(a, re, mach).cl;
        (at(2.0) - at(-2.0)) / 4.0
    };
    for re in [1e6, 5e6] {
        let corrected = Compressibility::PrandtlGlauert.correct(slope(0.0, re), 0.5);
        let ratio = slope(0.5, re) / corrected;
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "Re {re}: M = 0.5 slope / corrected M = 0 slope {ratio}"
        );
    }

    // A single-Mach table on a rotor: Cl is the table's over β.
    let dir = scratch("new_user_compressibility");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    patch(
        &mut rotor,
        json!({"rpm": 3000.0, "compressibility": "prandtl-glauert"}),
    );
    let model = evaluated_once(&config(vec![rotor]), &dir, (10, 16), 5.0);
    let records = model.records(0).unwrap();
    assert!(
        records.iter().any(|r| r.mach > 0.8),
        "tip Mach {}",
        records[0].mach
    );
    for r in records {
        let beta = (1.0 - r.mach.min(0.95).powi(2)).sqrt();
        let table = std::f64::consts::TAU * r.alpha;
        assert!(
            (r.cl - table / beta).abs() < 1e-12,
            "M {}: Cl {} vs {}",
            r.mach,
            r.cl,
            table / beta
        );
    }
}

/// BEMT with rings of negative thrust: a tilt-rotor-like blade (−40° of twist) in hover swept
/// from −5° to 15° of collective gives an answer at every angle (it stopped with "no BEMT
/// solution" where the outer rings are at negative angle of attack), CT(θ) rises smoothly
/// through zero, and the rings with upwash report the empirical branch.
#[test]
fn bemt_solves_rings_of_negative_thrust_across_a_collective_sweep() {
    use vbm::standalone::{Branch, DiskGrid, InflowModel, Standalone};
    let dir = scratch("new_user_bemt_negative");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, 0.1);
    rotor["blade"]["stations"][0]["twist_deg"] = json!(32.0);
    rotor["blade"]["stations"][1]["twist_deg"] = json!(-8.0);
    patch(
        &mut rotor,
        json!({"pitch": {"collective_reference_r_over_R": 0.75}}),
    );
    let mut sweep = Vec::new();
    for step in 0..=20 {
        let theta = -5.0 + step as f64;
        let mut r = rotor.clone();
        r["pitch"]["collective_deg"] = json!(theta);
        let model = Model::from_json(&config(vec![r]), &dir, Some(1)).unwrap();
        let grid = DiskGrid {
            radial: 24,
            azimuthal: 4,
        };
        let mut run = Standalone::new(
            model,
            InflowModel::Bemt {
                tip_loss: true,
                swirl: true,
            },
            [0.0; 3],
            grid,
        )
        .unwrap();
        run.run(0).unwrap_or_else(|e| panic!("θ0 = {theta}°: {e}"));
        let state = run.inflow_state(0).unwrap().clone();
        sweep.push((theta, run.model().rotor_state(0).unwrap().loads.ct, state));
    }
    for pair in sweep.windows(2) {
        let ((a, ct_a, _), (b, ct_b, _)) = (&pair[0], &pair[1]);
        assert!(
            ct_b > ct_a,
            "CT falls from θ0 = {a}° ({ct_a}) to {b}° ({ct_b})"
        );
        assert!(
            ct_b - ct_a < 2e-3,
            "CT jumps from θ0 = {a}° ({ct_a}) to {b}° ({ct_b})"
        );
    }
    let (_, ct_low, low) = &sweep[0];
    assert!(*ct_low < 0.0, "at −5° the rotor pushes up: CT {ct_low}");
    assert!(
        low.ring_branch.contains(&Branch::Empirical),
        "{:?}",
        low.ring_branch
    );
    let (_, _, high) = &sweep[20];
    assert!(
        high.ring_branch.iter().all(|b| *b == Branch::Normal),
        "{:?}",
        high.ring_branch
    );
}

/// The sparse path reads and writes the disk cells only and gives the dense call's numbers bit
/// for bit: two overlapping rotors (one trimming, so each call evaluates several times) in a
/// mesh with many cells outside the disks, a density and velocity that vary from cell to cell,
/// and the implicit coefficient.
#[test]
fn the_sparse_path_gives_the_dense_sources_bit_for_bit() {
    let dir = scratch("new_user_sparse");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let trimmed = rotor_json(&foil, 0.1);
    let mut trimmed = trimmed;
    patch(
        &mut trimmed,
        json!({"trim": {"mode": "thrust", "target": {"ct": 0.004}, "update_frequency": 1}}),
    );
    let mut second = rotor_json(&foil, 0.1);
    patch(
        &mut second,
        json!({"name": "second", "centre": [0.3, 0.0, 0.0], "tip_radius": 0.6,
               "root_radius": 0.1, "rotation": "cw"}),
    );
    second["blade"]["stations"][0]["r_over_R"] = json!(1.0 / 6.0);
    let text = config(vec![trimmed, second]);
    // Rings out to 1.5 m and three layers: many cells lie outside the disks.
    let (centres, volumes) = polar_mesh(0.1, 1.5, 28, 64, 3, 0.3);
    let n = volumes.len();
    let velocity: Vec<f64> = (0..n)
        .flat_map(|c| {
            let s = (c as f64 * 0.37).sin();
            [0.5 * s, -0.3 + 0.1 * s, -2.0 - s]
        })
        .collect();
    let density: Vec<f64> = (0..n).map(|c| 1.2 + 0.01 * (c as f64).cos()).collect();
    let mut dense = Model::from_json(&text, &dir, Some(2)).unwrap();
    let mut sparse = Model::from_json(&text, &dir, Some(2)).unwrap();
    dense.set_cells(&centres, &volumes).unwrap();
    sparse.set_cells(&centres, &volumes).unwrap();
    // The cells the disks read (their own and those around them) and how many both disks cut.
    let cells = sparse.disk_cells().to_vec();
    let m = cells.len();
    let located = |i: usize| -> std::collections::BTreeSet<usize> {
        dense
            .disk(i)
            .unwrap()
            .cells()
            .iter()
            .map(|c| c.cell)
            .collect()
    };
    let in_both = located(0).intersection(&located(1)).count();
    assert!(
        m < 2 * n / 3 && in_both > 100,
        "{m} disk cells of {n}, {in_both} in both"
    );
    let sparse_velocity: Vec<f64> = cells
        .iter()
        .flat_map(|&c| velocity[3 * c..3 * c + 3].to_vec())
        .collect();
    let sparse_density: Vec<f64> = cells.iter().map(|&c| density[c]).collect();
    let (mut source, mut implicit) = (vec![1.0; 3 * n], vec![1.0; n]);
    let (mut sparse_source, mut sparse_implicit) = (vec![1.0; 3 * m], vec![1.0; m]);
    for _ in 0..4 {
        dense
            .compute_sources(&velocity, Some(&density), &mut source, Some(&mut implicit))
            .unwrap();
        sparse
            .compute_sources_sparse(
                &cells,
                &sparse_velocity,
                Some(&sparse_density),
                &mut sparse_source,
                Some(&mut sparse_implicit),
            )
            .unwrap();
        for (i, &c) in cells.iter().enumerate() {
            assert_eq!(sparse_source[3 * i..3 * i + 3], source[3 * c..3 * c + 3]);
            assert_eq!(sparse_implicit[i].to_bits(), implicit[c].to_bits());
        }
        let outside = (0..n).filter(|c| cells.binary_search(c).is_err());
        assert!(outside
            .clone()
            .all(|c| source[3 * c..3 * c + 3] == [0.0; 3]));
        assert_eq!(dense.rotor_state(0), sparse.rotor_state(0));
        assert_eq!(dense.rotor_state(1), sparse.rotor_state(1));
    }
    assert!(sparse.rotor_state(0).unwrap().trim_iterations >= 4);

    // A bad value is named by its host cell and its sparse entry.
    let mut bad = sparse_velocity.clone();
    bad[3 * 7 + 2] = f64::NAN;
    let err = sparse
        .compute_sources_sparse(&cells, &bad, None, &mut sparse_source, None)
        .unwrap_err()
        .to_string();
    let expected = format!(
        "velocity of cell {} (sparse entry 7, in the disk of",
        cells[7]
    );
    assert!(err.contains(&expected), "{err}");
    // Wrong sizes and a stale list (the disk moved) are refused, and nothing is written.
    let before = sparse_source.clone();
    let err = sparse
        .compute_sources_sparse(
            &cells,
            &sparse_velocity[3..],
            None,
            &mut sparse_source,
            None,
        )
        .unwrap_err();
    assert!(err.kind() == vbm::ErrorKind::Size, "{err}");
    // Moved out past the first rotor's tip, the second disk covers other cells.
    sparse.set_rotor_pose(1, [0.8, 0.0, 0.0], 0.0, 0.0).unwrap();
    let moved = sparse.disk_cells();
    assert!(moved != cells.as_slice(), "{} and {m} cells", moved.len());
    let stale = sparse
        .compute_sources_sparse(&cells, &sparse_velocity, None, &mut sparse_source, None)
        .unwrap_err();
    assert!(
        matches!(stale.kind(), vbm::ErrorKind::Order | vbm::ErrorKind::Size)
            && stale.to_string().contains("disk_cells"),
        "{stale}"
    );
    assert_eq!(sparse_source, before);
}
