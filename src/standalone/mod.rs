//! Built-in inflow models for standalone runs (`docs/theory/inflow-models.md`): the velocity at each point of a
//! disk-point grid, fed through the same source code as a CFD host's cells.
//!
//! - `uniform`: momentum theory, λ = λ_c + λ_i with λ_i = CT / (2√(μ² + λ²)) (Glauert),
//!   optionally with the linear longitudinal variation λ_i (1 + K (r/R) cos ψ_w), K from
//!   [`Glauert`] (Coleman's tan(χ/2), Drees', or a constant);
//! - `bemt`: blade-element momentum theory per annulus for axial flight and hover, the BET
//!   thrust of a ring against 4πρrF(V_c + v)v Δr with Prandtl's F, solved by bracketing;
//! - `pitt-peters`: the steady three-state model, (λ0, λ1s, λ1c) = L (CT, C_L, C_M), with the
//!   moments in the wind frame (ψ_w = 0 downstream), iterated to consistency; in time
//!   ([`Standalone::advance`]) the dynamic model M ν̇ + L⁻¹ ν = C (`docs/theory/time.md` eq. 4), whose fixed
//!   point is the steady one.
//!
//! λ are inflow ratios v/(ΩR), positive for air moving along −n. The standalone runner
//! converges the inflow at the current pitch and trims each rotor with coefficients taken
//! with the inflow re-converged at each trial angle.
//!
//! The runner is a host like any other: it names each rotor's disk points with
//! `Model::set_rotor_cells`, sets their velocity, calls `compute_sources` and reads the rotor
//! states, records and cell forces; it trims with its own controllers and sets the pitch with
//! `Model::set_rotor_pitch`.

mod state;

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::physics::motion::Controls;
use crate::physics::trim::{self, Outputs, Trim, TrimStatus};
use crate::rotor::blade::Pitch;
use crate::rotor::tip_loss::{root_loss_factor, TipLoss};
use crate::rotor::TrimSettings;
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};

/// An inflow model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InflowModel {
    /// Momentum-theory inflow, optionally with the linear longitudinal variation.
    Uniform {
        /// The linear longitudinal variation λ_i(1 + K (r/R) cos ψ_w) and its factor K, or
        /// none (uniform λ_i).
        longitudinal: Option<Glauert>,
    },
    /// Annulus blade-element momentum theory (axial flight and hover): each annulus' thrust
    /// against its axial momentum and, with `swirl`, its torque against its angular momentum.
    Bemt {
        /// Prandtl's tip and hub factors F = F_tip F_hub in the momentum balance of each
        /// annulus.
        tip_loss: bool,
        /// The swirl a′Ωr the annulus' torque puts in the air at the disk, in its velocity
        /// triangle (U_T = Ωr − a′Ωr).
        swirl: bool,
    },
    /// Steady Pitt–Peters three-state inflow.
    PittPeters,
}

/// The factor K of the longitudinal inflow variation λ_i(1 + K (r/R) cos ψ_w) of the uniform
/// model, with χ = atan(μ/λ) the wake skew angle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Glauert {
    /// Coleman et al.: K = tan(χ/2).
    Coleman,
    /// Drees: K = (4/3)(1 − cos χ − 1.8μ²)/sin χ (0 in hover).
    Drees,
    /// A constant K (e.g. 0.8).
    Constant(Real),
}

impl Glauert {
    /// K at wake skew angle `chi` \[rad] and advance ratio `mu`.
    pub fn factor(self, chi: Real, mu: Real) -> Real {
        match self {
            Glauert::Coleman => (0.5 * chi).tan(),
            Glauert::Drees if chi.sin().abs() < 1e-9 => 0.0,
            Glauert::Drees => 4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * mu * mu) / chi.sin(),
            Glauert::Constant(k) => k,
        }
    }
}

/// Resolution of the disk-point grid of each rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskGrid {
    /// Rings between root and tip (uniform in r).
    pub radial: usize,
    /// Points per ring.
    pub azimuthal: usize,
}

/// The inflow state of one rotor.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InflowState {
    /// Uniform (and Pitt–Peters mean) induced inflow ratio λ0.
    pub lambda0: Real,
    /// Pitt–Peters sine harmonic λ1s (wind frame).
    pub lambda1s: Real,
    /// Pitt–Peters cosine harmonic λ1c (wind frame); the uniform model's longitudinal slope.
    pub lambda1c: Real,
    /// BEMT: induced velocity of each ring [m/s].
    pub ring_velocity: Vec<Real>,
    /// BEMT: the swirl a′Ωr of each ring at the disk, along the blades' motion [m/s].
    #[serde(default)]
    pub ring_swirl: Vec<Real>,
    /// BEMT: the momentum branch of each ring's solution.
    pub ring_branch: Vec<Branch>,
}

/// Per-rotor grid and inflow data.
#[derive(Clone, Debug)]
struct RotorGrid {
    /// First cell of this rotor's grid.
    first: usize,
    /// The free stream's in-plane speed and its speed along −n (climb) [m/s].
    in_plane: Real,
    climb: Real,
    /// Azimuth of the downstream direction in the rotor's frame [rad].
    psi_downstream: Real,
    state: InflowState,
}

/// A standalone run: rotors on disk-point grids with a built-in inflow model.
pub struct Standalone {
    model: Model,
    inflow: InflowModel,
    freestream: Vector3,
    grid: DiskGrid,
    rotors: Vec<RotorGrid>,
    velocity: Vec<Real>,
    source: Vec<Real>,
    /// The rotors' trim controllers (the model's own are switched off: the runner trims).
    trims: Vec<Trim>,
    /// Inflow iterations of the last convergence.
    pub inflow_iterations: usize,
    /// Time advanced so far \[s].
    time: Real,
}

/// Inflow-ratio residual below which the inflow counts as converged.
const INFLOW_TOLERANCE: Real = 1e-12;
/// Most inflow iterations per convergence.
const INFLOW_ITERATIONS: usize = 500;

