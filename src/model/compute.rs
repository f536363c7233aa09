//! `compute_sources`: one call as a pipeline of named stages over one evaluation context
//! ([`Pass`]), with nothing kept unless every stage succeeds on every rank (the stages evaluate
//! into spare buffers and change the rotors' run-time state; a failure puts the state back as it
//! was before the call and leaves the last evaluation, records included, untouched):
//!
//! 1. [`Call::evaluate_all`]: every rotor at its current angles; bad input anywhere (on any
//!    rank) stops the call;
//! 2. [`Call::step_in_time`]: after an `advance`, the flap equations over the pending time step
//!    on the frozen flow, every rotor's new state found before any is kept;
//! 3. [`Call::update_trims`]: the trim controllers that are due, on the frozen flow;
//! 4. [`Call::finish_loads`]: the loads and clamp counts of every rotor, in one reduction;
//!
//! then the spare buffers become the last evaluation and the sources are written from the
//! rotors' forces ([`Model::write_sources`]). A host reduction that fails stops the stage in
//! progress at once (no further reduction is made) and fails the call the same way on every
//! rank.

use rayon::prelude::*;

use super::diagnose::check_summary;
use super::evaluation::{Flow, Layout, Pass, Summary};
use super::line;
use super::reduction::sum_all;
use super::runtime::{LastEvaluation, RotorRuntime, RuntimeMark};
use super::{Clock, Model};
use crate::airfoil::ClampCounts;
use crate::disk::{Disk, Entry};
use crate::physics::drive::{self, DriveFailure};
use crate::physics::flap::FlapMoments;
use crate::physics::flap_dynamics::{self, FlapState, StepFailure};
use crate::physics::loads::{self, LoadsAt, PartialSums, RotorLoads};
use crate::physics::motion::{Controls, HubRates, Rates};
use crate::physics::table_disk;
use crate::physics::trim::{self, Trim};
use crate::rotor::{Loading, Rotor, TrimMode, TrimSettings};
use crate::util::error::{Error, Result};
use crate::util::math::{vector_at, Real};

/// The per-call buffers of `compute_sources`, reused from call to call: per rotor the summary
/// of its current evaluation and its bad-input flag, and the buffer of the reductions.
#[derive(Default)]
pub(super) struct Scratch {
    summaries: Vec<Summary>,
    flags: Vec<Real>,
    totals: Vec<(PartialSums, ClampCounts)>,
    buffer: Vec<Real>,
    /// Per-chunk summaries of one evaluation.
    chunks: Vec<Summary>,
    /// Per rotor, its run-time state before the call.
    marks: Vec<RuntimeMark>,
}

/// An actuator line's kernel sums of one call begin in the reduction buffer after the rotors'
/// bad-input flags at this offset (per line rotor, in rotor order).
fn line_offsets(rotors: &[Rotor]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut next = rotors.len();
    rotors.iter().enumerate().filter_map(move |(i, r)| {
        r.line().map(|_| {
            let at = next;
            next += line::SUMS * line::element_count(r);
            (i, at)
        })
    })
}

/// Host cells per parallel work item when the sources are written.
const SOURCE_BLOCK: usize = 8192;

/// Step \[rad] along a pitch tangent of the sums at which the trim's loads are differenced:
/// they are affine in the sums, so any step gives the derivative; this one keeps round-off
/// small beside the outputs.
const TANGENT_STEP: Real = 1e-3;
/// The step [rad] of the difference along a flapping tangent, which also moves the angle
/// where the loads take it: small, for the loads are not affine in the flapping.
const FLAP_TANGENT_STEP: Real = 1e-6;

impl Model {
    /// Evaluates every rotor at the host's `velocity` (3n values [m/s]) and `density` (n
    /// values [kg/m³], or `None` for the configuration's density), and writes the momentum
    /// source per unit volume into `source` (3n values [N/m³]; a cell in several disks gets
    /// the sum) and, if given, ∂(S·n)/∂(u·n) summed over rotors into `implicit` (n values,
    /// ≤ 0). Nothing is written unless every check passes.
    pub fn compute_sources(
        &mut self,
        velocity: &[Real],
        density: Option<&[Real]>,
        source: &mut [Real],
        implicit: Option<&mut [Real]>,
    ) -> Result<()> {
        self.compute(Layout::Dense, velocity, density, source, implicit)
    }

    /// [`Model::compute_sources`] for the disk cells only, at a cost that does not grow with
    /// the mesh: `cells` is [`Model::disk_cells`] (checked: it changes when a disk moves) and
    /// entry i of `velocity` (3m), `density` (m), `source` (3m) and `implicit` (m) belongs to
    /// host cell `cells[i]`. The values are those of the dense call, bit for bit.
    pub fn compute_sources_sparse(
        &mut self,
        cells: &[usize],
        velocity: &[Real],
        density: Option<&[Real]>,
        source: &mut [Real],
        implicit: Option<&mut [Real]>,
    ) -> Result<()> {
        let call = "compute_sources_sparse";
        let count = self.disk_cells.len();
        if cells.len() != count {
            return Err(Error::size(format!(
                "{} cells given, but the disks hold {count}; ask for them again (disk_cells) after set_cells, the cell geometry or a pose change",
                cells.len()
            ))
            .in_call(call));
        }
        if let Some(i) = (0..count).find(|&i| cells[i] != self.disk_cells[i]) {
            return Err(Error::order(format!(
                "entry {i} is cell {}, but the disks' cell {i} is {}; ask for the cells again (disk_cells) after set_cells, the cell geometry or a pose change",
                cells[i], self.disk_cells[i]
            ))
            .in_call(call));
        }
        self.compute(Layout::Sparse, velocity, density, source, implicit)
    }

