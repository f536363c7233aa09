//! The configuration's schema: the structs serde reads, with their defaults. The doc comment of
//! each field is its entry in the configuration reference (units, range, default).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::reference::{Documented, Table};
use crate::airfoil::compressibility::Compressibility;
use crate::documented;
use crate::geometry::frames::RotationSense;

documented! {
/// The whole configuration.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Fluid properties. Default: air at sea level.
    #[serde(default)]
    pub fluid: FluidConfig,
    /// Worker threads for source evaluation. Default: all cores (Rust API), 1 (C API).
    #[serde(default)]
    pub threads: Option<usize>,
    /// The rotors; at least one.
    pub rotors: Vec<RotorConfig>,
    /// Case files only: the flow a `vbm run` case runs in (the program's `FlowConfig`). A
    /// library host ignores it.
    #[serde(default)]
    pub flow: Option<serde_json::Value>,
    /// Case files only: where a `vbm run` case writes its outputs (the program's
    /// `OutputConfig`). A library host ignores it.
    #[serde(default)]
    pub output: Option<serde_json::Value>,
}
}

documented! {
/// Fluid properties.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidConfig {
    /// Density [kg/m³], used where the host passes no density. Default 1.225.
    #[serde(default = "default_density")]
    pub density: f64,
    /// Dynamic viscosity [Pa·s], for the Reynolds number. Default 1.81e-5.
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    /// Speed of sound [m/s], for the Mach number. Default 340.3.
    #[serde(default = "default_speed_of_sound")]
    pub speed_of_sound: f64,
    /// Gravity [m/s²], a vector in the global frame (e.g. [0, 0, −9.81]): the blades' weight
    /// in the flap equations and the hub loads of hinged and gimballed rotors. Default none.
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
}
}

impl Default for FluidConfig {
    fn default() -> Self {
        FluidConfig {
            density: default_density(),
            viscosity: default_viscosity(),
            speed_of_sound: default_speed_of_sound(),
            gravity: None,
        }
    }
}

fn default_density() -> f64 {
    1.225
}
fn default_viscosity() -> f64 {
    1.81e-5
}
fn default_speed_of_sound() -> f64 {
    340.3
}
fn default_tip_loss_limit() -> f64 {
    0.96
}
fn default_tuning() -> f64 {
    1.0
}

/// How a rotor finds its cells.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DiskMode {
    /// The cells whose centre lies in the disk slab |n·(x − c)| ≤ thickness/2, root ≤ r ≤ tip
    /// (or the cells listed in `cells`); each gets ΔS = V / thickness.
    #[default]
    Embedded,
    /// The cells the disk surface cuts, found from the cell geometry the host registers (boxes or
    /// polyhedra); each gets ΔS = the disk area inside it, exactly.
    Floating,
}

/// Which flapping model a rotor uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FlapModel {
    /// β given by the configuration and never changed.
    #[default]
    Prescribed,
    /// Each blade on its own hinge (articulated, or a hingeless blade's equivalent hinge).
    Hinged,
    /// All blades tilt together on a gimbal (no individual coning).
    Gimbal,
}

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
    /// How many pitch angles the trim moves: 0, 1 (collective) or 3.
    pub fn unknowns(self) -> usize {
        match self {
            TrimMode::None => 0,
            TrimMode::Thrust => 1,
            TrimMode::Full => 3,
        }
    }
}

/// Where a blade element reads the host's velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VelocityAt {
    /// At the disk cell's centre.
    Cell,
    /// At the disk plane: linear between the nearest cells of its column on either side (and,
    /// without spreading, the force shared by the same cells with the same weights).
    Plane,
    /// Around the disk cell: linear, at its centre, between the nearest cells of its column on
    /// either side of it (the cell itself left out), so that the blade element reads the mean
    /// of the flow entering and leaving its force.
    Around,
}

/// What to do when part of a floating disk lies outside every cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoveragePolicy {
    /// Record a warning with the uncovered fraction (the model's `warnings`).
    #[default]
    Warn,
    /// Fail the location with an error.
    Error,
}