impl Standalone {
    /// Builds the grids of every rotor of `model` (cells not yet set) in free stream
    /// `freestream` [m/s] (the air's velocity relative to the rotors).
    pub fn new(
        mut model: Model,
        inflow: InflowModel,
        freestream: [Real; 3],
        grid: DiskGrid,
    ) -> Result<Self> {
        if grid.radial == 0 || grid.azimuthal == 0 {
            return Err(Error::input(format!(
                "the disk grid needs ≥ 1 ring and ≥ 1 point per ring, got {grid:?}"
            )));
        }
        let freestream = Vector3::from(freestream);
        let (mut centres, mut volumes, mut areas) = (Vec::new(), Vec::new(), Vec::new());
        let mut rotors = Vec::new();
        let mut trims = Vec::new();
        for index in 0..model.rotor_count() {
            // The runner trims; the model's own controller is switched off.
            let trim = model.trim(index).expect("index in range").clone();
            model.set_trim(index, Trim::new(trim.settings.switched_off()))?;
            trims.push(trim);
            let rotor = model.rotor(index).expect("index in range");
            let frame = *model.disk(index).expect("index in range").frame();
            let first = volumes.len();
            // Each point stands for the disk area of its ring segment, stored as the volume of
            // a slab of the rotor's thickness (1 m without one) over it.
            let t = if rotor.thickness() > 0.0 {
                rotor.thickness()
            } else {
                1.0
            };
            let (root, tip) = (rotor.root_radius(), rotor.tip_radius());
            let dr = (tip - root) / grid.radial as Real;
            let dpsi = TAU / grid.azimuthal as Real;
            for i in 0..grid.radial {
                let (a, b) = (root + i as Real * dr, root + (i + 1) as Real * dr);
                let r = 0.5 * (a + b);
                for j in 0..grid.azimuthal {
                    let psi = (j as Real + 0.5) * dpsi;
                    let x: Point3 = frame.centre + frame.radial(psi) * r;
                    centres.extend([x.x, x.y, x.z]);
                    let volume = 0.5 * (b * b - a * a) * dpsi * t;
                    volumes.push(volume);
                    areas.push(volume / t);
                }
            }
            rotors.push(RotorGrid {
                first,
                in_plane: 0.0,
                climb: 0.0,
                psi_downstream: 0.0,
                state: InflowState {
                    ring_velocity: vec![0.0; grid.radial],
                    ring_swirl: vec![0.0; grid.radial],
                    ring_branch: vec![Branch::Normal; grid.radial],
                    ..InflowState::default()
                },
            });
        }
        model.set_cells(&centres, &volumes)?;
        let mut first = 0;
        for (index, next) in rotors
            .iter()
            .map(|g| g.first)
            .skip(1)
            .chain([volumes.len()])
            .enumerate()
        {
            let cells: Vec<usize> = (first..next).collect();
            model.set_rotor_cells(index, &cells, &areas[first..next])?;
            first = next;
        }
        let n = volumes.len();
        let mut run = Standalone {
            model,
            inflow,
            freestream,
            grid,
            rotors,
            velocity: vec![0.0; 3 * n],
            source: vec![0.0; 3 * n],
            trims,
            inflow_iterations: 0,
            time: 0.0,
        };
        run.set_freestream(freestream.into())?;
        Ok(run)
    }

    /// Sets the free stream [m/s] (the air's velocity relative to the rotors; a wind step or
    /// gust in a time history): every rotor's flight components and advance speed (the free
    /// stream's axial component, the V of J, η and a turbine's λ, CP, CT). The inflow follows
    /// at the next convergence or step. A free stream with an in-plane component on the BEMT
    /// model is an error that changes nothing.
    pub fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()> {
        let freestream = Vector3::from(freestream);
        if !freestream.iter().all(|v| v.is_finite()) {
            return Err(Error::input(format!(
                "the free stream {:?} m/s must be finite",
                <[Real; 3]>::from(freestream)
            )));
        }
        let mut flows = Vec::with_capacity(self.rotors.len());
        for index in 0..self.rotors.len() {
            let rotor = self.model.rotor(index).expect("index in range");
            let frame = self.model.disk(index).expect("index in range").frame();
            let n = frame.normal;
            let in_plane = freestream - n * freestream.dot(&n);
            let psi_downstream = (frame.sense.sign() * in_plane.dot(&frame.y_axis))
                .atan2(in_plane.dot(&frame.x_axis));
            let mu = in_plane.norm() / self.tip_speed(index);
            if matches!(self.inflow, InflowModel::Bemt { .. }) && mu > 1e-6 {
                return Err(Error::input(format!(
                    "rotor \"{}\": the bemt inflow model is for axial flight and hover, but the free stream has an in-plane advance ratio μ = {mu:.4}; use uniform or pitt-peters",
                    rotor.name()
                )));
            }
            flows.push((in_plane.norm(), -freestream.dot(&n), psi_downstream));
        }
        for (index, (in_plane, climb, psi_downstream)) in flows.into_iter().enumerate() {
            let g = &mut self.rotors[index];
            (g.in_plane, g.climb, g.psi_downstream) = (in_plane, climb, psi_downstream);
            self.model.set_rotor_advance_speed(index, Some(climb))?;
        }
        self.freestream = freestream;
        Ok(())
    }

    /// The model's warnings ([`Model::warnings`]) and the run's own: a turbine on an inflow
    /// model without the turbulent-wake state.
    pub fn warnings(&self) -> Vec<String> {
        let mut all: Vec<String> = self
            .model
            .warnings()
            .iter()
            .map(|w| w.to_string())
            .collect();
        if !matches!(self.inflow, InflowModel::Bemt { .. }) {
            let turbines = self.model.rotors().iter().filter(|r| r.is_turbine());
            all.extend(turbines.map(|r| {
                format!(
                    "rotor \"{}\" is a turbine: the uniform and Pitt–Peters inflow models are momentum theory's propeller branch, with no high-induction (turbulent-wake) correction, and hold at light loading only; run it on \"bemt\" (Buhl's correction above a = 0.4) or the built-in solver",
                    r.name()
                )
            }));
        }
        all
    }

    /// The model (rotor states, records, trim histories).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The inflow state of rotor `index`.
    pub fn inflow_state(&self, index: usize) -> Option<&InflowState> {
        self.rotors.get(index).map(|r| &r.state)
    }

    /// Sets rotor `index`'s pitch (a manoeuvre's control input; the runner's trim does not act
    /// in [`Standalone::advance`]). The inflow follows at the next advance.
    pub fn set_rotor_pitch(&mut self, index: usize, pitch: Pitch) -> Result<()> {
        self.model.set_rotor_pitch(index, pitch)
    }

