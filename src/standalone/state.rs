//! A standalone run's state as versioned JSON, for a time history that stops and goes on: the
//! model's state (`Model::save_state`), each rotor's inflow state, the runner's trim
//! controllers, the time and the inflow iterations. Restored on a run made from the same
//! configuration, inflow model, free stream and disk grid, the next step equals that of the
//! run that saved it, bit for bit.

use serde::{Deserialize, Serialize};

use super::{InflowState, Standalone};
use crate::model::state::SavedTrim;
use crate::util::error::{Error, Result};
use crate::util::math::Real;

/// The `format` of a saved standalone state.
const FORMAT: &str = "vbm-standalone-state";
/// The version written (and the newest read).
const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedStandalone {
    format: String,
    version: u32,
    /// The model's state (`Model::save_state`).
    model: serde_json::Value,
    /// Per rotor, its inflow state.
    inflow: Vec<InflowState>,
    /// Per rotor, the runner's trim controller.
    trims: Vec<SavedTrim>,
    /// Time advanced \[s].
    time_s: Real,
    /// Inflow iterations of the last convergence.
    inflow_iterations: usize,
}

impl Standalone {
    /// The run's state as versioned JSON (see the module documentation).
    pub fn save_state(&self) -> String {
        let saved = SavedStandalone {
            format: FORMAT.into(),
            version: VERSION,
            model: self.model.save_state_value(),
            inflow: self.rotors.iter().map(|r| r.state.clone()).collect(),
            trims: self.trims.iter().map(SavedTrim::of).collect(),
            time_s: self.time,
            inflow_iterations: self.inflow_iterations,
        };
        serde_json::to_string(&saved).expect("a saved state serialises")
    }

    /// Puts back a state from [`Standalone::save_state`] of a run of the same configuration
    /// and disk grid; refused, changing nothing, if it is not one (the difference is named).
    pub fn restore_state(&mut self, text: &str) -> Result<()> {
        let bad = |why: String| Error::input(format!("the saved standalone state {why}"));
        let saved: SavedStandalone = serde_json::from_str(text).map_err(|e| {
            bad(format!(
                "is not valid: {e} (it is the text save_state wrote)"
            ))
        })?;
        if saved.format != FORMAT || saved.version == 0 || saved.version > VERSION {
            return Err(bad(format!(
                "is \"{}\" version {}; this vbm reads \"{FORMAT}\" versions 1 to {VERSION}",
                saved.format, saved.version
            )));
        }
        let rotors = self.rotors.len();
        if saved.inflow.len() != rotors || saved.trims.len() != rotors {
            return Err(bad(format!(
                "holds {} rotors, this run {rotors}",
                saved.inflow.len()
            )));
        }
        let rings = self.grid.radial;
        if let Some((i, s)) = saved
            .inflow
            .iter()
            .enumerate()
            .find(|(_, s)| s.ring_velocity.len() != rings || s.ring_branch.len() != rings)
        {
            return Err(bad(format!(
                "has {} rings for rotor {i}, but this run's disk grid has {rings}",
                s.ring_velocity.len()
            )));
        }
        if !saved.time_s.is_finite() {
            return Err(bad(format!("has the time {} s", saved.time_s)));
        }
        // The model last: its restore is checked and atomic, so a refusal changes nothing.
        self.model.restore_state_value(saved.model)?;
        for (rotor, state) in self.rotors.iter_mut().zip(saved.inflow) {
            rotor.state = state;
        }
        self.trims = saved.trims.iter().map(SavedTrim::trim).collect();
        self.time = saved.time_s;
        self.inflow_iterations = saved.inflow_iterations;
        Ok(())
    }
}
