//! Built-in inflow models for standalone runs (SPEC §11): the velocity at each point of a
//! disk-point grid, fed through the same source code as a CFD host's cells.
//!
//! - `uniform`: momentum theory, λ = λ_c + λ_i with λ_i = CT / (2√(μ² + λ²)) (Glauert),
//!   optionally with the linear longitudinal variation λ_i (1 + tan(χ/2) (r/R) cos ψ_w);
//! - `bemt`: blade-element momentum theory per annulus for axial flight and hover, the BET
//!   thrust of a ring against 4πρrF(V_c + v)v Δr with Prandtl's F, solved by bracketing;
//! - `pitt-peters`: the steady three-state model, (λ0, λ1s, λ1c) = L (CT, C_L, C_M), with the
//!   moments in the wind frame (ψ_w = 0 downstream), iterated to consistency.
//!
//! λ are inflow ratios v/(ΩR), positive for air moving along −n. The standalone runner
//! converges the inflow at the current pitch and trims each rotor with coefficients taken
//! with the inflow re-converged at each trial angle.

use std::f64::consts::{FRAC_2_PI, PI, TAU};

use serde::{Deserialize, Serialize};

use crate::blade::Pitch;
use crate::error::{Error, Result};
use crate::math::{Point3, Real, Vector3};
use crate::model::Model;
use crate::rotor::{Rotor, Selection};
use crate::sources::cell_source;
use crate::trim::{Trim, TrimStatus};

/// An inflow model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InflowModel {
    /// Momentum-theory inflow, optionally with the linear longitudinal variation.
    Uniform { longitudinal: bool },
    /// Annulus blade-element momentum theory (axial flight and hover), with or without
    /// Prandtl's tip loss in the momentum balance.
    Bemt { tip_loss: bool },
    /// Steady Pitt–Peters three-state inflow.
    PittPeters,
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
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct InflowState {
    /// Uniform (and Pitt–Peters mean) induced inflow ratio λ0.
    pub lambda0: Real,
    /// Pitt–Peters sine and cosine harmonics (wind frame); the longitudinal variation's slope.
    pub lambda1s: Real,
    pub lambda1c: Real,
    /// BEMT: induced velocity of each ring [m/s].
    pub ring_velocity: Vec<Real>,
}

