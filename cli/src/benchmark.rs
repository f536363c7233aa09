//! The performance report of `vbm bench`: airfoil lookups, source evaluation per core and on
//! all cores, floating-disk cell location on 1 M / 4 M / 16 M cells, the cost of a trim
//! update and the built-in flow solver's cell updates per second. The scenarios (rotor
//! configurations, meshes, inputs) are public so the criterion benches in `benches/` time
//! exactly the same work.

use std::f64::consts::TAU;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::Result;
use vbm::airfoil::{format, Airfoil};
use vbm::math::{Real, Vector3};
use vbm::physics::record::DiskRecord;
use vbm::Model;
use vbm_case::case_file::Case;
use vbm_case::flow::Coupled;

/// A small deterministic generator (xorshift64*), so every run probes the same points.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform number in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        lo + (hi - lo) * (bits as f64 / (1u64 << 53) as f64)
    }
}

/// 1024 random (α [rad], Re, Mach) inside the shipped NACA 0012 table: |α| ≤ 25°,
/// Re 1e5–5e6, M 0–0.7.
pub fn lookup_points() -> Vec<(f64, f64, f64)> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    (0..1024)
        .map(|_| {
            let alpha = rng.uniform(-25f64.to_radians(), 25f64.to_radians());
            let reynolds = 10f64.powf(rng.uniform(5.0, 6.7));
            let mach = rng.uniform(0.0, 0.7);
            (alpha, reynolds, mach)
        })
        .collect()
}

/// Cl + Cd of every point (the blade-element hot path); the sum keeps the work alive.
pub fn lookup_all(airfoil: &Airfoil, points: &[(f64, f64, f64)]) -> f64 {
    points
        .iter()
        .map(|&(alpha, re, m)| {
            let s = airfoil.lookup(black_box(alpha), black_box(re), black_box(m));
            s.cl + s.cd
        })
        .sum()
}

/// What the controller of the benchmark rotor moves at every call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Nothing: the configured angles.
    Off,
    /// Full trim (CT, CMx, CMy; 3 angles).
    Trim,
    /// Hinged flapping (β0, β1c, β1s; 3 angles), no trim.
    Flapping,
    /// Full trim of a hinged rotor to CT and zero flapping (6 angles).
    TrimAndFlapping,
}

/// A 4-bladed rotor of radius 5 m in forward flight (NACA 0012 over α, Re and Mach, Prandtl
/// tip loss, cyclic pitch), with the controller `control` updating at every call.
pub fn forward_flight_rotor(airfoil: &Path, control: Control) -> String {
    let mut rotor = serde_json::json!({
        "name": "bench", "centre": [0.0, 0.0, 0.0],
        "tip_radius": 5.0, "root_radius": 1.0, "thickness": 0.2,
        "blades": 4, "rpm": 350.0,
        "blade": {"stations": [
            {"r_over_R": 0.2, "chord": 0.35, "twist_deg": 0.0, "airfoil": "naca0012"},
            {"r_over_R": 1.0, "chord": 0.35, "twist_deg": -8.0, "airfoil": "naca0012"}]},
        "airfoils": {"naca0012": airfoil},
        "pitch": {"collective_deg": 9.0, "cyclic_cos_deg": 1.0, "cyclic_sin_deg": -2.0},
        "tip_loss": {"model": "prandtl"}
    });
    let hinged = serde_json::json!({"model": "hinged", "hinge_offset": 0.04, "lock_number": 8.0});
    match control {
        Control::Off => {}
        Control::Trim => {
            rotor["trim"] = serde_json::json!({
                "mode": "full", "target": {"ct": 0.006, "cmx": 0.0002, "cmy": -0.0001},
                "update_frequency": 1
            });
        }
        Control::Flapping => {
            rotor["flapping"] = hinged;
            rotor["trim"] = serde_json::json!({"update_frequency": 1});
        }
        Control::TrimAndFlapping => {
            rotor["flapping"] = hinged;
            rotor["trim"] = serde_json::json!({
                "mode": "full",
                "target": {"ct": 0.006, "beta_1c_deg": 0.0, "beta_1s_deg": 0.0},
                "update_frequency": 1
            });
        }
    }
    serde_json::json!({ "rotors": [rotor] }).to_string()
}

