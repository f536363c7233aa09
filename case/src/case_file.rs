//! The case file of `vbm run`: a library configuration (fluid, rotors) with the program's own
//! sections, `flow` (which flow the rotors run in) and `output` (where results go). The library
//! accepts and ignores these sections; this module reads and checks them, reporting every
//! problem of the whole file at once, with paths and lines as the library does.

use std::path::Path;

use serde::Deserialize;
use vbm::config::reference::{Documented, Table};
use vbm::config::{self, Config, JsonPath, Problems, Source};
use vbm::documented;

use crate::error::Result;

/// A case: the library's configuration and the program's sections.
#[derive(Clone, Debug)]
pub struct Case {
    /// Fluid and rotors.
    pub config: Config,
    /// Where the case came from.
    pub source: Source,
    /// The flow section, if the file has one (`vbm run` needs it; `vbm check` does not).
    pub flow: Option<FlowConfig>,
    /// The output section (defaults when absent).
    pub output: OutputConfig,
}

/// The program's sections of a case file; every other key is the library's.
#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    flow: Option<FlowConfig>,
    #[serde(default)]
    output: Option<OutputConfig>,
}

impl Case {
    /// Reads, parses and checks the case file at `path`.
    pub fn from_file(path: &Path) -> Result<Case> {
        let (text, source) = Source::read(path)?;
        Case::parse(&text, source)
    }

    /// Parses and checks a case's text; the problems of the library's part and of the
    /// program's sections are reported together.
    pub fn parse(text: &str, source: Source) -> Result<Case> {
        let origin = source.origin.as_str();
        let sections = config::problems::deserialize::<Sections>(text, origin);
        // On an inflow model the runner names the disk cells itself: no slab to size.
        let standalone = sections
            .as_ref()
            .is_ok_and(|s| s.flow.as_ref().is_some_and(|f| f.model != FlowModel::Cfd));
        let usage = config::Usage {
            named_cells: standalone,
        };
        let library = Config::parse_for(text, origin, usage);
        let sections = sections.and_then(|s| {
            let mut problems = Problems::new(text);
            if let Some(flow) = &s.flow {
                flow.check(&JsonPath::default().key("flow"), &mut problems);
            }
            problems.into_result(origin).map(|()| s)
        });
        match (library, sections) {
            (Ok(config), Ok(sections)) => Ok(Case {
                config,
                source,
                flow: sections.flow,
                output: sections.output.unwrap_or_default(),
            }),
            (
                Err(vbm::Error::Config {
                    origin,
                    mut problems,
                }),
                Err(vbm::Error::Config { problems: more, .. }),
            ) => {
                // A syntax error is found by both readers: report it once.
                for problem in more {
                    if !problems.contains(&problem) {
                        problems.push(problem);
                    }
                }
                Err(vbm::Error::Config { origin, problems }.into())
            }
            (Err(e), _) | (_, Err(e)) => Err(e.into()),
        }
    }

    /// The flow section, or an error saying that a case needs one.
    pub fn flow(&self) -> Result<&FlowConfig> {
        self.flow.as_ref().ok_or_else(|| {
            crate::Error::Case(format!(
                "{}: a case needs a \"flow\" section, e.g. \"flow\": {{\"model\": \"bemt\", \"freestream\": [0, 0, 0]}}",
                self.source.origin
            ))
        })
    }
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

/// The factor K of the uniform model's longitudinal inflow: a named form or a number.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum GlauertFactor {
    /// "coleman" or "drees".
    Named(GlauertForm),
    /// A constant K.
    Constant(f64),
}

/// The named forms of K.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GlauertForm {
    /// K = tan(χ/2).
    #[default]
    Coleman,
    /// K = (4/3)(1 − cos χ − 1.8μ²)/sin χ.
    Drees,
}

impl Default for GlauertFactor {
    fn default() -> Self {
        GlauertFactor::Named(GlauertForm::Coleman)
    }
}

impl From<GlauertFactor> for vbm::standalone::Glauert {
    fn from(k: GlauertFactor) -> Self {
        match k {
            GlauertFactor::Named(GlauertForm::Coleman) => vbm::standalone::Glauert::Coleman,
            GlauertFactor::Named(GlauertForm::Drees) => vbm::standalone::Glauert::Drees,
            GlauertFactor::Constant(k) => vbm::standalone::Glauert::Constant(k),
        }
    }
}

