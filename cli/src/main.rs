//! The `vbm` command-line program: standalone rotor cases, configuration checks, the built-in
//! solver's grid, the performance report and airfoil tools.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Writes a line to standard output, ignoring a closed pipe (`vbm … | head` must not panic).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// As `say!`, without the newline.
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

use clap::{Args, Parser, Subcommand};
use serde_json::Value;

use vbm::airfoil::format::{self, c81, columns, xfoil, Format};
use vbm::airfoil::post_stall::{self, PostStall};
use vbm::airfoil::{summarize, Airfoil, Provenance};
use vbm::ErrorKind;
use vbm_case::Report;
use vbm_cli::png::Png;
use vbm_cli::stop::Stop;
use vbm_cli::terminal::Terminal;

/// Why a command failed: its kind, from which the exit code comes (10 + the C status, the
/// table in `docs/integration/errors.md`), and what to print.
struct Failure {
    kind: ErrorKind,
    message: String,
}

impl From<vbm::Error> for Failure {
    fn from(e: vbm::Error) -> Self {
        Failure {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

impl From<vbm_case::Error> for Failure {
    fn from(e: vbm_case::Error) -> Self {
        Failure {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

/// A bad command-line value.
impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure {
            kind: ErrorKind::Input,
            message,
        }
    }
}

/// What a command gives: nothing, or why it failed.
type Outcome = Result<(), Failure>;

/// The report of a run: PNG plots, and the progress bar unless `quiet`.
fn report<'a>(terminal: &'a Terminal, quiet: bool) -> Report<'a> {
    Report {
        plotter: Some(&Png),
        progress: (!quiet).then_some(terminal as &dyn vbm_case::Progress),
        interrupt: None,
    }
}

#[derive(Parser)]
#[command(name = "vbm", version, about = "Open virtual blade model for CFD")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a case (rotors + flow + output) and writes summary.json, disk_loading.csv and
    /// trim_history.csv into the output folder.
    Run {
        /// The case file (a configuration with "flow" and "output" sections).
        case: PathBuf,
        /// Output folder (default: the case's output.dir, relative to the case file).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Run a built-in solver case on each of these grids (cells per radius, at least three,
        /// e.g. 8,12,16) into OUTPUT/grid_<n>/, and report per rotor the observed order, the
        /// Richardson-extrapolated loads and the grid-convergence index (grid_study.json, .png).
        #[arg(long, value_delimiter = ',', value_name = "CELLS_PER_RADIUS")]
        grid_study: Option<Vec<f64>>,
        /// Go on from the checkpoint of an earlier run's output folder (written at its end, on
        /// Ctrl-C or SIGTERM, and every output.checkpoint_every): the results equal those of a
        /// run never stopped. The folder may be the output folder itself.
        #[arg(long, value_name = "DIR", conflicts_with = "grid_study")]
        restart: Option<PathBuf>,
    },
    /// Runs a case over a range of one value (rotor speed, collective, free-stream speed or
    /// any key) and writes one table (sweep.csv) and one plot (sweep.png) of every rotor's
    /// loads and coefficients; the points run in parallel.
    Sweep {
        /// The case file.
        case: PathBuf,
        /// What to vary and over which values: KEY=FROM:TO:STEP, KEY one of rpm, collective
        /// (every rotor), speed (the free stream's magnitude) or a path into the case file
        /// such as rotors[0].pitch.cyclic_sin_deg.
        #[arg(long, value_parser = vbm_case::sweep::Over::parse)]
        over: vbm_case::sweep::Over,
        /// Output folder (default: the case's output.dir, relative to the case file).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Keep each point's own outputs in OUTPUT/points/point_<k>/.
        #[arg(long)]
        keep_points: bool,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
    /// Checks a configuration and its airfoil tables and prints what vbm will do.
    Check {
        /// The configuration or case file.
        config: PathBuf,
    },
    /// Prints the configuration reference (every key, type and meaning) as Markdown.
    ConfigReference,
    /// Measures vbm's hot paths and prints the performance report as a Markdown table.
    Bench(BenchArgs),
    /// Prints the built-in solver's grid for a CFD case as JSON (the face coordinates of each
    /// axis [m]), for writing the same grid for another solver.
    Grid {
        /// The case file (with a "flow" section).
        case: PathBuf,
    },
    /// Airfoil tables: inspect, convert, build from XFOIL polars.
    #[command(subcommand)]
    Airfoil(AirfoilCommand),
}

#[derive(Args)]
struct BenchArgs {
    /// 1/16 of the sizes, 0.2 s per measurement: checks the command in seconds (figures not
    /// to quote).
    #[arg(long)]
    quick: bool,
    /// Only these parts (lookups, sources, locate, trim, flow, mesh, line); all by default.
    #[arg(long, value_delimiter = ',')]
    only: Vec<vbm_cli::benchmark::Part>,
    /// The vbm repository (for airfoils/naca0012.json and examples/hover.json).
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/.."))]
    root: PathBuf,
}

#[derive(Subcommand)]
enum AirfoilCommand {
    /// Loads airfoil files and prints their ranges and physical figures per (Re, Mach).
    Show {
        /// Airfoil files (vbm JSON, C81, XFOIL polar, VBM .dat, OpenFOAM lookup profile).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Format of the files (default: detected from the content).
        #[arg(long)]
        format: Option<Format>,
    },
    /// Converts an airfoil file to vbm JSON or C81.
    Convert(ConvertArgs),
    /// Assembles XFOIL polars into one vbm airfoil file, extended to ±180°.
    Build(BuildArgs),
}

#[derive(Args)]
struct ConvertArgs {
    /// Input file.
    input: PathBuf,
    /// Output file.
    output: PathBuf,
    /// Input format (default: detected from the content).
    #[arg(long)]
    from: Option<Format>,
    /// Output format (default: c81 for a .c81 output, vbm otherwise).
    #[arg(long)]
    to: Option<Format>,
    /// Extend the tables to ±180° with the post-stall model.
    #[arg(long)]
    extend: bool,
    /// Post-stall Cd at 90° (with --extend).
    #[arg(long, default_value_t = PostStall::default().cd_max)]
    cd_max: f64,
    /// Reynolds number to write to C81 (C81 holds one).
    #[arg(long)]
    reynolds: Option<f64>,
    /// α grid for C81 as comma-separated FROM:TO:STEP ranges [deg], e.g. -180:-20:5,-20:20:1,20:180:5.
    #[arg(long)]
    alpha_grid: Option<String>,
    /// Plain columns: the unit of α, "deg" or "rad" (default: the header's, else detected from
    /// the lift slope).
    #[arg(long, value_parser = parse_angle_unit)]
    alpha_unit: Option<columns::AngleUnit>,
    /// Plain columns: the Reynolds number of a file whose header gives none.
    #[arg(long)]
    input_reynolds: Option<f64>,
}

/// "deg" or "rad".
fn parse_angle_unit(text: &str) -> Result<columns::AngleUnit, String> {
    match text {
        "deg" | "degrees" => Ok(columns::AngleUnit::Degrees),
        "rad" | "radians" => Ok(columns::AngleUnit::Radians),
        other => Err(format!(
            "{other:?} is not an angle unit: give \"deg\" or \"rad\""
        )),
    }
}

#[derive(Args)]
struct BuildArgs {
    /// XFOIL polar files (several per (Re, Mach) are merged, e.g. an up and a down sweep).
    #[arg(required = true)]
    polars: Vec<PathBuf>,
    /// Output vbm airfoil file.
    #[arg(long)]
    output: PathBuf,
    /// Airfoil name (default: the name in the first polar).
    #[arg(long)]
    name: Option<String>,
    /// The requested α sweep FROM:TO:STEP [deg], to report the points XFOIL did not converge.
    #[arg(long, allow_hyphen_values = true)]
    alpha_sweep: Option<String>,
    /// A setting of the generating run to record, KEY=VALUE (numbers are stored as numbers).
    #[arg(long = "setting")]
    settings: Vec<String>,
    /// The script or command that generated the polars.
    #[arg(long)]
    generator: Option<String>,
    /// Keep points whose minimum Cp is below the sonic Cp.
    #[arg(long)]
    keep_supersonic: bool,
    /// Do not extend the polars to ±180°.
    #[arg(long)]
    no_extend: bool,
    /// Post-stall Cd at 90°.
    #[arg(long, default_value_t = PostStall::default().cd_max)]
    cd_max: f64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            case,
            output,
            quiet,
            grid_study: None,
            restart,
        } => return run_case(&case, output.as_deref(), quiet, restart.as_deref()),
        Command::Run {
            case,
            output,
            quiet,
            grid_study: Some(cells),
            restart: _,
        } => grid_study(&case, output.as_deref(), &cells, quiet),
        Command::Sweep {
            case,
            over,
            output,
            keep_points,
            quiet,
        } => sweep(&case, &over, output.as_deref(), keep_points, quiet),
        Command::Check { config } => check(&config),
        Command::ConfigReference => {
            say_raw!("{}", vbm_case::case_file::reference());
            Ok(())
        }
        Command::Bench(args) => bench(&args),
        Command::Grid { case } => grid(&case),
        Command::Airfoil(AirfoilCommand::Show { files, format }) => show(&files, format),
        Command::Airfoil(AirfoilCommand::Convert(args)) => convert(&args),
        Command::Airfoil(AirfoilCommand::Build(args)) => build(&args),
    };
    exit(result)
}

