//! Floating-disk cell location on box meshes of 1 M, 4 M and 16 M cells (unit cube, N³ cells)
//! with a tilted disk of radius 0.45 that cuts about 1 % of them: the time to register the
//! boxes (bounds, Morton sort, BVH over clusters) and locate the disk, and the time to
//! re-locate after a pose change (re-querying the same BVH).
//!
//! Run: `cargo bench --bench locate` (add `-- 1` to run only the 1 M mesh).

use std::path::Path;
use std::time::Instant;

use vbm::Model;

fn config() -> String {
    let foil = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    serde_json::json!({"rotors": [{
        "name": "bench", "centre": [0.5, 0.5, 0.5], "pitch_deg": 40.0, "bank_deg": 25.0,
        "tip_radius": 0.45, "root_radius": 0.05, "mode": "floating", "blades": 4, "rpm": 2000.0,
        "blade": {"stations": [{"r_over_R": 0.1, "chord": 0.03, "airfoil": "f"}, {"r_over_R": 1.0, "chord": 0.03, "airfoil": "f"}]},
        "airfoils": {"f": foil}
    }]})
    .to_string()
}

fn main() {
    let only: Option<usize> = std::env::args().skip(1).find_map(|a| a.parse().ok());
    println!(
        "| cells | cut cells | boxes + BVH + locate | re-locate after a pose change | ratio |"
    );
    println!("| --- | --- | --- | --- | --- |");
    for millions in [1usize, 4, 16] {
        if only.is_some_and(|m| m != millions) {
            continue;
        }
        let side = ((millions * 1_000_000) as f64).cbrt().round() as usize;
        let n = side * side * side;
        let h = 1.0 / side as f64;
        let mut centres = Vec::with_capacity(3 * n);
        let mut min = Vec::with_capacity(3 * n);
        let mut max = Vec::with_capacity(3 * n);
        for k in 0..side {
            for j in 0..side {
                for i in 0..side {
                    let a = [i as f64 * h, j as f64 * h, k as f64 * h];
                    let b = [(i + 1) as f64 * h, (j + 1) as f64 * h, (k + 1) as f64 * h];
                    centres.extend([
                        0.5 * (a[0] + b[0]),
                        0.5 * (a[1] + b[1]),
                        0.5 * (a[2] + b[2]),
                    ]);
                    min.extend(a);
                    max.extend(b);
                }
            }
        }
        let volumes = vec![h * h * h; n];
        let mut model = Model::from_json(&config(), Path::new("."), None).unwrap();
        model.set_cells(&centres, &volumes).unwrap();
        let start = Instant::now();
        model.set_cell_boxes(&min, &max).unwrap();
        let build = start.elapsed().as_secs_f64();
        let cut = model.rotors()[0].disk.len();
        let mut relocate = f64::INFINITY;
        for step in 0..3 {
            let tilt = (41.0 + step as f64).to_radians();
            let start = Instant::now();
            model
                .set_rotor_pose(0, [0.5, 0.5, 0.5], tilt, 25f64.to_radians())
                .unwrap();
            relocate = relocate.min(start.elapsed().as_secs_f64());
        }
        println!(
            "| {n} | {cut} ({:.2} %) | {build:.3} s | {relocate:.3} s | {:.1} % |",
            100.0 * cut as f64 / n as f64,
            100.0 * relocate / build
        );
    }
}
