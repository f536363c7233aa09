//! Trim (SPEC §7): collective and cyclic pitch driven to target CT, CMx, CMy by relaxed
//! secant/Newton steps.
//!
//! One update: coefficients c(θ) at the current angles, the Jacobian by central differences
//! ±δ on each active angle, the step Δθ from J Δθ = target − c(θ) (a Levenberg–Marquardt step
//! where J is singular or ill-conditioned), limited to `max_step`, then θ ← θ + ωΔθ clamped to
//! the angle limits. The coefficient function is whatever the caller freezes: a CFD host's
//! velocity field, or a built-in inflow model re-converged at each trial angle. No NaN ever
//! leaves an update: a non-finite coefficient keeps the angles and reports the failure.

use serde::{Deserialize, Serialize};

use crate::blade::Pitch;
use crate::math::Real;

/// Which angles the trim moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrimMode {
    /// No trim: the configured angles stay.
    #[default]
    None,
    /// Collective only, to the CT target.
    Thrust,
    /// Collective and both cyclics, to CT, CMx and CMy.
    Full,
}

impl TrimMode {
    fn unknowns(self) -> usize {
        match self {
            TrimMode::None => 0,
            TrimMode::Thrust => 1,
            TrimMode::Full => 3,
        }
    }
}

/// Outcome of the latest update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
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

/// Trim settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimSettings {
    /// What is trimmed.
    pub mode: TrimMode,
    /// Targets (CT, CMx, CMy).
    pub target: [Real; 3],
    /// Source evaluations between updates.
    pub update_frequency: u32,
    /// Relaxation ω, 0 < ω ≤ 1.
    pub relaxation: Real,
    /// Jacobian perturbation δ \[rad].
    pub perturbation: Real,
    /// Largest change of any angle in one update \[rad].
    pub max_step: Real,
    /// Collective limits \[rad].
    pub collective_limits: [Real; 2],
    /// Largest |cyclic| \[rad].
    pub cyclic_limit: Real,
    /// Residual (L2 norm of target − coefficients) below which the trim counts as converged.
    pub tolerance: Real,
}

impl TrimSettings {
    /// The same settings with the trim switched off.
    pub fn switched_off(self) -> Self {
        TrimSettings {
            mode: TrimMode::None,
            ..self
        }
    }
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
    /// L2 norm of target − coefficients, before the update.
    pub residual: Real,
    /// The trim's status after the update.
    pub status: TrimStatus,
}

/// A rotor's trim controller: settings, history and the call counter.
#[derive(Clone, Debug, PartialEq)]
pub struct Trim {
    /// Mode, targets, limits and step control.
    pub settings: TrimSettings,
    /// The latest `HISTORY_LIMIT` updates (a run of days must not grow without bound).
    pub history: Vec<TrimRecord>,
    /// Updates made since the start.
    pub updates: u64,
    /// Source evaluations since the start.
    pub calls: u64,
}

/// Most trim updates kept in the history.
pub const HISTORY_LIMIT: usize = 10_000;

