//! What a new user trips over (issue 16), each with the old behaviour shown gone: embedded disks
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
    let dir = scratch("new_user_embedded");
    let foil = linear_airfoil(&dir, "flat", std::f64::consts::TAU, 0.01);
    let mut rotor = rotor_json(&foil, thickness);
    patch(&mut rotor, json!({"coverage": coverage}));
    let mut model = Model::from_json(&config(vec![rotor]), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 16, 48, layers, mesh_thickness);
    let result = model.set_cells(&centres, &volumes);
    let warnings = model.warnings().iter().map(|w| w.to_string()).collect();
    (result, warnings)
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
    assert!(warnings[0].contains("stand for 50.0% of the annulus area"), "{warnings:?}");
    assert!(warnings[0].contains("fewer"), "{warnings:?}");
    let (result, _) = embedded(0.2, 1, 0.1, "error");
    assert!(result.unwrap_err().to_string().contains("50.0%"));
    let (result, warnings) = embedded(0.1, 2, 0.1, "error");
    result.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
}
