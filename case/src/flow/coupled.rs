//! The built-in solver hosting rotors: a grid generated around them, its cells registered with
//! the [`Model`] as boxes (the calls a C host makes), the rotor sources evaluated at the cell
//! velocities every iteration (with trim updates as the rotors' trim settings say), and
//! convergence control on the rotor loads.
//!
//! Hover (zero free stream) runs with open boundaries: p = 0 on every side, the wake leaves
//! and the entrained air comes in wherever the flow takes it. A co-flow would be a climb: at
//! 1 % of the tip speed the Caradonna–Tung rotor loses 6 % of its thrust at fixed pitch. The
//! hover thrust is insensitive to the size of the domain (tested).
//!
//! Convergence: every rotor's thrust, torque and mean inflow (area-weighted −u·n over the disk)
//! change per iteration, averaged over 20 iterations, by less than the tolerance, for 20
//! iterations in a row, and every trimmed rotor's latest trim update met its tolerance.

use super::grid::{Axis, Grid};
use super::solver::{CellForcing, FlowSettings, FlowSolver, StepResidual};
use crate::case_file::FlowConfig;
use crate::error::{Error, Result};
use vbm::geometry::DiskFrame;
use vbm::math::{Real, Vector3};
use vbm::Model;

/// Window [iterations] of the load change, and the consecutive iterations it must stay under
/// the tolerance.
const WINDOW: usize = 20;
/// Hover: the reference speed of the solver (time-step floor), per tip speed.
const HOVER_REFERENCE_SPEED: Real = 0.02;
/// Eddy viscosity by default, per (tip speed × R).
const EDDY_VISCOSITY_PER_TIP_SPEED_RADIUS: Real = 2e-4;

/// One iteration's convergence figures.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceRecord {
    pub iteration: usize,
    pub residual: StepResidual,
    /// Largest relative change of a rotor's thrust or torque per iteration, averaged over the
    /// last `WINDOW` (20) iterations (infinite before that): |L_n − L_{n−20}| / (20 |L_n|).
    pub load_change: Real,
    /// Thrust per rotor [N].
    pub thrust: Vec<Real>,
    /// Thrust coefficient per rotor.
    pub ct: Vec<Real>,
    /// Torque per rotor [N·m].
    pub torque: Vec<Real>,
    /// Mean inflow per rotor: the area-weighted −u·n over its disk cells ([`vbm::physics::RotorLoads::inflow`]) [m/s].
    pub inflow: Vec<Real>,
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    pub iterations: usize,
    pub converged: bool,
}

/// The largest tip radius R of the rotors [m]: the grid spacing is R / `cells_per_radius`.
pub fn largest_tip_radius(model: &Model) -> Real {
    model
        .rotors()
        .iter()
        .map(|r| r.tip_radius())
        .fold(0.0, Real::max)
}

/// The grid of `flow` around the rotors of `model` (what `vbm grid` prints): spacing
/// h = R / `cells_per_radius` (R the largest tip radius) over a core covering every disk with
/// two cells to spare, stretched by `growth` to the sides at `extent_radii` × R from the mean
/// of the rotor centres.
pub fn solver_grid(model: &Model, flow: &FlowConfig) -> Result<Grid> {
    let rotors = model.rotors();
    let frames: Vec<&DiskFrame> = (0..rotors.len())
        .map(|i| model.disk(i).expect("in range").frame())
        .collect();
    let radius = largest_tip_radius(model);
    let centre = frames
        .iter()
        .fold(Vector3::zeros(), |s, f| s + f.centre.coords)
        / rotors.len() as Real;
    let h = radius / flow.grid.cells_per_radius;
    let mut axes = Vec::with_capacity(3);
    for a in 0..3 {
        let (mut core_lo, mut core_hi) = (Real::INFINITY, Real::NEG_INFINITY);
        for (r, f) in rotors.iter().zip(&frames) {
            let n = f.normal[a];
            let half = r.tip_radius() * (1.0 - n * n).max(0.0).sqrt() + 2.0 * h;
            core_lo = core_lo.min(f.centre[a] - half);
            core_hi = core_hi.max(f.centre[a] + half);
        }
        let [lo, hi] = flow.grid.extent_radii[a];
        let (lo, hi) = (centre[a] + lo * radius, centre[a] + hi * radius);
        if !(lo < core_lo && core_hi < hi) {
            return Err(Error::Case(format!(
                "flow.grid.extent_radii[{a}]: the domain [{lo:.3}, {hi:.3}] m does not contain the rotors' region [{core_lo:.3}, {core_hi:.3}] m; widen it"
            )));
        }
        axes.push(Axis::stretched(
            lo,
            hi,
            core_lo,
            core_hi,
            h,
            flow.grid.growth,
        )?);
    }
    Ok(Grid {
        axes: [axes.remove(0), axes.remove(0), axes.remove(0)],
    })
}

