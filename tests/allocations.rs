//! The hot paths allocate nothing per cell and (almost) nothing per call: a counting global
//! allocator around `compute_sources` and `compute_sources_sparse` (1 and 2 worker threads). One allocation per call would
//! count 1.0 per call; the little that remains is rayon's job queue (a block every few dozen
//! jobs). The built-in solver's iterations are counted in `cli/tests/allocations.rs`.

mod common;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use common::*;
use counting_alloc::per_call;

/// One test, so that nothing else allocates in this process while it counts.
#[test]
fn hot_paths_do_not_allocate_per_call() {
    let dir = scratch("allocations");
    let foil = linear_airfoil(&dir, "lin", 2.0 * std::f64::consts::PI, 0.01);
    let (centres, volumes) = polar_mesh(0.2, 1.0, 40, 128, 2, 0.1);
    let velocity = uniform([3.0, 0.5, -2.0], volumes.len());
    let mut source = vec![0.0; centres.len()];
    let mut implicit = vec![0.0; volumes.len()];
    for threads in [1, 2] {
        let mut rotor = rotor_json(&foil, 0.1);
        patch(
            &mut rotor,
            serde_json::json!({"tip_loss": {"model": "prandtl"}}),
        );
        let mut m = vbm::Model::from_json(&config(vec![rotor]), &dir, Some(threads)).unwrap();
        m.set_cells(&centres, &volumes).unwrap();
        let rate = per_call(1000, || {
            m.compute_sources(&velocity, None, &mut source, Some(&mut implicit))
                .unwrap();
        });
        println!(
            "compute_sources, {threads} threads, 10 240 disk cells: {rate} allocations per call"
        );
        assert!(
            rate < 0.1,
            "{rate} allocations per call on {threads} threads"
        );
        let cells = m.disk_cells().to_vec();
        let sparse_velocity = uniform([3.0, 0.5, -2.0], cells.len());
        let mut sparse_source = vec![0.0; 3 * cells.len()];
        let rate = per_call(1000, || {
            m.compute_sources_sparse(&cells, &sparse_velocity, None, &mut sparse_source, None)
                .unwrap();
        });
        println!("compute_sources_sparse, {threads} threads: {rate} allocations per call");
        assert!(
            rate < 0.1,
            "{rate} allocations per sparse call on {threads} threads"
        );
    }
}
