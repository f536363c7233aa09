//! Blade-element source evaluation on 1 M disk cells of a polar mesh, NACA 0012 table over
//! (α, Re, Mach), Prandtl tip loss, forward-flight inflow with cyclic pitch: the rate of
//! `Model::compute_sources` in disk cells per second, on 1 thread and on 2.
//!
//! Run: `cargo bench --bench sources`.

use std::f64::consts::TAU;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use vbm::Model;

const RINGS: usize = 1000;
const SECTORS: usize = 1000;

fn config() -> String {
    let foil = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    serde_json::json!({
        "rotors": [{
            "name": "bench", "centre": [0.0, 0.0, 0.0],
            "tip_radius": 5.0, "root_radius": 1.0, "thickness": 0.2,
            "blades": 4, "rpm": 350.0,
            "blade": {"stations": [
                {"r_over_R": 0.2, "chord": 0.35, "twist_deg": 0.0, "airfoil": "naca0012"},
                {"r_over_R": 1.0, "chord": 0.35, "twist_deg": -8.0, "airfoil": "naca0012"}]},
            "airfoils": {"naca0012": foil},
            "pitch": {"collective_deg": 9.0, "cyclic_cos_deg": 1.0, "cyclic_sin_deg": -2.0},
            "tip_loss": {"model": "prandtl"}
        }]
    })
    .to_string()
}

fn polar_cells() -> (Vec<f64>, Vec<f64>) {
    let (r_in, r_out, t) = (1.0, 5.0, 0.2);
    let dr = (r_out - r_in) / RINGS as f64;
    let dpsi = TAU / SECTORS as f64;
    let mut centres = Vec::with_capacity(3 * RINGS * SECTORS);
    let mut volumes = Vec::with_capacity(RINGS * SECTORS);
    for i in 0..RINGS {
        let (a, b) = (r_in + i as f64 * dr, r_in + (i + 1) as f64 * dr);
        let r = 0.5 * (a + b);
        for j in 0..SECTORS {
            let psi = (j as f64 + 0.5) * dpsi;
            centres.extend([r * psi.cos(), r * psi.sin(), 0.0]);
            volumes.push(0.5 * (b * b - a * a) * dpsi * t);
        }
    }
    (centres, volumes)
}

fn sources(c: &mut Criterion) {
    let (centres, volumes) = polar_cells();
    let n = volumes.len();
    let velocity: Vec<f64> = centres
        .chunks(3)
        .flat_map(|x| [35.0 + 0.5 * x[1], 0.3 * x[0], -6.0 - 0.4 * x[0]])
        .collect();
    let mut source = vec![0.0; 3 * n];
    let mut group = c.benchmark_group("sources");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n as u64));
    for threads in [1, 2] {
        let mut model = Model::from_json(&config(), Path::new("."), Some(threads)).unwrap();
        model.set_cells(&centres, &volumes).unwrap();
        assert_eq!(model.rotor_state(0).unwrap().loads.disk_cells, 0.0);
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
        assert_eq!(
            model.rotor_state(0).unwrap().loads.disk_cells as usize,
            n,
            "every cell is a disk cell"
        );
        group.bench_function(format!("compute_sources_1M_cells_{threads}_threads"), |b| {
            b.iter(|| {
                model
                    .compute_sources(&velocity, None, &mut source, None)
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sources);
criterion_main!(benches);
