//! Standalone cases (`vbm run`): a configuration with a `flow` and an `output` section, run on
//! the built-in flow solver (`"model": "cfd"`) or a built-in inflow model, with the results
//! written to the output folder.
//!
//! Outputs: `summary.json` (per rotor: loads, coefficients, angles, trim, clamping, inflow; run
//! statistics), `disk_loading.csv` (every disk point of every rotor), `trim_history.csv`,
//! `disk.vtk` (disk points with their loads), PNG plots (`disk_loading.png` per rotor,
//! `trim_convergence.png`); on the flow solver also `convergence.csv`,
//! `flow.vtk` (velocity, pressure, source) and `residuals.png`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use serde_json::json;

use crate::case_file::{Case, FlowConfig, FlowModel, TimeConfig, TimeEvent};
use crate::error::{Error, Result};
use crate::flow::{ConvergenceRecord, Coupled};
use crate::plot::{self, Series};
use crate::vtk::{self, Field};
use vbm::airfoil::ClampCounts;
use vbm::math::Real;
use vbm::model::output;
use vbm::physics::trim::TrimStatus;
use vbm::physics::FlapAngles;
use vbm::physics::RotorLoads;
use vbm::rotor::Pitch;
use vbm::standalone::{DiskGrid, InflowModel, InflowState, Standalone};
use vbm::Model;

/// One rotor's results.
#[derive(Clone, Debug, Serialize)]
pub struct RotorSummary {
    pub name: String,
    pub thrust: f64,
    pub torque: f64,
    pub power: f64,
    pub ct: f64,
    pub cq: f64,
    pub cp: f64,
    pub cmx: f64,
    pub cmy: f64,
    pub collective_deg: f64,
    pub cyclic_cos_deg: f64,
    pub cyclic_sin_deg: f64,
    /// β0, β1c, β1s (prescribed, or the flap equation's solution).
    pub flapping: FlapAngles,
    /// In-plane hub force H along −x' [N].
    pub h_force: f64,
    /// In-plane hub force Y along y' [N].
    pub y_force: f64,
    pub trim: TrimSummary,
    pub loads: RotorLoads,
    pub clamping: ClampCounts,
    pub inflow: Option<InflowState>,
}

/// The trim outcome of a rotor.
#[derive(Clone, Debug, Serialize)]
pub struct TrimSummary {
    pub status: TrimStatus,
    pub iterations: usize,
    pub residual: f64,
}

/// What a run produced.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub rotors: Vec<RotorSummary>,
    /// Run statistics: flow model, grid, iterations, convergence, wall time.
    pub run: serde_json::Value,
    /// Files written.
    pub files: Vec<String>,
    /// The model's warnings (e.g. a disk whose cells do not cover it).
    pub warnings: Vec<String>,
}

/// Runs the case file at `path`, writing into `output` (default: the case's `output.dir`,
/// relative to the case's folder); `progress` shows a progress bar on the terminal.
pub fn run(path: &Path, output: Option<&Path>, progress: bool) -> Result<RunSummary> {
    let case = Case::from_file(path)?;
    run_case(&case, &output_dir(&case, output), progress)
}

/// Where a run of `case` writes: `output`, else the case's `output.dir` relative to its folder.
pub fn output_dir(case: &Case, output: Option<&Path>) -> PathBuf {
    tidy(&match output {
        Some(dir) => dir.to_path_buf(),
        None => case.source.base_dir.join(&case.output.dir),
    })
}

/// Runs a parsed case, writing into `dir`.
pub fn run_case(case: &Case, dir: &Path, progress: bool) -> Result<RunSummary> {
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
        FlowModel::Cfd => return run_cfd(model, &flow, dir, progress, start),
    };
    let grid = DiskGrid {
        radial: flow.rings,
        azimuthal: flow.points_per_ring,
    };
    let mut run = Standalone::new(model, inflow, flow.freestream, grid)?;
    let updates = run.run(flow.trim_updates)?;
    let history = match &flow.time {
        Some(time) => Some(run_time_history(&mut run, time, dir)?),
        None => None,
    };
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
    write_common(run.model(), &mut summary, dir, marker)?;
    summary.files.extend(history.into_iter().flatten());
    write_summary(&mut summary, dir)?;
    Ok(summary)
}