documented! {
/// One rotor.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorConfig {
    /// Name, used in reports and outputs. Required.
    pub name: String,
    /// Hub position \[m]. Required.
    pub centre: [f64; 3],
    /// Disk pitch angle about the global Y axis \[deg], applied first. Default 0.
    #[serde(default)]
    pub pitch_deg: Option<f64>,
    /// Disk bank angle about the turned x' axis \[deg], applied second. Default 0.
    #[serde(default)]
    pub bank_deg: Option<f64>,
    /// Disk normal (thrust direction), instead of pitch_deg/bank_deg. Default: none.
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
    /// Tip radius R \[m] (> 0). Required.
    pub tip_radius: f64,
    /// Root (hub cut-out) radius \[m], 0 ≤ root < tip. Default 0.
    #[serde(default)]
    pub root_radius: f64,
    /// Thickness of the embedded disk slab \[m] (> 0). Required for the embedded mode, except
    /// on the inflow models (uniform, BEMT, Pitt–Peters), whose runner places the disk points
    /// itself.
    #[serde(default)]
    pub thickness: Option<f64>,
    /// Number of blades (≥ 1). Required.
    pub blades: u32,
    /// Rotational speed [rev/min] (> 0). Required.
    pub rpm: f64,
    /// Sense of rotation about the normal: "ccw" (right-handed) or "cw". Default "ccw".
    #[serde(default)]
    pub rotation: RotationSense,
    /// How the disk cells are found: "embedded" or "floating". Default "embedded".
    #[serde(default)]
    pub mode: DiskMode,
    /// "warn" or "error" when the disk cells do not cover the annulus: part of a floating disk
    /// outside the mesh, or an embedded slab whose cells stand for more or less than the
    /// annulus area by over 5 % (Σ V/t against π(R² − r₀²)). A disk that selects no cell is
    /// always an error. Default "warn".
    #[serde(default)]
    pub coverage: CoveragePolicy,
    /// Explicit disk cells (0-based indices into the host's cells) for the embedded mode, instead
    /// of the slab test. Default: none.
    #[serde(default)]
    pub cells: Option<Vec<usize>>,
    /// How the disk is loaded: "bet" (blade elements with airfoil tables) or "prescribed" (an
    /// actuator disk with the loading of `prescribed`). Default "bet".
    #[serde(default)]
    pub loading: LoadingKind,
    /// The loading of a prescribed disk: a radial table or a uniform CT.
    #[serde(default)]
    pub prescribed: Option<PrescribedConfig>,
    /// Blade geometry. Required for "bet" loading.
    #[serde(default)]
    pub blade: Option<BladeConfig>,
    /// Airfoil files by name (relative paths resolve against the configuration's folder).
    /// Required for "bet" loading: every station's airfoil must be listed.
    #[serde(default)]
    pub airfoils: BTreeMap<String, String>,
    /// Blade pitch. Default: all zero.
    #[serde(default)]
    pub pitch: PitchConfig,
    /// Blade flapping: prescribed, hinged or gimbal. Default: prescribed, all zero.
    #[serde(default)]
    pub flapping: FlappingConfig,
    /// Tip and root loss. Default: no loss.
    #[serde(default)]
    pub tip_loss: TipLossConfig,
    /// Trim to target coefficients. Default: no trim.
    #[serde(default)]
    pub trim: TrimConfig,
    /// Report propeller coefficients (CT = T/(ρn²D⁴), CP, J, η) as well. Default false.
    #[serde(default)]
    pub propeller: bool,
    /// A wind or tidal turbine: report its tip-speed ratio λ = ΩR/V, CP = −P/(½ρπR²V³) and
    /// CT = −T/(½ρπR²V²) on the free stream V (`advance_speed`, the wind arriving against the
    /// disk normal, which points upstream) as well. Default false.
    #[serde(default)]
    pub turbine: bool,
    /// Flight (advance) speed V [m/s] for the propeller advance ratio J = V/(nD) and
    /// efficiency η = TV/P (a turbine's wind; a propeller curve's V), where the host does not know the flight: `vbm run` (standalone
    /// and built-in solver) takes V from the free stream's axial component instead, a library
    /// host may set it with `Model::set_rotor_advance_speed`. Default: none (J and η not
    /// reported unless the host sets V).
    #[serde(default)]
    pub advance_speed: Option<f64>,
    /// Compressibility correction of Cl for airfoil tables measured at one Mach number (tables
    /// with a Mach axis are used as they are): "none", "prandtl-glauert" (Cl/√(1 − M²)) or
    /// "karman-tsien" (Cl/(β + M²/(1 + β)·Cl/2), β = √(1 − M²)); M is held at 0.95 beyond.
    /// Default "none".
    #[serde(default)]
    pub compressibility: Compressibility,
    /// Include the radial velocity in the speed used for Mach and Reynolds numbers (never in
    /// the forces). Default false.
    #[serde(default)]
    pub radial_velocity_in_mach_reynolds: bool,
    /// How the disk's forces and velocities meet the host's cells: spreading along the normal,
    /// where the velocity is read. Default: see its keys.
    #[serde(default)]
    pub coupling: CouplingConfig,
    /// Rotor-speed dynamics in time (`docs/theory/drive.md`): the speed follows
    /// J Ω̇ = Q_aero − Q_shaft after the first `advance`. Default: none (the speed stays as set).
    #[serde(default)]
    pub drive: Option<DriveConfig>,
    /// How the rotor acts on the flow: "disk" (its sources averaged over a revolution on the
    /// disk cells) or "line" (each blade at its own azimuth in time, an actuator line:
    /// `docs/theory/actuator-line.md`; the host advances time before every call). Default
    /// "disk".
    #[serde(default)]
    pub actuator: Actuator,
    /// The actuator line's elements, kernel and tip loss ("line" only). Default: see its keys.
    #[serde(default)]
    pub line: Option<LineConfig>,
}
}