    /// Changes rotor `index` from a JSON object of run-time keys, as [`Model::update_rotor`]
    /// does; its `trim` keys go to the runner's controller (the model's own stays off).
    pub fn update_rotor(&mut self, index: usize, json: &str) -> Result<()> {
        let trim = self.trims.get(index).cloned();
        let Some(mut trim) = trim else {
            return self.model.update_rotor(index, json);
        };
        let off = self.model.trim(index).expect("in range").clone();
        self.model.set_trim(index, Trim::new(trim.settings))?;
        let updated = self.model.update_rotor(index, json);
        trim.settings = self.model.trim(index).expect("in range").settings;
        self.model.set_trim(index, off)?;
        updated?;
        self.trims[index] = trim;
        Ok(())
    }

    /// Time advanced so far by [`Standalone::advance`] \[s].
    pub fn time(&self) -> Real {
        self.time
    }

    /// Sets rotor `index`'s hub angular velocity (body rates) [rad/s], global frame
    /// ([`Model::set_rotor_rates`]).
    pub fn set_rotor_rates(&mut self, index: usize, omega: [Real; 3]) -> Result<()> {
        self.model.set_rotor_rates(index, omega)
    }

    /// Moves time on by `dt` \[s] at the rotors' current pitch. Pitt–Peters inflow follows
    /// M ν̇ + L⁻¹ ν = C, M = diag(128/(75π), −16/(45π), −16/(45π))/Ω, integrated by the
    /// classical Runge–Kutta scheme with the loads evaluated at each stage (fourth order in
    /// dt); the uniform and BEMT models are quasi-steady and re-converge. Hinged and gimballed
    /// blades follow their flap equations, and rotors with a drive their speed
    /// ([`Model::advance`]): then the step is split
    /// symmetrically (Strang) — inflow over dt/2, blades over dt on that inflow, inflow over
    /// dt/2 — second order overall, and a state where both are steady stays. The loads and
    /// records are those of the new state. A `dt` that is not a positive number of seconds is
    /// an error and changes nothing; a step that diverges restores the inflow.
    pub fn advance(&mut self, dt: Real) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::input(format!(
                "the time step must be a positive number of seconds, got {dt}"
            ))
            .in_call("advance"));
        }
        // Blades or drives with equations of their own in time.
        let dynamic = self
            .model
            .rotors()
            .iter()
            .any(|r| r.flap_settings().is_computed() || r.drive().is_some());
        let saved: Vec<InflowState> = self.rotors.iter().map(|r| r.state.clone()).collect();
        let stepped = if dynamic {
            self.inflow_step(0.5 * dt)
                .and_then(|()| self.model.advance(dt))
                .and_then(|()| self.evaluate())
                .and_then(|()| self.inflow_step(0.5 * dt))
        } else {
            self.inflow_step(dt)
        };
        if let Err(e) = stepped {
            for (rotor, state) in self.rotors.iter_mut().zip(saved) {
                rotor.state = state;
            }
            let _ = self.evaluate();
            return Err(e);
        }
        self.time += dt;
        Ok(())
    }

    /// The inflow over `dt` \[s] at the blades' current state (see [`Standalone::advance`]),
    /// then every rotor evaluated there.
    fn inflow_step(&mut self, dt: Real) -> Result<()> {
        if self.inflow != InflowModel::PittPeters {
            return self.converge_inflow();
        }
        for index in 0..self.rotors.len() {
            let s = &self.rotors[index].state;
            let x = [s.lambda0, s.lambda1s, s.lambda1c];
            let k1 = self.inflow_rate(index, x, dt)?;
            let k2 = self.inflow_rate(index, offset(x, k1, 0.5 * dt), dt)?;
            let k3 = self.inflow_rate(index, offset(x, k2, 0.5 * dt), dt)?;
            let k4 = self.inflow_rate(index, offset(x, k3, dt), dt)?;
            let next =
                std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            self.check_inflow(index, next, dt)?;
            self.set_state(index, next);
        }
        self.evaluate()
    }

    /// An error unless the inflow state `x` that rotor `index` reached within a time step of
    /// `dt` \[s] is finite.
    fn check_inflow(&self, index: usize, x: [Real; 3], dt: Real) -> Result<()> {
        if x.iter().all(|v| v.is_finite()) {
            return Ok(());
        }
        Err(Error::diverged(format!(
            "rotor \"{}\": the dynamic inflow diverged within a time step of {dt} s; take a smaller one",
            self.model.rotors()[index].name()
        )))
    }

    /// dν/dt \[1/s] of rotor `index`'s Pitt–Peters state at `x` (a stage of a step of `dt`
    /// \[s]): Ω M⁻¹ L⁻¹ (L C − ν), with L C − ν the steady model's residual.
    fn inflow_rate(&mut self, index: usize, x: [Real; 3], dt: Real) -> Result<[Real; 3]> {
        self.check_inflow(index, x, dt)?;
        let residual = self.momentum_residual(index, x, None)?;
        let (mu, lambda_c) = self.flow_ratios(index);
        let gain = PittPetersGain::at(mu, lambda_c, x[0]).matrix();
        let omega = self.model.rotor_state(index).expect("in range").speed;
        let rate = gain
            .lu()
            .solve(&nalgebra::Vector3::from(residual))
            .ok_or_else(|| {
                Error::diverged(format!(
                    "rotor \"{}\": the Pitt–Peters gain matrix is singular at λ0 = {}",
                    self.model.rotors()[index].name(),
                    x[0]
                ))
            })?;
        Ok(std::array::from_fn(|i| {
            omega * rate[i] / PITT_PETERS_MASS[i]
        }))
    }

    /// Converges the inflow, then trims every trimming rotor (up to `max_updates` updates
    /// each), converging the inflow at each trial angle. Returns the number of trim updates.
    pub fn run(&mut self, max_updates: usize) -> Result<usize> {
        self.converge_inflow()?;
        let mut trims = std::mem::take(&mut self.trims);
        let mut updates = 0;
        for _ in 0..max_updates {
            let mut all_done = true;
            for (index, trim) in trims.iter_mut().enumerate() {
                if !trim.is_active() || trim.latest().1 == TrimStatus::Converged {
                    continue;
                }
                all_done = false;
                let (controls, settings) = (self.controls(index), trim.settings);
                let current = self.outputs_at(index, &settings, &controls);
                let next = trim.update(
                    controls,
                    current,
                    |_| None,
                    |c| self.outputs_at(index, &settings, c),
                );
                trim.keep_latest();
                self.set_controls(index, &next)?;
            }
            if all_done {
                break;
            }
            updates += 1;
            self.converge_inflow()?;
        }
        // A last check of the residual at the final angles, recorded as the closing update.
        for (index, trim) in trims.iter_mut().enumerate() {
            if trim.is_active() && trim.latest().1 != TrimStatus::Converged {
                let (controls, settings) = (self.controls(index), trim.settings);
                let current = self.outputs_at(index, &settings, &controls);
                let _ = trim.update(
                    controls,
                    current,
                    |_| None,
                    |c| self.outputs_at(index, &settings, c),
                );
                trim.keep_latest();
                self.set_controls(index, &controls)?;
            }
        }
        self.converge_inflow()?;
        for (index, trim) in trims.iter().enumerate() {
            // The model reports the history; its own trim stays off.
            self.model.set_trim(
                index,
                Trim {
                    settings: trim.settings.switched_off(),
                    history: trim.history.clone(),
                    updates: trim.updates,
                    calls: 0,
                },
            )?;
        }
        self.trims = trims;
        Ok(updates)
    }

    /// The controller's outputs of rotor `index` at `controls` with its inflow converged
    /// there (the rotor's angles and inflow are restored afterwards). NaN if the evaluation
    /// fails.
    fn outputs_at(
        &mut self,
        index: usize,
        settings: &TrimSettings,
        controls: &Controls,
    ) -> Outputs {
        let saved = self.controls(index);
        let saved_state = self.rotors[index].state.clone();
        let result = self
            .set_controls(index, controls)
            .and_then(|()| self.converge_rotor(index))
            .map(|()| trim::outputs(settings, &self.model.rotor_loads(index).expect("in range")));
        self.set_controls(index, &saved)
            .expect("the saved angles are valid");
        self.rotors[index].state = saved_state;
        result.unwrap_or([Real::NAN; 9])
    }

    /// Rotor `index`'s current pitch and flapping.
    fn controls(&self, index: usize) -> Controls {
        let state = self.model.rotor_state(index).expect("in range");
        Controls {
            pitch: state.pitch,
            flapping: state.flapping,
            speed: state.speed,
            rates: state.rates,
            disk_load: Default::default(),
        }
    }

    /// Sets rotor `index`'s pitch and flapping.
    fn set_controls(&mut self, index: usize, controls: &Controls) -> Result<()> {
        self.model.set_rotor_pitch(index, controls.pitch)?;
        self.model.set_rotor_flapping(index, controls.flapping)?;
        self.model.set_rotor_omega(index, controls.speed);
        Ok(())
    }

    /// Converges every rotor's inflow at its current pitch.
    pub fn converge_inflow(&mut self) -> Result<()> {
        for index in 0..self.rotors.len() {
            self.converge_rotor(index)?;
        }
        self.evaluate()
    }

    fn evaluate(&mut self) -> Result<()> {
        for index in 0..self.rotors.len() {
            self.set_velocity(index);
        }
        self.model
            .compute_sources(&self.velocity, None, &mut self.source, None)
    }

    /// Sets the velocity at rotor `index`'s grid points from its inflow state.
    fn set_velocity(&mut self, index: usize) {
        let omega_r = self.tip_speed(index);
        let g = &self.rotors[index];
        let rotor = self.model.rotor(index).expect("in range");
        let disk = self.model.disk(index).expect("in range");
        let n = disk.frame().normal;
        let per_ring = self.grid.azimuthal;
        for (k, cell) in disk.cells().iter().enumerate() {
            let ring = k / per_ring;
            let x = cell.r / rotor.tip_radius();
            let psi_w = cell.psi - g.psi_downstream;
            let v = match self.inflow {
                InflowModel::Bemt { .. } => g.state.ring_velocity[ring],
                _ => {
                    omega_r
                        * (g.state.lambda0
                            + x * (g.state.lambda1s * psi_w.sin() + g.state.lambda1c * psi_w.cos()))
                }
            };
            let swirl = match self.inflow {
                InflowModel::Bemt { .. } => g.state.ring_swirl.get(ring).copied().unwrap_or(0.0),
                _ => 0.0,
            };
            let u = self.freestream - n * v + cell.tangential * swirl;
            let c = g.first + k;
            self.velocity[3 * c..3 * c + 3].copy_from_slice(u.as_slice());
        }
    }

    /// Converges rotor `index`'s inflow at its current pitch.
    fn converge_rotor(&mut self, index: usize) -> Result<()> {
        match self.inflow {
            InflowModel::Bemt { tip_loss, swirl } => self.converge_bemt(index, tip_loss, swirl),
            InflowModel::Uniform { longitudinal } => {
                self.converge_momentum(index, Some(longitudinal))
            }
            InflowModel::PittPeters => self.converge_momentum(index, None),
        }
    }

    /// Uniform momentum (`Some(longitudinal)`) or Pitt–Peters (`None`) inflow: Newton's method
    /// on x = T(x), where T maps the inflow state to the one the resulting loads imply, with a
    /// finite-difference Jacobian and step halving.
    fn converge_momentum(&mut self, index: usize, uniform: Option<Option<Glauert>>) -> Result<()> {
        let s = &self.rotors[index].state;
        let mut x = [s.lambda0, s.lambda1s, s.lambda1c];
        if x[0] <= 0.0 {
            // Hover momentum for a moderate CT, as a start.
            x[0] = (0.005f64 / 2.0).sqrt();
        }
        let mut residual = self.momentum_residual(index, x, uniform)?;
        for iteration in 0..INFLOW_ITERATIONS {
            let size = norm(&residual);
            if size < INFLOW_TOLERANCE {
                self.inflow_iterations = iteration;
                break;
            }
            let h = 1e-7;
            let mut jacobian = nalgebra::Matrix3::<Real>::zeros();
            for k in 0..3 {
                let mut probe = x;
                probe[k] += h;
                let r = self.momentum_residual(index, probe, uniform)?;
                for i in 0..3 {
                    jacobian[(i, k)] = (r[i] - residual[i]) / h;
                }
            }
            let rhs = nalgebra::Vector3::from(residual);
            let step = jacobian
                .lu()
                .solve(&(-rhs))
                .filter(|d| d.iter().all(|v| v.is_finite()));
            let step = step.map_or(residual, |d| [d[0], d[1], d[2]]);
            let mut scale = 1.0;
            loop {
                let trial = [
                    x[0] + scale * step[0],
                    x[1] + scale * step[1],
                    x[2] + scale * step[2],
                ];
                let r = self.momentum_residual(index, trial, uniform)?;
                if norm(&r) < size || scale < 1e-6 {
                    x = trial;
                    residual = r;
                    break;
                }
                scale *= 0.5;
            }
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Error::diverged(format!(
                "rotor \"{}\": the inflow iteration diverged",
                self.model.rotors()[index].name()
            )));
        }
        self.set_state(index, x);
        self.evaluate()
    }

    /// T(x) − x for inflow state x = (λ0, λ1s, λ1c): T from the loads at state x.
    fn momentum_residual(
        &mut self,
        index: usize,
        x: [Real; 3],
        uniform: Option<Option<Glauert>>,
    ) -> Result<[Real; 3]> {
        let (mu, lambda_c) = self.flow_ratios(index);
        self.set_state(index, x);
        self.evaluate()?;
        let (ct, cl, cm) = self.wind_coefficients(index);
        let PittPetersGain {
            vt,
            vm,
            chi,
            tan_half,
            cos_chi,
        } = PittPetersGain::at(mu, lambda_c, x[0]);
        let target = match uniform {
            Some(longitudinal) => {
                let l0 = ct / (2.0 * vt);
                [
                    l0,
                    0.0,
                    longitudinal.map_or(0.0, |k| l0 * k.factor(chi, mu)),
                ]
            }
            None => [
                ct / (2.0 * vt) + 15.0 * PI / (64.0 * vm) * tan_half * cm,
                -4.0 / (vm * (1.0 + cos_chi)) * cl,
                15.0 * PI / (64.0 * vt) * tan_half * ct
                    - 4.0 * cos_chi / (vm * (1.0 + cos_chi)) * cm,
            ],
        };
        Ok([target[0] - x[0], target[1] - x[1], target[2] - x[2]])
    }

    /// Rotor `index`'s tip speed ΩR at its current rotor speed [m/s].
    fn tip_speed(&self, index: usize) -> Real {
        let radius = self.model.rotor(index).expect("in range").tip_radius();
        self.model.rotor_state(index).expect("in range").speed * radius
    }

    /// Rotor `index`'s in-plane and axial free-stream ratios μ and λ_c (along −n) at its
    /// current tip speed.
    fn flow_ratios(&self, index: usize) -> (Real, Real) {
        let (g, tip_speed) = (&self.rotors[index], self.tip_speed(index));
        (g.in_plane / tip_speed, g.climb / tip_speed)
    }

    fn set_state(&mut self, index: usize, state: [Real; 3]) {
        let s = &mut self.rotors[index].state;
        (s.lambda0, s.lambda1s, s.lambda1c) = (state[0], state[1], state[2]);
    }

    /// CT and the wind-frame moment coefficients C_L = −Σ T r sin ψ_w / (ρA(ΩR)²R) and
    /// C_M = −Σ T r cos ψ_w / (ρA(ΩR)²R) of rotor `index` (positive C_L: more thrust on the
    /// retreating side; positive C_M: more thrust upstream).
    fn wind_coefficients(&self, index: usize) -> (Real, Real, Real) {
        let rotor = self.model.rotor(index).expect("in range");
        let state = self.model.rotor_state(index).expect("in range");
        let radius = rotor.tip_radius();
        let q = state.loads.density * PI * radius * radius * self.tip_speed(index).powi(2) * radius;
        let psi_down = self.rotors[index].psi_downstream;
        let (mut cl, mut cm) = (0.0, 0.0);
        for rec in self.model.records(index).expect("in range") {
            let thrust = rec.dt * rec.share;
            let psi_w = rec.psi - psi_down;
            cl -= thrust * rec.r * psi_w.sin();
            cm -= thrust * rec.r * psi_w.cos();
        }
        (state.loads.ct, cl / q, cm / q)
    }

    /// BEMT (`docs/theory/inflow-models.md` eqs. 3–4): for each ring, the induced velocity v
    /// where the ring's blade-element thrust equals 4πρ r F (V_c + v) v Δr, bracketed and
    /// bisected — all rings at once, each evaluation one `compute_sources` with every ring at
    /// its trial velocity (the ring's blade-element thrust is its first point's times the
    /// points per ring). With `swirl`, the swirl w = a′Ωr of each ring then follows from its
    /// torque, Q_ring = 4πρ r² F (V_c + v) w Δr, and the axial solve is repeated at the new
    /// swirl until w settles. F = F_tip F_hub (Prandtl) with `tip_loss`, else 1.
    fn converge_bemt(&mut self, index: usize, tip_loss: bool, swirl: bool) -> Result<()> {
        let rings = self.grid.radial;
        if self.rotors[index].state.ring_swirl.len() != rings {
            self.rotors[index].state.ring_swirl = vec![0.0; rings];
        }
        if !swirl {
            self.rotors[index].state.ring_swirl.fill(0.0);
            return self.solve_rings(index, tip_loss, false).map(|_| ());
        }
        let scale = self.tip_speed(index);
        // Per ring, the fraction of its swirl update taken and its last update (none after a
        // jump): a ring whose update flips sign (an oscillating fixed point, e.g. in stall)
        // halves its step; one whose updates shrink geometrically jumps to the sequence's limit
        // (Aitken), so that every ring settles in a few passes.
        let mut steps = vec![(1.0 as Real, None::<Real>); rings];
        // Once solved (a pass before, an earlier trim update or time step), each ring's axial
        // root is followed from where it was: a stalled ring with several roots stays on the
        // branch its swirl settles on, and the search is short.
        let solved = self.rotors[index]
            .state
            .ring_velocity
            .iter()
            .any(|v| *v != 0.0);
        for iteration in 0..SWIRL_ITERATIONS {
            let balance = self.solve_rings(index, tip_loss, solved || iteration > 0)?;
            let state = &mut self.rotors[index].state;
            let mut change: Real = 0.0;
            for (ring, w) in state.ring_swirl.iter_mut().enumerate() {
                let update = balance.swirl(ring, state.ring_velocity[ring]) - *w;
                change = change.max(update.abs());
                let (fraction, last) = &mut steps[ring];
                let ratio = last.map(|l| update / l);
                match ratio {
                    Some(q) if q < 0.0 => {
                        *fraction *= 0.5;
                        *w += *fraction * update;
                        *last = Some(update);
                    }
                    Some(q) if q > 0.05 && q < 0.95 => {
                        *w += *fraction * update / (1.0 - q);
                        *last = None;
                    }
                    _ => {
                        *w += *fraction * update;
                        *last = Some(update);
                    }
                }
            }
            // The axial balance solved once more at the settled swirl: v and w then agree to
            // round-off (the drag-free relation to 1e-13).
            if change <= SWIRL_TOLERANCE * scale {
                return self.solve_rings(index, tip_loss, true).map(|_| ());
            }
        }
        Err(Error::diverged(format!(
            "rotor \"{}\": the BEMT swirl did not settle in {SWIRL_ITERATIONS} iterations; run with \"bemt_swirl\": false to see the axial solution",
            self.model.rotors()[index].name()
        )))
    }

    /// Solves every ring's axial balance at the current swirl (see
    /// [`Standalone::converge_bemt`]) and evaluates the rotor there; returns what the swirl
    /// update needs.
    fn solve_rings(&mut self, index: usize, tip_loss: bool, follow: bool) -> Result<RingBalance> {
        let rotor = self.model.rotor(index).expect("in range");
        let disk = self.model.disk(index).expect("in range");
        let rho = self.model.fluid().density;
        let omega = self.model.rotor_state(index).expect("in range").speed;
        let (tip, root, blades) = (rotor.tip_radius(), rotor.root_radius(), rotor.blades());
        let climb = self.rotors[index].climb;
        let per_ring = self.grid.azimuthal;
        let dr = (tip - root) / self.grid.radial as Real;
        let n = disk.frame().normal;
        let radii: Vec<Real> = (0..self.grid.radial)
            .map(|ring| disk.cells()[ring * per_ring].r)
            .collect();
        let name = rotor.name().to_string();
        let loss = |r: Real, sin_phi: Real| {
            if tip_loss {
                let prandtl = TipLoss::Prandtl { tuning: 1.0 };
                prandtl.factor(r, tip, blades, sin_phi)
                    * root_loss_factor(r, root, blades, 1.0, sin_phi)
            } else {
                1.0
            }
        };
        let first_step = BRACKET_START * self.tip_speed(index);
        let previous = follow.then_some(self.rotors[index].state.ring_velocity.as_slice());
        let mut bisection = RingBisection::new(self.grid.radial, climb, first_step, previous);
        while let Some(trial) = bisection.trial() {
            self.rotors[index]
                .state
                .ring_velocity
                .copy_from_slice(trial);
            self.set_velocity(index);
            self.evaluate()?;
            let forces = self.model.cell_forces(index).expect("in range");
            let records = self.model.records(index).expect("in range");
            let gaps: Vec<Real> = (0..radii.len())
                .map(|ring| {
                    let (k, r, v) = (ring * per_ring, radii[ring], trial[ring]);
                    let bet = forces[k].dot(&n) * per_ring as Real;
                    let f = loss(r, records[k].phi.sin());
                    bet - 4.0 * PI * rho * r * momentum(climb, v, f) * dr
                })
                .collect();
            bisection.take(&gaps);
        }
        let velocities = bisection.roots().map_err(|ring| {
            Error::diverged(format!(
                "rotor \"{name}\": no BEMT solution at r = {:.4} m (ring {ring}): the ring's thrust and momentum do not balance for any inflow",
                radii[ring]
            ))
        })?;
        self.rotors[index].state.ring_branch =
            velocities.iter().map(|&v| Branch::of(climb, v)).collect();
        self.rotors[index].state.ring_velocity = velocities;
        self.evaluate()?;
        let disk = self.model.disk(index).expect("in range");
        let forces = self.model.cell_forces(index).expect("in range");
        let records = self.model.records(index).expect("in range");
        let rings = (0..radii.len()).map(|ring| {
            let (k, r) = (ring * per_ring, radii[ring]);
            let torque = -forces[k].dot(&disk.cells()[k].tangential) * r * per_ring as Real;
            let flux = 4.0 * PI * rho * r * r * loss(r, records[k].phi.sin()) * dr;
            (torque, flux, 0.5 * omega * r)
        });
        Ok(RingBalance {
            climb,
            rings: rings.collect(),
        })
    }
}

