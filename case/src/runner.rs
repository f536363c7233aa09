//! Runs a case (`vbm run`): a configuration with a `flow` and an `output` section, on the
//! built-in flow solver (`"model": "cfd"`) or a built-in inflow model, with the results
//! written to the output folder.
//!
//! Outputs: `summary.json` (per rotor: loads, coefficients, angles, trim, clamping, inflow; run
//! statistics), `disk_loading.csv` (every disk point of every rotor), `trim_history.csv`,
//! `disk.vtk` (disk points with their loads), plots (with a plotter: the disk loading of each
//! rotor, radial distributions, trim convergence); on the flow solver also `convergence.csv`,
//! `axis.csv`, `flow.vtk` (velocity, pressure, source) and the residual plot; with `flow.time`
//! `time_history.csv` and its plots.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::json;
use vbm::config::{Actuator, DiskMode};
use vbm::math::Real;
use vbm::standalone::{DiskGrid, InflowModel, InflowState, Standalone};
use vbm::Model;

use crate::case_file::{Case, FlowConfig, FlowModel, TimeStart};
use crate::checkpoint::{CaseIdentity, Checkpoint, Progress, SavedRecord};
use crate::error::{Error, Result};
use crate::flow::{ConvergenceRecord, Coupled, Outcome};
use crate::output_set::OutputSet;
use crate::outputs::{self, Files};
use crate::report::Report;
use crate::summary::{commit_set, summarize, RunStatus};
pub use crate::summary::{RotorSummary, RunSummary, TrimSummary};
use crate::time_history::TimeMarch;

/// The largest Courant number a time step on the built-in solver may have (Heun's method with
/// the bounded TVD convection).
const MAX_COURANT: Real = 1.0;
/// The relative tolerance of the pressure solves in time (the steady iteration's is 1e-3).
const TIME_PRESSURE_TOLERANCE: Real = 1e-8;

/// What a time-accurate run on the built-in solver hands to its output set: the set (begun
/// before the march, for the flow snapshots), the files written so far and its notice.
struct TimeOutputs {
    set: OutputSet,
    files: Files,
    notices: Vec<String>,
}

/// Runs the case file at `path`, writing into `output` (default: the case's `output.dir`,
/// relative to the case's folder); `report` shows progress and draws the plots.
pub fn run(path: &Path, output: Option<&Path>, report: &Report) -> Result<RunSummary> {
    let case = Case::from_file(path)?;
    run_case(&case, &output_dir(&case, output), report)
}

/// Where a run of `case` writes: `output`, else the case's `output.dir` relative to its folder.
pub fn output_dir(case: &Case, output: Option<&Path>) -> PathBuf {
    tidy(&match output {
        Some(dir) => dir.to_path_buf(),
        None => case.source.base_dir.join(&case.output.dir),
    })
}

/// Runs a parsed case, writing into `dir`.
pub fn run_case(case: &Case, dir: &Path, report: &Report) -> Result<RunSummary> {
    run_from(case, dir, report, None)
}

/// Goes on with a run of `case` from the checkpoint in the output folder `from` (a run's
/// `checkpoint/`, written at its end, an interruption or every `output.checkpoint_every`),
/// writing into `dir`: the results equal those of the run that was never stopped.
pub fn restart_case(case: &Case, dir: &Path, report: &Report, from: &Path) -> Result<RunSummary> {
    run_from(case, dir, report, Some(from))
}

fn run_from(case: &Case, dir: &Path, report: &Report, from: Option<&Path>) -> Result<RunSummary> {
    let flow = case.flow()?.clone();
    let model = Model::from_config(&case.config, &case.source, case.config.threads)?;
    let run = Run {
        flow: &flow,
        dir,
        report,
        every: case.output.checkpoint_every,
        snapshots: case.output.every,
        start: Instant::now(),
        from,
    };
    let inflow = match flow.model {
        FlowModel::Uniform => InflowModel::Uniform {
            longitudinal: flow.longitudinal.then_some(flow.glauert.into()),
        },
        FlowModel::Bemt => InflowModel::Bemt {
            tip_loss: flow.bemt_tip_loss,
            swirl: flow.bemt_swirl,
        },
        FlowModel::PittPeters => InflowModel::PittPeters,
        FlowModel::Cfd => return run.cfd(model, disk_twin(case)?),
    };
    if let Some(i) = case
        .config
        .rotors
        .iter()
        .position(|r| r.actuator == Actuator::Line)
    {
        return Err(Error::Case(format!(
            "rotors[{i}].actuator = \"line\" places each blade in the flow: it runs on the built-in solver (flow.model \"cfd\" with flow.time), not on an inflow model; use \"actuator\": \"disk\" here"
        )));
    }
    run.standalone(model, inflow)
}

