//! The model a host works with: the rotors of a configuration, the host's cells, and the
//! per-call evaluation of every rotor's momentum sources.
//!
//! Call order: create (from a file or text) → `set_cells` once → `compute_sources` every
//! iteration → read `rotor_state` / records. Outputs are written only on success.

mod evaluation;
pub mod output;

use std::path::Path;

use rayon::prelude::*;

use crate::airfoil::ClampCounts;
use crate::config::{Config, Source};
use crate::disk::Disk;
use crate::geometry::cells::CellGeometry;
use crate::geometry::frames::DiskFrame;
use crate::physics::flap::{FlapMoments, FLAP_LIMIT};
use crate::physics::flap_dynamics::{self, FlapState, StepFailure};
use crate::physics::loads::{self, PartialSums, RotorLoads, PARTIAL_SUMS};
use crate::physics::motion::{Controls, HubRates, Rates};
use crate::physics::record::DiskRecord;
use crate::physics::trim::{self, Trim, TrimRecord, TrimStatus};
use crate::rotor::blade::{Flapping, Pitch};
use crate::rotor::{AirfoilCache, Fluid, Rotor};
use crate::rotor::{FlapModel, Selection};
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};
use evaluation::{evaluate, Evaluation, Flow, Layout, Summary};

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
    /// The rotors as configured (never changed after creation).
    rotors: Vec<Rotor>,
    /// Per rotor, how its cells are selected (the configuration's rule, or the host's cells).
    selections: Vec<Selection>,
    /// Per rotor, its disk at the current pose with the located cells.
    disks: Vec<Disk>,
    /// The host cells in any disk, ascending, each once: the entries of the sparse arrays.
    disk_cells: Vec<usize>,
    /// Per rotor, the state its evaluations leave (pitch, per-cell results, loads, trim).
    evaluations: Vec<Evaluation>,
    /// The host's cells, once registered: centres (3n) and volumes (n).
    cells: Option<(Vec<Real>, Vec<Real>)>,
    /// The cells' geometry, for floating disks.
    geometry: Option<CellGeometry>,
    /// How many of the registered cells, at the end, are a parallel host's halo.
    halo: usize,
    /// Per rotor, the warning from locating its disk (partial coverage), if any.
    warnings: Vec<Option<String>>,
    pool: rayon::ThreadPool,
    /// Reused buffer of per-chunk summaries.
    chunks: Vec<Summary>,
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
        Ok(Model {
            selections: rotors.iter().map(|r| r.selection.clone()).collect(),
            disks: rotors.iter().map(|r| Disk::unlocated(r.frame)).collect(),
            disk_cells: Vec::new(),
            evaluations: rotors.iter().map(Evaluation::new).collect(),
            fluid: Fluid {
                density: config.fluid.density,
                viscosity: config.fluid.viscosity,
                speed_of_sound: config.fluid.speed_of_sound,
            },
            rotors,
            cells: None,
            geometry: None,
            halo: 0,
            warnings,
            pool,
            chunks: Vec::new(),
            scratch: Scratch::default(),
            reducer: None,
            clock: None,
        })
    }

    /// Registers the host's `n = volumes.len()` cells: `centres` holds 3n interleaved
    /// coordinates \[m], `volumes` n volumes \[m³] (> 0). Locates every rotor's disk cells.
    pub fn set_cells(&mut self, centres: &[Real], volumes: &[Real]) -> Result<()> {
        let n = volumes.len();
        if centres.len() != 3 * n {
            return Err(Error::size(format!(
                "{} centre values for {n} cells; expected {} (3 × {n})",
                centres.len(),
                3 * n
            ))
            .in_call("set_cells"));
        }
        if let Some(i) = volumes.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::input(format!(
                "cell {i} has volume {}; volumes must be finite and > 0",
                volumes[i]
            ))
            .in_call("set_cells"));
        }
        if let Some(k) = centres.iter().position(|v| !v.is_finite()) {
            return Err(Error::input(format!(
                "cell {} has a non-finite centre coordinate {} ({})",
                k / 3,
                centres[k],
                ["x", "y", "z"][k % 3]
            ))
            .in_call("set_cells"));
        }
        crate::util::memory::check_fits(
            &format!("keeping the {n} cells' centres and volumes"),
            (n * CELL_BYTES) as f64,
            crate::util::memory::available_bytes(),
            "register the cells of this rank only (a parallel host), or fewer cells",
        )
        .map_err(|e| e.in_call("set_cells"))?;
        // A geometry of another cell count no longer describes the cells; new cells have no halo.
        let geometry = self.geometry.as_ref().filter(|g| g.len() == n);
        let keeps_geometry = geometry.is_some();
        let (disks, warnings) = self.locate_all(centres, volumes, geometry, 0)?;
        if !keeps_geometry {
            self.geometry = None;
        }
        self.halo = 0;
        self.set_disks(disks, warnings);
        self.cells = Some((centres.to_vec(), volumes.to_vec()));
        Ok(())
    }

    /// Registers the cells' geometry as axis-aligned boxes (3n interleaved min and max
    /// corners \[m]), for floating disks. The cells are the same as those of `set_cells`.
    pub fn set_cell_boxes(&mut self, min: &[Real], max: &[Real]) -> Result<()> {
        check_geometry_fits("set_cell_boxes", min.len() / 3)?;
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
        check_geometry_fits("set_cell_polyhedra", cell_faces.len().saturating_sub(1))?;
        self.set_geometry(CellGeometry::polyhedra(
            cell_faces, face_nodes, nodes, vertices,
        )?)
    }

    /// Locates the rotors in the registered cells with `geometry`; on success it becomes the
    /// model's (nothing changes on an error).
    fn set_geometry(&mut self, geometry: CellGeometry) -> Result<()> {
        if let Some((centres, volumes)) = &self.cells {
            let (disks, warnings) =
                self.locate_all(centres, volumes, Some(&geometry), self.halo)?;
            self.set_disks(disks, warnings);
        }
        self.geometry = Some(geometry);
        Ok(())
    }

    /// Marks the last `count` registered cells as a parallel host's halo: copies of cells other
    /// ranks own, which a rotor's coupling may read (the cells next to a disk cell along the
    /// normal, of `"velocity": "around"` and `"plane"`) but which are never disk cells, never
    /// loaded and never counted. With a one-layer halo that read is partition-invariant. The arrays of every call
    /// keep all registered cells (halo included, the host fills their velocity; their source
    /// is 0). `set_cells` clears it; locates every rotor again.
    pub fn set_halo_cells(&mut self, count: usize) -> Result<()> {
        let Some((centres, volumes)) = &self.cells else {
            return Err(Error::order(
                "set_halo_cells was called before set_cells: register the cells (halo last) first",
            ));
        };
        if count > volumes.len() {
            return Err(Error::size(format!(
                "{count} halo cells, but only {} cells are registered",
                volumes.len()
            ))
            .in_call("set_halo_cells"));
        }
        let (disks, warnings) = self.locate_all(centres, volumes, self.geometry.as_ref(), count)?;
        self.set_disks(disks, warnings);
        self.halo = count;
        Ok(())
    }

    /// Makes `disks` the rotors' located disks (per-cell buffers sized to them).
    fn set_disks(&mut self, disks: Vec<Disk>, warnings: Vec<Option<String>>) {
        for (evaluation, disk) in self.evaluations.iter_mut().zip(&disks) {
            evaluation.resize(disk);
        }
        self.disks = disks;
        self.warnings = warnings;
        self.index_disk_cells();
    }

    /// Merges the disks' cells into `disk_cells` and gives each disk cell its slot there.
    fn index_disk_cells(&mut self) {
        let mut merged: Vec<usize> = self.disks.iter().flat_map(Disk::host_cells).collect();
        merged.sort_unstable();
        merged.dedup();
        for disk in &mut self.disks {
            disk.set_slots(&merged);
        }
        self.disk_cells = merged;
    }

    /// Moves rotor `index` to a new pose (centre \[m], pitch and bank \[rad]) and locates its
    /// cells again, querying the existing cell index.
    pub fn set_rotor_pose(
        &mut self,
        index: usize,
        centre: [Real; 3],
        pitch: Real,
        bank: Real,
    ) -> Result<()> {
        self.check_rotor("set_rotor_pose", index)?;
        if !(centre.iter().all(|v| v.is_finite()) && pitch.is_finite() && bank.is_finite()) {
            return Err(Error::input(format!(
                "centre {centre:?}, pitch {pitch}, bank {bank} must be finite"
            ))
            .in_call("set_rotor_pose"));
        }
        let sense = self.disks[index].frame().sense;
        let frame = DiskFrame::from_angles(Point3::from(centre), pitch, bank, sense);
        self.relocate(index, frame)
    }

    /// Locates rotor `index` again with its disk at `frame` (or only moves the disk before
    /// `set_cells`); nothing changes on an error.
    fn relocate(&mut self, index: usize, frame: DiskFrame) -> Result<()> {
        let Some((centres, volumes)) = &self.cells else {
            self.disks[index] = Disk::unlocated(frame);
            return Ok(());
        };
        let (rotor, selection) = (&self.rotors[index], &self.selections[index]);
        let mut disk = Disk::locate(
            rotor,
            selection,
            frame,
            (centres, volumes, volumes.len() - self.halo),
            self.geometry.as_ref(),
        )?;
        self.reduce_coverage(std::slice::from_mut(&mut disk));
        let warning = disk.check_coverage(rotor, selection)?;
        self.evaluations[index].resize(&disk);
        self.disks[index] = disk;
        self.warnings[index] = warning;
        self.index_disk_cells();
        Ok(())
    }

    /// Names rotor `index`'s disk cells instead of its configured selection: `cells` are host
    /// cell indices (ascending, each once) and `areas` the disk area ΔS \[m²] each stands for
    /// (finite, > 0); the blade element of each sits at the cell's centre. For hosts that find
    /// their disk cells themselves (a marked zone, a disk-point grid). The cells are located
    /// at once if `set_cells` was called, and again after every `set_cells` and pose change.
    pub fn set_rotor_cells(&mut self, index: usize, cells: &[usize], areas: &[Real]) -> Result<()> {
        self.check_rotor("set_rotor_cells", index)?;
        if cells.len() != areas.len() {
            return Err(Error::size(format!(
                "{} cells but {} areas; give one area per cell",
                cells.len(),
                areas.len()
            ))
            .in_call("set_rotor_cells"));
        }
        if let Some(k) = areas.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(Error::input(format!(
                "the area of cell {} is {}; areas must be finite and > 0",
                cells[k], areas[k]
            ))
            .in_call("set_rotor_cells"));
        }
        if let Some(k) = cells.windows(2).position(|w| w[0] >= w[1]) {
            return Err(Error::input(format!(
                "cells must be ascending without repeats; {} is followed by {}",
                cells[k],
                cells[k + 1]
            ))
            .in_call("set_rotor_cells"));
        }
        let named = Selection::Named {
            cells: cells.to_vec(),
            areas: areas.to_vec(),
        };
        let previous = std::mem::replace(&mut self.selections[index], named);
        let frame = *self.disks[index].frame();
        self.relocate(index, frame).inspect_err(|_| {
            self.selections[index] = previous;
        })
    }

    /// Sets rotor `index`'s blade pitch (collective, cyclic \[rad], finite); the next
    /// `compute_sources` evaluates it there (a trimming rotor's controller goes on from it).
    pub fn set_rotor_pitch(&mut self, index: usize, pitch: Pitch) -> Result<()> {
        self.check_rotor("set_rotor_pitch", index)?;
        let angles = [pitch.collective, pitch.cyclic_cos, pitch.cyclic_sin];
        if !angles.iter().all(|a| a.is_finite()) {
            return Err(Error::input(format!(
                "collective, cosine and sine cyclic {angles:?} rad must be finite"
            ))
            .in_call("set_rotor_pitch"));
        }
        self.evaluations[index].controls.pitch = pitch;
        Ok(())
    }

    /// Sets rotor `index`'s flapping (β0, β1c, β1s \[rad], finite, |β| ≤ 30°); the next
    /// `compute_sources` evaluates it there (a computed model's controller goes on from it).
    pub fn set_rotor_flapping(&mut self, index: usize, flapping: Flapping) -> Result<()> {
        self.check_rotor("set_rotor_flapping", index)?;
        let angles = flapping.to_array();
        if !angles
            .iter()
            .all(|a| a.is_finite() && a.abs() <= FLAP_LIMIT)
        {
            return Err(Error::input(format!(
                "coning, cosine and sine flapping {angles:?} rad must be finite and at most {FLAP_LIMIT} (30°) in size"
            )).in_call("set_rotor_flapping"));
        }
        self.evaluations[index].controls.flapping = flapping;
        Ok(())
    }

    /// Sets rotor `index`'s flight speed along its axis V [m/s] (air arriving against n; finite),
    /// from which the next evaluations report the propeller advance ratio J = V/(nD) and
    /// efficiency η = TV/P; `None` falls back to the configuration's `advance_speed`. Hosts
    /// that know the free stream V∞ set V = −V∞·n.
    pub fn set_rotor_advance_speed(&mut self, index: usize, speed: Option<Real>) -> Result<()> {
        self.check_rotor("set_rotor_advance_speed", index)?;
        if let Some(v) = speed.filter(|v| !v.is_finite()) {
            return Err(Error::input(format!("the speed {v} m/s must be finite"))
                .in_call("set_rotor_advance_speed"));
        }
        self.evaluations[index].advance_speed = speed.or(self.rotors[index].advance_speed);
        Ok(())
    }

    /// Rotor `index`'s trim controller: settings, history, update counts.
    pub fn trim(&self, index: usize) -> Option<&Trim> {
        self.evaluations.get(index).map(|e| &e.trim)
    }

    /// Replaces rotor `index`'s trim controller: new settings (e.g. a new target, or switched
    /// off for a host that trims on its own), or a host's controller whose history
    /// `rotor_state` and `trim_history` then report.
    ///
    /// In time (after [`Model::advance`]) the flapping follows its equations: the controller
    /// moves the pitch only.
    pub fn set_trim(&mut self, index: usize, mut trim: Trim) -> Result<()> {
        self.check_rotor("set_trim", index)?;
        if self.clock.is_some() {
            trim.settings.flap = FlapModel::Prescribed;
        }
        self.evaluations[index].trim = trim;
        Ok(())
    }

    /// Sets rotor `index`'s hub angular velocity (body rates) `omega` [rad/s], global frame,
    /// finite. It enters the velocity triangle (an element at r r̂ moves at ω × r r̂) and the
    /// flap equations (the blades' spin Ω + s ω·n and the gyroscopic moments). In time (after
    /// [`Model::advance`]) the blades keep their angular momentum across a jump of ω: the
    /// flapping rates jump ([`crate::physics::flap::FlapSettings::rate_jump`]).
    pub fn set_rotor_rates(&mut self, index: usize, omega: [Real; 3]) -> Result<()> {
        self.check_rotor("set_rotor_rates", index)?;
        if !omega.iter().all(|w| w.is_finite()) {
            return Err(
                Error::input(format!("the hub rates {omega:?} rad/s must be finite"))
                    .in_call("set_rotor_rates"),
            );
        }
        let omega = Vector3::from(omega);
        let (rotor, frame) = (&self.rotors[index], self.disks[index].frame());
        let flap = rotor.flap_settings();
        if flap.is_computed() && flap.inertia <= 0.0 && omega != Vector3::zeros() {
            return Err(needs_inertia(rotor, "body rates"));
        }
        let controls = &mut self.evaluations[index].controls;
        if self.clock.is_some() && flap.is_computed() {
            let change = HubRates::new(omega - controls.rates.hub, frame);
            let jump = flap.rate_jump(&change);
            for (rate, jump) in controls.rates.flap.iter_mut().zip(jump) {
                *rate += jump;
            }
        }
        controls.rates.hub = omega;
        Ok(())
    }

    /// Tells the model that time moves on by `dt` \[s] (finite, > 0) before the next
    /// `compute_sources`, which integrates the flap equations of every hinged or gimballed
    /// rotor over it on the flow it is given ([`crate::physics::flap_dynamics`]; SPEC §15) and returns
    /// the sources at the new state. From the first call on, the flapping follows its
    /// equations in time and the trim controllers move the pitch only; a model never advanced
    /// stays steady. A bad `dt`, or a gimbal without its inertia, is an error that changes
    /// nothing.
    pub fn advance(&mut self, dt: Real) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::input(format!(
                "the time step must be a positive number of seconds, got {dt}"
            ))
            .in_call("advance"));
        }
        if let Some(rotor) = self
            .rotors
            .iter()
            .find(|r| r.flap_settings().is_computed() && r.flap_settings().inertia <= 0.0)
        {
            return Err(needs_inertia(rotor, "time"));
        }
        let clock = self.clock.get_or_insert_with(|| {
            for e in &mut self.evaluations {
                e.trim.settings.flap = FlapModel::Prescribed;
            }
            Clock::default()
        });
        clock.time += dt;
        clock.pending += dt;
        Ok(())
    }

    /// Time advanced so far by [`Model::advance`] \[s] (0 for a steady model).
    pub fn time(&self) -> Real {
        self.clock.map_or(0.0, |c| c.time)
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

    /// Every rotor located in the cells (`centres` 3n [m], `volumes` n [m³], the last `halo`
    /// of them a parallel host's halo) and `geometry`, with the coverage warnings; the model
    /// itself is left as it is. Floating rotors wait for the geometry.
    fn locate_all(
        &self,
        centres: &[Real],
        volumes: &[Real],
        geometry: Option<&CellGeometry>,
        halo: usize,
    ) -> Result<(Vec<Disk>, Vec<Option<String>>)> {
        let mut disks = Vec::with_capacity(self.rotors.len());
        for ((rotor, selection), disk) in self.rotors.iter().zip(&self.selections).zip(&self.disks)
        {
            let frame = *disk.frame();
            disks.push(if selection.is_floating() && geometry.is_none() {
                Disk::unlocated(frame)
            } else {
                let owned = volumes.len() - halo;
                Disk::locate(rotor, selection, frame, (centres, volumes, owned), geometry)?
            });
        }
        self.reduce_coverage(&mut disks);
        let warnings = self
            .rotors
            .iter()
            .zip(&self.selections)
            .zip(&disks)
            .map(|((rotor, selection), disk)| disk.check_coverage(rotor, selection))
            .collect::<Result<_>>()?;
        Ok((disks, warnings))
    }

    /// Sums the disks' coverage (cells, area, centre reads) across the ranks of a parallel host.
    fn reduce_coverage(&self, disks: &mut [Disk]) {
        let mut buffer: Vec<Real> = disks
            .iter()
            .flat_map(|d| {
                d.coverage().map_or([0.0; 4], |c| {
                    [
                        c.host_cells as Real,
                        c.cells as Real,
                        c.area,
                        c.centre_reads as Real,
                    ]
                })
            })
            .collect();
        self.reduce(&mut buffer);
        for (disk, sums) in disks.iter_mut().zip(buffer.chunks(4)) {
            if let Some(mut c) = disk.coverage() {
                c.host_cells = sums[0] as usize;
                c.cells = sums[1] as usize;
                c.area = sums[2];
                c.centre_reads = sums[3] as usize;
                disk.set_coverage(c);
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

    /// The host cells in any rotor's disk, ascending, each once: the cells of
    /// [`Model::compute_sources_sparse`]. They change with `set_cells`, the cell geometry,
    /// `set_rotor_cells` and a pose change; ask again after those.
    pub fn disk_cells(&self) -> &[usize] {
        &self.disk_cells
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
        let count = self.disk_cells.len();
        if cells.len() != count {
            return Err(Error::size(format!(
                "{} cells given, but the disks hold {count}; ask for them again (disk_cells) after set_cells, the cell geometry or a pose change",
                cells.len()
            )).in_call("compute_sources_sparse"));
        }
        if let Some(i) = (0..count).find(|&i| cells[i] != self.disk_cells[i]) {
            return Err(Error::order(format!(
                "entry {i} is cell {}, but the disks' cell {i} is {}; ask for the cells again (disk_cells) after set_cells, the cell geometry or a pose change",
                cells[i], self.disk_cells[i]
            )).in_call("compute_sources_sparse"));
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
        let flow = Flow {
            fluid: &fluid,
            velocity,
            density: &density_at,
            layout,
        };
        // 1. Every rotor at its current angles; bad input anywhere (on any rank) stops the call.
        evaluations.clear();
        for ((rotor, disk), evaluation) in self
            .rotors
            .iter()
            .zip(&self.disks)
            .zip(&mut self.evaluations)
        {
            let controls = evaluation.controls;
            evaluations.push(evaluate(
                &self.pool,
                rotor,
                disk,
                evaluation,
                &controls,
                &flow,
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
        for (((rotor, disk), summary), flag) in self
            .rotors
            .iter()
            .zip(&self.disks)
            .zip(&evaluations)
            .zip(&flags)
        {
            check_summary(rotor, disk, summary, layout, velocity, density)?;
            if *flag > 0.0 {
                return Err(Error::input(format!(
                    "rotor \"{}\": bad input on another rank of the parallel host; nothing was written",
                    rotor.name
                )));
            }
        }
        // 2. A time step: the flap equations over the pending dt on the frozen velocity field,
        //    every rotor's new state found before any is kept; then each rotor at its new state.
        let reducer = &self.reducer;
        let pending = self.clock.map_or(0.0, |c| c.pending);
        if pending > 0.0 {
            let mut stepped = Vec::with_capacity(self.rotors.len());
            for ((rotor, disk), evaluation) in self
                .rotors
                .iter()
                .zip(&self.disks)
                .zip(&mut self.evaluations)
            {
                let flap = rotor.flap_settings();
                if !flap.is_computed() {
                    stepped.push(None);
                    continue;
                }
                let (controls, frame) = (evaluation.controls, disk.frame());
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
                let hub = HubRates::new(controls.rates.hub, frame);
                let mut kept = evaluation.flap_jacobian.take();
                let (spin, kept_jacobian) = ((rotor.omega(), &hub), &mut kept);
                let end = flap_dynamics::step(flap, spin, pending, start, kept_jacobian, |s| {
                    let c = at(s);
                    let sums = evaluate(
                        &self.pool,
                        rotor,
                        disk,
                        evaluation,
                        &c,
                        &flow,
                        false,
                        &mut self.chunks,
                    )
                    .sums;
                    flap_moments(global_loads(rotor, frame, &c, sums, reducer, reference))
                });
                evaluation.flap_jacobian = kept;
                match end {
                    Ok(end) => stepped.push(Some(at(&end))),
                    Err(failure) => {
                        let clock = self.clock.as_mut().expect("a pending step has a clock");
                        clock.time -= pending;
                        clock.pending = 0.0;
                        return Err(step_failed(rotor, pending, failure));
                    }
                }
            }
            if let Some(clock) = self.clock.as_mut() {
                clock.pending = 0.0;
            }
            for ((((rotor, disk), evaluation), summary), next) in self
                .rotors
                .iter()
                .zip(&self.disks)
                .zip(&mut self.evaluations)
                .zip(evaluations.iter_mut())
                .zip(stepped)
            {
                if let Some(next) = next {
                    evaluation.controls = next;
                    *summary = evaluate(
                        &self.pool,
                        rotor,
                        disk,
                        evaluation,
                        &next,
                        &flow,
                        want_implicit,
                        &mut self.chunks,
                    );
                }
            }
        }
        // 3. Trim updates on the frozen velocity field, then the rotor at its new angles.
        for (((rotor, disk), evaluation), summary) in self
            .rotors
            .iter()
            .zip(&self.disks)
            .zip(&mut self.evaluations)
            .zip(evaluations.iter_mut())
        {
            if !evaluation.trim.due() {
                continue;
            }
            let settings = evaluation.trim.settings;
            let mut trim = std::mem::replace(&mut evaluation.trim, Trim::new(settings));
            // The coefficients at the current angles are those of step 1.
            let frame = disk.frame();
            let outputs = |controls: &Controls, sums| {
                let loads = global_loads(rotor, frame, controls, sums, reducer, reference);
                trim::outputs(&rotor.trim, &loads)
            };
            let current = outputs(&evaluation.controls, summary.sums);
            let new_controls = trim.update(evaluation.controls, current, |c| {
                let s = evaluate(
                    &self.pool,
                    rotor,
                    disk,
                    evaluation,
                    c,
                    &flow,
                    false,
                    &mut self.chunks,
                );
                outputs(c, s.sums)
            });
            evaluation.trim = trim;
            evaluation.controls = new_controls;
            *summary = evaluate(
                &self.pool,
                rotor,
                disk,
                evaluation,
                &new_controls,
                &flow,
                want_implicit,
                &mut self.chunks,
            );
        }
        // 4. Global loads and clamp counts, in one reduction.
        const PER_ROTOR: usize = PARTIAL_SUMS + 4;
        totals.clear();
        for e in &evaluations {
            totals.extend_from_slice(&e.sums.to_array());
            let c = &e.clamps;
            totals.extend([
                c.lookups as Real,
                c.alpha as Real,
                c.mach as Real,
                c.reynolds as Real,
            ]);
        }
        self.reduce(&mut totals);
        for (((rotor, disk), evaluation), chunk) in self
            .rotors
            .iter()
            .zip(&self.disks)
            .zip(&mut self.evaluations)
            .zip(totals.chunks(PER_ROTOR))
        {
            let sums = PartialSums::from_array(
                chunk[..PARTIAL_SUMS]
                    .try_into()
                    .expect("PARTIAL_SUMS values"),
            );
            let c = &evaluation.controls;
            let state = (&c.flapping, &c.rates.hub, evaluation.advance_speed);
            evaluation.loads = loads::finish(rotor, disk.frame(), state, &sums, reference);
            evaluation.clamp_counts.merge(&ClampCounts {
                lookups: chunk[PARTIAL_SUMS] as u64,
                alpha: chunk[PARTIAL_SUMS + 1] as u64,
                mach: chunk[PARTIAL_SUMS + 2] as u64,
                reynolds: chunk[PARTIAL_SUMS + 3] as u64,
            });
        }
        self.write_sources(layout, &mut source[..3 * n], implicit);
        self.scratch = Scratch {
            evaluations,
            flags,
            totals,
        };
        Ok(())
    }

    /// Writes every entry's source (0 outside the disks) and implicit coefficient from the
    /// rotors' latest forces, entries laid out by `layout`: in parallel blocks of entries,
    /// each block finding its disk cells by binary search (disks are sorted by cell, and so
    /// by slot), rotors added in order — the same sums in the same order as a serial loop, in
    /// either layout.
    fn write_sources(&self, layout: Layout, source: &mut [Real], implicit: Option<&mut [Real]>) {
        let rotors = || self.disks.iter().zip(&self.evaluations);
        let block = |first: usize, source: &mut [Real], implicit: Option<&mut [Real]>| {
            let end = first + source.len() / 3;
            source.fill(0.0);
            let mut implicit = implicit;
            if let Some(imp) = implicit.as_deref_mut() {
                imp.fill(0.0);
            }
            for (disk, evaluation) in rotors() {
                // Entry `at` gets the force (and implicit coefficient) of disk cell `from`,
                // times the weights.
                let mut load = |at: usize, from: usize, weight: Real, implicit_weight: Real| {
                    let (c, force) = (at - first, &evaluation.forces[from]);
                    for k in 0..3 {
                        source[3 * c + k] -= force[k] * weight;
                    }
                    if let Some(imp) = implicit.as_deref_mut() {
                        imp[c] += evaluation.implicit[from] * implicit_weight;
                    }
                };
                match disk.columns() {
                    Some(columns) => {
                        let targets = columns.targets();
                        let at = |t: &crate::disk::stencil::Entry| layout.pick(t.cell, t.slot);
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
        let (rotor, e) = (self.rotors.get(index)?, &self.evaluations[index]);
        Some(RotorState {
            name: rotor.name.clone(),
            loads: e.loads,
            pitch: e.controls.pitch,
            flapping: e.controls.flapping,
            rates: e.controls.rates,
            clamp_counts: e.clamp_counts,
            trim_residual: e.trim.latest().0,
            trim_iterations: e.trim.updates as usize,
            trim_status: e.trim.latest().1,
        })
    }

    /// The loads of rotor `index` from the last evaluation (as in `rotor_state`, without
    /// copying the name).
    pub fn rotor_loads(&self, index: usize) -> Option<RotorLoads> {
        self.evaluations.get(index).map(|e| e.loads)
    }

    /// The trim history of rotor `index`.
    pub fn trim_history(&self, index: usize) -> Option<&[TrimRecord]> {
        self.evaluations
            .get(index)
            .map(|e| e.trim.history.as_slice())
    }

    /// The per-cell disk-loading records of rotor `index` from the last evaluation, in the
    /// order of its disk's cells (before the first evaluation: each cell's geometry only).
    pub fn records(&self, index: usize) -> Option<&[DiskRecord]> {
        let owned = self.disks.get(index)?.owned_cells().len();
        self.evaluations.get(index).map(|e| &e.records[..owned])
    }

    /// The force on the blades \[N] (global frame) of each of rotor `index`'s disk cells in the
    /// last evaluation, in the order of its disk's cells; the fluid receives the opposite.
    pub fn cell_forces(&self, index: usize) -> Option<&[Vector3]> {
        let owned = self.disks.get(index)?.owned_cells().len();
        self.evaluations.get(index).map(|e| &e.forces[..owned])
    }
}

/// The loads of a rotor at `controls` (without the advance speed, which the controller and
/// the flap equations do not use) from this rank's `sums`, summed over the ranks first.
fn global_loads(
    rotor: &Rotor,
    frame: &DiskFrame,
    controls: &Controls,
    sums: PartialSums,
    reducer: &Option<Reducer>,
    reference: Option<Real>,
) -> RotorLoads {
    let mut sums = sums.to_array();
    if let Some(reduce) = reducer {
        reduce(&mut sums);
    }
    let sums = PartialSums::from_array(&sums);
    let state = (&controls.flapping, &controls.rates.hub, None);
    loads::finish(rotor, frame, state, &sums, reference)
}

/// One blade's aerodynamic flap moments from [`global_loads`]; `None` if they are not finite.
fn flap_moments(loads: RotorLoads) -> Option<FlapMoments> {
    let m = loads.flap_moments;
    m.moment.iter().all(|v| v.is_finite()).then_some(m)
}

/// The error for a rotor whose flap equations need the inertia it was not given (for `what`:
/// time or body rates).
fn needs_inertia(rotor: &Rotor, what: &str) -> Error {
    Error::input(format!(
        "rotor \"{}\": its flap equations with {what} need the blades' inertia; a gimbal takes it from \"flapping\": {{\"flap_inertia\": Iβ [kg·m²]}} or {{\"lock_number\": γ}}",
        rotor.name
    ))
}

/// The error for a failed time step of `dt` \[s] of rotor `rotor`'s flap equations.
fn step_failed(rotor: &Rotor, dt: Real, failure: StepFailure) -> Error {
    let why = match failure {
        StepFailure::NotFinite => "the aerodynamic moments were not finite at a trial state",
        StepFailure::NotConverged => "Newton's iterations did not converge",
        StepFailure::TooLarge => "a flap angle passed 30°",
    };
    Error::diverged(format!(
        "rotor \"{}\": the flap equations failed over a time step of {dt} s ({why}); nothing changed: take a smaller time step",
        rotor.name
    ))
}

/// Bytes the model keeps per registered cell: its centre and volume.
const CELL_BYTES: usize = 4 * std::mem::size_of::<Real>();

/// Bytes per cell of a floating disk's cell geometry: the bounds (6 values) and the BVH over
/// them, with its build's scratch.
const GEOMETRY_BYTES: usize = 160;

/// The cell geometry of `n` cells fits in the machine's memory (else a size error, before
/// anything is allocated).
fn check_geometry_fits(function: &'static str, n: usize) -> Result<()> {
    crate::util::memory::check_fits(
        &format!("the geometry and bounding-volume hierarchy of {n} cells"),
        (n as f64) * GEOMETRY_BYTES as f64,
        crate::util::memory::available_bytes(),
        "register the cells of this rank only (a parallel host), or fewer cells",
    )
    .map_err(|e| e.in_call(function))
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

/// The error for a bad input or a non-finite result found by an evaluation, if any.
fn check_summary(
    rotor: &Rotor,
    disk: &Disk,
    summary: &Summary,
    layout: Layout,
    velocity: &[Real],
    density: Option<&[Real]>,
) -> Result<()> {
    if let Some(k) = summary.bad_input {
        return Err(bad_input(rotor, disk, k, layout, velocity, density));
    }
    if let Some(k) = summary.non_finite {
        let cell = &disk.cells()[k];
        let i = layout.index(cell);
        return Err(Error::input(format!(
            "the source of {} is not finite (velocity {:?}); nothing was written",
            cell_name(rotor, cell.cell, cell.slot, layout),
            &velocity[3 * i..3 * i + 3]
        )));
    }
    Ok(())
}

/// "cell c (in the disk of rotor …)", in the sparse layout also naming the entry that holds it.
fn cell_name(rotor: &Rotor, cell: usize, slot: usize, layout: Layout) -> String {
    match layout {
        Layout::Dense => format!("cell {cell} (in the disk of rotor \"{}\")", rotor.name),
        Layout::Sparse => format!(
            "cell {cell} (sparse entry {slot}, in the disk of rotor \"{}\")",
            rotor.name
        ),
    }
}

/// The error for the first bad input value read for disk cell `k` of `rotor`: a velocity of a
/// cell it reads (itself, or its column's cells at the plane), else its density.
fn bad_input(
    rotor: &Rotor,
    disk: &Disk,
    k: usize,
    layout: Layout,
    velocity: &[Real],
    density: Option<&[Real]>,
) -> Error {
    let cell = &disk.cells()[k];
    let own = [(cell.cell, cell.slot)];
    let reads: Vec<(usize, usize)> = match disk.columns() {
        Some(columns) => columns.reads(k).iter().map(|e| (e.cell, e.slot)).collect(),
        None => own.to_vec(),
    };
    for (c, slot) in reads.into_iter().chain(own) {
        let i = layout.pick(c, slot);
        let u = &velocity[3 * i..3 * i + 3];
        if let Some(axis) = u.iter().position(|v| !v.is_finite()) {
            return Error::input(format!(
                "velocity of {} has {} component {}; nothing was written",
                cell_name(rotor, c, slot, layout),
                ["x", "y", "z"][axis],
                u[axis]
            ));
        }
    }
    let i = layout.index(cell);
    let rho = density.map_or(Real::NAN, |d| d[i]);
    Error::input(format!(
        "density of {} is {rho}; it must be finite and > 0; nothing was written",
        cell_name(rotor, cell.cell, cell.slot, layout)
    ))
}
