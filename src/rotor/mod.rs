//! A rotor as its configuration describes it, immutable once the model is built: blade,
//! airfoils, speed, initial pose and pitch, flapping, tip loss, loading, cell selection,
//! coupling and trim settings. Uses [`crate::config`] and the layers below it.
//!
//! Where its disk is and which cells it covers is a [`crate::disk::Disk`]; the physics that
//! uses these settings is [`crate::physics`]; what the last evaluation gave is the model's.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub mod blade;
pub mod coupling;
pub mod drive;
pub mod flap;
pub mod line;
pub mod selection;
pub mod tip_loss;
pub mod trim;

pub use blade::{Blade, Flapping, Pitch, Section, Station};
pub use coupling::{Coupling, VelocityAt};
pub use drive::{DriveSettings, TorqueLaw};
pub use flap::{FlapModel, FlapSettings};
pub use line::LineSettings;
pub use selection::Selection;
pub use tip_loss::TipLoss;
pub use trim::{FirstTarget, TargetKind, TrimMode, TrimReference, TrimSettings};

use crate::airfoil::compressibility::Compressibility;
use crate::airfoil::format;
use crate::airfoil::Airfoil;
use crate::config::{DiskMode, LoadingKind, RotorConfig, TipLossModel};
use crate::geometry::frames::DiskFrame;
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};

/// Fluid properties used by every rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Density where the host passes none [kg/m³].
    pub density: Real,
    /// Dynamic viscosity [Pa·s].
    pub viscosity: Real,
    /// Speed of sound [m/s].
    pub speed_of_sound: Real,
    /// Gravity, global frame [m/s²] (zero: none).
    pub gravity: Vector3,
}

/// A rotor's configuration, as the model uses it.
#[derive(Clone, Debug)]
pub struct Rotor {
    /// Name from the configuration.
    pub(crate) name: String,
    /// Disk frame at the configured pose.
    pub(crate) frame: DiskFrame,
    /// Blade geometry.
    pub(crate) blade: Blade,
    /// Airfoils referenced by the blade stations.
    pub(crate) airfoils: Vec<Arc<Airfoil>>,
    /// Smallest tabulated Cd of each airfoil (the floor kept under the tip-loss-scaled Cd).
    pub(crate) min_cd: Vec<Real>,
    /// The Cl correction of each airfoil for the local Mach number (none for tables with a
    /// Mach axis).
    pub(crate) compressibility: Vec<Compressibility>,
    /// Number of blades.
    pub(crate) blades: u32,
    /// Rotational speed Ω [rad/s].
    pub(crate) omega: Real,
    /// Slab thickness of the embedded disk [m] (0 for a floating disk without one).
    pub(crate) thickness: Real,
    /// Blade pitch at the start.
    pub(crate) pitch: Pitch,
    /// Blade motion: flapping model, hinge, spring, inertia, δ3.
    pub(crate) flap: FlapSettings,
    /// Tip-loss model.
    pub(crate) tip_loss: TipLoss,
    /// Root-loss tuning coefficient, if root loss is on.
    pub(crate) root_loss: Option<Real>,
    /// Multiply Cd by the loss factor too.
    pub(crate) loss_on_drag: bool,
    /// Use |u| including the radial component for Mach and Reynolds numbers.
    pub(crate) radial_in_mach_reynolds: bool,
    /// Report propeller coefficients.
    pub(crate) propeller: bool,
    /// Report turbine coefficients.
    pub(crate) turbine: bool,
    /// Advance speed for J and η [m/s].
    pub(crate) advance_speed: Option<Real>,
    /// Cell selection rule.
    pub(crate) selection: Selection,
    /// Twist at the collective's reference station [rad], subtracted from every twist.
    pub(crate) twist_reference: Real,
    /// Trim settings.
    pub(crate) trim: TrimSettings,
    /// How the disk is loaded.
    pub(crate) loading: Loading,
    /// How its forces and velocities meet the host's cells.
    pub(crate) coupling: Coupling,
    /// Its drive train, if its speed follows its torques in time.
    pub(crate) drive: Option<DriveSettings>,
    /// Its actuator line, if it acts as one (else as a disk).
    pub(crate) line: Option<LineSettings>,
}

/// How a rotor's disk is loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum Loading {
    /// Blade elements with airfoil tables.
    Bet,
    /// Thrust coefficient spread evenly over the annulus.
    UniformCt(Real),
    /// dCT/d(r/R) and dCQ/d(r/R) tabulated over r/R, linear between points, zero outside.
    Radial {
        /// Stations r/R, strictly increasing.
        r_over_r: Vec<Real>,
        /// dCT/d(r/R) at the stations.
        dct_dr: Vec<Real>,
        /// dCQ/d(r/R) at the stations.
        dcq_dr: Vec<Real>,
    },
    /// A propeller's K_T(J), K_Q(J), shaped radially as Goldstein's optimum.
    PropellerCurve(Curve),
    /// A turbine's C_T(U), C_P(U) on the disk-averaged velocity U [m/s], spread evenly.
    CtCurve(Curve),
}

