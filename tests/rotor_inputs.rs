//! Configuration errors, bad host input, and the blade-element state of single cells checked
//! against hand-computed numbers.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use serde_json::json;
use vbm::{Error, Model};

fn config_error(text: &str) -> Vec<vbm::config::Problem> {
    match vbm::config::Config::parse(text, "case.json") {
        Err(Error::Config { origin, problems }) => {
            assert_eq!(origin, "case.json");
            problems
        }
        Err(other) => panic!("expected configuration problems, got {other}"),
        Ok(_) => panic!("expected configuration problems"),
    }
}

#[test]
fn unknown_key_is_named_with_its_place_line_and_the_valid_keys() {
    let mut r = rotor_json("foil.json", 0.1);
    patch(&mut r, json!({"tip_radiuss": 1.0}));
    let text = config(vec![r]);
    let problems = config_error(&text);
    assert_eq!(problems.len(), 1);
    let p = &problems[0];
    assert_eq!(p.path, "rotors[0].tip_radiuss");
    assert!(
        p.message.contains("unknown field `tip_radiuss`"),
        "{}",
        p.message
    );
    assert!(
        p.message.contains("`tip_radius`") && p.message.contains("`root_radius`"),
        "lists the valid keys: {}",
        p.message
    );
    let line = text
        .lines()
        .position(|l| l.contains("tip_radiuss"))
        .unwrap()
        + 1;
    assert_eq!(p.line, Some(line));
    // Nested: an unknown key in a station.
    let mut r = rotor_json("foil.json", 0.1);
    r["blade"]["stations"][1]["chrod"] = json!(0.1);
    let problems = config_error(&config(vec![r]));
    assert_eq!(problems[0].path, "rotors[0].blade.stations[1].chrod");
    assert!(
        problems[0].message.contains(
            "unknown field `chrod`, expected one of `r_over_R`, `chord`, `twist_deg`, `airfoil`"
        ),
        "{}",
        problems[0].message
    );
}

#[test]
fn missing_required_key_names_itself() {
    let mut r = rotor_json("foil.json", 0.1);
    r.as_object_mut().unwrap().remove("blades");
    let problems = config_error(&config(vec![r]));
    assert_eq!(problems[0].path, "rotors[0]");
    assert!(
        problems[0].message.contains("missing field `blades`"),
        "{}",
        problems[0].message
    );
    let problems = config_error("{\"fluid\": {}}");
    assert!(
        problems[0].message.contains("missing field `rotors`"),
        "{}",
        problems[0].message
    );
}

#[test]
fn every_out_of_range_value_is_reported_at_once_with_its_path() {
    let mut r = rotor_json("foil.json", 0.0);
    patch(
        &mut r,
        json!({"root_radius": 1.5, "rpm": -5.0, "tip_loss": {"model": "prandtl", "tuning": 0.5}}),
    );
    r["blade"]["stations"][1]["chord"] = json!(-0.1);
    r["blade"]["stations"][0]["airfoil"] = json!("missing");
    let text = config(vec![r]);
    let problems = config_error(&text);
    let rendered: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    let expect = [
        "rotors[0].root_radius (line",
        "rotors[0].thickness (line",
        "rotors[0].rpm (line",
        "rotors[0].blade.stations[1].chord (line",
        "rotors[0].blade.stations[0].airfoil (line",
        "rotors[0].tip_loss.tuning (line",
    ];
    for e in expect {
        assert!(
            rendered.iter().any(|r| r.starts_with(e)),
            "no problem starting with {e:?} in {rendered:#?}"
        );
    }
    let chord = problems
        .iter()
        .find(|p| p.path == "rotors[0].blade.stations[1].chord")
        .unwrap();
    assert_eq!(chord.message, "must be > 0, got -0.1");
    let line = text.lines().position(|l| l.contains("-0.1")).unwrap() + 1;
    assert_eq!(chord.line, Some(line));
    let foil = problems
        .iter()
        .find(|p| p.path.ends_with("stations[0].airfoil"))
        .unwrap();
    assert!(
        foil.message
            .contains("\"missing\" is not a key of airfoils (known: foil)"),
        "{}",
        foil.message
    );
    // The whole error renders every problem on its own line.
    let err = vbm::config::Config::parse(&text, "case.json")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!(
            "case.json: {} problem(s) in the configuration:",
            problems.len()
        )),
        "{err}"
    );
    assert_eq!(err.lines().count(), problems.len() + 1);
}

