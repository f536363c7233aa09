//! What one rotor's evaluations leave behind, owned by the model: the current pitch and
//! flapping, the
//! force, implicit coefficient and blade-element record of every disk cell from the last
//! evaluation, the loads, the clamping counts and the trim controller. Also the evaluation of
//! a rotor's disk cells in parallel chunks with a deterministic sum.

use rayon::prelude::*;

use crate::airfoil::ClampCounts;
use crate::disk::stencil;
use crate::disk::{Disk, DiskCell};
use crate::physics::blade_element::cell_source;
use crate::physics::flap_dynamics::Jacobian;
use crate::physics::loads::{PartialSums, RotorLoads};
use crate::physics::motion::Controls;
use crate::physics::motion::Rates;
use crate::physics::record::DiskRecord;
use crate::physics::trim::Trim;
use crate::rotor::{Fluid, Rotor};
use crate::util::math::{vector_at, Real, Vector3};

/// Disk cells per parallel work item. Fixed, so that the chunk sums (and the totals) do not
/// depend on the number of threads.
const CHUNK: usize = 2048;

/// The evaluation state of one rotor.
#[derive(Clone, Debug)]
pub(crate) struct Evaluation {
    /// Current blade pitch and flapping.
    pub controls: Controls,
    /// Flight speed along the axis for J and η [m/s]: the host's (e.g. the free stream's
    /// axial component), else the configuration's `advance_speed`.
    pub advance_speed: Option<Real>,
    /// Force on the blades of each disk cell in the last evaluation [N] (order of the disk).
    pub forces: Vec<Vector3>,
    /// ∂(S·n)/∂(u·n) of each disk cell in the last evaluation (0 unless requested).
    pub implicit: Vec<Real>,
    /// Blade-element state of each disk cell in the last evaluation.
    pub records: Vec<DiskRecord>,
    /// Loads of the last evaluation.
    pub loads: RotorLoads,
    /// Table clamping counted over all evaluations.
    pub clamp_counts: ClampCounts,
    /// Trim controller.
    pub trim: Trim,
    /// The Jacobian of the flap equations' last time step, for the next.
    pub flap_jacobian: Option<Jacobian>,
}

impl Evaluation {
    /// The state before any evaluation: the configured pitch, flapping and trim.
    pub fn new(rotor: &Rotor) -> Self {
        Evaluation {
            controls: Controls {
                pitch: rotor.pitch,
                flapping: rotor.flap.initial,
                rates: Rates::default(),
            },
            advance_speed: rotor.advance_speed,
            forces: Vec::new(),
            implicit: Vec::new(),
            records: Vec::new(),
            loads: RotorLoads::default(),
            clamp_counts: ClampCounts::default(),
            trim: Trim::new(rotor.trim),
            flap_jacobian: None,
        }
    }

    /// Sizes the per-cell buffers for `disk`; the records start with each cell's geometry.
    pub fn resize(&mut self, disk: &Disk) {
        let n = disk.cells().len();
        self.forces = vec![Vector3::zeros(); n];
        self.implicit = vec![0.0; n];
        self.records = disk
            .cells()
            .iter()
            .map(|c| DiskRecord {
                cell: c.cell,
                r: c.r,
                psi: c.psi,
                area: c.area,
                share: c.share,
                ..DiskRecord::default()
            })
            .collect();
    }
}

/// What one chunk of disk cells (or a whole rotor) adds up to in one evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Summary {
    /// The load sums.
    pub sums: PartialSums,
    /// Inputs clamped in the airfoil lookups.
    pub clamps: ClampCounts,
    /// Index (into the disk) of the first cell with a non-finite velocity or a bad density.
    pub bad_input: Option<usize>,
    /// Index (into the disk) of the first cell whose result is not finite.
    pub non_finite: Option<usize>,
}

/// How the host's arrays are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Layout {
    /// One entry per host cell, at the cell's index.
    Dense,
    /// One entry per disk cell, at the cell's slot in the model's merged disk-cell list.
    Sparse,
}

