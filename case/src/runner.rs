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
use vbm::math::Real;
use vbm::standalone::{DiskGrid, InflowModel, InflowState, Standalone};
use vbm::Model;

use crate::case_file::{Case, FlowConfig, FlowModel};
use crate::error::{Error, Result};
use crate::flow::{ConvergenceRecord, Coupled};
use crate::outputs::{self, Files};
use crate::report::Report;
use crate::summary::{summarize, write_summary};
pub use crate::summary::{RotorSummary, RunSummary, TrimSummary};
use crate::time_history;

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
    let flow = case.flow()?.clone();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let model = Model::from_config(&case.config, &case.source, case.config.threads)?;
    let start = Instant::now();
    let inflow = match flow.model {
        FlowModel::Uniform => InflowModel::Uniform {
            longitudinal: flow.longitudinal.then_some(flow.glauert.into()),
        },
        FlowModel::Bemt => InflowModel::Bemt {
            tip_loss: flow.bemt_tip_loss,
        },
        FlowModel::PittPeters => InflowModel::PittPeters,
        FlowModel::Cfd => return run_cfd(model, &flow, dir, report, start),
    };
    run_standalone(model, inflow, &flow, dir, report, start)
}

/// A case on a built-in inflow model: trimmed on its disk-point grid, then marched in time if
/// the case asks.
fn run_standalone(
    model: Model,
    inflow: InflowModel,
    flow: &FlowConfig,
    dir: &Path,
    report: &Report,
    start: Instant,
) -> Result<RunSummary> {
    let grid = DiskGrid {
        radial: flow.rings,
        azimuthal: flow.points_per_ring,
    };
    let mut run = Standalone::new(model, inflow, flow.freestream, grid)?;
    let updates = run.run(flow.trim_updates)?;
    let mut history = Files::new();
    if let Some(time) = &flow.time {
        time_history::run(&mut run, time, dir, report, &mut history)?;
    }
    let statistics = json!({
        "model": model_name(flow.model),
        "freestream": flow.freestream,
        "rings": flow.rings,
        "points_per_ring": flow.points_per_ring,
        "inflow_iterations": run.inflow_iterations,
        "trim_updates": updates,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    let inflow: Vec<Option<InflowState>> = (0..run.model().rotor_count())
        .map(|i| run.inflow_state(i).cloned())
        .collect();
    let marker = 1.0 / flow.rings as Real;
    let mut summary = summarize(run.model(), inflow, statistics);
    let mut files = Files::new();
    outputs::write_rotors(run.model(), dir, marker, report, &mut files)?;
    files.extend(history);
    list(&mut summary, &files);
    finish(summary, dir)
}

/// Lists `files` in `summary`, after those it lists.
fn list(summary: &mut RunSummary, files: &Files) {
    let names = files.iter().map(|f| f.display().to_string());
    summary.files.extend(names);
}

/// Writes `summary.json` and hands the summary back.
fn finish(mut summary: RunSummary, dir: &Path) -> Result<RunSummary> {
    write_summary(&mut summary, dir)?;
    Ok(summary)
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

/// A case on the built-in flow solver: iterated to convergence (or its iteration limit, with a
/// notice) with the progress shown by `report`.
fn run_cfd(
    model: Model,
    flow: &FlowConfig,
    dir: &Path,
    report: &Report,
    start: Instant,
) -> Result<RunSummary> {
    let mut coupled = Coupled::new(model, flow)?;
    report.start(flow.max_iterations as u64);
    let outcome = coupled.run(|r: &ConvergenceRecord| {
        report.update(r.iteration as u64, || {
            let ct: Vec<String> = r.ct.iter().map(|c| format!("{c:.5}")).collect();
            format!(
                "momentum {:.2e} continuity {:.2e} load change {:.1e} CT {}",
                r.residual.momentum,
                r.residual.continuity,
                r.load_change,
                ct.join(" ")
            )
        });
    });
    report.finish();
    let outcome = outcome?;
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
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    let rotors = coupled.model().rotor_count();
    let mut summary = summarize(coupled.model(), vec![None; rotors], statistics);
    let marker = 1.0 / flow.grid.cells_per_radius;
    let mut files = Files::new();
    outputs::write_rotors(coupled.model(), dir, marker, report, &mut files)?;
    outputs::write_flow(&coupled, dir, report, &mut files)?;
    list(&mut summary, &files);
    if !outcome.converged {
        let notice = unconverged(&coupled, flow, outcome.iterations);
        summary.notices.push(notice);
    }
    finish(summary, dir)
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
