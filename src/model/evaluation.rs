//! One evaluation of a rotor: its disk cells' blade elements in parallel chunks with a
//! deterministic sum, on the host's flow as one `compute_sources` call gave it ([`Pass`]: the
//! call's fixed context), and the global loads from the sums.

use rayon::prelude::*;

use super::reduction::{sum_all, sum_one, Reduced, Reducer};
use super::runtime::LastEvaluation;
use crate::airfoil::ClampCounts;
use crate::disk::{stencil, Disk, DiskCell};
use crate::geometry::DiskFrame;
use crate::physics::blade_element::cell_source;
use crate::physics::loads::{self, LoadsAt, PartialSums, RotorLoads};
use crate::physics::motion::Controls;
use crate::physics::record::DiskRecord;
use crate::rotor::{Fluid, Rotor};
use crate::util::error::Error;
use crate::util::math::{vector_at, Real, Vector3};

/// Disk cells per parallel work item. Fixed, so that the chunk sums (and the totals) do not
/// depend on the number of threads.
const CHUNK: usize = 2048;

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
    /// The sums' tangents ∂/∂θ0, ∂/∂θ1c, ∂/∂θ1s at the frozen flow, if asked for.
    pub pitch_tangents: Option<[PartialSums; 3]>,
    /// The sums' tangents ∂/∂β0, ∂/∂β1c, ∂/∂β1s at the frozen flow, if asked for.
    pub flap_tangents: Option<[PartialSums; 3]>,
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

/// The fixed context of one `compute_sources` call: the worker threads, the host's flow, the
/// parallel host's reduction, the reference density and the reused chunk buffer.
pub(crate) struct Pass<'a, D: Fn(usize) -> Real + Sync> {
    /// The model's worker threads.
    pub pool: &'a rayon::ThreadPool,
    /// The host's velocity and density.
    pub flow: Flow<'a, D>,
    /// The sum across ranks, if the host is parallel.
    pub reducer: Option<&'a Reducer>,
    /// The configuration's density where the host passed none (else the loads use the
    /// area-weighted mean of the host's).
    pub reference: Option<Real>,
    /// Per-chunk summaries, reused.
    pub chunks: Vec<Summary>,
    /// The model follows the flap equations in time (their accelerations enter the hub loads).
    pub in_time: bool,
    /// The first failure of the host's reduction in this call: from then on no reduction is
    /// made (on any rank: they all fail at the same one) and the global loads are NaN, so the
    /// stage in progress ends at once and the call returns this error.
    pub failure: Option<Error>,
}

