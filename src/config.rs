//! The configuration (SPEC §10): JSON describing the fluid and the rotors.
//!
//! Parsing is strict: an unknown key is an error naming the key, where it is and the valid
//! keys; a missing required key names itself. After parsing, every value is checked and all
//! problems are reported at once, each with its JSON path and line. Units are SI, angles in
//! degrees. The doc comments of these structs are the configuration reference; defaults are
//! stated with each key.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::frames::RotationSense;
use crate::json_line::{line_of, Step};
use crate::trim::TrimMode;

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
    /// Case files only (`vbm run`): the flow the rotors run in. A library host ignores it.
    #[serde(default)]
    pub flow: Option<FlowConfig>,
    /// Case files only (`vbm run`): where the outputs go.
    #[serde(default)]
    pub output: Option<OutputConfig>,
}

/// Which flow a standalone case runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlowModel {
    /// The built-in CFD solver.
    Cfd,
    /// Momentum-theory inflow.
    Uniform,
    /// Annulus blade-element momentum theory (axial flight and hover).
    Bemt,
    /// Steady Pitt–Peters inflow.
    PittPeters,
}

/// The flow of a standalone case.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowConfig {
    /// "cfd", "uniform", "bemt" or "pitt-peters". Required.
    pub model: FlowModel,
    /// Free-stream velocity of the air relative to the rotors [m/s]. Default [0, 0, 0] (hover).
    #[serde(default)]
    pub freestream: [f64; 3],
    /// Rings of the disk-point grid of each rotor (inflow models). Default 40.
    #[serde(default = "default_rings")]
    pub rings: usize,
    /// Points per ring of the disk-point grid (inflow models). Default 72.
    #[serde(default = "default_points_per_ring")]
    pub points_per_ring: usize,
    /// Uniform model: add the linear longitudinal inflow variation. Default false.
    #[serde(default)]
    pub longitudinal: bool,
    /// BEMT: Prandtl tip loss in the momentum balance. Default true.
    #[serde(default = "default_true")]
    pub bemt_tip_loss: bool,
    /// Most trim updates of a standalone run. Default 30.
    #[serde(default = "default_trim_updates")]
    pub trim_updates: usize,
    /// Built-in solver: the generated grid.
    #[serde(default)]
    pub grid: GridConfig,
    /// Built-in solver: most iterations. Default 2000.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// Built-in solver: converged when every rotor's thrust and torque change by less than this
    /// (relative) per iteration, averaged over 20 iterations, for 20 iterations in a row.
    /// Default 1e-5.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Built-in solver: constant eddy viscosity [m²/s] added to the fluid's. Default: 2e-4 ×
    /// tip speed × R of the largest rotor (a wake Reynolds number of 5000).
    #[serde(default)]
    pub eddy_viscosity: Option<f64>,
    /// Built-in solver: Courant number of the local pseudo-time step. Default 0.5.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
}

/// The built-in solver's grid: uniform spacing R / `cells_per_radius` around the rotors,
/// stretched by `growth` per cell to the domain sides.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridConfig {
    /// Domain extent along x, y, z in radii of the largest rotor, relative to the mean of the
    /// rotor centres. Default [[-8, 8], [-8, 8], [-8, 8]].
    #[serde(default = "default_extent")]
    pub extent_radii: [[f64; 2]; 3],
    /// Cells per radius in the uniform core. Default 8.
    #[serde(default = "default_cells_per_radius")]
    pub cells_per_radius: f64,
    /// Growth ratio of neighbouring cells outside the core. Default 1.15.
    #[serde(default = "default_growth")]
    pub growth: f64,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            extent_radii: default_extent(),
            cells_per_radius: default_cells_per_radius(),
            growth: default_growth(),
        }
    }
}

fn default_extent() -> [[f64; 2]; 3] {
    [[-8.0, 8.0]; 3]
}
fn default_cells_per_radius() -> f64 {
    8.0
}
fn default_growth() -> f64 {
    1.15
}
fn default_max_iterations() -> usize {
    2000
}
fn default_tolerance() -> f64 {
    1e-5
}
fn default_cfl() -> f64 {
    0.5
}

/// Where a case writes its outputs.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Output folder (relative to the case file's folder). Default "out".
    #[serde(default = "default_output_dir")]
    pub dir: String,
}

fn default_rings() -> usize {
    40
}
fn default_points_per_ring() -> usize {
    72
}
fn default_true() -> bool {
    true
}
fn default_trim_updates() -> usize {
    30
}
fn default_output_dir() -> String {
    "out".into()
}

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
}

