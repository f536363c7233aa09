//! Rotor-speed dynamics in time (`docs/theory/drive.md`): J Ω̇ = Q_aero(Ω) − Q_shaft over a
//! step on the frozen flow, the shaft torque from the drive's law and the collective from its
//! pitch controller, as a discrete controller called once per step (the NREL 5-MW baseline
//! controller's structure, Jonkman et al. 2009 § 7).
//!
//! The controllers read the generator speed at the start of the step (low-pass filtered), set
//! the torque for the step and the pitch for the next; the speed is stepped by Heun's method
//! (explicit trapezoidal, second order), Q_aero evaluated at the start and at the predicted
//! speed with the pitch held.

use serde::{Deserialize, Serialize};

use crate::rotor::drive::{DriveSettings, Generator, PitchController, TorqueLaw};
use crate::util::math::Real;

/// What a drive carries from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveState {
    /// The controllers have been started (their memory set from the rotor's state).
    pub started: bool,
    /// Filtered generator speed [rad/s].
    pub filtered_speed: Real,
    /// Generator torque of the last step [N·m] (generator side; the shaft torque for the
    /// other laws).
    pub torque: Real,
    /// Integral of the generator-speed error \[rad].
    pub integral: Real,
    /// The host's shaft torque [N·m] ("host" law).
    pub host_torque: Real,
}

/// One step's outcome: the speed and collective at its end, and the drive's memory (whose
/// torque was the step's: [`DriveState::shaft_torque`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveStep {
    /// Rotor speed at the end [rad/s].
    pub speed: Real,
    /// Collective at the end \[rad].
    pub collective: Real,
    /// The drive's memory at the end.
    pub state: DriveState,
}

/// Why a step failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveFailure {
    /// The aerodynamic torque was not finite.
    NotFinite,
    /// The rotor would stop or turn backwards.
    Stopped,
}

/// Steps the drive `settings` over `dt` \[s] from speed `speed` [rad/s] and collective
/// `collective` \[rad] with memory `state`; `aero(Ω)` is the aerodynamic torque driving the
/// rotor [N·m] (positive for a turbine, negative for a propeller) at speed Ω with the pitch held,
/// `aero_now` its value at `speed`.
pub fn step(
    settings: &DriveSettings,
    state: DriveState,
    (speed, collective): (Real, Real),
    dt: Real,
    aero_now: Real,
    mut aero: impl FnMut(Real) -> Option<Real>,
) -> Result<DriveStep, DriveFailure> {
    let mut state = if state.started {
        state
    } else {
        start(settings, state, speed, collective)
    };
    let ratio = settings.ratio();
    let measured = ratio * speed;
    state.filtered_speed = match &settings.law {
        TorqueLaw::Generator(Generator {
            filter: Some(corner),
            ..
        }) => {
            let alpha = (-dt * corner).exp();
            (1.0 - alpha) * measured + alpha * state.filtered_speed
        }
        _ => measured,
    };
    let shaft_torque = match &settings.law {
        TorqueLaw::Constant(q) => *q,
        TorqueLaw::Host => state.host_torque,
        TorqueLaw::Generator(g) => {
            let target = g.torque(state.filtered_speed, collective);
            let change = (target - state.torque).clamp(-g.max_rate * dt, g.max_rate * dt);
            state.torque += change;
            ratio * state.torque
        }
    };
    if !matches!(settings.law, TorqueLaw::Generator(_)) {
        state.torque = shaft_torque;
    }
    if !aero_now.is_finite() {
        return Err(DriveFailure::NotFinite);
    }
    let acceleration = |q: Real| (q - shaft_torque) / settings.inertia;
    let slope = acceleration(aero_now);
    let predicted = speed + dt * slope;
    if predicted.is_nan() || predicted <= 0.0 {
        return Err(DriveFailure::Stopped);
    }
    let aero_predicted = aero(predicted)
        .filter(|q| q.is_finite())
        .ok_or(DriveFailure::NotFinite)?;
    let end = speed + 0.5 * dt * (slope + acceleration(aero_predicted));
    if !(end > 0.0 && end.is_finite()) {
        return Err(DriveFailure::Stopped);
    }
    let collective = match settings.pitch_controller() {
        Some(p) => p.step(&mut state, collective, dt),
        None => collective,
    };
    Ok(DriveStep {
        speed: end,
        collective,
        state,
    })
}