#[test]
fn relative_airfoil_paths_resolve_against_the_configuration_folder() {
    let dir = scratch("relative_paths");
    std::fs::create_dir_all(dir.join("foils")).unwrap();
    std::fs::create_dir_all(dir.join("cases")).unwrap();
    linear_airfoil(&dir.join("foils"), "lin", 2.0 * PI, 0.01);
    let text = config(vec![rotor_json("../foils/lin.json", 0.1)]);
    std::fs::write(dir.join("cases/case.json"), &text).unwrap();
    let m = Model::from_file(&dir.join("cases/case.json"), Some(1)).unwrap();
    assert_eq!(m.rotor_count(), 1);
    // A missing airfoil names the rotor's key and the file.
    std::fs::write(
        dir.join("cases/bad.json"),
        config(vec![rotor_json("../foils/none.json", 0.1)]),
    )
    .unwrap();
    let err = match Model::from_file(&dir.join("cases/bad.json"), Some(1)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("expected an error"),
    };
    assert!(
        err.contains("rotors[0].airfoils.foil: cannot load the airfoil")
            && err.contains("none.json"),
        "{err}"
    );
}

fn ready_model(dir: &std::path::Path) -> (Model, Vec<f64>, Vec<f64>) {
    let foil = linear_airfoil(dir, "lin", 2.0 * PI, 0.01);
    let mut m = Model::from_json(&config(vec![rotor_json(&foil, 0.1)]), dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 4, 8, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    (m, centres, volumes)
}

#[test]
fn nan_velocity_is_rejected_with_the_cell_and_nothing_is_written() {
    let dir = scratch("nan_input");
    let (mut m, _, volumes) = ready_model(&dir);
    let n = volumes.len();
    let mut velocity = uniform([0.0, 0.0, -2.0], n);
    velocity[3 * 17 + 1] = f64::NAN;
    let mut source = vec![42.0; 3 * n];
    let mut implicit = vec![7.0; n];
    let err = m
        .compute_sources(&velocity, None, &mut source, Some(&mut implicit))
        .unwrap_err();
    let text = err.to_string();
    assert!(err.kind() == vbm::ErrorKind::Input);
    assert!(
        text.contains("velocity of cell 17") && text.contains("y component NaN"),
        "{text}"
    );
    assert!(
        source.iter().all(|&s| s == 42.0) && implicit.iter().all(|&s| s == 7.0),
        "outputs untouched"
    );
    // Infinite velocity and bad density likewise.
    velocity[3 * 17 + 1] = 0.0;
    velocity[3 * 3] = f64::INFINITY;
    let text = m
        .compute_sources(&velocity, None, &mut source, None)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("velocity of cell 3") && text.contains("x component inf"),
        "{text}"
    );
    velocity[3 * 3] = 0.0;
    let mut density = vec![1.2; n];
    density[5] = -1.0;
    let text = m
        .compute_sources(&velocity, Some(&density), &mut source, None)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("density of cell 5") && text.contains("-1"),
        "{text}"
    );
    assert!(source.iter().all(|&s| s == 42.0));
    // With good input the call succeeds.
    density[5] = 1.2;
    m.compute_sources(&velocity, Some(&density), &mut source, None)
        .unwrap();
    assert!(source.iter().any(|&s| s != 42.0));
}

