//! Trim and computed flapping (`docs/theory/trim.md`, `docs/theory/flapping.md`): one controller drives the collective (or the
//! rotor speed) and the cyclic pitch to targets — CT, thrust, torque or power, then CMx, CMy
//! or β1c, β1s — and, for a hinged or gimballed rotor, the flapping angles to the solution of
//! the flap equation, by relaxed Newton steps on all of them at once.
//!
//! One update: the outputs g(x) at the current controls x (the active ones of θ0, θ1c, θ1s,
//! β0, β1c, β1s, Ω), the Jacobian by central differences ±δ on each active control (±δΩ on
//! the rotor speed, whose column is per unit of relative change), the step Δx from
//! J Δx = target − g(x) (a Levenberg–Marquardt step where J is singular or ill-conditioned),
//! limited to `max_step` (a quarter of Ω for the speed), then x ← x + ωΔx clamped to the
//! limits. The outputs are [first target, CMx or β1c, CMy or β1s, r0, r1c, r1s], r the flap
//! equation's residuals in units of ρπR²(ΩR)²R/N_b (target 0) — see [`outputs`]; a thrust,
//! torque or power target counts in units of its coefficient at the configured speed, so
//! that one tolerance serves all. The output function is whatever the caller freezes: a CFD
//! host's velocity field, or a built-in inflow model re-converged at each trial. No NaN ever
//! leaves an update: a non-finite output keeps the controls and reports the failure.
//!
//! Why one joint Newton rather than flapping solved inside each trim evaluation: the joint
//! step costs 1 + 2·(unknowns) ≤ 13 evaluations per update, the nested one (1 + 2k) times a
//! converged flap solve (~20–30 evaluations); both converge to the same fixed point, and the
//! joint Jacobian carries the pitch–flap coupling (δ3, the flap response to cyclic) that the
//! nested one approximates by re-solving.

use serde::{Deserialize, Serialize};

use crate::physics::flap::FLAP_LIMIT;
use crate::physics::loads::RotorLoads;
use crate::physics::motion::{Controls, SPEED};
use crate::rotor::{FirstTarget, FlapModel, TargetKind, TrimMode, TrimSettings};
use crate::util::math::Real;

/// Outcome of the latest update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrimStatus {
    /// No update yet (or no trim).
    #[default]
    Idle,
    /// A Newton step was taken; the residual is above the tolerance.
    Converging,
    /// The residual is below the tolerance.
    Converged,
    /// The Jacobian was singular or ill-conditioned: a damped step was taken.
    Damped,
    /// The step or the angles hit their limits.
    Limited,
    /// The coefficients were not finite: the angles were kept.
    Failed,
}

/// The controller's outputs of one evaluation: [first target (CT, or thrust, torque or power
/// over `first_scale`), CMx or β1c, CMy or β1s, r0, r1c, r1s] (the rows it drives to their
/// targets), then CT, CMx and CMy (for the history).
pub type Outputs = [Real; 9];

/// The controller's outputs from a rotor's `loads` (which carry the flapping they were
/// evaluated at and the flap equation's residuals).
pub fn outputs(settings: &TrimSettings, loads: &RotorLoads) -> Outputs {
    let [r0, r1c, r1s] = loads.flap_residual;
    let (second, third) = match settings.targets {
        TargetKind::Moments => (loads.cmx, loads.cmy),
        TargetKind::Flapping => (
            loads.flapping.cos_deg.to_radians(),
            loads.flapping.sin_deg.to_radians(),
        ),
    };
    let first = match settings.first {
        FirstTarget::Ct => loads.ct,
        FirstTarget::Thrust => loads.thrust / settings.first_scale,
        FirstTarget::Torque => loads.torque / settings.first_scale,
        FirstTarget::Power => loads.power / settings.first_scale,
    };
    let (ct, cmx, cmy) = (loads.ct, loads.cmx, loads.cmy);
    [first, second, third, r0, r1c, r1s, ct, cmx, cmy]
}