/// Per-rotor grid and inflow data.
#[derive(Clone, Debug)]
struct RotorGrid {
    /// First cell of this rotor's grid.
    first: usize,
    /// In-plane free-stream ratio μ and the axial ratio λ_c (along −n).
    mu: Real,
    lambda_c: Real,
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
            return Err(Error::Input(format!(
                "the disk grid needs ≥ 1 ring and ≥ 1 point per ring, got {grid:?}"
            )));
        }
        let freestream = Vector3::from(freestream);
        let (mut centres, mut volumes) = (Vec::new(), Vec::new());
        let mut rotors = Vec::new();
        let mut trims = Vec::new();
        for index in 0..model.rotor_count() {
            let rotor = model.rotor_mut(index).expect("index in range");
            let settings = rotor.trim.settings;
            trims.push(std::mem::replace(
                &mut rotor.trim,
                Trim::new(settings.switched_off()),
            ));
            let first = volumes.len();
            if rotor.thickness <= 0.0 {
                rotor.thickness = 1.0;
            }
            let (root, tip, t) = (rotor.blade.root_radius, rotor.tip_radius(), rotor.thickness);
            let dr = (tip - root) / grid.radial as Real;
            let dpsi = TAU / grid.azimuthal as Real;
            for i in 0..grid.radial {
                let (a, b) = (root + i as Real * dr, root + (i + 1) as Real * dr);
                let r = 0.5 * (a + b);
                for j in 0..grid.azimuthal {
                    let psi = (j as Real + 0.5) * dpsi;
                    let x: Point3 = rotor.frame.centre + rotor.frame.radial(psi) * r;
                    centres.extend([x.x, x.y, x.z]);
                    volumes.push(0.5 * (b * b - a * a) * dpsi * t);
                }
            }
            rotor.selection = Selection::List((first..volumes.len()).collect());
            let omega_r = rotor.omega * tip;
            let n = rotor.frame.normal;
            let in_plane = freestream - n * freestream.dot(&n);
            let psi_downstream = (rotor.frame.sense.sign() * in_plane.dot(&rotor.frame.y_axis))
                .atan2(in_plane.dot(&rotor.frame.x_axis));
            let mu = in_plane.norm() / omega_r;
            if matches!(inflow, InflowModel::Bemt { .. }) && mu > 1e-6 {
                return Err(Error::Input(format!(
                    "rotor \"{}\": the bemt inflow model is for axial flight and hover, but the free stream has an in-plane advance ratio μ = {mu:.4}; use uniform or pitt-peters",
                    rotor.name
                )));
            }
            rotors.push(RotorGrid {
                first,
                mu,
                lambda_c: -freestream.dot(&n) / omega_r,
                psi_downstream,
                state: InflowState {
                    ring_velocity: vec![0.0; grid.radial],
                    ..InflowState::default()
                },
            });
        }
        model.set_cells(&centres, &volumes)?;
        let n = volumes.len();
        Ok(Standalone {
            model,
            inflow,
            freestream,
            grid,
            rotors,
            velocity: vec![0.0; 3 * n],
            source: vec![0.0; 3 * n],
            trims,
            inflow_iterations: 0,
        })
    }

    /// The model (rotor states, records, trim histories).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The inflow state of rotor `index`.
    pub fn inflow_state(&self, index: usize) -> Option<&InflowState> {
        self.rotors.get(index).map(|r| &r.state)
    }

    /// The velocity at every grid point [m/s] and the sources of the last evaluation.
    pub fn fields(&self) -> (&[Real], &[Real]) {
        (&self.velocity, &self.source)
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
                let pitch = self.model.rotors()[index].pitch;
                let current = self.coefficients_at(index, &pitch);
                let next = trim.update(pitch, current, |p| self.coefficients_at(index, p));
                self.model.rotor_mut(index).expect("in range").pitch = next;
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
                let pitch = self.model.rotors()[index].pitch;
                let current = self.coefficients_at(index, &pitch);
                let _ = trim.update(pitch, current, |p| self.coefficients_at(index, p));
                self.model.rotor_mut(index).expect("in range").pitch = pitch;
            }
        }
        self.converge_inflow()?;
        for (index, trim) in trims.iter().enumerate() {
            // The model reports the history; its own trim stays off.
            let rotor = self.model.rotor_mut(index).expect("in range");
            rotor.trim = Trim {
                settings: trim.settings.switched_off(),
                history: trim.history.clone(),
                updates: trim.updates,
                calls: 0,
            };
        }
        self.trims = trims;
        Ok(updates)
    }

    /// CT, CMx, CMy of rotor `index` at pitch `pitch` with its inflow converged there (the
    /// rotor's pitch and inflow are restored afterwards). NaN if the evaluation fails.
    fn coefficients_at(&mut self, index: usize, pitch: &Pitch) -> [Real; 3] {
        let saved_pitch = self.model.rotors()[index].pitch;
        let saved_state = self.rotors[index].state.clone();
        self.model.rotor_mut(index).expect("in range").pitch = *pitch;
        let result = self.converge_rotor(index).map(|()| {
            let l = self.model.rotor_state(index).expect("in range").loads;
            [l.ct, l.cmx, l.cmy]
        });
        self.model.rotor_mut(index).expect("in range").pitch = saved_pitch;
        self.rotors[index].state = saved_state;
        result.unwrap_or([Real::NAN; 3])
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
        let g = &self.rotors[index];
        let rotor = &self.model.rotors()[index];
        let omega_r = rotor.omega * rotor.tip_radius();
        let n = rotor.frame.normal;
        let per_ring = self.grid.azimuthal;
        for (k, cell) in rotor.disk.iter().enumerate() {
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
            let u = self.freestream - n * v;
            let c = g.first + k;
            self.velocity[3 * c..3 * c + 3].copy_from_slice(u.as_slice());
        }
    }

    /// Converges rotor `index`'s inflow at its current pitch.
    fn converge_rotor(&mut self, index: usize) -> Result<()> {
        match self.inflow {
            InflowModel::Bemt { tip_loss } => self.converge_bemt(index, tip_loss),
            InflowModel::Uniform { longitudinal } => {
                self.converge_momentum(index, Some(longitudinal))
            }
            InflowModel::PittPeters => self.converge_momentum(index, None),
        }
    }

    /// Uniform momentum (`Some(longitudinal)`) or Pitt–Peters (`None`) inflow: Newton's method
    /// on x = T(x), where T maps the inflow state to the one the resulting loads imply, with a
    /// finite-difference Jacobian and step halving.
    fn converge_momentum(&mut self, index: usize, uniform: Option<bool>) -> Result<()> {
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
            return Err(Error::Input(format!(
                "rotor \"{}\": the inflow iteration diverged",
                self.model.rotors()[index].name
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
        uniform: Option<bool>,
    ) -> Result<[Real; 3]> {
        let (mu, lambda_c) = (self.rotors[index].mu, self.rotors[index].lambda_c);
        self.set_state(index, x);
        self.evaluate()?;
        let (ct, cl, cm) = self.wind_coefficients(index);
        let lambda = lambda_c + x[0];
        let vt = (mu * mu + lambda * lambda).sqrt().max(1e-9);
        let chi = mu.atan2(lambda);
        let target = match uniform {
            Some(longitudinal) => {
                let l0 = ct / (2.0 * vt);
                [
                    l0,
                    0.0,
                    if longitudinal {
                        l0 * (0.5 * chi).tan()
                    } else {
                        0.0
                    },
                ]
            }
            None => {
                let vm = ((mu * mu + lambda * (lambda + x[0])) / vt).max(1e-9);
                let (tan_half, cos_chi) = ((0.5 * chi).tan(), chi.cos());
                [
                    ct / (2.0 * vt) + 15.0 * PI / (64.0 * vm) * tan_half * cm,
                    -4.0 / (vm * (1.0 + cos_chi)) * cl,
                    15.0 * PI / (64.0 * vt) * tan_half * ct
                        - 4.0 * cos_chi / (vm * (1.0 + cos_chi)) * cm,
                ]
            }
        };
        Ok([target[0] - x[0], target[1] - x[1], target[2] - x[2]])
    }

    fn set_state(&mut self, index: usize, state: [Real; 3]) {
        let s = &mut self.rotors[index].state;
        (s.lambda0, s.lambda1s, s.lambda1c) = (state[0], state[1], state[2]);
    }

    /// CT and the wind-frame moment coefficients C_L = −Σ T r sin ψ_w / (ρA(ΩR)²R) and
    /// C_M = −Σ T r cos ψ_w / (ρA(ΩR)²R) of rotor `index` (positive C_L: more thrust on the
    /// retreating side; positive C_M: more thrust upstream).
    fn wind_coefficients(&self, index: usize) -> (Real, Real, Real) {
        let rotor = &self.model.rotors()[index];
        let state = self.model.rotor_state(index).expect("in range");
        let radius = rotor.tip_radius();
        let q =
            state.loads.density * PI * radius * radius * (rotor.omega * radius).powi(2) * radius;
        let psi_down = self.rotors[index].psi_downstream;
        let (mut cl, mut cm) = (0.0, 0.0);
        for rec in self.model.records(index).expect("in range") {
            let thrust = rotor.blades as Real * rec.dt * rec.area / (TAU * rec.r);
            let psi_w = rec.psi - psi_down;
            cl -= thrust * rec.r * psi_w.sin();
            cm -= thrust * rec.r * psi_w.cos();
        }
        (state.loads.ct, cl / q, cm / q)
    }

    /// BEMT: for each ring, the induced velocity v where the ring's blade-element thrust
    /// equals 4πρ r F (V_c + v) v Δr, bracketed and bisected.
    fn converge_bemt(&mut self, index: usize, tip_loss: bool) -> Result<()> {
        let rotor: &Rotor = &self.model.rotors()[index];
        let fluid = self.model.fluid();
        let rho = fluid.density;
        let climb = self.rotors[index].lambda_c * rotor.omega * rotor.tip_radius();
        let per_ring = self.grid.azimuthal;
        let dr = (rotor.tip_radius() - rotor.blade.root_radius) / self.grid.radial as Real;
        let n = rotor.frame.normal;
        let mut velocities = Vec::with_capacity(self.grid.radial);
        for ring in 0..self.grid.radial {
            let cell = &rotor.disk[ring * per_ring];
            let r = cell.r;
            let gap = |v: Real| {
                let u = self.freestream - n * v;
                let result = cell_source(rotor, &fluid, &rotor.pitch, cell, u, rho, false);
                let bet = result.force.dot(&n) * per_ring as Real;
                let f = if tip_loss {
                    let phi = result.record.phi;
                    let exponent = rotor.blades as Real * (rotor.tip_radius() - r)
                        / (2.0 * r * phi.sin().abs().max(1e-12));
                    FRAC_2_PI * (-exponent).exp().acos()
                } else {
                    1.0
                };
                bet - 4.0 * PI * rho * r * f * (climb + v) * v * dr
            };
            velocities.push(bracketed_root(gap, climb).ok_or_else(|| {
                Error::Input(format!(
                    "rotor \"{}\": no BEMT solution at r = {r:.4} m (ring {ring}): the ring's thrust and momentum do not balance for any inflow",
                    rotor.name
                ))
            })?);
        }
        self.rotors[index].state.ring_velocity = velocities;
        self.evaluate()
    }
}

fn norm(v: &[Real; 3]) -> Real {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The root of `gap(v)` for the induced velocity v ≥ −climb/2 (momentum's valid branch),
/// bracketed by doubling from the start and refined by bisection to round-off.
fn bracketed_root(gap: impl Fn(Real) -> Real, climb: Real) -> Option<Real> {
    let lo = (-0.5 * climb).min(0.0);
    let g_lo = gap(lo);
    if g_lo == 0.0 {
        return Some(lo);
    }
    let mut step = 1.0f64.max(climb.abs());
    let (mut a, mut b) = (lo, lo + step);
    let mut g_a = g_lo;
    let mut g_b = gap(b);
    let mut tries = 0;
    while g_a.signum() == g_b.signum() {
        if tries > 60 {
            return None;
        }
        a = b;
        g_a = g_b;
        step *= 2.0;
        b = lo + step;
        g_b = gap(b);
        tries += 1;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        let g_m = gap(m);
        if g_m.signum() == g_a.signum() {
            a = m;
            g_a = g_m;
        } else {
            b = m;
        }
    }
    Some(0.5 * (a + b))
}