    fn compute(
        &mut self,
        layout: Layout,
        velocity: &[Real],
        density: Option<&[Real]>,
        source: &mut [Real],
        implicit: Option<&mut [Real]>,
    ) -> Result<()> {
        let n = self.check_arrays(
            layout,
            velocity,
            density,
            source.len(),
            implicit.as_ref().map(|s| s.len()),
        )?;
        let fluid = self.fluid;
        let density_at = |c: usize| density.map_or(fluid.density, |d| d[c]);
        // Buffers reused from call to call; the state as it was, to put back on a failure.
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch
            .marks
            .resize_with(self.runtimes.len(), RuntimeMark::default);
        for (mark, runtime) in scratch.marks.iter_mut().zip(&self.runtimes) {
            mark.set(runtime);
        }
        let clock = self.clock;
        self.match_trial_buffers();
        let mut call = Call {
            rotors: &self.rotors,
            disks: &self.disks,
            runtimes: &mut self.runtimes,
            last: &mut self.trial,
            pass: Pass {
                pool: &self.pool,
                flow: Flow {
                    fluid: &fluid,
                    velocity,
                    density: &density_at,
                    layout,
                },
                reducer: self.reducer.as_ref(),
                reference: density.is_none().then_some(fluid.density),
                chunks: std::mem::take(&mut scratch.chunks),
                in_time: self.clock.is_some(),
                failure: None,
            },
            implicit: implicit.is_some(),
            density,
            step_failed: false,
        };
        let outcome = call.run(&mut self.clock, &mut scratch);
        let step_failed = call.step_failed;
        scratch.chunks = std::mem::take(&mut call.pass.chunks);
        if let Err(e) = outcome {
            for (runtime, mark) in self.runtimes.iter_mut().zip(&scratch.marks) {
                mark.restore(runtime);
            }
            if !step_failed {
                self.clock = clock;
            }
            self.scratch = scratch;
            return Err(e);
        }
        std::mem::swap(&mut self.last, &mut self.trial);
        for runtime in &mut self.runtimes {
            runtime.trim.keep_latest();
        }
        self.check_stops();
        self.check_speeds();
        self.write_sources(layout, &mut source[..3 * n], implicit);
        self.scratch = scratch;
        Ok(())
    }

    /// Sizes the buffers a call evaluates into like the last evaluation's (only after a disk
    /// changed): a call that fails leaves the last evaluation as it was.
    fn match_trial_buffers(&mut self) {
        self.trial
            .resize_with(self.last.len(), LastEvaluation::default);
        for (trial, last) in self.trial.iter_mut().zip(&self.last) {
            if trial.forces.len() != last.forces.len() {
                trial.clone_from(last);
            }
        }
    }

    /// Records, per rotor whose speed was moved from its configured one (by the host, an rpm
    /// trim or its drive), whether its blade sections now look up the airfoil tables beyond
    /// their Reynolds or Mach range (held at the edge there): the rotor's warning while it lasts.
    fn check_speeds(&mut self) {
        for (i, warning) in self.speed_warnings.iter_mut().enumerate() {
            let (rotor, speed) = (&self.rotors[i], self.runtimes[i].controls.speed);
            let c = self.last[i].clamps;
            let outside = c.reynolds.max(c.mach);
            *warning = (speed != rotor.omega && outside > 0 && c.lookups > 0).then(|| {
                let rpm = |w: Real| w * 60.0 / std::f64::consts::TAU;
                let what = if c.reynolds >= c.mach { "Reynolds" } else { "Mach" };
                format!(
                    "rotor \"{}\": at {:.1} rpm (configured {:.1}), {:.1} % of the blade sections lie outside the airfoil tables' {what} range and take the coefficients of its edge; give tables that cover the speed, or bound it (trim.rpm_limits)",
                    rotor.name,
                    rpm(speed),
                    rpm(rotor.omega),
                    100.0 * outside as Real / c.lookups as Real
                )
            });
        }
    }