/// Columns of `time_history.csv` per rotor, after `t_s`.
const HISTORY_COLUMNS: [&str; 14] = [
    "thrust",
    "torque",
    "ct",
    "cq",
    "collective_deg",
    "beta0_deg",
    "beta1c_deg",
    "beta1s_deg",
    "lambda0",
    "lambda1c",
    "lambda1s",
    "omega_x_rad_s",
    "omega_y_rad_s",
    "omega_z_rad_s",
];

/// Marches `run` from its steady state through `time`'s steps and events; writes
/// `time_history.csv` (the start and every step), `time_history.png` (CT and λ0 of each rotor
/// against t, relative to the start) and, with computed flapping, `time_flapping.png` (β0, β1c,
/// β1s). Returns the files written.
fn run_time_history(run: &mut Standalone, time: &TimeConfig, dir: &Path) -> Result<Vec<String>> {
    let rotors = run.model().rotor_count();
    let mut events: Vec<&TimeEvent> = time.events.iter().collect();
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut pending = events.into_iter().peekable();
    let row = |run: &Standalone| -> Vec<Real> {
        let mut values = vec![run.time()];
        for i in 0..rotors {
            let state = run.model().rotor_state(i).expect("in range");
            let inflow = run.inflow_state(i).expect("in range");
            let (l, f, w) = (&state.loads, &state.loads.flapping, &state.rates.hub);
            values.extend([
                l.thrust,
                l.torque,
                l.ct,
                l.cq,
                state.pitch.collective.to_degrees(),
                f.coning_deg,
                f.cos_deg,
                f.sin_deg,
                inflow.lambda0,
                inflow.lambda1c,
                inflow.lambda1s,
                w.x,
                w.y,
                w.z,
            ]);
        }
        values
    };
    let mut rows = vec![row(run)];
    for step in 0..time.steps {
        let start = step as Real * time.dt;
        while let Some(event) = pending.next_if(|e| e.t <= start + 1e-9 * time.dt) {
            for i in 0..rotors {
                if let Some(collective) = event.collective_deg {
                    let pitch = run.model().rotor_state(i).expect("in range").pitch;
                    run.set_rotor_pitch(
                        i,
                        Pitch {
                            collective: collective.to_radians(),
                            ..pitch
                        },
                    )?;
                }
                if let Some(rates) = event.rates {
                    run.set_rotor_rates(i, rates)?;
                }
            }
        }
        run.advance(time.dt)?;
        rows.push(row(run));
    }
    let names: Vec<String> = run
        .model()
        .rotors()
        .iter()
        .map(|r| r.name().to_string())
        .collect();
    let csv = dir.join("time_history.csv");
    let mut text = String::from("t_s");
    for name in &names {
        for column in HISTORY_COLUMNS {
            text.push_str(&format!(",{column}_{name}"));
        }
    }
    for values in &rows {
        let line: Vec<String> = values.iter().map(|v| v.to_string()).collect();
        text.push('\n');
        text.push_str(&line.join(","));
    }
    text.push('\n');
    std::fs::write(&csv, text).map_err(|e| Error::io(&csv, e))?;
    // Column `name` of rotor `i` against t, times `scale`.
    let column = |i: usize, name: &str, scale: Real| -> Vec<(Real, Real)> {
        let c = 1
            + i * HISTORY_COLUMNS.len()
            + HISTORY_COLUMNS
                .iter()
                .position(|n| *n == name)
                .expect("a history column");
        rows.iter().map(|v| (v[0], scale * v[c])).collect()
    };
    // Relative to the start where the start is not zero.
    let relative = |i: usize, name: &str, label: &str| -> Series {
        let start = column(i, name, 1.0)[0].1;
        let (scale, label) = if start != 0.0 {
            (1.0 / start, format!("{}: {label} / {label}(0)", names[i]))
        } else {
            (1.0, format!("{}: {label}", names[i]))
        };
        Series {
            name: label,
            points: column(i, name, scale),
        }
    };
    let mut series = Vec::new();
    for i in 0..rotors {
        series.push(relative(i, "ct", "CT"));
        series.push(relative(i, "lambda0", "λ0"));
    }
    let png = dir.join("time_history.png");
    plot::line_chart(
        &png,
        "Time history",
        "t [s]",
        "relative to the steady start",
        &series,
        false,
    )?;
    let mut files = vec![csv, png];
    let flapping: Vec<usize> = (0..rotors)
        .filter(|&i| run.model().rotors()[i].flap_settings().is_computed())
        .collect();
    if !flapping.is_empty() {
        let mut series = Vec::new();
        for &i in &flapping {
            for (name, label) in [
                ("beta0_deg", "β0"),
                ("beta1c_deg", "β1c"),
                ("beta1s_deg", "β1s"),
            ] {
                series.push(Series {
                    name: format!("{}: {label}", names[i]),
                    points: column(i, name, 1.0),
                });
            }
        }
        let png = dir.join("time_flapping.png");
        plot::line_chart(&png, "Flapping", "t [s]", "angle [deg]", &series, false)?;
        files.push(png);
    }
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}