/// Most swirl iterations of a BEMT convergence.
const SWIRL_ITERATIONS: usize = 100;

/// Largest change of any ring's swirl, in units of the tip speed, at which it has settled.
const SWIRL_TOLERANCE: Real = 1e-13;

/// What a BEMT swirl update needs of each ring at its axial solution: its blade-element
/// torque \[N·m], its angular-momentum factor 4πρ r² F Δr [kg/m] and its largest swirl Ωr/2
/// [m/s].
struct RingBalance {
    climb: Real,
    rings: Vec<(Real, Real, Real)>,
}

impl RingBalance {
    /// The swirl w [m/s] of ring `ring` at induced velocity `v`: Q/(4πρ r² F (V_c + v) Δr),
    /// at most Ωr/2 in size (a′ = 1/2, where
    /// a′(1 − a′) peaks: momentum has no solution beyond, as for a lightly loaded ring in
    /// hover whose drag torque outweighs its through-flow); 0 where no air passes through the
    /// ring (or it passes the wrong way: the vortex-ring and turbulent-wake states, where
    /// momentum gives no swirl).
    fn swirl(&self, ring: usize, v: Real) -> Real {
        let (torque, factor, limit) = self.rings[ring];
        let mass = factor * (self.climb + v);
        if mass > 0.0 && torque.is_finite() {
            (torque / mass).clamp(-limit, limit)
        } else {
            0.0
        }
    }
}