/// Sets every rotor's advance speed from the free stream `freestream` [m/s]: its axial
/// component, the flight speed of J and η (a turbine's wind).
fn set_advance_speeds(model: &mut Model, freestream: Vector3) -> Result<()> {
    for i in 0..model.rotor_count() {
        let normal = model.disk(i).expect("in range").frame().normal;
        model.set_rotor_advance_speed(i, Some(-freestream.dot(&normal)))?;
    }
    Ok(())
}

/// Rotors in the built-in flow solver.
pub struct Coupled {
    model: Model,
    solver: FlowSolver,
    /// The cells in any rotor's disk (the model's sparse entries; the disks do not move).
    disk_cells: Vec<usize>,
    /// Cell-centre velocity of each disk cell (3m) [m/s].
    disk_velocity: Vec<Real>,
    /// Momentum source per unit volume of each disk cell (3m) [N/m³].
    disk_source: Vec<Real>,
    /// ∂(S·n)/∂(u·n) of each disk cell (m) [kg/(m³ s)].
    disk_implicit: Vec<Real>,
    /// The source per unit mass of every cell (3n; 0 outside the disks) [m/s²].
    force_per_mass: Vec<Real>,
    implicit_per_mass: Vec<Real>,
    /// Per cell the normal of the rotor whose implicit term acts there (3n; 0 elsewhere).
    direction: Vec<Real>,
    density: Real,
    tolerance: Real,
    max_iterations: usize,
    history: Vec<ConvergenceRecord>,
    quiet_run: usize,
    /// The residuals of the latest time step, once in time.
    last_time_step: Option<StepResidual>,
}

/// Bytes per grid cell of a coupled run: the solver's fields, its pressure solve, the rotors'
/// arrays and the cell geometry handed to the model (measured: 456 B per cell between the
/// hover case at 8 and 16 cells per radius, peak resident memory).
const BYTES_PER_CELL: f64 = 512.0;

/// Refuses, before anything is allocated, a grid with more cells than `flow.max_cells` or
/// more than the machine's available memory holds, with the estimate and what to change.
fn check_size(grid: &Grid, flow: &FlowConfig) -> Result<()> {
    let cells = grid.cell_count();
    let [nx, ny, nz] = grid.dims();
    let bytes = cells as f64 * BYTES_PER_CELL;
    let what = format!(
        "the built-in solver's grid of {nx} × {ny} × {nz} = {cells} cells (flow.grid.cells_per_radius = {})",
        flow.grid.cells_per_radius
    );
    if cells > flow.max_cells {
        return Err(crate::Error::Case(format!(
            "{what} exceeds flow.max_cells = {} (about {}): lower cells_per_radius or raise max_cells",
            flow.max_cells,
            vbm::util::memory::gigabytes(bytes)
        )));
    }
    vbm::util::memory::check_fits(
        &what,
        bytes,
        vbm::util::memory::available_bytes(),
        "lower flow.grid.cells_per_radius or flow.grid.extent_radii",
    )?;
    Ok(())
}