/// A performance curve: two coefficients against one variable, linear between points and
/// held at the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The variable (J, or U [m/s]), strictly increasing.
    pub x: Vec<Real>,
    /// The thrust coefficient at each point (K_T or C_T).
    pub thrust: Vec<Real>,
    /// The torque or power coefficient at each point (K_Q or C_P).
    pub torque: Vec<Real>,
}

impl Curve {
    /// The two coefficients at `x` (held at the table's ends).
    pub fn at(&self, x: Real) -> (Real, Real) {
        let last = self.x.len() - 1;
        let x = x.clamp(self.x[0], self.x[last]);
        let i = self.x.partition_point(|v| *v <= x).clamp(1, last);
        let t = (x - self.x[i - 1]) / (self.x[i] - self.x[i - 1]);
        let lerp = |v: &[Real]| (1.0 - t) * v[i - 1] + t * v[i];
        (lerp(&self.thrust), lerp(&self.torque))
    }
}

/// Loads airfoil files once per path.
#[derive(Default)]
pub(crate) struct AirfoilCache(BTreeMap<PathBuf, Arc<Airfoil>>);

impl AirfoilCache {
    fn get(&mut self, path: &Path) -> Result<Arc<Airfoil>> {
        if let Some(a) = self.0.get(path) {
            return Ok(a.clone());
        }
        let airfoil = Arc::new(format::load(path, None)?);
        self.0.insert(path.to_path_buf(), airfoil.clone());
        Ok(airfoil)
    }
}

/// The blade-motion settings of a (checked) rotor configuration; the Lock number gives
/// Iβ = ρ·2π·c₇₅·R⁴/γ and, for a uniform blade, Sβ = 3Iβ/(2L), L = R(1 − e); without
/// `blade_mass` the blade is taken as uniform, m_b = 2Sβ/L.
fn flap_settings(config: &RotorConfig, blade: &Blade, density: Real) -> FlapSettings {
    let f = &config.flapping;
    let radius = config.tip_radius;
    let hinge_offset = f.hinge_offset * radius;
    let (inertia, mass_moment) = match (f.flap_inertia, f.flap_moment, f.lock_number) {
        (_, _, Some(lock)) => {
            let chord = blade.section(0.75 * radius).chord;
            let inertia = density * std::f64::consts::TAU * chord * radius.powi(4) / lock;
            (inertia, 1.5 * inertia / (radius - hinge_offset))
        }
        (inertia, moment, None) => (inertia.unwrap_or(0.0), moment.unwrap_or(0.0)),
    };
    let precone = f.precone_deg.to_radians();
    let gimbal = f.model == FlapModel::Gimbal;
    let initial = Flapping {
        // A gimbal's coning is its precone.
        coning: if gimbal {
            precone
        } else {
            f.coning_deg.to_radians()
        },
        cos: f.cos_deg.to_radians(),
        sin: f.sin_deg.to_radians(),
    };
    // A gimbal's hub springs act as 2K/N_b per blade.
    let per_blade = |k: Real| {
        if gimbal {
            2.0 * k / config.blades as Real
        } else {
            k
        }
    };
    // A uniform blade of length L = R(1 − e): Sβ = m_b L/2.
    let length = radius - hinge_offset;
    let blade_mass = f.blade_mass.unwrap_or(2.0 * mass_moment / length);
    // The blade's aerodynamic flap stiffness ρ·2π·c₇₅·R⁴·Ω²/8 (γ Iβ Ω²/8).
    let omega = config.rpm * std::f64::consts::TAU / 60.0;
    let chord = blade.section(0.75 * radius).chord;
    let aerodynamic =
        density * std::f64::consts::TAU * chord * radius.powi(4) * omega * omega / 8.0;
    FlapSettings {
        model: f.model,
        initial,
        hinge_offset,
        spring: per_blade(f.spring),
        hub_spring: if gimbal { f.spring } else { 0.0 },
        precone,
        inertia,
        mass_moment,
        blade_mass,
        stop: f.stop_deg.map(f64::to_radians),
        stop_spring: f.stop_spring.map_or(100.0 * aerodynamic, per_blade),
        tan_delta3: f.delta3_deg.to_radians().tan(),
        velocity: f.velocity,
    }
}