/// One line of the trim history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrimRecord {
    /// Update number (1-based).
    pub iteration: u32,
    /// Collective after the update \[deg].
    pub collective_deg: Real,
    /// Cosine cyclic after the update \[deg].
    pub cyclic_cos_deg: Real,
    /// Sine cyclic after the update \[deg].
    pub cyclic_sin_deg: Real,
    /// CT at the angles before the update.
    pub ct: Real,
    /// CMx at the angles before the update.
    pub cmx: Real,
    /// CMy at the angles before the update.
    pub cmy: Real,
    /// Coning β0 after the update \[deg].
    pub coning_deg: Real,
    /// Longitudinal flapping β1c after the update \[deg].
    pub flap_cos_deg: Real,
    /// Lateral flapping β1s after the update \[deg].
    pub flap_sin_deg: Real,
    /// Rotor speed after the update [rev/min].
    pub rpm: Real,
    /// L2 norm of target − coefficients, before the update.
    pub residual: Real,
    /// L2 norm of the flap equation's residuals (units of ρπR²(ΩR)²R/N_b), before the update.
    pub flap_residual: Real,
    /// The trim's status after the update.
    pub status: TrimStatus,
}

/// A rotor's trim controller: settings, history and the call counter.
#[derive(Clone, Debug, PartialEq)]
pub struct Trim {
    /// Mode, targets, limits and step control.
    pub settings: TrimSettings,
    /// The updates, oldest first: the latest `HISTORY_LIMIT` once [`Trim::keep_latest`] has
    /// run (the model runs it after every call, so that a run of days does not grow without
    /// bound).
    pub history: Vec<TrimRecord>,
    /// Updates made since the start.
    pub updates: u64,
    /// Source evaluations since the start.
    pub calls: u64,
}

impl TrimStatus {
    /// True if the controller has nothing left to do: no update yet (or no trim), or converged.
    pub fn is_settled(self) -> bool {
        matches!(self, TrimStatus::Idle | TrimStatus::Converged)
    }
}

/// Most trim updates kept in the history.
pub const HISTORY_LIMIT: usize = 10_000;

/// Condition number above which the Jacobian counts as ill-conditioned.
const MAX_CONDITION: Real = 1e10;

/// Largest change of the rotor speed in one update, as a fraction of it.
const MAX_SPEED_STEP: Real = 0.25;

impl Trim {
    /// A controller with no history.
    pub fn new(settings: TrimSettings) -> Self {
        Trim {
            settings,
            history: Vec::new(),
            updates: 0,
            calls: 0,
        }
    }

    /// True if the controller moves anything (trim on, or flapping computed).
    pub fn is_active(&self) -> bool {
        self.settings.mode != TrimMode::None || self.settings.flap != FlapModel::Prescribed
    }

    /// Counts one source evaluation; true if an update is due before it.
    pub fn due(&mut self) -> bool {
        self.calls += 1;
        self.is_active() && self.calls % u64::from(self.settings.update_frequency.max(1)) == 0
    }

    /// True if [`Trim::due`] will be true at the next count: the coming evaluation can carry
    /// the update's tangents.
    pub fn due_next(&self) -> bool {
        self.is_active() && (self.calls + 1) % u64::from(self.settings.update_frequency.max(1)) == 0
    }

    /// Appends an update to the history.
    fn record(&mut self, record: TrimRecord) {
        self.updates += 1;
        self.history.push(record);
    }

    /// Drops the oldest updates beyond `HISTORY_LIMIT` from the history.
    pub fn keep_latest(&mut self) {
        let excess = self.history.len().saturating_sub(HISTORY_LIMIT);
        if excess > 0 {
            self.history.drain(..excess);
        }
    }

    /// The latest residual and status (Idle, residual 0 before any update).
    pub fn latest(&self) -> (Real, TrimStatus) {
        self.history
            .last()
            .map_or((0.0, TrimStatus::Idle), |r| (r.residual, r.status))
    }