/// Cell centres (3n) and volumes (n) of a polar mesh filling the disk of
/// [`forward_flight_rotor`]: `rings` × `sectors` cells, all of them disk cells.
pub fn polar_disk(rings: usize, sectors: usize) -> (Vec<Real>, Vec<Real>) {
    let (r_in, r_out, thickness) = (1.0, 5.0, 0.2);
    let dr = (r_out - r_in) / rings as Real;
    let dpsi = TAU / sectors as Real;
    let mut centres = Vec::with_capacity(3 * rings * sectors);
    let mut volumes = Vec::with_capacity(rings * sectors);
    for i in 0..rings {
        let (a, b) = (r_in + i as Real * dr, r_in + (i + 1) as Real * dr);
        let r = 0.5 * (a + b);
        for j in 0..sectors {
            let psi = (j as Real + 0.5) * dpsi;
            centres.extend([r * psi.cos(), r * psi.sin(), 0.0]);
            volumes.push(0.5 * (b * b - a * a) * dpsi * thickness);
        }
    }
    (centres, volumes)
}

/// A forward-flight velocity field (35 m/s edgewise with a linear inflow) at `centres`.
pub fn forward_flight_velocity(centres: &[Real]) -> Vec<Real> {
    centres
        .chunks(3)
        .flat_map(|x| [35.0 + 0.5 * x[1], 0.3 * x[0], -6.0 - 0.4 * x[0]])
        .collect()
}

/// A floating disk of radius 0.45 in the unit cube, tilted 40° in pitch and 25° in bank.
pub fn floating_rotor(airfoil: &Path) -> String {
    serde_json::json!({"rotors": [{
        "name": "bench", "centre": [0.5, 0.5, 0.5], "pitch_deg": 40.0, "bank_deg": 25.0,
        "tip_radius": 0.45, "root_radius": 0.05, "mode": "floating", "blades": 4, "rpm": 2000.0,
        "blade": {"stations": [{"r_over_R": 0.1, "chord": 0.03, "airfoil": "f"},
                               {"r_over_R": 1.0, "chord": 0.03, "airfoil": "f"}]},
        "airfoils": {"f": airfoil}
    }]})
    .to_string()
}

/// The unit cube cut into `side`³ boxes.
pub struct BoxMesh {
    /// Cell centres (3n) [m].
    pub centres: Vec<Real>,
    /// Cell volumes (n) [m³].
    pub volumes: Vec<Real>,
    /// Lower corners (3n) [m].
    pub min: Vec<Real>,
    /// Upper corners (3n) [m].
    pub max: Vec<Real>,
}

impl BoxMesh {
    /// The mesh of `side`³ cells, x fastest.
    pub fn cube(side: usize) -> BoxMesh {
        let n = side * side * side;
        let h = 1.0 / side as Real;
        let mut mesh = BoxMesh {
            centres: Vec::with_capacity(3 * n),
            volumes: vec![h * h * h; n],
            min: Vec::with_capacity(3 * n),
            max: Vec::with_capacity(3 * n),
        };
        for k in 0..side {
            for j in 0..side {
                for i in 0..side {
                    let lo = [i as Real * h, j as Real * h, k as Real * h];
                    mesh.centres.extend(lo.map(|x| x + 0.5 * h));
                    mesh.min.extend(lo);
                    mesh.max.extend(lo.map(|x| x + h));
                }
            }
        }
        mesh
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.volumes.len()
    }

    /// True if the mesh has no cells.
    pub fn is_empty(&self) -> bool {
        self.volumes.is_empty()
    }
}

/// The built-in solver on the hover case at `case` (the README example), with its grid.
pub fn hover(case: &Path) -> Result<Coupled> {
    let case = Case::from_file(case)?;
    let model = Model::from_config(&case.config, &case.source, None)?;
    Coupled::new(model, case.flow()?)
}

/// The median time of `f`, called at least `min_calls` times and until `budget` has passed
/// (after one untimed warm-up call).
pub fn median_time(budget: Duration, min_calls: usize, mut f: impl FnMut()) -> Duration {
    f();
    let start = Instant::now();
    let mut times = Vec::new();
    while times.len() < min_calls || start.elapsed() < budget {
        let t = Instant::now();
        f();
        times.push(t.elapsed());
    }
    times.sort();
    times[times.len() / 2]
}

