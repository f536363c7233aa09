//! The messages of a call that found bad input: which cell (and, in the sparse layout, which
//! entry) of which rotor, which value, and that nothing was written.

use super::evaluation::{Flow, Layout, Summary};
use crate::disk::Disk;
use crate::rotor::Rotor;
use crate::util::error::{Error, Result};
use crate::util::math::Real;

/// The error for a bad input or a non-finite result found by an evaluation, if any.
pub(super) fn check_summary<D: Fn(usize) -> Real + Sync>(
    (rotor, disk): (&Rotor, &Disk),
    summary: &Summary,
    flow: &Flow<'_, D>,
    density: Option<&[Real]>,
) -> Result<()> {
    let (layout, velocity) = (flow.layout, flow.velocity);
    if let Some(k) = summary.bad_input {
        return Err(bad_input(rotor, disk, k, layout, velocity, density));
    }
    if let Some(k) = summary.non_finite {
        let cell = &disk.cells()[k];
        let i = layout.index(cell);
        return Err(Error::input(format!(
            "the source of {} is not finite (velocity {:?}); nothing was written",
            cell_name(rotor, cell.cell, cell.slot, layout),
            &velocity[3 * i..3 * i + 3]
        ))
        .at_cell(cell.cell));
    }
    Ok(())
}

/// "cell c (in the disk of rotor …)", in the sparse layout also naming the entry that holds it.
fn cell_name(rotor: &Rotor, cell: usize, slot: usize, layout: Layout) -> String {
    match layout {
        Layout::Dense => format!("cell {cell} (in the disk of rotor \"{}\")", rotor.name),
        Layout::Sparse => format!(
            "cell {cell} (sparse entry {slot}, in the disk of rotor \"{}\")",
            rotor.name
        ),
    }
}

/// The error for the first bad input value read for disk cell `k` of `rotor`: a velocity of a
/// cell it reads (itself, or its column's cells at the plane), else its density.
fn bad_input(
    rotor: &Rotor,
    disk: &Disk,
    k: usize,
    layout: Layout,
    velocity: &[Real],
    density: Option<&[Real]>,
) -> Error {
    let cell = &disk.cells()[k];
    let own = [(cell.cell, cell.slot)];
    let reads: Vec<(usize, usize)> = match disk.columns() {
        Some(columns) => columns.reads(k).iter().map(|e| (e.cell, e.slot)).collect(),
        None => own.to_vec(),
    };
    for (c, slot) in reads.into_iter().chain(own) {
        let i = layout.pick(c, slot);
        let u = &velocity[3 * i..3 * i + 3];
        if let Some(axis) = u.iter().position(|v| !v.is_finite()) {
            return Error::input(format!(
                "velocity of {} has {} component {}; nothing was written",
                cell_name(rotor, c, slot, layout),
                ["x", "y", "z"][axis],
                u[axis]
            ))
            .at_cell(c);
        }
    }
    let i = layout.index(cell);
    let rho = density.map_or(Real::NAN, |d| d[i]);
    Error::input(format!(
        "density of {} is {rho}; it must be finite and > 0; nothing was written",
        cell_name(rotor, cell.cell, cell.slot, layout)
    ))
    .at_cell(cell.cell)
}
