//! A run's checkpoint, the `checkpoint/` folder of its output set: what `vbm run --restart`
//! needs to go on as if it had never stopped. `run.json` holds the case's identity (flow model,
//! free stream, grid or time step), the rotors' state (`Model::save_state` or
//! `Standalone::save_state`) and the progress (the built-in solver's convergence history, or the
//! time history's rows and step); on the built-in solver `flow.bin` holds the flow field.
//!
//! `flow.bin`: the 8 bytes `VBMFLOW1`, then five arrays (u, v, w at the faces, pressure,
//! pressure increment), each a little-endian u64 count followed by that many little-endian
//! f64 — every bit of the field, so that the restarted run equals the uninterrupted one.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use vbm::math::Real;

use crate::error::{Error, Result};
use crate::flow::{ConvergenceRecord, Coupled, StepResidual};

/// The checkpoint's folder in an output set.
pub const FOLDER: &str = "checkpoint";
const FORMAT: &str = "vbm-run-checkpoint";
const VERSION: u32 = 1;
const FLOW_MAGIC: &[u8; 8] = b"VBMFLOW1";

/// What a run is, for a restart to check it goes on with the same one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseIdentity {
    /// The flow model, as in the case file.
    pub model: String,
    /// The free stream [m/s].
    pub freestream: [Real; 3],
    /// The built-in solver's grid dimensions (none on an inflow model).
    pub grid_dims: Option<[usize; 3]>,
    /// The time history's step \[s] (none without one).
    pub time_step_s: Option<Real>,
}

/// How far the run had come.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Progress {
    /// The built-in solver after `history.len()` iterations.
    Flow {
        history: Vec<SavedRecord>,
        quiet_run: usize,
    },
    /// A time history after `step` steps on an inflow model.
    Time {
        step: usize,
        events_applied: usize,
        trim_updates: usize,
        rows: Vec<Vec<Real>>,
    },
}

/// One iteration of the convergence history (the load change is `None` while infinite).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedRecord {
    iteration: usize,
    residual: [Real; 2],
    pressure_iterations: usize,
    load_change: Option<Real>,
    thrust: Vec<Real>,
    ct: Vec<Real>,
    torque: Vec<Real>,
    inflow: Vec<Real>,
}

impl SavedRecord {
    pub fn of(r: &ConvergenceRecord) -> Self {
        SavedRecord {
            iteration: r.iteration,
            residual: [r.residual.momentum, r.residual.continuity],
            pressure_iterations: r.residual.pressure_iterations,
            load_change: r.load_change.is_finite().then_some(r.load_change),
            thrust: r.thrust.clone(),
            ct: r.ct.clone(),
            torque: r.torque.clone(),
            inflow: r.inflow.clone(),
        }
    }

    pub fn record(&self) -> ConvergenceRecord {
        ConvergenceRecord {
            iteration: self.iteration,
            residual: StepResidual {
                momentum: self.residual[0],
                continuity: self.residual[1],
                pressure_iterations: self.pressure_iterations,
            },
            load_change: self.load_change.unwrap_or(Real::INFINITY),
            thrust: self.thrust.clone(),
            ct: self.ct.clone(),
            torque: self.torque.clone(),
            inflow: self.inflow.clone(),
        }
    }
}

/// A checkpoint in memory.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    format: String,
    version: u32,
    pub case: CaseIdentity,
    /// The rotors' state (`Model::save_state` on the built-in solver, else
    /// `Standalone::save_state`).
    pub state: serde_json::Value,
    pub progress: Progress,
    /// The built-in solver's flow field (in `flow.bin`).
    #[serde(skip)]
    pub fields: Option<[Vec<Real>; 5]>,
}