/// Registers `grid`'s cells (and their boxes, for floating disks) with `model`, its advance
/// speeds from `freestream` first; returns the model's disk cells. `cells_per_radius` names
/// the grid's setting in the message of a slab too thin for it.
fn attach(
    model: &mut Model,
    grid: &Grid,
    freestream: Vector3,
    cells_per_radius: Real,
) -> Result<Vec<usize>> {
    let radius = largest_tip_radius(model);
    set_advance_speeds(model, freestream)?;
    let (centres, volumes, min, max) = grid.cell_arrays();
    model.set_cells(&centres, &volumes).map_err(|e| {
        let h = radius / cells_per_radius;
        match e.call_error() {
            // vbm makes this grid: say which of its settings to change.
            Some(c) if c.kind == vbm::ErrorKind::Input && c.message.contains("embedded disk") => {
                crate::Error::Case(format!(
                    "{}. On the built-in solver the cells near the rotors are h = R/cells_per_radius = {h:.4} m: give a thickness of at least 2h = {:.4} m, raise flow.grid.cells_per_radius, or use \"mode\": \"floating\"",
                    c.message,
                    2.0 * h
                ))
            }
            _ => e.into(),
        }
    })?;
    if model.rotors().iter().any(|r| r.is_floating()) {
        model.set_cell_boxes(&min, &max)?;
    }
    Ok(model.disk_cells().to_vec())
}

/// Per cell of `n`, the normal of the (first) rotor whose disk holds it: the direction of
/// the implicit coefficient.
fn disk_directions(model: &Model, n: usize) -> Vec<Real> {
    let mut direction = vec![0.0; 3 * n];
    for i in (0..model.rotor_count()).rev() {
        let disk = model.disk(i).expect("in range");
        for c in disk.host_cells() {
            direction[3 * c..3 * c + 3].copy_from_slice(disk.frame().normal.as_slice());
        }
    }
    direction
}

impl Coupled {
    /// Generates the grid of `flow` around the rotors of `model`, registers its cells and sets
    /// up the solver.
    pub fn new(mut model: Model, flow: &FlowConfig) -> Result<Coupled> {
        let grid = solver_grid(&model, flow)?;
        check_size(&grid, flow)?;
        let radius = largest_tip_radius(&model);
        let rotors = model.rotors();
        let tip_speed = rotors
            .iter()
            .map(|r| r.tip_speed().abs())
            .fold(0.0, Real::max);
        let freestream = Vector3::from(flow.freestream);
        let reference_speed = if freestream.norm() > 0.0 {
            freestream.norm()
        } else {
            HOVER_REFERENCE_SPEED * tip_speed
        };
        let disk_cells = attach(&mut model, &grid, freestream, flow.grid.cells_per_radius)?;
        let fluid = model.fluid();
        let eddy = flow
            .eddy_viscosity
            .unwrap_or(EDDY_VISCOSITY_PER_TIP_SPEED_RADIUS * tip_speed * radius);
        let settings = FlowSettings {
            freestream: freestream.into(),
            viscosity: fluid.viscosity / fluid.density + eddy,
            cfl: flow.cfl,
            pressure_tolerance: 1e-3,
            reference_speed,
        };
        let n = grid.cell_count();
        let direction = disk_directions(&model, n);
        let solver = FlowSolver::new(grid, settings)?;
        let m = disk_cells.len();
        Ok(Coupled {
            model,
            solver,
            disk_cells,
            disk_velocity: vec![0.0; 3 * m],
            disk_source: vec![0.0; 3 * m],
            disk_implicit: vec![0.0; m],
            force_per_mass: vec![0.0; 3 * n],
            implicit_per_mass: vec![0.0; n],
            direction,
            density: fluid.density,
            tolerance: flow.tolerance,
            max_iterations: flow.max_iterations,
            history: Vec::new(),
            quiet_run: 0,
            last_time_step: None,
        })
    }

    /// The rotors.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Puts `model` in place of the rotors on the same grid and flow (actuator lines after
    /// the steady solution of their disks): its cells registered, its advance speeds set from
    /// the free stream (`cells_per_radius` as the grid was made). Returns the rotors it
    /// replaces; nothing changes on an error.
    pub fn replace_model(&mut self, mut model: Model, cells_per_radius: Real) -> Result<Model> {
        let freestream = Vector3::from(self.solver.freestream());
        let grid = &self.solver.grid;
        let disk_cells = attach(&mut model, grid, freestream, cells_per_radius)?;
        let m = disk_cells.len();
        self.direction = disk_directions(&model, grid.cell_count());
        self.disk_cells = disk_cells;
        self.disk_velocity = vec![0.0; 3 * m];
        self.disk_source = vec![0.0; 3 * m];
        self.disk_implicit = vec![0.0; m];
        self.force_per_mass.fill(0.0);
        self.implicit_per_mass.fill(0.0);
        Ok(std::mem::replace(&mut self.model, model))
    }

