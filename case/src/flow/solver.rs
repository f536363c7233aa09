//! Incompressible steady flow on a staggered (MAC) rectilinear grid by a projection method
//! marched in pseudo-time (`docs/theory/flow-solver.md`).
//!
//! Velocity components live on the faces normal to them, pressure (divided by ρ) in the cells.
//! Each step: an explicit predictor with a bounded second-order (minmod TVD) convection scheme,
//! second-order diffusion, the rotor force and — implicitly — the rotor's normal-velocity
//! coefficient; then a pressure Poisson equation solved by multigrid-preconditioned conjugate
//! gradients, started from the last step's pressure increment, and the projection onto
//! divergence-free faces. The staggered layout needs no face interpolation of the momentum, so the body force cannot decouple
//! pressure and velocity and the steady answer does not depend on the time step.
//!
//! Boundaries follow the free stream V∞: a side where it enters is a velocity inlet (V∞), a
//! side it leaves is a pressure outlet (p = 0, zero-gradient velocity), a side parallel to it is
//! a slip wall. Without a free stream (hover) every side is open: p = 0, and the flow leaves or
//! is drawn in with the velocity it has inside.

use rayon::prelude::*;

use super::grid::{face_count, face_dims, face_index, face_position, Grid};
use super::poisson::Poisson;
use super::sum::ordered_sum;
use crate::error::{Error, Result};
use vbm::math::{Real, Vector3};

/// What a domain side is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Inlet,
    Outlet,
    Slip,
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowSettings {
    /// Free-stream velocity [m/s] (non-zero).
    pub freestream: [Real; 3],
    /// Kinematic viscosity (molecular plus a constant eddy viscosity) [m²/s].
    pub viscosity: Real,
    /// Courant number of the pseudo-time step.
    pub cfl: Real,
    /// Relative tolerance of the pressure solve.
    pub pressure_tolerance: Real,
    /// Speed scale [m/s] (> 0): the floor of the local Courant speeds and of the residual
    /// normalisation (the free-stream speed; in hover a fraction of the tip speed).
    pub reference_speed: Real,
}

/// The flow field and the solver's state.
pub struct FlowSolver {
    pub grid: Grid,
    /// Face velocities, one array per component: component d has n_d + 1 faces along d.
    pub u: [Vec<Real>; 3],
    /// Kinematic pressure p/ρ per cell [m²/s²].
    pub p: Vec<Real>,
    sides: [[Side; 2]; 3],
    freestream: Vector3,
    settings: FlowSettings,
    /// Local pseudo-time step of each face, per component [s].
    dt: [Vec<Real>; 3],
    /// Scratch: the local pseudo-time step per cell [s].
    cell_dt: Vec<Real>,
    /// The pressure increment of the last step [m²/s²]: the start of the next pressure solve
    /// (a warm start: 18–19 instead of 23–24 CG iterations per hover step).
    increment: Vec<Real>,
    predictor: [Vec<Real>; 3],
    divergence: Vec<Real>,
    poisson: Poisson,
    /// The physical time step the face weights hold, once time-accurate steps began [s].
    uniform_step: Option<Real>,
    /// Scratch of a time step: the face velocities at its start, the first stage's pressure.
    start: [Vec<Real>; 3],
    stage_p: Vec<Real>,
}

/// Per-cell inputs of one step: force per unit mass (3n) and the implicit coefficient of the
/// normal velocity (n, ≤ 0, per unit mass) with its direction (3n unit vectors, 0 elsewhere).
pub struct CellForcing<'a> {
    pub force: &'a [Real],
    pub implicit: &'a [Real],
    pub direction: &'a [Real],
}

/// Size of one step's change, for convergence control.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepResidual {
    /// The momentum residual: RMS over the faces of |Δu|/Δt (the unbalanced acceleration),
    /// times L/U², with L the longest domain side and U the largest face speed.
    pub momentum: Real,
    /// max |∇·u| L/U over the cells after the projection: the continuity residual.
    pub continuity: Real,
    /// Conjugate-gradient iterations of the pressure solve.
    pub pressure_iterations: usize,
}