/// Pitt–Peters' apparent mass M Ω (`docs/theory/time.md` eq. 4): the mean and the two harmonics.
const PITT_PETERS_MASS: [Real; 3] = [
    128.0 / (75.0 * PI),
    -16.0 / (45.0 * PI),
    -16.0 / (45.0 * PI),
];

/// The flow parameters of Pitt–Peters' gain matrix L at an inflow state.
struct PittPetersGain {
    /// Total flow ratio v_T = √(μ² + λ²).
    vt: Real,
    /// Mass-flow parameter v_m = (μ² + λ(λ + λ0)) / v_T.
    vm: Real,
    /// Wake skew angle χ = atan(μ/λ) [rad].
    chi: Real,
    tan_half: Real,
    cos_chi: Real,
}

impl PittPetersGain {
    /// At in-plane ratio `mu`, axial ratio `lambda_c` (along −n) and induced ratio `lambda0`.
    fn at(mu: Real, lambda_c: Real, lambda0: Real) -> Self {
        let lambda = lambda_c + lambda0;
        let vt = (mu * mu + lambda * lambda).sqrt().max(1e-9);
        let chi = mu.atan2(lambda);
        PittPetersGain {
            vt,
            vm: ((mu * mu + lambda * (lambda + lambda0)) / vt).max(1e-9),
            chi,
            tan_half: (0.5 * chi).tan(),
            cos_chi: chi.cos(),
        }
    }

