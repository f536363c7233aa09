//! The model a host works with: the rotors of a configuration, the host's cells, and the
//! per-call evaluation of every rotor's momentum sources.
//!
//! Call order: create (from a file or text) → `set_cells` once → `compute_sources` every
//! iteration → read `rotor_state` / records. Outputs are written only on success.

use std::path::Path;

use rayon::prelude::*;

use crate::airfoil::ClampCounts;
use crate::blade::Pitch;
use crate::config::{Config, Source};
use crate::error::{Error, Result};
use crate::loads::{self, RotorLoads};
use crate::math::{vector_at, Real};
use crate::rotor::{AirfoilCache, Fluid, Rotor};
use crate::sources::{cell_source, DiskRecord};

/// The state of one rotor after the last evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorState {
    /// Rotor name.
    pub name: String,
    /// Loads and coefficients.
    pub loads: RotorLoads,
    /// Current blade pitch.
    pub pitch: Pitch,
    /// Airfoil clamping counted over all evaluations.
    pub clamp_counts: ClampCounts,
}

/// Rotors, cells and the evaluation of their sources.
pub struct Model {
    fluid: Fluid,
    rotors: Vec<Rotor>,
    /// Number of host cells, once registered.
    cells: Option<usize>,
    pool: rayon::ThreadPool,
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
            .map(|(i, r)| Rotor::from_config(r, i, &source.base_dir, &mut cache, &source.origin))
            .collect::<Result<Vec<_>>>()?;
        let threads = threads.or(config.threads).unwrap_or(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Input(format!("cannot start {threads} worker threads: {e}")))?;
        Ok(Model {
            fluid: Fluid {
                density: config.fluid.density,
                viscosity: config.fluid.viscosity,
                speed_of_sound: config.fluid.speed_of_sound,
            },
            rotors,
            cells: None,
            pool,
        })
    }

    /// Registers the host's `n = volumes.len()` cells: `centres` holds 3n interleaved
    /// coordinates [m], `volumes` n volumes [m³] (> 0). Locates every rotor's disk cells.
    pub fn set_cells(&mut self, centres: &[Real], volumes: &[Real]) -> Result<()> {
        let n = volumes.len();
        if centres.len() != 3 * n {
            return Err(Error::Input(format!(
                "set_cells: {} centre values for {n} cells; expected {} (3 × {n})",
                centres.len(),
                3 * n
            )));
        }
        if let Some(i) = volumes.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::Input(format!(
                "set_cells: cell {i} has volume {}; volumes must be finite and > 0",
                volumes[i]
            )));
        }
        if let Some(k) = centres.iter().position(|v| !v.is_finite()) {
            return Err(Error::Input(format!(
                "set_cells: cell {} has a non-finite centre coordinate {} ({})",
                k / 3,
                centres[k],
                ["x", "y", "z"][k % 3]
            )));
        }
        let mut rotors = self.rotors.clone();
        for rotor in &mut rotors {
            rotor.locate_embedded(centres, volumes)?;
        }
        self.rotors = rotors;
        self.cells = Some(n);
        Ok(())
    }

    /// Number of cells registered (0 before `set_cells`).
    pub fn cell_count(&self) -> usize {
        self.cells.unwrap_or(0)
    }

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
        let n = self.check_arrays(
            velocity,
            density,
            source.len(),
            implicit.as_ref().map(|s| s.len()),
        )?;
        self.check_inputs(velocity, density)?;
        let want_implicit = implicit.is_some();
        let fluid = self.fluid;
        let density_at = |c: usize| density.map_or(fluid.density, |d| d[c]);
        let pool = &self.pool;
        for rotor in &mut self.rotors {
            evaluate(
                pool,
                rotor,
                &fluid,
                &rotor.pitch.clone(),
                velocity,
                &density_at,
                want_implicit,
            );
        }
        if let Some((rotor, cell)) = self.rotors.iter().find_map(|r| {
            r.results
                .iter()
                .position(|res| {
                    !(res.force.iter().all(|v| v.is_finite()) && res.implicit.is_finite())
                })
                .map(|k| (r, r.disk[k].cell))
        }) {
            return Err(Error::Input(format!(
                "rotor \"{}\": the source of cell {cell} is not finite (velocity {:?}); nothing was written",
                rotor.name,
                [velocity[3 * cell], velocity[3 * cell + 1], velocity[3 * cell + 2]]
            )));
        }
        for rotor in &mut self.rotors {
            let sums = loads::partial_sums(rotor, density_at);
            let reference = if density.is_none() {
                Some(fluid.density)
            } else {
                None
            };
            rotor.loads = loads::finish(rotor, &sums, reference);
            for result in &rotor.results {
                rotor.clamp_counts.record(result.clamped);
            }
        }
        source[..3 * n].fill(0.0);
        let mut implicit = implicit;
        if let Some(imp) = implicit.as_deref_mut() {
            imp.fill(0.0);
        }
        for rotor in &self.rotors {
            for (cell, result) in rotor.disk.iter().zip(&rotor.results) {
                let c = cell.cell;
                for k in 0..3 {
                    source[3 * c + k] -= result.force[k] / cell.volume;
                }
                if let Some(imp) = implicit.as_deref_mut() {
                    imp[c] += result.implicit;
                }
            }
        }
        Ok(())
    }

    fn check_arrays(
        &self,
        velocity: &[Real],
        density: Option<&[Real]>,
        source: usize,
        implicit: Option<usize>,
    ) -> Result<usize> {
        let Some(n) = self.cells else {
            return Err(Error::Order(
                "compute_sources was called before set_cells: register the cells first".into(),
            ));
        };
        let expect = |what: &str, got: usize, want: usize, per: &str| {
            if got == want {
                Ok(())
            } else {
                Err(Error::Input(format!(
                    "compute_sources: {got} {what} values for {n} cells; expected {want} ({per})"
                )))
            }
        };
        expect("velocity", velocity.len(), 3 * n, &format!("3 × {n}"))?;
        expect("source", source, 3 * n, &format!("3 × {n}"))?;
        if let Some(d) = density {
            expect("density", d.len(), n, "one per cell")?;
        }
        if let Some(len) = implicit {
            expect("implicit-coefficient", len, n, "one per cell")?;
        }
        Ok(n)
    }

    fn check_inputs(&self, velocity: &[Real], density: Option<&[Real]>) -> Result<()> {
        for rotor in &self.rotors {
            for cell in &rotor.disk {
                let c = cell.cell;
                let u = &velocity[3 * c..3 * c + 3];
                if let Some(k) = u.iter().position(|v| !v.is_finite()) {
                    return Err(Error::Input(format!(
                        "velocity of cell {c} (in the disk of rotor \"{}\") has {} component {}; nothing was written",
                        rotor.name,
                        ["x", "y", "z"][k],
                        u[k]
                    )));
                }
                if let Some(rho) = density.map(|d| d[c]) {
                    if !(rho.is_finite() && rho > 0.0) {
                        return Err(Error::Input(format!(
                            "density of cell {c} (in the disk of rotor \"{}\") is {rho}; it must be finite and > 0; nothing was written",
                            rotor.name
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// Number of rotors.
    pub fn rotor_count(&self) -> usize {
        self.rotors.len()
    }

    /// The rotors.
    pub fn rotors(&self) -> &[Rotor] {
        &self.rotors
    }

    /// Mutable access to rotor `index` (pitch, for example), if it exists.
    pub fn rotor_mut(&mut self, index: usize) -> Option<&mut Rotor> {
        self.rotors.get_mut(index)
    }

    /// The state of rotor `index` after the last evaluation, if the rotor exists.
    pub fn rotor_state(&self, index: usize) -> Option<RotorState> {
        self.rotors.get(index).map(|r| RotorState {
            name: r.name.clone(),
            loads: r.loads,
            pitch: r.pitch,
            clamp_counts: r.clamp_counts,
        })
    }

    /// The per-cell disk-loading records of rotor `index` from the last evaluation.
    pub fn records(&self, index: usize) -> Option<impl Iterator<Item = &DiskRecord> + '_> {
        self.rotors
            .get(index)
            .map(|r| r.results.iter().map(|res| &res.record))
    }
}

/// Evaluates every disk cell of `rotor` in parallel into its result buffer (one slot per cell,
/// so the results do not depend on the thread count).
fn evaluate(
    pool: &rayon::ThreadPool,
    rotor: &mut Rotor,
    fluid: &Fluid,
    pitch: &Pitch,
    velocity: &[Real],
    density: &(impl Fn(usize) -> Real + Sync),
    implicit: bool,
) {
    let mut results = std::mem::take(&mut rotor.results);
    let shared: &Rotor = rotor;
    pool.install(|| {
        results
            .par_iter_mut()
            .zip(shared.disk.par_iter())
            .with_min_len(1024)
            .for_each(|(out, cell)| {
                let u = vector_at(velocity, cell.cell);
                *out = cell_source(shared, fluid, pitch, cell, u, density(cell.cell), implicit);
            })
    });
    rotor.results = results;
}