    /// Records, per rotor, whether its blades are past their flap stop after this call: the
    /// latest contact stays as the rotor's warning.
    fn check_stops(&mut self) {
        let time = self.clock.map(|c| c.time);
        for (i, warning) in self.stop_warnings.iter_mut().enumerate() {
            let (rotor, flapping) = (&self.rotors[i], &self.runtimes[i].controls.flapping);
            let flap = rotor.flap_settings();
            let Some(past) = flap.past_stop(flapping) else {
                continue;
            };
            let stop = flap.stop.unwrap_or_default().to_degrees();
            let when = time.map_or("in the steady solution".to_string(), |t| {
                format!("at t = {t} s")
            });
            let what = if flap.model == crate::rotor::FlapModel::Gimbal {
                "the gimbal's tilt"
            } else {
                "a blade's flap angle"
            };
            *warning = Some(format!(
                "rotor \"{}\": {what} reached its stop of {stop}° {when}, {:.3}° past it; the stop spring holds it (raise flapping.stop_deg or lower the load)",
                rotor.name,
                past.to_degrees()
            ));
        }
    }

    /// Writes every entry's source (0 outside the disks) and implicit coefficient from the
    /// rotors' latest forces, entries laid out by `layout`: in parallel blocks of entries,
    /// each block finding its disk cells by binary search (disks are sorted by cell, and so
    /// by slot), rotors added in order — the same sums in the same order as a serial loop, in
    /// either layout; then each actuator line's, at the cells its kernels touched only.
    fn write_sources(&self, layout: Layout, source: &mut [Real], implicit: Option<&mut [Real]>) {
        let block = |first: usize, source: &mut [Real], mut implicit: Option<&mut [Real]>| {
            source.fill(0.0);
            if let Some(imp) = implicit.as_deref_mut() {
                imp.fill(0.0);
            }
            for (disk, last) in self.disks.iter().zip(&self.last) {
                if disk.line().is_none() {
                    load_block(disk, last, layout, first, source, implicit.as_deref_mut());
                }
            }
        };
        self.pool.install(|| match implicit {
            Some(imp) => source
                .par_chunks_mut(3 * SOURCE_BLOCK)
                .zip(imp.par_chunks_mut(SOURCE_BLOCK))
                .enumerate()
                .for_each(|(b, (s, i))| block(b * SOURCE_BLOCK, s, Some(i))),
            None => source
                .par_chunks_mut(3 * SOURCE_BLOCK)
                .enumerate()
                .for_each(|(b, s)| block(b * SOURCE_BLOCK, s, None)),
        });
        for (disk, last) in self.disks.iter().zip(&self.last) {
            if disk.line().is_none() {
                continue;
            }
            for &c in &last.touched {
                let (cell, force) = (&disk.cells()[c as usize], &last.forces[c as usize]);
                let at = layout.index(cell);
                for k in 0..3 {
                    source[3 * at + k] -= force[k] * cell.inv_volume;
                }
            }
        }
    }

    /// The number of entries of the call's arrays, after checking that the call may be made
    /// and that every array has the entries it needs.
    fn check_arrays(
        &self,
        layout: Layout,
        velocity: &[Real],
        density: Option<&[Real]>,
        source: usize,
        implicit: Option<usize>,
    ) -> Result<usize> {
        let (function, entries) = match layout {
            Layout::Dense => ("compute_sources", "cells"),
            Layout::Sparse => ("compute_sources_sparse", "disk cells"),
        };
        let Some(cell_count) = self.cells.as_ref().map(|c| c.1.len()) else {
            return Err(Error::order(format!(
                "{function} was called before set_cells: register the cells first"
            ))
            .in_call(function));
        };
        let n = match layout {
            Layout::Dense => cell_count,
            Layout::Sparse => self.disk_cells.len(),
        };
        if let Some((rotor, _)) = self
            .rotors
            .iter()
            .zip(&self.selections)
            .find(|(_, s)| s.is_floating() && self.geometry.is_none())
        {
            return Err(Error::order(format!(
                "rotor \"{}\" is a floating disk: register the cells' geometry (set_cell_boxes or set_cell_polyhedra) before computing sources",
                rotor.name
            )));
        }
        // `per` values per cell; the message is only formatted on a mismatch (this runs in
        // every call, which allocates nothing).
        let expect = |what: &str, got: usize, per: usize| {
            if got == per * n {
                return Ok(());
            }
            let counted = if per == 1 {
                format!("one per {}", &entries[..entries.len() - 1])
            } else {
                format!("{per} × {n}")
            };
            Err(Error::size(format!(
                "{got} {what} values for {n} {entries}; expected {} ({counted})",
                per * n
            ))
            .in_call(function))
        };
        expect("velocity", velocity.len(), 3)?;
        expect("source", source, 3)?;
        if let Some(d) = density {
            expect("density", d.len(), 1)?;
        }
        if let Some(len) = implicit {
            expect("implicit-coefficient", len, 1)?;
        }
        Ok(n)
    }
}

