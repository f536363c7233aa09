//! Soak: a host loop of 1 000 000 `compute_sources` calls with full trim (an update every 10
//! calls), a pose change every 10 000 calls, a new trim target every 25 000 and new body rates
//! every 5 000 (a floating disk in a box mesh, the shipped NACA 0012 table). Resident memory
//! must not grow once the trim history is full (it keeps the latest 10 000 updates), and the run
//! must be deterministic (two runs of 20 000 calls give bitwise the same sources and angles).

mod common;

use common::*;
use serde_json::json;
use vbm::Model;

const CALLS: usize = 1_000_000;
/// Calls between trim updates.
const UPDATE_EVERY: usize = 10;
const POSE_EVERY: usize = 10_000;
const TARGET_EVERY: usize = 25_000;
const RATES_EVERY: usize = 5_000;
/// Calls after which the trim history is full (10 000 updates, one every 10 calls) and the
/// memory must stay flat.
const WARM: usize = 150_000;

/// Held by each test for its whole run: the tests share the process whose memory they measure.
static MEASURING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Resident set size of this process [kB] (Linux).
fn resident_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

fn model() -> (Model, Vec<f64>, Vec<f64>) {
    let foil = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json");
    let mut rotor = rotor_json(foil.to_str().unwrap(), 0.1);
    patch(
        &mut rotor,
        json!({"mode": "floating", "tip_loss": {"model": "prandtl"},
               "trim": {"mode": "full", "target": {"ct": 0.004, "cmx": 0.0, "cmy": 0.0},
                        "update_frequency": UPDATE_EVERY, "relaxation": 0.8}}),
    );
    rotor.as_object_mut().unwrap().remove("thickness");
    let mut m = Model::from_json(&config(vec![rotor]), std::path::Path::new("/"), Some(1)).unwrap();
    let n = 12;
    let h = 3.0 / n as f64;
    let (mut centres, mut volumes, mut lo, mut hi) = (vec![], vec![], vec![], vec![]);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let x = [i, j, k].map(|q| -1.5 + (q as f64 + 0.5) * h);
                centres.extend(x);
                volumes.push(h * h * h);
                lo.extend(x.map(|v| v - 0.5 * h));
                hi.extend(x.map(|v| v + 0.5 * h));
            }
        }
    }
    m.set_cells(&centres, &volumes).unwrap();
    m.set_cell_boxes(&lo, &hi).unwrap();
    (m, centres, volumes)
}

/// Runs `calls` calls; returns the sources and angles of the last one and the resident memory
/// after the first pose cycle and at the end.
fn soak(calls: usize) -> (Vec<f64>, [f64; 3], u64, u64) {
    let (mut m, centres, _) = model();
    let velocity: Vec<f64> = centres
        .chunks(3)
        .flat_map(|x| [8.0 + 0.5 * x[1], -0.3 * x[0], -4.0 - 0.2 * x[0]])
        .collect();
    let mut source = vec![0.0; centres.len()];
    let mut implicit = vec![0.0; centres.len() / 3];
    let (mut early, mut late) = (0, 0);
    for call in 0..calls {
        if call % POSE_EVERY == 0 {
            let cycle = (call / POSE_EVERY) as f64;
            let pitch = 4.0 * (0.7 * cycle).sin();
            let centre = [0.05 * (0.3 * cycle).cos(), 0.0, 0.02 * (0.5 * cycle).sin()];
            m.set_rotor_pose(0, centre, pitch.to_radians(), 0.0)
                .unwrap();
        }
        if call % TARGET_EVERY == 0 {
            let cycle = (call / TARGET_EVERY) as f64;
            let mut trim = m.trim(0).unwrap().clone();
            trim.settings.target = [0.004 + 0.001 * (0.9 * cycle).sin(), 1e-5 * cycle.cos(), 0.0];
            m.set_trim(0, trim).unwrap();
        }
        if call % RATES_EVERY == 0 {
            let cycle = (call / RATES_EVERY) as f64;
            m.set_rotor_rates(
                0,
                [0.05 * (0.4 * cycle).sin(), 0.05 * (0.6 * cycle).cos(), 0.0],
            )
            .unwrap();
        }
        m.compute_sources(&velocity, None, &mut source, Some(&mut implicit))
            .unwrap();
        if call == WARM {
            early = resident_kb();
        }
    }
    if calls > WARM {
        late = resident_kb();
    }
    assert!(source.iter().chain(&implicit).all(|v| v.is_finite()));
    let updates = calls / UPDATE_EVERY;
    assert_eq!(m.rotor_state(0).unwrap().trim_iterations, updates);
    let history = m.trim_history(0).unwrap();
    assert_eq!(
        history.len(),
        updates.min(vbm::physics::trim::HISTORY_LIMIT)
    );
    assert_eq!(history.last().unwrap().iteration as usize, updates);
    let p = m.rotor_state(0).unwrap().pitch;
    (
        source,
        [p.collective, p.cyclic_cos, p.cyclic_sin],
        early,
        late,
    )
}

#[test]
fn a_million_calls_with_changing_poses_targets_and_rates_keep_memory_flat_and_repeat_exactly() {
    let _alone = MEASURING.lock().unwrap_or_else(|e| e.into_inner());
    let (_, _, early, late) = soak(CALLS);
    println!("resident memory after {WARM} calls: {early} kB, after {CALLS}: {late} kB");
    // glibc's heap settles with a step of up to ~600 kB at some point (the disk-cell lists
    // change size with each pose); a real leak is larger and grows with the calls: losing the
    // 112 disk cells' lists (~35 kB) at each of the 75 pose changes is 2.6 MB, 32 bytes per
    // call 2.4 MB.
    assert!(
        late <= early + 1536,
        "resident memory grew from {early} kB to {late} kB"
    );
    let a = soak(20_000);
    let b = soak(20_000);
    assert_eq!(a.0, b.0, "sources differ between two identical runs");
    assert_eq!(a.1, b.1, "trim angles differ between two identical runs");
}

/// Creating and dropping models (each with its own worker pool) does not accumulate memory:
/// the pools' threads end shortly after their model (LeakSanitizer in the `c_api` fuzz target
/// reports the last pool's thread handles at exit, which this shows are not a growing leak).
#[test]
fn creating_and_dropping_models_keeps_memory_flat() {
    let _alone = MEASURING.lock().unwrap_or_else(|e| e.into_inner());
    let make = || {
        let text = config(vec![
            json!({"name": "d", "centre": [0.0, 0.0, 0.0], "tip_radius": 1.0,
            "blades": 2, "rpm": 300.0, "thickness": 0.1, "loading": "prescribed",
            "prescribed": {"uniform_ct": 0.004}}),
        ]);
        Model::from_json(&text, std::path::Path::new("/"), Some(2)).unwrap()
    };
    // Warm up: glibc gives new threads their own malloc arenas, up to a fixed number.
    for _ in 0..1000 {
        drop(make());
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let early = resident_kb();
    for _ in 0..5000 {
        drop(make());
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let late = resident_kb();
    println!("resident memory after 1000 models: {early} kB, after 6000: {late} kB");
    // A leaked model would cost kilobytes each (> 10 MB here); arenas and the stacks of pool
    // threads still ending settle within 1 MB on an idle machine, 1.8 MB measured with both
    // cores busy compiling: bound 4 MB.
    assert!(late <= early + 4096, "grew from {early} kB to {late} kB");
}