documented! {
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
    /// Uniform model: add the linear longitudinal inflow variation λ_i(1 + K (r/R) cos ψ_w).
    /// Default false.
    #[serde(default)]
    pub longitudinal: bool,
    /// Uniform model: the factor K of the longitudinal variation, with the wake skew angle
    /// χ = atan(μ/λ): "coleman" (K = tan(χ/2)), "drees" (K = (4/3)(1 − cos χ − 1.8μ²)/sin χ)
    /// or a number (a constant K, e.g. 0.8). Default "coleman".
    #[serde(default)]
    pub glauert: GlauertFactor,
    /// BEMT: Prandtl's tip and hub loss in the momentum balance (the hub's at the root
    /// radius). Default true.
    #[serde(default = "default_true")]
    pub bemt_tip_loss: bool,
    /// BEMT: the swirl a′Ωr each annulus' torque puts in the air at the disk, from its angular
    /// momentum, in the blades' velocity triangle. Default true.
    #[serde(default = "default_true")]
    pub bemt_swirl: bool,
    /// Most trim updates of a standalone run. Default 30.
    #[serde(default = "default_trim_updates")]
    pub trim_updates: usize,
    /// Built-in solver: the generated grid.
    #[serde(default)]
    pub grid: GridConfig,
    /// Built-in solver: the most grid cells a run may have (a guard against a typo in the grid
    /// size; runs that exceed the machine's available memory are refused as well, with the
    /// estimate). Default 20 000 000.
    #[serde(default = "default_max_cells")]
    pub max_cells: usize,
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
    /// A time history after the steady (trimmed) start, on an inflow model or the built-in
    /// solver. Default none.
    #[serde(default)]
    pub time: Option<TimeConfig>,
}
}

documented! {
/// A time history: from the steady, trimmed state, `steps` steps of `dt` with the events
/// applied at their times. Pitt–Peters inflow is dynamic (M ν̇ + L⁻¹ ν = C); uniform and BEMT
/// inflow are quasi-steady; the built-in solver is time-accurate (second order, a projection
/// each stage); hinged and gimballed blades follow their flap equations, drives their speed.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Time step [s]. Required.
    pub dt: f64,
    /// Number of time steps. Required.
    pub steps: usize,
    /// Changes during the run, each at time `t` [s] after the start. Default none.
    #[serde(default)]
    pub events: Vec<TimeEvent>,
    /// Built-in solver: the largest divergence max |∇·u| L/U a step may leave (L the longest
    /// domain side, U the largest speed); a step above it stops the run. Default 1e-6.
    #[serde(default = "default_divergence_tolerance")]
    pub divergence_tolerance: f64,
    /// Built-in solver: where the march starts, "steady" (the converged steady solution, with
    /// actuator lines as their disks) or "rest" (the free stream everywhere, the rotors
    /// starting up at once). Default "steady".
    #[serde(default)]
    pub start: TimeStart,
}
}

/// Where a time-accurate run on the built-in solver starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeStart {
    /// From the steady solution (actuator lines as their disks).
    #[default]
    Steady,
    /// From the free stream, the rotors switched on at t = 0.
    Rest,
}

fn default_divergence_tolerance() -> f64 {
    1e-6
}

documented! {
/// A change during a time history.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeEvent {
    /// When [s] after the start (applied before the first step that starts at or after it).
    /// Required.
    pub t: f64,
    /// The new collective pitch of every rotor [deg] (the cyclic stays). Default: unchanged.
    #[serde(default)]
    pub collective_deg: Option<f64>,
    /// The new hub angular velocity (body rates) of every rotor [rad/s], global frame
    /// [ω_x, ω_y, ω_z]. Default: unchanged.
    #[serde(default)]
    pub rates: Option<[f64; 3]>,
    /// The new free stream [m/s] (a wind step or gust; the BEMT model takes axial ones only).
    /// Default: unchanged.
    #[serde(default)]
    pub freestream: Option<[f64; 3]>,
}
}