    /// L, mapping (CT, C_L, C_M) to (λ0, λ1s, λ1c).
    fn matrix(&self) -> nalgebra::Matrix3<Real> {
        let (skew_t, skew_m) = (
            15.0 * PI / (64.0 * self.vt) * self.tan_half,
            15.0 * PI / (64.0 * self.vm) * self.tan_half,
        );
        let moment = -4.0 / (self.vm * (1.0 + self.cos_chi));
        nalgebra::Matrix3::new(
            1.0 / (2.0 * self.vt),
            0.0,
            skew_m,
            0.0,
            moment,
            0.0,
            skew_t,
            0.0,
            moment * self.cos_chi,
        )
    }
}

/// x + h k, componentwise.
fn offset(x: [Real; 3], k: [Real; 3], h: Real) -> [Real; 3] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

/// The induced velocity at which an annulus in climb `climb` [m/s] leaves momentum theory's
/// valid branch: −V_c/2 in climb (the windmill state's end), 0 otherwise.
fn momentum_limit(climb: Real) -> Real {
    (-0.5 * climb).min(0.0)
}

/// Axial induction a = −v/V_c above which a windmill (a turbine: V_c > 0, v < 0) is in the
/// turbulent-wake state, where Buhl's empirical thrust replaces momentum's.
const BUHL_INDUCTION: Real = 0.4;