/// The exit code of a command's outcome, with its error printed.
fn exit(result: Outcome) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { kind, message }) => {
            eprintln!("error: {message}");
            ExitCode::from(kind.exit_code())
        }
    }
}

/// `vbm run`: stopped cleanly by SIGINT or SIGTERM, with exit code 128 + the signal.
fn run_case(case: &Path, output: Option<&Path>, quiet: bool, restart: Option<&Path>) -> ExitCode {
    let stop = match Stop::install() {
        Ok(stop) => stop,
        Err(e) => {
            return exit(Err(Failure {
                kind: ErrorKind::System,
                message: format!("cannot install the signal handlers: {e}"),
            }))
        }
    };
    let result = run_stoppable(case, output, quiet, restart, &stop);
    match (result, stop.exit_code()) {
        (Ok(()), Some(code)) => ExitCode::from(code),
        (result, _) => exit(result),
    }
}

fn run_stoppable(
    case: &Path,
    output: Option<&Path>,
    quiet: bool,
    restart: Option<&Path>,
    stop: &Stop,
) -> Outcome {
    let terminal = Terminal::default();
    let report = Report {
        interrupt: Some(stop),
        ..report(&terminal, quiet)
    };
    let parsed = vbm_case::Case::from_file(case)?;
    let dir = vbm_case::output_dir(&parsed, output);
    let summary = match restart {
        None => vbm_case::run_case(&parsed, &dir, &report)?,
        Some(from) => vbm_case::restart_case(&parsed, &dir, &report, from)?,
    };
    for notice in &summary.notices {
        eprintln!("{notice}");
    }
    if !quiet {
        for w in &summary.warnings {
            eprintln!("warning: {w}");
        }
        for r in &summary.rotors {
            say!(
                "{}: T = {:.4} N, Q = {:.4} N·m, P = {:.2} W, CT = {:.6}, CMx = {:.2e}, CMy = {:.2e}, θ0 = {:.4}°, θ1c = {:.4}°, θ1s = {:.4}°, trim {:?} ({} updates, residual {:.2e})",
                r.name, r.thrust, r.torque, r.power, r.ct, r.cmx, r.cmy, r.collective_deg, r.cyclic_cos_deg, r.cyclic_sin_deg,
                r.trim.status, r.trim.iterations, r.trim.residual
            );
        }
        for f in &summary.files {
            say!("wrote {f}");
        }
    }
    Ok(())
}