/// The rotors of `case` with every actuator line as its disk (floating where it has no slab
/// thickness), for the steady solution a time-accurate run on the built-in solver starts from;
/// `None` without lines. Lines need the built-in solver in time.
fn disk_twin(case: &Case) -> Result<Option<Model>> {
    let lines: Vec<usize> = (case.config.rotors.iter().enumerate())
        .filter(|(_, r)| r.actuator == Actuator::Line)
        .map(|(i, _)| i)
        .collect();
    let Some(&first) = lines.first() else {
        return Ok(None);
    };
    if case.flow()?.time.is_none() {
        return Err(Error::Case(format!(
            "rotors[{first}].actuator = \"line\" moves its blades in time: give the case a flow.time (dt, steps), or use \"actuator\": \"disk\" for a steady solution"
        )));
    }
    let mut config = case.config.clone();
    for &i in &lines {
        let rotor = &mut config.rotors[i];
        rotor.actuator = Actuator::Disk;
        rotor.line = None;
        if rotor.thickness.is_none() {
            rotor.mode = DiskMode::Floating;
        }
    }
    Ok(Some(Model::from_config(
        &config,
        &case.source,
        config.threads,
    )?))
}

/// One run's settings: where it writes, how it reports, how often it checkpoints, where it
/// restarts from.
struct Run<'a> {
    flow: &'a FlowConfig,
    dir: &'a Path,
    report: &'a Report<'a>,
    /// Iterations or steps between checkpoints (0: none on the way).
    every: usize,
    /// Time steps between flow snapshots of the built-in solver (0: none).
    snapshots: usize,
    start: Instant,
    from: Option<&'a Path>,
}

