//! The blade motion of one evaluation: what the trim controller moves (pitch, flapping and
//! rotor speed) and the rates it leaves alone (flapping rates in time, the hub's body rates).

use crate::geometry::frames::DiskFrame;
use crate::rotor::blade::{Flapping, Pitch};
use crate::util::math::{Real, Vector3};

/// The blade motion of an evaluation: what the controller moves (blade pitch, flapping and
/// rotor speed) and the rates it leaves alone (flapping rates in time, the hub's body rates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls {
    /// Blade pitch.
    pub pitch: Pitch,
    /// Flapping angles.
    pub flapping: Flapping,
    /// Rotor speed Ω [rad/s] (> 0).
    pub speed: Real,
    /// Flapping and hub rates.
    pub rates: Rates,
    /// What a table-driven disk is loaded with in this call (from its curve and the flow).
    pub disk_load: DiskLoad,
}

/// The loading of a table-driven disk in one call: thrust and torque per unit of their radial
/// weights, so that each disk cell's force is `thrust` w_T ΔS along n and `torque` w_Q ΔS
/// against the blades' motion, and the disk's totals are the curve's exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiskLoad {
    /// Thrust per unit of Σ w_T ΔS [N/m²].
    pub thrust: Real,
    /// Torque per unit of Σ w_Q r ΔS [N/m³].
    pub torque: Real,
}

/// The index of the rotor speed Ω among the controls' values ([`Controls::to_array`]).
pub(crate) const SPEED: usize = 6;

impl Controls {
    /// The values the controller may move: [θ0, θ1c, θ1s, β0, β1c, β1s, Ω].
    pub(crate) fn to_array(self) -> [Real; 7] {
        let (p, f) = (self.pitch, self.flapping);
        [
            p.collective,
            p.cyclic_cos,
            p.cyclic_sin,
            f.coning,
            f.cos,
            f.sin,
            self.speed,
        ]
    }

    /// These controls with the values [θ0, θ1c, θ1s, β0, β1c, β1s, Ω] `x`.
    pub(crate) fn with_values(self, x: [Real; 7]) -> Self {
        Controls {
            pitch: Pitch {
                collective: x[0],
                cyclic_cos: x[1],
                cyclic_sin: x[2],
            },
            flapping: Flapping::from_array([x[3], x[4], x[5]]),
            speed: x[SPEED],
            rates: self.rates,
            disk_load: self.disk_load,
        }
    }
}

/// The rates of the blade motion and what the hub's motion does to the blades: the
/// multi-blade flapping rates (time-accurate runs), the hub's angular velocity (body rates) and
/// the apparent gravity (gravity less the hub's linear acceleration). All zero in a steady run
/// without body rates or gravity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// β̇0, β̇1c, β̇1s [rad/s]: the rates of the multi-blade coordinates, so that a blade at ψ
    /// flaps at β̇ = β̇0 + (β̇1c + Ωβ1s) cos ψ + (β̇1s − Ωβ1c) sin ψ.
    pub flap: [Real; 3],
    /// The hub's angular velocity in the global frame [rad/s].
    pub hub: Vector3,
    /// The apparent gravity g − a_hub the blades feel, global frame [m/s²]: the fluid's
    /// gravity less the hub's linear acceleration (a load factor n gives −n g along the
    /// vertical in a pull-up).
    pub gravity: Vector3,
}

impl Rates {
    /// True if the multi-blade flapping rates are all zero.
    pub fn flap_is_zero(&self) -> bool {
        self.flap == [0.0; 3]
    }
}

/// The hub's angular velocity ω in a rotor's disk frame, as the flap equations see it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HubRates {
    /// ω·x' [rad/s].
    pub x: Real,
    /// ω·y' [rad/s].
    pub y: Real,
    /// s ω·n [rad/s], s = ±1 the rotation sense: what the hub adds to the blades' spin Ω.
    pub spin: Real,
    /// The rotation sense s = ±1.
    pub sense: Real,
    /// The apparent gravity along n, (g − a_hub)·n [m/s²] (negative for a rotor lifting against
    /// gravity).
    pub gravity: Real,
}

impl HubRates {
    /// The hub rates `omega` (global frame [rad/s]) in the disk frame `frame`, without gravity.
    pub fn new(omega: Vector3, frame: &DiskFrame) -> Self {
        let sense = frame.sense.sign();
        HubRates {
            x: omega.dot(&frame.x_axis),
            y: omega.dot(&frame.y_axis),
            spin: sense * omega.dot(&frame.normal),
            sense,
            gravity: 0.0,
        }
    }

    /// What the hub's motion `rates` (body rates and apparent gravity) does to the blades of a
    /// disk at `frame`.
    pub fn of(rates: &Rates, frame: &DiskFrame) -> Self {
        HubRates {
            gravity: rates.gravity.dot(&frame.normal),
            ..HubRates::new(rates.hub, frame)
        }
    }
}