/// Adds the forces (and implicit coefficients) of one rotor's disk cells, evaluated into
/// `last`, to the block of entries that starts at `first` (`source` 3 per entry).
fn load_block(
    disk: &Disk,
    last: &LastEvaluation,
    layout: Layout,
    first: usize,
    source: &mut [Real],
    mut implicit: Option<&mut [Real]>,
) {
    let end = first + source.len() / 3;
    // Entry `at` gets the force (and implicit coefficient) of disk cell `from`, times the
    // weights.
    let mut load = |at: usize, from: usize, weight: Real, implicit_weight: Real| {
        let (c, force) = (at - first, &last.forces[from]);
        for k in 0..3 {
            source[3 * c + k] -= force[k] * weight;
        }
        if let Some(imp) = implicit.as_deref_mut() {
            imp[c] += last.implicit[from] * implicit_weight;
        }
    };
    match disk.columns() {
        Some(columns) => {
            let targets = columns.targets();
            let at = |t: &Entry| layout.pick(t.cell, t.slot);
            let lo = targets.partition_point(|t| at(t) < first);
            let hi = targets.partition_point(|t| at(t) < end);
            for t in &targets[lo..hi] {
                load(at(t), t.from, t.weight, t.implicit_weight);
            }
        }
        None => {
            let cells = disk.cells();
            let lo = cells.partition_point(|d| layout.index(d) < first);
            let hi = cells.partition_point(|d| layout.index(d) < end);
            for (k, cell) in cells.iter().enumerate().take(hi).skip(lo) {
                load(layout.index(cell), k, cell.inv_volume, 1.0);
            }
        }
    }
}

/// One `compute_sources` call in progress: the model's rotors split into what the call reads
/// (their configuration and located disks) and what it changes (their run-time state and last
/// evaluation), and the call's context.
struct Call<'a, D: Fn(usize) -> Real + Sync> {
    rotors: &'a [Rotor],
    disks: &'a [Disk],
    runtimes: &'a mut [RotorRuntime],
    last: &'a mut [LastEvaluation],
    pass: Pass<'a, D>,
    /// The host wants the implicit coefficient.
    implicit: bool,
    /// The host's density, for the messages of bad input.
    density: Option<&'a [Real]>,
    /// The flap equations failed over the pending time step (which is then cancelled).
    step_failed: bool,
}