/// Condition number above which the Jacobian counts as ill-conditioned.
const MAX_CONDITION: Real = 1e10;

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

    /// True if trim is on.
    pub fn is_active(&self) -> bool {
        self.settings.mode != TrimMode::None
    }

    /// Counts one source evaluation; true if an update is due before it.
    pub fn due(&mut self) -> bool {
        self.calls += 1;
        self.is_active() && self.calls % u64::from(self.settings.update_frequency.max(1)) == 0
    }

    /// Appends an update to the history, dropping the oldest beyond `HISTORY_LIMIT`.
    fn record(&mut self, record: TrimRecord) {
        self.updates += 1;
        if self.history.len() == HISTORY_LIMIT {
            self.history.remove(0);
        }
        self.history.push(record);
    }

    /// The latest residual and status (Idle, residual 0 before any update).
    pub fn latest(&self) -> (Real, TrimStatus) {
        self.history
            .last()
            .map_or((0.0, TrimStatus::Idle), |r| (r.residual, r.status))
    }

    /// One update from `pitch`, where the coefficients are `current` = [CT, CMx, CMy] and
    /// `coefficients(p)` gives them at other angles (for the Jacobian). Returns the new pitch
    /// (the same pitch if the update failed) and records it.
    pub fn update(
        &mut self,
        pitch: Pitch,
        current: [Real; 3],
        mut coefficients: impl FnMut(&Pitch) -> [Real; 3],
    ) -> Pitch {
        let s = self.settings;
        let k = s.mode.unknowns();
        let residual_vec: Vec<Real> = (0..k).map(|i| s.target[i] - current[i]).collect();
        let residual = residual_vec.iter().map(|r| r * r).sum::<Real>().sqrt();
        let mut record = TrimRecord {
            iteration: (self.updates + 1).min(u64::from(u32::MAX)) as u32,
            collective_deg: pitch.collective.to_degrees(),
            cyclic_cos_deg: pitch.cyclic_cos.to_degrees(),
            cyclic_sin_deg: pitch.cyclic_sin.to_degrees(),
            ct: current[0],
            cmx: current[1],
            cmy: current[2],
            residual,
            status: TrimStatus::Failed,
        };
        if k == 0 || !current.iter().all(|c| c.is_finite()) {
            self.record(record);
            return pitch;
        }
        if residual <= s.tolerance {
            record.status = TrimStatus::Converged;
            self.record(record);
            return pitch;
        }
        // Jacobian by central differences.
        let mut jacobian = vec![[0.0; 3]; k]; // jacobian[j][i] = ∂c_i/∂θ_j
        for (j, column) in jacobian.iter_mut().enumerate() {
            let up = coefficients(&angles(&pitch, j, s.perturbation));
            let down = coefficients(&angles(&pitch, j, -s.perturbation));
            if !(up.iter().chain(&down).all(|c| c.is_finite())) {
                self.record(record);
                return pitch;
            }
            for i in 0..k {
                column[i] = (up[i] - down[i]) / (2.0 * s.perturbation);
            }
        }
        let (mut step, damped) = solve(&jacobian, &residual_vec, k);
        let mut status = if damped {
            TrimStatus::Damped
        } else {
            TrimStatus::Converging
        };
        let largest = step.iter().map(|d| d.abs()).fold(0.0, Real::max);
        if largest * s.relaxation > s.max_step {
            let scale = s.max_step / (largest * s.relaxation);
            step.iter_mut().for_each(|d| *d *= scale);
            status = TrimStatus::Limited;
        }
        let mut next = pitch;
        for (j, d) in step.iter().enumerate() {
            next = angles(&next, j, s.relaxation * d);
        }
        let clamped = Pitch {
            collective: next
                .collective
                .clamp(s.collective_limits[0], s.collective_limits[1]),
            cyclic_cos: next.cyclic_cos.clamp(-s.cyclic_limit, s.cyclic_limit),
            cyclic_sin: next.cyclic_sin.clamp(-s.cyclic_limit, s.cyclic_limit),
        };
        if clamped != next {
            status = TrimStatus::Limited;
        }
        record.status = status;
        record.collective_deg = clamped.collective.to_degrees();
        record.cyclic_cos_deg = clamped.cyclic_cos.to_degrees();
        record.cyclic_sin_deg = clamped.cyclic_sin.to_degrees();
        self.record(record);
        clamped
    }
}

/// `pitch` with angle `j` (0 collective, 1 cosine cyclic, 2 sine cyclic) changed by `delta`.
fn angles(pitch: &Pitch, j: usize, delta: Real) -> Pitch {
    let mut p = *pitch;
    match j {
        0 => p.collective += delta,
        1 => p.cyclic_cos += delta,
        _ => p.cyclic_sin += delta,
    }
    p
}

/// Solves J Δ = r for the k active unknowns (J given by columns). Where J is singular or its
/// condition number exceeds `MAX_CONDITION`, a Levenberg–Marquardt step
/// Δ = (JᵀJ + λI)⁻¹ Jᵀ r with λ = 1e-3·trace(JᵀJ)/k is taken instead (second result true).
fn solve(columns: &[[Real; 3]], r: &[Real], k: usize) -> (Vec<Real>, bool) {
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
        let p = trim.update(Pitch::default(), c(&Pitch::default()), c);
        let r = c(&p);
        assert!(
            (r[0] - 0.005).abs() < 1e-12 && r[1].abs() < 1e-12 && r[2].abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(trim.history[0].status, TrimStatus::Converging);
        let _ = trim.update(p, c(&p), c);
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
        let p = trim.update(Pitch::default(), c(&Pitch::default()), c);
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
        let p = trim.update(start, [f64::NAN, 0.0, 0.0], |_| [f64::NAN, 0.0, 0.0]);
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
            p = trim.update(p, c(&p), c);
            assert!(p.collective <= 0.5 && p.collective.is_finite());
        }
        assert_eq!(trim.history[0].status, TrimStatus::Limited);
        assert!((trim.history[0].collective_deg - 2.0).abs() < 1e-12);
        assert_eq!(p.collective, 0.5);
    }
}
