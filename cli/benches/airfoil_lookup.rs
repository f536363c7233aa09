//! Airfoil table lookups at random (α, Re, Mach) inside the shipped NACA 0012 table (4 Re × 5
//! Mach curves, ~230 angles each, extended to ±180°): Cl and Cd together (the blade-element hot
//! path), Cl alone through its own table, and Cl and Cd along a blade sweep (smoothly varying
//! inputs, as a rotor's cells are visited).
//!
//! Run: `cargo bench --bench airfoil_lookup`; the figure is the time per 1024 lookups.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use vbm::airfoil::format;
use vbm_cli::benchmark::{lookup_all, lookup_points};

fn lookups(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("airfoils/naca0012.json");
    let airfoil = format::load(&path, None).expect("shipped airfoil loads");
    let points = lookup_points();
    let mut group = c.benchmark_group("airfoil");
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function("lookup_cl_cd_3d", |b| {
        b.iter(|| lookup_all(&airfoil, &points))
    });
    group.bench_function("lookup_cl_only_3d", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(alpha, re, m) in &points {
                sum += airfoil
                    .cl()
                    .lookup(
                        black_box(alpha.to_degrees()),
                        black_box(m),
                        black_box(re.ln()),
                    )
                    .0;
            }
            sum
        })
    });
    // A blade sweep: consecutive points along the span and around the azimuth, as a rotor's
    // cells are visited (α, Re and Mach change smoothly from one lookup to the next).
    let sweep: Vec<(f64, f64, f64)> = (0..1024)
        .map(|i| {
            let r = 0.2 + 0.8 * (i % 32) as f64 / 31.0;
            let psi = (i / 32) as f64 * std::f64::consts::TAU / 32.0;
            let alpha = (8.0 - 6.0 * r + 3.0 * psi.sin()).to_radians();
            (alpha, 2.0e6 * r, 0.6 * r * (1.0 + 0.2 * psi.sin()))
        })
        .collect();
    group.bench_function("lookup_cl_cd_3d_blade_sweep", |b| {
        b.iter(|| lookup_all(&airfoil, &sweep))
    });
    group.finish();
}

criterion_group!(benches, lookups);
criterion_main!(benches);
