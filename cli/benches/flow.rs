//! The built-in flow solver on the README's main example (Caradonna–Tung hover, floating disk,
//! 8 cells per radius, 92 500 cells): one coupled iteration (cell velocities, rotor sources
//! and trim, predictor, pressure solve, projection), reported as cell updates per second.
//!
//! Run: `cargo bench --bench flow`. The time to converge the example is in its summary.json
//! (`vbm run examples/hover.json`: `run.iterations`, `run.wall_time_s`).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use vbm_cli::benchmark::hover;

fn iteration(c: &mut Criterion) {
    let mut run =
        hover(&Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples/hover.json"))
            .unwrap();
    // A developed flow: the pressure solve of the first steps is not typical.
    for _ in 0..100 {
        run.iterate().unwrap();
    }
    let cells = run.solver().grid.cell_count() as u64;
    let mut group = c.benchmark_group("flow");
    group.sample_size(20);
    group.throughput(Throughput::Elements(cells));
    group.bench_function("hover iteration (92 500 cells)", |b| {
        b.iter(|| {
            run.iterate().unwrap();
        })
    });
    group.finish();
}

criterion_group!(benches, iteration);
criterion_main!(benches);