documented! {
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
fn default_max_cells() -> usize {
    20_000_000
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

documented! {
/// Where a case writes its outputs. The folder is the run's: each run replaces its whole set
/// at once (the previous set or the new one, never a mix) and refuses a folder holding files
/// no vbm run wrote.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Output folder (relative to the case file's folder). Default "out".
    #[serde(default = "default_output_dir")]
    pub dir: String,
    /// Write the output set with its checkpoint every this many iterations of the built-in
    /// solver or steps of a time history, so that a run killed on the way can go on from
    /// there (`vbm run --restart`); 0: only at the end and on an interruption. Default 0.
    #[serde(default)]
    pub checkpoint_every: usize,
    /// Built-in solver in time: write the flow (`flow_NNNN.vtk`: velocity, pressure, source)
    /// every this many time steps; 0: none. Default 0.
    #[serde(default)]
    pub every: usize,
}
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

impl FlowConfig {
    /// Records the problems of the flow section at `at`.
    fn check(&self, at: &JsonPath, p: &mut Problems) {
        if let GlauertFactor::Constant(k) = self.glauert {
            p.finite(&at.key("glauert"), k);
        }
        for (k, v) in self.freestream.iter().enumerate() {
            p.finite(&at.key("freestream").index(k), *v);
        }
        if self.rings == 0 {
            p.add(&at.key("rings"), "must be ≥ 1, got 0");
        }
        if self.points_per_ring == 0 {
            p.add(&at.key("points_per_ring"), "must be ≥ 1, got 0");
        }
        let grid = at.key("grid");
        for (a, [lo, hi]) in self.grid.extent_radii.iter().enumerate() {
            let key = grid.key("extent_radii").index(a);
            if !(*lo < -1.0 && *hi > 1.0) {
                p.add(
                    &key,
                    format!(
                        "must reach beyond the rotors, [lo < -1, hi > 1] radii; got [{lo}, {hi}]"
                    ),
                );
            }
        }
        p.positive(&grid.key("cells_per_radius"), self.grid.cells_per_radius);
        if !(self.grid.growth >= 1.0 && self.grid.growth <= 1.5) {
            p.add(
                &grid.key("growth"),
                format!("must be in [1, 1.5], got {}", self.grid.growth),
            );
        }
        if self.max_cells == 0 {
            p.add(&at.key("max_cells"), "must be ≥ 1, got 0");
        }
        if self.max_iterations == 0 {
            p.add(&at.key("max_iterations"), "must be ≥ 1, got 0");
        }
        p.positive(&at.key("tolerance"), self.tolerance);
        if let Some(nu) = self.eddy_viscosity {
            if !(nu >= 0.0 && nu.is_finite()) {
                p.add(&at.key("eddy_viscosity"), format!("must be ≥ 0, got {nu}"));
            }
        }
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            p.add(
                &at.key("cfl"),
                format!("must be in (0, 1], got {}", self.cfl),
            );
        }
        if let Some(time) = &self.time {
            let at = at.key("time");
            p.positive(&at.key("dt"), time.dt);
            p.positive(&at.key("divergence_tolerance"), time.divergence_tolerance);
            if time.steps == 0 {
                p.add(&at.key("steps"), "must be ≥ 1, got 0");
            }
            for (k, event) in time.events.iter().enumerate() {
                let at = at.key("events").index(k);
                if !(event.t.is_finite() && event.t >= 0.0) {
                    p.add(
                        &at.key("t"),
                        format!("must be a time ≥ 0 s after the start, got {}", event.t),
                    );
                }
                match (event.collective_deg, event.rates, event.freestream) {
                    (None, None, None) => p.add(
                        &at,
                        "changes nothing: give \"collective_deg\" [deg], \"rates\" [p, q, r] in rad/s, \"freestream\" [m/s], or several",
                    ),
                    (collective, rates, freestream) => {
                        if let Some(c) = collective {
                            p.finite(&at.key("collective_deg"), c);
                        }
                        for (k, w) in rates.iter().flatten().enumerate() {
                            p.finite(&at.key("rates").index(k), *w);
                        }
                        for (k, v) in freestream.iter().flatten().enumerate() {
                            p.finite(&at.key("freestream").index(k), *v);
                        }
                    }
                }
            }
        }
    }
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            dir: default_output_dir(),
            checkpoint_every: 0,
            every: 0,
        }
    }
}

/// The reference tables of the program's sections.
pub const TABLES: &[Table] = &[
    FlowConfig::TABLE,
    GridConfig::TABLE,
    TimeConfig::TABLE,
    TimeEvent::TABLE,
    OutputConfig::TABLE,
];