    /// One update from `controls`, where the outputs are `current` and `outputs(c)` gives them
    /// at other controls (for the Jacobian); `derivative(column)` gives ∂outputs/∂x_column
    /// where it is known (the pitch angles' columns from the evaluation's tangents), else
    /// `None` and that column is taken by central differences. Returns the new controls (the
    /// same if the update failed) and records the update.
    pub fn update(
        &mut self,
        controls: Controls,
        current: Outputs,
        derivative: impl FnMut(usize) -> Option<Outputs>,
        outputs: impl FnMut(&Controls) -> Outputs,
    ) -> Controls {
        let s = self.settings;
        let active = unknowns(&s);
        let goal = |row: usize| match row {
            0 => s.target[0] / s.first_scale,
            1 | 2 => s.target[row],
            _ => 0.0,
        };
        let residuals: Vec<Real> = active
            .iter()
            .map(|u| goal(u.row) - current[u.row])
            .collect();
        // The trim rows' and the flap rows' norms.
        let norm = |flap: bool| {
            let rows = active
                .iter()
                .zip(&residuals)
                .filter(|(u, _)| (u.row >= 3) == flap);
            rows.map(|(_, r)| r * r).sum::<Real>().sqrt()
        };
        let (residual, flap_residual) = (norm(false), norm(true));
        let iteration = (self.updates + 1).min(u64::from(u32::MAX)) as u32;
        let record = TrimRecord::before(iteration, &current, residual, flap_residual);
        let (next, status) = if active.is_empty() || !current.iter().all(|c| c.is_finite()) {
            (controls, TrimStatus::Failed)
        } else if residual <= s.tolerance && flap_residual <= s.tolerance {
            (controls, TrimStatus::Converged)
        } else {
            match jacobian(&s, &active, &controls, derivative, outputs) {
                Some(jacobian) => newton_step(&s, &active, &controls, &jacobian, &residuals),
                None => (controls, TrimStatus::Failed),
            }
        };
        self.record(record.after(&next, status));
        next
    }
}

impl Trim {
    /// One update in time from `controls` (as [`Trim::update`]) of a rotor whose blades
    /// follow their own flap equations (`flap`, hinged or gimbal): the Jacobian is the joint
    /// system's — the trim rows and the flap equation's residual rows, on the pitch (or speed)
    /// and the flapping — so that the pitch step carries the blades' steady response to it
    /// (for flapping targets, the only response there is); the step's flapping is dropped, the
    /// blades keep `controls`' flapping. With prescribed flapping it is [`Trim::update`].
    pub fn update_in_time(
        &mut self,
        flap: FlapModel,
        controls: Controls,
        current: Outputs,
        derivative: impl FnMut(usize) -> Option<Outputs>,
        outputs: impl FnMut(&Controls) -> Outputs,
    ) -> Controls {
        let kept = std::mem::replace(&mut self.settings.flap, flap);
        let next = self.update(controls, current, derivative, outputs);
        self.settings.flap = kept;
        Controls {
            flapping: controls.flapping,
            ..next
        }
    }
}

impl TrimRecord {
    /// The record of update `iteration` with the outputs before it, the angles still unset.
    fn before(iteration: u32, current: &Outputs, residual: Real, flap_residual: Real) -> Self {
        TrimRecord {
            iteration,
            collective_deg: 0.0,
            cyclic_cos_deg: 0.0,
            cyclic_sin_deg: 0.0,
            ct: current[6],
            cmx: current[7],
            cmy: current[8],
            coning_deg: 0.0,
            flap_cos_deg: 0.0,
            flap_sin_deg: 0.0,
            rpm: 0.0,
            residual,
            flap_residual,
            status: TrimStatus::Failed,
        }
    }

    /// The record with the angles after the update and its status.
    fn after(self, c: &Controls, status: TrimStatus) -> Self {
        TrimRecord {
            status,
            collective_deg: c.pitch.collective.to_degrees(),
            cyclic_cos_deg: c.pitch.cyclic_cos.to_degrees(),
            cyclic_sin_deg: c.pitch.cyclic_sin.to_degrees(),
            coning_deg: c.flapping.coning.to_degrees(),
            flap_cos_deg: c.flapping.cos.to_degrees(),
            flap_sin_deg: c.flapping.sin.to_degrees(),
            rpm: c.speed * 60.0 / std::f64::consts::TAU,
            ..self
        }
    }
}

/// The unit of control `column` at `controls`: 1 for an angle \[rad], Ω for the rotor speed
/// (whose Jacobian column and step are per unit of relative change).
fn unit(controls: &Controls, column: usize) -> Real {
    if column == SPEED {
        controls.speed
    } else {
        1.0
    }
}

/// The controls the Jacobian of an update from `controls` takes its outputs at: for each
/// active control in turn, nudged by +δ then −δ (`docs/theory/trim.md` eq. 2); trial `index`
/// of them, `None` past the last.
pub(crate) fn trial(s: &TrimSettings, controls: &Controls, index: usize) -> Option<Controls> {
    let u = unknowns_of(s).nth(index / 2)?;
    let delta = if index % 2 == 0 {
        s.perturbation
    } else {
        -s.perturbation
    };
    let mut x = controls.to_array();
    x[u.column] += delta * unit(controls, u.column);
    Some(controls.with_values(x))
}