impl<D: Fn(usize) -> Real + Sync> Pass<'_, D> {
    /// Evaluates every cell of `disk` of `rotor` at `controls` in parallel chunks into `out`
    /// and returns the chunk summaries combined in chunk order (deterministic for any thread
    /// count). The implicit coefficient only if `implicit`.
    pub fn evaluate(
        &mut self,
        rotor: (&Rotor, &Disk),
        out: &mut LastEvaluation,
        controls: &Controls,
        implicit: bool,
    ) -> Summary {
        self.evaluate_chunks::<false, false>(rotor, out, controls, implicit)
    }

    /// As [`Pass::evaluate`], with the tangents of the sums in the pitch controls in the
    /// same pass (each cell's α-slope times 1, cos ψ, sin ψ) and, if `flapping`, in the
    /// flapping angles (each cell's flap slopes): the trim's Jacobian columns.
    pub fn evaluate_with_tangents(
        &mut self,
        rotor: (&Rotor, &Disk),
        out: &mut LastEvaluation,
        controls: &Controls,
        (implicit, flapping): (bool, bool),
    ) -> Summary {
        match flapping {
            true => self.evaluate_chunks::<true, true>(rotor, out, controls, implicit),
            false => self.evaluate_chunks::<true, false>(rotor, out, controls, implicit),
        }
    }

    fn evaluate_chunks<const TANGENTS: bool, const FLAP: bool>(
        &mut self,
        (rotor, disk): (&Rotor, &Disk),
        out: &mut LastEvaluation,
        controls: &Controls,
        implicit: bool,
    ) -> Summary {
        let LastEvaluation {
            forces,
            implicit: coefficients,
            records,
            ..
        } = out;
        let flow = &self.flow;
        self.pool.install(|| {
            forces
                .par_chunks_mut(CHUNK)
                .zip(coefficients.par_chunks_mut(CHUNK))
                .zip(records.par_chunks_mut(CHUNK))
                .zip(disk.cells().par_chunks(CHUNK))
                .enumerate()
                .map(|(k, (((forces, coefficients), records), cells))| {
                    let first = k * CHUNK;
                    let out = (forces, coefficients, records);
                    let cells = (first, cells);
                    evaluate_chunk::<D, TANGENTS, FLAP>(
                        (rotor, disk),
                        flow,
                        controls,
                        implicit,
                        cells,
                        out,
                    )
                })
                .collect_into_vec(&mut self.chunks)
        });
        let mut total = Summary {
            pitch_tangents: TANGENTS.then(Default::default),
            flap_tangents: FLAP.then(Default::default),
            ..Summary::default()
        };
        for chunk in &self.chunks {
            total.sums.merge(&chunk.sums);
            total.clamps.merge(&chunk.clamps);
            total.bad_input = total.bad_input.or(chunk.bad_input);
            total.non_finite = total.non_finite.or(chunk.non_finite);
            if let (Some(total), Some(chunk)) = (&mut total.pitch_tangents, &chunk.pitch_tangents) {
                total.iter_mut().zip(chunk).for_each(|(t, c)| t.merge(c));
            }
            if let (Some(total), Some(chunk)) = (&mut total.flap_tangents, &chunk.flap_tangents) {
                total.iter_mut().zip(chunk).for_each(|(t, c)| t.merge(c));
            }
        }
        total
    }

    /// The loads of `rotor` (its disk at `frame`) at `controls` from this rank's `sums`, summed
    /// over the ranks first (without the advance speed, which the trim controller and the
    /// flap equations do not use); NaN once a reduction of the call has failed.
    pub fn global_loads(
        &mut self,
        rotor: &Rotor,
        frame: &DiskFrame,
        controls: &Controls,
        mut sums: PartialSums,
    ) -> RotorLoads {
        self.reduce(std::slice::from_mut(&mut sums), &mut Vec::new());
        self.loads(rotor, frame, controls, &sums)
    }

    /// Sums `sums` over the ranks in one reduction (`buffer` its scratch); NaN once a
    /// reduction of the call has failed.
    pub fn reduce(&mut self, sums: &mut [PartialSums], buffer: &mut Vec<Real>) {
        if self.failure.is_none() {
            self.failure = match &mut *sums {
                [one] => sum_one(one, self.reducer),
                many => sum_all(many, self.reducer, buffer),
            }
            .err();
        }
        if self.failure.is_some() {
            for s in sums.iter_mut() {
                s.unpack(&[Real::NAN; PartialSums::LEN]);
            }
        }
    }

    /// The loads of `rotor` (its disk at `frame`) at `controls` from globally summed `sums`.
    pub fn loads(
        &self,
        rotor: &Rotor,
        frame: &DiskFrame,
        controls: &Controls,
        sums: &PartialSums,
    ) -> RotorLoads {
        let at = LoadsAt {
            flapping: &controls.flapping,
            rates: &controls.rates,
            speed: controls.speed,
            advance_speed: None,
            in_time: self.in_time,
        };
        loads::finish(rotor, frame, &at, sums, self.reference)
    }
}