/// Momentum's thrust per 4πρ r Δr of an annulus with loss factor `f` at induced velocity `v`
/// (positive along −n) in climb `climb` [m/s] (`docs/theory/inflow-models.md` eqs. 3, 6):
/// f(V_c + v)v on the valid branch — the normal working state and, in climb, the windmill
/// state down to a = −v/V_c = 0.4; beyond it Buhl's (2005) turbulent-wake thrust
/// −(V_c²/4)(8/9 + (4f − 40/9)a + (50/9 − 4f)a²), which meets momentum at a = 0.4 in value
/// and slope. Without climb, below v* = min(−V_c/2, 0) (the vortex-ring region), the
/// empirical continuation f[g(v*) − (v − v*)²], which keeps the balance monotonic and in
/// hover is the upwash mirror −f v² of a ring with negative thrust.
fn momentum(climb: Real, v: Real, f: Real) -> Real {
    if climb > 0.0 && v < -BUHL_INDUCTION * climb {
        let a = -v / climb;
        let ct = 8.0 / 9.0 + (4.0 * f - 40.0 / 9.0) * a + (50.0 / 9.0 - 4.0 * f) * a * a;
        return -0.25 * climb * climb * ct;
    }
    let limit = momentum_limit(climb);
    if v >= limit {
        f * (climb + v) * v
    } else {
        f * ((climb + limit) * limit - (v - limit) * (v - limit))
    }
}

/// Which momentum branch a BEMT ring's solution is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// v ≥ 0: the normal working state (positive thrust).
    Normal,
    /// −0.4 V_c ≤ v < 0 in climb: the windmill state of a turbine (negative thrust, momentum
    /// valid).
    Windmill,
    /// Beyond momentum's valid branch: a turbine's turbulent-wake state (a > 0.4, Buhl's
    /// thrust), or negative thrust with upwash (hover) and the vortex-ring region, on the
    /// empirical continuation.
    Empirical,
}

impl Branch {
    fn of(climb: Real, v: Real) -> Branch {
        if v >= 0.0 {
            Branch::Normal
        } else if climb > 0.0 && v < -BUHL_INDUCTION * climb {
            Branch::Empirical
        } else if v >= momentum_limit(climb) {
            Branch::Windmill
        } else {
            Branch::Empirical
        }
    }
}

