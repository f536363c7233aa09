//! `summary.json`: per rotor its loads, coefficients, angles, trim outcome, clamping and
//! inflow state; the run's statistics and the files written.

use std::path::PathBuf;

use serde::Serialize;
use vbm::airfoil::ClampCounts;
use vbm::physics::trim::TrimStatus;
use vbm::physics::{FlapAngles, RotorLoads};
use vbm::standalone::InflowState;
use vbm::Model;

use crate::error::Result;
use crate::output_set::OutputSet;

/// One rotor's results.
#[derive(Clone, Debug, Serialize)]
pub struct RotorSummary {
    /// Rotor name.
    pub name: String,
    /// Thrust along the disk normal [N].
    pub thrust: f64,
    /// Shaft torque [N·m].
    pub torque: f64,
    /// Shaft power [W].
    pub power: f64,
    /// Thrust coefficient T/(ρπR²(ΩR)²).
    pub ct: f64,
    /// Torque coefficient.
    pub cq: f64,
    /// Power coefficient.
    pub cp: f64,
    /// Hub moment coefficient about x'.
    pub cmx: f64,
    /// Hub moment coefficient about y'.
    pub cmy: f64,
    /// Collective θ0 [deg].
    pub collective_deg: f64,
    /// Cosine cyclic θ1c [deg].
    pub cyclic_cos_deg: f64,
    /// Sine cyclic θ1s [deg].
    pub cyclic_sin_deg: f64,
    /// Rotor speed [rev/min] (an rpm trim's result, or the configured speed).
    pub rpm: f64,
    /// β0, β1c, β1s (prescribed, or the flap equation's solution).
    pub flapping: FlapAngles,
    /// In-plane hub force H along −x' [N].
    pub h_force: f64,
    /// In-plane hub force Y along y' [N].
    pub y_force: f64,
    /// How the trim ended.
    pub trim: TrimSummary,
    /// Every load and coefficient.
    pub loads: RotorLoads,
    /// Airfoil lookups clamped to the tables' Mach and Reynolds ranges.
    pub clamping: ClampCounts,
    /// The inflow model's state (none on the flow solver).
    pub inflow: Option<InflowState>,
}

/// The trim outcome of a rotor.
#[derive(Clone, Debug, Serialize)]
pub struct TrimSummary {
    /// Status of the latest update.
    pub status: TrimStatus,
    /// Updates made.
    pub iterations: usize,
    /// Residual of the latest update.
    pub residual: f64,
}

/// How far a run got when its outputs were written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// It ran to its end (converged or at its iteration limit).
    Complete,
    /// It was asked to stop (SIGINT, SIGTERM) and wrote what it had; `--restart` goes on.
    Interrupted,
    /// It is still running: this set was written on the way (`output.checkpoint_every`).
    Checkpoint,
}

/// What a run produced.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// How far the run got.
    pub status: RunStatus,
    /// Per rotor.
    pub rotors: Vec<RotorSummary>,
    /// Run statistics: flow model, grid, iterations, convergence, wall time.
    pub run: serde_json::Value,
    /// Files written.
    pub files: Vec<String>,
    /// The model's warnings (e.g. a disk whose cells do not cover it).
    pub warnings: Vec<String>,
    /// What the run has to tell beyond the summary (a flow that did not converge), for the
    /// program to print; not written to `summary.json`.
    #[serde(skip)]
    pub notices: Vec<String>,
}

/// The summary of `model`'s rotors after a run with the inflow states `inflow` (one per
/// rotor, `None` on the flow solver) and the run's `statistics`; no files yet.
pub(crate) fn summarize(
    model: &Model,
    inflow: Vec<Option<InflowState>>,
    statistics: serde_json::Value,
    warnings: Vec<String>,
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
                rpm: s.speed * 60.0 / std::f64::consts::TAU,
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
        status: RunStatus::Complete,
        rotors,
        run: statistics,
        files: Vec::new(),
        warnings,
        notices: Vec::new(),
    }
}

/// Lists `files` (written into `set`'s staging folder) in `summary` by where they will be,
/// writes `summary.json` first in the list, and commits the set.
pub(crate) fn commit_set(
    summary: &mut RunSummary,
    set: OutputSet,
    files: &[PathBuf],
) -> Result<()> {
    let path = set.staging().join("summary.json");
    summary.files = std::iter::once(&path)
        .chain(files)
        .map(|f| set.final_path(f).display().to_string())
        .collect();
    let text = serde_json::to_string_pretty(summary).expect("serialisable");
    vbm::util::files::write_text(&path, &(text + "\n"))?;
    set.commit()
}
