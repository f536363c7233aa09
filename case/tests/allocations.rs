//! The built-in solver allocates (almost) nothing per iteration: a counting global allocator
//! around iterations of the README's hover case on a coarse grid. What remains is the
//! convergence record kept in the history, and rayon's job queue.

#[path = "../../tests/common/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::per_call;

#[test]
fn flow_iterations_do_not_allocate_per_cell() {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("examples/hover.json");
    let case = vbm_case::case_file::Case::from_file(&path).unwrap();
    let mut flow = case.flow().unwrap().clone();
    flow.grid.cells_per_radius = 3.0;
    let model = vbm::Model::from_config(&case.config, &case.source, None).unwrap();
    let mut run = vbm_case::flow::Coupled::new(model, &flow).unwrap();
    let cells = run.solver().grid.cell_count();
    let rate = per_call(50, || {
        run.iterate().unwrap();
    });
    println!("flow iteration, {cells} cells: {rate} allocations per iteration");
    assert!(rate < 12.0, "{rate} allocations per flow iteration");
}