fn norm(v: &[Real; 3]) -> Real {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Where one ring's root search stands.
#[derive(Clone, Copy, Debug)]
enum Search {
    /// Waiting for the gap at the lower end `lo`.
    Start,
    /// Growing the bracket from `lo` (up where the gap is positive there, down where it is
    /// negative) until the gap changes sign (`tries` so far).
    Bracketing {
        a: Real,
        g_a: Real,
        step: Real,
        tries: usize,
    },
    /// Narrowing [a, b] by the Illinois variant of false position (`steps` so far; `kept`:
    /// which end the last two steps kept, to halve its gap), every fourth step a bisection.
    Bisecting {
        a: Real,
        g_a: Real,
        b: Real,
        g_b: Real,
        steps: usize,
        kept: Real,
    },
    /// Found.
    Done(Real),
    /// No sign change within the doubling limit.
    Failed,
}

/// The first root of each ring's gap(v) for the induced velocity v ≥ −climb/2 (momentum's
/// valid branch), or the root next to where a ring's root was: bracketed from its start in
/// steps that grow by a quarter from `first_step`, fine enough near the start that a ring
/// whose gap crosses zero more than once (a stalled section) always finds the same root; then
/// narrowed to round-off by false position (Illinois), safeguarded by bisection. All rings
/// advance together, one trial velocity each per step.
struct RingBisection {
    /// Where each ring's search starts.
    lo: Vec<Real>,
    first_step: Real,
    searches: Vec<Search>,
    trial: Vec<Real>,
}

/// The first bracketing step of the BEMT's ring roots, in tip speeds.
const BRACKET_START: Real = 0.005;
/// The growth of the bracketing steps.
const BRACKET_GROWTH: Real = 1.25;

impl RingBisection {
    /// The searches of `rings` rings from momentum's limit, or a step below each ring's
    /// `previous` root.
    fn new(rings: usize, climb: Real, first_step: Real, previous: Option<&[Real]>) -> Self {
        let limit = momentum_limit(climb);
        let lo: Vec<Real> = match previous {
            Some(v) => v.iter().map(|v| (v - first_step).max(limit)).collect(),
            None => vec![limit; rings],
        };
        RingBisection {
            trial: lo.clone(),
            lo,
            first_step,
            searches: vec![Search::Start; rings],
        }
    }

    /// The velocities to evaluate next (finished rings keep their root), or None when every
    /// ring is done.
    fn trial(&self) -> Option<&[Real]> {
        let pending = self
            .searches
            .iter()
            .any(|s| !matches!(s, Search::Done(_) | Search::Failed));
        pending.then_some(self.trial.as_slice())
    }

    /// Takes the gaps at the trial velocities and moves every ring's search on.
    fn take(&mut self, gaps: &[Real]) {
        for (((search, trial), &g), &lo) in self
            .searches
            .iter_mut()
            .zip(&mut self.trial)
            .zip(gaps)
            .zip(&self.lo)
        {
            let v = *trial;
            *search = match *search {
                Search::Start if g == 0.0 => Search::Done(lo),
                Search::Start => {
                    // The gap falls with v: a negative gap at lo has its root below.
                    let step = self.first_step * if g > 0.0 { 1.0 } else { -1.0 };
                    Search::Bracketing {
                        a: lo,
                        g_a: g,
                        step,
                        tries: 0,
                    }
                }
                Search::Bracketing { a, g_a, .. } if g_a.signum() != g.signum() => {
                    Search::Bisecting {
                        a,
                        g_a,
                        b: v,
                        g_b: g,
                        steps: 0,
                        kept: 0.0,
                    }
                }
                Search::Bracketing { tries, .. } if tries > 120 => Search::Failed,
                Search::Bracketing { step, tries, .. } => Search::Bracketing {
                    a: v,
                    g_a: g,
                    step: BRACKET_GROWTH * step,
                    tries: tries + 1,
                },
                Search::Bisecting { .. } if g == 0.0 => Search::Done(v),
                Search::Bisecting {
                    a,
                    g_a,
                    b,
                    g_b,
                    steps,
                    kept,
                } => {
                    // v replaces the end whose gap has its sign; the end kept twice in a row
                    // has its gap halved (Illinois), so that neither end sticks.
                    let (a, g_a, b, g_b, kept) = if g.signum() == g_a.signum() {
                        (v, g, b, if kept > 0.0 { 0.5 * g_b } else { g_b }, 1.0)
                    } else {
                        (a, if kept < 0.0 { 0.5 * g_a } else { g_a }, v, g, -1.0)
                    };
                    Search::Bisecting {
                        a,
                        g_a,
                        b,
                        g_b,
                        steps: steps + 1,
                        kept,
                    }
                }
                done => done,
            };
            // The next trial, or the root where the interval can shrink no further.
            *search = match *search {
                Search::Bisecting { a, b, steps, .. } => {
                    let m = 0.5 * (a + b);
                    if steps >= 200 || m == a || m == b {
                        Search::Done(m)
                    } else {
                        *search
                    }
                }
                other => other,
            };
            *trial = match *search {
                Search::Start => lo,
                Search::Bracketing { step, .. } => lo + step,
                Search::Bisecting {
                    a,
                    g_a,
                    b,
                    g_b,
                    steps,
                    ..
                } => {
                    let secant = b - g_b * (b - a) / (g_b - g_a);
                    let (low, high) = (a.min(b), a.max(b));
                    if steps % 4 == 3 || !(secant > low && secant < high) {
                        0.5 * (a + b)
                    } else {
                        secant
                    }
                }
                Search::Done(root) => root,
                Search::Failed => v,
            };
        }
    }

    /// The roots, or the first ring without one.
    fn roots(&self) -> std::result::Result<Vec<Real>, usize> {
        self.searches
            .iter()
            .enumerate()
            .map(|(ring, s)| match s {
                Search::Done(root) => Ok(*root),
                _ => Err(ring),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The local thrust coefficient dT/(½ρV²·2πr dr) of a turbine's annulus at induction a
    /// (loss factor f) in a wind of 1 m/s, from `momentum`.
    fn turbine_ct(a: Real, f: Real) -> Real {
        -4.0 * momentum(1.0, -a, f)
    }

    #[test]
    fn a_turbine_annulus_follows_momentum_to_a_0_4_and_buhl_beyond_it_smoothly() {
        for f in [1.0, 0.7, 0.3] {
            // Momentum: 4af(1 − a).
            assert!((turbine_ct(0.3, f) - 4.0 * 0.3 * f * 0.7).abs() < 1e-15);
            // Buhl: 8/9 + (4f − 40/9)a + (50/9 − 4f)a², 2 at a = 1 for any f.
            let buhl =
                |a: Real| 8.0 / 9.0 + (4.0 * f - 40.0 / 9.0) * a + (50.0 / 9.0 - 4.0 * f) * a * a;
            assert!((turbine_ct(0.7, f) - buhl(0.7)).abs() < 1e-14, "{f}");
            assert!((turbine_ct(1.0, f) - 2.0).abs() < 1e-14, "{f}");
            // The same value and slope either side of a = 0.4.
            let h = 1e-7;
            let (below, above) = (turbine_ct(0.4 - h, f), turbine_ct(0.4 + h, f));
            assert!(
                (above - below).abs() < 4.0 * h,
                "{f}: jump {}",
                above - below
            );
            let slope = |a: Real| (turbine_ct(a + h, f) - turbine_ct(a - h, f)) / (2.0 * h);
            assert!(
                (slope(0.4 - 2.0 * h) - slope(0.4 + 2.0 * h)).abs() < 1e-5,
                "{f}"
            );
            assert!((slope(0.4 - 2.0 * h) - 0.8 * f).abs() < 1e-5, "{f}");
        }
        assert_eq!(Branch::of(1.0, -0.3), Branch::Windmill);
        assert_eq!(Branch::of(1.0, -0.5), Branch::Empirical);
    }
}