/// How a rotor acts on the flow.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Actuator {
    /// The revolution-averaged sources on the disk cells.
    #[default]
    Disk,
    /// Each blade a line of elements at its own azimuth, in time.
    Line,
}

/// Where an actuator-line element reads the host's velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LineVelocity {
    /// At the element: the cells nearest it, with a Gaussian of half the cell size.
    #[default]
    Cell,
    /// The average over the cells its force kernel touches, with the kernel's weights.
    Kernel,
}

/// A correction of the velocity an actuator-line element reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LineCorrection {
    /// The velocity as read.
    #[default]
    None,
    /// The filtered lifting-line correction: the induced velocity a kernel of width 0.25 c
    /// would give minus the one the flow's kernel of width ε gives.
    Filtered,
}

documented! {
/// An actuator line: each blade split into elements of equal span whose forces are spread
/// over the host cells around them with a Gaussian kernel.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LineConfig {
    /// Elements per blade, of equal span between root and tip (≥ 1). Default 40.
    #[serde(default = "default_line_points")]
    pub points: usize,
    /// Width ε of the Gaussian force kernel \[m] (> 0; truncated at 3ε). Default: twice the
    /// mean size (cube root of the volume) of the host cells the disk passes through.
    #[serde(default)]
    pub epsilon: Option<f64>,
    /// Where an element reads the velocity: "cell" (at the element: the cells nearest it,
    /// weighted by a Gaussian of half the mean cell size, so that the reading moves smoothly
    /// from cell to cell) or "kernel" (the average over the cells its force kernel touches,
    /// with the kernel's weights: with ε of a few cells it reaches far past the blade and
    /// reads too little of the induced velocity). Default "cell".
    #[serde(default)]
    pub velocity: LineVelocity,
    /// Apply the rotor's tip-loss model to the elements (the resolved wake of a line already
    /// holds most of the tip's induction; on only where ε is large against the chord).
    /// Default false.
    #[serde(default)]
    pub tip_loss: bool,
    /// "filtered": add to each element's velocity the filtered lifting-line correction
    /// (Martínez-Tossas and Meneveau 2019), the induction of the blade's trailing vorticity
    /// that a kernel of width ε ≫ c leaves out: computed from the blade's loads of each step
    /// and relaxed into the next. "none": the velocity as read. Default "none".
    #[serde(default)]
    pub correction: LineCorrection,
    /// Relaxation f of the filtered correction from step to step, 0 < f ≤ 1. Default 0.2.
    #[serde(default = "default_correction_relaxation")]
    pub correction_relaxation: f64,
}
}

impl Default for LineConfig {
    fn default() -> Self {
        LineConfig {
            points: default_line_points(),
            epsilon: None,
            velocity: LineVelocity::Cell,
            tip_loss: false,
            correction: LineCorrection::None,
            correction_relaxation: default_correction_relaxation(),
        }
    }
}

fn default_line_points() -> usize {
    40
}

fn default_correction_relaxation() -> f64 {
    0.2
}

/// What takes torque from a rotor's shaft.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveTorque {
    /// A constant shaft torque (`shaft_torque`).
    #[default]
    Constant,
    /// A variable-speed generator (`generator`), with an optional collective-pitch speed
    /// controller (`pitch_control`).
    Generator,
    /// The host sets the shaft torque each step (`set_rotor_drive_torque`).
    Host,
}

