//! A rotor's blade-motion settings as configured: the flapping model, hinge offset, spring,
//! precone, inertia and δ3 (the flap equations that use them are [`crate::physics::flap`]).

pub use crate::config::FlapModel;
use crate::rotor::blade::Flapping;
use crate::util::math::Real;

/// A rotor's blade-motion settings, in SI units and radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlapSettings {
    /// The model.
    pub model: FlapModel,
    /// Prescribed flapping, or the starting point of a computed one.
    pub initial: Flapping,
    /// Hinge offset eR \[m].
    pub hinge_offset: Real,
    /// Flap spring per blade Kβ [N·m/rad] (gimbal: 2K_g/N_b).
    pub spring: Real,
    /// Gimbal: the hub spring K_g on the tilt [N·m/rad].
    pub hub_spring: Real,
    /// Precone β_p \[rad].
    pub precone: Real,
    /// Flap inertia about the hinge Iβ [kg·m²] (0 for a gimbal: not needed).
    pub inertia: Real,
    /// First mass moment about the hinge Sβ [kg·m].
    pub mass_moment: Real,
    /// The blade's mass m_b \[kg] (its weight and the hinge shear of its motion; 0 where
    /// unknown).
    pub blade_mass: Real,
    /// The flap stop β_s \[rad] (hinged: each blade's |β|; gimbal: the tilt), if any.
    pub stop: Option<Real>,
    /// The stop's spring per blade [N·m/rad] on the flap angle past the stop (gimbal: 2K/N_b
    /// of the hub's).
    pub stop_spring: Real,
    /// tan δ3 (pitch–flap coupling: θ gets −tan δ3 · (β − β_p)).
    pub tan_delta3: Real,
    /// The flap velocity (r − eR)β̇ enters the velocity triangle.
    pub velocity: bool,
}

impl Default for FlapSettings {
    fn default() -> Self {
        FlapSettings {
            model: FlapModel::Prescribed,
            initial: Flapping::default(),
            hinge_offset: 0.0,
            spring: 0.0,
            hub_spring: 0.0,
            precone: 0.0,
            inertia: 0.0,
            mass_moment: 0.0,
            blade_mass: 0.0,
            stop: None,
            stop_spring: 0.0,
            tan_delta3: 0.0,
            velocity: true,
        }
    }
}

impl FlapSettings {
    /// True if the controller solves for the flapping (hinged or gimbal).
    pub fn is_computed(&self) -> bool {
        self.model != FlapModel::Prescribed
    }

    /// The flap angles the controller moves: 0 (prescribed), 2 (gimbal tilt: β1c, β1s) or 3.
    pub fn unknowns(&self) -> &'static [usize] {
        match self.model {
            FlapModel::Prescribed => &[],
            FlapModel::Hinged => &[0, 1, 2],
            FlapModel::Gimbal => &[1, 2],
        }
    }

    /// The pitch change −tan δ3 · (β − β_p) at flap angle `beta` \[rad].
    #[inline]
    pub fn pitch_coupling(&self, beta: Real) -> Real {
        -self.tan_delta3 * (beta - self.precone)
    }
}