impl Default for FluidConfig {
    fn default() -> Self {
        FluidConfig {
            density: default_density(),
            viscosity: default_viscosity(),
            speed_of_sound: default_speed_of_sound(),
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

/// One rotor.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorConfig {
    /// Name, used in reports and outputs. Required.
    pub name: String,
    /// Hub position [m]. Required.
    pub centre: [f64; 3],
    /// Disk pitch angle about the global Y axis [deg], applied first. Default 0.
    #[serde(default)]
    pub pitch_deg: Option<f64>,
    /// Disk bank angle about the turned x' axis [deg], applied second. Default 0.
    #[serde(default)]
    pub bank_deg: Option<f64>,
    /// Disk normal (thrust direction), instead of pitch_deg/bank_deg. Default: none.
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
    /// Tip radius R [m] (> 0). Required.
    pub tip_radius: f64,
    /// Root (hub cut-out) radius [m], 0 ≤ root < tip. Default 0.
    #[serde(default)]
    pub root_radius: f64,
    /// Thickness of the embedded disk slab [m] (> 0). Required for the embedded mode.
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
    /// Floating disks only: "warn" or "error" when part of the disk lies outside the mesh
    /// (a disk entirely outside is always an error). Default "warn".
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
    /// Prescribed flapping. Default: none.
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
    /// Flight (advance) speed V [m/s] for the propeller advance ratio J = V/(nD) and
    /// efficiency η = TV/P. Default: none (J and η not reported).
    #[serde(default)]
    pub advance_speed: Option<f64>,
    /// Include the radial velocity in the speed used for Mach and Reynolds numbers (never in
    /// the forces). Default false.
    #[serde(default)]
    pub radial_velocity_in_mach_reynolds: bool,
}

/// How a rotor disk is loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadingKind {
    /// Blade-element theory with airfoil tables (SPEC §3).
    #[default]
    Bet,
    /// An actuator disk with a prescribed loading.
    Prescribed,
}

/// Prescribed loading: either `uniform_ct` (thrust spread evenly over the annulus, no torque) or
/// a radial table of dCT/d(r/R) and dCQ/d(r/R), linear between its points and zero outside.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedConfig {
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

/// Blade geometry.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeConfig {
    /// Stations with strictly increasing r/R, covering root/R to 1; chord, twist and airfoil
    /// vary linearly between them. Required.
    pub stations: Vec<StationConfig>,
}

/// One blade station.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationConfig {
    /// Radius over tip radius [-]. Required.
    #[serde(rename = "r_over_R")]
    pub r_over_r: f64,
    /// Chord [m] (> 0). Required.
    pub chord: f64,
    /// Twist [deg], added to the pitch. Default 0.
    #[serde(default)]
    pub twist_deg: f64,
    /// Airfoil name, a key of the rotor's `airfoils`. Required.
    pub airfoil: String,
}

/// Blade pitch θ = θ0 + θtw(r) + θ1c cos ψ + θ1s sin ψ.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchConfig {
    /// Collective θ0 [deg]. Default 0.
    #[serde(default)]
    pub collective_deg: f64,
    /// Cosine cyclic θ1c [deg]. Default 0.
    #[serde(default)]
    pub cyclic_cos_deg: f64,
    /// Sine cyclic θ1s [deg]. Default 0.
    #[serde(default)]
    pub cyclic_sin_deg: f64,
    /// r/R at which the collective is referenced: the twist there is subtracted, so θ0 is the
    /// pitch of that station (e.g. 0.75). Default: none (twist as tabulated).
    #[serde(default, rename = "collective_reference_r_over_R")]
    pub collective_reference_r_over_r: Option<f64>,
}

/// Prescribed flapping β = β0 + β1c cos ψ + β1s sin ψ.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlappingConfig {
    /// Coning β0 [deg]. Default 0.
    #[serde(default)]
    pub coning_deg: f64,
    /// Longitudinal flapping β1c [deg]. Default 0.
    #[serde(default)]
    pub cos_deg: f64,
    /// Lateral flapping β1s [deg]. Default 0.
    #[serde(default)]
    pub sin_deg: f64,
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