documented! {
/// Rotor-speed dynamics: the rotor and drive train's inertia and what takes torque from the
/// shaft.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DriveConfig {
    /// Inertia J of the rotor and drive train about the shaft, referred to the rotor speed
    /// [kg·m²] (> 0; a generator's inertia counts N² times). Required.
    pub inertia: f64,
    /// What takes the shaft torque: "constant", "generator" or "host". Default "constant".
    #[serde(default)]
    pub torque: DriveTorque,
    /// The constant shaft torque Q_shaft [N·m] the drive takes from the rotor (positive: a
    /// generator or brake; negative: a motor driving a propeller). Default 0 (free-wheeling).
    #[serde(default)]
    pub shaft_torque: f64,
    /// The generator's torque law ("generator" only; required there).
    #[serde(default)]
    pub generator: Option<GeneratorConfig>,
    /// A collective-pitch PI controller on the generator speed ("generator" only). Default:
    /// none (the pitch stays as set).
    #[serde(default)]
    pub pitch_control: Option<PitchControlConfig>,
}
}

documented! {
/// A variable-speed generator's torque against its speed, in the regions of the NREL 5-MW
/// baseline controller (Jonkman et al. 2009): none below cut-in, a linear ramp to the optimal
/// k Ω² curve, the optimal curve, a linear transition to rated power, and constant power above
/// rated speed or once the pitch controller has pitched the blades. Speeds and torques are the
/// generator's (high-speed side), as published.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorConfig {
    /// Gearbox ratio N = generator speed / rotor speed (≥ 1 finite). Default 1.
    #[serde(default = "default_gearbox_ratio")]
    pub gearbox_ratio: f64,
    /// Cut-in generator speed \[rev/min] (≥ 0): no torque below. Required.
    pub cut_in_rpm: f64,
    /// Generator speed where the optimal curve begins \[rev/min] (> cut-in). Required.
    pub region2_rpm: f64,
    /// Optimal-mode gain k of Q = k Ω_g² [N·m/rpm²] (≥ 0). Required.
    pub optimal_gain: f64,
    /// Rated generator speed \[rev/min] (> region2_rpm). Required.
    pub rated_rpm: f64,
    /// Rated (mechanical) power \[W] (> 0), held constant above rated. Required.
    pub rated_power: f64,
    /// Slip of the transition to rated power [%] (> 0). Default 10.
    #[serde(default = "default_slip")]
    pub slip_percent: f64,
    /// Largest generator torque [N·m] (> 0). Default: none.
    #[serde(default)]
    pub max_torque: Option<f64>,
    /// Largest rate of change of the generator torque [N·m/s] (> 0). Default: none.
    #[serde(default)]
    pub max_torque_rate: Option<f64>,
    /// Blade pitch above which the torque is held at rated power whatever the speed \[deg].
    /// Default 1.
    #[serde(default = "default_region3_pitch")]
    pub region3_pitch_deg: f64,
    /// Corner frequency of the low-pass filter on the measured generator speed \[Hz] (> 0),
    /// for both controllers. Default: none (unfiltered).
    #[serde(default)]
    pub filter_hz: Option<f64>,
}
}

documented! {
/// A gain-scheduled collective-pitch PI controller on the (filtered) generator speed: θ =
/// G(θ)(K_P e + K_I ∫e dt), e = Ω_g − Ω_ref, G(θ) = 1/(1 + θ/θ_K) (Jonkman et al. 2009).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PitchControlConfig {
    /// Reference generator speed Ω_ref \[rev/min] (> 0). Required.
    pub reference_rpm: f64,
    /// Proportional gain K_P at zero pitch \[s] (rad of pitch per rad/s of generator speed,
    /// ≥ 0). Required.
    pub kp: f64,
    /// Integral gain K_I at zero pitch (rad of pitch per rad of generator speed, > 0).
    /// Required.
    pub ki: f64,
    /// Pitch θ_K where the power's sensitivity to pitch has doubled \[deg] (> 0). Default: none
    /// (no gain scheduling).
    #[serde(default)]
    pub gain_doubling_deg: Option<f64>,
    /// Pitch limits \[deg], low < high. Default [0, 90].
    #[serde(default = "default_pitch_control_limits")]
    pub limits_deg: [f64; 2],
    /// Largest pitch rate [deg/s] (> 0). Default: none.
    #[serde(default)]
    pub max_rate_deg_per_s: Option<f64>,
}
}

fn default_gearbox_ratio() -> f64 {
    1.0
}
fn default_slip() -> f64 {
    10.0
}
fn default_region3_pitch() -> f64 {
    1.0
}
fn default_pitch_control_limits() -> [f64; 2] {
    [0.0, 90.0]
}

