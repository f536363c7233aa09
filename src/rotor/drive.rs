//! A rotor's drive train as configured, in SI units and radians: its inertia and what takes
//! torque from the shaft (the dynamics that use them are [`crate::physics::drive`]).

use crate::config::{DriveConfig, DriveTorque, GeneratorConfig, PitchControlConfig};
use crate::util::math::Real;

/// rev/min in rad/s.
const RPM: Real = std::f64::consts::TAU / 60.0;

/// A rotor's drive train.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveSettings {
    /// Inertia J about the shaft, referred to the rotor speed [kg·m²].
    pub inertia: Real,
    /// What takes the shaft torque.
    pub law: TorqueLaw,
}

/// What takes torque from the shaft.
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueLaw {
    /// A constant shaft torque [N·m] (positive: taken from the rotor).
    Constant(Real),
    /// A variable-speed generator, with an optional pitch controller.
    Generator(Generator),
    /// The host's torque, set each step.
    Host,
}

/// A variable-speed generator after the NREL 5-MW baseline controller (Jonkman et al. 2009,
/// § 7.1), generator (high-speed) side: speeds [rad/s], torques [N·m].
#[derive(Clone, Debug, PartialEq)]
pub struct Generator {
    /// Gearbox ratio N (generator speed over rotor speed).
    pub ratio: Real,
    /// Cut-in speed: no torque below.
    pub cut_in: Real,
    /// Start of the optimal curve.
    pub region2: Real,
    /// Optimal gain k of Q = k Ω_g² [N·m/(rad/s)²].
    pub gain: Real,
    /// Rated speed.
    pub rated_speed: Real,
    /// Rated power \[W].
    pub rated_power: Real,
    /// Synchronous speed of the transition (rated speed over 1 + slip).
    pub synchronous: Real,
    /// Where the optimal curve meets the transition line.
    pub transition: Real,
    /// Slope of the cut-in ramp [N·m/(rad/s)].
    pub ramp_slope: Real,
    /// Slope of the transition [N·m/(rad/s)].
    pub transition_slope: Real,
    /// Largest torque.
    pub max_torque: Real,
    /// Largest torque rate [N·m/s].
    pub max_rate: Real,
    /// Pitch above which the torque holds rated power \[rad].
    pub region3_pitch: Real,
    /// Corner frequency of the speed filter [rad/s], if any.
    pub filter: Option<Real>,
    /// The collective-pitch speed controller, if any.
    pub pitch: Option<PitchController>,
}

/// A gain-scheduled collective-pitch PI controller on the generator speed.
#[derive(Clone, Debug, PartialEq)]
pub struct PitchController {
    /// Reference generator speed [rad/s].
    pub reference: Real,
    /// Proportional gain at zero pitch \[s].
    pub kp: Real,
    /// Integral gain at zero pitch.
    pub ki: Real,
    /// Pitch where the gain has halved \[rad] (∞: no scheduling).
    pub gain_doubling: Real,
    /// Pitch limits \[rad].
    pub limits: [Real; 2],
    /// Largest pitch rate [rad/s].
    pub max_rate: Real,
}

impl DriveSettings {
    /// The settings of a (checked) drive configuration.
    pub fn from_config(config: &DriveConfig) -> Self {
        let law = match (config.torque, &config.generator) {
            (DriveTorque::Generator, Some(g)) => {
                TorqueLaw::Generator(Generator::new(g, config.pitch_control.as_ref()))
            }
            (DriveTorque::Host, _) => TorqueLaw::Host,
            _ => TorqueLaw::Constant(config.shaft_torque),
        };
        DriveSettings {
            inertia: config.inertia,
            law,
        }
    }

    /// The pitch controller, if the drive has one.
    pub fn pitch_controller(&self) -> Option<&PitchController> {
        match &self.law {
            TorqueLaw::Generator(g) => g.pitch.as_ref(),
            _ => None,
        }
    }

    /// The gearbox ratio N (1 without a generator).
    pub fn ratio(&self) -> Real {
        match &self.law {
            TorqueLaw::Generator(g) => g.ratio,
            _ => 1.0,
        }
    }
}

impl Generator {
    fn new(g: &GeneratorConfig, pitch: Option<&PitchControlConfig>) -> Self {
        let (cut_in, region2, rated) = (g.cut_in_rpm * RPM, g.region2_rpm * RPM, g.rated_rpm * RPM);
        // k [N·m/rpm²] in N·m/(rad/s)².
        let gain = g.optimal_gain / (RPM * RPM);
        let synchronous = rated / (1.0 + 0.01 * g.slip_percent);
        let ramp_slope = gain * region2 * region2 / (region2 - cut_in);
        let transition_slope = g.rated_power / rated / (rated - synchronous);
        // Where k Ω² meets the transition line (the smaller root), else at synchronous speed.
        let transition = if gain == 0.0 {
            synchronous
        } else {
            let s = transition_slope;
            let discriminant = (s * (s - 4.0 * gain * synchronous)).max(0.0);
            (s - discriminant.sqrt()) / (2.0 * gain)
        };
        Generator {
            ratio: g.gearbox_ratio,
            cut_in,
            region2,
            gain,
            rated_speed: rated,
            rated_power: g.rated_power,
            synchronous,
            transition,
            ramp_slope,
            transition_slope,
            max_torque: g.max_torque.unwrap_or(Real::INFINITY),
            max_rate: g.max_torque_rate.unwrap_or(Real::INFINITY),
            region3_pitch: g.region3_pitch_deg.to_radians(),
            filter: g.filter_hz.map(|f| f * std::f64::consts::TAU),
            pitch: pitch.map(|p| PitchController {
                reference: p.reference_rpm * RPM,
                kp: p.kp,
                ki: p.ki,
                gain_doubling: p.gain_doubling_deg.map_or(Real::INFINITY, f64::to_radians),
                limits: [p.limits_deg[0].to_radians(), p.limits_deg[1].to_radians()],
                max_rate: p.max_rate_deg_per_s.map_or(Real::INFINITY, f64::to_radians),
            }),
        }
    }
}
