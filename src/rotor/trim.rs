//! A rotor's trim settings as configured: mode, targets, limits and step control (the
//! controller that uses them is [`crate::physics::trim`]).

pub use crate::config::{FlapModel, TrimMode};
use crate::config::{TrimConfig, TrimControl, TrimTarget};
use crate::util::math::Real;

/// What the first trim target is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FirstTarget {
    /// The thrust coefficient CT = T/(ρπR²(ΩR)²).
    #[default]
    Ct,
    /// The thrust T \[N].
    Thrust,
    /// The shaft torque Q \[N·m].
    Torque,
    /// The shaft power P = ΩQ \[W].
    Power,
}

/// What the second and third trim targets are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TargetKind {
    /// Hub moment coefficients CMx, CMy.
    #[default]
    Moments,
    /// Flapping angles β1c, β1s \[rad] (trim to the tip-path plane, as wind tunnels do).
    Flapping,
}

/// Trim settings (angles in radians, also in a saved state).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimSettings {
    /// What is trimmed.
    pub mode: TrimMode,
    /// Targets: CT, thrust \[N], torque \[N·m] or power \[W] (`first`), then either CMx, CMy
    /// or β1c, β1s \[rad] (`targets`).
    pub target: [Real; 3],
    /// What the first target is.
    pub first: FirstTarget,
    /// What the first target and output are divided by in the residual: 1 for CT; for a
    /// thrust, torque or power ρπR²(Ω₀R)² times 1, R or Ω₀R (Ω₀ the configured speed, ρ the
    /// configured density), so that they count in coefficient units.
    pub first_scale: Real,
    /// The rotor speed moves instead of the collective.
    pub speed_control: bool,
    /// Rotor speed limits of a speed-trimming rotor \[rad/s].
    pub speed_limits: [Real; 2],
    /// What the second and third targets are.
    pub targets: TargetKind,
    /// The flapping model: which flapping angles the controller solves for.
    pub flap: FlapModel,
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
    /// The same settings with the controller switched off (no trim, flapping kept as set).
    pub fn switched_off(self) -> Self {
        TrimSettings {
            mode: TrimMode::None,
            flap: FlapModel::Prescribed,
            ..self
        }
    }
}

/// What a thrust, torque or power target is measured against: the configured rotor speed
/// Ω₀ [rad/s], the tip radius R \[m] and the configured density ρ [kg/m³].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimReference {
    /// Ω₀ [rad/s].
    pub speed: Real,
    /// R \[m].
    pub radius: Real,
    /// ρ [kg/m³].
    pub density: Real,
}

/// Default rpm limits of an rpm trim, as fractions of the configured speed.
const SPEED_LIMITS: [Real; 2] = [0.2, 5.0];

/// rev/min per rad/s.
const RPM: Real = 60.0 / std::f64::consts::TAU;

impl TrimSettings {
    /// The settings of a (checked) trim section, in radians, for a rotor of flapping model
    /// `flap` measured against `reference`.
    pub fn from_config(trim: &TrimConfig, flap: FlapModel, reference: &TrimReference) -> Self {
        let target = &trim.target;
        let to_flapping = target.beta_1c_deg.is_some() || target.beta_1s_deg.is_some();
        let (first, first_target) = match (target.thrust, target.torque, target.power) {
            (Some(t), _, _) => (FirstTarget::Thrust, t),
            (_, Some(q), _) => (FirstTarget::Torque, q),
            (_, _, Some(p)) => (FirstTarget::Power, p),
            _ => (FirstTarget::Ct, target.ct.unwrap_or(0.0)),
        };
        let TrimReference {
            speed,
            radius,
            density,
        } = *reference;
        let force = density * std::f64::consts::PI * radius * radius * (speed * radius).powi(2);
        TrimSettings {
            mode: trim.mode,
            target: if to_flapping {
                [
                    first_target,
                    target.beta_1c_deg.unwrap_or(0.0).to_radians(),
                    target.beta_1s_deg.unwrap_or(0.0).to_radians(),
                ]
            } else {
                [
                    first_target,
                    target.cmx.unwrap_or(0.0),
                    target.cmy.unwrap_or(0.0),
                ]
            },
            targets: if to_flapping {
                TargetKind::Flapping
            } else {
                TargetKind::Moments
            },
            first,
            first_scale: match first {
                FirstTarget::Ct => 1.0,
                FirstTarget::Thrust => force,
                FirstTarget::Torque => force * radius,
                FirstTarget::Power => force * radius * speed,
            },
            speed_control: trim.controls.contains(&TrimControl::Rpm),
            speed_limits: trim
                .rpm_limits
                .map_or(SPEED_LIMITS.map(|f| f * speed), |l| l.map(|rpm| rpm / RPM)),
            flap,
            update_frequency: trim.update_frequency,
            relaxation: trim.relaxation,
            perturbation: trim.perturbation_deg.to_radians(),
            max_step: trim.max_step_deg.to_radians(),
            collective_limits: trim.collective_limits_deg.map(f64::to_radians),
            cyclic_limit: trim.cyclic_limit_deg.to_radians(),
            tolerance: trim.tolerance,
        }
    }

    /// The trim section these settings come from (degrees, rev/min): what a run-time update
    /// of the trim merges its keys into.
    pub fn to_config(&self) -> TrimConfig {
        let value = |kind: FirstTarget| (self.first == kind).then_some(self.target[0]);
        let (second, third) = (self.target[1], self.target[2]);
        let moments = self.targets == TargetKind::Moments;
        TrimConfig {
            mode: self.mode,
            controls: if self.speed_control {
                vec![TrimControl::Rpm, TrimControl::Cyclic]
            } else {
                vec![TrimControl::Collective, TrimControl::Cyclic]
            },
            target: TrimTarget {
                ct: value(FirstTarget::Ct),
                thrust: value(FirstTarget::Thrust),
                torque: value(FirstTarget::Torque),
                power: value(FirstTarget::Power),
                cmx: moments.then_some(second),
                cmy: moments.then_some(third),
                beta_1c_deg: (!moments).then_some(second.to_degrees()),
                beta_1s_deg: (!moments).then_some(third.to_degrees()),
            },
            rpm_limits: Some(self.speed_limits.map(|w| w * RPM)),
            update_frequency: self.update_frequency,
            relaxation: self.relaxation,
            perturbation_deg: self.perturbation.to_degrees(),
            max_step_deg: self.max_step.to_degrees(),
            collective_limits_deg: self.collective_limits.map(f64::to_degrees),
            cyclic_limit_deg: self.cyclic_limit.to_degrees(),
            tolerance: self.tolerance,
        }
    }
}