documented! {
/// How a disk meets the host's flow (module `vbm::coupling`): where each blade element reads
/// the velocity (by default around its disk cell: linear, at the cell's centre, between the
/// nearest cells upstream and downstream of it), and each disk cell's force optionally spread
/// along the disk normal over the cells next to it with the kernel cos²(πd/(2W h)) (h the disk
/// cell's size V^(1/3), d the distance from the plane; conservative: the total force is
/// unchanged). Both use cells next to the disk cells: a parallel host registers the other
/// ranks' cells round its own as its halo (`set_halo_cells`); vbm then evaluates the halo cells
/// the disk cuts too and loads this rank's share of their force, which makes both
/// partition-invariant where the halo holds every cell a disk cell's column reaches (one layer
/// for the velocity, about `spread_cells` layers for spreading). A collocated host should
/// balance the rotor force in its face interpolation (the README's Code_Saturne recipe);
/// spreading is the fallback where it cannot.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingConfig {
    /// Half-width W of the spreading kernel in disk-cell sizes (0: each force stays in its
    /// disk cell; 2: over the two cells on either side of the plane). Default 0.
    #[serde(default = "default_spread_cells")]
    pub spread_cells: f64,
    /// Where a blade element reads the velocity: "around" (linear, at its disk cell's centre,
    /// between the nearest cells on either side of it along the normal, the cell itself left
    /// out: the mean of the flow entering and leaving the force, as a thin disk sees it, in any
    /// host's convection scheme), "cell" (its disk cell's centre: where the convection scheme
    /// is upwind-biased, the flow leaving the force, with the whole swirl jump instead of half)
    /// or "plane" (the disk plane, linear between the nearest cells on either side; without
    /// spreading its force is shared by the same two cells with the same weights, so it acts on
    /// the plane and moves continuously with the disk). The force stays in the disk cell
    /// except with "plane" or spreading. Default "around"; a disk cell with no cell on one side
    /// reads at its centre (warned; a parallel host registers its halo).
    #[serde(default = "default_velocity_at")]
    pub velocity: VelocityAt,
}
}

impl Default for CouplingConfig {
    fn default() -> Self {
        CouplingConfig {
            spread_cells: default_spread_cells(),
            velocity: default_velocity_at(),
        }
    }
}

fn default_spread_cells() -> f64 {
    0.0
}

fn default_velocity_at() -> VelocityAt {
    VelocityAt::Around
}

/// How a rotor disk is loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadingKind {
    /// Blade-element theory with airfoil tables (`docs/theory/blade-element.md`).
    #[default]
    Bet,
    /// An actuator disk with a prescribed loading.
    Prescribed,
}

documented! {
/// Prescribed loading: `uniform_ct` (thrust spread evenly over the annulus, no torque), a
/// radial table of dCT/d(r/R) and dCQ/d(r/R) (linear between its points and zero outside), or
/// a performance curve: `propeller_curve` or `ct_curve` (`docs/theory/blade-element.md`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedConfig {
    /// A propeller's K_T and K_Q against its advance ratio J. Default: none.
    #[serde(default)]
    pub propeller_curve: Option<PropellerCurveConfig>,
    /// A turbine's C_T and C_P against the disk-averaged velocity. Default: none.
    #[serde(default)]
    pub ct_curve: Option<CtCurveConfig>,
    /// Thrust coefficient spread uniformly over the annulus.
    #[serde(default)]
    pub uniform_ct: Option<f64>,
    /// Stations r/R of the table, strictly increasing in [0, 1].
    #[serde(default, rename = "r_over_R")]
    pub r_over_r: Vec<f64>,
    /// dCT/d(r/R) at the stations.
    #[serde(default)]
    pub dct_dr: Vec<f64>,
    /// dCQ/d(r/R) at the stations (default: zero torque).
    #[serde(default)]
    pub dcq_dr: Vec<f64>,
}
}

documented! {
/// A propeller's open-water curve: T = ρn²D⁴K_T(J), Q = ρn²D⁵K_Q(J) at J = V/(nD), V the
/// advance speed (the host's or `advance_speed`; else the disk-averaged velocity), spread over
/// the disk in the radial shape of Goldstein's optimum; linear between points, held at the
/// ends.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellerCurveConfig {
    /// Advance ratios J, strictly increasing. Required.
    pub advance_ratio: Vec<f64>,
    /// Thrust coefficients K_T at them. Required.
    pub kt: Vec<f64>,
    /// Torque coefficients K_Q at them. Required.
    pub kq: Vec<f64>,
}
}

documented! {
/// A turbine's curve: the thrust ½ρAU²C_T(U) along the flow and the power ½ρAU³C_P(U) taken
/// out, A = πR², U the disk-averaged velocity through the disk (against its normal), spread
/// evenly over the disk; linear between points, held at the ends.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CtCurveConfig {
    /// Velocities U [m/s], strictly increasing. Required.
    pub speed: Vec<f64>,
    /// Thrust coefficients C_T at them. Required.
    pub ct: Vec<f64>,
    /// Power coefficients C_P at them. Required.
    pub cp: Vec<f64>,
}
}