/// What the report measures and at which size.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The NACA 0012 table shipped in `airfoils/`.
    pub airfoil: PathBuf,
    /// The hover case of the flow-solver benchmark (`examples/hover.json`).
    pub hover_case: PathBuf,
    /// Rings × sectors of the polar disk mesh (1000 × 1000 = 1 M disk cells).
    pub disk: (usize, usize),
    /// Box meshes of the location benchmark, as cells per side (100, 159, 252: 1 M, 4 M, 16 M).
    pub location_sides: Vec<usize>,
    /// Rings × sectors of the rotor of the cost-per-host-cell rows (200 × 250 = 50 k disk cells).
    pub mesh_disk: (usize, usize),
    /// Host meshes of the cost-per-host-cell rows, in cells (80 k, 1 M, 10 M).
    pub mesh_sizes: Vec<usize>,
    /// Flow iterations before timing (the first pressure solves are not typical).
    pub flow_warm_up: usize,
    /// Grids of the actuator-line rows, in cells per radius (8, 16, 32).
    pub line_grids: Vec<usize>,
    /// Time spent per measurement.
    pub budget: Duration,
    /// Which parts to run (all when empty).
    pub only: Vec<Part>,
}

/// The parts of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Airfoil table lookups.
    Lookups,
    /// Blade-element source evaluation.
    Sources,
    /// Floating-disk cell location.
    Locate,
    /// Trim updates.
    Trim,
    /// The built-in flow solver.
    Flow,
    /// Cost per host cell: dense and sparse source calls in meshes of growing size.
    Mesh,
    /// An actuator line's time step against the same rotor's disk, on the same cells.
    Line,
}

impl Part {
    /// Every part, in report order.
    pub const ALL: [Part; 7] = [
        Part::Lookups,
        Part::Sources,
        Part::Locate,
        Part::Trim,
        Part::Flow,
        Part::Mesh,
        Part::Line,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Part::Lookups => "lookups",
            Part::Sources => "sources",
            Part::Locate => "locate",
            Part::Trim => "trim",
            Part::Flow => "flow",
            Part::Mesh => "mesh",
            Part::Line => "line",
        }
    }
}

impl std::str::FromStr for Part {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Part, String> {
        Part::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Part::ALL.iter().map(|p| p.name()).collect();
                format!("unknown part \"{s}\"; the parts are {}", names.join(", "))
            })
    }
}

impl Settings {
    /// The full report from the repository at `root`: 1 M disk cells, 1 M / 4 M / 16 M location.
    pub fn full(root: &Path) -> Settings {
        Settings {
            airfoil: root.join("airfoils/naca0012.json"),
            hover_case: root.join("examples/hover.json"),
            disk: (1000, 1000),
            location_sides: vec![100, 159, 252],
            mesh_disk: (200, 250),
            mesh_sizes: vec![80_000, 1_000_000, 10_000_000],
            flow_warm_up: 100,
            line_grids: vec![8, 16, 32],
            budget: Duration::from_secs(2),
            only: Vec::new(),
        }
    }

    /// A report of 1/16 of the sizes in a few seconds (to check the command, not to quote).
    pub fn quick(root: &Path) -> Settings {
        Settings {
            disk: (250, 250),
            location_sides: vec![40, 63, 100],
            mesh_disk: (50, 63),
            mesh_sizes: vec![5_000, 62_500, 625_000],
            flow_warm_up: 5,
            line_grids: vec![8, 16],
            budget: Duration::from_millis(200),
            ..Settings::full(root)
        }
    }

    fn runs(&self, part: Part) -> bool {
        self.only.is_empty() || self.only.contains(&part)
    }
}

/// One line of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// What is measured.
    pub what: String,
    /// Problem size.
    pub size: String,
    /// Time per operation.
    pub time: String,
    /// The rate (operations per second).
    pub rate: String,
}