/// Trim (SPEC §7).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimConfig {
    /// "none", "thrust" (collective to the CT target) or "full" (collective and cyclic to CT,
    /// CMx, CMy). Default "none".
    #[serde(default)]
    pub mode: TrimMode,
    /// Target coefficients. Default all 0.
    #[serde(default)]
    pub target: TrimTarget,
    /// Source evaluations between trim updates (≥ 1). Default 20.
    #[serde(default = "default_update_frequency")]
    pub update_frequency: u32,
    /// Relaxation ω of each step, 0 < ω ≤ 1. Default 0.8.
    #[serde(default = "default_relaxation")]
    pub relaxation: f64,
    /// Perturbation δ of the central-difference Jacobian [deg] (> 0). Default 0.1.
    #[serde(default = "default_perturbation")]
    pub perturbation_deg: f64,
    /// Largest change of any angle per update [deg] (> 0). Default 2.
    #[serde(default = "default_max_step")]
    pub max_step_deg: f64,
    /// Collective limits [deg]. Default [-10, 30].
    #[serde(default = "default_collective_limits")]
    pub collective_limits_deg: [f64; 2],
    /// Largest |cyclic| [deg]. Default 15.
    #[serde(default = "default_cyclic_limit")]
    pub cyclic_limit_deg: f64,
    /// L2 norm of the coefficient error below which the trim is converged. Default 1e-6.
    #[serde(default = "default_trim_tolerance")]
    pub tolerance: f64,
}

impl Default for TrimConfig {
    fn default() -> Self {
        TrimConfig {
            mode: TrimMode::None,
            target: TrimTarget::default(),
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

/// Trim targets, in the SPEC's coefficient definitions (tip-speed based).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimTarget {
    /// Thrust coefficient CT = T/(ρπR²(ΩR)²). Default 0.
    #[serde(default)]
    pub ct: f64,
    /// Hub moment coefficient about x', Mx/(ρπR²(ΩR)²R). Default 0.
    #[serde(default)]
    pub cmx: f64,
    /// Hub moment coefficient about y'. Default 0.
    #[serde(default)]
    pub cmy: f64,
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

/// A path into the configuration, e.g. `rotors[0].blade.stations[2].chord`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct JsonPath(Vec<PathItem>);

/// One step of a [`JsonPath`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathItem {
    Key(String),
    Index(usize),
}

impl JsonPath {
    /// This path extended by a key.
    pub fn key(&self, key: &str) -> JsonPath {
        let mut items = self.0.clone();
        items.push(PathItem::Key(key.to_string()));
        JsonPath(items)
    }

    /// This path extended by an array index.
    pub fn index(&self, index: usize) -> JsonPath {
        let mut items = self.0.clone();
        items.push(PathItem::Index(index));
        JsonPath(items)
    }

    fn steps(&self) -> Vec<Step<'_>> {
        self.0
            .iter()
            .map(|item| match item {
                PathItem::Key(k) => Step::Key(k),
                PathItem::Index(i) => Step::Index(*i),
            })
            .collect()
    }
}

impl fmt::Display for JsonPath {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for (i, item) in self.0.iter().enumerate() {
            match item {
                PathItem::Key(k) if i == 0 => write!(f, "{k}")?,
                PathItem::Key(k) => write!(f, ".{k}")?,
                PathItem::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// One problem found in a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where the problem is (empty: the whole document).
    pub path: String,
    /// 1-based line of the value, where known.
    pub line: Option<usize>,
    /// What is wrong and what is expected.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match (self.path.is_empty(), self.line) {
            (true, Some(line)) => write!(f, "line {line}: {}", self.message),
            (true, None) => write!(f, "{}", self.message),
            (false, Some(line)) => write!(f, "{} (line {line}): {}", self.path, self.message),
            (false, None) => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

/// Collects problems while checking a parsed configuration against its text.
pub(crate) struct Problems<'a> {
    text: &'a str,
    list: Vec<Problem>,
}

impl<'a> Problems<'a> {
    pub fn new(text: &'a str) -> Self {
        Problems {
            text,
            list: Vec::new(),
        }
    }

    /// Records a problem at `path`.
    pub fn add(&mut self, path: &JsonPath, message: impl Into<String>) {
        self.list.push(Problem {
            path: path.to_string(),
            line: line_of(self.text, &path.steps()),
            message: message.into(),
        });
    }

    /// Checks `value > 0` (and finite).
    pub fn positive(&mut self, path: &JsonPath, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.add(path, format!("must be > 0, got {value}"));
        }
    }

    /// Checks that `value` is finite.
    pub fn finite(&mut self, path: &JsonPath, value: f64) {
        if !value.is_finite() {
            self.add(path, format!("must be a finite number, got {value}"));
        }
    }