fn sweep(
    case: &Path,
    over: &vbm_case::sweep::Over,
    output: Option<&Path>,
    keep_points: bool,
    quiet: bool,
) -> Outcome {
    let dir = vbm_case::output_dir(&vbm_case::Case::from_file(case)?, output);
    let terminal = Terminal::default();
    let points = vbm_case::sweep::run(case, over, &dir, keep_points, &report(&terminal, quiet))?;
    if !quiet {
        say!(
            "{} points of {} from {} to {}: {}",
            points.len(),
            over.key,
            over.values[0],
            over.values[over.values.len() - 1],
            dir.join("sweep.csv").display()
        );
    }
    Ok(())
}

fn grid_study(case: &Path, output: Option<&Path>, cells: &[f64], quiet: bool) -> Outcome {
    let case = vbm_case::Case::from_file(case)?;
    let dir = vbm_case::output_dir(&case, output);
    let terminal = Terminal::default();
    let study = vbm_case::grid_study::run(&case, cells, &dir, &report(&terminal, quiet))?;
    if quiet {
        return Ok(());
    }
    let grids: Vec<String> = study
        .grids
        .iter()
        .map(|g| {
            let state = if g.converged { "" } else { ", not converged" };
            format!("{} cells/R ({} cells{state})", g.cells_per_radius, g.cells)
        })
        .collect();
    say!("grid study on {}", grids.join(", "));
    for rotor in &study.rotors {
        say!("{}:", rotor.name);
        for q in &rotor.quantities {
            let values: Vec<String> = q.values.iter().map(|v| format!("{v:.6}")).collect();
            let estimate = match q.richardson {
                Some(r) => format!(
                    "order {:.2}{}, extrapolated {:.6}, GCI {:.2} %",
                    r.observed_order,
                    if r.monotone { "" } else { " (oscillating)" },
                    r.extrapolated,
                    100.0 * r.gci_fine
                ),
                None => "no estimate (unchanged or not converging)".into(),
            };
            say!("  {:15} {}  →  {estimate}", q.name, values.join(", "));
        }
    }
    for f in &study.files {
        say!("wrote {f}");
    }
    Ok(())
}

