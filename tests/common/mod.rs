//! Shared helpers of the integration tests: analytic airfoil tables, polar and box meshes,
//! and rotor configurations written as JSON.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

/// A scratch folder under target/ for one test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a vbm airfoil file with Cl = `slope`·α (α in rad) for |α| ≤ 20°, going linearly to 0
/// at ±180°, and constant Cd = `cd`; no Re or Mach dependence. Returns its file name.
pub fn linear_airfoil(dir: &Path, name: &str, slope: f64, cd: f64) -> String {
    let cl20 = slope * 20f64.to_radians();
    let text = json!({
        "format": "vbm-airfoil", "version": 1, "name": name,
        "provenance": {"source": "analytic test table"},
        "tables": [{
            "cl": [[-180.0, 0.0], [-20.0, -cl20], [20.0, cl20], [180.0, 0.0]],
            "cd": [[-180.0, cd], [180.0, cd]]
        }]
    });
    let file = format!("{name}.json");
    std::fs::write(
        dir.join(&file),
        serde_json::to_string_pretty(&text).unwrap(),
    )
    .unwrap();
    file
}

/// Cells of a polar mesh of a disk in the plane z = z0 (natural orientation, centre at the
/// origin): `rings` rings between `r_in` and `r_out`, `sectors` sectors, `layers` layers over
/// thickness `t`. Centres at (mid-radius, mid-angle, mid-height); volumes exact. Returns
/// (centres, volumes).
pub fn polar_mesh(
    r_in: f64,
    r_out: f64,
    rings: usize,
    sectors: usize,
    layers: usize,
    t: f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut centres = Vec::new();
    let mut volumes = Vec::new();
    let dr = (r_out - r_in) / rings as f64;
    let dpsi = TAU / sectors as f64;
    let dz = t / layers as f64;
    for i in 0..rings {
        let (a, b) = (r_in + i as f64 * dr, r_in + (i + 1) as f64 * dr);
        let r = 0.5 * (a + b);
        for j in 0..sectors {
            let psi = (j as f64 + 0.5) * dpsi;
            for k in 0..layers {
                let z = -0.5 * t + (k as f64 + 0.5) * dz;
                centres.extend([r * psi.cos(), r * psi.sin(), z]);
                volumes.push(0.5 * (b * b - a * a) * dpsi * dz);
            }
        }
    }
    (centres, volumes)
}

/// A rotor entry: radius 1 m, root 0.2 m, 3 blades, chord 0.08 m, untwisted, 600 rpm, ccw,
/// thickness `t`, airfoil `foil`. Change fields with `patch`.
pub fn rotor_json(foil: &str, t: f64) -> Value {
    json!({
        "name": "test",
        "centre": [0.0, 0.0, 0.0],
        "tip_radius": 1.0, "root_radius": 0.2, "thickness": t,
        "blades": 3, "rpm": 600.0, "rotation": "ccw",
        "blade": {"stations": [
            {"r_over_R": 0.2, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"},
            {"r_over_R": 1.0, "chord": 0.08, "twist_deg": 0.0, "airfoil": "foil"}
        ]},
        "airfoils": {"foil": foil},
        "pitch": {"collective_deg": 8.0}
    })
}

/// Merges `patch` into `value` (objects recursively, everything else replaced).
pub fn patch(value: &mut Value, patch: Value) {
    match (value, patch) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in b {
                patch_entry(a.entry(k).or_insert(Value::Null), v);
            }
        }
        (slot, v) => *slot = v,
    }
}

fn patch_entry(slot: &mut Value, v: Value) {
    patch(slot, v)
}

/// A configuration with the given rotors and sea-level air.
pub fn config(rotors: Vec<Value>) -> String {
    serde_json::to_string_pretty(&json!({"fluid": {"density": 1.225, "viscosity": 1.81e-5, "speed_of_sound": 340.3}, "rotors": rotors})).unwrap()
}

/// Relative difference |a − b| / max(|b|, tiny).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Composite Gauss–Legendre (5 points) integral of `f` over [a, b] in `n` pieces.
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let nodes = [
        0.0,
        -0.538_469_310_105_683,
        0.538_469_310_105_683,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    let weights = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    let h = (b - a) / n as f64;
    (0..n)
        .map(|i| {
            let mid = a + (i as f64 + 0.5) * h;
            nodes
                .iter()
                .zip(weights)
                .map(|(x, w)| w * f(mid + 0.5 * h * x))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

/// Uniform velocity `u` at every one of `n` cells.
pub fn uniform(u: [f64; 3], n: usize) -> Vec<f64> {
    (0..n).flat_map(|_| u).collect()
}

pub const DEG: f64 = PI / 180.0;

/// The configuration of the property tests: `cases` cases from a fixed seed (a failure seen once
/// is seen on every run and every machine), failures persisted beside the test file in
/// `tests/<file>.proptest-regressions`, which is committed and replayed first.
pub fn properties(cases: u32) -> proptest::test_runner::Config {
    use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_0f0b_1ade),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::default()
    }
}