fn model_name(model: FlowModel) -> &'static str {
    match model {
        FlowModel::Cfd => "cfd",
        FlowModel::Uniform => "uniform",
        FlowModel::Bemt => "bemt",
        FlowModel::PittPeters => "pitt-peters",
    }
}

fn run_cfd(
    model: Model,
    flow: &FlowConfig,
    dir: &Path,
    progress: bool,
    start: Instant,
) -> Result<RunSummary> {
    let mut coupled = Coupled::new(model, flow)?;
    let bar = if progress {
        let bar = ProgressBar::new(flow.max_iterations as u64);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let outcome = coupled.run(|r: &ConvergenceRecord| {
        bar.set_position(r.iteration as u64);
        let ct: Vec<String> = r.ct.iter().map(|c| format!("{c:.5}")).collect();
        bar.set_message(format!(
            "momentum {:.2e} continuity {:.2e} load change {:.1e} CT {}",
            r.residual.momentum,
            r.residual.continuity,
            r.load_change,
            ct.join(" ")
        ));
    });
    bar.finish_and_clear();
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
    write_common(coupled.model(), &mut summary, dir, marker)?;
    write_flow(&coupled, &mut summary, dir)?;
    write_summary(&mut summary, dir)?;
    if !outcome.converged {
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
        eprintln!(
            "warning: the flow did not converge in {} iterations ({why}); results written anyway",
            outcome.iterations
        );
    }
    Ok(summary)
}

fn summarize(
    model: &Model,
    inflow: Vec<Option<InflowState>>,
    statistics: serde_json::Value,
) -> RunSummary {
    let rotors = (0..model.rotor_count())
        .zip(inflow)
        .map(|(i, inflow)| {
            let s = model.rotor_state(i).expect("in range");
            let l = s.loads;
            RotorSummary {
                name: s.name.clone(),
                thrust: l.thrust,
                torque: l.torque,
                power: l.power,
                ct: l.ct,
                cq: l.cq,
                cp: l.cp,
                cmx: l.cmx,
                cmy: l.cmy,
                collective_deg: s.pitch.collective.to_degrees(),
                cyclic_cos_deg: s.pitch.cyclic_cos.to_degrees(),
                cyclic_sin_deg: s.pitch.cyclic_sin.to_degrees(),
                flapping: FlapAngles::from(s.flapping),
                h_force: l.h_force,
                y_force: l.y_force,
                trim: TrimSummary {
                    status: s.trim_status,
                    iterations: s.trim_iterations,
                    residual: s.trim_residual,
                },
                loads: l,
                clamping: s.clamp_counts,
                inflow,
            }
        })
        .collect();
    RunSummary {
        rotors,
        run: statistics,
        files: Vec::new(),
        warnings: model.warnings().iter().map(|w| w.to_string()).collect(),
    }
}

fn write_summary(summary: &mut RunSummary, dir: &Path) -> Result<()> {
    let path = dir.join("summary.json");
    summary.files.insert(0, path.display().to_string());
    let text = serde_json::to_string_pretty(summary).expect("serialisable");
    std::fs::write(&path, text + "\n").map_err(|e| Error::io(&path, e))
}

/// Outputs every run writes: CSV tables, the disk points as VTK, loading and trim plots.
fn write_common(model: &Model, summary: &mut RunSummary, dir: &Path, marker: Real) -> Result<()> {
    let names: Vec<&str> = summary.rotors.iter().map(|r| r.name.as_str()).collect();
    let names = &names;
    let mut files: Vec<PathBuf> = Vec::new();
    let disk = (0..model.rotor_count()).flat_map(|i| {
        model
            .records(i)
            .expect("in range")
            .iter()
            .map(move |r| (names[i], r))
    });
    files.push(dir.join("disk_loading.csv"));
    output::write_disk_loading_csv(files.last().expect("pushed"), disk)?;
    let trim = (0..model.rotor_count()).flat_map(|i| {
        model
            .trim_history(i)
            .expect("in range")
            .iter()
            .map(move |t| (names[i], t))
    });
    files.push(dir.join("trim_history.csv"));
    output::write_trim_history_csv(files.last().expect("pushed"), trim)?;

    // Disk points with their loads, all rotors in one file.
    let (mut position, mut thrust, mut torque, mut rotor_index) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut fields: Vec<Vec<Real>> = vec![Vec::new(); 7];
    let mut radial = Vec::new();
    let mut torque_radial = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let radius = model.rotors()[i].tip_radius();
        let frame = model.disk(i).expect("in range").frame();
        // One pass over the disk points: global position, loads per unit disk area, section
        // data, and the map in the disk frame (x′ toward ψ = 0, y′ = n × x′).
        let mut map: Vec<(Real, Real, Real)> = Vec::new();
        for record in model.records(i).expect("in range") {
            let d = frame.radial(record.psi) * record.r;
            position.extend_from_slice((frame.centre + d).coords.as_slice());
            // Thrust per unit disk area dT′·share/ΔS = B dT′ / (2π r) [Pa], torque
            // dQ′·r·share/ΔS [N/m].
            let per_area = record.share / record.area;
            thrust.push(record.dt * per_area);
            torque.push(record.dq * record.r * per_area);
            map.push((
                d.dot(&frame.x_axis),
                d.dot(&frame.y_axis),
                record.dt * per_area,
            ));
            let values = [
                record.alpha.to_degrees(),
                record.mach,
                record.reynolds,
                record.cl,
                record.cd,
                record.loss_factor,
                record.pitch.to_degrees(),
            ];
            for (f, v) in fields.iter_mut().zip(values) {
                f.push(v);
            }
            rotor_index.push(i as Real);
        }
        files.push(dir.join(format!("disk_loading_{name}.png")));
        plot::disk_map(
            files.last().expect("pushed"),
            &format!("{name}: thrust per unit disk area"),
            "dT/dA [Pa]",
            &map,
            (radius, marker * radius),
            tilt_marker(model, i).as_ref(),
        )?;
        let (thrust_curve, torque_curve) = radial_distribution(model, i, marker * radius);
        radial.push(Series {
            name: name.to_string(),
            points: thrust_curve,
        });
        torque_radial.push(Series {
            name: name.to_string(),
            points: torque_curve,
        });
    }
    files.push(dir.join("disk.vtk"));
    let names_of_fields = [
        "alpha_deg",
        "mach",
        "reynolds",
        "cl",
        "cd",
        "loss_factor",
        "pitch_deg",
    ];
    let mut vtk_fields = vec![
        Field {
            name: "thrust_per_area",
            components: 1,
            values: &thrust,
        },
        Field {
            name: "torque_per_area",
            components: 1,
            values: &torque,
        },
        Field {
            name: "rotor",
            components: 1,
            values: &rotor_index,
        },
    ];
    for (name, values) in names_of_fields.iter().zip(&fields) {
        vtk_fields.push(Field {
            name,
            components: 1,
            values,
        });
    }
    vtk::write_points(
        files.last().expect("pushed"),
        "vbm rotor disks",
        &position,
        &vtk_fields,
    )?;
    files.push(dir.join("radial_thrust.png"));
    plot::line_chart(
        files.last().expect("pushed"),
        "Radial thrust distribution",
        "r/R",
        "dT/dr [N/m]",
        &radial,
        false,
    )?;
    files.push(dir.join("radial_torque.png"));
    plot::line_chart(
        files.last().expect("pushed"),
        "Radial torque distribution",
        "r/R",
        "dQ/dr [N]",
        &torque_radial,
        false,
    )?;
    let trim: Vec<Series> = names
        .iter()
        .enumerate()
        .map(|(i, name)| Series {
            name: format!("{name} residual"),
            points: model
                .trim_history(i)
                .expect("in range")
                .iter()
                .map(|t| (t.iteration as Real, t.residual))
                .collect(),
        })
        .collect();
    files.push(dir.join("trim_convergence.png"));
    plot::line_chart(
        files.last().expect("pushed"),
        "Trim convergence",
        "trim update",
        "|target − coefficients|",
        &trim,
        true,
    )?;
    summary
        .files
        .extend(files.iter().map(|f| f.display().to_string()));
    Ok(())
}

