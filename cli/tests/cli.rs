//! The `vbm` program: `run` on every shipped example writes every output (VTK read back with
//! vtkio, PNGs decoded), `check` lists every
//! problem of a bad configuration and exits non-zero, `airfoil show` reports the tables.

use std::f64::consts::TAU;
use std::path::Path;

use serde_json::Value;

mod common;
use common::{read_csv, read_numbers, reduced_case, run_quiet, run_writing, scratch, vbm};

fn assert_png(path: &Path) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!(
        (info.width, info.height),
        vbm_cli::png::PLOT_SIZE,
        "{}",
        path.display()
    );
}

fn inline<P: Clone>(pieces: &[vtkio::model::Piece<P>]) -> P {
    match &pieces[0] {
        vtkio::model::Piece::Inline(p) => (**p).clone(),
        _ => panic!("expected inline VTK data"),
    }
}

fn attribute_lengths(attributes: &[vtkio::model::Attribute]) -> Vec<(String, usize)> {
    attributes
        .iter()
        .map(|a| match a {
            vtkio::model::Attribute::DataArray(d) => (d.name.clone(), d.data.len()),
            vtkio::model::Attribute::Field { name, .. } => (name.clone(), 0),
        })
        .collect()
}

#[test]
fn run_writes_every_output_of_every_example() {
    let examples =
        std::fs::read_dir(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json") && !n.starts_with("host_"));
    let mut count = 0;
    for name in examples {
        count += 1;
        let dir = scratch(&format!("cli_{}", name.trim_end_matches(".json")));
        let (path, mut case) = reduced_case(&name, &dir);
        // A long time history, shortened: what it writes is the point here.
        if case["flow"]["time"]["steps"]
            .as_u64()
            .is_some_and(|s| s > 40)
        {
            case["flow"]["time"]["steps"] = Value::from(40);
            case["flow"]["time"]["events"] = Value::Array(Vec::new());
            std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
        }
        let out = dir.join("out");
        run_quiet(&path, &out);
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let rotors = summary["rotors"].as_array().unwrap();
        assert_eq!(rotors.len(), case["rotors"].as_array().unwrap().len());
        for rotor in rotors {
            for key in [
                "thrust",
                "torque",
                "power",
                "ct",
                "cq",
                "cp",
                "cmx",
                "cmy",
                "collective_deg",
                "cyclic_cos_deg",
                "cyclic_sin_deg",
            ] {
                assert!(rotor[key].as_f64().unwrap().is_finite(), "{name}: {key}");
            }
            // Along the normal: a turbine's thrust is against it.
            let turbine = rotor["loads"]["turbine"].is_object();
            let thrust = rotor["thrust"].as_f64().unwrap();
            assert!(if turbine { thrust < 0.0 } else { thrust > 0.0 }, "{name}");
            assert!(!rotor["trim"]["status"].is_null(), "{name}");
            let png = out.join(format!(
                "disk_loading_{}.png",
                rotor["name"].as_str().unwrap()
            ));
            assert_png(&png);
        }
        let cfd = case["flow"]["model"] == "cfd";
        let mut files = vec![
            "summary.json",
            "disk_loading.csv",
            "trim_history.csv",
            "disk.vtk",
            "radial_thrust.png",
            "radial_torque.png",
            "trim_convergence.png",
        ];
        if cfd {
            files.extend(["convergence.csv", "flow.vtk", "residuals.png"]);
        }
        for file in &files {
            assert!(out.join(file).is_file(), "{name}: no {file}");
            if file.ends_with(".png") {
                assert_png(&out.join(file));
            }
        }
        let disk_rows = std::fs::read_to_string(out.join("disk_loading.csv"))
            .unwrap()
            .lines()
            .count()
            - 1;
        assert!(disk_rows > 20, "{name}: {disk_rows} disk rows");
        // The disk points, read back by an independent VTK reader.
        let vtk = vtkio::Vtk::import(out.join("disk.vtk")).unwrap();
        let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("{name}: disk.vtk is not polydata");
        };
        let piece = inline(&pieces);
        assert_eq!(piece.points.len(), 3 * disk_rows, "{name}");
        let disk_fields = attribute_lengths(&piece.data.point);
        for (field, len) in &disk_fields {
            assert_eq!(*len, disk_rows, "{name}: disk field {field}");
        }
        assert!(
            disk_fields.iter().any(|(f, _)| f == "pitch_deg"),
            "{name}: no effective pitch in disk.vtk"
        );
        if cfd {
            let dims: Vec<u64> = summary["run"]["grid_dims"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d.as_u64().unwrap())
                .collect();
            let cells = (dims[0] * dims[1] * dims[2]) as usize;
            let vtk = vtkio::Vtk::import(out.join("flow.vtk")).unwrap();
            let vtkio::model::DataSet::RectilinearGrid { pieces, .. } = vtk.data else {
                panic!("{name}: flow.vtk is not a rectilinear grid");
            };
            let piece = inline(&pieces);
            assert_eq!(piece.coords.x.len() as u64, dims[0] + 1, "{name}");
            assert_eq!(piece.coords.y.len() as u64, dims[1] + 1, "{name}");
            assert_eq!(piece.coords.z.len() as u64, dims[2] + 1, "{name}");
            let fields = attribute_lengths(&piece.data.cell);
            assert_eq!(
                fields,
                vec![
                    ("velocity".to_string(), 3 * cells),
                    ("pressure".to_string(), cells),
                    ("source".to_string(), 3 * cells)
                ],
                "{name}"
            );
            let convergence = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
            assert_eq!(
                convergence.lines().count() as u64,
                1 + summary["run"]["iterations"].as_u64().unwrap(),
                "{name}"
            );
        } else {
            // Inflow models converge the trim fully (a rotor held at its pitch stays idle).
            for (rotor, config) in rotors.iter().zip(case["rotors"].as_array().unwrap()) {
                let status = if config["trim"]["mode"].as_str().unwrap_or("none") == "none" {
                    "idle"
                } else {
                    "converged"
                };
                assert_eq!(rotor["trim"]["status"], status, "{name}");
            }
        }
    }
    assert!(count >= 6, "{count} examples");
}

