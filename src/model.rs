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
use crate::loads::{self, PartialSums, RotorLoads, PARTIAL_SUMS};
use crate::locate::CellGeometry;
use crate::math::{vector_at, Point3, Real};
use crate::rotor::{AirfoilCache, Fluid, Rotor};
use crate::sources::{cell_source, DiskRecord};
use crate::trim::{Trim, TrimRecord, TrimStatus};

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
    /// Residual of the latest trim update (L2 norm of target − coefficients).
    pub trim_residual: Real,
    /// Trim updates made.
    pub trim_iterations: usize,
    /// Status of the latest trim update.
    pub trim_status: TrimStatus,
}

/// Sums a buffer of doubles across the ranks of a parallel host, in place.
pub type Reducer = Box<dyn Fn(&mut [Real]) + Send + Sync>;

/// Rotors, cells and the evaluation of their sources.
pub struct Model {
    fluid: Fluid,
    rotors: Vec<Rotor>,
    /// The host's cells, once registered: centres (3n) and volumes (n).
    cells: Option<(Vec<Real>, Vec<Real>)>,
    /// The cells' geometry, for floating disks.
    geometry: Option<CellGeometry>,
    /// Per rotor, the warning from locating its disk (partial coverage), if any.
    warnings: Vec<Option<String>>,
    pool: rayon::ThreadPool,
    /// Reused buffer of per-chunk summaries.
    chunks: Vec<Summary>,
    /// Reused per-call buffers.
    scratch: Scratch,
    /// Sum across the ranks of a parallel host, if any.
    reducer: Option<Reducer>,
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
        let warnings = vec![None; rotors.len()];
        Ok(Model {
            fluid: Fluid {
                density: config.fluid.density,
                viscosity: config.fluid.viscosity,
                speed_of_sound: config.fluid.speed_of_sound,
            },
            rotors,
            cells: None,
            geometry: None,
            warnings,
            pool,
            chunks: Vec::new(),
            scratch: Scratch::default(),
            reducer: None,
        })
    }

    /// Registers the host's `n = volumes.len()` cells: `centres` holds 3n interleaved
    /// coordinates [m], `volumes` n volumes [m³] (> 0). Locates every rotor's disk cells.
    pub fn set_cells(&mut self, centres: &[Real], volumes: &[Real]) -> Result<()> {
        let n = volumes.len();
        if centres.len() != 3 * n {
            return Err(Error::Size(format!(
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
        // A geometry of another cell count no longer describes the cells.
        let geometry = self.geometry.as_ref().filter(|g| g.len() == n);
        let keeps_geometry = geometry.is_some();
        let (rotors, warnings) = self.locate_all(centres, volumes, geometry)?;
        if !keeps_geometry {
            self.geometry = None;
        }
        self.rotors = rotors;
        self.warnings = warnings;
        self.cells = Some((centres.to_vec(), volumes.to_vec()));
        Ok(())
    }

    /// Registers the cells' geometry as axis-aligned boxes (3n interleaved min and max
    /// corners [m]), for floating disks. The cells are the same as those of `set_cells`.
    pub fn set_cell_boxes(&mut self, min: &[Real], max: &[Real]) -> Result<()> {
        self.set_geometry(CellGeometry::boxes(min, max)?)
    }

    /// Registers the cells' geometry as polyhedra in CSR form (see
    /// [`CellGeometry::polyhedra`]), for floating disks.
    pub fn set_cell_polyhedra(
        &mut self,
        cell_faces: &[usize],
        face_nodes: &[usize],
        nodes: &[usize],
        vertices: &[Real],
    ) -> Result<()> {
        self.set_geometry(CellGeometry::polyhedra(
            cell_faces, face_nodes, nodes, vertices,
        )?)
    }

    /// Locates the rotors in the registered cells with `geometry`; on success it becomes the
    /// model's (nothing changes on an error).
    fn set_geometry(&mut self, geometry: CellGeometry) -> Result<()> {
        if let Some((centres, volumes)) = &self.cells {
            let (rotors, warnings) = self.locate_all(centres, volumes, Some(&geometry))?;
            self.rotors = rotors;
            self.warnings = warnings;
        }
        self.geometry = Some(geometry);
        Ok(())
    }

    /// Moves rotor `index` to a new pose (centre [m], pitch and bank [rad]) and locates its
    /// cells again, querying the existing cell index.
    pub fn set_rotor_pose(
        &mut self,
        index: usize,
        centre: [Real; 3],
        pitch: Real,
        bank: Real,
    ) -> Result<()> {
        let count = self.rotors.len();
        let Some(rotor) = self.rotors.get(index) else {
            return Err(Error::Range(format!(
                "set_rotor_pose: rotor {index} does not exist (there are {count})"
            )));
        };
        if !(centre.iter().all(|v| v.is_finite()) && pitch.is_finite() && bank.is_finite()) {
            return Err(Error::Input(format!(
                "set_rotor_pose: centre {centre:?}, pitch {pitch}, bank {bank} must be finite"
            )));
        }
        let mut moved = rotor.clone();
        moved.set_pose(Point3::from(centre), pitch, bank);
        if let Some((centres, volumes)) = &self.cells {
            moved.locate(centres, volumes, self.geometry.as_ref())?;
            let mut single = [moved];
            self.reduce_coverage(&mut single);
            let [located] = single;
            moved = located;
            self.warnings[index] = moved.check_coverage()?;
        }
        self.rotors[index] = moved;
        Ok(())
    }

    /// Every rotor located in the cells (`centres` 3n [m], `volumes` n [m³]) and `geometry`,
    /// with the coverage warnings; the model itself is left as it is. Floating rotors wait
    /// for the geometry.
    fn locate_all(
        &self,
        centres: &[Real],
        volumes: &[Real],
        geometry: Option<&CellGeometry>,
    ) -> Result<(Vec<Rotor>, Vec<Option<String>>)> {
        let mut rotors = self.rotors.clone();
        for rotor in &mut rotors {
            if rotor.is_floating() && geometry.is_none() {
                continue;
            }
            rotor.locate(centres, volumes, geometry)?;
        }
        self.reduce_coverage(&mut rotors);
        let warnings = rotors
            .iter()
            .map(Rotor::check_coverage)
            .collect::<Result<_>>()?;
        Ok((rotors, warnings))
    }

    /// Sums the floating disks' coverage (cells, area) across the ranks of a parallel host.
    fn reduce_coverage(&self, rotors: &mut [Rotor]) {
        let mut buffer: Vec<Real> = rotors
            .iter()
            .flat_map(|r| r.coverage.map_or([0.0, 0.0], |c| [c.cells as Real, c.area]))
            .collect();
        self.reduce(&mut buffer);
        for (rotor, pair) in rotors.iter_mut().zip(buffer.chunks(2)) {
            if let Some(c) = rotor.coverage.as_mut() {
                c.cells = pair[0] as usize;
                c.area = pair[1];
            }
        }
    }

    /// Sets the function that sums a buffer across the ranks of a parallel host, in place
    /// (`None`: serial). Every global quantity (loads, coefficients, trim, coverage, error
    /// flags) goes through it, in the same order on every rank. Set it before `set_cells`.
    pub fn set_reducer(&mut self, reducer: Option<Reducer>) {
        self.reducer = reducer;
    }

    fn reduce(&self, buffer: &mut [Real]) {
        if let Some(reduce) = &self.reducer {
            reduce(buffer);
        }
    }

    /// Warnings from the disks' current location (partial coverage of a floating disk), at
    /// most one per rotor.
    pub fn warnings(&self) -> Vec<&str> {
        self.warnings.iter().flatten().map(String::as_str).collect()
    }

    /// Number of cells registered (0 before `set_cells`).
    pub fn cell_count(&self) -> usize {
        self.cells.as_ref().map_or(0, |c| c.1.len())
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
        let want_implicit = implicit.is_some();
        let fluid = self.fluid;
        let density_at = |c: usize| density.map_or(fluid.density, |d| d[c]);
        let reference = if density.is_none() {
            Some(fluid.density)
        } else {
            None
        };
        // Buffers reused from call to call (an early error return drops them; the next call
        // allocates them again).
        let Scratch {
            mut evaluations,
            mut flags,
            mut totals,
        } = std::mem::take(&mut self.scratch);
        // 1. Every rotor at its current angles; bad input anywhere (on any rank) stops the call.
        evaluations.clear();
        for rotor in &mut self.rotors {
            let pitch = rotor.pitch;
            evaluations.push(evaluate(
                &self.pool,
                rotor,
                &fluid,
                &pitch,
                velocity,
                &density_at,
                want_implicit,
                &mut self.chunks,
            ));
        }
        flags.clear();
        flags.extend(
            evaluations
                .iter()
                .map(|e| (e.bad_input.is_some() || e.non_finite.is_some()) as u8 as Real),
        );
        self.reduce(&mut flags);
        for ((rotor, summary), flag) in self.rotors.iter().zip(&evaluations).zip(&flags) {
            check_summary(rotor, summary, velocity, density)?;
            if *flag > 0.0 {
                return Err(Error::Input(format!(
                    "rotor \"{}\": bad input on another rank of the parallel host; nothing was written",
                    rotor.name
                )));
            }
        }
        // 2. Trim updates on the frozen velocity field, then the rotor at its new angles.
        let reducer = &self.reducer;
        for (rotor, summary) in self.rotors.iter_mut().zip(evaluations.iter_mut()) {
            if !rotor.trim.due() {
                continue;
            }
            let settings = rotor.trim.settings;
            let mut trim = std::mem::replace(&mut rotor.trim, Trim::new(settings));
            // The coefficients at the current angles are those of step 1.
            let current = trim_coefficients(rotor, summary.sums, reducer, reference);
            let new_pitch = trim.update(rotor.pitch, current, |p| {
                let s = evaluate(
                    &self.pool,
                    rotor,
                    &fluid,
                    p,
                    velocity,
                    &density_at,
                    false,
                    &mut self.chunks,
                );
                trim_coefficients(rotor, s.sums, reducer, reference)
            });
            rotor.trim = trim;
            rotor.pitch = new_pitch;
            *summary = evaluate(
                &self.pool,
                rotor,
                &fluid,
                &new_pitch,
                velocity,
                &density_at,
                want_implicit,
                &mut self.chunks,
            );
        }
        // 3. Global loads and clamp counts, in one reduction.
        const PER_ROTOR: usize = PARTIAL_SUMS + 4;
        totals.clear();
        for e in &evaluations {
            totals.extend_from_slice(&e.sums.0);
            let c = &e.clamps;
            totals.extend([
                c.lookups as Real,
                c.alpha as Real,
                c.mach as Real,
                c.reynolds as Real,
            ]);
        }
        self.reduce(&mut totals);
        for (rotor, chunk) in self.rotors.iter_mut().zip(totals.chunks(PER_ROTOR)) {
            let mut sums = PartialSums::default();
            sums.0.copy_from_slice(&chunk[..PARTIAL_SUMS]);
            rotor.loads = loads::finish(rotor, &sums, reference);
            rotor.clamp_counts.merge(&ClampCounts {
                lookups: chunk[PARTIAL_SUMS] as u64,
                alpha: chunk[PARTIAL_SUMS + 1] as u64,
                mach: chunk[PARTIAL_SUMS + 2] as u64,
                reynolds: chunk[PARTIAL_SUMS + 3] as u64,
            });
        }
        self.write_sources(&mut source[..3 * n], implicit);
        self.scratch = Scratch {
            evaluations,
            flags,
            totals,
        };
        Ok(())
    }

    /// Writes every host cell's source (0 outside the disks) and implicit coefficient from the
    /// rotors' latest forces: in parallel blocks of host cells, each block finding its disk
    /// cells by binary search (disks are sorted by cell), rotors added in order — the same sums
    /// in the same order as a serial loop.
    fn write_sources(&self, source: &mut [Real], implicit: Option<&mut [Real]>) {
        let rotors = &self.rotors;
        let block = |first: usize, source: &mut [Real], implicit: Option<&mut [Real]>| {
            let end = first + source.len() / 3;
            source.fill(0.0);
            let mut implicit = implicit;
            if let Some(imp) = implicit.as_deref_mut() {
                imp.fill(0.0);
            }
            for rotor in rotors {
                let lo = rotor.disk.partition_point(|d| d.cell < first);
                let hi = rotor.disk.partition_point(|d| d.cell < end);
                for (cell, force) in rotor.disk[lo..hi].iter().zip(&rotor.forces[lo..hi]) {
                    let c = cell.cell - first;
                    for k in 0..3 {
                        source[3 * c + k] -= force[k] * cell.inv_volume;
                    }
                }
                if let Some(imp) = implicit.as_deref_mut() {
                    for (cell, a) in rotor.disk[lo..hi].iter().zip(&rotor.implicit[lo..hi]) {
                        imp[cell.cell - first] += a;
                    }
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
    }

    fn check_arrays(
        &self,
        velocity: &[Real],
        density: Option<&[Real]>,
        source: usize,
        implicit: Option<usize>,
    ) -> Result<usize> {
        let Some(n) = self.cells.as_ref().map(|c| c.1.len()) else {
            return Err(Error::Order(
                "compute_sources was called before set_cells: register the cells first".into(),
            ));
        };
        if let Some(rotor) = self
            .rotors
            .iter()
            .find(|r| r.is_floating() && self.geometry.is_none())
        {
            return Err(Error::Order(format!(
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
                "one per cell".to_string()
            } else {
                format!("{per} × {n}")
            };
            Err(Error::Size(format!(
                "compute_sources: {got} {what} values for {n} cells; expected {} ({counted})",
                per * n
            )))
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

    /// The fluid properties.
    pub fn fluid(&self) -> Fluid {
        self.fluid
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
            trim_residual: r.trim.latest().0,
            trim_iterations: r.trim.updates as usize,
            trim_status: r.trim.latest().1,
        })
    }

    /// The trim history of rotor `index`.
    pub fn trim_history(&self, index: usize) -> Option<&[TrimRecord]> {
        self.rotors.get(index).map(|r| r.trim.history.as_slice())
    }

    /// The per-cell disk-loading records of rotor `index` from the last evaluation.
    pub fn records(&self, index: usize) -> Option<impl Iterator<Item = &DiskRecord> + '_> {
        self.rotors.get(index).map(|r| r.records.iter())
    }
}

/// Disk cells per parallel work item. Fixed, so that the chunk sums (and the totals) do not
/// depend on the number of threads.
const CHUNK: usize = 2048;

/// [CT, CMx, CMy] of a rotor from this rank's `sums`, summed over the ranks first.
fn trim_coefficients(
    rotor: &Rotor,
    mut sums: PartialSums,
    reducer: &Option<Reducer>,
    reference: Option<Real>,
) -> [Real; 3] {
    if let Some(reduce) = reducer {
        reduce(&mut sums.0);
    }
    let l = loads::finish(rotor, &sums, reference);
    [l.ct, l.cmx, l.cmy]
}

/// The per-call buffers of `compute_sources`: per rotor its evaluation, its bad-input flag,
/// and the sums sent through the reduction.
#[derive(Default)]
struct Scratch {
    evaluations: Vec<Summary>,
    flags: Vec<Real>,
    totals: Vec<Real>,
}

/// Host cells per parallel work item when the sources are written.
const SOURCE_BLOCK: usize = 8192;

/// What one chunk of disk cells (or a whole rotor) adds up to in one evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Summary {
    sums: PartialSums,
    clamps: ClampCounts,
    /// Index (into the rotor's disk) of the first cell with a non-finite velocity or a bad density.
    bad_input: Option<usize>,
    /// Index (into the rotor's disk) of the first cell whose result is not finite.
    non_finite: Option<usize>,
}

/// The error for a bad input or a non-finite result found by an evaluation, if any.
fn check_summary(
    rotor: &Rotor,
    summary: &Summary,
    velocity: &[Real],
    density: Option<&[Real]>,
) -> Result<()> {
    if let Some(k) = summary.bad_input {
        return Err(bad_input(rotor, rotor.disk[k].cell, velocity, density));
    }
    if let Some(k) = summary.non_finite {
        let cell = rotor.disk[k].cell;
        return Err(Error::Input(format!(
            "rotor \"{}\": the source of cell {cell} is not finite (velocity {:?}); nothing was written",
            rotor.name,
            [velocity[3 * cell], velocity[3 * cell + 1], velocity[3 * cell + 2]]
        )));
    }
    Ok(())
}

/// The error for the first bad input value at host cell `c` in the disk of `rotor`.
fn bad_input(rotor: &Rotor, c: usize, velocity: &[Real], density: Option<&[Real]>) -> Error {
    let u = &velocity[3 * c..3 * c + 3];
    if let Some(k) = u.iter().position(|v| !v.is_finite()) {
        return Error::Input(format!(
            "velocity of cell {c} (in the disk of rotor \"{}\") has {} component {}; nothing was written",
            rotor.name,
            ["x", "y", "z"][k],
            u[k]
        ));
    }
    let rho = density.map_or(Real::NAN, |d| d[c]);
    Error::Input(format!(
        "density of cell {c} (in the disk of rotor \"{}\") is {rho}; it must be finite and > 0; nothing was written",
        rotor.name
    ))
}

/// Evaluates every disk cell of `rotor` in parallel chunks into its buffers and returns the
/// chunk summaries combined in chunk order (deterministic for any thread count).
#[allow(clippy::too_many_arguments)]
fn evaluate(
    pool: &rayon::ThreadPool,
    rotor: &mut Rotor,
    fluid: &Fluid,
    pitch: &Pitch,
    velocity: &[Real],
    density: &(impl Fn(usize) -> Real + Sync),
    implicit: bool,
    chunks: &mut Vec<Summary>,
) -> Summary {
    let mut forces = std::mem::take(&mut rotor.forces);
    let mut coefficients = std::mem::take(&mut rotor.implicit);
    let mut records = std::mem::take(&mut rotor.records);
    let shared: &Rotor = rotor;
    let blades = shared.blades as Real;
    pool.install(|| {
        forces
            .par_chunks_mut(CHUNK)
            .zip(coefficients.par_chunks_mut(CHUNK))
            .zip(records.par_chunks_mut(CHUNK))
            .zip(shared.disk.par_chunks(CHUNK))
            .enumerate()
            .map(|(k, (((forces, coefficients), records), cells))| {
                let mut summary = Summary::default();
                for (i, cell) in cells.iter().enumerate() {
                    let rho = density(cell.cell);
                    let u = vector_at(velocity, cell.cell);
                    let valid = u.iter().all(|v| v.is_finite()) && rho.is_finite() && rho > 0.0;
                    if !valid {
                        summary.bad_input = summary.bad_input.or(Some(k * CHUNK + i));
                        continue;
                    }
                    let result = cell_source(shared, fluid, pitch, cell, u, rho, implicit);
                    let finite =
                        result.force.iter().all(|v| v.is_finite()) && result.implicit.is_finite();
                    if !finite && summary.non_finite.is_none() {
                        summary.non_finite = Some(k * CHUNK + i);
                    }
                    summary
                        .sums
                        .add_cell(cell, &result.force, result.record.dq, blades, rho);
                    summary.clamps.record(result.clamped);
                    forces[i] = result.force;
                    coefficients[i] = result.implicit;
                    records[i] = result.record;
                }
                summary
            })
            .collect_into_vec(chunks)
    });
    rotor.forces = forces;
    rotor.implicit = coefficients;
    rotor.records = records;
    let mut total = Summary::default();
    for chunk in chunks.iter() {
        total.sums.merge(&chunk.sums);
        total.clamps.merge(&chunk.clamps);
        total.bad_input = total.bad_input.or(chunk.bad_input);
        total.non_finite = total.non_finite.or(chunk.non_finite);
    }
    total
}