    /// The flow solver (grid, face velocities, pressure).
    pub fn solver(&self) -> &FlowSolver {
        &self.solver
    }

    /// The latest momentum source per unit volume of every cell (3n; 0 outside the disks)
    /// [N/m³].
    pub fn source(&self) -> Vec<Real> {
        let mut source = vec![0.0; self.force_per_mass.len()];
        for (&c, s) in self.disk_cells.iter().zip(self.disk_source.chunks(3)) {
            source[3 * c..3 * c + 3].copy_from_slice(s);
        }
        source
    }

    /// The cell-centre velocity of every cell (3n) [m/s].
    pub fn velocity(&self) -> Vec<Real> {
        let mut velocity = vec![0.0; self.force_per_mass.len()];
        self.solver.cell_velocity(&mut velocity);
        velocity
    }

    /// The rotors, to steer.
    pub fn model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    /// Time marched by [`Coupled::time_step`] \[s] (0 while steady).
    pub fn time(&self) -> Real {
        self.model.time()
    }

    /// Sets the free stream [m/s] (a gust or a change of flight speed in time): the solver's
    /// inlets and the rotors' advance speeds. Its components keep their senses.
    pub fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()> {
        self.solver.set_freestream(freestream)?;
        set_advance_speeds(&mut self.model, Vector3::from(freestream))
    }

    /// Readies the flow for time-accurate steps of `dt` \[s] with pressure solves to the
    /// relative `tolerance`: the steady field projected once more at that tolerance.
    pub fn start_time(&mut self, dt: Real, tolerance: Real) -> Result<()> {
        self.solver.set_pressure_tolerance(tolerance);
        self.solver.project_velocity(dt)
    }

    /// The residuals of the latest time step, if any.
    pub fn last_time_step(&self) -> Option<&StepResidual> {
        self.last_time_step.as_ref()
    }

    /// One physical time step of `dt` \[s]: the rotors advanced by it (flap equations, drives
    /// and trim controllers in time) and evaluated at the velocity of the step's start (their
    /// loads are these), then the flow stepped with those sources held
    /// (`docs/theory/flow-solver.md`).
    pub fn time_step(&mut self, dt: Real) -> Result<StepResidual> {
        self.model.advance(dt)?;
        self.compute_sources()?;
        self.load_forcing();
        let residual = self.solver.time_step(
            dt,
            &CellForcing {
                force: &self.force_per_mass,
                implicit: &self.implicit_per_mass,
                direction: &self.direction,
            },
        )?;
        self.last_time_step = Some(residual);
        Ok(residual)
    }

    /// The largest Courant number of a time step `dt` \[s] at the current flow: max over the
    /// cells of Σ_d |u_d| dt / h_d.
    pub fn courant(&self, dt: Real) -> Real {
        self.solver.courant(dt)
    }

    /// The disk cells' sources as the solver's forcing per unit mass.
    fn load_forcing(&mut self) {
        let inv_rho = 1.0 / self.density;
        // Only the disk cells carry a source; the others stay 0.
        for (i, &c) in self.disk_cells.iter().enumerate() {
            for k in 0..3 {
                self.force_per_mass[3 * c + k] = self.disk_source[3 * i + k] * inv_rho;
            }
            self.implicit_per_mass[c] = self.disk_implicit[i] * inv_rho;
        }
    }

    /// Sources at the current velocity, read and written for the disk cells only.
    fn compute_sources(&mut self) -> Result<()> {
        self.solver
            .cell_velocity_at(&self.disk_cells, &mut self.disk_velocity);
        self.model.compute_sources_sparse(
            &self.disk_cells,
            &self.disk_velocity,
            None,
            &mut self.disk_source,
            Some(&mut self.disk_implicit),
        )?;
        Ok(())
    }

    /// The pressure per cell (n) [Pa].
    pub fn pressure(&self) -> Vec<Real> {
        self.solver.p.iter().map(|p| p * self.density).collect()
    }

    /// The convergence record of every iteration so far.
    pub fn history(&self) -> &[ConvergenceRecord] {
        &self.history
    }

