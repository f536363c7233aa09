//! Blade motion (`docs/theory/flapping.md`): the flapping models, the flap equation's harmonic balance and the
//! moment the hub transmits.
//!
//! β(ψ) = β0 + β1c cos ψ + β1s sin ψ, β > 0 along +n. A rigid blade hinged at eR obeys
//! Iβ β̈ + Ω²(Iβ + eR·Sβ) β + Kβ(β − β_p) = M(ψ), M the aerodynamic moment about the hinge. With
//! ν² = 1 + eR·Sβ/Iβ + Kβ/(IβΩ²) its harmonic balance is
//! ν² IβΩ² β0 = M0 + Kβ β_p and (ν² − 1) IβΩ² β1 = M1 for each 1/rev harmonic; the gimbal
//! (all blades tilt together, e = 0, β0 = β_p) keeps the 1/rev pair with Kβ = 2K_g/N_b, for
//! which Iβ cancels. The model's controller solves these with the rotor's own aerodynamics on
//! the frozen flow (see [`crate::physics::trim`]); this module gives the residuals it drives to zero.
//!
//! Hub moment of one blade, about r̂ × n: m = eR·S_z + Kβ(β − β_p), with the vertical hinge shear
//! S_z = ∫dT' dr − Sβ β̈. Its 1/rev harmonic, m1 = eR(S1 + SβΩ²β1) + Kβ β1, summed over N_b
//! blades gives the hub moment (N_b/2)(m1c (x' × n) + m1s (ψ̂₀ × n)) in the fixed frame, ψ̂₀ the
//! blade direction of motion at ψ = 0. A central hinge without spring transmits none; at
//! equilibrium it equals the aerodynamic moment Σ r × F (the 1/rev inertial moments of the
//! blades cancel).

use serde::Serialize;

use crate::physics::motion::HubRates;
use crate::rotor::{FlapModel, FlapSettings, Flapping};
use crate::util::math::{Real, Vector3};

/// Largest |β| of a computed flapping solution \[rad] (30°): beyond it the rigid-blade
/// small-perturbation model is meaningless and the controller clamps.
pub const FLAP_LIMIT: Real = std::f64::consts::FRAC_PI_6;

/// The aerodynamic sums of one blade from which the flap equation and the hub moment are made:
/// harmonics (mean, 2·cos, 2·sin averages over ψ) of the moment about the hinge and of the
/// force along the flapped blade normal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FlapMoments {
    /// Hinge moment harmonics M0, M1c, M1s of one blade [N·m].
    pub moment: [Real; 3],
    /// Blade normal force (hinge shear) harmonics S0, S1c, S1s of one blade \[N].
    pub shear: [Real; 3],
}

/// The blades' motion in multi-blade coordinates at one instant: angles, rates and
/// accelerations (the last two zero in a steady run).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeMotion {
    /// β0, β1c, β1s \[rad].
    pub flapping: Flapping,
    /// β̇0, β̇1c, β̇1s [rad/s].
    pub rates: [Real; 3],
    /// β̈0, β̈1c, β̈1s [rad/s²].
    pub accelerations: [Real; 3],
}

/// Azimuths of the quadrature of the stop moments' harmonics.
const STOP_POINTS: usize = 64;

impl FlapSettings {
    /// The flap equation's harmonic-balance residuals [N·m] of one blade at `flapping` with
    /// the aerodynamic moments `m` at rotor speed `omega` [rad/s] on a hub turning at `hub`:
    /// for each harmonic, the aerodynamic, gyroscopic, weight and stop moments minus the
    /// structural and inertial one (`docs/theory/flapping.md` eqs. 4, 7, 10–11). Zero at the
    /// solution.
    ///
    /// A hub turning at ω (components ω_x, ω_y, spin s ω·n) spins the blades at w = Ω + s ω·n,
    /// which sets the centrifugal stiffness w²(Iβ + eR·Sβ), and adds the gyroscopic moment
    /// −s(Iβ + eR·Sβ)(Ω + w)(ω·r̂) about the hinge (Lagrange's equation of the blade in the
    /// turning hub, to first order in β and in ω/Ω): 1/rev harmonics
    /// −s(Iβ + eR·Sβ)(Ω + w) ω_x and −(Iβ + eR·Sβ)(Ω + w) ω_y. The apparent gravity along n,
    /// g_n, adds the weight's moment Sβ g_n to the coning.
    pub fn residuals(
        &self,
        flapping: &Flapping,
        m: &FlapMoments,
        omega: Real,
        hub: &HubRates,
    ) -> [Real; 3] {
        let spin = omega + hub.spin;
        let rotating = self.inertia + self.hinge_offset * self.mass_moment;
        let centrifugal = spin * spin * rotating;
        // ν² IβΩ² and (ν² − 1) IβΩ² (with w = Ω without hub rates).
        let coning_stiffness = centrifugal + self.spring;
        let cyclic_stiffness = coning_stiffness - omega * omega * self.inertia;
        let gyroscopic = -rotating * (omega + spin);
        let weight = self.mass_moment * hub.gravity;
        let stop = self.stop_moments(flapping);
        [
            m.moment[0] + self.spring * self.precone - coning_stiffness * flapping.coning
                + weight
                + stop[0],
            m.moment[1] - cyclic_stiffness * flapping.cos
                + gyroscopic * hub.sense * hub.x
                + stop[1],
            m.moment[2] - cyclic_stiffness * flapping.sin + gyroscopic * hub.y + stop[2],
        ]
    }

