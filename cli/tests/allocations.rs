//! The built-in solver allocates (almost) nothing per iteration: a counting global allocator
//! around iterations of the README's hover case on a coarse grid. What remains is the
//! convergence record kept in the history, and rayon's job queue.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is System's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Allocations per call of `f`, over `calls` calls after 10 warm-up calls.
fn per_call(calls: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..10 {
        f();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..calls {
        f();
    }
    (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / calls as f64
}

#[test]
fn flow_iterations_do_not_allocate_per_cell() {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("examples/hover.json");
    let case = vbm_cli::case_file::Case::from_file(&path).unwrap();
    let mut flow = case.flow().unwrap().clone();
    flow.grid.cells_per_radius = 3.0;
    let model = vbm::Model::from_config(&case.config, &case.source, None).unwrap();
    let mut run = vbm_cli::flow::Coupled::new(model, &flow).unwrap();
    let cells = run.solver().grid.cell_count();
    let rate = per_call(50, || {
        run.iterate().unwrap();
    });
    println!("flow iteration, {cells} cells: {rate} allocations per iteration");
    assert!(rate < 12.0, "{rate} allocations per flow iteration");
}