documented! {
/// Blade geometry.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeConfig {
    /// Stations with strictly increasing r/R, covering root/R to 1 (unless `extrapolate`);
    /// chord, twist and airfoil vary linearly between them. Required.
    pub stations: Vec<StationConfig>,
    /// What a table that stops short of the tip or starts outside the root means: "none" (an
    /// error: the table must cover root to tip) or "constant" (the last station's chord, twist
    /// and airfoil carried to the tip, the first station's to the root; `vbm check` says so).
    /// Measured blades often end at 0.975 R, the tip cap untabulated. Default "none".
    #[serde(default)]
    pub extrapolate: Extrapolation,
}
}

/// How a blade table is carried beyond its first and last stations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Extrapolation {
    /// Not at all: the stations must cover root to tip.
    #[default]
    None,
    /// The end stations' values held constant to the root and the tip.
    Constant,
}

documented! {
/// One blade station.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationConfig {
    /// Radius over tip radius [-]. Required.
    #[serde(rename = "r_over_R")]
    pub r_over_r: f64,
    /// Chord \[m] (> 0). Required.
    pub chord: f64,
    /// Twist \[deg], added to the pitch. Default 0.
    #[serde(default)]
    pub twist_deg: f64,
    /// Airfoil name, a key of the rotor's `airfoils`. Required.
    pub airfoil: String,
}
}

documented! {
/// Blade pitch θ = θ0 + θtw(r) + θ1c cos ψ + θ1s sin ψ.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchConfig {
    /// Collective θ0 \[deg]. Default 0.
    #[serde(default)]
    pub collective_deg: f64,
    /// Cosine cyclic θ1c \[deg]. Default 0.
    #[serde(default)]
    pub cyclic_cos_deg: f64,
    /// Sine cyclic θ1s \[deg]. Default 0.
    #[serde(default)]
    pub cyclic_sin_deg: f64,
    /// r/R at which the collective is referenced: the twist there is subtracted, so θ0 is the
    /// pitch of that station (e.g. 0.75). Default: none (twist as tabulated).
    #[serde(default, rename = "collective_reference_r_over_R")]
    pub collective_reference_r_over_r: Option<f64>,
}
}

documented! {
/// Blade flapping β = β0 + β1c cos ψ + β1s sin ψ (`docs/theory/flapping.md`), β > 0 along the disk normal:
/// prescribed, or computed from the flap equation of a hinged blade or a gimballed rotor.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlappingConfig {
    /// "prescribed" (the angles below, fixed), "hinged" (each blade on its own hinge:
    /// articulated, or a hingeless blade's equivalent hinge) or "gimbal" (all blades tilt
    /// together; no individual coning). Default "prescribed".
    #[serde(default)]
    pub model: FlapModel,
    /// Coning β0 \[deg]; for a computed model the starting point. Default 0.
    #[serde(default)]
    pub coning_deg: f64,
    /// Longitudinal flapping β1c \[deg]; for a computed model the starting point. Default 0.
    #[serde(default)]
    pub cos_deg: f64,
    /// Lateral flapping β1s \[deg]; for a computed model the starting point. Default 0.
    #[serde(default)]
    pub sin_deg: f64,
    /// Hinge offset e as a fraction of the tip radius, 0 ≤ e < 0.3 (gimbal: 0). Default 0.
    #[serde(default)]
    pub hinge_offset: f64,
    /// Flap spring [N·m/rad] ≥ 0: per blade about its hinge (hinged), or the hub spring on the
    /// rotor's tilt (gimbal). Default 0.
    #[serde(default)]
    pub spring: f64,
    /// Precone β_p \[deg], the angle at which the spring is unloaded; a gimbal's fixed coning.
    /// Default 0.
    #[serde(default)]
    pub precone_deg: f64,
    /// Hinged: the blade's flap inertia about the hinge Iβ [kg·m²] (> 0), with `flap_moment`;
    /// or give `lock_number`. Gimbal (optional; time-accurate runs and body rates need it):
    /// each blade's share of the tilt's inertia, Iβ about the hub.
    #[serde(default)]
    pub flap_inertia: Option<f64>,
    /// Hinged: the blade's first mass moment about the hinge Sβ [kg·m] (> 0), with
    /// `flap_inertia`.
    #[serde(default)]
    pub flap_moment: Option<f64>,
    /// Hinged: the Lock number γ = ρ·2π·c₇₅·R⁴/Iβ (c₇₅ the chord at 0.75 R, ρ the fluid's
    /// density) instead of `flap_inertia` and `flap_moment`; the blade is taken as uniform,
    /// Sβ = 3Iβ/(2L), L = R(1 − e). Gimbal (optional): instead of `flap_inertia`.
    #[serde(default)]
    pub lock_number: Option<f64>,
    /// Hinged: the blade's mass m_b \[kg] (> 0): its weight and the hinge shear of its motion
    /// in the hub loads. Default: a uniform blade's, m_b = 2Sβ/L (L = R(1 − e)), from
    /// `flap_moment` or the Lock number.
    #[serde(default)]
    pub blade_mass: Option<f64>,
    /// Flap stop \[deg] (0 < stop < 30): past it a stiff spring holds each blade (hinged: |β|;
    /// gimbal: the tilt √(β1c² + β1s²)), and the rotor's warnings say when and by how much.
    /// Default none.
    #[serde(default)]
    pub stop_deg: Option<f64>,
    /// The stop's spring [N·m/rad] per blade (gimbal: on the tilt, as `spring`). Default 100 ×
    /// the blade's aerodynamic flap stiffness ρ·2π·c₇₅·R⁴·Ω²/8.
    #[serde(default)]
    pub stop_spring: Option<f64>,
    /// Pitch–flap coupling δ3 \[deg], |δ3| < 75: the blade pitch gets −tan δ3 · (β − β_p).
    /// Default 0.
    #[serde(default)]
    pub delta3_deg: f64,
    /// The flap velocity (r − eR)β̇ enters the velocity triangle (the full tip-path-plane
    /// kinematics). `false` neglects it, as Fluent's VBM does: a tilt then gives only half of
    /// its in-plane force. Default true.
    #[serde(default = "default_true")]
    pub velocity: bool,
}
}