impl<D: Fn(usize) -> Real + Sync> Call<'_, D> {
    /// The stages in order; the first error ends the call (the caller puts the state back).
    fn run(&mut self, clock: &mut Option<Clock>, scratch: &mut Scratch) -> Result<()> {
        self.check_lines_advanced(clock)?;
        let pending = clock.map_or(0.0, |c| c.pending);
        self.load_table_disks(scratch)?;
        self.evaluate_all(clock, scratch)?;
        self.step_in_time(clock, scratch)?;
        self.update_trims(pending, scratch)?;
        self.finish_loads(scratch)
    }

    /// Stage 0: every table-driven disk's load for this call, from its curve on the flow it is
    /// given (one reduction for all of them; [`table_disk`]).
    fn load_table_disks(&mut self, scratch: &mut Scratch) -> Result<()> {
        let rotors = self.rotors;
        let is_table = |&i: &usize| {
            matches!(
                rotors[i].loading(),
                Loading::PropellerCurve(_) | Loading::CtCurve(_)
            )
        };
        // Allocation-free: the rotors are picked out again in each loop.
        let tables = || (0..rotors.len()).filter(is_table).enumerate();
        let count = tables().count();
        if count == 0 {
            return Ok(());
        }
        scratch.flags.clear();
        scratch.flags.resize(count * table_disk::SUMS, 0.0);
        let flow = &self.pass.flow;
        for (k, i) in tables() {
            let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
            let sums = &mut scratch.flags[k * table_disk::SUMS..(k + 1) * table_disk::SUMS];
            let normal = disk.frame().normal;
            for cell in disk.owned_cells() {
                let at = flow.layout.index(cell);
                let u = vector_at(flow.velocity, at);
                table_disk::add(rotor, normal, cell, u, (flow.density)(at), sums);
            }
        }
        sum_all(&mut scratch.flags, self.pass.reducer, &mut scratch.buffer)?;
        for (k, i) in tables() {
            let sums = &scratch.flags[k * table_disk::SUMS..(k + 1) * table_disk::SUMS];
            let runtime = &mut self.runtimes[i];
            let (speed, advance) = (runtime.controls.speed, runtime.advance_speed);
            let load = table_disk::load(&self.rotors[i], sums, speed, advance, self.pass.reference);
            runtime.controls.disk_load = load;
        }
        Ok(())
    }

    /// Every actuator line moves in time: a call without an `advance` since the last is an
    /// error.
    fn check_lines_advanced(&self, clock: &Option<Clock>) -> Result<()> {
        let pending = clock.map_or(0.0, |c| c.pending);
        match self.rotors.iter().find(|r| r.line().is_some()) {
            Some(rotor) if pending <= 0.0 => Err(Error::order(format!(
                "rotor \"{}\" is an actuator line: its blades move with time, so every compute_sources follows an advance (the time step); call advance(dt) first, or give the rotor \"actuator\": \"disk\" for a steady solution",
                rotor.name
            ))),
            _ => Ok(()),
        }
    }

    /// Stage 1: every rotor at its current angles into its last evaluation, with its summary
    /// in `scratch`; bad input in any rotor on any rank is an error on every rank. An actuator
    /// line sits at the middle of the `pending` step \[s] and moves to its end: its kernel sums
    /// go through the same reduction as the flags, then its elements are evaluated.
    fn evaluate_all(&mut self, clock: &mut Option<Clock>, scratch: &mut Scratch) -> Result<()> {
        let pending = clock.map_or(0.0, |c| c.pending);
        scratch.summaries.clear();
        scratch.flags.clear();
        scratch.flags.resize(self.rotors.len(), 0.0);
        let runtimes = self.runtimes.iter_mut().zip(self.last.iter_mut());
        for (i, (runtime, last)) in runtimes.enumerate() {
            let rotor = (&self.rotors[i], &self.disks[i]);
            let summary = match self.rotors[i].line() {
                Some(_) => {
                    let psi = middle_azimuth(runtime, pending);
                    line::place_blades(rotor.0, runtime, runtime.azimuth, pending, last);
                    let n = line::SUMS * line::element_count(rotor.0);
                    let at = scratch.flags.len();
                    scratch.flags.resize(at + n, 0.0);
                    let sums = &mut scratch.flags[at..];
                    let (pool, flow) = (self.pass.pool, &self.pass.flow);
                    let bad = line::gather(pool, rotor, flow, psi, last, sums);
                    Summary {
                        bad_input: bad,
                        ..Summary::default()
                    }
                }
                // A rotor that stage 2 steps is evaluated again there, before its update.
                None if pending > 0.0 && steps_in_time(rotor.0) => {
                    self.pass
                        .evaluate(rotor, last, &runtime.controls, self.implicit)
                }
                None => evaluate_before_update(
                    &mut self.pass,
                    (rotor, last),
                    &runtime.controls,
                    self.implicit,
                    &runtime.trim,
                ),
            };
            let bad = summary.bad_input.is_some() || summary.non_finite.is_some();
            scratch.flags[i] = bad as u8 as Real;
            scratch.summaries.push(summary);
        }
        sum_all(&mut scratch.flags, self.pass.reducer, &mut scratch.buffer)?;
        let flow = &self.pass.flow;
        for (i, (summary, flag)) in scratch.summaries.iter().zip(&scratch.flags).enumerate() {
            let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
            check_summary((rotor, disk), summary, flow, self.density)?;
            if *flag > 0.0 {
                return Err(Error::input(format!(
                    "rotor \"{}\": bad input on another rank of the parallel host; nothing was written",
                    rotor.name
                )));
            }
        }
        for (i, at) in line_offsets(self.rotors) {
            let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
            let (runtime, last) = (&mut self.runtimes[i], &mut self.last[i]);
            let sums = &scratch.flags[at..];
            line::read_flows(rotor, disk, last, sums)?;
            line::apply_correction(runtime, last);
            let psi = middle_azimuth(runtime, pending);
            let physics = (rotor, disk.frame(), flow.fluid);
            if let Err(failure) = line::step_flapping(physics, runtime, psi, pending, last) {
                self.step_failed = true;
                let clock = clock.as_mut().expect("a line's step has a clock");
                clock.time -= pending;
                clock.pending = 0.0;
                return Err(step_failed(rotor, pending, failure));
            }
            scratch.summaries[i] = line::evaluate((rotor, disk), flow, last, sums)?;
            line::update_correction((rotor, disk, flow.fluid), runtime, last);
            let turned = runtime.azimuth + pending * runtime.controls.speed;
            runtime.azimuth = turned.rem_euclid(std::f64::consts::TAU);
        }
        Ok(())
    }

    /// Stage 2: the flap equations of every hinged or gimballed rotor over the time that
    /// `clock` holds pending, then each stepped rotor evaluated at its new state. A failed step
    /// of any rotor changes nothing but the clock, which goes back by the step.
    fn step_in_time(&mut self, clock: &mut Option<Clock>, scratch: &mut Scratch) -> Result<()> {
        let pending = clock.map_or(0.0, |c| c.pending);
        if pending <= 0.0 {
            return Ok(());
        }
        let mut stepped = Vec::with_capacity(self.rotors.len());
        for i in 0..self.rotors.len() {
            let step = self.step_rotor(i, pending, scratch.summaries[i].sums);
            if let Some(e) = self.pass.failure.take() {
                return Err(e);
            }
            match step {
                Ok(next) => stepped.push(next),
                Err(failure) => {
                    self.step_failed = true;
                    let clock = clock.as_mut().expect("a pending step has a clock");
                    clock.time -= pending;
                    clock.pending = 0.0;
                    return Err(step_failed(&self.rotors[i], pending, failure));
                }
            }
        }
        for (i, next) in stepped.into_iter().enumerate() {
            if let Some(next) = next {
                self.runtimes[i].controls = next;
                let rotor = (&self.rotors[i], &self.disks[i]);
                scratch.summaries[i] = evaluate_before_update(
                    &mut self.pass,
                    (rotor, &mut self.last[i]),
                    &next,
                    self.implicit,
                    &self.runtimes[i].trim,
                );
            }
        }
        for i in 0..self.rotors.len() {
            let step = self.step_drive(i, pending, scratch);
            if let Some(e) = self.pass.failure.take() {
                return Err(e);
            }
            if let Err(failure) = step {
                self.step_failed = true;
                let clock = clock.as_mut().expect("a pending step has a clock");
                clock.time -= pending;
                clock.pending = 0.0;
                return Err(drive_failed(&self.rotors[i], pending, failure));
            }
        }
        if let Some(clock) = clock.as_mut() {
            clock.pending = 0.0;
        }
        Ok(())
    }

    /// Rotor `i`'s drive over `dt` \[s] after its flap step (sequential: the flapping of the
    /// step's end, the speed's torques on it), then the rotor evaluated at its new speed and
    /// collective. An actuator line's torques are its elements' on the flows they read at the
    /// step's middle, its new speed and collective flown from the next step (its azimuth
    /// turned at the step's mean speed). Nothing for a rotor without a drive.
    fn step_drive(
        &mut self,
        i: usize,
        dt: Real,
        scratch: &mut Scratch,
    ) -> Result<(), DriveFailure> {
        let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
        let Some(drive) = rotor.drive() else {
            return Ok(());
        };
        let (runtime, last) = (&mut self.runtimes[i], &mut self.last[i]);
        let (controls, frame) = (runtime.controls, disk.frame());
        let pass = &mut self.pass;
        let is_line = rotor.line().is_some();
        let physics = (rotor, frame, pass.flow.fluid);
        let reference = pass.reference;
        // The aerodynamic torque driving the rotor is minus the torque the shaft must supply.
        let aero_now = match is_line {
            true => {
                -line::loads_at(physics, (&controls, &controls.flapping), last, reference).torque
            }
            false => {
                -pass
                    .global_loads(rotor, frame, &controls, scratch.summaries[i].sums)
                    .torque
            }
        };
        let aero = |speed: Real| {
            let c = Controls { speed, ..controls };
            if is_line {
                return Some(-line::loads_at(physics, (&c, &c.flapping), last, reference).torque);
            }
            let sums = pass.evaluate((rotor, disk), last, &c, false).sums;
            Some(-pass.global_loads(rotor, frame, &c, sums).torque)
        };
        let state = (controls.speed, controls.pitch.collective);
        let end = drive::step(drive, runtime.drive, state, dt, aero_now, aero)?;
        runtime.drive = end.state;
        runtime.controls.speed = end.speed;
        runtime.controls.pitch.collective = end.collective;
        if is_line {
            let turned = runtime.azimuth + 0.5 * dt * (end.speed - controls.speed);
            runtime.azimuth = turned.rem_euclid(std::f64::consts::TAU);
            return Ok(());
        }
        scratch.summaries[i] = evaluate_before_update(
            pass,
            ((rotor, disk), last),
            &runtime.controls,
            self.implicit,
            &runtime.trim,
        );
        Ok(())
    }

    /// Rotor `i`'s flap equations over `dt` \[s] from its current state, where stage 1 left
    /// this rank's `sums`: its controls at the end (`None` for prescribed flapping), or why the
    /// step failed. Keeps the step's Jacobian for the next.
    fn step_rotor(
        &mut self,
        i: usize,
        dt: Real,
        sums: PartialSums,
    ) -> Result<Option<Controls>, StepFailure> {
        let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
        let flap = rotor.flap_settings();
        // An actuator line's blades step with its evaluation.
        if !flap.is_computed() || rotor.line().is_some() {
            return Ok(None);
        }
        let (runtime, last) = (&mut self.runtimes[i], &mut self.last[i]);
        let (controls, frame) = (runtime.controls, disk.frame());
        let start = FlapState {
            flapping: controls.flapping,
            rates: controls.rates.flap,
        };
        let at = |state: &FlapState| Controls {
            flapping: state.flapping,
            rates: Rates {
                flap: state.rates,
                ..controls.rates
            },
            ..controls
        };
        let hub = HubRates::of(&controls.rates, frame);
        let pass = &mut self.pass;
        let at_start = flap_moments(pass.global_loads(rotor, frame, &controls, sums))
            .ok_or(StepFailure::NotFinite)?;
        let moments = |state: &FlapState| {
            let c = at(state);
            let sums = pass.evaluate((rotor, disk), last, &c, false).sums;
            flap_moments(pass.global_loads(rotor, frame, &c, sums))
        };
        let spin = (controls.speed, &hub);
        let kept = &mut runtime.flap_jacobian;
        let end = flap_dynamics::step(flap, spin, dt, (start, at_start), kept, moments)?;
        Ok(Some(at(&end)))
    }

    /// Stage 3: every rotor whose trim controller is due updates its angles on the frozen
    /// flow (its current outputs from stage 1 or 2) and is evaluated at the new angles; an
    /// actuator line's controller integrates its outputs over the `pending` step \[s] and
    /// updates once they span a revolution, its new angles flown from the next step.
    fn update_trims(&mut self, pending: Real, scratch: &mut Scratch) -> Result<()> {
        for i in 0..self.rotors.len() {
            if self.rotors[i].line().is_some() {
                self.average_line(i, pending);
                continue;
            }
            if !self.runtimes[i].trim.due() {
                continue;
            }
            let (rotor, disk) = (&self.rotors[i], &self.disks[i]);
            let (runtime, last) = (&mut self.runtimes[i], &mut self.last[i]);
            let settings = runtime.trim.settings;
            let mut trim = std::mem::replace(&mut runtime.trim, Trim::new(settings));
            let frame = disk.frame();
            let pass = &mut self.pass;
            let controls = runtime.controls;
            // The pitch and flapping columns of the Jacobian come with the loads, from the
            // sums' tangents (evaluated with them in stage 1 when this update was due, else
            // here), in the same reduction.
            let summary = &mut scratch.summaries[i];
            let flapping = trim::moves_flapping(&settings);
            let missing = (trim::moves_pitch(&settings) && summary.pitch_tangents.is_none())
                || (flapping && summary.flap_tangents.is_none());
            if missing {
                let modes = (self.implicit, flapping);
                *summary = pass.evaluate_with_tangents((rotor, disk), last, &controls, modes);
            }
            let mut sums = [summary.sums; 7];
            let mut reduced = 1;
            if let Some(tangents) = summary.pitch_tangents {
                sums[1..4].copy_from_slice(&tangents);
                reduced = 4;
            }
            if let (Some(tangents), 4) = (summary.flap_tangents, reduced) {
                sums[4..7].copy_from_slice(&tangents);
                reduced = 7;
            }
            pass.reduce(&mut sums[..reduced], &mut scratch.buffer);
            let outputs_of = |pass: &Pass<_>, controls: &Controls, sums: &PartialSums| {
                trim::outputs(&settings, &pass.loads(rotor, frame, controls, sums))
            };
            let current = outputs_of(pass, &controls, &sums[0]);
            // The loads are affine in the sums at frozen controls: a difference along a pitch
            // tangent is its derivative (to round-off, for any step). The flapping also enters
            // the loads themselves (the harmonic balance, the hub loads), so its difference
            // moves the angle with the sums, over a small step.
            let exact: [Option<trim::Outputs>; 6] = std::array::from_fn(|column| {
                (column < reduced - 1).then(|| {
                    let step = if column < 3 {
                        TANGENT_STEP
                    } else {
                        FLAP_TANGENT_STEP
                    };
                    let along = |h: Real| {
                        let mut x = controls.to_array();
                        if column >= 3 {
                            x[column] += h;
                        }
                        let at = controls.with_values(x);
                        outputs_of(pass, &at, &sums[0].along(&sums[1 + column], h))
                    };
                    let (up, down) = (along(step), along(-step));
                    std::array::from_fn(|k| (up[k] - down[k]) / (2.0 * step))
                })
            });
            let derivatives = |column: usize| exact.get(column).copied().flatten();
            let in_time = pass.in_time;
            let evaluate = |c: &Controls| {
                let sums = pass.evaluate((rotor, disk), last, c, false).sums;
                trim::outputs(&settings, &pass.global_loads(rotor, frame, c, sums))
            };
            let next = match in_time {
                true => {
                    let flap = rotor.flap_settings().model;
                    trim.update_in_time(flap, controls, current, derivatives, evaluate)
                }
                false => trim.update(controls, current, derivatives, evaluate),
            };
            runtime.trim = trim;
            runtime.controls = next;
            if let Some(e) = pass.failure.take() {
                return Err(e);
            }
            scratch.summaries[i] = pass.evaluate((rotor, disk), last, &next, self.implicit);
        }
        Ok(())
    }

    /// Adds line rotor `i`'s trim outputs over `dt` \[s] (at its controls and at its
    /// controller's trial controls, on the flows its elements read) to their revolution
    /// average; after a whole revolution its controller updates on the averages.
    fn average_line(&mut self, i: usize, dt: Real) {
        let runtime = &mut self.runtimes[i];
        if runtime.trim.settings.mode == TrimMode::None {
            return;
        }
        let (rotor, frame) = (&self.rotors[i], self.disks[i].frame());
        // The joint system of the trim and the flap equations (Trim::update_in_time).
        let flap = rotor.flap_settings().model;
        let settings = TrimSettings {
            flap,
            ..runtime.trim.settings
        };
        let (last, controls) = (&self.last[i], runtime.controls);
        let physics = (rotor, frame, self.pass.flow.fluid);
        let reference = self.pass.reference;
        let outputs = |c: &Controls| {
            let loads = line::loads_at(physics, (c, &controls.flapping), last, reference);
            trim::outputs(&settings, &loads)
        };
        let now = outputs(&controls);
        runtime
            .revolution
            .add(dt, (&settings, &controls), &now, outputs);
        let period = std::f64::consts::TAU / controls.speed;
        if runtime.revolution.time < period * (1.0 - 1e-9) {
            return;
        }
        let next = {
            let (mean, mut trials) = runtime.revolution.averages();
            runtime.trim.update_in_time(
                flap,
                controls,
                mean,
                |_| None,
                |_| trials.next().expect("one average per trial control"),
            )
        };
        runtime.controls.pitch = next.pitch;
        runtime.controls.speed = next.speed;
        runtime.revolution.clear();
    }

    /// Stage 4: every rotor's loads and clamp counts from its final evaluation, summed over
    /// the ranks in one reduction.
    fn finish_loads(&mut self, scratch: &mut Scratch) -> Result<()> {
        scratch.totals.clear();
        // An actuator line's sums are already the same on every rank.
        let rotors = self.rotors;
        let is_line = |i: usize| rotors[i].line().is_some();
        scratch
            .totals
            .extend(
                scratch
                    .summaries
                    .iter()
                    .enumerate()
                    .map(|(i, s)| match is_line(i) {
                        true => Default::default(),
                        false => (s.sums, s.clamps),
                    }),
            );
        sum_all(&mut scratch.totals, self.pass.reducer, &mut scratch.buffer)?;
        for (i, s) in scratch
            .summaries
            .iter()
            .enumerate()
            .filter(|(i, _)| is_line(*i))
        {
            scratch.totals[i] = (s.sums, s.clamps);
        }
        for (i, (sums, clamps)) in scratch.totals.iter().enumerate() {
            let (rotor, runtime) = (&self.rotors[i], &mut self.runtimes[i]);
            let c = &runtime.controls;
            // An actuator line's loads are those of the middle of its step.
            let (flapping, rates) = match &self.last[i].line_flapping {
                Some((flapping, flap)) => (
                    flapping,
                    &Rates {
                        flap: *flap,
                        ..c.rates
                    },
                ),
                None => (&c.flapping, &c.rates),
            };
            let at = LoadsAt {
                flapping,
                rates,
                speed: c.speed,
                advance_speed: runtime.advance_speed,
                in_time: self.pass.in_time,
            };
            let frame = self.disks[i].frame();
            self.last[i].loads = loads::finish(rotor, frame, &at, sums, self.pass.reference);
            self.last[i].clamps = *clamps;
            runtime.clamp_counts.merge(clamps);
        }
        Ok(())
    }
}