    /// The multi-blade flap accelerations (β̈0, β̈1c, β̈1s) [rad/s²] at `flapping` with the
    /// multi-blade rates `rates` [rad/s] (`docs/theory/time.md` eq. 1): Iβ β̈0 = r0,
    /// Iβ(β̈1c + 2Ωβ̇1s) = r1c, Iβ(β̈1s − 2Ωβ̇1c) = r1s, r the [`FlapSettings::residuals`]
    /// (which hold the −Ω²β1 of the cyclic accelerations). Needs Iβ > 0.
    pub fn accelerations(
        &self,
        (flapping, rates): (&Flapping, &[Real; 3]),
        m: &FlapMoments,
        omega: Real,
        hub: &HubRates,
    ) -> [Real; 3] {
        let r = self.residuals(flapping, m, omega, hub);
        let coriolis = 2.0 * omega;
        [
            r[0] / self.inertia,
            r[1] / self.inertia - coriolis * rates[2],
            r[2] / self.inertia + coriolis * rates[1],
        ]
    }

    /// One blade's flap acceleration β̈ [rad/s²] at flap angle `beta` \[rad] and azimuth ψ
    /// (`cos_psi`, `sin_psi`) under its aerodynamic moment about the hinge `moment` [N·m], at
    /// rotor speed `omega` [rad/s] on a hub turning at `hub`: the flap equation of one blade
    /// whose harmonics are [`FlapSettings::accelerations`] (`docs/theory/actuator-line.md`),
    /// Iβ β̈ = M − (w²(Iβ + eR·Sβ) + Kβ) β + Kβ β_p + Sβ g_n − s(Iβ + eR·Sβ)(Ω + w)(ω·r̂) + M_stop,
    /// with ω·r̂ = ω_x cos ψ + s ω_y sin ψ and the stop's −K_s (β − ±β_s) past it. Needs Iβ > 0.
    pub fn blade_acceleration(
        &self,
        beta: Real,
        (cos_psi, sin_psi): (Real, Real),
        moment: Real,
        omega: Real,
        hub: &HubRates,
    ) -> Real {
        let spin = omega + hub.spin;
        let rotating = self.inertia + self.hinge_offset * self.mass_moment;
        let stiffness = spin * spin * rotating + self.spring;
        let gyroscopic =
            -rotating * (omega + spin) * (hub.sense * hub.x * cos_psi + hub.y * sin_psi);
        let stop = self.stop.map_or(0.0, |stop| {
            -self.stop_spring * (beta - beta.clamp(-stop, stop))
        });
        let weight = self.mass_moment * hub.gravity;
        (moment + self.spring * self.precone - stiffness * beta + weight + gyroscopic + stop)
            / self.inertia
    }

    /// The jump of the multi-blade flap rates [rad/s] when the hub's rates jump by `change`
    /// (disk frame): a blade keeps its angular momentum about the hinge, so
    /// Δβ̇1c = (1 + eR·Sβ/Iβ) Δω_y and Δβ̇1s = −s(1 + eR·Sβ/Iβ) Δω_x. Needs Iβ > 0.
    pub fn rate_jump(&self, change: &HubRates) -> [Real; 3] {
        let factor = 1.0 + self.hinge_offset * self.mass_moment / self.inertia;
        [0.0, factor * change.y, -change.sense * factor * change.x]
    }