/// Points (x, y) of a curve.
type Curve = Vec<(Real, Real)>;

/// Radial distributions of rotor `index`: dT/dr [N/m] and dQ/dr [N] against r/R, from the
/// disk records, each spread evenly over the radial width `width` [m] of its cell or ring
/// and binned in 40 rings (so that disk cells coarser than the bins leave no gaps).
fn radial_distribution(model: &Model, index: usize, width: Real) -> (Curve, Curve) {
    let rotor = &model.rotors()[index];
    let (root, tip) = (rotor.root_radius(), rotor.tip_radius());
    let bins = 40;
    let bin = (tip - root) / bins as Real;
    let mut thrust = vec![0.0; bins];
    let mut torque = vec![0.0; bins];
    for r in model.records(index).expect("in range") {
        // A disk point carries dT′·share of thrust and dQ′·r·share of torque.
        let (t, q) = (r.dt * r.share, r.dq * r.r * r.share);
        let (lo, hi) = ((r.r - 0.5 * width).max(root), (r.r + 0.5 * width).min(tip));
        let span = (hi - lo).max(1e-12 * tip);
        for k in 0..bins {
            let (a, b) = (root + k as Real * bin, root + (k + 1) as Real * bin);
            let overlap = (b.min(hi) - a.max(lo)).max(0.0) / span;
            thrust[k] += overlap * t / bin;
            torque[k] += overlap * q / bin;
        }
    }
    let x = |k: usize| (root + (k as Real + 0.5) * bin) / tip;
    (
        (0..bins).map(|k| (x(k), thrust[k])).collect(),
        (0..bins).map(|k| (x(k), torque[k])).collect(),
    )
}