impl Run<'_> {
    /// True if `done` iterations or steps call for a checkpoint on the way.
    fn checkpoint_due(&self, done: usize) -> bool {
        self.every > 0 && done % self.every == 0
    }

    /// The checkpoint to go on from, if restarting: read and checked to be of `case`.
    fn restart_point(&self, case: &CaseIdentity) -> Result<Option<Checkpoint>> {
        self.from.map(|dir| Checkpoint::read(dir, case)).transpose()
    }

    /// The statistics every summary has at its end: the restart and the wall time.
    fn statistics(
        &self,
        mut statistics: serde_json::Value,
        at: Option<usize>,
    ) -> serde_json::Value {
        if let (Some(from), Some(at)) = (self.from, at) {
            statistics["restarted"] = json!({"from": from.display().to_string(), "at": at});
        }
        statistics["wall_time_s"] = json!(self.start.elapsed().as_secs_f64());
        statistics
    }

    /// A case on a built-in inflow model: trimmed on its disk-point grid (or put back as a
    /// checkpoint left it), then marched in time if the case asks.
    fn standalone(&self, model: Model, inflow: InflowModel) -> Result<RunSummary> {
        let flow = self.flow;
        let grid = DiskGrid {
            radial: flow.rings,
            azimuthal: flow.points_per_ring,
        };
        let mut run = Standalone::new(model, inflow, flow.freestream, grid)?;
        let case = CaseIdentity {
            model: model_name(flow.model).into(),
            freestream: flow.freestream,
            grid_dims: None,
            time_step_s: flow.time.as_ref().map(|t| t.dt),
        };
        let (mut march, updates, resumed) = match self.restart_point(&case)? {
            None => {
                let updates = run.run(flow.trim_updates)?;
                (TimeMarch::start(&run), updates, None)
            }
            Some(checkpoint) => resume_march(&mut run, checkpoint)?,
        };
        let mut status = RunStatus::Complete;
        if let Some(time) = &flow.time {
            while !march.done(time) {
                march.step(&mut run, time)?;
                if self.report.interrupted() {
                    status = RunStatus::Interrupted;
                    break;
                }
                if self.checkpoint_due(march.step) && !march.done(time) {
                    let sets = self.report.without_plots();
                    self.standalone_set(
                        &run,
                        &march,
                        (&case, updates, resumed),
                        &sets,
                        RunStatus::Checkpoint,
                    )?;
                }
            }
        }
        self.standalone_set(&run, &march, (&case, updates, resumed), self.report, status)
    }

    /// Writes and commits the output set of a standalone run.
    fn standalone_set(
        &self,
        run: &Standalone,
        march: &TimeMarch,
        (case, updates, resumed): (&CaseIdentity, usize, Option<usize>),
        report: &Report,
        status: RunStatus,
    ) -> Result<RunSummary> {
        let flow = self.flow;
        let set = OutputSet::begin(self.dir)?;
        let dir = set.staging();
        let statistics = json!({
            "model": model_name(flow.model),
            "freestream": flow.freestream,
            "rings": flow.rings,
            "points_per_ring": flow.points_per_ring,
            "inflow_iterations": run.inflow_iterations,
            "trim_updates": updates,
        });
        let statistics = self.statistics(statistics, resumed);
        let inflow: Vec<Option<InflowState>> = (0..run.model().rotor_count())
            .map(|i| run.inflow_state(i).cloned())
            .collect();
        let mut summary = summarize(run.model(), inflow, statistics, run.warnings());
        summary.status = status;
        let mut files = Files::new();
        outputs::write_rotors(
            run.model(),
            dir,
            1.0 / flow.rings as Real,
            report,
            &mut files,
        )?;
        if flow.time.is_some() {
            march.write(run, dir, report, &mut files)?;
            let progress = Progress::Time {
                step: march.step,
                events_applied: march.events_applied,
                trim_updates: updates,
                rows: march.rows.clone(),
            };
            let checkpoint = Checkpoint::of_time(case.clone(), &run.save_state(), progress);
            files.extend(checkpoint.write(dir)?);
            if status == RunStatus::Interrupted {
                summary
                    .notices
                    .push(self.interrupted_notice(march.step, "time steps"));
            }
        }
        commit_set(&mut summary, set, &files)?;
        Ok(summary)
    }

    /// A case on the built-in flow solver: iterated to convergence (or its iteration limit,
    /// with a notice) from the start or a checkpoint, with the progress shown by the report;
    /// then, with `flow.time`, marched in physical time from that steady state.
    /// Actuator lines run their steady phase as their disks (`twin`), then march as lines
    /// at the pitch the disks ended with; from rest the march starts at once.
    fn cfd(&self, model: Model, twin: Option<Model>) -> Result<RunSummary> {
        let flow = self.flow;
        if flow.time.is_some() && self.from.is_some() {
            return Err(Error::Case(
                "a time-accurate run on the built-in solver cannot go on from a checkpoint yet: run it again from its start (without --restart)".into(),
            ));
        }
        let from_rest = flow
            .time
            .as_ref()
            .is_some_and(|t| t.start == TimeStart::Rest);
        let (steady, mut lines) = match twin {
            Some(disks) if !from_rest => (disks, Some(model)),
            _ => (model, None),
        };
        let mut coupled = Coupled::new(steady, flow)?;
        let case = CaseIdentity {
            model: "cfd".into(),
            freestream: flow.freestream,
            grid_dims: Some(coupled.solver().grid.dims()),
            time_step_s: None,
        };
        let resumed = match self.restart_point(&case)? {
            None => None,
            Some(checkpoint) => Some(resume_flow(&mut coupled, checkpoint)?),
        };
        let report = self.report;
        report.start(flow.max_iterations as u64);
        let mut status = RunStatus::Complete;
        while !coupled.done() && !from_rest {
            let r = coupled.iterate()?;
            report.update(r.iteration as u64, || progress_line(r));
            if report.interrupted() {
                status = RunStatus::Interrupted;
                break;
            }
            let done = coupled.history().len();
            if self.checkpoint_due(done) && !coupled.done() && flow.time.is_none() {
                let checkpoint = Checkpoint::of_flow(case.clone(), &coupled);
                let on_the_way = Outcome {
                    iterations: done,
                    converged: false,
                };
                let sets = report.without_plots();
                self.flow_set(
                    &coupled,
                    (on_the_way, Some(checkpoint), resumed),
                    &sets,
                    (RunStatus::Checkpoint, None),
                )?;
            }
        }
        report.finish();
        // The checkpoint before the final evaluation: a restart goes on where the loop stopped.
        let checkpoint = Checkpoint::of_flow(case, &coupled);
        let outcome = match from_rest {
            true => Outcome {
                iterations: 0,
                converged: false,
            },
            false => coupled.finish()?,
        };
        let Some(time) = flow.time.as_ref().filter(|_| status == RunStatus::Complete) else {
            return self.flow_set(
                &coupled,
                (outcome, Some(checkpoint), resumed),
                report,
                (status, None),
            );
        };
        // In time from the steady state: the output set is begun first, for the snapshots.
        let set = OutputSet::begin(self.dir)?;
        let mut files = Files::new();
        let courant = coupled.courant(time.dt);
        if courant > MAX_COURANT {
            return Err(Error::Case(format!(
                "flow.time.dt = {} s gives a Courant number of {courant:.3} on the steady flow; the explicit convection needs at most {MAX_COURANT}: take dt ≤ {:.3e} s",
                time.dt,
                time.dt * MAX_COURANT / courant
            )));
        }
        // Each line's disk's thrust in the steady solution, to compare the lines with.
        let disk_thrusts: Option<Vec<Real>> = lines.as_ref().map(|l| {
            (0..l.rotor_count())
                .map(|i| coupled.model().rotor_loads(i).expect("in range").thrust)
                .collect()
        });
        if let Some(mut lines) = lines.take() {
            // The lines fly at the angles their disks ended the steady solution with (computed
            // flapping: the blades start from the disk's balance).
            for i in 0..lines.rotor_count() {
                let disk = coupled.model().rotor_state(i).expect("in range");
                lines.set_rotor_pitch(i, disk.pitch)?;
                lines.set_rotor_flapping(i, disk.flapping)?;
            }
            coupled.replace_model(lines, flow.grid.cells_per_radius)?;
        }
        coupled.start_time(time.dt, TIME_PRESSURE_TOLERANCE)?;
        let mut march = TimeMarch::start(&coupled);
        report.start(time.steps as u64);
        let mut divergence: Real = 0.0;
        let mut courant_reached = courant;
        while !march.done(time) {
            march.step(&mut coupled, time)?;
            let continuity = coupled.last_time_step().map_or(0.0, |r| r.continuity);
            divergence = divergence.max(continuity);
            let now = coupled.courant(time.dt);
            if now > MAX_COURANT {
                return Err(Error::Diverged(format!(
                    "after time step {} the flow reached a Courant number of {now:.3} at flow.time.dt = {} s; the explicit convection needs at most {MAX_COURANT}: take dt ≤ {:.3e} s",
                    march.step,
                    time.dt,
                    time.dt * MAX_COURANT / now
                )));
            }
            courant_reached = courant_reached.max(now);
            if continuity > time.divergence_tolerance {
                return Err(Error::Diverged(format!(
                    "time step {} left a divergence of {continuity:.3e} (max |∇·u| L/U) above flow.time.divergence_tolerance = {:.1e}: take a smaller dt",
                    march.step, time.divergence_tolerance
                )));
            }
            report.update(march.step as u64, || {
                format!("t = {:.4} s, step {}", coupled.time(), march.step)
            });
            if self.snapshots > 0 && march.step % self.snapshots == 0 {
                let path = set.staging().join(format!("flow_{:04}.vtk", march.step));
                outputs::write_flow_field(&coupled, &path)?;
                files.push(path);
                if coupled.model().rotors().iter().any(|r| r.line().is_some()) {
                    let path = set.staging().join(format!("blades_{:04}.vtk", march.step));
                    outputs::write_blades_vtk(coupled.model(), &path)?;
                    files.push(path);
                }
            }
            if report.interrupted() {
                status = RunStatus::Interrupted;
                break;
            }
        }
        report.finish();
        march.write(&coupled, set.staging(), report, &mut files)?;
        let mut notices = vec![format!(
            "time steps of {} s: Courant number {courant:.3} on the starting flow, {courant_reached:.3} at most on the way (keep it below about 0.5 for accuracy, at most {MAX_COURANT}); largest divergence after a step {divergence:.2e} (tolerance {:.1e})",
            time.dt, time.divergence_tolerance
        )];
        let model = coupled.model();
        for (i, disk) in disk_thrusts.iter().flatten().enumerate() {
            let rotor = &model.rotors()[i];
            if let (Some(_), Some(line)) = (rotor.line(), march.last_revolution_thrust(model, i)) {
                notices.push(format!(
                    "actuator line \"{}\": thrust {line:.2} N over the last revolution; its disk's steady solution {disk:.2} N ({:+.2} %)",
                    rotor.name(),
                    100.0 * (line / disk - 1.0)
                ));
            }
        }
        let time_outputs = TimeOutputs {
            set,
            files,
            notices,
        };
        self.flow_set(
            &coupled,
            (outcome, None, resumed),
            report,
            (status, Some(time_outputs)),
        )
    }

    /// Writes and commits the output set of a run on the built-in solver.
    fn flow_set(
        &self,
        coupled: &Coupled,
        (outcome, checkpoint, resumed): (Outcome, Option<Checkpoint>, Option<usize>),
        report: &Report,
        (status, time): (RunStatus, Option<TimeOutputs>),
    ) -> Result<RunSummary> {
        let flow = self.flow;
        let (set, mut files, notices) = match time {
            Some(t) => (t.set, t.files, t.notices),
            None => (OutputSet::begin(self.dir)?, Files::new(), Vec::new()),
        };
        let dir = set.staging();
        let solver = coupled.solver();
        let grid = &solver.grid;
        let statistics = json!({
            "model": "cfd",
            "freestream": solver.freestream(),
            "grid_cells": grid.cell_count(),
            "grid_dims": grid.dims(),
            "cells_per_radius": flow.grid.cells_per_radius,
            "iterations": outcome.iterations,
            "converged": outcome.converged,
            "tolerance": flow.tolerance,
            "final_load_change": coupled.history().last().map(|r| r.load_change),
            "pressure_iterations": coupled.history().iter().map(|r| r.residual.pressure_iterations).sum::<usize>(),
            "viscosity": solver.viscosity(),
        });
        let statistics = self.statistics(statistics, resumed);
        let rotors = coupled.model().rotor_count();
        let warnings = coupled
            .model()
            .warnings()
            .iter()
            .map(|w| w.to_string())
            .collect();
        let mut summary = summarize(coupled.model(), vec![None; rotors], statistics, warnings);
        summary.status = status;
        let marker = 1.0 / flow.grid.cells_per_radius;
        outputs::write_rotors(coupled.model(), dir, marker, report, &mut files)?;
        outputs::write_flow(coupled, dir, report, &mut files)?;
        if let Some(checkpoint) = checkpoint {
            files.extend(checkpoint.write(dir)?);
        }
        summary.notices.extend(notices);
        match status {
            RunStatus::Interrupted => summary
                .notices
                .push(self.interrupted_notice(outcome.iterations, "iterations")),
            // From rest there is no steady phase to converge.
            _ if !outcome.converged && outcome.iterations > 0 => {
                summary
                    .notices
                    .push(unconverged(coupled, flow, outcome.iterations))
            }
            _ => {}
        }
        commit_set(&mut summary, set, &files)?;
        Ok(summary)
    }

    /// The notice of a run stopped after `done` `what`.
    fn interrupted_notice(&self, done: usize, what: &str) -> String {
        format!(
            "interrupted after {done} {what}: the outputs so far are in {}; go on with `vbm run CASE --restart {}`",
            self.dir.display(),
            self.dir.display()
        )
    }
}