    /// The moment (global frame) [N·m] the hub receives from `blades` blades moving as
    /// `motion` with the aerodynamic sums `m`, rotor speed `omega` [rad/s], on a hub turning at
    /// `hub` (`docs/theory/flapping.md` eqs. 8–9): each blade's vertical hinge shear — its
    /// normal force less the inertial force of its flapping, −Sβ β̈, and of the hub's turning,
    /// −s(Ω + w)(ω·r̂)(Sβ + eR m_b) — times the offset, plus its spring and stop. `x_axis` is x',
    /// `tangential0` the blade's direction of motion at ψ = 0 and `normal` n.
    pub fn hub_moment(
        &self,
        (blades, motion): (u32, &BladeMotion),
        m: &FlapMoments,
        omega: Real,
        hub: &HubRates,
        (x_axis, tangential0, normal): (Vector3, Vector3, Vector3),
    ) -> Vector3 {
        let BladeMotion {
            flapping,
            rates,
            accelerations,
        } = motion;
        let (s, w2) = (self.mass_moment, omega * omega);
        let turning = (omega + omega + hub.spin) * (s + self.hinge_offset * self.blade_mass);
        // The 1/rev harmonics of −Sβ β̈ (eq. 8) and of the hub's turning.
        let inertial_c = s * w2 * flapping.cos
            - s * (accelerations[1] + 2.0 * omega * rates[2])
            - turning * hub.sense * hub.x;
        let inertial_s = s * w2 * flapping.sin
            - s * (accelerations[2] - 2.0 * omega * rates[1])
            - turning * hub.y;
        let stop = self.stop_moments(flapping);
        let e = self.hinge_offset;
        let m1c = e * (m.shear[1] + inertial_c) + self.spring * flapping.cos - stop[1];
        let m1s = e * (m.shear[2] + inertial_s) + self.spring * flapping.sin - stop[2];
        (x_axis.cross(&normal) * m1c + tangential0.cross(&normal) * m1s) * (0.5 * blades as Real)
    }

    /// The force along n \[N] the hub receives from `blades` blades beyond the aerodynamic
    /// thrust: the inertial force of their coning, −N_b Sβ β̈0, and their apparent weight,
    /// N_b m_b g_n.
    pub fn hub_thrust_inertia(&self, blades: u32, motion: &BladeMotion, hub: &HubRates) -> Real {
        let per_blade = -self.mass_moment * motion.accelerations[0] + self.blade_mass * hub.gravity;
        blades as Real * per_blade
    }

    /// The stop's moments on one blade at `flapping` [N·m]: the harmonics (mean, 2·cos, 2·sin
    /// averages) of −K_s (β − ±β_s) wherever |β| > β_s (hinged), or −K_s (τ − β_s) along the
    /// tilt τ = √(β1c² + β1s²) where τ > β_s (gimbal). Zero without a stop or inside it.
    pub fn stop_moments(&self, flapping: &Flapping) -> [Real; 3] {
        let Some(stop) = self.stop else {
            return [0.0; 3];
        };
        let k = self.stop_spring;
        if self.model == FlapModel::Gimbal {
            let tilt = flapping.cos.hypot(flapping.sin);
            if tilt <= stop {
                return [0.0; 3];
            }
            let excess = (tilt - stop) / tilt;
            return [0.0, -k * excess * flapping.cos, -k * excess * flapping.sin];
        }
        let mut harmonics = [0.0; 3];
        for j in 0..STOP_POINTS {
            let psi = std::f64::consts::TAU * j as Real / STOP_POINTS as Real;
            let (sin, cos) = psi.sin_cos();
            let beta = flapping.at(cos, sin);
            let excess = beta - beta.clamp(-stop, stop);
            if excess != 0.0 {
                let moment = -k * excess / STOP_POINTS as Real;
                harmonics[0] += moment;
                harmonics[1] += 2.0 * moment * cos;
                harmonics[2] += 2.0 * moment * sin;
            }
        }
        harmonics
    }

    /// How far past its stop \[rad] the flapping reaches (a blade's largest |β| over a
    /// revolution, or a gimbal's tilt), if it does.
    pub fn past_stop(&self, flapping: &Flapping) -> Option<Real> {
        let stop = self.stop?;
        let tilt = flapping.cos.hypot(flapping.sin);
        let reach = match self.model {
            FlapModel::Gimbal => tilt,
            _ => flapping.coning.abs() + tilt,
        };
        (reach > stop).then_some(reach - stop)
    }
}

/// The flapping angles of a solution, in degrees (as reported).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FlapAngles {
    /// Coning β0 \[deg].
    pub coning_deg: Real,
    /// Longitudinal flapping β1c \[deg].
    pub cos_deg: Real,
    /// Lateral flapping β1s \[deg].
    pub sin_deg: Real,
}

