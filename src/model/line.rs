//! An actuator line's evaluation in one `compute_sources` call (`docs/theory/actuator-line.md`):
//! its blades at the azimuth of the step's middle t_n+½, each element's kernel sums over this
//! rank's cells ([`gather`]: Σw of the force kernel, and Σw·u, Σw·ρ, Σw of the velocity
//! reading's, summed across the ranks by the caller), then each element's blade-element
//! force from the velocity it reads and its spreading
//! over the same cells with the weights normalised by the global Σw ([`evaluate`]): the cell
//! forces of all ranks add up to the element forces exactly.

use super::evaluation::{Flow, Summary};
use super::runtime::LastEvaluation;
use crate::disk::line::KERNEL_REACH;
use crate::disk::{Disk, DiskCell};
use crate::physics::actuator_line::{
    add_to_blade, blade_azimuth, element, element_position, kernel_weight, BladeLoads,
};
use crate::physics::blade_element::cell_source;
use crate::physics::motion::Controls;
use crate::physics::record::DiskRecord;
use crate::rotor::Rotor;
use crate::util::error::{Error, Result};
use crate::util::math::{vector_at, Point3, Real, Vector3};
use rayon::prelude::*;

/// Kernel sums per element: the force kernel's Σw, then the velocity reading's Σw·u (3),
/// Σw·ρ and Σw.
pub(super) const SUMS: usize = 6;

/// The velocity reading's Gaussian is cut at this many widths from the element.
const READING_REACH: Real = 6.0;

/// The number of elements of `rotor`'s line (all blades).
pub(super) fn element_count(rotor: &Rotor) -> usize {
    rotor
        .line()
        .map_or(0, |l| l.points * rotor.blades() as usize)
}

/// Places `rotor`'s elements with blade 0 at `psi` \[rad] (the step's middle) into `last`'s
/// element buffers with the force kernel's weights of the cells each touches, and writes each
/// element's kernel sums over this rank's cells of `disk` into `sums` ([`SUMS`] per element),
/// the elements in parallel on `pool`. Returns the first of the disk's cells with a bad
/// velocity or density.
pub(super) fn gather<D: Fn(usize) -> Real + Sync>(
    pool: &rayon::ThreadPool,
    (rotor, disk): (&Rotor, &Disk),
    flow: &Flow<'_, D>,
    controls: &Controls,
    psi: Real,
    last: &mut LastEvaluation,
    sums: &mut [Real],
) -> Option<usize> {
    let (line, frame) = (rotor.line().expect("a line"), disk.frame());
    let cells = disk.line().expect("a line rotor's disk has its line cells");
    let span = (rotor.blade.root_radius, rotor.tip_radius());
    let count = element_count(rotor);
    last.elements.resize(count, Default::default());
    last.positions.resize(count, Default::default());
    last.element_forces.resize(count, Vector3::zeros());
    last.kernels.resize_with(count, Vec::new);
    if last.element_cells.len() != count {
        // Any element to size the buffer with: `place` sets each one.
        let any = element(rotor, frame, (span.1, 0.0), 0.0, false);
        last.element_cells.resize(count, any);
    }
    let (epsilon, reading) = (cells.epsilon(), cells.velocity_width());
    // The velocity reading's own reach where it is narrower than the force kernel: its weight
    // falls below 2.4e-16 there (the sum as without the bound, to round-off).
    let reading_reach2 = (READING_REACH * reading).powi(2);
    let place = |e: usize,
                 (el, x): (&mut DiskCell, &mut Point3),
                 kernel: &mut Vec<(u32, Real)>,
                 out: &mut [Real]| {
        let azimuth = blade_azimuth(psi, e / line.points, rotor.blades());
        let station = line.element(e % line.points, span);
        *el = element(rotor, frame, station, azimuth, line.tip_loss);
        *x = element_position(rotor, frame, el, controls);
        out.fill(0.0);
        kernel.clear();
        let mut bad = None;
        cells.for_each_near(x, |c, d2| {
            let at = flow.layout.index(&disk.cells()[c]);
            let (u, rho) = (vector_at(flow.velocity, at), (flow.density)(at));
            if !(u.iter().all(|v| v.is_finite()) && rho.is_finite() && rho > 0.0) {
                bad = Some(bad.map_or(c, |b: usize| b.min(c)));
                return;
            }
            let w = kernel_weight(d2, epsilon);
            out[0] += w;
            kernel.push((c as u32, w));
            let w = match reading == epsilon {
                true => w,
                false if d2 <= reading_reach2 => kernel_weight(d2, reading),
                false => return,
            };
            for i in 0..3 {
                out[1 + i] += w * u[i];
            }
            out[4] += w * rho;
            out[5] += w;
        });
        bad
    };
    pool.install(|| {
        (last.element_cells.par_iter_mut())
            .zip(last.positions.par_iter_mut())
            .zip(last.kernels.par_iter_mut())
            .zip(sums[..SUMS * count].par_chunks_mut(SUMS))
            .enumerate()
            .map(|(e, (((el, x), kernel), out))| place(e, (el, x), kernel, out))
            .reduce(|| None, |a, b| a.into_iter().chain(b).min())
    })
}