#[test]
fn check_lists_every_problem_and_exits_non_zero() {
    let dir = scratch("cli_check");
    let (_, mut case) = reduced_case("hover.json", &dir);
    let rotor = &mut case["rotors"][0];
    rotor["blades"] = Value::from(0);
    rotor["rpm"] = Value::from(-1250);
    rotor["blade"]["stations"][0]["chord"] = Value::from(-0.1);
    let path = dir.join("bad.json");
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let output = vbm().arg("check").arg(&path).output().unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("3 problem(s)"), "{stderr}");
    for needle in [
        "rotors[0].blades (line",
        "rotors[0].rpm (line",
        "rotors[0].blade.stations[0].chord (line",
    ] {
        assert!(stderr.contains(needle), "no {needle:?} in {stderr}");
    }
    let ok = vbm()
        .args(["check", "examples/hover.json"])
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("rotor 0 \"caradonna-tung\""));
}

#[test]
fn airfoil_show_reports_every_shipped_table() {
    let output = vbm()
        .args([
            "airfoil",
            "show",
            "airfoils/naca0012.json",
            "airfoils/naca23012.json",
        ])
        .output()
        .unwrap();
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        text.lines().filter(|l| l.contains("point(s)")).count(),
        20 + 16,
        "{text}"
    );
    let bad = vbm()
        .args([
            "airfoil",
            "show",
            "tests/fixtures/airfoils/sample_xfoil66.pol",
            "no/such.json",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no/such.json"));
}

#[test]
fn the_committed_config_reference_is_current() {
    let output = vbm().arg("config-reference").output().unwrap();
    assert!(output.status.success());
    let generated = String::from_utf8(output.stdout).unwrap();
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("docs/guide/config-reference.md");
    if std::env::var_os("VBM_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/guide/config-reference.md is out of date: regenerate with `VBM_BLESS=1 cargo test --release --test cli`"
    );
}

/// `vbm bench --quick` measures every part of the report and prints one Markdown row per
/// measurement, each with a size, a time and a rate (the figures themselves are not checked:
/// timings belong to benchmarks, not tests); an unknown part is refused with the valid names.
#[test]
fn bench_prints_every_row_of_the_report() {
    let output = vbm().args(["bench", "--quick"]).output().unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| benchmark") && !l.starts_with("| ---"))
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    let starts = [
        ("airfoil lookup", 1),
        ("source evaluation, forward flight, 1 thread", 1),
        ("cell location: register boxes", 3),
        ("cell location: re-locate", 3),
        ("controller update", 3),
        ("time step: hinged flap equations", 1),
        ("flow solver", 1),
        ("cost per host cell: compute_sources (dense", 3),
        ("cost per host cell: compute_sources_sparse", 3),
    ];
    for (start, count) in starts {
        let found: Vec<_> = rows.iter().filter(|r| r[0].starts_with(start)).collect();
        assert_eq!(found.len(), count, "{start}:\n{text}");
        for row in found {
            assert_eq!(row.len(), 4, "{row:?}");
            let time: f64 = row[2].split(' ').next().unwrap().parse().unwrap();
            assert!(time > 0.0, "{row:?}");
        }
    }
    assert!(
        text.lines().next().unwrap().contains("hardware threads"),
        "{text}"
    );
    let bad = vbm().args(["bench", "--only", "lookup"]).output().unwrap();
    assert!(!bad.status.success());
    let error = String::from_utf8_lossy(&bad.stderr);
    assert!(
        error.contains("lookups, sources, locate, trim, flow, mesh"),
        "{error}"
    );
}

/// `vbm grid` prints exactly the grid the built-in solver runs on (the Code_Saturne mesh and
/// the OpenFOAM case are written from it): the same face coordinates, bit for bit.
#[test]
fn grid_prints_the_solver_grid() {
    let case =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples/propeller.json");
    let output = vbm().arg("grid").arg(&case).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let case = vbm_case::case_file::Case::from_file(&case).unwrap();
    let model = vbm::Model::from_config(&case.config, &case.source, Some(1)).unwrap();
    let run = vbm_case::flow::Coupled::new(model, case.flow().unwrap()).unwrap();
    let grid = &run.solver().grid;
    assert_eq!(printed["cells"], serde_json::json!(grid.dims()));
    for (a, axis) in grid.axes.iter().enumerate() {
        let faces: Vec<f64> = serde_json::from_value(printed["faces"][a].clone()).unwrap();
        assert_eq!(faces, axis.faces, "axis {a}");
    }
    assert_eq!(printed["h"], serde_json::json!(0.09375));
    let bad = vbm()
        .args(["grid", "examples/host_rotor.json"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("needs a \"flow\" section"));
}

/// An embedded disk thinner than the built-in grid's cells selects none: `vbm run` stops with
/// an error that names the grid's cell size and what to change (it used to run to "converged"
/// with zero thrust), and `vbm check` prints each rotor's coverage.
#[test]
fn an_embedded_disk_thinner_than_the_grid_stops_the_run_and_says_what_to_change() {
    let dir = scratch("cli_thin_disk");
    let (_, mut case) = reduced_case("hover.json", &dir);
    case["rotors"][0]["mode"] = Value::from("embedded");
    let radius = case["rotors"][0]["tip_radius"].as_f64().unwrap();
    case["rotors"][0]["thickness"] = Value::from(0.04 * radius);
    case["flow"]["grid"]["cells_per_radius"] = Value::from(12.0);
    let path = dir.join("thin.json");
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let output = vbm()
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    for needle in [
        "selects no cell",
        "h = R/cells_per_radius",
        "\"mode\": \"floating\"",
    ] {
        assert!(stderr.contains(needle), "no {needle:?} in {stderr}");
    }
    let check = vbm()
        .args(["check", "examples/hover.json"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(stdout.contains("100.00% of the annulus area"), "{stdout}");
}

/// A typo in the grid size (400 cells per radius for 40) is refused at once with the cell
/// count and the memory estimate: exit status 1 and a message, not an allocation failure and
/// an abort (status 134) after a long wait.
#[test]
fn a_runaway_grid_is_refused_before_anything_is_allocated() {
    let dir = scratch("cli_runaway_grid");
    let (_, mut case) = reduced_case("hover.json", &dir);
    case["flow"]["grid"]["cells_per_radius"] = Value::from(400.0);
    let path = dir.join("runaway.json");
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let start = std::time::Instant::now();
    let output = vbm()
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    // A grid the case asks for that cannot be run is a configuration problem (exit 14).
    let config = vbm::ErrorKind::Config.exit_code();
    assert_eq!(output.status.code(), Some(i32::from(config)));
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    let stderr = String::from_utf8_lossy(&output.stderr);
    for needle in [
        "cells (flow.grid.cells_per_radius = 400)",
        "max_cells",
        " GB",
    ] {
        assert!(stderr.contains(needle), "no {needle:?} in {stderr}");
    }
}

/// `vbm run --grid-study` runs a case on each grid into its own folder and reports, per rotor,
/// the values of every grid (those of each grid's summary), the observed order, the
/// extrapolated value and the GCI, in grid_study.json and a PNG; fewer than three grids, or a
/// case without the built-in solver, are refused with what to give instead.
#[test]
fn a_grid_study_runs_every_grid_and_extrapolates() {
    let dir = scratch("cli_grid_study");
    let case = serde_json::json!({
        "fluid": {"density": 1.0, "viscosity": 1e-9},
        "rotors": [{"name": "disk", "centre": [0.0, 0.0, 0.0], "tip_radius": 1.0, "blades": 1,
                    "rpm": 95.49296585513721, "mode": "floating", "loading": "prescribed",
                    "prescribed": {"uniform_ct": 0.025}}],
        "flow": {"model": "cfd", "freestream": [0.0, 0.0, -2.0],
                 "grid": {"extent_radii": [[-4, 4], [-4, 4], [-6, 4]], "cells_per_radius": 3},
                 "eddy_viscosity": 2e-3, "max_iterations": 400, "tolerance": 1e-5}
    });
    let path = dir.join("disk.json");
    std::fs::write(&path, case.to_string()).unwrap();
    let out = dir.join("out");
    let output = vbm()
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(&out)
        .args(["--grid-study", "3,4,5"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        text.contains("inflow") && text.contains("extrapolated"),
        "{text}"
    );
    let study: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("grid_study.json")).unwrap())
            .unwrap();
    assert_png(&out.join("grid_study.png"));
    let grids = study["grids"].as_array().unwrap();
    assert_eq!(grids.len(), 3);
    let rotor = &study["rotors"][0];
    let named = |name: &str| {
        rotor["quantities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|q| q["name"] == name)
            .unwrap()
            .clone()
    };
    for (k, cells) in [3, 4, 5].into_iter().enumerate() {
        assert_eq!(grids[k]["cells_per_radius"], Value::from(cells as f64));
        let summary: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("grid_{cells}")).join("summary.json"))
                .unwrap(),
        )
        .unwrap();
        let loads = &summary["rotors"][0]["loads"];
        assert_eq!(named("inflow")["values"][k], loads["inflow"]);
        assert_eq!(named("thrust")["values"][k], summary["rotors"][0]["thrust"]);
    }
    // The prescribed thrust is the same on every grid: nothing to extrapolate. The inflow
    // converges: its extrapolation lies beyond the finest grid's value, on the far side of
    // the coarser ones, and its GCI is 1.25 |f_ext − f₁| / f₁ (to rounding).
    assert!(named("thrust")["richardson"].is_null());
    let inflow = named("inflow");
    let values: Vec<f64> = inflow["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let r = &inflow["richardson"];
    let (p, ext, gci) = (
        r["observed_order"].as_f64().unwrap(),
        r["extrapolated"].as_f64().unwrap(),
        r["gci_fine"].as_f64().unwrap(),
    );
    assert!(p > 0.0, "{inflow}");
    assert!(
        (ext - values[2]) * (values[2] - values[0]) > 0.0,
        "{inflow}"
    );
    assert!(
        (gci - 1.25 * (ext - values[2]).abs() / values[2]).abs() < 1e-9,
        "{inflow}"
    );
    // Refused: two grids; a case without the built-in solver.
    let two = vbm()
        .arg("run")
        .arg(&path)
        .args(["--grid-study", "3,4"])
        .output()
        .unwrap();
    assert!(!two.status.success());
    assert!(
        String::from_utf8_lossy(&two.stderr).contains("at least three"),
        "{}",
        String::from_utf8_lossy(&two.stderr)
    );
    let mut bemt = case.clone();
    bemt["flow"] = serde_json::json!({"model": "uniform", "freestream": [0.0, 0.0, -2.0]});
    std::fs::write(&path, bemt.to_string()).unwrap();
    let standalone = vbm()
        .arg("run")
        .arg(&path)
        .args(["--grid-study", "3,4,5"])
        .output()
        .unwrap();
    assert!(!standalone.status.success());
    assert!(String::from_utf8_lossy(&standalone.stderr).contains("needs the built-in solver"));
}

/// Column `name` of rotor `rotor` in a `time_history.csv`.
fn history_column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_time_history_steps_the_collective_and_settles_on_the_steady_answer() {
    let dir = scratch("cli_time");
    let (path, case) = reduced_case("hover_step.json", &dir);
    run_quiet(&path, &dir.join("out"));
    let text = std::fs::read_to_string(dir.join("out/time_history.csv")).unwrap();
    let (t, ct, collective) = (
        history_column(&text, "t_s"),
        history_column(&text, "ct_caradonna-tung"),
        history_column(&text, "collective_deg_caradonna-tung"),
    );
    let (dt, steps) = (
        case["flow"]["time"]["dt"].as_f64().unwrap(),
        case["flow"]["time"]["steps"].as_u64().unwrap() as usize,
    );
    assert_eq!(t.len(), steps + 1);
    assert!((t[steps] - steps as f64 * dt).abs() < 1e-9);
    assert_png(&dir.join("out/time_history.png"));
    // The same rotor held steady at each collective.
    let steady_ct = |collective: f64| {
        let mut steady = case.clone();
        steady["flow"].as_object_mut().unwrap().remove("time");
        steady["rotors"][0]["pitch"]["collective_deg"] = Value::from(collective);
        let path = dir.join(format!("steady_{collective}.json"));
        std::fs::write(&path, serde_json::to_string_pretty(&steady).unwrap()).unwrap();
        let out = dir.join(format!("steady_{collective}"));
        run_quiet(&path, &out);
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        summary["rotors"][0]["ct"].as_f64().unwrap()
    };
    let (before, after) = (steady_ct(8.0), steady_ct(10.0));
    let step_at = case["flow"]["time"]["events"][0]["t"].as_f64().unwrap();
    for k in 0..=steps {
        let expected = if t[k] <= step_at + 1e-9 { 8.0 } else { 10.0 };
        assert_eq!(collective[k], expected, "t = {}", t[k]);
    }
    assert!(
        (ct[0] - before).abs() < 1e-12 * before,
        "{} against {before}",
        ct[0]
    );
    assert!(
        (ct[steps] - after).abs() < 1e-9 * after,
        "{} against {after}",
        ct[steps]
    );
    // The inflow lags the pitch: the thrust overshoots its new steady value.
    let peak = ct.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 1.05 * after, "peak {peak} against steady {after}");
}

/// examples/pitch_rate.json: the trimmed articulated rotor in forward flight pitches at
/// q = 0.1 rad/s from 0.1 s to 0.6 s. At the onset the blades stay in their plane in space, so
/// β1c first grows at (1 + eR·Sβ/Iβ) q = 1.0625 q; the tip-path plane then settles to a tilt
/// and, once the rate stops, returns to the trimmed zero flapping.
#[test]
fn a_pitch_rate_tilts_the_articulated_rotor_and_the_tilt_returns_when_it_stops() {
    let dir = scratch("cli_pitch_rate");
    let (path, case) = reduced_case("pitch_rate.json", &dir);
    run_quiet(&path, &dir.join("out"));
    assert_png(&dir.join("out/time_flapping.png"));
    let text = std::fs::read_to_string(dir.join("out/time_history.csv")).unwrap();
    let column = |name: &str| history_column(&text, &format!("{name}_articulated"));
    let (t, b1c, b1s, q) = (
        history_column(&text, "t_s"),
        column("beta1c_deg"),
        column("beta1s_deg"),
        column("omega_y_rad_s"),
    );
    let time = &case["flow"]["time"];
    let dt = time["dt"].as_f64().unwrap();
    let (on, off) = (
        time["events"][0]["t"].as_f64().unwrap(),
        time["events"][1]["t"].as_f64().unwrap(),
    );
    let rate = time["events"][0]["rates"][1].as_f64().unwrap();
    let at = |time: f64| t.iter().position(|&x| (x - time).abs() < 1e-6).unwrap();
    let (k_on, k_off) = (at(on), at(off));
    // Trimmed to zero flapping before the rate.
    assert!(
        b1c[k_on].abs() < 1e-3 && b1s[k_on].abs() < 1e-3,
        "{} {}",
        b1c[k_on],
        b1s[k_on]
    );
    assert_eq!((q[k_on], q[k_on + 1]), (0.0, rate));
    // The first step after the onset: β1c grows at the rate the jump gives, less what the
    // aerodynamic damping takes in one step (Ω dt = 0.09 rad): within 3 %.
    let onset = (b1c[k_on + 1] - b1c[k_on]).to_radians() / dt;
    let e = 0.04;
    let expected = rate * (1.0 + 1.5 * e / (1.0 - e));
    assert!(
        (onset / expected - 1.0).abs() < 0.03,
        "onset rate {onset} rad/s vs {expected}"
    );
    // A nose-up pitch rate (about +y, the air along +x): the disk lags the shaft, so against
    // the hub it tilts toward the nose (up over the tail at ψ = 0: β1c > 0), and settles as
    // the inflow harmonics catch up: the last revolution before the rate stops moves it by
    // about 5 %.
    let revolution = (TAU / (350.0 * TAU / 60.0) / dt).round() as usize;
    let settling = (b1c[k_off] - b1c[k_off - revolution]) / b1c[k_off];
    assert!(b1c[k_off] > 0.3 && b1c[k_off] < 1.0, "β1c {}", b1c[k_off]);
    assert!(
        settling.abs() < 0.1,
        "the last revolution moved β1c by {settling}"
    );
    // After the rate stops the tilt decays back toward the trim.
    let last = *b1c.last().unwrap();
    assert!(last.abs() < 0.1 * b1c[k_off], "β1c at the end {last}");
}

#[test]
fn a_time_history_with_a_negative_event_time_an_empty_event_or_no_divergence_margin_is_refused() {
    let dir = scratch("cli_time_bad");
    let (_, mut case) = reduced_case("hover.json", &dir);
    case["flow"]["time"] = serde_json::json!({"dt": 0.01, "steps": 10, "divergence_tolerance": 0.0,
        "events": [{"t": -1.0, "collective_deg": 9.0}, {"t": 0.02}]});
    let path = dir.join("bad.json");
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let output = vbm().arg("check").arg(&path).output().unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    for needle in [
        "flow.time.divergence_tolerance (line",
        "must be > 0",
        "flow.time.events[0].t (line",
        "must be a time ≥ 0 s",
        "flow.time.events[1] (line",
        "changes nothing",
    ] {
        assert!(stderr.contains(needle), "no {needle:?} in {stderr}");
    }
}

#[test]
fn a_sweep_writes_one_table_and_one_plot_and_its_points_only_on_request() {
    // The shipped BEMT hover over the collective (its trim switched off by the sweep), and a
    // bad key.
    let dir = scratch("cli_sweep");
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/hover_bemt.json");
    let sweep = |out: &Path, over: &str, keep: bool| {
        let mut cmd = vbm();
        cmd.arg("sweep")
            .arg(&case)
            .arg("-o")
            .arg(out)
            .args(["--over", over]);
        if keep {
            cmd.arg("--keep-points");
        }
        cmd.output().unwrap()
    };
    let out = dir.join("collective");
    let output = sweep(&out, "collective=4:10:3", false);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{table}");
    assert!(
        rows[0][0] == "collective" && rows[0][4] == "caradonna-tung:ct",
        "{table}"
    );
    let column =
        |k: usize| -> Vec<f64> { rows[1..].iter().map(|r| r[k].parse().unwrap()).collect() };
    assert_eq!(column(0), vec![4.0, 7.0, 10.0]);
    // The collective is held where the sweep puts it; CT rises with it.
    assert_eq!(column(6), vec![4.0, 7.0, 10.0]);
    let ct = column(4);
    assert!(ct[0] > 0.0 && ct[1] > ct[0] && ct[2] > ct[1], "{ct:?}");
    assert_png(&out.join("sweep.png"));
    assert!(!out.join("points").exists());
    let kept = dir.join("kept");
    assert!(sweep(&kept, "rpm=1000:1200:200", true).status.success());
    assert!(kept.join("points/point_1/summary.json").exists());
    let bad = sweep(&dir.join("bad"), "rotors[5].rpm=1:2:1", false);
    assert!(!bad.status.success());
    let message = String::from_utf8_lossy(&bad.stderr);
    assert!(
        message.contains("rotors[5].rpm") && message.contains("no such key"),
        "{message}"
    );
}

#[test]
fn a_fixed_pitch_propeller_trims_its_rpm_to_a_thrust_on_the_built_in_solver() {
    // The propeller example (671 N at 2400 rpm and 18°) asked for 600 N by its speed alone.
    let dir = scratch("cli_rpm_trim");
    let (path, mut case) = reduced_case("propeller.json", &dir);
    case["flow"]["grid"]["cells_per_radius"] = Value::from(4.0);
    case["flow"]["max_iterations"] = Value::from(800);
    case["rotors"][0]["trim"] = serde_json::json!({"mode": "thrust", "controls": ["rpm"],
        "target": {"thrust": 600.0}, "relaxation": 1.0, "tolerance": 1e-7});
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let out = dir.join("out");
    run_quiet(&path, &out);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rotor = &summary["rotors"][0];
    let (thrust, rpm) = (
        rotor["thrust"].as_f64().unwrap(),
        rotor["rpm"].as_f64().unwrap(),
    );
    println!(
        "{thrust} N at {rpm} rpm, {} iterations",
        summary["run"]["iterations"]
    );
    assert_eq!(rotor["trim"]["status"], "converged");
    assert!((thrust - 600.0).abs() < 1e-3 * 600.0, "{thrust} N");
    assert!(rpm < 2400.0 && rpm > 2000.0, "{rpm} rpm");
    assert_eq!(rotor["collective_deg"].as_f64().unwrap(), 18.0);
}

#[test]
fn the_built_in_solver_marches_in_time_from_its_steady_state() {
    // The hover example held at 8° (no trim) on a coarse grid; 0.16 s in steps of 4 ms (a
    // third of a revolution each 16 ms), the collective stepped to 10° at 0.04 s.
    let dir = scratch("cli_solver_time");
    let (path, mut case) = reduced_case("hover.json", &dir);
    case["flow"]["max_iterations"] = Value::from(150);
    case["rotors"][0]["trim"] = serde_json::json!({"mode": "none"});
    case["flow"]["time"] = serde_json::json!({"dt": 0.004, "steps": 40,
        "events": [{"t": 0.04, "collective_deg": 10.0}]});
    case["output"]["every"] = Value::from(20);
    let out = dir.join("out");
    let files = [
        "time_history.csv",
        "flow_0020.vtk",
        "flow_0040.vtk",
        "flow.vtk",
    ];
    run_writing(&path, &case, &out, &files);
    let (header, rows) = read_numbers(&out.join("time_history.csv"));
    assert_eq!(rows.len(), 41);
    let column = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
    let (t, thrust, lambda) = (column("t_s"), column("thrust"), column("lambda0"));
    // Steady before the step (the start is the converged state), …
    let before = rows[10][thrust];
    assert!(
        (before / rows[0][thrust] - 1.0).abs() < 0.01,
        "{} → {before}",
        rows[0][thrust]
    );
    // … a jump at once when the collective steps (the inflow has no time to follow), then the
    // inflow builds up and the thrust falls back: the dynamic inflow the solver resolves.
    let jump = rows[11][thrust];
    let end = rows[40][thrust];
    println!(
        "thrust {before:.2} N → {jump:.2} N at t = {} s → {end:.2} N at {} s; λ0 {:.5} → {:.5}",
        rows[11][t], rows[40][t], rows[10][lambda], rows[40][lambda]
    );
    assert!(jump > 1.3 * before, "{jump} vs {before}");
    assert!(end < 0.95 * jump && end > before, "{end}");
    assert!(rows[40][lambda] > 1.05 * rows[10][lambda]);
}

#[test]
fn a_time_step_too_large_for_the_built_in_solver_or_a_restart_in_time_is_refused() {
    let dir = scratch("cli_solver_time_dt");
    let (path, mut case) = reduced_case("hover.json", &dir);
    case["flow"]["max_iterations"] = Value::from(20);
    case["flow"]["time"] = serde_json::json!({"dt": 0.2, "steps": 2});
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let output = vbm()
        .args(["run", "--quiet"])
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("Courant number") && stderr.contains("take dt ≤"),
        "{stderr}"
    );
}