/// The progress line of an iteration of the built-in solver.
fn progress_line(r: &ConvergenceRecord) -> String {
    let ct: Vec<String> = r.ct.iter().map(|c| format!("{c:.5}")).collect();
    format!(
        "momentum {:.2e} continuity {:.2e} load change {:.1e} CT {}",
        r.residual.momentum,
        r.residual.continuity,
        r.load_change,
        ct.join(" ")
    )
}

/// A standalone run put back as `checkpoint` left it: the march, the trim updates made before
/// it, and the step it went on from.
fn resume_march(
    run: &mut Standalone,
    checkpoint: Checkpoint,
) -> Result<(TimeMarch, usize, Option<usize>)> {
    let Progress::Time {
        step,
        events_applied,
        trim_updates,
        rows,
    } = checkpoint.progress
    else {
        return Err(Error::Case(
            "the checkpoint is of a run on the built-in solver, not of a time history".into(),
        ));
    };
    run.restore_state(&checkpoint.state.to_string())?;
    let march = TimeMarch {
        rows,
        step,
        events_applied,
    };
    Ok((march, trim_updates, Some(step)))
}

/// The built-in solver's run put back as `checkpoint` left it; the iterations it had made.
fn resume_flow(coupled: &mut Coupled, checkpoint: Checkpoint) -> Result<usize> {
    let (Progress::Flow { history, quiet_run }, Some(fields)) =
        (checkpoint.progress, checkpoint.fields)
    else {
        return Err(Error::Case(
            "the checkpoint is of a time history, not of a run on the built-in solver".into(),
        ));
    };
    let history: Vec<ConvergenceRecord> = history.iter().map(SavedRecord::record).collect();
    let done = history.len();
    coupled.restore(&checkpoint.state.to_string(), fields, (history, quiet_run))?;
    Ok(done)
}