/// The Jacobian of the `active` outputs by columns, `[col][row]` = ∂g_row/∂x_col: a column
/// `derivative` knows as it is, the others by central differences from the outputs at each
/// [`trial`] control in order. `None` if any output was not finite.
fn jacobian(
    s: &TrimSettings,
    active: &[Unknown],
    controls: &Controls,
    mut derivative: impl FnMut(usize) -> Option<Outputs>,
    mut outputs: impl FnMut(&Controls) -> Outputs,
) -> Option<Vec<[Real; 6]>> {
    let mut jacobian = vec![[0.0; 6]; active.len()];
    for (j, column) in jacobian.iter_mut().enumerate() {
        if let Some(exact) = derivative(active[j].column) {
            if !exact.iter().all(|c| c.is_finite()) {
                return None;
            }
            for (row, v) in active.iter().enumerate() {
                column[row] = exact[v.row];
            }
            continue;
        }
        let up = outputs(&trial(s, controls, 2 * j).expect("an active control"));
        let down = outputs(&trial(s, controls, 2 * j + 1).expect("an active control"));
        if !(up.iter().chain(&down).all(|c| c.is_finite())) {
            return None;
        }
        for (row, v) in active.iter().enumerate() {
            column[row] = (up[v.row] - down[v.row]) / (2.0 * s.perturbation);
        }
    }
    Some(jacobian)
}

/// An actuator line's trim outputs integrated in time since its last update, at the controls
/// flown and at each trial control of its Jacobian: its controller updates on their averages over a
/// revolution (`docs/theory/actuator-line.md`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RevolutionAverage {
    /// Time integrated \[s].
    pub time: Real,
    /// ∫ outputs dt at the controls flown.
    pub outputs: Outputs,
    /// ∫ outputs dt at each trial control, in the order the Jacobian takes them (each
    /// active control nudged up, then down).
    pub trials: Vec<Outputs>,
}

impl RevolutionAverage {
    /// Adds `dt` \[s] of `outputs` and of the outputs `at(c)` at each trial control `c` of
    /// `settings` from `controls`.
    pub(crate) fn add(
        &mut self,
        dt: Real,
        (settings, controls): (&TrimSettings, &Controls),
        outputs: &Outputs,
        mut at: impl FnMut(&Controls) -> Outputs,
    ) {
        let count = 2 * unknowns_of(settings).count();
        self.trials.resize(count, [0.0; 9]);
        self.time += dt;
        for (sum, v) in self.outputs.iter_mut().zip(outputs) {
            *sum += v * dt;
        }
        for (index, sums) in self.trials.iter_mut().enumerate() {
            let trial = trial(settings, controls, index).expect("counted");
            for (sum, v) in sums.iter_mut().zip(at(&trial)) {
                *sum += v * dt;
            }
        }
    }

    /// The averages so far: of the outputs flown and at each trial control.
    pub(crate) fn averages(&self) -> (Outputs, impl Iterator<Item = Outputs> + '_) {
        let scale = 1.0 / self.time;
        let mean = move |sums: &Outputs| sums.map(|v| v * scale);
        (mean(&self.outputs), self.trials.iter().map(mean))
    }

    /// True if every sum is finite.
    pub(crate) fn is_finite(&self) -> bool {
        let sums = std::iter::once(&self.outputs).chain(&self.trials);
        self.time.is_finite() && sums.flatten().all(|v| v.is_finite())
    }

    /// Starts the next average.
    pub(crate) fn clear(&mut self) {
        self.time = 0.0;
        self.outputs = [0.0; 9];
        self.trials.iter_mut().for_each(|t| *t = [0.0; 9]);
    }
}

