//! The model a host works with: the rotors of a configuration, the host's cells, and the
//! per-call evaluation of every rotor's momentum sources.
//!
//! Call order: create (from a file or text) → `set_cells` once → `compute_sources` every
//! iteration → read `rotor_state` / records. Outputs are written only on success.

mod cells;
mod compute;
mod controls;
mod diagnose;
mod evaluation;
mod line;
pub mod output;
mod reduction;
mod runtime;
pub(crate) mod state;
mod update;

use std::path::Path;

pub use reduction::Reducer;
pub use state::{STATE_FORMAT, STATE_VERSION};

use crate::airfoil::ClampCounts;
use crate::config::{Config, Source};
use crate::disk::Disk;
use crate::geometry::CellGeometry;
use crate::physics::actuator_line::BladeLoads;
use crate::physics::loads::RotorLoads;
use crate::physics::motion::Rates;
use crate::physics::record::DiskRecord;
use crate::physics::trim::{Trim, TrimRecord, TrimStatus};
use crate::rotor::{AirfoilCache, Flapping, Fluid, Pitch, Rotor, Selection};
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};
use compute::Scratch;
use runtime::{LastEvaluation, RotorRuntime};

/// The state of one rotor after the last evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorState {
    /// Rotor name.
    pub name: String,
    /// Loads and coefficients.
    pub loads: RotorLoads,
    /// Current blade pitch.
    pub pitch: Pitch,
    /// Current flapping (prescribed, the controller's latest solution, or its state in time).
    pub flapping: Flapping,
    /// Flapping rates (in time) and the hub's body rates.
    pub rates: Rates,
    /// Current rotor speed Ω [rad/s] (the configured one unless a host or an rpm trim moved it).
    pub speed: Real,
    /// Airfoil clamping counted over all evaluations.
    pub clamp_counts: ClampCounts,
    /// Residual of the latest trim update (L2 norm of target − coefficients).
    pub trim_residual: Real,
    /// Trim updates made.
    pub trim_iterations: usize,
    /// Status of the latest trim update.
    pub trim_status: TrimStatus,
    /// The shaft torque the drive took over the last time step [N·m] (0 without a drive or
    /// before the first step).
    pub shaft_torque: Real,
}

/// Rotors, cells and the evaluation of their sources.
pub struct Model {
    fluid: Fluid,
    /// The rotors as configured (never changed after creation).
    rotors: Vec<Rotor>,
    /// Per rotor, how its cells are selected (the configuration's rule, or the host's cells).
    selections: Vec<Selection>,
    /// Per rotor, its disk at the current pose with the located cells.
    disks: Vec<Disk>,
    /// The host cells in any disk, ascending, each once: the entries of the sparse arrays.
    disk_cells: Vec<usize>,
    /// Per rotor, its run-time state (angles, rates, trim controller, …).
    runtimes: Vec<RotorRuntime>,
    /// Per rotor, what its last evaluation gave (per-cell forces and records, loads).
    last: Vec<LastEvaluation>,
    /// Per rotor, the buffers a call evaluates into: they become `last` when it succeeds.
    trial: Vec<LastEvaluation>,
    /// The host's cells, once registered: centres (3n) and volumes (n).
    cells: Option<(Vec<Real>, Vec<Real>)>,
    /// The cells' geometry, for floating disks.
    geometry: Option<CellGeometry>,
    /// How many of the registered cells, at the end, are a parallel host's halo.
    halo: usize,
    /// Per rotor, the warning from locating its disk (partial coverage), if any.
    warnings: Vec<Option<String>>,
    /// Per rotor, the latest warning of its blades reaching their flap stop, if any.
    stop_warnings: Vec<Option<String>>,
    /// Per rotor, whether its moved speed takes its sections outside the airfoil tables.
    speed_warnings: Vec<Option<String>>,
    /// Per rotor, what its configuration leaves for the user to know (a root inside the hinge).
    notes: Vec<Option<String>>,
    /// The model's worker threads.
    pool: rayon::ThreadPool,
    /// Reused per-call buffers.
    scratch: Scratch,
    /// Sum across the ranks of a parallel host, if any.
    reducer: Option<Reducer>,
    /// The clock of a time-accurate run; `None` until the first `advance` (a steady model).
    clock: Option<Clock>,
}