/// Outputs of the flow solver: convergence history, the field as VTK, residual plot.
fn write_flow(coupled: &Coupled, summary: &mut RunSummary, dir: &Path) -> Result<()> {
    let names: Vec<&str> = summary.rotors.iter().map(|r| r.name.as_str()).collect();
    let mut files = Vec::new();
    files.push(dir.join("convergence.csv"));
    crate::convergence::write_convergence_csv(
        files.last().expect("pushed"),
        &names,
        coupled.history(),
    )?;
    let solver = coupled.solver();
    let (velocity, pressure) = (coupled.velocity(), coupled.pressure());
    files.push(dir.join("axis.csv"));
    write_axis_csv(files.last().expect("pushed"), coupled, &velocity, &pressure)?;
    files.push(dir.join("flow.vtk"));
    vtk::write_rectilinear(
        files.last().expect("pushed"),
        "vbm built-in flow solver",
        &solver.grid,
        &[
            Field {
                name: "velocity",
                components: 3,
                values: &velocity,
            },
            Field {
                name: "pressure",
                components: 1,
                values: &pressure,
            },
            Field {
                name: "source",
                components: 3,
                values: &coupled.source(),
            },
        ],
    )?;
    let history = coupled.history();
    let curve = |f: &dyn Fn(&ConvergenceRecord) -> Real| -> Vec<(Real, Real)> {
        history
            .iter()
            .map(|r| (r.iteration as Real, f(r)))
            .collect()
    };
    let series = vec![
        Series {
            name: "momentum".into(),
            points: curve(&|r| r.residual.momentum),
        },
        Series {
            name: "continuity".into(),
            points: curve(&|r| r.residual.continuity),
        },
        Series {
            name: "load change".into(),
            points: curve(&|r| r.load_change),
        },
    ];
    files.push(dir.join("residuals.png"));
    plot::line_chart(
        files.last().expect("pushed"),
        "Flow solver convergence",
        "iteration",
        "residual",
        &series,
        true,
    )?;
    summary
        .files
        .extend(files.iter().map(|f| f.display().to_string()));
    Ok(())
}