/// The relaxed Newton step from `controls` (`docs/theory/trim.md` eqs. 3–4): Δ from
/// J Δ = `residuals`, cut to the largest step, x + ωΔ clamped to the limits; the new
/// controls and the update's status.
fn newton_step(
    s: &TrimSettings,
    active: &[Unknown],
    controls: &Controls,
    jacobian: &[[Real; 6]],
    residuals: &[Real],
) -> (Controls, TrimStatus) {
    let (mut step, damped) = solve(jacobian, residuals, active.len());
    let mut status = if damped {
        TrimStatus::Damped
    } else {
        TrimStatus::Converging
    };
    let limit = |column: usize| {
        if column == SPEED {
            MAX_SPEED_STEP
        } else {
            s.max_step
        }
    };
    let largest = step
        .iter()
        .zip(active)
        .map(|(d, u)| (d * s.relaxation).abs() / limit(u.column))
        .fold(0.0, Real::max);
    if largest > 1.0 {
        step.iter_mut().for_each(|d| *d /= largest);
        status = TrimStatus::Limited;
    }
    let mut next = controls.to_array();
    for (d, u) in step.iter().zip(active) {
        next[u.column] += s.relaxation * d * unit(controls, u.column);
    }
    let mut clamped = next;
    clamped[0] = next[0].clamp(s.collective_limits[0], s.collective_limits[1]);
    for j in [1, 2] {
        clamped[j] = next[j].clamp(-s.cyclic_limit, s.cyclic_limit);
    }
    for j in [3, 4, 5] {
        clamped[j] = next[j].clamp(-FLAP_LIMIT, FLAP_LIMIT);
    }
    if s.speed_control {
        clamped[SPEED] = next[SPEED].clamp(s.speed_limits[0], s.speed_limits[1]);
    }
    if clamped != next {
        status = TrimStatus::Limited;
    }
    (controls.with_values(clamped), status)
}

/// True if the controller moves a pitch angle (θ0, θ1c or θ1s): its Jacobian has columns
/// that the evaluation's tangents give.
pub(crate) fn moves_pitch(settings: &TrimSettings) -> bool {
    unknowns_of(settings).any(|u| u.column < 3)
}

/// True if the controller solves for flapping angles (hinged or gimballed blades).
pub(crate) fn moves_flapping(settings: &TrimSettings) -> bool {
    unknowns_of(settings).any(|u| (3..6).contains(&u.column))
}

/// What the controller moves (indices into
/// [`Controls`](crate::physics::motion::Controls)' values) and the output rows each
/// drives: the collective or the rotor speed to the first target, the cyclics to the
/// second and third, the flapping angles to their equations' residuals.
pub(crate) fn unknowns(settings: &TrimSettings) -> Vec<Unknown> {
    unknowns_of(settings).collect()
}

/// The controller's unknowns, in order, without collecting them.
fn unknowns_of(settings: &TrimSettings) -> impl Iterator<Item = Unknown> {
    let flap: &[usize] = match settings.flap {
        FlapModel::Prescribed => &[],
        FlapModel::Hinged => &[3, 4, 5],
        FlapModel::Gimbal => &[4, 5],
    };
    let first = if settings.speed_control { SPEED } else { 0 };
    let pitch = (0..settings.mode.unknowns()).map(move |row| Unknown {
        column: if row == 0 { first } else { row },
        row,
    });
    let flap = flap.iter().map(|&k| Unknown { column: k, row: k });
    pitch.chain(flap)
}

/// One unknown of the controller: the control it moves (an index of
/// [`Controls::to_array`]) and the output row it drives to its target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Unknown {
    /// The control moved.
    pub column: usize,
    /// The output driven.
    pub row: usize,
}