/// The drive's memory at its first step, so that a rotor in equilibrium stays there: the filter
/// at the measured speed, the torque at its law's value, the integral at the pitch it holds.
fn start(settings: &DriveSettings, state: DriveState, speed: Real, collective: Real) -> DriveState {
    let filtered_speed = settings.ratio() * speed;
    let mut started = DriveState {
        started: true,
        filtered_speed,
        ..state
    };
    if let TorqueLaw::Generator(g) = &settings.law {
        started.torque = g.torque(filtered_speed, collective);
        if let Some(p) = &g.pitch {
            let limited = collective.clamp(p.limits[0], p.limits[1]);
            started.integral = limited / (p.gain(limited) * p.ki);
        }
    }
    started
}

impl DriveState {
    /// The shaft torque [N·m] (rotor side; positive: taken from the rotor) the drive of
    /// `settings` took over the step this memory is of (0 before any).
    pub fn shaft_torque(&self, settings: &DriveSettings) -> Real {
        settings.ratio() * self.torque
    }

    /// True if every number is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.filtered_speed,
            self.torque,
            self.integral,
            self.host_torque,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

impl Generator {
    /// The torque law at generator speed `speed` [rad/s] and collective `collective` \[rad]
    /// (before the rate limit) [N·m].
    pub fn torque(&self, speed: Real, collective: Real) -> Real {
        let q = if speed >= self.rated_speed || collective >= self.region3_pitch {
            self.rated_power / speed
        } else if speed <= self.cut_in {
            0.0
        } else if speed < self.region2 {
            self.ramp_slope * (speed - self.cut_in)
        } else if speed < self.transition {
            self.gain * speed * speed
        } else {
            self.transition_slope * (speed - self.synchronous)
        };
        q.min(self.max_torque)
    }
}

impl PitchController {
    /// The gain-scheduling factor G(θ) = 1/(1 + θ/θ_K).
    fn gain(&self, collective: Real) -> Real {
        1.0 / (1.0 + collective / self.gain_doubling)
    }