impl Layout {
    /// Where the arrays hold disk cell `cell`.
    #[inline]
    pub fn index(self, cell: &DiskCell) -> usize {
        self.pick(cell.cell, cell.slot)
    }

    /// Where the arrays hold the host cell `cell` at `slot` of the merged disk-cell list.
    #[inline]
    pub fn pick(self, cell: usize, slot: usize) -> usize {
        match self {
            Layout::Dense => cell,
            Layout::Sparse => slot,
        }
    }
}

/// The fixed inputs of an evaluation: the fluid, the host's velocity [m/s] and density, laid
/// out by `layout`.
pub(crate) struct Flow<'a, D: Fn(usize) -> Real + Sync> {
    /// Fluid properties.
    pub fluid: &'a Fluid,
    /// The host's velocity, interleaved [m/s].
    pub velocity: &'a [Real],
    /// Density at entry i of the arrays [kg/m³].
    pub density: &'a D,
    /// Where the arrays hold each disk cell.
    pub layout: Layout,
}

/// Evaluates every cell of `disk` of `rotor` at `controls` in parallel chunks into the buffers
/// of `evaluation` and returns the chunk summaries combined in chunk order (deterministic for
/// any thread count). The implicit coefficient only if `implicit`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<D: Fn(usize) -> Real + Sync>(
    pool: &rayon::ThreadPool,
    rotor: &Rotor,
    disk: &Disk,
    evaluation: &mut Evaluation,
    controls: &Controls,
    flow: &Flow<'_, D>,
    implicit: bool,
    chunks: &mut Vec<Summary>,
) -> Summary {
    let Evaluation {
        forces,
        implicit: coefficients,
        records,
        ..
    } = evaluation;
    let normal = disk.frame().normal;
    let columns = disk.columns();
    let owned = disk.owned_cells().len();
    let hinge_offset = rotor.flap.is_computed().then_some(rotor.flap.hinge_offset);
    pool.install(|| {
        forces
            .par_chunks_mut(CHUNK)
            .zip(coefficients.par_chunks_mut(CHUNK))
            .zip(records.par_chunks_mut(CHUNK))
            .zip(disk.cells().par_chunks(CHUNK))
            .enumerate()
            .map(|(k, (((forces, coefficients), records), cells))| {
                let mut summary = Summary::default();
                for (i, cell) in cells.iter().enumerate() {
                    let at = flow.layout.index(cell);
                    let rho = (flow.density)(at);
                    let u = match columns {
                        None => vector_at(flow.velocity, at),
                        Some(columns) => stencil::velocity(columns.reads(k * CHUNK + i), |e| {
                            vector_at(flow.velocity, flow.layout.pick(e.cell, e.slot))
                        }),
                    };
                    let valid = u.iter().all(|v| v.is_finite()) && rho.is_finite() && rho > 0.0;
                    if !valid {
                        summary.bad_input = summary.bad_input.or(Some(k * CHUNK + i));
                        continue;
                    }
                    let result =
                        cell_source(rotor, normal, flow.fluid, controls, cell, u, rho, implicit);
                    let finite =
                        result.force.iter().all(|v| v.is_finite()) && result.implicit.is_finite();
                    if !finite && summary.non_finite.is_none() {
                        summary.non_finite = Some(k * CHUNK + i);
                    }
                    if k * CHUNK + i < owned {
                        summary.sums.add_cell(
                            cell,
                            &result.force,
                            (result.record.dt, result.record.dq),
                            hinge_offset,
                            (rho, -u.dot(&normal)),
                        );
                        summary.clamps.record(result.clamped);
                    }
                    forces[i] = result.force;
                    coefficients[i] = result.implicit;
                    records[i] = result.record;
                }
                summary
            })
            .collect_into_vec(chunks)
    });
    let mut total = Summary::default();
    for chunk in chunks.iter() {
        total.sums.merge(&chunk.sums);
        total.clamps.merge(&chunk.clamps);
        total.bad_input = total.bad_input.or(chunk.bad_input);
        total.non_finite = total.non_finite.or(chunk.non_finite);
    }
    total
}