#[test]
fn actuator_lines_march_on_the_built_in_solver_from_their_disks_steady_state_or_from_rest() {
    // The hover example's rotor as two lines on a coarse grid: the steady phase on its disk,
    // then one revolution in steps of 10°.
    let dir = scratch("cli_solver_lines");
    let (path, mut case) = reduced_case("hover_line.json", &dir);
    case["flow"]["max_iterations"] = Value::from(60);
    let omega = 1250.0 * std::f64::consts::TAU / 60.0;
    let dt = 10f64.to_radians() / omega;
    case["flow"]["time"] = serde_json::json!({"dt": dt, "steps": 36});
    case["output"]["every"] = Value::from(18);
    let out = dir.join("out");
    let files = [
        "blades_0018.vtk",
        "blades_0036.vtk",
        "blades.vtk",
        "flow_0036.vtk",
    ];
    run_writing(&path, &case, &out, &files);
    // blade_loads.csv: both blades' 40 elements, root to tip.
    let (header, rows) = read_csv(&out.join("blade_loads.csv"));
    assert_eq!(
        &header[..6],
        ["rotor", "blade", "element", "x_m", "y_m", "z_m"]
    );
    assert_eq!(rows.len(), 80);
    assert_eq!((rows[40][1].as_str(), rows[40][2].as_str()), ("2", "1"));
    // time_history.csv: each step's blade root thrusts add up to the rotor's, and blade 1 sits
    // at the middle of each step: 5°, 15°, … (its azimuth advancing Ω Δt per step).
    let (header, rows) = read_numbers(&out.join("time_history.csv"));
    let column = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
    let (thrust, psi) = (column("thrust_"), column("azimuth_deg_"));
    let (b1, b2) = (column("blade1_thrust_"), column("blade2_thrust_"));
    assert_eq!(rows.len(), 37);
    for (step, row) in rows.iter().enumerate().skip(1) {
        let expected = (10.0 * step as f64 - 5.0) % 360.0;
        assert!(
            (row[psi] - expected).abs() < 1e-9,
            "step {step}: ψ {}",
            row[psi]
        );
        assert!(
            (row[b1] + row[b2] - row[thrust]).abs() < 1e-9 * row[thrust],
            "step {step}: {} + {} vs {}",
            row[b1],
            row[b2],
            row[thrust]
        );
        assert!(row[thrust] > 100.0, "step {step}: {}", row[thrust]);
    }
    // From rest: no steady phase, the first step's thrust on still air (no inflow yet) is
    // above what the lines give once their wake has started to move.
    case["flow"]["time"] = serde_json::json!({"dt": dt, "steps": 6, "start": "rest"});
    case["output"]["every"] = Value::from(0);
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    let out = dir.join("rest");
    run_quiet(&path, &out);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["run"]["iterations"], 0, "{summary}");
    assert!(
        summary["notices"]
            .as_array()
            .is_none_or(|n| n.iter().all(|n| !n.to_string().contains("converge"))),
        "{summary}"
    );
    let text = std::fs::read_to_string(out.join("time_history.csv")).unwrap();
    let thrusts: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    println!("from rest: {thrusts:?}");
    assert!(thrusts[1] > thrusts[6] && thrusts[6] > 0.0, "{thrusts:?}");
}

#[test]
fn an_actuator_line_needs_the_built_in_solver_in_time() {
    let dir = scratch("cli_line_refused");
    for (model, time, expect) in [
        ("bemt", true, "not on an inflow model"),
        ("cfd", false, "give the case a flow.time"),
    ] {
        let (path, mut case) = reduced_case("hover_line.json", &dir);
        case["flow"]["model"] = Value::from(model);
        if !time {
            case["flow"].as_object_mut().unwrap().remove("time");
        }
        std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
        let output = vbm()
            .args(["run", "--quiet"])
            .arg(&path)
            .arg("-o")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success());
        assert!(
            stderr.contains("rotors[0].actuator") && stderr.contains(expect),
            "{stderr}"
        );
    }
}