#[test]
fn wrong_array_sizes_and_call_order_are_errors_that_say_what_was_expected() {
    let dir = scratch("sizes");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = Model::from_json(&config(vec![rotor_json(&foil, 0.1)]), &dir, Some(1)).unwrap();
    let mut out = vec![0.0; 6];
    let err = m
        .compute_sources(&[0.0; 6], None, &mut out, None)
        .unwrap_err();
    assert!(
        err.kind() == vbm::ErrorKind::Order && err.to_string().contains("before set_cells"),
        "{err}"
    );
    let (centres, volumes) = polar_mesh(0.2, 1.0, 4, 8, 1, 0.1);
    let err = m
        .set_cells(&centres[..centres.len() - 1], &volumes)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("95 centre values for 32 cells; expected 96 (3 × 32)"),
        "{err}"
    );
    let mut bad = volumes.clone();
    bad[9] = -1e-3;
    let err = m.set_cells(&centres, &bad).unwrap_err().to_string();
    assert!(err.contains("cell 9 has volume -0.001"), "{err}");
    m.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 96];
    let err = m
        .compute_sources(&vec![0.0; 93], None, &mut source, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("93 velocity values for 32 cells; expected 96 (3 × 32)"),
        "{err}"
    );
    let err = m
        .compute_sources(&vec![0.0; 96], Some(&[1.2; 31]), &mut source, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("31 density values for 32 cells; expected 32 (one per cell)"),
        "{err}"
    );
    let mut short = vec![0.0; 95];
    let err = m
        .compute_sources(&vec![0.0; 96], None, &mut short, None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("95 source values"), "{err}");
}

#[test]
fn explicit_cell_lists_select_those_cells() {
    let dir = scratch("cell_list");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 4, 8, 1, 0.1);
    let mut r = rotor_json(&foil, 0.1);
    patch(&mut r, json!({"cells": [0, 1, 2, 40]}));
    let mut m = Model::from_json(&config(vec![r.clone()]), &dir, Some(1)).unwrap();
    let err = m.set_cells(&centres, &volumes).unwrap_err().to_string();
    assert!(
        err.contains("listed cell 40 does not exist (the host set 32 cells"),
        "{err}"
    );
    patch(&mut r, json!({"cells": [0, 1, 2]}));
    let mut m = Model::from_json(&config(vec![r]), &dir, Some(1)).unwrap();
    m.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; 96];
    m.compute_sources(&uniform([0.0, 0.0, -2.0], 32), None, &mut source, None)
        .unwrap();
    assert_eq!(m.rotor_state(0).unwrap().loads.disk_cells, 3.0);
    assert!(source[9..].iter().all(|&s| s == 0.0) && source[..9].iter().any(|&s| s != 0.0));
}