/// Writes, per rotor, the flow along its axis through the hub: at every half cell of the core
/// grid, the distance s from the hub along n [m], the point, the speed of the air against n
/// (−u·n, the inflow) [m/s] and the pressure [Pa], trilinear between cell centres.
fn write_axis_csv(
    path: &Path,
    coupled: &Coupled,
    velocity: &[Real],
    pressure: &[Real],
) -> Result<()> {
    let grid = &coupled.solver().grid;
    let step = 0.5
        * grid
            .axes
            .iter()
            .flat_map(|a| (0..a.cells()).map(|i| a.width(i)))
            .fold(Real::INFINITY, Real::min);
    let mut text = String::from("rotor,s_m,x_m,y_m,z_m,inflow_m_s,pressure_pa\n");
    let model = coupled.model();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let frame = model.disk(i).expect("in range").frame();
        let at = |s: Real| {
            let x = frame.centre + frame.normal * s;
            let point = [x.x, x.y, x.z];
            let u = grid.interpolate(velocity, 3, point)?;
            let p = grid.interpolate(pressure, 1, point)?;
            let inflow = -(u[0] * frame.normal.x + u[1] * frame.normal.y + u[2] * frame.normal.z);
            Some((point, inflow, p[0]))
        };
        // From the upstream end of the grid to the downstream one.
        let first = (1..)
            .take_while(|k| at(-(*k as Real) * step).is_some())
            .count() as i64;
        for k in -first.. {
            let s = k as Real * step;
            let Some((x, inflow, p)) = at(s) else { break };
            text.push_str(&format!(
                "{},{s},{},{},{},{inflow},{p}\n",
                rotor.name(),
                x[0],
                x[1],
                x[2]
            ));
        }
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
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

/// The tip-path plane's tilt of rotor `index` for its disk map: toward the blade's highest
/// point, ψ = atan2(β1s, β1c), tilted by √(β1c² + β1s²); none for an untilted rotor.
fn tilt_marker(model: &Model, index: usize) -> Option<plot::TiltMarker> {
    let f = model.rotor_state(index)?.flapping;
    let tilt = f.cos.hypot(f.sin);
    if tilt < 1e-4 {
        return None;
    }
    let frame = model.disk(index)?.frame();
    let high = frame.radial(f.sin.atan2(f.cos));
    Some(plot::TiltMarker {
        direction: (high.dot(&frame.x_axis), high.dot(&frame.y_axis)),
        label: format!(
            "tip-path plane up {:.2}° (β0 {:.2}°)",
            tilt.to_degrees(),
            f.coning.to_degrees()
        ),
    })
}

/// What `vbm check` says of a blade table's extent, and of what carries it to the root and
/// the tip where it stops short.
fn blade_extent_line(blade: &vbm::config::BladeConfig, root: Real) -> String {
    let (Some(first), Some(last)) = (blade.stations.first(), blade.stations.last()) else {
        return String::new();
    };
    let (a, b) = (first.r_over_r, last.r_over_r);
    let mut line = format!(
        "  blade: {} stations from r/R = {a} to {b}",
        blade.stations.len()
    );
    if blade.extrapolate == vbm::config::Extrapolation::Constant {
        if a > root + 1e-9 {
            line.push_str(&format!(
                "; the first station's chord, twist and airfoil held from the root (r/R = {root:.4})"
            ));
        }
        if b < 1.0 - 1e-9 {
            line.push_str("; the last station's chord, twist and airfoil held to the tip");
        }
        line.push_str(" (blade.extrapolate = \"constant\")");
    }
    line + "\n"
}

/// What `vbm check` says of a rotor's blade motion: the model and what it will solve.
fn flapping_line(f: &vbm::rotor::FlapSettings, blades: u32) -> String {
    use vbm::rotor::FlapModel;
    let degrees = |x: f64| x.to_degrees();
    let velocity = if f.velocity {
        "flap velocity in the velocity triangle"
    } else {
        "flap velocity neglected"
    };
    let delta3 = degrees(f.tan_delta3.atan());
    match f.model {
        FlapModel::Prescribed => format!(
            "  flapping prescribed: β0 {:.3}°, β1c {:.3}°, β1s {:.3}°, δ3 {delta3:.1}°, {velocity}\n",
            degrees(f.initial.coning),
            degrees(f.initial.cos),
            degrees(f.initial.sin)
        ),
        FlapModel::Hinged => format!(
            "  flapping hinged, solved for β0, β1c, β1s: e = {:.4} m, Kβ {} N·m/rad, precone {:.2}°, Iβ {:.4} kg·m², Sβ {:.4} kg·m, δ3 {delta3:.1}°, {velocity}\n",
            f.hinge_offset,
            f.spring,
            degrees(f.precone),
            f.inertia,
            f.mass_moment
        ),
        FlapModel::Gimbal => format!(
            "  flapping gimbal ({blades} blades tilt together), solved for β1c, β1s: hub spring {} N·m/rad, coning = precone {:.2}°, δ3 {delta3:.1}°, {velocity}\n",
            f.hub_spring,
            degrees(f.precone)
        ),
    }
}

/// A description of what a configuration will do, for `vbm check`: rotors, frames, tables.
pub fn describe(case: &Case) -> Result<String> {
    let (config, source) = (&case.config, &case.source);
    let model = Model::from_config(config, source, Some(1))?;
    let mut out = String::new();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let f = model.disk(i).expect("in range").frame();
        let c = &config.rotors[i];
        out.push_str(&format!(
            "rotor {i} \"{}\": centre {:?}, normal [{:.4}, {:.4}, {:.4}], x' [{:.4}, {:.4}, {:.4}], {:?}\n",
            rotor.name(), c.centre, f.normal.x, f.normal.y, f.normal.z, f.x_axis.x, f.x_axis.y, f.x_axis.z, f.sense
        ));
        out.push_str(&format!(
            "  R = {} m, root {} m, {} blades, {} rpm (tip speed {:.2} m/s), mode {:?}, tip loss {:?}, trim {:?}\n",
            rotor.tip_radius(),
            rotor.root_radius(),
            rotor.blades(),
            c.rpm,
            rotor.tip_speed(),
            c.mode,
            rotor.tip_loss(),
            rotor.trim_settings().mode
        ));
        out.push_str(&flapping_line(rotor.flap_settings(), rotor.blades()));
        if let Some(blade) = &c.blade {
            out.push_str(&blade_extent_line(
                blade,
                rotor.root_radius() / rotor.tip_radius(),
            ));
        }
        for (name, path) in &c.airfoils {
            let index = c.airfoils.keys().position(|k| k == name).expect("own key");
            let a = &rotor.airfoils()[index];
            let res: Vec<f64> = a.cl().curves().filter_map(|k| k.reynolds).collect();
            let machs: Vec<f64> = a.cl().curves().filter_map(|k| k.mach).collect();
            let range = |v: &[f64]| {
                if v.is_empty() {
                    "any".to_string()
                } else {
                    format!(
                        "{}..{}",
                        v.iter().cloned().fold(f64::INFINITY, f64::min),
                        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    )
                }
            };
            out.push_str(&format!(
                "  airfoil {name} ({path}): \"{}\", {} Cl curves, Re {}, Mach {}\n",
                a.name(),
                a.cl().curves().count(),
                range(&res),
                range(&machs)
            ));
        }
    }
    if let Some(flow) = &case.flow {
        if flow.model == FlowModel::Cfd {
            let coupled = Coupled::new(model, flow)?;
            let grid = &coupled.solver().grid;
            out.push_str(&format!(
                "flow: built-in solver, free stream {:?}, grid {:?} = {} cells, h = R/{}, viscosity {:.3e} m²/s\n",
                flow.freestream,
                grid.dims(),
                grid.cell_count(),
                flow.grid.cells_per_radius,
                coupled.solver().viscosity()
            ));
            let model = coupled.model();
            for (rotor, i) in model.rotors().iter().zip(0..) {
                let disk = model.disk(i).expect("in range");
                let coverage = disk.coverage().map_or(String::new(), |c| {
                    format!(
                        ", {:.2}% of the annulus area {:.4} m²",
                        100.0 * c.area / c.annulus_area,
                        c.annulus_area
                    )
                });
                out.push_str(&format!(
                    "  rotor \"{}\": {} disk cells, disk area {:.4} m²{coverage}\n",
                    rotor.name(),
                    disk.owned_cells().len(),
                    disk.owned_cells().iter().map(|c| c.area).sum::<Real>()
                ));
            }
            for w in model.warnings() {
                out.push_str(&format!("  warning: {w}\n"));
            }
        } else {
            out.push_str(&format!(
                "flow: {}, free stream {:?}, disk grid {} rings × {} points per rotor\n",
                model_name(flow.model),
                flow.freestream,
                flow.rings,
                flow.points_per_ring
            ));
        }
    }
    Ok(out)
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