/// Evaluates the disk cells `cells` (the first is disk cell `first`) into the chunk's buffers
/// `out` (forces, implicit coefficients, records), and sums this rank's cells.
fn evaluate_chunk<D: Fn(usize) -> Real + Sync, const TANGENTS: bool, const FLAP: bool>(
    (rotor, disk): (&Rotor, &Disk),
    flow: &Flow<'_, D>,
    controls: &Controls,
    implicit: bool,
    (first, cells): (usize, &[DiskCell]),
    (forces, coefficients, records): (&mut [Vector3], &mut [Real], &mut [DiskRecord]),
) -> Summary {
    let normal = disk.frame().normal;
    let owned = disk.owned_cells().len();
    let hinge_offset = rotor.flap.is_computed().then_some(rotor.flap.hinge_offset);
    let columns = disk.columns();
    let mut summary = Summary {
        pitch_tangents: TANGENTS.then(Default::default),
        flap_tangents: FLAP.then(Default::default),
        ..Summary::default()
    };
    for (i, cell) in cells.iter().enumerate() {
        let k = first + i;
        let at = flow.layout.index(cell);
        let rho = (flow.density)(at);
        let u = match columns {
            None => vector_at(flow.velocity, at),
            Some(columns) => stencil::velocity(columns.reads(k), |e| {
                vector_at(flow.velocity, flow.layout.pick(e.cell, e.slot))
            }),
        };
        let valid = u.iter().all(|v| v.is_finite()) && rho.is_finite() && rho > 0.0;
        if !valid {
            summary.bad_input = summary.bad_input.or(Some(k));
            continue;
        }
        let fluid = flow.fluid;
        let result =
            cell_source::<TANGENTS, FLAP>(rotor, normal, fluid, controls, cell, u, rho, implicit);
        let finite = result.force.iter().all(|v| v.is_finite()) && result.implicit.is_finite();
        if !finite && summary.non_finite.is_none() {
            summary.non_finite = Some(k);
        }
        if k < owned {
            summary.sums.add_cell(
                cell,
                &result.force,
                (result.record.dt, result.record.dq),
                hinge_offset,
                (rho, -u.dot(&normal)),
            );
            summary.clamps.record(result.clamped);
            if let Some(tangents) = &mut summary.pitch_tangents {
                let slope = &result.alpha_slope;
                // ∂α/∂θ0 = 1, ∂α/∂θ1c = cos ψ, ∂α/∂θ1s = sin ψ.
                for (t, w) in tangents.iter_mut().zip([1.0, cell.cos_psi, cell.sin_psi]) {
                    t.add_loads(
                        cell,
                        &(slope.force * w),
                        (slope.dt * w, slope.dq * w),
                        hinge_offset,
                    );
                }
            }
            if let Some(tangents) = &mut summary.flap_tangents {
                for (t, slope) in tangents.iter_mut().zip(&result.flap_slopes) {
                    t.add_loads(cell, &slope.force, (slope.dt, slope.dq), hinge_offset);
                }
            }
        }
        forces[i] = result.force;
        coefficients[i] = result.implicit;
        records[i] = result.record;
    }
    summary
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::physics::blade_element::CellResult;
    use crate::rotor::blade::Flapping;

    #[test]
    fn the_flap_slopes_are_the_derivatives_of_the_cell_loads_in_the_flapping() {
        // A hinged rotor with δ3, Prandtl's loss factor (which moves with φ) in an edgewise
        // flow with a radial component: on the shipped NACA 23012 over α, Re and Mach, and on
        // a table without a Mach axis under the Kármán–Tsien correction (its own Mach term).
        let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let naca = manifest.join("airfoils/naca23012.json");
        flap_slopes_against_central_differences(naca.to_str().unwrap(), "none");
        let dir = std::env::temp_dir().join(format!("vbm-flap-slopes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let single = dir.join("single.json");
        let table = r#"{"format": "vbm-airfoil", "version": 1, "name": "single",
            "provenance": {"source": "test table"},
            "tables": [{"cl": [[-180, 0], [-20, -1.2], [-5, -0.45], [0, 0.05], [4, 0.5],
                               [8, 0.92], [12, 1.25], [20, 1.1], [180, 0]],
                        "cd": [[-180, 0.05], [-10, 0.02], [0, 0.008], [6, 0.011],
                               [12, 0.03], [180, 0.05]]}]}"#;
        std::fs::write(&single, table).unwrap();
        flap_slopes_against_central_differences(single.to_str().unwrap(), "karman-tsien");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn flap_slopes_against_central_differences(airfoil: &str, compressibility: &str) {
        let text = r#"{"fluid": {"density": 1.225, "viscosity": 1.81e-5, "speed_of_sound": 340.3},
          "rotors": [{"name": "hinged", "centre": [0, 0, 0], "tip_radius": 5.0,
            "root_radius": 1.0, "thickness": 0.3, "blades": 4, "rpm": 350, "rotation": "ccw",
            "blade": {"stations": [
              {"r_over_R": 0.2, "chord": 0.35, "twist_deg": 4.0, "airfoil": "a"},
              {"r_over_R": 1.0, "chord": 0.35, "twist_deg": -4.0, "airfoil": "a"}]},
            "airfoils": {"a": "AIRFOIL"}, "compressibility": "CORRECTION",
            "pitch": {"collective_deg": 7.0, "cyclic_cos_deg": 1.0, "cyclic_sin_deg": -2.0},
            "tip_loss": {"model": "prandtl"},
            "flapping": {"model": "hinged", "hinge_offset": 0.04, "lock_number": 8.0,
                         "delta3_deg": 20.0}}]}"#;
        let text = text
            .replace("AIRFOIL", airfoil)
            .replace("CORRECTION", compressibility);
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut model = Model::from_json(&text, dir, Some(1)).unwrap();
        let corrected = compressibility != "none";
        assert_eq!(
            model.rotors()[0].compressibility[0] != Default::default(),
            corrected
        );
        let (mut centres, mut volumes) = (Vec::new(), Vec::new());
        for i in 0..40 {
            for j in 0..40 {
                let (x, y) = (
                    -5.0 + 0.25 * (i as Real + 0.5),
                    -5.0 + 0.25 * (j as Real + 0.5),
                );
                centres.extend([x, y, 0.0]);
                volumes.push(0.25 * 0.25 * 0.3);
            }
        }
        model.set_cells(&centres, &volumes).unwrap();
        let (rotor, disk) = (&model.rotors()[0], model.disk(0).unwrap());
        let state = model.rotor_state(0).unwrap();
        let controls = Controls {
            pitch: state.pitch,
            flapping: Flapping::from_array([0.05, 0.02, -0.03]),
            speed: state.speed,
            ..Controls::default()
        };
        let fluid = model.fluid();
        let normal = disk.frame().normal;
        let flow = |c: &DiskCell| {
            let x = c.offset;
            Vector3::new(40.0 + 2.0 * x.y, 1.5 - 0.5 * x.x, -6.0 - 0.8 * x.x)
        };
        let delta = 1e-7;
        let mut checked = 0;
        for cell in disk.cells() {
            let u = flow(cell);
            let at = |c: &Controls| {
                cell_source::<false, false>(rotor, normal, &fluid, c, cell, u, 1.2, false)
            };
            let exact =
                cell_source::<true, true>(rotor, normal, &fluid, &controls, cell, u, 1.2, false);
            for k in 0..3 {
                let moved = |h: Real| {
                    let mut x = controls.to_array();
                    x[3 + k] += h;
                    at(&controls.with_values(x))
                };
                let (up, down) = (moved(delta), moved(-delta));
                let difference = |f: fn(&CellResult) -> Real| (f(&up) - f(&down)) / (2.0 * delta);
                let slope = &exact.flap_slopes[k];
                let scale = slope.dt.abs().max(slope.dq.abs()).max(1.0);
                let pairs = [
                    (slope.dt, difference(|r| r.record.dt)),
                    (slope.dq, difference(|r| r.record.dq)),
                    (slope.force.x, difference(|r| r.force.x)),
                    (slope.force.y, difference(|r| r.force.y)),
                    (slope.force.z, difference(|r| r.force.z)),
                ];
                for (n, (a, b)) in pairs.into_iter().enumerate() {
                    let force_scale = if n < 2 { scale } else { scale * cell.share };
                    assert!(
                        (a - b).abs() <= 1e-6 * force_scale,
                        "{airfoil}: cell {} (r {:.3}, ψ {:.3}), β{k}, entry {n}: {a} vs {b}",
                        cell.cell,
                        cell.r,
                        cell.psi
                    );
                }
            }
            checked += 1;
        }
        assert!(checked > 500, "{checked} cells");
    }
}