/// Solves J Δ = r for the k active unknowns (J given by columns). Where J is singular or its
/// condition number exceeds `MAX_CONDITION`, a Levenberg–Marquardt step
/// Δ = (JᵀJ + λI)⁻¹ Jᵀ r with λ = 1e-3·trace(JᵀJ)/k is taken instead (second result true).
fn solve(columns: &[[Real; 6]], r: &[Real], k: usize) -> (Vec<Real>, bool) {
    let j = nalgebra::DMatrix::from_fn(k, k, |row, col| columns[col][row]);
    let rhs = nalgebra::DVector::from_column_slice(r);
    let svd = j.clone().svd(false, false);
    let (max, min) = (svd.singular_values.max(), svd.singular_values.min());
    if min > 0.0 && max / min < MAX_CONDITION {
        if let Some(x) = j.clone().lu().solve(&rhs) {
            if x.iter().all(|v| v.is_finite()) {
                return (x.iter().copied().collect(), false);
            }
        }
    }
    let jt = j.transpose();
    let normal = &jt * &j;
    let lambda = (1e-3 * normal.trace() / k as Real).max(Real::MIN_POSITIVE);
    let damped = normal + nalgebra::DMatrix::identity(k, k) * lambda;
    let step = damped
        .lu()
        .solve(&(jt * rhs))
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .map(|x| x.iter().copied().collect())
        .unwrap_or_else(|| vec![0.0; k]);
    (step, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotor::Pitch;

    fn settings(mode: TrimMode) -> TrimSettings {
        TrimSettings {
            mode,
            target: [0.005, 0.0, 0.0],
            update_frequency: 1,
            relaxation: 1.0,
            perturbation: 0.1f64.to_radians(),
            max_step: 2f64.to_radians(),
            collective_limits: [-0.2, 0.5],
            cyclic_limit: 0.2,
            tolerance: 1e-12,
            targets: TargetKind::Moments,
            flap: FlapModel::Prescribed,
            first: FirstTarget::Ct,
            first_scale: 1.0,
            speed_control: false,
            speed_limits: [1.0, 100.0],
        }
    }

    /// Pitch-only coefficients [CT, CMx, CMy] as the controller's outputs.
    fn outputs_of(c: impl Fn(&Pitch) -> [Real; 3]) -> impl Fn(&Controls) -> Outputs {
        move |x: &Controls| {
            let [a, b, d] = c(&x.pitch);
            [a, b, d, 0.0, 0.0, 0.0, a, b, d]
        }
    }

    fn at(pitch: Pitch) -> Controls {
        Controls {
            pitch,
            ..Controls::default()
        }
    }

    #[test]
    fn linear_coefficients_converge_in_one_newton_step() {
        // c = A θ + b with a well-conditioned A: one step lands on the target.
        let c = |p: &Pitch| {
            [
                0.01 * p.collective + 0.001 * p.cyclic_cos + 0.001,
                0.002 * p.cyclic_sin - 0.0005 * p.collective,
                -0.002 * p.cyclic_cos + 0.0001,
            ]
        };
        let mut trim = Trim::new(TrimSettings {
            max_step: 1.0,
            ..settings(TrimMode::Full)
        });
        let g = outputs_of(c);
        let p = trim
            .update(at(Pitch::default()), g(&at(Pitch::default())), |_| None, &g)
            .pitch;
        let r = c(&p);
        assert!(
            (r[0] - 0.005).abs() < 1e-12 && r[1].abs() < 1e-12 && r[2].abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(trim.history[0].status, TrimStatus::Converging);
        let _ = trim.update(at(p), g(&at(p)), |_| None, &g);
        assert_eq!(trim.latest().1, TrimStatus::Converged);
    }

    #[test]
    fn singular_jacobian_takes_a_damped_step_without_nan() {
        // CMx and CMy do not depend on the cyclics at all: J is singular.
        let c = |p: &Pitch| [0.01 * p.collective, 0.0, 0.0];
        let mut trim = Trim::new(TrimSettings {
            max_step: 1.0,
            ..settings(TrimMode::Full)
        });
        let g = outputs_of(c);
        let p = trim
            .update(at(Pitch::default()), g(&at(Pitch::default())), |_| None, &g)
            .pitch;
        assert_eq!(trim.history[0].status, TrimStatus::Damped);
        assert!(p.collective.is_finite() && p.cyclic_cos == 0.0 && p.cyclic_sin == 0.0);
        assert!(
            p.collective > 0.0,
            "the damped step still moves the collective up"
        );
    }

    #[test]
    fn non_finite_coefficients_keep_the_angles_and_report_failure() {
        let start = Pitch {
            collective: 0.1,
            ..Pitch::default()
        };
        let mut trim = Trim::new(settings(TrimMode::Thrust));
        let nan = [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0];
        let p = trim.update(at(start), nan, |_| None, |_| nan).pitch;
        assert_eq!(p, start);
        assert_eq!(trim.latest().1, TrimStatus::Failed);
    }

    #[test]
    fn steps_and_angles_are_limited() {
        // A tiny slope asks for a huge step: it is cut to max_step, and the collective stays
        // within its limits however many updates follow.
        let c = |p: &Pitch| [1e-6 * p.collective, 0.0, 0.0];
        let mut trim = Trim::new(settings(TrimMode::Thrust));
        let mut p = Pitch::default();
        for _ in 0..40 {
            let g = outputs_of(c);
            p = trim.update(at(p), g(&at(p)), |_| None, &g).pitch;
            assert!(p.collective <= 0.5 && p.collective.is_finite());
        }
        assert_eq!(trim.history[0].status, TrimStatus::Limited);
        assert!((trim.history[0].collective_deg - 2.0).abs() < 1e-12);
        assert_eq!(p.collective, 0.5);
    }
}