/// The name of a flow model, as in the case file.
pub(crate) fn model_name(model: FlowModel) -> &'static str {
    match model {
        FlowModel::Cfd => "cfd",
        FlowModel::Uniform => "uniform",
        FlowModel::Bemt => "bemt",
        FlowModel::PittPeters => "pitt-peters",
    }
}

/// The notice of a flow that did not converge within its iterations: which criterion failed.
fn unconverged(coupled: &Coupled, flow: &FlowConfig, iterations: usize) -> String {
    let model = coupled.model();
    let unsettled: Vec<String> = (0..model.rotor_count())
        .filter_map(|i| {
            let s = model.rotor_state(i)?;
            let done = s.trim_status.is_settled();
            let flap = model
                .trim_history(i)?
                .last()
                .map_or(0.0, |r| r.flap_residual);
            (!done).then(|| {
                format!(
                    "rotor \"{}\" trim {:?} (residual {:.1e}, flapping {:.1e})",
                    s.name, s.trim_status, s.trim_residual, flap
                )
            })
        })
        .collect();
    let change = coupled
        .history()
        .last()
        .map_or(Real::NAN, |r| r.load_change);
    let why = if change >= flow.tolerance || unsettled.is_empty() {
        format!("load change {change:.2e}, tolerance {:.1e}", flow.tolerance)
    } else {
        format!(
            "the loads settled (change {change:.2e} < {:.1e}) but not {}",
            flow.tolerance,
            unsettled.join(", ")
        )
    };
    format!(
        "warning: the flow did not converge in {iterations} iterations ({why}); results written anyway"
    )
}

/// `path` with `.` and `dir/..` removed (lexically, as printed to the user: `examples/../out`
/// is `out`); a leading `..` stays.
pub fn tidy(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::tidy;
    use std::path::Path;

    #[test]
    fn printed_paths_are_tidy() {
        assert_eq!(
            tidy(Path::new("examples/../out/hover")),
            Path::new("out/hover")
        );
        assert_eq!(tidy(Path::new("./a/./b/../c")), Path::new("a/c"));
        assert_eq!(tidy(Path::new("../out")), Path::new("../out"));
        assert_eq!(tidy(Path::new("a/..")), Path::new("."));
        assert_eq!(tidy(Path::new("/x/y/../z")), Path::new("/x/z"));
    }
}