    pub fn into_result(self, origin: &str) -> Result<()> {
        if self.list.is_empty() {
            Ok(())
        } else {
            Err(Error::Config {
                origin: origin.to_string(),
                problems: self.list,
            })
        }
    }
}

/// Where a configuration came from: a file, or a string with a base folder.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file name for messages ("<string>" for text passed directly).
    pub origin: String,
    /// The folder that relative paths resolve against.
    pub base_dir: PathBuf,
}

impl Config {
    /// Parses and checks a configuration's text. `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Config> {
        let mut deserializer = serde_json::Deserializer::from_str(text);
        let config: Config = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let full = inner.to_string();
            let message = match full.rfind(" at line ") {
                Some(cut) => full[..cut].to_string(),
                None => full,
            };
            Error::Config {
                origin: origin.to_string(),
                problems: vec![Problem {
                    path: if path == "." { String::new() } else { path },
                    line: Some(inner.line().max(1)),
                    message,
                }],
            }
        })?;
        let mut problems = Problems::new(text);
        config.check(&mut problems);
        problems.into_result(origin)?;
        Ok(config)
    }

    /// Reads, parses and checks a configuration file.
    pub fn from_file(path: &Path) -> Result<(Config, Source)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let origin = path.display().to_string();
        let config = Config::parse(&text, &origin)?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok((config, Source { origin, base_dir }))
    }

    fn check(&self, p: &mut Problems) {
        let root = JsonPath::default();
        let fluid = root.key("fluid");
        p.positive(&fluid.key("density"), self.fluid.density);
        p.positive(&fluid.key("viscosity"), self.fluid.viscosity);
        p.positive(&fluid.key("speed_of_sound"), self.fluid.speed_of_sound);
        if self.threads == Some(0) {
            p.add(
                &root.key("threads"),
                "must be ≥ 1 (or left out for the default)",
            );
        }
        if self.rotors.is_empty() {
            p.add(&root.key("rotors"), "must hold at least one rotor");
        }
        if let Some(flow) = &self.flow {
            let at = root.key("flow");
            for (k, v) in flow.freestream.iter().enumerate() {
                p.finite(&at.key("freestream").index(k), *v);
            }
            if flow.rings == 0 {
                p.add(&at.key("rings"), "must be ≥ 1, got 0");
            }
            if flow.points_per_ring == 0 {
                p.add(&at.key("points_per_ring"), "must be ≥ 1, got 0");
            }
            let grid = at.key("grid");
            for (a, [lo, hi]) in flow.grid.extent_radii.iter().enumerate() {
                let key = grid.key("extent_radii").index(a);
                if !(*lo < -1.0 && *hi > 1.0) {
                    p.add(
                        &key,
                        format!("must reach beyond the rotors, [lo < -1, hi > 1] radii; got [{lo}, {hi}]"),
                    );
                }
            }
            p.positive(&grid.key("cells_per_radius"), flow.grid.cells_per_radius);
            if !(flow.grid.growth >= 1.0 && flow.grid.growth <= 1.5) {
                p.add(
                    &grid.key("growth"),
                    format!("must be in [1, 1.5], got {}", flow.grid.growth),
                );
            }
            if flow.max_iterations == 0 {
                p.add(&at.key("max_iterations"), "must be ≥ 1, got 0");
            }
            p.positive(&at.key("tolerance"), flow.tolerance);
            if let Some(nu) = flow.eddy_viscosity {
                if !(nu >= 0.0 && nu.is_finite()) {
                    p.add(&at.key("eddy_viscosity"), format!("must be ≥ 0, got {nu}"));
                }
            }
            if !(flow.cfl > 0.0 && flow.cfl <= 1.0) {
                p.add(
                    &at.key("cfl"),
                    format!("must be in (0, 1], got {}", flow.cfl),
                );
            }
        }
        let rotors = root.key("rotors");
        for (i, rotor) in self.rotors.iter().enumerate() {
            rotor.check(&rotors.index(i), p);
            if let Some(j) = self.rotors[..i].iter().position(|r| r.name == rotor.name) {
                p.add(
                    &rotors.index(i).key("name"),
                    format!(
                        "\"{}\" is also the name of rotors[{j}]; names must differ",
                        rotor.name
                    ),
                );
            }
        }
    }
}