/// Time as the host moved it.
#[derive(Clone, Copy, Debug, Default)]
struct Clock {
    /// Time advanced \[s].
    time: Real,
    /// The part of it the flap equations have not followed yet \[s] (the next evaluation
    /// integrates them over it).
    pending: Real,
}

impl Model {
    /// A model from a configuration file (relative airfoil paths resolve against its folder).
    /// `threads` overrides the configuration's thread count.
    pub fn from_file(path: &Path, threads: Option<usize>) -> Result<Model> {
        let (config, source) = Config::from_file(path)?;
        Model::from_config(&config, &source, threads)
    }

    /// A model from configuration text; relative airfoil paths resolve against `base_dir`.
    pub fn from_json(text: &str, base_dir: &Path, threads: Option<usize>) -> Result<Model> {
        let config = Config::parse(text, "<string>")?;
        let source = Source {
            origin: "<string>".into(),
            base_dir: base_dir.to_path_buf(),
        };
        Model::from_config(&config, &source, threads)
    }

    /// A model from a checked configuration.
    pub fn from_config(config: &Config, source: &Source, threads: Option<usize>) -> Result<Model> {
        let mut cache = AirfoilCache::default();
        let rotors = config
            .rotors
            .iter()
            .enumerate()
            .map(|(i, r)| {
                Rotor::from_config(
                    r,
                    i,
                    &source.base_dir,
                    &mut cache,
                    &source.origin,
                    config.fluid.density,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        let threads = threads.or(config.threads).unwrap_or(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::system(format!("cannot start {threads} worker threads: {e}")))?;
        let warnings = vec![None; rotors.len()];
        let fluid = Fluid {
            density: config.fluid.density,
            viscosity: config.fluid.viscosity,
            speed_of_sound: config.fluid.speed_of_sound,
            gravity: config.fluid.gravity.map_or(Vector3::zeros(), Vector3::from),
        };
        Ok(Model {
            selections: rotors.iter().map(|r| r.selection.clone()).collect(),
            disks: rotors.iter().map(|r| Disk::unlocated(r.frame)).collect(),
            disk_cells: Vec::new(),
            runtimes: rotors
                .iter()
                .map(|r| RotorRuntime::new(r, fluid.gravity))
                .collect(),
            last: vec![LastEvaluation::default(); rotors.len()],
            trial: vec![LastEvaluation::default(); rotors.len()],
            stop_warnings: vec![None; rotors.len()],
            speed_warnings: vec![None; rotors.len()],
            notes: config
                .rotors
                .iter()
                .map(crate::rotor::configuration_note)
                .collect(),
            fluid,
            rotors,
            cells: None,
            geometry: None,
            halo: 0,
            warnings,
            pool,
            scratch: Scratch::default(),
            reducer: None,
            clock: None,
        })
    }

    /// `Ok` if rotor `index` exists, else the range error of `call` that says how many do.
    pub fn check_rotor(&self, call: &'static str, index: usize) -> Result<()> {
        let count = self.rotors.len();
        if index < count {
            Ok(())
        } else {
            Err(
                Error::range(format!("rotor {index} does not exist (there are {count})"))
                    .in_call(call),
            )
        }
    }

    /// Sets the function that sums a buffer across the ranks of a parallel host, in place
    /// (`None`: serial). Every global quantity (loads, coefficients, trim, coverage, error
    /// flags) goes through it, in the same order on every rank. Set it before `set_cells`.
    pub fn set_reducer(&mut self, reducer: Option<Reducer>) {
        self.reducer = reducer;
    }

    /// Warnings from the configuration (a root inside the flap hinge), the disks' current
    /// location (partial coverage of a floating disk), the blades' flap stops (the latest
    /// contact) and a moved rotor speed that takes the sections beyond the airfoil tables' range
    /// (while it does), at most one of each per rotor.
    pub fn warnings(&self) -> Vec<&str> {
        let notes = self.notes.iter().flatten();
        let located = self.warnings.iter().flatten();
        let stops = self.stop_warnings.iter().flatten();
        let speeds = self.speed_warnings.iter().flatten();
        notes
            .chain(located)
            .chain(stops)
            .chain(speeds)
            .map(String::as_str)
            .collect()
    }

    /// Number of cells registered (0 before `set_cells`).
    pub fn cell_count(&self) -> usize {
        self.cells.as_ref().map_or(0, |c| c.1.len())
    }

    /// The host cells in any rotor's disk, ascending, each once: the cells of
    /// [`Model::compute_sources_sparse`]. They change with `set_cells`, the cell geometry,
    /// `set_rotor_cells` and a pose change; ask again after those.
    pub fn disk_cells(&self) -> &[usize] {
        &self.disk_cells
    }

    /// The fluid properties.
    pub fn fluid(&self) -> Fluid {
        self.fluid
    }

    /// Number of rotors.
    pub fn rotor_count(&self) -> usize {
        self.rotors.len()
    }

    /// The rotors as configured.
    pub fn rotors(&self) -> &[Rotor] {
        &self.rotors
    }

    /// Rotor `index` as configured, if it exists.
    pub fn rotor(&self, index: usize) -> Option<&Rotor> {
        self.rotors.get(index)
    }

    /// Rotor `index`'s disk at its current pose with the cells located on this rank.
    pub fn disk(&self, index: usize) -> Option<&Disk> {
        self.disks.get(index)
    }

    /// The state of rotor `index` after the last evaluation, if the rotor exists.
    pub fn rotor_state(&self, index: usize) -> Option<RotorState> {
        let rotor = self.rotors.get(index)?;
        let (e, last) = (&self.runtimes[index], &self.last[index]);
        Some(RotorState {
            name: rotor.name.clone(),
            loads: last.loads,
            pitch: e.controls.pitch,
            flapping: e.controls.flapping,
            rates: e.controls.rates,
            speed: e.controls.speed,
            clamp_counts: e.clamp_counts,
            trim_residual: e.trim.latest().0,
            trim_iterations: e.trim.updates as usize,
            trim_status: e.trim.latest().1,
            shaft_torque: rotor.drive().map_or(0.0, |d| e.drive.shaft_torque(d)),
        })
    }

    /// The loads of rotor `index` from the last evaluation (as in `rotor_state`, without
    /// copying the name).
    pub fn rotor_loads(&self, index: usize) -> Option<RotorLoads> {
        self.last.get(index).map(|e| e.loads)
    }

    /// Rotor `index`'s trim controller: settings, history, update counts.
    pub fn trim(&self, index: usize) -> Option<&Trim> {
        self.runtimes.get(index).map(|e| &e.trim)
    }

    /// The trim history of rotor `index`.
    pub fn trim_history(&self, index: usize) -> Option<&[TrimRecord]> {
        self.runtimes.get(index).map(|e| e.trim.history.as_slice())
    }

    /// The per-cell disk-loading records of rotor `index` from the last evaluation, in the
    /// order of its disk's cells (before the first evaluation: each cell's geometry only); an
    /// actuator line's: its elements', blade by blade from root to tip.
    pub fn records(&self, index: usize) -> Option<&[DiskRecord]> {
        if self.rotors.get(index)?.line().is_some() {
            return Some(&self.last[index].elements);
        }
        let owned = self.disks.get(index)?.owned_cells().len();
        self.last.get(index).map(|e| &e.records[..owned])
    }

    /// Rotor `index`'s actuator-line elements in the last evaluation, blade by blade from root
    /// to tip: where their forces act \[m] (at the middle of the time step) and each blade's
    /// root loads; `None` for a disk (or no such rotor).
    pub fn line_elements(&self, index: usize) -> Option<(&[Point3], &[BladeLoads])> {
        self.rotors.get(index)?.line()?;
        let last = &self.last[index];
        Some((&last.positions, &last.blades))
    }

    /// The force on the blades \[N] (global frame) of each of rotor `index`'s disk cells in the
    /// last evaluation, in the order of its disk's cells (an actuator line's: of each element,
    /// in the order of its records); the fluid receives the opposite.
    pub fn cell_forces(&self, index: usize) -> Option<&[Vector3]> {
        if self.rotors.get(index)?.line().is_some() {
            return Some(&self.last[index].element_forces);
        }
        let owned = self.disks.get(index)?.owned_cells().len();
        self.last.get(index).map(|e| &e.forces[..owned])
    }
}