/// True if stage 2 steps disk rotor `rotor` in time (its flap equations or its drive) and
/// evaluates it again.
fn steps_in_time(rotor: &Rotor) -> bool {
    rotor.flap_settings().is_computed() || rotor.drive().is_some()
}

/// An actuator line's blade 0 azimuth \[rad] at the middle of the `pending` step \[s], where
/// its elements read the flow and place their forces (the time staggering of
/// `docs/theory/actuator-line.md`).
fn middle_azimuth(runtime: &RotorRuntime, pending: Real) -> Real {
    runtime.azimuth + 0.5 * pending * runtime.controls.speed
}

/// One blade's aerodynamic flap moments from the global loads; `None` if they are not finite.
fn flap_moments(loads: RotorLoads) -> Option<FlapMoments> {
    let m = loads.flap_moments;
    m.moment.iter().all(|v| v.is_finite()).then_some(m)
}

/// The error for a failed time step of `dt` \[s] of rotor `rotor`'s drive.
fn drive_failed(rotor: &Rotor, dt: Real, failure: DriveFailure) -> Error {
    let why = match failure {
        DriveFailure::NotFinite => "the aerodynamic torque was not finite",
        DriveFailure::Stopped => {
            "the rotor would stop: the shaft takes more torque than the air gives over the step"
        }
    };
    Error::diverged(format!(
        "rotor \"{}\": its drive failed over a time step of {dt} s ({why}); nothing changed: check the drive's torque law and inertia, or take a smaller time step",
        rotor.name
    ))
}