/// Runs the parts of the report that `settings` asks for, calling `progress` with each row as
/// it is measured.
pub fn run(settings: &Settings, mut progress: impl FnMut(&Row)) -> Result<Vec<Row>> {
    let threads = rayon::current_num_threads();
    let mut rows = Vec::new();
    let mut push = |row: Row| {
        progress(&row);
        rows.push(row);
    };
    if settings.runs(Part::Lookups) {
        push(lookups(settings)?);
    }
    // The 1 M-cell disk of the source and trim rows, built once.
    let mut disk = None;
    if settings.runs(Part::Sources) {
        let disk = disk.get_or_insert_with(|| DiskCase::new(settings));
        for row in sources(settings, disk, threads)? {
            push(row);
        }
    }
    if settings.runs(Part::Locate) {
        for &side in &settings.location_sides {
            for row in locate(settings, side)? {
                push(row);
            }
        }
    }
    if settings.runs(Part::Trim) {
        let disk = disk.get_or_insert_with(|| DiskCase::new(settings));
        for row in trim(settings, disk, threads)? {
            push(row);
        }
    }
    if settings.runs(Part::Flow) {
        push(flow(settings, threads)?);
    }
    if settings.runs(Part::Mesh) {
        for &size in &settings.mesh_sizes {
            for row in host_mesh(settings, size)? {
                push(row);
            }
        }
    }
    if settings.runs(Part::Line) {
        for &grid in &settings.line_grids {
            for row in line_against_disk(settings, grid)? {
                push(row);
            }
        }
    }
    Ok(rows)
}

/// The Caradonna–Tung rotor of `examples/hover_line.json` on boxes of R/`cells_per_radius`
/// over [−1.5R, 1.5R]² × [−0.75R, 0.75R], in a uniform 7 m/s downwash: the median time of one
/// actuator-line step (advance, sparse sources) and of one sparse evaluation of the same rotor
/// as a floating disk on the same cells, on all worker threads.
fn line_against_disk(settings: &Settings, cells_per_radius: usize) -> Result<Vec<Row>> {
    let case = Case::from_file(&settings.hover_case.with_file_name("hover_line.json"))?;
    let radius = case.config.rotors[0].tip_radius;
    let h = radius / cells_per_radius as Real;
    let (nx, nz) = (3 * cells_per_radius, (3 * cells_per_radius).div_ceil(2));
    let mut mesh = BoxMesh {
        centres: Vec::new(),
        volumes: vec![h * h * h; nx * nx * nz],
        min: Vec::new(),
        max: Vec::new(),
    };
    for k in 0..nz {
        for j in 0..nx {
            for i in 0..nx {
                let lo = [i, j, k].map(|v| v as Real * h);
                let lo = [
                    lo[0] - 1.5 * radius,
                    lo[1] - 1.5 * radius,
                    lo[2] - 0.75 * radius - 0.5 * h,
                ];
                mesh.centres.extend(lo.map(|x| x + 0.5 * h));
                mesh.min.extend(lo);
                mesh.max.extend(lo.map(|x| x + h));
            }
        }
    }
    let mut disk_config = case.config.clone();
    disk_config.rotors[0].actuator = vbm::config::Actuator::Disk;
    disk_config.rotors[0].line = None;
    disk_config.rotors[0].mode = vbm::config::DiskMode::Floating;
    let mut times = Vec::new();
    for config in [&case.config, &disk_config] {
        let mut model = Model::from_config(config, &case.source, None)?;
        model.set_cells(&mesh.centres, &mesh.volumes)?;
        model.set_cell_boxes(&mesh.min, &mesh.max)?;
        let cells = model.disk_cells().to_vec();
        let velocity: Vec<Real> = cells.iter().flat_map(|_| [0.0, 0.0, -7.0]).collect();
        let mut source = vec![0.0; velocity.len()];
        let line = model.rotors()[0].line().is_some();
        let time = median_time(settings.budget, 3, || {
            if line {
                model.advance(2e-4).expect("a positive time step");
            }
            model
                .compute_sources_sparse(&cells, &velocity, None, &mut source, None)
                .expect("valid inputs");
        });
        times.push((time, cells.len()));
    }
    let elements = case.config.rotors[0].line.as_ref().map_or(0, |l| l.points) * 2;
    let ratio = times[0].0.as_secs_f64() / times[1].0.as_secs_f64();
    Ok(vec![
        Row {
            what: format!("actuator-line step (advance, sparse sources), {elements} elements, {cells_per_radius} cells/R"),
            size: format!("{} cells in reach", thousands(times[0].1)),
            time: seconds(times[0].0),
            rate: format!("{ratio:.1} disk evaluations"),
        },
        Row {
            what: format!("the same rotor as a floating disk, {cells_per_radius} cells/R"),
            size: format!("{} disk cells", thousands(times[1].1)),
            time: seconds(times[1].0),
            rate: format!("{} cells/s", millions(times[1].1 as f64 / times[1].0.as_secs_f64())),
        },
    ])
}