impl Checkpoint {
    /// The checkpoint of a run on the built-in solver, now.
    pub fn of_flow(case: CaseIdentity, coupled: &Coupled) -> Self {
        let (history, quiet_run) = coupled.progress();
        Checkpoint {
            format: FORMAT.into(),
            version: VERSION,
            case,
            state: serde_json::from_str(&coupled.model().save_state()).expect("JSON"),
            progress: Progress::Flow {
                history: history.iter().map(SavedRecord::of).collect(),
                quiet_run,
            },
            fields: Some(coupled.solver().fields().map(<[Real]>::to_vec)),
        }
    }

    /// The checkpoint of a time history on an inflow model with the standalone run's `state`.
    pub fn of_time(case: CaseIdentity, state: &str, progress: Progress) -> Self {
        Checkpoint {
            format: FORMAT.into(),
            version: VERSION,
            case,
            state: serde_json::from_str(state).expect("JSON"),
            progress,
            fields: None,
        }
    }

    /// Writes the checkpoint into `dir/checkpoint/`; the files written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let folder = dir.join(FOLDER);
        std::fs::create_dir_all(&folder).map_err(|e| Error::io(&folder, e))?;
        let path = folder.join("run.json");
        let text = serde_json::to_string(self).expect("a checkpoint serialises");
        vbm::util::files::write_text(&path, &text)?;
        let mut files = vec![path];
        if let Some(fields) = &self.fields {
            let path = folder.join("flow.bin");
            vbm::util::files::write_atomically(&path, |w| write_fields(w, fields))?;
            files.push(path);
        }
        Ok(files)
    }

    /// Reads the checkpoint of the run whose output folder is `dir`, checked to be of `case`.
    pub fn read(dir: &Path, case: &CaseIdentity) -> Result<Checkpoint> {
        let folder = dir.join(FOLDER);
        let path = folder.join("run.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Error::Case(format!(
                "cannot restart from {}: {e}; a run writes its checkpoint there when it ends or is interrupted",
                path.display()
            ))
        })?;
        let mut checkpoint: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| Error::Case(format!("{}: not a vbm checkpoint: {e}", path.display())))?;
        if checkpoint.format != FORMAT || checkpoint.version == 0 || checkpoint.version > VERSION {
            return Err(Error::Case(format!(
                "{}: \"{}\" version {}; this vbm reads \"{FORMAT}\" versions 1 to {VERSION}",
                path.display(),
                checkpoint.format,
                checkpoint.version
            )));
        }
        if checkpoint.case != *case {
            return Err(Error::Case(format!(
                "{} is of another case: {:?} there, {case:?} in this one; restart a run with the case it ran",
                path.display(),
                checkpoint.case
            )));
        }
        if let Progress::Flow { .. } = checkpoint.progress {
            let path = folder.join("flow.bin");
            checkpoint.fields = Some(read_fields(&path)?);
        }
        Ok(checkpoint)
    }
}

fn write_fields(w: &mut dyn Write, fields: &[Vec<Real>; 5]) -> std::io::Result<()> {
    w.write_all(FLOW_MAGIC)?;
    for field in fields {
        w.write_all(&(field.len() as u64).to_le_bytes())?;
        for v in field {
            w.write_all(&v.to_le_bytes())?;
        }
    }
    Ok(())
}

fn read_fields(path: &Path) -> Result<[Vec<Real>; 5]> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bad = |why: &str| Error::Case(format!("{}: not a vbm flow field: {why}", path.display()));
    let rest = bytes
        .strip_prefix(FLOW_MAGIC.as_slice())
        .ok_or_else(|| bad("it does not start with VBMFLOW1"))?;
    let mut at = 0;
    let mut take = |n: usize| -> Result<&[u8]> {
        let slice = rest.get(at..at + n).ok_or_else(|| bad("it ends early"))?;
        at += n;
        Ok(slice)
    };
    let mut fields: [Vec<Real>; 5] = Default::default();
    for field in &mut fields {
        let count = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes")) as usize;
        let data = take(
            count
                .checked_mul(8)
                .ok_or_else(|| bad("a count overflows"))?,
        )?;
        *field = data
            .chunks_exact(8)
            .map(|b| Real::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
    }
    Ok(fields)
}