/// The error for a failed time step of `dt` \[s] of rotor `rotor`'s flap equations.
fn step_failed(rotor: &Rotor, dt: Real, failure: StepFailure) -> Error {
    let why = match failure {
        StepFailure::NotFinite => "the aerodynamic moments were not finite at a trial state",
        StepFailure::NotConverged => "Newton's iterations did not converge",
        StepFailure::Singular => "the step's linear system was singular",
        StepFailure::TooLarge => "a flap angle passed 30°",
    };
    Error::diverged(format!(
        "rotor \"{}\": the flap equations failed over a time step of {dt} s ({why}); nothing changed: take a smaller time step",
        rotor.name
    ))
}

/// A disk rotor's evaluation at `controls`, with the tangents of its sums when a trim update
/// that moves pitch or flapping is due after it: the update takes those Jacobian columns from
/// them (`docs/theory/trim.md` eqs. 6–7) instead of evaluating the rotor more.
fn evaluate_before_update<D: Fn(usize) -> Real + Sync>(
    pass: &mut Pass<'_, D>,
    (rotor, last): ((&Rotor, &Disk), &mut LastEvaluation),
    controls: &Controls,
    implicit: bool,
    trim: &Trim,
) -> Summary {
    let settings = &trim.settings;
    let flapping = trim::moves_flapping(settings);
    if trim.due_next() && (trim::moves_pitch(settings) || flapping) {
        pass.evaluate_with_tangents(rotor, last, controls, (implicit, flapping))
    } else {
        pass.evaluate(rotor, last, controls, implicit)
    }
}