/// The airfoils of a rotor's configuration, in the order of its `airfoils` keys, each loaded
/// once per path (`index` names the rotor in messages).
fn load_airfoils(
    config: &RotorConfig,
    index: usize,
    base_dir: &Path,
    cache: &mut AirfoilCache,
    origin: &str,
) -> Result<Vec<Arc<Airfoil>>> {
    config
        .airfoils
        .iter()
        .map(|(name, file)| {
            cache.get(&base_dir.join(file)).map_err(|e| Error::Airfoil {
                origin: origin.to_string(),
                key: format!("rotors[{index}].airfoils.{name}"),
                source: Box::new(e),
            })
        })
        .collect()
}

/// The blade of a (checked) rotor configuration: its stations, root and tip.
fn blade(config: &RotorConfig) -> Blade {
    let names: Vec<&String> = config.airfoils.keys().collect();
    let stations = config
        .blade
        .iter()
        .flat_map(|b| &b.stations)
        .map(|s| Station {
            r_over_r: s.r_over_r,
            chord: s.chord,
            twist: s.twist_deg.to_radians(),
            airfoil: names
                .iter()
                .position(|n| **n == s.airfoil)
                .expect("checked by the configuration"),
        })
        .collect();
    Blade::new(stations, loaded_root(config), config.tip_radius)
}

/// Where the loaded span starts \[m]: the root cut-out, or the flap hinge of a hinged rotor
/// whose cut-out lies inside it (the span inside the hinge does not flap with the blade: it
/// is the hub's, and carries no load).
fn loaded_root(config: &RotorConfig) -> Real {
    let hinge = config.flapping.hinge_offset * config.tip_radius;
    if config.flapping.model == FlapModel::Hinged && config.root_radius < hinge {
        hinge
    } else {
        config.root_radius
    }
}

/// What the configuration leaves for the user to know, if anything: a root cut-out inside
/// the flap hinge (the loaded span then starts at the hinge).
pub(crate) fn configuration_note(config: &RotorConfig) -> Option<String> {
    let root = loaded_root(config);
    (root > config.root_radius).then(|| {
        format!(
            "rotor \"{}\": root_radius {} m lies inside the flap hinge at {root} m; the span inside the hinge does not flap with the blade, so the loaded span starts at the hinge (give root_radius ≥ {root} to silence this)",
            config.name, config.root_radius
        )
    })
}

/// The disk frame at the configured pose (pitch and bank, or a normal).
fn frame(config: &RotorConfig) -> DiskFrame {
    let centre = Point3::from(config.centre);
    let (pitch, bank) = match config.normal {
        Some(n) => DiskFrame::angles_from_normal(Vector3::from(n)).expect("checked non-zero"),
        None => (
            config.pitch_deg.unwrap_or(0.0).to_radians(),
            config.bank_deg.unwrap_or(0.0).to_radians(),
        ),
    };
    DiskFrame::from_angles(centre, pitch, bank, config.rotation)
}

/// The configured tip-loss model.
fn tip_loss(config: &RotorConfig) -> TipLoss {
    match config.tip_loss.model {
        TipLossModel::None => TipLoss::None,
        TipLossModel::Quadratic => TipLoss::Quadratic {
            limit: config.tip_loss.limit,
        },
        TipLossModel::Prandtl => TipLoss::Prandtl {
            tuning: config.tip_loss.tuning,
        },
    }
}

/// How the configuration loads the disk: blade elements, or a prescribed uniform or radial
/// loading.
fn loading(config: &RotorConfig) -> Loading {
    let (LoadingKind::Prescribed, Some(p)) = (config.loading, &config.prescribed) else {
        return Loading::Bet;
    };
    if let Some(c) = &p.propeller_curve {
        return Loading::PropellerCurve(Curve {
            x: c.advance_ratio.clone(),
            thrust: c.kt.clone(),
            torque: c.kq.clone(),
        });
    }
    if let Some(c) = &p.ct_curve {
        return Loading::CtCurve(Curve {
            x: c.speed.clone(),
            thrust: c.ct.clone(),
            torque: c.cp.clone(),
        });
    }
    match p.uniform_ct {
        Some(ct) => Loading::UniformCt(ct),
        None => Loading::Radial {
            r_over_r: p.r_over_r.clone(),
            dct_dr: p.dct_dr.clone(),
            dcq_dr: if p.dcq_dr.is_empty() {
                vec![0.0; p.r_over_r.len()]
            } else {
                p.dcq_dr.clone()
            },
        },
    }
}