impl Default for FlappingConfig {
    fn default() -> Self {
        FlappingConfig {
            model: FlapModel::Prescribed,
            coning_deg: 0.0,
            cos_deg: 0.0,
            sin_deg: 0.0,
            hinge_offset: 0.0,
            spring: 0.0,
            precone_deg: 0.0,
            flap_inertia: None,
            flap_moment: None,
            lock_number: None,
            blade_mass: None,
            stop_deg: None,
            stop_spring: None,
            delta3_deg: 0.0,
            velocity: true,
        }
    }
}

fn default_true() -> bool {
    true
}

/// Tip-loss model name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TipLossModel {
    /// No tip loss.
    #[default]
    None,
    /// F = 1 − ((r/R − B)/(1 − B))² beyond r/R = B.
    Quadratic,
    /// Modified Prandtl with tuning coefficient C.
    Prandtl,
}

documented! {
/// Tip and root loss.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipLossConfig {
    /// "none", "quadratic" or "prandtl". Default "none".
    #[serde(default)]
    pub model: TipLossModel,
    /// Tip-loss limit B of the quadratic model, 0 < B < 1. Default 0.96.
    #[serde(default = "default_tip_loss_limit")]
    pub limit: f64,
    /// Tuning coefficient C ≥ 1 of the Prandtl model (and of the root loss). Default 1.
    #[serde(default = "default_tuning")]
    pub tuning: f64,
    /// Multiply Cd by F as well as Cl. Default false.
    #[serde(default)]
    pub apply_to_drag: bool,
    /// Apply a Prandtl root loss about the root radius. Default false.
    #[serde(default)]
    pub root_loss: bool,
}
}

impl Default for TipLossConfig {
    fn default() -> Self {
        TipLossConfig {
            model: TipLossModel::None,
            limit: default_tip_loss_limit(),
            tuning: default_tuning(),
            apply_to_drag: false,
            root_loss: false,
        }
    }
}

/// What a trim controller may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrimControl {
    /// The collective pitch θ0.
    Collective,
    /// The cyclic pitch θ1c, θ1s.
    Cyclic,
    /// The rotor speed Ω.
    Rpm,
}