    /// One iteration: sources at the current velocity, one solver step.
    pub fn iterate(&mut self) -> Result<&ConvergenceRecord> {
        self.compute_sources()?;
        self.load_forcing();
        let residual = self.solver.step(&CellForcing {
            force: &self.force_per_mass,
            implicit: &self.implicit_per_mass,
            direction: &self.direction,
        })?;
        let rotors = self.model.rotor_count();
        let state = |i: usize| self.model.rotor_loads(i).expect("in range");
        let thrust: Vec<Real> = (0..rotors).map(|i| state(i).thrust).collect();
        let torque: Vec<Real> = (0..rotors).map(|i| state(i).torque).collect();
        let ct: Vec<Real> = (0..rotors).map(|i| state(i).ct).collect();
        let inflow: Vec<Real> = (0..rotors).map(|i| state(i).inflow).collect();
        let load_change = match self.history.len().checked_sub(WINDOW) {
            None => Real::INFINITY,
            Some(earlier) => {
                let previous = &self.history[earlier];
                let change = |new: &[Real], old: &[Real], floor: Real| {
                    new.iter()
                        .zip(old)
                        .map(|(a, b)| (a - b).abs() / a.abs().max(floor))
                        .fold(0.0, Real::max)
                };
                let speed_floor = 1e-3 * self.solver.reference_speed();
                change(&thrust, &previous.thrust, 1e-12)
                    .max(change(&torque, &previous.torque, 1e-12))
                    .max(change(&inflow, &previous.inflow, speed_floor))
                    / WINDOW as Real
            }
        };
        self.quiet_run = if load_change < self.tolerance {
            self.quiet_run + 1
        } else {
            0
        };
        self.history.push(ConvergenceRecord {
            iteration: self.history.len() + 1,
            residual,
            load_change,
            thrust,
            ct,
            torque,
            inflow,
        });
        Ok(self.history.last().expect("just pushed"))
    }

    /// Iterates until the loads converge or the iteration cap; `progress` sees every record.
    pub fn run(&mut self, mut progress: impl FnMut(&ConvergenceRecord)) -> Result<Outcome> {
        while !self.done() {
            progress(self.iterate()?);
        }
        self.finish()
    }

    /// True once the loads have converged: every rotor's load change under the tolerance for
    /// `WINDOW` iterations in a row, and every trimmed rotor's latest update within its own.
    pub fn converged(&self) -> bool {
        self.quiet_run >= WINDOW && self.trims_converged()
    }

    /// True once the loads have converged or the iterations reached their cap.
    pub fn done(&self) -> bool {
        self.converged() || self.history.len() >= self.max_iterations
    }

    /// Ends the run: the sources and loads evaluated once more, at the final velocity field
    /// (converged or not as the iterations left it).
    pub fn finish(&mut self) -> Result<Outcome> {
        let converged = self.converged();
        self.compute_sources()?;
        Ok(Outcome {
            iterations: self.history.len(),
            converged,
        })
    }

    /// What a restart needs beyond the flow field: the convergence history and the count of
    /// quiet iterations in a row.
    pub fn progress(&self) -> (&[ConvergenceRecord], usize) {
        (&self.history, self.quiet_run)
    }

    /// Puts back a saved run: the rotors' state ([`Model::save_state`]), the flow field
    /// ([`FlowSolver::fields`]) and the progress ([`Coupled::progress`]). Nothing changes on
    /// an error.
    pub fn restore(
        &mut self,
        state: &str,
        fields: [Vec<Real>; 5],
        (history, quiet_run): (Vec<ConvergenceRecord>, usize),
    ) -> Result<()> {
        let rotors = self.model.rotor_count();
        if let Some(r) = history.iter().find(|r| r.thrust.len() != rotors) {
            return Err(Error::Case(format!(
                "the saved iteration {} has {} rotors, this case {rotors}",
                r.iteration,
                r.thrust.len()
            )));
        }
        let before = self.model.save_state();
        self.model.restore_state(state)?;
        if let Err(e) = self.solver.set_fields(fields) {
            self.model.restore_state(&before)?;
            return Err(e);
        }
        (self.history, self.quiet_run) = (history, quiet_run);
        Ok(())
    }

    /// Whether every trimmed rotor's latest trim update met its tolerance.
    fn trims_converged(&self) -> bool {
        (0..self.model.rotor_count()).all(|i| {
            let state = self.model.rotor_state(i).expect("in range");
            state.trim_status.is_settled()
        })
    }
}