impl Rotor {
    /// Builds a rotor from its (checked) configuration; `index` is its place in `rotors` and
    /// `base_dir` the folder relative airfoil paths resolve against.
    pub(crate) fn from_config(
        config: &RotorConfig,
        index: usize,
        base_dir: &Path,
        cache: &mut AirfoilCache,
        origin: &str,
        density: Real,
    ) -> Result<Rotor> {
        let airfoils = load_airfoils(config, index, base_dir, cache, origin)?;
        let blade = blade(config);
        let flap = flap_settings(config, &blade, density);
        let twist_reference = config
            .pitch
            .collective_reference_r_over_r
            .map_or(0.0, |x| blade.section(x * config.tip_radius).twist);
        Ok(Rotor {
            name: config.name.clone(),
            frame: frame(config),
            blade,
            min_cd: airfoils.iter().map(|a| a.min_cd()).collect(),
            compressibility: airfoils
                .iter()
                .map(|a| {
                    if a.cl().depends_on_mach() {
                        Compressibility::None
                    } else {
                        config.compressibility
                    }
                })
                .collect(),
            airfoils,
            blades: config.blades,
            omega: config.rpm * std::f64::consts::TAU / 60.0,
            thickness: config.thickness.unwrap_or(0.0),
            pitch: Pitch {
                collective: config.pitch.collective_deg.to_radians(),
                cyclic_cos: config.pitch.cyclic_cos_deg.to_radians(),
                cyclic_sin: config.pitch.cyclic_sin_deg.to_radians(),
            },
            flap,
            tip_loss: tip_loss(config),
            root_loss: config.tip_loss.root_loss.then_some(config.tip_loss.tuning),
            loss_on_drag: config.tip_loss.apply_to_drag,
            radial_in_mach_reynolds: config.radial_velocity_in_mach_reynolds,
            propeller: config.propeller,
            turbine: config.turbine,
            advance_speed: config.advance_speed,
            selection: match (config.mode, &config.cells) {
                (DiskMode::Floating, _) => Selection::Floating(config.coverage),
                (DiskMode::Embedded, Some(list)) => Selection::List(list.clone(), config.coverage),
                (DiskMode::Embedded, None) => Selection::Slab(config.coverage),
            },
            twist_reference,
            coupling: Coupling {
                spread_cells: config.coupling.spread_cells,
                velocity: config.coupling.velocity,
            },
            loading: loading(config),
            drive: config.drive.as_ref().map(DriveSettings::from_config),
            line: (config.actuator == crate::config::Actuator::Line)
                .then(|| LineSettings::from_config(&config.line.clone().unwrap_or_default())),
            trim: TrimSettings::from_config(
                &config.trim,
                config.flapping.model,
                &TrimReference {
                    speed: config.rpm * std::f64::consts::TAU / 60.0,
                    radius: config.tip_radius,
                    density,
                },
            ),
        })
    }

    /// Name from the configuration.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// True for a power-extracting rotor (`"turbine": true`).
    pub fn is_turbine(&self) -> bool {
        self.turbine
    }

    /// Tip radius R \[m].
    pub fn tip_radius(&self) -> Real {
        self.blade.tip_radius
    }

    /// Root radius (inner edge of the loaded span) \[m].
    pub fn root_radius(&self) -> Real {
        self.blade.root_radius
    }

    /// Number of blades N_b.
    pub fn blades(&self) -> u32 {
        self.blades
    }

    /// Rotational speed Ω [rad/s].
    pub fn omega(&self) -> Real {
        self.omega
    }

    /// Tip speed ΩR [m/s].
    pub fn tip_speed(&self) -> Real {
        self.omega * self.blade.tip_radius
    }

    /// Slab thickness of an embedded disk \[m] (0 where the configuration gives none).
    pub fn thickness(&self) -> Real {
        self.thickness
    }

    /// The disk frame at the configured pose (the current one is the model's disk).
    pub fn initial_frame(&self) -> &DiskFrame {
        &self.frame
    }

    /// The blade pitch the configuration starts from.
    pub fn initial_pitch(&self) -> Pitch {
        self.pitch
    }

    /// The trim settings from the configuration.
    pub fn trim_settings(&self) -> TrimSettings {
        self.trim
    }

    /// The blade-motion settings (flapping model, hinge, spring, inertia, δ3).
    pub fn flap_settings(&self) -> &FlapSettings {
        &self.flap
    }

    /// True if the rotor is a floating disk (it needs the cells' geometry).
    pub fn is_floating(&self) -> bool {
        matches!(self.selection, Selection::Floating(_))
    }

    /// True for a rotor that reports propeller coefficients.
    pub fn is_propeller(&self) -> bool {
        self.propeller
    }

    /// The airfoils, in the order of the configuration's `airfoils` keys.
    pub fn airfoils(&self) -> &[Arc<Airfoil>] {
        &self.airfoils
    }

    /// The tip-loss model.
    pub fn tip_loss(&self) -> TipLoss {
        self.tip_loss
    }

    /// How the disk is loaded (blade elements or a prescribed actuator-disk loading).
    pub fn loading(&self) -> &Loading {
        &self.loading
    }

    /// Its drive train, if its speed follows its torques in time.
    pub fn drive(&self) -> Option<&DriveSettings> {
        self.drive.as_ref()
    }

    /// Its actuator line, if it acts as one.
    pub fn line(&self) -> Option<&LineSettings> {
        self.line.as_ref()
    }
}