fn lookups(settings: &Settings) -> Result<Row> {
    let airfoil = format::load(&settings.airfoil, None)?;
    let points = lookup_points();
    let time = median_time(settings.budget, 10, || {
        black_box(lookup_all(&airfoil, &points));
    });
    let per = time.as_secs_f64() / points.len() as f64;
    Ok(Row {
        what: "airfoil lookup: Cl and Cd at random (α, Re, M), NACA 0012 (4 Re × 5 M)".into(),
        size: format!("{} points", points.len()),
        time: format!("{:.1} ns", per * 1e9),
        rate: format!("{} lookups/s", millions(1.0 / per)),
    })
}

/// The forward-flight rotor's polar disk with its inflow: the cells of the source and trim rows.
struct DiskCase {
    centres: Vec<Real>,
    volumes: Vec<Real>,
    velocity: Vec<Real>,
    source: Vec<Real>,
}

impl DiskCase {
    fn new(settings: &Settings) -> DiskCase {
        let (centres, volumes) = polar_disk(settings.disk.0, settings.disk.1);
        let velocity = forward_flight_velocity(&centres);
        let source = vec![0.0; centres.len()];
        DiskCase {
            centres,
            volumes,
            velocity,
            source,
        }
    }

    fn cells(&self) -> usize {
        self.volumes.len()
    }

    /// The median time of one `compute_sources` call of the rotor (with the controller
    /// `control` updating at every call, each update from the same angles, so a full Newton
    /// step) on `threads` worker threads (None: all).
    fn time(
        &mut self,
        settings: &Settings,
        control: Control,
        threads: Option<usize>,
    ) -> Result<Duration> {
        let mut model = self.model(settings, control, threads)?;
        let start = model.rotor_state(0).expect("one rotor");
        Ok(median_time(settings.budget, 3, || {
            model.set_rotor_pitch(0, start.pitch).expect("one rotor");
            model
                .set_rotor_flapping(0, start.flapping)
                .expect("one rotor");
            model
                .compute_sources(&self.velocity, None, &mut self.source, None)
                .expect("valid inputs");
        }))
    }

    /// The median time of the bandwidth reference on one thread: every disk cell read whole,
    /// its velocity gathered, a force and a record written per cell, and the dense sources
    /// zeroed and scattered, as a `compute_sources` call does, with a few flops in place of
    /// the blade element.
    fn reference_time(&mut self, settings: &Settings) -> Result<Duration> {
        let model = self.model(settings, Control::Off, Some(1))?;
        let cells = model.disk(0).expect("one rotor").cells();
        let mut forces = vec![Vector3::zeros(); cells.len()];
        let mut records = vec![DiskRecord::default(); cells.len()];
        let (velocity, source) = (&self.velocity, &mut self.source);
        Ok(median_time(settings.budget, 3, || {
            source.fill(0.0);
            for ((cell, force), record) in cells.iter().zip(&mut forces).zip(&mut records) {
                let at = 3 * cell.cell;
                let u = Vector3::new(velocity[at], velocity[at + 1], velocity[at + 2]);
                let dt = cell.chord * (u.dot(&cell.radial) + cell.twist + cell.airfoils.2);
                let dq = cell.r * u.dot(&cell.tangential) + cell.cos_psi * cell.sin_psi;
                let f = (cell.offset * dt - cell.tangential * dq) * cell.share;
                *force = f;
                *record = DiskRecord {
                    cell: cell.cell + cell.slot + cell.airfoils.0,
                    r: cell.r,
                    psi: cell.psi,
                    dt,
                    dq,
                    area: cell.area,
                    share: cell.share,
                    loss_factor: cell.radial_loss,
                    ..DiskRecord::default()
                };
                for k in 0..3 {
                    source[at + k] -= f[k] * cell.inv_volume;
                }
            }
            black_box((&forces, &records));
        }))
    }

