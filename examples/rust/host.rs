//! The solver dummy of examples/c in Rust, on the library's API: the same 48 × 48 × 4 cells,
//! 10 steady calls, then 20 time steps with a pitch rate. Prints the rotor state and, given a
//! file, writes the last sources there as raw little-endian doubles (the Python package's tests
//! compare them bit for bit).
//!
//!   cargo run --release --example host -- examples/host_rotor.json [sources.bin]

use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let config = args
        .get(1)
        .map_or("examples/host_rotor.json", String::as_str);
    let mut model = vbm::Model::from_file(std::path::Path::new(config), Some(1))?;
    let (nx, ny, nz, h) = (48, 48, 4, 0.05);
    let (mut centres, mut volumes) = (Vec::new(), Vec::new());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                centres.extend([
                    -1.2 + (i as f64 + 0.5) * h,
                    -1.2 + (j as f64 + 0.5) * h,
                    -0.1 + (k as f64 + 0.5) * h,
                ]);
                volumes.push(h * h * h);
            }
        }
    }
    model.set_cells(&centres, &volumes)?;
    let velocity: Vec<f64> = (0..volumes.len()).flat_map(|_| [0.0, 0.0, -2.0]).collect();
    let mut source = vec![0.0; centres.len()];
    for _ in 0..10 {
        model.compute_sources(&velocity, None, &mut source, None)?;
    }
    let steady = model.rotor_state(0).expect("rotor 0");
    println!(
        "thrust {:.17e}\nct {:.17e}",
        steady.loads.thrust, steady.loads.ct
    );
    // Time: the hub pitches at 0.5 rad/s; 20 steps of 2 ms.
    model.set_rotor_rates(0, [0.0, 0.5, 0.0])?;
    for _ in 0..20 {
        model.advance(0.002)?;
        model.compute_sources(&velocity, None, &mut source, None)?;
    }
    let timed = model.rotor_state(0).expect("rotor 0");
    let [b0, b1c, b1s] = timed.flapping.to_array().map(f64::to_degrees);
    println!("time_beta0 {b0:.17e}\ntime_beta1c {b1c:.17e}\ntime_beta1s {b1s:.17e}");
    if let Some(path) = args.get(2) {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        for v in &source {
            file.write_all(&v.to_le_bytes())?;
        }
    }
    Ok(())
}