/// Evaluates `rotor`'s elements (placed by [`gather`]) from their global kernel `sums` into
/// `last`: the element records and blade root loads, the forces on this rank's cells of
/// `disk` (the fluid receives the opposite), and the rotor's load sums (the same on every
/// rank). An element whose kernel touches no cell anywhere is an error.
pub(super) fn evaluate<D: Fn(usize) -> Real + Sync>(
    (rotor, disk): (&Rotor, &Disk),
    flow: &Flow<'_, D>,
    controls: &Controls,
    last: &mut LastEvaluation,
    sums: &[Real],
) -> Result<Summary> {
    let line = rotor.line().expect("a line");
    let cells = disk.line().expect("a line rotor's disk has its line cells");
    let normal = disk.frame().normal;
    let hinge = rotor.flap.hinge_offset;
    last.forces.fill(Vector3::zeros());
    last.blades.clear();
    let mut summary = Summary::default();
    for k in 0..rotor.blades() as usize {
        let mut blade = BladeLoads::default();
        for e in k * line.points..(k + 1) * line.points {
            let el = last.element_cells[e];
            let s = &sums[SUMS * e..SUMS * (e + 1)];
            if s[0] <= 0.0 || s[5] <= 0.0 || s[0].is_nan() {
                return Err(Error::input(format!(
                    "rotor \"{}\": the actuator-line element of blade {k} at r = {:.4} m (position {:?}) touches no cell centre within 3ε = {:.4} m: it lies outside the mesh, or the kernel is narrower than the cells; raise line.epsilon to at least the cell size there",
                    rotor.name(),
                    el.r,
                    last.positions[e].coords.as_slice(),
                    KERNEL_REACH * cells.epsilon()
                )));
            }
            let u = Vector3::new(s[1], s[2], s[3]) / s[5];
            let rho = s[4] / s[5];
            let result = cell_source(rotor, normal, flow.fluid, controls, &el, u, rho, false);
            if !result.force.iter().all(|v| v.is_finite()) {
                return Err(Error::input(format!(
                    "rotor \"{}\": the force of the actuator-line element of blade {k} at r = {:.4} m is not finite (velocity {:?}); nothing was written",
                    rotor.name(),
                    el.r,
                    u.as_slice()
                )));
            }
            let (dt, dq) = (result.record.dt, result.record.dq);
            summary
                .sums
                .add_cell(&el, &result.force, (dt, dq), None, (rho, -u.dot(&normal)));
            summary.clamps.record(result.clamped);
            add_to_blade(&mut blade, &el, (dt, dq), &normal, &result.force, hinge);
            last.element_forces[e] = result.force;
            // Records name the element (blade by blade, root to tip), not a host cell.
            last.elements[e] = DiskRecord {
                cell: e,
                ..result.record
            };
            // The element's force over the cells its kernel touches on this rank.
            let scale = 1.0 / s[0];
            for &(c, w) in &last.kernels[e] {
                last.forces[c as usize] += result.force * (w * scale);
            }
        }
        last.blades.push(blade);
    }
    Ok(summary)
}