impl From<Flapping> for FlapAngles {
    fn from(f: Flapping) -> Self {
        FlapAngles {
            coning_deg: f.coning.to_degrees(),
            cos_deg: f.cos.to_degrees(),
            sin_deg: f.sin.to_degrees(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotor::FlapModel;

    fn hinged(e: Real, spring: Real) -> FlapSettings {
        FlapSettings {
            model: FlapModel::Hinged,
            hinge_offset: e,
            spring,
            precone: 0.02,
            inertia: 100.0,
            mass_moment: 60.0,
            ..FlapSettings::default()
        }
    }

    #[test]
    fn the_residuals_vanish_at_the_harmonic_balance_solution() {
        // ν² IβΩ² = Ω²(Iβ + eR Sβ) + Kβ; (ν² − 1) IβΩ² = Ω² eR Sβ + Kβ.
        let (omega, s) = (30.0, hinged(0.3, 5000.0));
        let m = FlapMoments {
            moment: [4000.0, -300.0, 120.0],
            shear: [0.0; 3],
        };
        let coning = (4000.0 + 5000.0 * 0.02) / (900.0 * (100.0 + 0.3 * 60.0) + 5000.0);
        let cyclic = 900.0 * 0.3 * 60.0 + 5000.0;
        let flapping = Flapping {
            coning,
            cos: -300.0 / cyclic,
            sin: 120.0 / cyclic,
        };
        for r in s.residuals(&flapping, &m, omega, &HubRates::default()) {
            assert!(r.abs() < 1e-9, "{r}");
        }
        let off = s.residuals(
            &Flapping {
                cos: 0.0,
                ..flapping
            },
            &m,
            omega,
            &HubRates::default(),
        );
        assert!((off[1] + 300.0).abs() < 1e-9, "{off:?}");
    }

    #[test]
    fn the_harmonics_of_each_blade_s_acceleration_are_the_multi_blade_accelerations() {
        // Five blades under the moments M0 + M1c cos ψ + M1s sin ψ, on a turning hub with
        // gravity: β̈_k's harmonics are β̈0, β̈1c + 2Ωβ̇1s − Ω²β1c, β̈1s − 2Ωβ̇1c − Ω²β1s.
        let s = hinged(0.3, 5000.0);
        let (omega, blades) = (30.0, 5);
        let hub = HubRates {
            x: 0.2,
            y: -0.15,
            spin: 0.4,
            sense: -1.0,
            gravity: -9.81,
        };
        let flapping = Flapping {
            coning: 0.04,
            cos: -0.01,
            sin: 0.02,
        };
        let rates = [0.05, -0.3, 0.2];
        let m = FlapMoments {
            moment: [4000.0, -300.0, 120.0],
            shear: [0.0; 3],
        };
        let multi = s.accelerations((&flapping, &rates), &m, omega, &hub);
        let mut harmonics = [0.0; 3];
        for k in 0..blades {
            let psi = 0.7 + std::f64::consts::TAU * k as Real / blades as Real;
            let (sin, cos) = psi.sin_cos();
            let moment = m.moment[0] + m.moment[1] * cos + m.moment[2] * sin;
            let a = s.blade_acceleration(flapping.at(cos, sin), (cos, sin), moment, omega, &hub);
            let n = blades as Real;
            harmonics[0] += a / n;
            harmonics[1] += 2.0 * a * cos / n;
            harmonics[2] += 2.0 * a * sin / n;
        }
        let w2 = omega * omega;
        let expected = [
            multi[0],
            multi[1] + 2.0 * omega * rates[2] - w2 * flapping.cos,
            multi[2] - 2.0 * omega * rates[1] - w2 * flapping.sin,
        ];
        for (h, e) in harmonics.iter().zip(expected) {
            assert!((h - e).abs() < 1e-9 * e.abs().max(1.0), "{h} vs {e}");
        }
    }

    #[test]
    fn a_central_hinge_without_spring_transmits_no_moment_and_a_gimbal_spring_does() {
        let axes = (Vector3::x(), Vector3::y(), Vector3::z());
        let m = FlapMoments {
            moment: [100.0, 5.0, -7.0],
            shear: [50.0, 3.0, -2.0],
        };
        let tilt = Flapping {
            coning: 0.03,
            cos: 0.02,
            sin: -0.01,
        };
        let still = |flapping| BladeMotion {
            flapping,
            ..BladeMotion::default()
        };
        let hub = HubRates::default();
        let central = hinged(0.0, 0.0).hub_moment((4, &still(tilt)), &m, 30.0, &hub, axes);
        assert_eq!(central, Vector3::zeros());
        // Gimbal: Kβ = 2K_g/N_b, so the hub moment is K_g × tilt: β1c > 0 (blade up at ψ = 0,
        // over +x') gives a moment about x' × n = −y'.
        let gimbal = FlapSettings {
            model: FlapModel::Gimbal,
            spring: 2.0 * 1000.0 / 3.0,
            hub_spring: 1000.0,
            ..FlapSettings::default()
        };
        let hub = gimbal.hub_moment((3, &still(tilt)), &m, 30.0, &hub, axes);
        assert!(
            (hub - Vector3::new(-10.0, -20.0, 0.0)).norm() < 1e-12,
            "{hub}"
        );
    }
}