impl RotorConfig {
    fn check(&self, at: &JsonPath, p: &mut Problems) {
        if self.name.trim().is_empty() {
            p.add(&at.key("name"), "must not be empty");
        }
        for (k, &v) in self.centre.iter().enumerate() {
            p.finite(&at.key("centre").index(k), v);
        }
        if let Some(normal) = self.normal {
            if self.pitch_deg.is_some() || self.bank_deg.is_some() {
                p.add(
                    &at.key("normal"),
                    "give either normal or pitch_deg/bank_deg, not both",
                );
            }
            let norm = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                p.add(
                    &at.key("normal"),
                    format!("must be a non-zero finite vector, got {normal:?}"),
                );
            }
        }
        for (key, value) in [("pitch_deg", self.pitch_deg), ("bank_deg", self.bank_deg)] {
            if let Some(v) = value {
                p.finite(&at.key(key), v);
            }
        }
        p.positive(&at.key("tip_radius"), self.tip_radius);
        if !(self.root_radius.is_finite()
            && self.root_radius >= 0.0
            && self.root_radius < self.tip_radius)
        {
            p.add(
                &at.key("root_radius"),
                format!(
                    "must satisfy 0 ≤ root_radius < tip_radius ({}), got {}",
                    self.tip_radius, self.root_radius
                ),
            );
        }
        match (self.mode, self.thickness) {
            (DiskMode::Embedded, None) => p.add(
                &at.key("thickness"),
                "is required for an embedded disk (the slab thickness [m])",
            ),
            (_, Some(t)) => p.positive(&at.key("thickness"), t),
            (DiskMode::Floating, None) => {}
        }
        if self.mode == DiskMode::Floating && self.cells.is_some() {
            p.add(
                &at.key("cells"),
                "lists cells of an embedded disk; a floating disk finds its cells from the cell geometry",
            );
        }
        if self.blades == 0 {
            p.add(&at.key("blades"), "must be ≥ 1, got 0");
        }
        p.positive(&at.key("rpm"), self.rpm);
        if let Some(v) = self.advance_speed {
            p.finite(&at.key("advance_speed"), v);
        }
        if self.advance_speed.is_some() && !self.propeller {
            p.add(
                &at.key("advance_speed"),
                "is used only with \"propeller\": true",
            );
        }
        match self.loading {
            LoadingKind::Bet => match &self.blade {
                Some(blade) => self.check_blade(blade, at, p),
                None => p.add(
                    &at.key("blade"),
                    "is required for \"bet\" loading (or set \"loading\": \"prescribed\")",
                ),
            },
            LoadingKind::Prescribed => self.check_prescribed(at, p),
        }
        let pitch = at.key("pitch");
        p.finite(&pitch.key("collective_deg"), self.pitch.collective_deg);
        p.finite(&pitch.key("cyclic_cos_deg"), self.pitch.cyclic_cos_deg);
        p.finite(&pitch.key("cyclic_sin_deg"), self.pitch.cyclic_sin_deg);
        if let Some(x) = self.pitch.collective_reference_r_over_r {
            if !(x.is_finite() && x > 0.0 && x <= 1.0) {
                p.add(
                    &pitch.key("collective_reference_r_over_R"),
                    format!("must lie in (0, 1], got {x}"),
                );
            }
        }
        let flapping = at.key("flapping");
        p.finite(&flapping.key("coning_deg"), self.flapping.coning_deg);
        p.finite(&flapping.key("cos_deg"), self.flapping.cos_deg);
        p.finite(&flapping.key("sin_deg"), self.flapping.sin_deg);
        let trim = at.key("trim");
        let t = &self.trim;
        if t.update_frequency == 0 {
            p.add(&trim.key("update_frequency"), "must be ≥ 1, got 0");
        }
        if !(t.relaxation > 0.0 && t.relaxation <= 1.0) {
            p.add(
                &trim.key("relaxation"),
                format!("must lie in (0, 1], got {}", t.relaxation),
            );
        }
        p.positive(&trim.key("perturbation_deg"), t.perturbation_deg);
        p.positive(&trim.key("max_step_deg"), t.max_step_deg);
        p.positive(&trim.key("cyclic_limit_deg"), t.cyclic_limit_deg);
        p.positive(&trim.key("tolerance"), t.tolerance);
        let [lo, hi] = t.collective_limits_deg;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            p.add(
                &trim.key("collective_limits_deg"),
                format!("must be [low, high] with low < high, got [{lo}, {hi}]"),
            );
        }
        for (key, v) in [
            ("ct", t.target.ct),
            ("cmx", t.target.cmx),
            ("cmy", t.target.cmy),
        ] {
            p.finite(&trim.key("target").key(key), v);
        }
        let tip = at.key("tip_loss");
        if !(self.tip_loss.limit > 0.0 && self.tip_loss.limit < 1.0) {
            p.add(
                &tip.key("limit"),
                format!("must lie in (0, 1), got {}", self.tip_loss.limit),
            );
        }
        if !(self.tip_loss.tuning.is_finite() && self.tip_loss.tuning >= 1.0) {
            p.add(
                &tip.key("tuning"),
                format!(
                    "must be ≥ 1 (1 is classical Prandtl), got {}",
                    self.tip_loss.tuning
                ),
            );
        }
    }

    fn check_prescribed(&self, at: &JsonPath, p: &mut Problems) {
        let here = at.key("prescribed");
        let Some(table) = &self.prescribed else {
            p.add(&here, "is required for \"prescribed\" loading: {\"uniform_ct\": CT} or {\"r_over_R\": [...], \"dct_dr\": [...], \"dcq_dr\": [...]}");
            return;
        };
        match table.uniform_ct {
            Some(ct) => {
                p.finite(&here.key("uniform_ct"), ct);
                if !table.r_over_r.is_empty() {
                    p.add(
                        &here.key("r_over_R"),
                        "give either uniform_ct or a radial table, not both",
                    );
                }
            }
            None => {
                let n = table.r_over_r.len();
                if n < 2 {
                    p.add(
                        &here.key("r_over_R"),
                        format!("needs at least 2 stations, got {n}"),
                    );
                }
                if table.dct_dr.len() != n {
                    p.add(
                        &here.key("dct_dr"),
                        format!("has {} values for {n} stations", table.dct_dr.len()),
                    );
                }
                if !table.dcq_dr.is_empty() && table.dcq_dr.len() != n {
                    p.add(
                        &here.key("dcq_dr"),
                        format!("has {} values for {n} stations", table.dcq_dr.len()),
                    );
                }
                for (k, &x) in table.r_over_r.iter().enumerate() {
                    if !(x.is_finite() && (0.0..=1.0).contains(&x))
                        || (k > 0 && x <= table.r_over_r[k - 1])
                    {
                        p.add(
                            &here.key("r_over_R").index(k),
                            format!("must increase strictly within [0, 1], got {x}"),
                        );
                    }
                }
                for (key, values) in [("dct_dr", &table.dct_dr), ("dcq_dr", &table.dcq_dr)] {
                    for (k, &v) in values.iter().enumerate() {
                        p.finite(&here.key(key).index(k), v);
                    }
                }
            }
        }
    }

    fn check_blade(&self, blade: &BladeConfig, at: &JsonPath, p: &mut Problems) {
        let stations = at.key("blade").key("stations");
        let list = &blade.stations;
        if list.len() < 2 {
            p.add(
                &stations,
                format!(
                    "needs at least 2 stations (root to tip), got {}",
                    list.len()
                ),
            );
        }
        for (k, s) in list.iter().enumerate() {
            let here = stations.index(k);
            p.positive(&here.key("chord"), s.chord);
            p.finite(&here.key("twist_deg"), s.twist_deg);
            if !(s.r_over_r.is_finite() && (0.0..=1.0).contains(&s.r_over_r)) {
                p.add(
                    &here.key("r_over_R"),
                    format!("must lie in [0, 1], got {}", s.r_over_r),
                );
            }
            if k > 0 && s.r_over_r <= list[k - 1].r_over_r {
                p.add(
                    &here.key("r_over_R"),
                    format!(
                        "must be greater than the previous station's {}, got {}",
                        list[k - 1].r_over_r,
                        s.r_over_r
                    ),
                );
            }
            if !self.airfoils.contains_key(&s.airfoil) {
                let known: Vec<&str> = self.airfoils.keys().map(String::as_str).collect();
                p.add(
                    &here.key("airfoil"),
                    format!(
                        "\"{}\" is not a key of airfoils (known: {})",
                        s.airfoil,
                        known.join(", ")
                    ),
                );
            }
        }
        if let (Some(first), Some(last)) = (list.first(), list.last()) {
            let root = self.root_radius / self.tip_radius;
            if first.r_over_r > root + 1e-9 {
                p.add(
                    &stations.index(0).key("r_over_R"),
                    format!(
                        "the stations must start at or inside the root (r/R = {root}), got {}",
                        first.r_over_r
                    ),
                );
            }
            if last.r_over_r < 1.0 - 1e-9 {
                p.add(
                    &stations.index(list.len() - 1).key("r_over_R"),
                    format!(
                        "the stations must reach the tip (r/R = 1), got {}",
                        last.r_over_r
                    ),
                );
            }
        }
    }
}