impl FlowSolver {
    /// A solver on `grid` with the free stream everywhere.
    pub fn new(grid: Grid, settings: FlowSettings) -> Result<Self> {
        let freestream = Vector3::from(settings.freestream);
        if !(settings.reference_speed > 0.0 && settings.reference_speed.is_finite())
            || freestream.iter().any(|v| !v.is_finite())
        {
            return Err(Error::Case(format!(
                "the built-in solver needs a finite free stream and a reference speed > 0; got {:?} and {}",
                settings.freestream, settings.reference_speed
            )));
        }
        let dims = grid.dims();
        let tiny = 1e-12 * freestream.norm();
        let sides = std::array::from_fn(|a| {
            let v = freestream[a];
            if freestream.norm() == 0.0 {
                // Hover: open on every side (p = 0, the flow leaves or is drawn in freely).
                [Side::Outlet; 2]
            } else if v > tiny {
                // Low side (outward normal −e_a), high side (+e_a).
                [Side::Inlet, Side::Outlet]
            } else if v < -tiny {
                [Side::Outlet, Side::Inlet]
            } else {
                [Side::Slip; 2]
            }
        });
        let u = std::array::from_fn(|d| vec![freestream[d]; face_count(dims, d)]);
        let dt = std::array::from_fn(|d| vec![0.0; face_count(dims, d)]);
        let poisson = Poisson::new(&grid, sides);
        let mut solver = FlowSolver {
            poisson,
            predictor: std::array::from_fn(|d| vec![0.0; face_count(dims, d)]),
            divergence: vec![0.0; grid.cell_count()],
            p: vec![0.0; grid.cell_count()],
            cell_dt: vec![0.0; grid.cell_count()],
            increment: vec![0.0; grid.cell_count()],
            grid,
            u,
            sides,
            freestream,
            settings,
            dt,
            uniform_step: None,
            start: std::array::from_fn(|_| Vec::new()),
            stage_p: Vec::new(),
        };
        solver.update_time_steps();
        Ok(solver)
    }

    /// The free stream (the inlet velocity) [m/s].
    pub fn freestream(&self) -> [Real; 3] {
        self.freestream.into()
    }

    /// The fields a restart needs, in order: the face velocities u, v, w [m/s], the kinematic
    /// pressure [m²/s²] and the last pressure increment (the next solve's start). Everything
    /// else the next step derives from them.
    pub fn fields(&self) -> [&[Real]; 5] {
        let [u, v, w] = &self.u;
        [u, v, w, &self.p, &self.increment]
    }

    /// Puts back the fields of [`FlowSolver::fields`] (each the length of this grid's); an
    /// error, changing nothing, if a length differs.
    pub fn set_fields(&mut self, fields: [Vec<Real>; 5]) -> Result<()> {
        let lengths = self.fields().map(<[Real]>::len);
        if let Some(k) = (0..5).find(|&k| fields[k].len() != lengths[k]) {
            return Err(Error::Case(format!(
                "the saved flow field {k} has {} values, but this grid needs {}: restart on the grid of the run that saved it",
                fields[k].len(),
                lengths[k]
            )));
        }
        let [u, v, w, p, increment] = fields;
        self.u = [u, v, w];
        (self.p, self.increment) = (p, increment);
        Ok(())
    }

    /// The speed scale of the time-step floor and the residuals [m/s].
    pub fn reference_speed(&self) -> Real {
        self.settings.reference_speed
    }

    /// The kinematic viscosity (molecular plus eddy) [m²/s].
    pub fn viscosity(&self) -> Real {
        self.settings.viscosity
    }