/// The configuration reference of a case file: the library's tables, then the program's.
pub fn reference() -> String {
    let tables: Vec<Table> = config::schema::TABLES
        .iter()
        .chain(TABLES)
        .copied()
        .collect();
    config::reference::markdown(
        "vbm configuration reference",
        "Generated from the schema's types (`src/config/schema.rs`, `case/src/case_file.rs`) by \
         `vbm config-reference`; do not edit. Keys are JSON object keys; unknown keys are errors. \
         `flow` and `output` are read by the case runner (`vbm run`, Python `vbm.run`); a library host ignores them.",
        &tables,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Case> {
        let source = Source {
            origin: "case.json".into(),
            base_dir: Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples")).into(),
        };
        Case::parse(text, source)
    }

    fn problems(text: &str) -> Vec<String> {
        match parse(text) {
            Err(crate::Error::Model(vbm::Error::Config { problems, .. })) => {
                problems.iter().map(ToString::to_string).collect()
            }
            other => panic!("expected configuration problems, got {other:?}"),
        }
    }

    const ROTOR: &str = r#"{"name": "r", "centre": [0, 0, 0], "tip_radius": 1, "thickness": 0.1,
        "blades": 2, "rpm": 100, "loading": "prescribed", "prescribed": {"uniform_ct": 0.01}}"#;

    #[test]
    fn the_problems_of_the_rotors_and_of_the_flow_are_reported_together() {
        let text = format!(
            "{{\"rotors\": [{}],\n \"flow\": {{\"model\": \"cfd\", \"cfl\": 3}}}}",
            ROTOR.replace("\"rpm\": 100", "\"rpm\": -1")
        );
        let found = problems(&text);
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(found[0].starts_with("rotors[0].rpm (line 2): must be > 0"));
        assert_eq!(found[1], "flow.cfl (line 3): must be in (0, 1], got 3");
    }

    #[test]
    fn a_syntax_error_is_reported_once_and_an_unknown_flow_key_names_the_valid_ones() {
        assert_eq!(problems("{\"rotors\": [").len(), 1);
        let found = problems(&format!(
            "{{\"rotors\": [{ROTOR}], \"flow\": {{\"model\": \"bemt\", \"ring\": 3}}}}"
        ));
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(found[0].contains("unknown field `ring`, expected one of `model`, `freestream`"));
    }

    #[test]
    fn an_inflow_model_case_needs_no_slab_thickness_and_the_flow_solver_asks_for_it() {
        let rotor = ROTOR.replace("\"thickness\": 0.1,", "");
        let case = |model: &str| {
            format!("{{\"rotors\": [{rotor}], \"flow\": {{\"model\": \"{model}\"}}}}")
        };
        for model in ["uniform", "bemt", "pitt-peters"] {
            assert!(parse(&case(model)).is_ok(), "{model}");
        }
        let found = problems(&case("cfd"));
        assert!(
            found.len() == 1
                && found[0].contains("rotors[0].thickness")
                && found[0].contains("embedded"),
            "{found:?}"
        );
    }

    #[test]
    fn the_glauert_factor_is_a_name_or_a_number() {
        let flow = |k: &str| {
            parse(&format!(
                "{{\"rotors\": [{ROTOR}], \"flow\": {{\"model\": \"uniform\", \"glauert\": {k}}}}}"
            ))
        };
        let k = |text: &str| flow(text).unwrap().flow.unwrap().glauert;
        assert_eq!(k("0.8"), GlauertFactor::Constant(0.8));
        assert_eq!(k("\"drees\""), GlauertFactor::Named(GlauertForm::Drees));
        assert!(flow("\"glauert\"").is_err());
    }

    #[test]
    fn a_case_without_output_writes_to_out_and_without_flow_says_what_to_add() {
        let case = parse(&format!("{{\"rotors\": [{ROTOR}]}}")).unwrap();
        assert_eq!(case.output.dir, "out");
        let message = case.flow().unwrap_err().to_string();
        assert!(message.starts_with("case.json: a case needs a \"flow\" section"));
    }

    #[test]
    fn the_reference_lists_every_section_with_the_keys_serde_reads() {
        for table in config::schema::TABLES.iter().chain(TABLES) {
            assert_eq!((table.keys)().len(), table.fields.len(), "{}", table.name);
        }
        let text = reference();
        assert!(text.contains("## RotorConfig") && text.contains("## GridConfig"));
        assert!(text.contains(
            "| `cells_per_radius` | `f64` | Cells per radius in the uniform core. Default 8. |"
        ));
    }
}