    /// The median time of one time step of the hinged rotor: `advance` by 1 ms, then
    /// `compute_sources` (which integrates the flap equations), on all worker threads.
    fn time_step(&mut self, settings: &Settings) -> Result<Duration> {
        let mut model = self.model(settings, Control::Flapping, None)?;
        Ok(median_time(settings.budget, 3, || {
            model.advance(1e-3).expect("a positive time step");
            model
                .compute_sources(&self.velocity, None, &mut self.source, None)
                .expect("valid inputs");
        }))
    }

    /// The forward-flight rotor with `control` on these cells, on `threads` worker threads
    /// (None: all).
    fn model(
        &self,
        settings: &Settings,
        control: Control,
        threads: Option<usize>,
    ) -> Result<Model> {
        let config = forward_flight_rotor(&settings.airfoil, control);
        let base = settings.airfoil.parent().unwrap_or(Path::new("."));
        let mut model = Model::from_json(&config, base, threads)?;
        model.set_cells(&self.centres, &self.volumes)?;
        Ok(model)
    }
}

fn sources(settings: &Settings, disk: &mut DiskCase, threads: usize) -> Result<Vec<Row>> {
    let n = disk.cells();
    let mut rows = Vec::new();
    let mut single = 0.0;
    let mut counts = vec![1];
    if threads > 1 {
        counts.push(threads);
    }
    // The same arrays streamed by a loop of a few flops per cell, on one thread: what memory
    // alone would cost the 1-thread evaluation.
    let reference = disk.reference_time(settings)?;
    for count in counts {
        let time = disk.time(settings, Control::Off, Some(count))?;
        if count == 1 {
            let per_cell = time.as_secs_f64() / n as f64;
            let per_reference = reference.as_secs_f64() / n as f64;
            rows.push(Row {
                what: "bandwidth reference: the evaluation's arrays (disk cells, velocity, forces, records, sources) streamed with a few flops per cell, 1 thread".into(),
                size: format!("{} disk cells", thousands(n)),
                time: seconds(reference),
                rate: format!(
                    "{:.1} ns per cell; the evaluation {:.1} ns = {:.1} × this",
                    per_reference * 1e9,
                    per_cell * 1e9,
                    per_cell / per_reference
                ),
            });
        }
        let rate = n as f64 / time.as_secs_f64();
        if count == 1 {
            single = rate;
        }
        let per_core = if count > 1 {
            format!(
                " ({} per core, {:.0} % of 1 thread)",
                millions(rate / count as f64),
                100.0 * rate / (count as f64 * single)
            )
        } else {
            String::new()
        };
        rows.push(Row {
            what: format!(
                "source evaluation, forward flight, {count} thread{}",
                if count == 1 { "" } else { "s" }
            ),
            size: format!("{} disk cells", thousands(n)),
            time: seconds(time),
            rate: format!("{} cells/s{per_core}", millions(rate)),
        });
    }
    Ok(rows)
}

fn locate(settings: &Settings, side: usize) -> Result<Vec<Row>> {
    let mesh = BoxMesh::cube(side);
    let base = settings.airfoil.parent().unwrap_or(Path::new("."));
    let mut model = Model::from_json(&floating_rotor(&settings.airfoil), base, None)?;
    model.set_cells(&mesh.centres, &mesh.volumes)?;
    let build = median_time(settings.budget, 1, || {
        model
            .set_cell_boxes(&mesh.min, &mesh.max)
            .expect("valid boxes");
    });
    let cut = model.disk(0).expect("one rotor").cells().len();
    let mut step = 0;
    let relocate = median_time(settings.budget, 3, || {
        step += 1;
        let tilt = (40.0 + 0.5 * (step % 4) as Real).to_radians();
        model
            .set_rotor_pose(0, [0.5, 0.5, 0.5], tilt, 25f64.to_radians())
            .expect("valid pose");
    });
    let size = format!(
        "{} cells, {} cut ({:.2} %)",
        thousands(mesh.len()),
        thousands(cut),
        100.0 * cut as f64 / mesh.len() as f64
    );
    Ok(vec![
        Row {
            what: "cell location: register boxes, build the BVH, locate a tilted disk".into(),
            size: size.clone(),
            time: seconds(build),
            rate: format!(
                "{} cells/s",
                millions(mesh.len() as f64 / build.as_secs_f64())
            ),
        },
        Row {
            what: "cell location: re-locate after a pose change".into(),
            size,
            time: seconds(relocate),
            rate: format!("{:.1} % of the first", 100.0 * ratio(relocate, build)),
        },
    ])
}

