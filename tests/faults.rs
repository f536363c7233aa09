//! Faults in the middle of a call: the host's reduction failing inside a trim update, and a
//! NaN velocity in one cell. The call fails with a clear error and the model is as it was
//! before it (angles, trim controller, records, saved state); the next good call gives what the
//! run without the fault gives, bit for bit.

mod common;

use common::*;
use serde_json::json;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use vbm::Model;

/// A trimmed rotor on a polar mesh, its velocity field and the reduction calls it has made.
struct Case {
    model: Model,
    velocity: Vec<f64>,
    n: usize,
    reductions: Arc<AtomicUsize>,
}

/// A model whose reduction sums two identical "ranks" (doubling every buffer, as a host of
/// two equal partitions would) and fails at reduction `fail_at` (counted from 1), if given.
fn case(name: &str, fail_at: Option<usize>) -> Case {
    let dir = scratch(name);
    let foil = dir.join(linear_airfoil(&dir, "flat", 5.7, 0.011));
    let mut rotor = rotor_json(foil.to_str().unwrap(), 0.1);
    patch(
        &mut rotor,
        json!({"trim": {"mode": "full", "target": {"ct": 0.012, "cmx": 0.0, "cmy": 0.0},
                        "update_frequency": 2}}),
    );
    let mut model = Model::from_json(&config(vec![rotor]), Path::new("/"), Some(1)).unwrap();
    let reductions = Arc::new(AtomicUsize::new(0));
    let counter = reductions.clone();
    model.set_reducer(Some(Box::new(move |buffer: &mut [f64]| {
        let k = counter.fetch_add(1, Ordering::SeqCst) + 1;
        if Some(k) == fail_at {
            buffer.fill(f64::NAN);
            return Err(format!("MPI_Allreduce returned 15 at reduction {k}"));
        }
        buffer.iter_mut().for_each(|v| *v *= 2.0);
        Ok(())
    })));
    let (centres, volumes) = polar_mesh(0.15, 1.1, 10, 32, 2, 0.1);
    // Half the cells on "each rank": the doubled sums are the whole disk's.
    let half: Vec<f64> = volumes.iter().map(|v| 0.5 * v).collect();
    model.set_cells(&centres, &half).unwrap();
    let velocity = centres
        .chunks(3)
        .flat_map(|x| [9.0 + 0.5 * x[1], -0.4 * x[0], -2.0])
        .collect();
    Case {
        model,
        velocity,
        n: volumes.len(),
        reductions,
    }
}

impl Case {
    fn call(&mut self) -> vbm::Result<Vec<f64>> {
        let mut source = vec![0.0; 3 * self.n];
        self.model
            .compute_sources(&self.velocity, None, &mut source, None)
            .map(|()| source)
    }

    /// Everything a host can read of the model, as text.
    fn observed(&self) -> String {
        let m = &self.model;
        format!(
            "{:?}{:?}{:?}{:?}{}",
            m.rotor_state(0).unwrap(),
            m.trim_history(0).unwrap(),
            m.records(0).unwrap(),
            m.cell_forces(0).unwrap(),
            m.save_state()
        )
    }
}

#[test]
fn a_reduction_that_fails_inside_a_trim_update_changes_nothing() {
    let mut through = case("faults_reduce_through", None);
    let mut counts = vec![0];
    let mut sources = Vec::new();
    for _ in 0..6 {
        sources.push(through.call().unwrap());
        counts.push(through.reductions.load(Ordering::SeqCst));
    }
    // Call 4 (index 3) updates the trim: its reductions are the bad-input flags, the current
    // loads with their three pitch tangents (the Jacobian) in one, and the final totals. Fail
    // the second: the loads and the Jacobian.
    assert_eq!(counts[4] - counts[3], 3, "{counts:?}");
    let fail_at = counts[3] + 2;
    let mut faulty = case("faults_reduce_faulty", Some(fail_at));
    for source in &sources[..3] {
        assert_eq!(&faulty.call().unwrap(), source);
    }
    let before = faulty.observed();
    let e = faulty.call().unwrap_err();
    assert_eq!(e.kind(), vbm::ErrorKind::System);
    assert!(
        e.to_string()
            .contains("the host's reduction (the sum across ranks) of 68 values failed: MPI_Allreduce returned 15 at reduction"),
        "{e}"
    );
    assert_eq!(
        faulty.reductions.load(Ordering::SeqCst),
        fail_at,
        "no reduction after the failed one"
    );
    assert_eq!(
        faulty.observed(),
        before,
        "the failed call changed the model"
    );
    for (k, source) in sources[3..].iter().enumerate() {
        assert!(
            &faulty.call().unwrap() == source,
            "call {} after the fault",
            4 + k
        );
    }
    assert_eq!(faulty.observed(), through.observed());
}

#[test]
fn a_nan_velocity_in_one_cell_is_refused_and_changes_nothing() {
    let mut through = case("faults_nan_through", None);
    let mut faulty = case("faults_nan_faulty", None);
    let sources: Vec<Vec<f64>> = (0..4).map(|_| through.call().unwrap()).collect();
    faulty.call().unwrap();
    let before = faulty.observed();
    let good = faulty.velocity.clone();
    let cell = faulty.model.disk(0).unwrap().cells()[17].cell;
    // The host's next field, with a NaN in one cell.
    faulty.velocity.iter_mut().for_each(|v| *v *= 1.1);
    faulty.velocity[3 * cell + 1] = f64::NAN;
    let e = faulty.call().unwrap_err();
    assert_eq!(e.kind(), vbm::ErrorKind::Input);
    assert_eq!(e.call_error().unwrap().cell, Some(cell), "{e}");
    assert_eq!(
        faulty.observed(),
        before,
        "the refused call changed the model"
    );
    faulty.velocity = good;
    for (k, source) in sources[1..].iter().enumerate() {
        assert!(
            &faulty.call().unwrap() == source,
            "call {} after the refusal",
            2 + k
        );
    }
}