    /// The local pseudo-time steps: per cell the Courant and diffusion limit
    /// Δt = CFL / (Σ_d |u_d|/h_d + 2ν Σ_d 1/h_d²) (speeds no lower than |V∞|), per face the
    /// smaller of its two cells'; the pressure operator is rebuilt with them as face weights.
    fn update_time_steps(&mut self) {
        let dims = self.grid.dims();
        let [nx, ny, _] = dims;
        let (cfl, nu) = (self.settings.cfl, self.settings.viscosity);
        let floor = self.settings.reference_speed;
        let (axes, u) = (&self.grid.axes, &self.u);
        self.cell_dt
            .par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(c, dt)| {
                let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
                let (mut convective, mut diffusive, mut h_min) = (0.0, 0.0, Real::INFINITY);
                for d in 0..3 {
                    let h = axes[d].width(q[d]);
                    let mut hi = q;
                    hi[d] += 1;
                    let speed = u[d][face_index(dims, d, q)]
                        .abs()
                        .max(u[d][face_index(dims, d, hi)].abs());
                    convective += speed / h;
                    diffusive += 2.0 * nu / (h * h);
                    h_min = h_min.min(h);
                }
                *dt = cfl / (convective.max(floor / h_min) + diffusive);
            });
        let cell_dt = &self.cell_dt;
        for (d, faces) in self.dt.iter_mut().enumerate() {
            faces
                .par_iter_mut()
                .enumerate()
                .with_min_len(1024)
                .for_each(|(f, dt)| {
                    let q = face_position(dims, d, f);
                    let mut lo = q;
                    lo[d] = lo[d].saturating_sub(1);
                    let mut hi = q;
                    hi[d] = hi[d].min(dims[d] - 1);
                    let cell = |p: [usize; 3]| p[0] + nx * (p[1] + ny * p[2]);
                    *dt = cell_dt[cell(lo)].min(cell_dt[cell(hi)]);
                });
        }
        self.poisson.set_weights(&self.dt);
    }

    /// Cell-centre velocities (3n interleaved): the mean of each cell's two faces.
    pub fn cell_velocity(&self, out: &mut [Real]) {
        out.par_chunks_mut(3)
            .enumerate()
            .for_each(|(c, v)| self.centre_velocity(c, v));
    }

    /// Cell-centre velocities of the listed cells (3 per cell, in the list's order).
    pub fn cell_velocity_at(&self, cells: &[usize], out: &mut [Real]) {
        out.par_chunks_mut(3)
            .zip(cells.par_iter())
            .with_min_len(1024)
            .for_each(|(v, &c)| self.centre_velocity(c, v));
    }

    /// The velocity at the centre of cell `c`: the mean of its two faces per component.
    fn centre_velocity(&self, c: usize, v: &mut [Real]) {
        let dims = self.grid.dims();
        let [nx, ny, _] = dims;
        let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
        for (d, comp) in self.u.iter().enumerate() {
            let lo = face_index(dims, d, [i, j, k]);
            let mut hi_q = [i, j, k];
            hi_q[d] += 1;
            v[d] = 0.5 * (comp[lo] + comp[face_index(dims, d, hi_q)]);
        }
    }

    /// The largest Courant number of a step `dt` \[s]: max over the cells of Σ_d |u_d| dt / h_d
    /// (each component's larger face speed).
    pub fn courant(&self, dt: Real) -> Real {
        let dims = self.grid.dims();
        let [nx, ny, _] = dims;
        (0..self.grid.cell_count())
            .into_par_iter()
            .map(|c| {
                let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
                (0..3)
                    .map(|d| {
                        let mut hi = q;
                        hi[d] += 1;
                        let speed = self.u[d][face_index(dims, d, q)]
                            .abs()
                            .max(self.u[d][face_index(dims, d, hi)].abs());
                        speed * dt / self.grid.axes[d].width(q[d])
                    })
                    .sum::<Real>()
            })
            .reduce(|| 0.0, Real::max)
    }

    /// Sets the relative tolerance of the pressure solves (a time-accurate run asks for more
    /// than the steady iteration's).
    pub fn set_pressure_tolerance(&mut self, tolerance: Real) {
        self.settings.pressure_tolerance = tolerance;
    }

    /// Sets the free stream (the inlet velocity) [m/s]: a gust or a change of flight speed in
    /// time. Its direction must keep each axis' sense (the sides stay inlets, outlets or slip
    /// walls).
    pub fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()> {
        let v = Vector3::from(freestream);
        let tiny = 1e-12 * v.norm().max(self.freestream.norm());
        let sense = |x: Real| {
            if x > tiny {
                1
            } else if x < -tiny {
                -1
            } else {
                0
            }
        };
        if v.iter().any(|x| !x.is_finite())
            || (0..3).any(|a| sense(v[a]) != sense(self.freestream[a]))
        {
            return Err(Error::Case(format!(
                "the built-in solver's free stream can change its speed but not the sense of its components (its inlets and outlets): {:?} m/s after {:?}",
                freestream,
                <[Real; 3]>::from(self.freestream)
            )));
        }
        self.freestream = v;
        Ok(())
    }

    /// Projects the current faces onto divergence-free ones at the pressure solves' tolerance
    /// (the start of a time-accurate march from a steady state converged more loosely; the
    /// pressure takes the increment).
    pub fn project_velocity(&mut self, dt: Real) -> Result<()> {
        self.use_uniform_step(dt);
        for d in 0..3 {
            self.predictor[d].clone_from(&self.u[d]);
        }
        self.project()?;
        for d in 0..3 {
            std::mem::swap(&mut self.u[d], &mut self.predictor[d]);
        }
        Ok(())
    }

    /// Face weights of the uniform physical step `dt` (rebuilt only when it changes).
    fn use_uniform_step(&mut self, dt: Real) {
        if self.uniform_step != Some(dt) {
            for faces in &mut self.dt {
                faces.fill(dt);
            }
            self.poisson.set_weights(&self.dt);
            self.uniform_step = Some(dt);
        }
    }

    /// One physical time step of `dt` \[s] with the cell forcing `forcing` held over it
    /// (`docs/theory/flow-solver.md`, time-accurate runs): Heun's method (the second-order
    /// strong-stability-preserving Runge–Kutta scheme), each stage a predictor and a projection
    /// onto divergence-free faces with the same uniform step, u = (uⁿ + u⁽²⁾)/2 and the pressure
    /// of the two stages' mean. The residuals are the step's.
    pub fn time_step(&mut self, dt: Real, forcing: &CellForcing) -> Result<StepResidual> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Case(format!(
                "the time step must be a positive number of seconds, got {dt}"
            )));
        }
        self.use_uniform_step(dt);
        for d in 0..3 {
            self.start[d].clone_from(&self.u[d]);
        }
        let first = self.advance_stage(forcing)?;
        self.stage_p.clone_from(&self.p);
        let second = self.advance_stage(forcing)?;
        let (mut squares, mut faces, mut top_speed) = (0.0, 0, self.settings.reference_speed);
        for d in 0..3 {
            let start = &self.start[d];
            self.u[d]
                .par_iter_mut()
                .zip(start.par_iter())
                .with_min_len(1024)
                .for_each(|(u, u0)| *u = 0.5 * (*u + u0));
            let u = &self.u[d];
            squares += ordered_sum(u.len(), |f| ((u[f] - start[f]) / dt).powi(2));
            faces += u.len();
            top_speed = top_speed.max(u.par_iter().map(|b| b.abs()).reduce(|| 0.0, Real::max));
        }
        self.p
            .par_iter_mut()
            .zip(self.stage_p.par_iter())
            .for_each(|(p, p1)| *p = 0.5 * (*p + p1));
        let mut residual = self.measure(squares, faces, top_speed)?;
        residual.pressure_iterations = first + second;
        Ok(residual)
    }

    /// One predictor and projection with the faces' current steps; the faces take the result.
    /// Returns the pressure solve's iterations.
    fn advance_stage(&mut self, forcing: &CellForcing) -> Result<usize> {
        self.predict_all(forcing);
        self.extrapolate_outlets();
        let iterations = self.project()?;
        for d in 0..3 {
            std::mem::swap(&mut self.u[d], &mut self.predictor[d]);
        }
        Ok(iterations)
    }

    /// Sets each outlet face's predicted velocity to its inner neighbour's predicted one (the
    /// zero-gradient outflow of the same stage); the projection then corrects it by the
    /// pressure increment only, −Δt ∇δp = O(Δt²). The pseudo-time steps take the old inner
    /// value less Δt ∇p: in time that outflow lags a stage and is off by Δt ∇p, and the time
    /// step would be first order.
    fn extrapolate_outlets(&mut self) {
        let dims = self.grid.dims();
        for d in 0..3 {
            for high in [false, true] {
                if self.sides[d][high as usize] != Side::Outlet {
                    continue;
                }
                let (a, b) = ((d + 1) % 3, (d + 2) % 3);
                let fd = face_dims(dims, d);
                for j in 0..fd[b] {
                    for i in 0..fd[a] {
                        let mut q = [0; 3];
                        (q[a], q[b]) = (i, j);
                        q[d] = if high { dims[d] } else { 0 };
                        let mut inner = q;
                        inner[d] = if high { dims[d] - 1 } else { 1 };
                        let f = face_index(dims, d, q);
                        self.predictor[d][f] = self.predictor[d][face_index(dims, d, inner)];
                    }
                }
            }
        }
    }

    /// The predicted velocity of every face into the predictor.
    fn predict_all(&mut self, forcing: &CellForcing) {
        for d in 0..3 {
            let mut predictor = std::mem::take(&mut self.predictor[d]);
            predictor
                .par_iter_mut()
                .enumerate()
                .with_min_len(1024)
                .for_each(|(f, out)| {
                    *out = self.predict(d, f, forcing);
                });
            self.predictor[d] = predictor;
        }
    }

    /// One pseudo-time step with the given cell forcing.
    pub fn step(&mut self, forcing: &CellForcing) -> Result<StepResidual> {
        self.uniform_step = None;
        self.update_time_steps();
        self.predict_all(forcing);
        let iterations = self.project()?;
        // Residuals and the update.
        let (mut squares, mut faces, mut top_speed) = (0.0, 0, self.settings.reference_speed);
        for d in 0..3 {
            let (u, next, dt) = (&self.u[d], &self.predictor[d], &self.dt[d]);
            let sum = ordered_sum(u.len(), |f| ((u[f] - next[f]) / dt[f]).powi(2));
            let fastest = next.par_iter().map(|b| b.abs()).reduce(|| 0.0, Real::max);
            squares += sum;
            faces += self.u[d].len();
            top_speed = top_speed.max(fastest);
            std::mem::swap(&mut self.u[d], &mut self.predictor[d]);
        }
        let mut residual = self.measure(squares, faces, top_speed)?;
        residual.pressure_iterations = iterations;
        Ok(residual)
    }

    /// The residuals of a step whose velocity change summed `squares` (Σ (Δu/Δt)² over
    /// `faces` faces) with `top_speed` the largest face speed; an error if it diverged.
    fn measure(&mut self, squares: Real, faces: usize, top_speed: Real) -> Result<StepResidual> {
        let momentum = (squares / faces as Real).sqrt();
        if !momentum.is_finite()
            || self.u.iter().any(|c| {
                c.iter()
                    .any(|v| !v.is_finite() || v.abs() > 1e3 * self.settings.reference_speed)
            })
        {
            return Err(Error::Diverged(format!(
                "the flow solution diverged (velocity change {momentum}); lower the CFL number or refine the grid"
            )));
        }
        self.divergence_of_u();
        let length = self
            .grid
            .axes
            .iter()
            .map(|a| a.faces[a.cells()] - a.faces[0])
            .fold(0.0, Real::max);
        let continuity = self
            .divergence
            .iter()
            .fold(0.0, |m: Real, v| m.max(v.abs()))
            * length
            / top_speed;
        Ok(StepResidual {
            momentum: momentum * length / (top_speed * top_speed),
            continuity,
            pressure_iterations: 0,
        })
    }

    /// The predicted velocity of face `f` of component `d`.
    fn predict(&self, d: usize, f: usize, forcing: &CellForcing) -> Real {
        let dims = self.grid.dims();
        let q = face_position(dims, d, f);
        if stencil_inside(dims, d, q) {
            self.predict_interior(d, f, q, forcing)
        } else {
            self.predict_general(d, f, q, forcing)
        }
    }

    /// [`FlowSolver::predict`] for any face at lattice position `q`, boundaries included.
    fn predict_general(&self, d: usize, f: usize, q: [usize; 3], forcing: &CellForcing) -> Real {
        let dims = self.grid.dims();
        let n_d = dims[d];
        let value = self.u[d][f];
        // Boundary faces normal to the domain sides.
        if q[d] == 0 || q[d] == n_d {
            let side = self.sides[d][(q[d] == n_d) as usize];
            return match side {
                Side::Inlet => self.freestream[d],
                Side::Slip => 0.0,
                Side::Outlet => {
                    let mut inner = q;
                    if q[d] == 0 {
                        inner[d] = 1
                    } else {
                        inner[d] = n_d - 1
                    }
                    let gradient = self.pressure_gradient(&self.p, d, f).unwrap_or(0.0);
                    self.u[d][face_index(dims, d, inner)] - self.dt[d][f] * gradient
                }
            };
        }
        let nu = self.settings.viscosity;
        let mut conv = 0.0;
        let mut diff = 0.0;
        for e in 0..3 {
            let (len, step_minus, step_plus) = self.cv_metrics(d, e, q);
            let flux = |plus: bool| {
                let mut base = q;
                if !plus {
                    // The minus face of this CV is the plus face of the neighbour along e.
                    if e == d {
                        base[e] -= 1;
                    } else if base[e] == 0 {
                        return self.boundary_flux(d, e, q, false);
                    } else {
                        base[e] -= 1;
                    }
                } else if e != d && base[e] + 1 == dims[e] {
                    return self.boundary_flux(d, e, q, true);
                }
                let advecting = self.advecting(d, e, base);
                let phi = |m: i64| self.value(d, e, base, m);
                let transported = tvd(advecting, phi(-1), phi(0), phi(1), phi(2));
                advecting * transported
            };
            conv += (flux(true) - flux(false)) / len;
            let at = |m: i64| self.value(d, e, q, m);
            diff += ((at(1) - at(0)) / step_plus - (at(0) - at(-1)) / step_minus) / len;
        }
        // Forcing at the face: the mean of the two cells it separates.
        let mut lo = q;
        lo[d] -= 1;
        let (ca, cb) = (
            self.grid.cell(lo[0], lo[1], lo[2]),
            self.grid.cell(q[0], q[1], q[2]),
        );
        let force = 0.5 * (forcing.force[3 * ca + d] + forcing.force[3 * cb + d]);
        let a = 0.5
            * (forcing.implicit[ca] * forcing.direction[3 * ca + d].powi(2)
                + forcing.implicit[cb] * forcing.direction[3 * cb + d].powi(2));
        let dt = self.dt[d][f];
        let gradient = self.pressure_gradient(&self.p, d, f).unwrap_or(0.0);
        (value + dt * (-conv + nu * diff + force - gradient - a * value)) / (1.0 - dt * a)
    }

    /// [`FlowSolver::predict`] for a face whose whole stencil (two faces either way along
    /// every axis) lies inside the domain: the same arithmetic with neighbours found by
    /// strides instead of lattice positions and boundary checks (most faces are interior).
    #[inline(always)]
    fn predict_interior(&self, d: usize, f: usize, q: [usize; 3], forcing: &CellForcing) -> Real {
        let dims = self.grid.dims();
        let strides = |c: usize| {
            let n = face_dims(dims, c);
            [1, n[0], n[0] * n[1]]
        };
        let u = &self.u[d];
        let s = strides(d);
        let value = u[f];
        let nu = self.settings.viscosity;
        let mut conv = 0.0;
        let mut diff = 0.0;
        for e in 0..3 {
            let (len, step_minus, step_plus) = self.cv_metrics(d, e, q);
            let se = s[e];
            let (advecting_plus, advecting_minus) = if e == d {
                (0.5 * (u[f] + u[f + se]), 0.5 * (u[f - se] + u[f]))
            } else {
                let w = &self.u[e];
                let t = strides(e);
                let g = face_index(dims, e, q);
                (
                    0.5 * (w[g + t[e] - t[d]] + w[g + t[e]]),
                    0.5 * (w[g - t[d]] + w[g]),
                )
            };
            let (m2, m1, p1, p2) = (u[f - 2 * se], u[f - se], u[f + se], u[f + 2 * se]);
            let flux_plus = advecting_plus * tvd(advecting_plus, m1, value, p1, p2);
            let flux_minus = advecting_minus * tvd(advecting_minus, m2, m1, value, p1);
            conv += (flux_plus - flux_minus) / len;
            diff += ((p1 - value) / step_plus - (value - m1) / step_minus) / len;
        }
        let cb = self.grid.cell(q[0], q[1], q[2]);
        let ca = cb - [1, dims[0], dims[0] * dims[1]][d];
        let force = 0.5 * (forcing.force[3 * ca + d] + forcing.force[3 * cb + d]);
        let a = 0.5
            * (forcing.implicit[ca] * forcing.direction[3 * ca + d].powi(2)
                + forcing.implicit[cb] * forcing.direction[3 * cb + d].powi(2));
        let dt = self.dt[d][f];
        let axis = &self.grid.axes[d];
        let gradient = (self.p[cb] - self.p[ca]) / (axis.centre(q[d]) - axis.centre(q[d] - 1));
        (value + dt * (-conv + nu * diff + force - gradient - a * value)) / (1.0 - dt * a)
    }

    #[inline(always)]
    /// Flux of component d through a CV face on a tangential domain side (e ≠ d).
    fn boundary_flux(&self, d: usize, e: usize, q: [usize; 3], plus: bool) -> Real {
        match self.sides[e][plus as usize] {
            Side::Slip => 0.0,
            Side::Inlet => self.freestream[e] * self.freestream[d],
            Side::Outlet => {
                // The normal velocity on the boundary face, the transported value from inside.
                let dims = self.grid.dims();
                let mut a = q;
                a[e] = if plus { dims[e] } else { 0 };
                let b = a;
                a[d] -= 1;
                let advecting =
                    0.5 * (self.u[e][face_index(dims, e, a)] + self.u[e][face_index(dims, e, b)]);
                advecting * self.u[d][face_index(dims, d, q)]
            }
        }
    }

    #[inline(always)]
    /// CV length along e, and the spacings to the previous and next lattice point.
    fn cv_metrics(&self, d: usize, e: usize, q: [usize; 3]) -> (Real, Real, Real) {
        let axis = &self.grid.axes[e];
        let n = axis.cells();
        if e == d {
            let i = q[e];
            let len = axis.centre(i) - axis.centre(i - 1);
            (len, axis.width(i - 1), axis.width(i))
        } else {
            let i = q[e];
            let len = axis.width(i);
            let minus = if i > 0 {
                axis.centre(i) - axis.centre(i - 1)
            } else {
                axis.width(i)
            };
            let plus = if i + 1 < n {
                axis.centre(i + 1) - axis.centre(i)
            } else {
                axis.width(i)
            };
            (len, minus, plus)
        }
    }

    #[inline(always)]
    /// The advecting velocity (component e) at the plus face along e of the CV of component d
    /// at lattice position `q`.
    fn advecting(&self, d: usize, e: usize, q: [usize; 3]) -> Real {
        let dims = self.grid.dims();
        if e == d {
            let mut next = q;
            next[d] += 1;
            0.5 * (self.u[d][face_index(dims, d, q)] + self.u[d][face_index(dims, d, next)])
        } else {
            // u_e at e-face q_e + 1 of the cells q_d − 1 and q_d along d.
            let mut a = q;
            a[e] += 1;
            let b = a;
            a[d] -= 1;
            0.5 * (self.u[e][face_index(dims, e, a)] + self.u[e][face_index(dims, e, b)])
        }
    }

    #[inline(always)]
    /// Component d at lattice position q shifted by m along e, with boundary ghosts.
    fn value(&self, d: usize, e: usize, q: [usize; 3], m: i64) -> Real {
        let dims = self.grid.dims();
        let extent = if e == d { dims[e] + 1 } else { dims[e] } as i64;
        let at = q[e] as i64 + m;
        let mut p = q;
        if at < 0 || at >= extent {
            let side = self.sides[e][(at >= extent) as usize];
            if e != d && side == Side::Inlet {
                return self.freestream[d];
            }
            p[e] = at.clamp(0, extent - 1) as usize;
        } else {
            p[e] = at as usize;
        }
        self.u[d][face_index(dims, d, p)]
    }

    /// Solves for the pressure increment δp that makes the predicted faces divergence-free
    /// (L δp = −∇·u* with the Δt-weighted operator), and corrects pressure and faces.
    fn project(&mut self) -> Result<usize> {
        // Right-hand side: −(divergence of the predictor), per cell (times volume).
        let mut rhs = std::mem::take(&mut self.divergence);
        rhs.par_iter_mut().enumerate().for_each(|(c, r)| {
            *r = -self.cell_divergence(&self.predictor, c);
        });
        let limit = 400;
        let iterations = self
            .poisson
            .solve(
                &rhs,
                &mut self.increment,
                self.settings.pressure_tolerance,
                limit,
            )
            .filter(|_| self.increment.iter().all(|v| v.is_finite()));
        self.divergence = rhs;
        let iterations = iterations.ok_or_else(|| {
            Error::Diverged("the pressure solve did not converge; lower the CFL number".into())
        })?;
        // p += δp, and the correction of interior and outlet faces by −Δt ∇δp.
        self.p
            .par_iter_mut()
            .zip(self.increment.par_iter())
            .for_each(|(p, dp)| *p += dp);
        for d in 0..3 {
            let mut predictor = std::mem::take(&mut self.predictor[d]);
            let dt = &self.dt[d];
            predictor.par_iter_mut().enumerate().for_each(|(f, u)| {
                if let Some(gradient) = self.pressure_gradient(&self.increment, d, f) {
                    *u -= dt[f] * gradient;
                }
            });
            self.predictor[d] = predictor;
        }
        Ok(iterations)
    }

    #[inline(always)]
    /// ∂p/∂x_d at face f of component d for the cell field `p`, with p = 0 outside outlets;
    /// None on inlet and slip faces (their velocity is fixed).
    fn pressure_gradient(&self, p: &[Real], d: usize, f: usize) -> Option<Real> {
        let dims = self.grid.dims();
        let q = face_position(dims, d, f);
        let axis = &self.grid.axes[d];
        let nd = dims[d];
        let cell = |q: [usize; 3]| self.grid.cell(q[0], q[1], q[2]);
        if q[d] == 0 || q[d] == nd {
            let high = q[d] == nd;
            if self.sides[d][high as usize] != Side::Outlet {
                return None;
            }
            return Some(if high {
                let mut inner = q;
                inner[d] = nd - 1;
                -p[cell(inner)] / (0.5 * axis.width(nd - 1))
            } else {
                p[cell(q)] / (0.5 * axis.width(0))
            });
        }
        let mut lo = q;
        lo[d] -= 1;
        Some((p[cell(q)] - p[cell(lo)]) / (axis.centre(q[d]) - axis.centre(q[d] - 1)))
    }

    /// Net outflow Σ A u (outward) of cell c through its faces, for face velocities `u`.
    fn cell_divergence(&self, u: &[Vec<Real>; 3], c: usize) -> Real {
        let dims = self.grid.dims();
        let [nx, ny, _] = dims;
        let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
        let mut total = 0.0;
        for d in 0..3 {
            let (e1, e2) = ((d + 1) % 3, (d + 2) % 3);
            let area = self.grid.axes[e1].width(q[e1]) * self.grid.axes[e2].width(q[e2]);
            let mut hi = q;
            hi[d] += 1;
            total += area * (u[d][face_index(dims, d, hi)] - u[d][face_index(dims, d, q)]);
        }
        total
    }

    fn divergence_of_u(&mut self) {
        let mut div = std::mem::take(&mut self.divergence);
        div.par_iter_mut().enumerate().for_each(|(c, v)| {
            let vol = {
                let dims = self.grid.dims();
                let [nx, ny, _] = dims;
                let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
                (0..3)
                    .map(|a| self.grid.axes[a].width(q[a]))
                    .product::<Real>()
            };
            *v = self.cell_divergence(&self.u, c) / vol;
        });
        self.divergence = div;
    }
}

