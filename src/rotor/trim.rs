//! A rotor's trim settings as configured: mode, targets, limits and step control (the
//! controller that uses them is [`crate::physics::trim`]).

pub use crate::config::{FlapModel, TrimMode};
use crate::util::math::Real;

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
    /// Targets: CT and either CMx, CMy or β1c, β1s \[rad] (`targets`).
    pub target: [Real; 3],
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

    /// The indices (into [`Controls`](crate::physics::motion::Controls)' six angles and the six
    /// outputs) the controller moves.
    pub(crate) fn unknowns(&self) -> Vec<usize> {
        let flap: &[usize] = match self.flap {
            FlapModel::Prescribed => &[],
            FlapModel::Hinged => &[3, 4, 5],
            FlapModel::Gimbal => &[4, 5],
        };
        (0..self.mode.unknowns())
            .chain(flap.iter().copied())
            .collect()
    }
}
