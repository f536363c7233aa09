//! Blade-element source evaluation on 1 M disk cells of a polar mesh, NACA 0012 table over
//! (α, Re, Mach), Prandtl tip loss, forward-flight inflow with cyclic pitch: the rate of
//! `Model::compute_sources` in disk cells per second, on 1 thread and on 2. The scenario is
//! the one of `vbm bench` (`vbm::benchmark`).
//!
//! Run: `cargo bench --bench sources`.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use vbm::Model;
use vbm_cli::benchmark::{forward_flight_rotor, forward_flight_velocity, polar_disk, Control};

fn sources(c: &mut Criterion) {
    let airfoil =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("airfoils/naca0012.json");
    let (centres, volumes) = polar_disk(1000, 1000);
    let n = volumes.len();
    let velocity = forward_flight_velocity(&centres);
    let mut source = vec![0.0; 3 * n];
    let mut group = c.benchmark_group("sources");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n as u64));
    for threads in [1, 2] {
        let config = forward_flight_rotor(&airfoil, Control::Off);
        let mut model = Model::from_json(&config, Path::new("."), Some(threads)).unwrap();
        model.set_cells(&centres, &volumes).unwrap();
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