fn bench(args: &BenchArgs) -> Outcome {
    use vbm_cli::benchmark::{self, Settings};
    let mut settings = if args.quick {
        Settings::quick(&args.root)
    } else {
        Settings::full(&args.root)
    };
    settings.only = args.only.clone();
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build; build with --release for figures worth quoting");
    }
    say!(
        "vbm {} on {}",
        env!("CARGO_PKG_VERSION"),
        benchmark::machine()
    );
    say!("");
    say_raw!("{}", benchmark::markdown(&[]));
    benchmark::run(&settings, |row| {
        say!(
            "| {} | {} | {} | {} |",
            row.what,
            row.size,
            row.time,
            row.rate
        )
    })?;
    Ok(())
}

fn grid(path: &Path) -> Outcome {
    let case = vbm_case::case_file::Case::from_file(path)?;
    let flow = case.flow()?;
    let model = vbm::Model::from_config(&case.config, &case.source, None)?;
    let grid = vbm_case::flow::solver_grid(&model, flow)?;
    let faces: Vec<&[f64]> = grid.axes.iter().map(|a| a.faces.as_slice()).collect();
    let json = serde_json::json!({
        "cells": grid.dims(),
        "h": vbm_case::flow::largest_tip_radius(&model) / flow.grid.cells_per_radius,
        "faces": faces,
    });
    say!("{json}");
    Ok(())
}

fn check(path: &Path) -> Outcome {
    let case = vbm_case::case_file::Case::from_file(path)?;
    let text = vbm_case::describe(&case)?;
    say_raw!("{text}");
    say!("{}: OK", path.display());
    Ok(())
}

fn show(files: &[PathBuf], format: Option<Format>) -> Outcome {
    let mut failures: Vec<vbm::Error> = Vec::new();
    for file in files {
        match format::load(file, format) {
            Ok(airfoil) => print_airfoil(file, &airfoil),
            Err(e) => failures.push(e),
        }
    }
    match failures.first() {
        None => Ok(()),
        Some(first) => Err(Failure {
            kind: first.kind(),
            message: failures
                .iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("\nerror: "),
        }),
    }
}

fn print_airfoil(file: &Path, airfoil: &Airfoil) {
    let p = airfoil.provenance();
    say!("{}: {}", file.display(), airfoil.name());
    if !p.source.is_empty() {
        say!("  source: {}", p.source);
    }
    if !p.settings.is_empty() {
        let settings: Vec<String> = p.settings.iter().map(|(k, v)| format!("{k}={v}")).collect();
        say!("  settings: {}", settings.join(", "));
    }
    if let Some(model) = &p.post_stall {
        say!("  post-stall: {model}");
    }
    for note in &p.notes {
        say!("  note: {note}");
    }
    say!(
        "  Cd floor (table minimum): {:.5}; Cm table: {}",
        airfoil.min_cd(),
        if airfoil.cm().is_some() { "yes" } else { "no" }
    );
    say!(
        "  {:>9} {:>5} {:>16} {:>11} {:>8} {:>15} {:>16}  dropped by the source tool",
        "Re",
        "Mach",
        "alpha range deg",
        "dCl/da /rad",
        "Cl(0)",
        "Cl_max (deg)",
        "Cd_min (deg)"
    );
    for s in summarize(airfoil) {
        let origin = p
            .tables
            .iter()
            .find(|o| o.reynolds == s.reynolds && o.mach == s.mach);
        let data_range = origin
            .and_then(|o| o.data_alpha_deg)
            .map(|[lo, hi]| format!("{lo}..{hi}"))
            .unwrap_or_else(|| format!("{}..{}", s.alpha_range_deg[0], s.alpha_range_deg[1]));
        let dropped = origin.map(|o| o.dropped_alpha_deg.len()).unwrap_or(0);
        say!(
            "  {:>9} {:>5} {:>16} {:>11.3} {:>8.4} {:>7.4} ({:>5.1}) {:>8.5} ({:>5.1})  {} point(s)",
            s.reynolds.map_or("-".into(), |r| format!("{r:.3e}")),
            s.mach.map_or("-".into(), |m| format!("{m}")),
            data_range,
            s.lift_slope_per_rad,
            s.cl_at_zero,
            s.cl_max.0,
            s.cl_max.1,
            s.cd_min.0,
            s.cd_min.1,
            dropped
        );
    }
}