#[test]
fn one_cell_reproduces_the_hand_computed_velocity_triangle() {
    // One cell at r = 0.6 m, ψ = 30°, volume 2e-3 m³, slab 0.1 m (ΔS = 0.02 m²), in
    // u = (1, 2, −3) m/s. Ω = 600 rpm = 62.83185307 rad/s, θ = 8°, Cl = 2πα, Cd = 0.01.
    let dir = scratch("one_cell");
    let foil = linear_airfoil(&dir, "lin", 2.0 * PI, 0.01);
    let mut m = Model::from_json(&config(vec![rotor_json(&foil, 0.1)]), &dir, Some(1)).unwrap();
    let psi = 30f64.to_radians();
    let (r, vol) = (0.6, 2e-3);
    m.set_cells(&[r * psi.cos(), r * psi.sin(), 0.0], &[vol])
        .unwrap();
    let mut source = [0.0; 3];
    m.compute_sources(&[1.0, 2.0, -3.0], None, &mut source, None)
        .unwrap();
    let rec = m.records(0).unwrap()[0];
    // Hand computation, written out:
    let omega = 600.0 * TAU / 60.0;
    let u_psi = -psi.sin() * 1.0 + psi.cos() * 2.0; // ψ̂ = (−sin ψ, cos ψ, 0)
    let u_t = omega * r - u_psi; // 37.69911184 − 1.23205081 = 36.46706103
    let u_p: f64 = 3.0;
    let phi = u_p.atan2(u_t); // 0.08207...
    let u = (u_t * u_t + u_p * u_p).sqrt();
    let alpha = 8f64.to_radians() - phi;
    let (rho, c) = (1.225, 0.08);
    assert!((rec.phi - phi).abs() < 1e-15 && (rec.alpha - alpha).abs() < 1e-15);
    assert!(rel(rec.mach, u / 340.3) < 1e-15);
    assert!(rel(rec.reynolds, rho * u * c / 1.81e-5) < 1e-15);
    assert!(rel(rec.cl, 2.0 * PI * alpha) < 1e-14 && rec.cd == 0.01);
    let q = 0.5 * rho * u * u * c;
    let dt = q * (rec.cl * phi.cos() - 0.01 * phi.sin());
    let dq = q * (rec.cl * phi.sin() + 0.01 * phi.cos());
    assert!(rel(rec.dt, dt) < 1e-14 && rel(rec.dq, dq) < 1e-14);
    // F_cell = N_b (dT' n − dQ' ψ̂) ΔS/(2πr); S = −F_cell/V.
    let share = 3.0 * (vol / 0.1) / (TAU * r);
    let f = [share * dq * psi.sin(), -share * dq * psi.cos(), share * dt];
    for k in 0..3 {
        assert!(
            (source[k] + f[k] / vol).abs() < 1e-12 * (f[k] / vol).abs().max(1.0),
            "component {k}: {} vs {}",
            source[k],
            -f[k] / vol
        );
    }
    // Thrust of the rotor is this one cell's; the torque Q = r N_b dQ' ΔS/(2πr).
    let l = m.rotor_state(0).unwrap().loads;
    assert!(rel(l.thrust, share * dt) < 1e-14 && rel(l.torque, r * share * dq) < 1e-14);
}

#[test]
fn clamping_of_the_real_table_is_counted_per_rotor() {
    // The shipped NACA 0012 table holds Mach 0 to 0.7 at Re 1e5 to 5e6: a rotor whose outer
    // cells run above M = 0.7 clamps exactly those lookups.
    let dir = scratch("clamping");
    let foil = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let mut r = rotor_json(foil.to_str().unwrap(), 0.1);
    patch(
        &mut r,
        json!({"rpm": 3000.0, "blade": {"stations": [
        {"r_over_R": 0.2, "chord": 0.3, "airfoil": "foil"}, {"r_over_R": 1.0, "chord": 0.3, "airfoil": "foil"}]}}),
    );
    let mut m = Model::from_json(&config(vec![r]), &dir, Some(1)).unwrap();
    let (centres, volumes) = polar_mesh(0.2, 1.0, 20, 4, 1, 0.1);
    m.set_cells(&centres, &volumes).unwrap();
    let mut source = vec![0.0; centres.len()];
    for _ in 0..2 {
        m.compute_sources(
            &uniform([0.0, 0.0, -5.0], volumes.len()),
            None,
            &mut source,
            None,
        )
        .unwrap();
    }
    let above: u64 = m
        .records(0)
        .unwrap()
        .iter()
        .filter(|rec| rec.mach > 0.7)
        .count() as u64;
    let outside_re = m
        .records(0)
        .unwrap()
        .iter()
        .filter(|rec| !(1e5..=5e6).contains(&rec.reynolds))
        .count() as u64;
    let state = m.rotor_state(0).unwrap();
    assert!(above > 0 && above < 80, "{above} cells above M = 0.7");
    assert!(
        outside_re > 0 && outside_re < 80,
        "{outside_re} cells above Re = 5e6"
    );
    assert_eq!(state.clamp_counts.lookups, 2 * 80);
    assert_eq!(state.clamp_counts.mach, 2 * above);
    assert_eq!(state.clamp_counts.reynolds, 2 * outside_re);
}