fn trim(settings: &Settings, disk: &mut DiskCase, threads: usize) -> Result<Vec<Row>> {
    let n = disk.cells();
    let plain = disk.time(settings, Control::Off, None)?;
    let kinds = [
        (
            Control::Trim,
            "full trim (3 angles), Jacobian from the pass's tangents",
        ),
        (
            Control::Flapping,
            "hinged flapping (β0, β1c, β1s), Jacobian from the pass's tangents",
        ),
        (
            Control::TrimAndFlapping,
            "trim to CT and zero flapping of a hinged rotor (6 angles), Jacobian from the pass's tangents",
        ),
    ];
    let mut rows = Vec::new();
    let step = disk.time_step(settings)?;
    rows.push(Row {
        what: format!(
            "time step: hinged flap equations over dt = 1 ms (two-stage Rosenbrock, kept Jacobian) and the sources, {threads} threads"
        ),
        size: format!("{} disk cells", thousands(n)),
        time: seconds(step),
        rate: format!("{:.1} source evaluations", ratio(step, plain)),
    });
    for (control, what) in kinds {
        let update = disk.time(settings, control, None)?.saturating_sub(plain);
        rows.push(Row {
            what: format!("controller update: {what}, {threads} threads"),
            size: format!("{} disk cells", thousands(n)),
            time: seconds(update),
            rate: format!("{:.1} source evaluations", ratio(update, plain)),
        });
    }
    Ok(rows)
}