fn convert(args: &ConvertArgs) -> Outcome {
    let known = columns::Options {
        alpha: args.alpha_unit,
        reynolds: args.input_reynolds,
    };
    let mut airfoil = format::load_with(&args.input, args.from, &known)?;
    for note in airfoil
        .provenance()
        .notes
        .iter()
        .filter(|n| n.starts_with("α read in"))
    {
        say!("{}: {note}", args.input.display());
    }
    if args.extend {
        let model = PostStall {
            cd_max: args.cd_max,
            ..PostStall::default()
        };
        airfoil = post_stall::extend(&airfoil, &model);
    }
    let to = args
        .to
        .unwrap_or_else(|| match args.output.extension().and_then(|e| e.to_str()) {
            Some(ext) if ext.eq_ignore_ascii_case("c81") => Format::C81,
            _ => Format::Vbm,
        });
    let alpha_deg = args.alpha_grid.as_deref().map(parse_grid).transpose()?;
    let options = c81::WriteOptions {
        reynolds: args.reynolds,
        alpha_deg,
    };
    format::save(&airfoil, &args.output, to, &options)?;
    say!("wrote {} ({to})", args.output.display());
    Ok(())
}

/// Parses "FROM:TO:STEP[,FROM:TO:STEP...]" into a sorted list of angles.
fn parse_grid(text: &str) -> Result<Vec<f64>, String> {
    let mut grid = Vec::new();
    for part in text.split(',') {
        let (from, to, step) = parse_range(part)?;
        let n = ((to - from) / step + 1e-9).floor() as usize;
        grid.extend((0..=n).map(|k| from + k as f64 * step));
    }
    grid.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    grid.dedup();
    Ok(grid)
}

fn parse_range(text: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text:?} is not FROM:TO:STEP"))?;
    match parts[..] {
        [from, to, step] if step != 0.0 && from.is_finite() && to.is_finite() => {
            let (lo, hi) = (from.min(to), from.max(to));
            Ok((lo, hi, step.abs()))
        }
        _ => Err(format!("{text:?} is not FROM:TO:STEP with a non-zero step")),
    }
}

fn build(args: &BuildArgs) -> Outcome {
    let mut polars = Vec::new();
    for path in &args.polars {
        let text = std::fs::read_to_string(path).map_err(|e| vbm::Error::io(path, e))?;
        polars.push((path.clone(), xfoil::read_polar(&text, path)?));
    }
    let mut provenance = Provenance {
        generator: args.generator.clone(),
        ..Provenance::default()
    };
    for setting in &args.settings {
        let (key, value) = setting
            .split_once('=')
            .ok_or_else(|| format!("--setting {setting:?} is not KEY=VALUE"))?;
        let value = value
            .parse::<f64>()
            .ok()
            .and_then(|v| serde_json::Number::from_f64(v).map(Value::Number))
            .unwrap_or_else(|| Value::String(value.to_string()));
        provenance.settings.insert(key.to_string(), value);
    }
    let sweep = args.alpha_sweep.as_deref().map(parse_range).transpose()?;
    let assembly = xfoil::Assembly {
        name: args.name.clone(),
        sweep,
        drop_supersonic: !args.keep_supersonic,
        post_stall: (!args.no_extend).then_some(PostStall {
            cd_max: args.cd_max,
            ..PostStall::default()
        }),
        provenance,
    };
    let (airfoil, report) = xfoil::assemble(&polars, &assembly)?;
    for (label, list) in [
        ("not converged", &report.not_converged),
        ("locally supersonic", &report.supersonic),
    ] {
        for (re, mach, angles) in list {
            let angles: Vec<String> = angles.iter().map(|a| format!("{a}")).collect();
            say!(
                "dropped ({label}) at Re = {}, M = {mach}: {} point(s): {}",
                re.map_or("inviscid".into(), |r| format!("{r:e}")),
                angles.len(),
                angles.join(" ")
            );
        }
    }
    format::save(
        &airfoil,
        &args.output,
        Format::Vbm,
        &c81::WriteOptions::default(),
    )?;
    say!("wrote {}", args.output.display());
    Ok(())
}