documented! {
/// Trim (`docs/theory/trim.md`).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrimConfig {
    /// "none", "thrust" (the collective, or the rotor speed, to the first target) or "full"
    /// (that and the cyclic to CMx, CMy or the flapping targets). Default "none".
    #[serde(default)]
    pub mode: TrimMode,
    /// What the trim moves: ["collective", "cyclic"], ["rpm"] (a fixed-pitch propeller or a
    /// multirotor trimming its speed) or ["rpm", "cyclic"]; "full" needs "cyclic". Default
    /// ["collective", "cyclic"].
    #[serde(default = "default_trim_controls")]
    pub controls: Vec<TrimControl>,
    /// Targets. Default all 0.
    #[serde(default)]
    pub target: TrimTarget,
    /// Rotor speed limits of an rpm trim [rev/min], 0 < low < high. Default [0.2, 5] × rpm.
    #[serde(default)]
    pub rpm_limits: Option<[f64; 2]>,
    /// Source evaluations between trim updates (≥ 1; an actuator line updates once per
    /// revolution instead). Default 20.
    #[serde(default = "default_update_frequency")]
    pub update_frequency: u32,
    /// Relaxation ω of each step, 0 < ω ≤ 1. Default 0.8.
    #[serde(default = "default_relaxation")]
    pub relaxation: f64,
    /// Perturbation δ of the Jacobian columns taken by central differences (the rotor speed;
    /// every column of an actuator line) \[deg] (> 0). Default 0.1.
    #[serde(default = "default_perturbation")]
    pub perturbation_deg: f64,
    /// Largest change of any angle per update \[deg] (> 0). Default 2.
    #[serde(default = "default_max_step")]
    pub max_step_deg: f64,
    /// Collective limits \[deg]. Default [-10, 30].
    #[serde(default = "default_collective_limits")]
    pub collective_limits_deg: [f64; 2],
    /// Largest |cyclic| \[deg]. Default 15.
    #[serde(default = "default_cyclic_limit")]
    pub cyclic_limit_deg: f64,
    /// L2 norm of the coefficient error below which the trim is converged. Default 1e-6.
    #[serde(default = "default_trim_tolerance")]
    pub tolerance: f64,
}
}

impl Default for TrimConfig {
    fn default() -> Self {
        TrimConfig {
            mode: TrimMode::None,
            controls: default_trim_controls(),
            target: TrimTarget::default(),
            rpm_limits: None,
            update_frequency: default_update_frequency(),
            relaxation: default_relaxation(),
            perturbation_deg: default_perturbation(),
            max_step_deg: default_max_step(),
            collective_limits_deg: default_collective_limits(),
            cyclic_limit_deg: default_cyclic_limit(),
            tolerance: default_trim_tolerance(),
        }
    }
}

documented! {
/// Trim targets, in vbm's coefficient definitions (tip-speed based, `docs/theory/frames.md`
/// eqs. 7–8): one of CT, thrust, torque or power, with either the hub moment coefficients or
/// the flapping angles.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrimTarget {
    /// Thrust coefficient CT = T/(ρπR²(ΩR)²) (not with an rpm trim: CT hardly depends on the
    /// speed). Default 0 unless thrust, torque or power is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ct: Option<f64>,
    /// Thrust T \[N] instead of `ct`. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust: Option<f64>,
    /// Shaft torque Q \[N·m] instead of `ct`. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
    /// Shaft power P = ΩQ \[W] instead of `ct`. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power: Option<f64>,
    /// Hub moment coefficient about x', Mx/(ρπR²(ΩR)²R). Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmx: Option<f64>,
    /// Hub moment coefficient about y'. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmy: Option<f64>,
    /// Longitudinal flapping β1c \[deg] instead of `cmx`/`cmy` (with `beta_1s_deg`; needs
    /// computed flapping). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_1c_deg: Option<f64>,
    /// Lateral flapping β1s \[deg] instead of `cmx`/`cmy` (with `beta_1c_deg`). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_1s_deg: Option<f64>,
}
}

fn default_trim_controls() -> Vec<TrimControl> {
    vec![TrimControl::Collective, TrimControl::Cyclic]
}
fn default_update_frequency() -> u32 {
    20
}
fn default_relaxation() -> f64 {
    0.8
}
fn default_perturbation() -> f64 {
    0.1
}
fn default_max_step() -> f64 {
    2.0
}
fn default_collective_limits() -> [f64; 2] {
    [-10.0, 30.0]
}
fn default_cyclic_limit() -> f64 {
    15.0
}
fn default_trim_tolerance() -> f64 {
    1e-6
}

/// The reference tables of the library's schema, the whole configuration first.
pub const TABLES: &[Table] = &[
    Config::TABLE,
    FluidConfig::TABLE,
    RotorConfig::TABLE,
    PrescribedConfig::TABLE,
    PropellerCurveConfig::TABLE,
    CtCurveConfig::TABLE,
    BladeConfig::TABLE,
    StationConfig::TABLE,
    PitchConfig::TABLE,
    FlappingConfig::TABLE,
    TipLossConfig::TABLE,
    TrimConfig::TABLE,
    TrimTarget::TABLE,
    CouplingConfig::TABLE,
    DriveConfig::TABLE,
    LineConfig::TABLE,
    GeneratorConfig::TABLE,
    PitchControlConfig::TABLE,
];