    /// The collective after one step of `dt` from `collective` on the filtered speed in
    /// `state` (whose error integral it updates, held within the pitch limits).
    fn step(&self, state: &mut DriveState, collective: Real, dt: Real) -> Real {
        let [low, high] = self.limits;
        let gain = self.gain(collective);
        let error = state.filtered_speed - self.reference;
        state.integral =
            (state.integral + error * dt).clamp(low / (gain * self.ki), high / (gain * self.ki));
        let command = (gain * (self.kp * error + self.ki * state.integral)).clamp(low, high);
        let rate = self.max_rate * dt;
        (collective + (command - collective).clamp(-rate, rate)).clamp(low, high)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{DriveConfig, DriveTorque, GeneratorConfig, PitchControlConfig};

    /// The NREL 5-MW baseline controller's published parameters (Jonkman et al. 2009, table
    /// 7-1 and the DISCON source).
    fn baseline(pitch: bool) -> DriveSettings {
        DriveSettings::from_config(&DriveConfig {
            inertia: 43_784_725.0,
            torque: DriveTorque::Generator,
            shaft_torque: 0.0,
            generator: Some(GeneratorConfig {
                gearbox_ratio: 97.0,
                cut_in_rpm: 670.0,
                region2_rpm: 871.0,
                optimal_gain: 0.025_576_4,
                rated_rpm: 1161.963,
                rated_power: 5_296_610.0,
                slip_percent: 10.0,
                max_torque: Some(47_402.91),
                max_torque_rate: Some(15_000.0),
                region3_pitch_deg: 1.0,
                filter_hz: Some(0.25),
            }),
            pitch_control: pitch.then_some(PitchControlConfig {
                reference_rpm: 1173.7,
                kp: 0.018_826_81,
                ki: 0.008_068_634,
                gain_doubling_deg: Some(6.302_336),
                limits_deg: [0.0, 90.0],
                max_rate_deg_per_s: Some(8.0),
            }),
        })
    }

    fn generator(settings: &DriveSettings) -> &Generator {
        match &settings.law {
            TorqueLaw::Generator(g) => g,
            _ => unreachable!(),
        }
    }

    #[test]
    fn the_torque_law_has_the_published_regions() {
        let s = baseline(false);
        let g = generator(&s);
        let rpm = std::f64::consts::TAU / 60.0;
        // The published gain in N·m/(rad/s)² (VS_Rgn2K 2.332287), the transition's
        // synchronous speed at 10 % slip below rated.
        assert!((g.gain - 2.332_287).abs() < 2e-6, "{}", g.gain);
        assert!((g.synchronous - 121.6805 / 1.1).abs() < 1e-3);
        let transition_rpm = g.transition / rpm;
        assert!(
            (1120.0..1162.0).contains(&transition_rpm),
            "{transition_rpm}"
        );
        assert_eq!(g.torque(600.0 * rpm, 0.0), 0.0);
        // Half-way up the cut-in ramp: half the optimal torque at its end.
        let mid = 0.5 * (g.cut_in + g.region2);
        let expected = 0.5 * g.gain * g.region2 * g.region2;
        assert!((g.torque(mid, 0.0) - expected).abs() < 1e-9 * expected);
        // The optimal curve: k Ω².
        let w = 1000.0 * rpm;
        assert!((g.torque(w, 0.0) - g.gain * w * w).abs() < 1e-9);
        // Continuous where the curve meets the transition line.
        let (below, above) = (
            g.torque(g.transition * (1.0 - 1e-12), 0.0),
            g.torque(g.transition, 0.0),
        );
        assert!((below - above).abs() < 1e-6 * above, "{below} {above}");
        // Constant power above rated or once pitched.
        assert!((g.torque(1200.0 * rpm, 0.0) * 1200.0 * rpm - 5_296_610.0).abs() < 1e-6);
        // Pitched past region3_pitch at 1000 rpm: rated power's 50.6 kN·m, held at the most.
        assert_eq!(g.torque(1000.0 * rpm, 2f64.to_radians()), 47_402.91);
        let pitched = g.torque(1100.0 * rpm, 2f64.to_radians());
        assert!((pitched - 5_296_610.0 / (1100.0 * rpm)).abs() < 1e-9);
    }

    #[test]
    fn a_balanced_rotor_stays_and_an_unbalanced_one_follows_its_inertia() {
        // Constant torques: the closed form Ω(t) = Ω0 + (Q_a − Q_s) t / J exactly (Heun is exact
        // for a constant right-hand side).
        let settings = DriveSettings {
            inertia: 2.0,
            law: TorqueLaw::Constant(3.0),
        };
        let mut state = DriveState::default();
        let mut speed = 10.0;
        for _ in 0..100 {
            let s = step(&settings, state, (speed, 0.1), 0.01, 5.0, |_| Some(5.0)).unwrap();
            (speed, state) = (s.speed, s.state);
        }
        assert!((speed - (10.0 + 1.0)).abs() < 1e-12, "{speed}");
        // A linear torque Q_a = c (Ω* − Ω) relaxes as e^(−ct/J); Heun's error is O(dt²).
        let errors: Vec<Real> = [0.02, 0.01_f64]
            .iter()
            .map(|&dt| {
                let settings = DriveSettings {
                    inertia: 1.0,
                    law: TorqueLaw::Constant(0.0),
                };
                let q = |w: Real| 2.0 * (20.0 - w);
                let (mut speed, mut state) = (10.0, DriveState::default());
                let steps = (1.0 / dt).round() as usize;
                for _ in 0..steps {
                    let s =
                        step(&settings, state, (speed, 0.0), dt, q(speed), |w| Some(q(w))).unwrap();
                    (speed, state) = (s.speed, s.state);
                }
                (speed - (20.0 - 10.0 * (-2.0f64).exp())).abs()
            })
            .collect();
        let order = (errors[0] / errors[1]).log2();
        assert!((order - 2.0).abs() < 0.05, "{errors:?} order {order}");
    }

    #[test]
    fn the_pitch_controller_holds_an_equilibrium_and_pitches_against_overspeed() {
        let s = baseline(true);
        let rpm = std::f64::consts::TAU / 60.0;
        let omega = 1173.7 / 97.0 * rpm;
        // At the reference speed and a pitch it holds, with the aerodynamic torque balancing
        // the generator's: nothing moves.
        let theta = 10f64.to_radians();
        let shaft = 97.0 * 5_296_610.0 / (1173.7 * rpm);
        let held = step(
            &s,
            DriveState::default(),
            (omega, theta),
            0.01,
            shaft,
            |_| Some(shaft),
        )
        .unwrap();
        assert!((held.speed - omega).abs() < 1e-12 * omega);
        assert!((held.collective - theta).abs() < 1e-15);
        // 5 % overspeed: the proportional term pitches up at once, within the rate limit.
        let state = held.state;
        let fast = step(&s, state, (1.05 * omega, theta), 0.01, shaft, |_| {
            Some(shaft)
        })
        .unwrap();
        let rate = (fast.collective - theta) / 0.01;
        assert!(
            rate > 0.0 && rate <= 8f64.to_radians() * (1.0 + 1e-12),
            "{rate}"
        );
    }
}