fn flow(settings: &Settings, threads: usize) -> Result<Row> {
    let mut run = hover(&settings.hover_case)?;
    for _ in 0..settings.flow_warm_up {
        run.iterate()?;
    }
    let cells = run.solver().grid.cell_count();
    let mut failure = None;
    let time = median_time(settings.budget, 5, || {
        if let Err(e) = run.iterate() {
            failure.get_or_insert(e);
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(Row {
        what: format!(
            "flow solver: one coupled iteration of examples/hover.json after {} (sources, trim, predictor, pressure, projection), {threads} threads",
            settings.flow_warm_up
        ),
        size: format!("{} cells", thousands(cells)),
        time: seconds(time),
        rate: format!(
            "{} cell updates/s",
            millions(cells as f64 / time.as_secs_f64())
        ),
    })
}

/// The rotor of [`polar_disk`] (`disk` rings × sectors) in a host mesh of `n` cells: its disk
/// cells spread evenly through the index range, the others in a layer above the disk, outside
/// its slab. Returns (centres, volumes).
pub fn padded_disk(disk: (usize, usize), n: usize) -> (Vec<Real>, Vec<Real>) {
    let (disk_centres, disk_volumes) = polar_disk(disk.0, disk.1);
    let m = disk_volumes.len();
    assert!(
        n >= m,
        "a host mesh of {n} cells cannot hold {m} disk cells"
    );
    let side = (n as Real).sqrt().ceil() as usize;
    let (mut centres, mut volumes) = (Vec::with_capacity(3 * n), Vec::with_capacity(n));
    let mut next_disk = 0;
    for c in 0..n {
        // Disk cell j sits at index ⌊j n / m⌋.
        if next_disk < m && c == next_disk * n / m {
            centres.extend_from_slice(&disk_centres[3 * next_disk..3 * next_disk + 3]);
            volumes.push(disk_volumes[next_disk]);
            next_disk += 1;
        } else {
            let (i, j) = (c % side, c / side);
            let h = 12.0 / side as Real;
            centres.extend([
                -6.0 + (i as Real + 0.5) * h,
                -6.0 + (j as Real + 0.5) * h,
                3.0,
            ]);
            volumes.push(h * h * 0.2);
        }
    }
    (centres, volumes)
}

/// One `compute_sources` call against one `compute_sources_sparse` call of the forward-flight
/// rotor (no controller, one thread) in a host mesh of `n` cells.
fn host_mesh(settings: &Settings, n: usize) -> Result<Vec<Row>> {
    let (centres, volumes) = padded_disk(settings.mesh_disk, n);
    let velocity = forward_flight_velocity(&centres);
    let config = forward_flight_rotor(&settings.airfoil, Control::Off);
    let base = settings.airfoil.parent().unwrap_or(Path::new("."));
    let mut model = Model::from_json(&config, base, Some(1))?;
    model.set_cells(&centres, &volumes)?;
    drop(centres);
    let cells = model.disk_cells().to_vec();
    let m = cells.len();
    let mut source = vec![0.0; 3 * n];
    let dense = median_time(settings.budget, 3, || {
        model
            .compute_sources(&velocity, None, &mut source, None)
            .expect("valid inputs");
    });
    drop(source);
    let disk_velocity: Vec<Real> = cells
        .iter()
        .flat_map(|&c| [velocity[3 * c], velocity[3 * c + 1], velocity[3 * c + 2]])
        .collect();
    let mut disk_source = vec![0.0; 3 * m];
    let sparse = median_time(settings.budget, 3, || {
        model
            .compute_sources_sparse(&cells, &disk_velocity, None, &mut disk_source, None)
            .expect("valid inputs");
    });
    let size = format!("{} disk cells in {} host cells", thousands(m), thousands(n));
    Ok(vec![
        Row {
            what: "cost per host cell: compute_sources (dense, every host cell), 1 thread".into(),
            size: size.clone(),
            time: seconds(dense),
            rate: format!(
                "{:.1} ns per cell outside the disk (dense − sparse time, over the n − m cells)",
                1e9 * dense.saturating_sub(sparse).as_secs_f64() / (n - m).max(1) as f64
            ),
        },
        Row {
            what: "cost per host cell: compute_sources_sparse (disk cells only), 1 thread".into(),
            size,
            time: seconds(sparse),
            rate: format!("{:.2} × the dense call's time", ratio(sparse, dense)),
        },
    ])
}

/// The machine the report runs on: CPU model and the threads vbm uses.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let available = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "{cpu}, {available} hardware threads, {} rayon threads, {} {}",
        rayon::current_num_threads(),
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// The report as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::from("| benchmark | size | time | rate |\n| --- | --- | --- | --- |\n");
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.what, r.size, r.time, r.rate
        ));
    }
    out
}

fn ratio(a: Duration, b: Duration) -> f64 {
    a.as_secs_f64() / b.as_secs_f64()
}

fn seconds(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{:.1} µs", s * 1e6)
    }
}

fn millions(rate: f64) -> String {
    format!("{:.2} M", rate / 1e6)
}

/// `n` with spaces between groups of three digits (1 000 000).
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups_digits() {
        assert_eq!(thousands(7), "7");
        assert_eq!(thousands(1000), "1 000");
        assert_eq!(thousands(15_813_251), "15 813 251");
    }

    #[test]
    fn box_mesh_fills_the_unit_cube() {
        let mesh = BoxMesh::cube(3);
        assert_eq!(mesh.len(), 27);
        assert!((mesh.volumes.iter().sum::<Real>() - 1.0).abs() < 1e-14);
        assert_eq!(&mesh.min[3..6], &[1.0 / 3.0, 0.0, 0.0]);
        for x in &mesh.centres[78..81] {
            assert!((x - 5.0 / 6.0).abs() < 1e-15, "{x}");
        }
    }

    #[test]
    fn polar_disk_volumes_sum_to_the_annulus() {
        let (centres, volumes) = polar_disk(10, 36);
        assert_eq!(centres.len(), 3 * 360);
        let annulus = std::f64::consts::PI * (25.0 - 1.0) * 0.2;
        assert!((volumes.iter().sum::<Real>() - annulus).abs() < 1e-12 * annulus);
    }
}