/// True if the predictor's stencil of the `d`-face at `q` (two faces either way along every
/// axis) lies inside the domain.
#[inline(always)]
fn stencil_inside(dims: [usize; 3], d: usize, q: [usize; 3]) -> bool {
    (0..3).all(|e| {
        let extent = if e == d { dims[e] + 1 } else { dims[e] };
        q[e] >= 2 && q[e] + 3 <= extent
    })
}

/// Minmod-limited upwind value at a face with advecting velocity `f` between φ0 (upwind side
/// when f ≥ 0) and φ1, with the next values φm1 (behind φ0) and φ2 (beyond φ1).
#[inline]
fn tvd(f: Real, phi_m1: Real, phi_0: Real, phi_1: Real, phi_2: Real) -> Real {
    let limited = |upwind: Real, far: Real, down: Real| {
        let back = upwind - far;
        let ahead = down - upwind;
        if back * ahead <= 0.0 {
            upwind
        } else {
            let psi = (ahead / back).min(1.0);
            upwind + 0.5 * psi * back
        }
    };
    if f >= 0.0 {
        limited(phi_0, phi_m1, phi_1)
    } else {
        limited(phi_1, phi_2, phi_0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::grid::Axis;

    const AMPLITUDE: Real = 1.0;

    /// A Taylor–Green vortex in the x–y plane of a unit box with slip walls on its four x and
    /// y sides (the free stream runs along z, through an inlet and an outlet):
    /// u = sin πx cos πy, v = −cos πx sin πy decays as e^(−2π²νt). Stepped to t = 0.2 s with
    /// time steps of 20, 10 and 5 ms on a 24² × 2 grid, returned as the face velocities of each.
    fn taylor_green(steps: &[usize]) -> Vec<[Vec<Real>; 3]> {
        let axis = |n: usize| Axis {
            faces: (0..=n).map(|i| i as Real / n as Real).collect(),
        };
        let settings = FlowSettings {
            freestream: [0.0, 0.0, 0.5],
            viscosity: 0.01,
            cfl: 0.5,
            pressure_tolerance: 1e-12,
            reference_speed: 1.0,
        };
        steps
            .iter()
            .map(|&count| {
                let grid = Grid {
                    axes: [axis(24), axis(24), axis(2)],
                };
                let mut solver = FlowSolver::new(grid, settings).unwrap();
                let dims = solver.grid.dims();
                let pi = std::f64::consts::PI;
                for d in 0..2 {
                    for f in 0..solver.u[d].len() {
                        let q = face_position(dims, d, f);
                        let at = |a: usize| {
                            let axis = &solver.grid.axes[a];
                            if a == d {
                                axis.faces[q[a]]
                            } else {
                                axis.centre(q[a])
                            }
                        };
                        let (x, y) = (at(0), at(1));
                        solver.u[d][f] = if d == 0 {
                            AMPLITUDE * (pi * x).sin() * (pi * y).cos()
                        } else {
                            -AMPLITUDE * (pi * x).cos() * (pi * y).sin()
                        };
                    }
                }
                let n = solver.grid.cell_count();
                let (force, implicit, direction) =
                    (vec![0.0; 3 * n], vec![0.0; n], vec![0.0; 3 * n]);
                let forcing = CellForcing {
                    force: &force,
                    implicit: &implicit,
                    direction: &direction,
                };
                let dt = 0.2 / count as Real;
                for _ in 0..count {
                    let r = solver.time_step(dt, &forcing).unwrap();
                    assert!(r.continuity < 1e-9, "divergence {}", r.continuity);
                }
                solver.u.clone()
            })
            .collect()
    }

    /// The time step is second order: the differences between the solutions at dt, dt/2 and
    /// dt/4 (the same grid, so its spatial error cancels) fall by 4 per halving, and the
    /// vortex decays at the viscous rate (to the grid's accuracy). With the outflow taken from
    /// the old inner face less Δt ∇p (as the pseudo-time steps do) the order is 0.96.
    #[test]
    fn time_steps_are_second_order_on_a_decaying_taylor_green_vortex() {
        let u = taylor_green(&[10, 20, 40]);
        let difference = |a: &[Vec<Real>; 3], b: &[Vec<Real>; 3]| {
            (0..2)
                .flat_map(|d| a[d].iter().zip(&b[d]).map(|(x, y)| (x - y).abs()))
                .fold(0.0, Real::max)
        };
        let (coarse, fine) = (difference(&u[0], &u[1]), difference(&u[1], &u[2]));
        let order = (coarse / fine).log2();
        println!("differences {coarse:.3e}, {fine:.3e}: order {order:.3}");
        assert!((1.8..2.3).contains(&order), "order {order}");
        // The amplitude: the largest |u| against e^(−2π²ν t), ν = 0.01, t = 0.2 s.
        let peak = u[2][0].iter().fold(0.0, |m: Real, v| m.max(v.abs()));
        let exact = (-2.0 * std::f64::consts::PI.powi(2) * 0.01 * 0.2).exp();
        // 1.4 % low: 24 cells across the vortex, and the inlet's air along z has no swirl.
        assert!((peak / exact - 1.0).abs() < 0.02, "{peak} vs {exact}");
    }

    /// The interior fast path is the general predictor with strides: on every face where it
    /// applies, both give bitwise the same value, on a stretched grid with a swirling field,
    /// a pressure field, forcing and the implicit term.
    #[test]
    fn interior_predictor_equals_the_general_one_bitwise() {
        let axis = |n: usize, lo: Real| Axis {
            faces: (0..=n)
                .map(|i| lo + i as Real * 0.1 + 0.004 * (i * i) as Real)
                .collect(),
        };
        let grid = Grid {
            axes: [axis(9, -0.5), axis(8, -0.4), axis(10, -0.6)],
        };
        let settings = FlowSettings {
            freestream: [1.0, 0.2, -0.3],
            viscosity: 1e-3,
            cfl: 0.5,
            pressure_tolerance: 1e-6,
            reference_speed: 1.0,
        };
        let mut solver = FlowSolver::new(grid, settings).unwrap();
        for d in 0..3 {
            for (f, v) in solver.u[d].iter_mut().enumerate() {
                *v = (0.37 * f as Real + d as Real).sin() + 0.3 * (1.3 * f as Real).cos();
            }
        }
        let n = solver.grid.cell_count();
        for (c, p) in solver.p.iter_mut().enumerate() {
            *p = 0.2 * (0.11 * c as Real).cos();
        }
        solver.update_time_steps();
        let force: Vec<Real> = (0..3 * n).map(|k| (0.7 * k as Real).sin()).collect();
        let implicit: Vec<Real> = (0..n).map(|c| -0.5 * (c % 3) as Real).collect();
        let direction: Vec<Real> = (0..3 * n).map(|k| [0.6, 0.0, 0.8][k % 3]).collect();
        let forcing = CellForcing {
            force: &force,
            implicit: &implicit,
            direction: &direction,
        };
        let dims = solver.grid.dims();
        let mut interior = 0;
        for d in 0..3 {
            for f in 0..solver.u[d].len() {
                let q = face_position(dims, d, f);
                if stencil_inside(dims, d, q) {
                    interior += 1;
                    let fast = solver.predict_interior(d, f, q, &forcing);
                    let general = solver.predict_general(d, f, q, &forcing);
                    assert_eq!(fast.to_bits(), general.to_bits(), "d {d}, face {q:?}");
                }
            }
        }
        // 3 components, (extent − 4) interior positions per axis.
        assert_eq!(interior, 6 * 4 * 6 + 5 * 5 * 6 + 5 * 4 * 7);
    }
}
