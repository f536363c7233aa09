//! The C API used from real programs: the C, C++ and Fortran solver dummies compiled against
//! include/vbm.h / include/vbm.f90 and linked against both libvbm.so and libvbm.a, the MPI host
//! on 1, 2 and 3 ranks, the header compiled as C99 and C++17 and included twice, and the
//! misuse program (also under valgrind).
//!
//! A tool a fresh machine may lack (gcc, g++, gfortran, mpicc/mpirun, valgrind) makes its test
//! skip with a message; with VBM_REQUIRE_ALL=1 (set by .ci/run) a missing tool fails the test.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// target/<profile>, with libvbm.so and libvbm.a of this build in it. `cargo test` builds the
/// library only as an rlib for the tests, so the C libraries are built here, once.
fn lib_dir() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let exe = std::env::current_exe().unwrap();
            let dir = exe.parent().unwrap().parent().unwrap().to_path_buf();
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let mut build = Command::new(cargo);
            // `--tests` too, so that the libraries are built with the features the test run
            // resolved: a plain `cargo build --lib` resolves others and rebuilds
            // `libvbm.rlib` (a name without a hash) under the other test targets.
            build
                .args(["build", "--lib", "--tests"])
                .current_dir(root());
            if dir.file_name().is_some_and(|n| n == "release") {
                build.arg("--release");
            }
            if let Some(target) = dir.parent() {
                build.env("CARGO_TARGET_DIR", target);
            }
            let status = build.status().expect("cargo runs");
            assert!(status.success(), "cargo build --lib failed");
            assert!(
                dir.join("libvbm.so").is_file() && dir.join("libvbm.a").is_file(),
                "no libvbm.so/.a in {dir:?}"
            );
            dir
        })
        .clone()
}

fn build_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_hosts");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The tool on PATH, or None after saying the test is skipped (a failure under VBM_REQUIRE_ALL).
fn tool(name: &str) -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(name))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        if std::env::var_os("VBM_REQUIRE_ALL").is_some_and(|v| v == "1") {
            panic!("{name} is required (VBM_REQUIRE_ALL=1) but not on PATH");
        }
        eprintln!("SKIPPED: {name} not found on PATH (install it to run this test)");
    }
    found
}

fn run(command: &mut Command) -> String {
    let output = command
        .current_dir(root())
        .output()
        .unwrap_or_else(|e| panic!("{command:?}: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{command:?} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

fn value(output: &str, key: &str) -> f64 {
    output
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{key} ")))
        .unwrap_or_else(|| panic!("no {key} in:\n{output}"))
        .trim()
        .parse()
        .unwrap()
}

/// What the Rust API gives for the solver dummy (same cells, same 10 calls): the values each
/// host prints, by key (the disk area and the normal's z come after the integer fields of
/// `vbm_rotor_state`, so they also check the Fortran type's layout).
fn reference() -> Vec<(&'static str, f64)> {
    let (mut model, velocity) = host_model();
    let mut source = vec![0.0; velocity.len()];
    for _ in 0..10 {
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let s = model.rotor_state(0).unwrap();
    assert_eq!(model.disk(0).unwrap().frame().normal.z, 1.0);
    // Air at 2 m/s along −n everywhere: the mean inflow is exactly that.
    assert_eq!(s.loads.inflow, 2.0);
    // The per-cell forces and records of the steady state, as the hosts read them back.
    let forces = model.cell_forces(0).unwrap();
    let (rows, records_thrust): (usize, f64) = (forces.len(), forces.iter().map(|f| f.z).sum());
    let positive_dt = model
        .records(0)
        .unwrap()
        .iter()
        .filter(|r| r.dt > 0.0)
        .count();
    // Then time: a pitch rate of 0.5 rad/s and 20 steps of 2 ms.
    model.set_rotor_rates(0, [0.0, 0.5, 0.0]).unwrap();
    for _ in 0..20 {
        model.advance(0.002).unwrap();
        model
            .compute_sources(&velocity, None, &mut source, None)
            .unwrap();
    }
    let t = model.rotor_state(0).unwrap();
    // The pitch rate tilts the tip-path plane by a tenth of a degree or more.
    assert!(t.flapping.cos.to_degrees() - s.flapping.cos.to_degrees() > 0.1);
    let line = line_reference(&velocity);
    vec![
        ("line_thrust", line.0),
        ("line_mean_thrust", line.1),
        ("line_source_z", line.2),
        ("records_rows", rows as f64),
        ("records_thrust", records_thrust),
        ("records_positive_dt", positive_dt as f64),
        ("thrust", s.loads.thrust),
        ("torque", s.loads.torque),
        ("ct", s.loads.ct),
        ("collective", s.pitch.collective.to_degrees()),
        ("disk_area", s.loads.disk_area),
        ("normal_z", 1.0),
        ("beta0", s.flapping.coning.to_degrees()),
        ("inflow", s.loads.inflow),
        ("time_beta0", t.flapping.coning.to_degrees()),
        ("time_beta1c", t.flapping.cos.to_degrees()),
        ("time_beta1s", t.flapping.sin.to_degrees()),
        ("time_ct", t.loads.ct),
    ]
}

/// The hosts' actuator line (examples/host_line.json) on their cells and `velocity`: 24 steps
/// of 1 ms; the last thrust, the mean thrust, Σ S_z V of the last step (= −F_z), the blades'
/// root thrusts summed and blade 1's tip x.
fn line_reference(velocity: &[f64]) -> (f64, f64, f64, f64, f64) {
    let (mut model, _) = host_model_of("examples/host_line.json");
    let volume = 0.05f64.powi(3);
    let mut source = vec![0.0; velocity.len()];
    let mut mean = 0.0;
    for _ in 0..24 {
        model.advance(0.001).unwrap();
        model
            .compute_sources(velocity, None, &mut source, None)
            .unwrap();
        mean += model.rotor_loads(0).unwrap().thrust / 24.0;
    }
    let loads = model.rotor_loads(0).unwrap();
    let (positions, blades) = model.line_elements(0).unwrap();
    let blade_thrust = blades[0].thrust + blades[1].thrust + blades[2].thrust;
    let tip_x = positions[29].x;
    let source_z: f64 = source.chunks(3).map(|s| s[2] * volume).sum();
    // The line's sources add up to minus its force; its blades move, so the thrust does too.
    assert!((source_z + loads.force[2]).abs() < 1e-10 * loads.thrust);
    assert!(loads.thrust > 50.0 && (loads.thrust - mean).abs() > 1e-6 * mean);
    (loads.thrust, mean, source_z, blade_thrust, tip_x)
}

/// The solver dummy's model (examples/host_rotor.json) on its 48 × 48 × 4 box of cells, and
/// the box's velocity (2 m/s along −z).
fn host_model() -> (vbm::Model, Vec<f64>) {
    host_model_of("examples/host_rotor.json")
}

/// The model of configuration `file` on the solver dummy's cells, and the box's velocity.
fn host_model_of(file: &str) -> (vbm::Model, Vec<f64>) {
    let mut model = vbm::Model::from_file(&root().join(file), Some(1)).unwrap();
    let (nx, ny, nz, h) = (48, 48, 4, 0.05);
    let (mut centres, mut volumes) = (Vec::new(), Vec::new());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                centres.extend([
                    -1.2 + (i as f64 + 0.5) * h,
                    -1.2 + (j as f64 + 0.5) * h,
                    -0.1 + (k as f64 + 0.5) * h,
                ]);
                volumes.push(h * h * h);
            }
        }
    }
    model.set_cells(&centres, &volumes).unwrap();
    let velocity: Vec<f64> = (0..volumes.len()).flat_map(|_| [0.0, 0.0, -2.0]).collect();
    (model, velocity)
}

/// What the Rust API gives for the hosts' run-time control (a new run: 10 calls, 9°
/// collective, a CT target of 0.005 updated every call, 12 calls, 1000 rpm and an rpm trim to
/// 250 N, 12 calls), by the keys the hosts print; the targets are checked reached.
fn control_reference() -> Vec<(&'static str, f64)> {
    let (mut model, velocity) = host_model();
    let mut source = vec![0.0; velocity.len()];
    let mut iterate = |model: &mut vbm::Model, count: usize| {
        for _ in 0..count {
            model
                .compute_sources(&velocity, None, &mut source, None)
                .unwrap();
        }
    };
    iterate(&mut model, 10);
    let pitch = vbm::rotor::Pitch {
        collective: 9f64.to_radians(),
        ..Default::default()
    };
    model.set_rotor_pitch(0, pitch).unwrap();
    let ct_target =
        r#"{"trim": {"target": {"ct": 0.005}, "update_frequency": 1, "tolerance": 1e-9}}"#;
    model.update_rotor(0, ct_target).unwrap();
    iterate(&mut model, 12);
    let a = model.rotor_state(0).unwrap();
    assert!((a.loads.ct - 0.005).abs() < 1e-9, "{}", a.loads.ct);
    model.set_rotor_speed(0, 1000.0).unwrap();
    let rpm_trim =
        r#"{"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 250}}}"#;
    model.update_rotor(0, rpm_trim).unwrap();
    iterate(&mut model, 12);
    let b = model.rotor_state(0).unwrap();
    assert!(
        (b.loads.thrust - 250.0).abs() < 1e-6 * 250.0,
        "{}",
        b.loads.thrust
    );
    vec![
        ("control_ct", a.loads.ct),
        ("control_collective", a.pitch.collective.to_degrees()),
        ("control_thrust", b.loads.thrust),
        ("control_rpm", b.speed * 60.0 / std::f64::consts::TAU),
    ]
}

/// The host's run-time control values are the Rust API's, and the refused update was refused.
fn assert_control_matches_reference(output: &str, what: &str) {
    for (key, want) in control_reference() {
        let got = value(output, key);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{what}: {key} {got} vs Rust {want}"
        );
    }
    assert!(
        output.contains("refused_update 4 names trim.target.ct"),
        "{what}: {output}"
    );
}

fn assert_matches_reference(output: &str, what: &str) {
    for (key, want) in reference() {
        // The per-cell records are read back by the serial hosts (the MPI host sums loads);
        // its line runs in its own velocity field (compared across the ranks).
        if (key.starts_with("records_") || key.starts_with("line_")) && what.starts_with("mpi") {
            continue;
        }
        let got = value(output, key);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{what}: {key} {got} vs Rust {want}"
        );
    }
}

/// Adds the link arguments for one of the two libraries to a compiler command.
type Link = fn(&mut Command) -> &mut Command;

fn link_dynamic(cmd: &mut Command) -> &mut Command {
    let lib = lib_dir();
    cmd.arg(format!("-L{}", lib.display()))
        .arg("-lvbm")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
}

fn link_static(cmd: &mut Command) -> &mut Command {
    cmd.arg(lib_dir().join("libvbm.a"))
        .args(["-lpthread", "-ldl", "-lm"])
}

/// Builds a host with `compiler` and `args` (sources and flags, before `-o`) twice — linked
/// against libvbm.so and against libvbm.a — runs both on the example rotor, and checks their
/// output against the Rust API. Returns the outputs.
fn build_both_and_compare(compiler: &Path, args: &[String], name: &str) -> Vec<String> {
    let out = build_dir();
    let links: [(&str, Link); 2] = [("dynamic", link_dynamic), ("static", link_static)];
    links
        .iter()
        .map(|(kind, link)| {
            let exe = out.join(format!("{name}_{kind}"));
            let mut cmd = Command::new(compiler);
            cmd.args(args).arg("-o").arg(&exe);
            run(link(&mut cmd));
            let checkpoint = out.join(format!("{name}_{kind}.state.json"));
            let output = run(Command::new(&exe)
                .arg("examples/host_rotor.json")
                .arg(&checkpoint));
            assert_matches_reference(&output, &format!("{name} ({kind})"));
            output
        })
        .collect()
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

#[test]
fn c_host_links_dynamically_and_statically_and_matches_the_rust_api() {
    let Some(cc) = tool("gcc") else { return };
    let args = strings(&[
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-Iinclude",
        "examples/c/host.c",
    ]);
    for output in build_both_and_compare(&cc, &args, "host_c") {
        assert!(
            output.contains(&format!("vbm {}", env!("CARGO_PKG_VERSION"))),
            "{output}"
        );
        // The time steps after the restart match the uninterrupted Rust run (time_*).
        assert!(output.contains("restarted_at_step 10"), "{output}");
        // The line's elements and blade loads through vbm_model_rotor_line_elements.
        let (_, _, _, blade_thrust, tip_x) = line_reference(&host_model().1);
        assert_eq!(value(&output, "line_elements"), 90.0);
        for (key, want) in [("line_blade_thrust", blade_thrust), ("line_tip_x", tip_x)] {
            let got = value(&output, key);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{key}: {got} vs {want}"
            );
        }
        assert_control_matches_reference(&output, "C host");
    }
    // The shared library's soname carries the major version, and the host records it.
    let Some(readelf) = tool("readelf") else {
        return;
    };
    let soname = format!("libvbm.so.{}", env!("CARGO_PKG_VERSION_MAJOR"));
    let library = run(Command::new(&readelf)
        .arg("-d")
        .arg(lib_dir().join("libvbm.so")));
    assert!(
        library.contains(&format!("soname: [{soname}]")),
        "{library}"
    );
    let host = run(Command::new(&readelf)
        .arg("-d")
        .arg(build_dir().join("host_c_dynamic")));
    assert!(
        host.contains(&format!("Shared library: [{soname}]")),
        "{host}"
    );
}

#[test]
fn cpp_host_links_dynamically_and_statically_and_matches_the_rust_api() {
    let Some(cxx) = tool("g++") else { return };
    let args = strings(&[
        "-std=c++17",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-Iinclude",
        "examples/cpp/host.cpp",
    ]);
    for output in build_both_and_compare(&cxx, &args, "host_cpp") {
        assert_control_matches_reference(&output, "C++ host");
    }
}

#[test]
fn fortran_host_links_dynamically_and_statically_and_matches_the_rust_api() {
    let Some(fc) = tool("gfortran") else { return };
    let modules = build_dir().join("fortran");
    std::fs::create_dir_all(&modules).unwrap();
    let mut args = strings(&["-std=f2008", "-Wall", "-Werror", "-fimplicit-none"]);
    args.push(format!("-J{}", modules.display()));
    args.extend(strings(&["include/vbm.f90", "examples/fortran/host.f90"]));
    for output in build_both_and_compare(&fc, &args, "host_f") {
        // The host also registers its cells as hexahedra through the polyhedra binding.
        assert!(output.contains("polyhedra 9216 registered"), "{output}");
        // The time steps after the restart match the uninterrupted Rust run (time_*).
        assert!(output.contains("restarted_at_step 10"), "{output}");
        assert_control_matches_reference(&output, "Fortran host");
    }
}

#[test]
fn header_compiles_as_c99_and_cpp17_and_twice_included() {
    let out = build_dir();
    let source = out.join("twice.c");
    std::fs::write(&source, "#include \"vbm.h\"\n#include \"vbm.h\"\nstatic vbm_rotor_state s;\nint main(void) { return VBM_OK + (s.ct != 0.0) + (vbm_version() == 0); }\n").unwrap();
    if let Some(cc) = tool("gcc") {
        run(Command::new(&cc)
            .args([
                "-std=c99",
                "-pedantic",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-Iinclude",
                "-c",
            ])
            .arg(&source)
            .arg("-o")
            .arg(out.join("twice_c.o")));
    }
    if let Some(cxx) = tool("g++") {
        run(Command::new(&cxx)
            .args([
                "-std=c++17",
                "-pedantic",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-Iinclude",
                "-x",
                "c++",
                "-c",
            ])
            .arg(&source)
            .arg("-o")
            .arg(out.join("twice_cpp.o")));
    }
}

#[test]
fn misuse_gives_the_documented_status_codes_and_messages_also_under_valgrind() {
    let Some(cc) = tool("gcc") else { return };
    let out = build_dir();
    let exe = out.join("misuse");
    let mut cmd = Command::new(&cc);
    cmd.args([
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-g",
        "-Iinclude",
        "tests/c/misuse.c",
        "-o",
    ])
    .arg(&exe);
    run(link_dynamic(&mut cmd));
    let output = run(Command::new(&exe).arg("examples/host_rotor.json"));
    assert!(output.contains("0 failed"), "{output}");
    let Some(valgrind) = tool("valgrind") else {
        return;
    };
    let output = Command::new(valgrind)
        .args([
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--show-leak-kinds=definite",
        ])
        .arg(&exe)
        .arg("examples/host_rotor.json")
        .current_dir(root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "valgrind reported errors:\n{stderr}"
    );
    assert!(stderr.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
}

#[test]
fn mpi_host_gives_the_same_totals_trim_and_sources_on_1_2_and_3_ranks_through_faults_and_a_restart()
{
    let (Some(mpicc), Some(mpirun)) = (tool("mpicc"), tool("mpirun")) else {
        return;
    };
    let out = build_dir();
    let exe = out.join("host_mpi");
    let mut cmd = Command::new(&mpicc);
    cmd.args([
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-Iinclude",
        "examples/mpi/host_mpi.c",
        "-o",
    ])
    .arg(&exe);
    run(link_dynamic(&mut cmd));
    // Each run refuses a NaN on one rank and a failing reduction, and restarts half-way
    // through its time steps ("plain": neither).
    let launch = |ranks: usize, mode: &str| {
        let file = out.join(format!("sources_{ranks}_{mode}.txt"));
        let output = run(Command::new(&mpirun)
            .args([
                "--allow-run-as-root",
                "--oversubscribe",
                "-np",
                &ranks.to_string(),
            ])
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
            .arg(&exe)
            .arg("examples/host_rotor.json")
            .arg(&file)
            .arg(mode));
        assert_eq!(
            value(&output, "same_on_all_ranks"),
            1.0,
            "ranks disagree:\n{output}"
        );
        let sources: Vec<f64> = std::fs::read_to_string(&file)
            .unwrap()
            .lines()
            .map(|l| l.parse().unwrap())
            .collect();
        (output, sources)
    };
    let mut results = Vec::new();
    for ranks in [1, 2, 3] {
        let (output, sources) = launch(ranks, "faults-and-restart");
        for key in ["faults_refused_on_all_ranks", "state_same_on_all_ranks"] {
            assert_eq!(value(&output, key), 1.0, "{key}:\n{output}");
        }
        // The rpm trim the host switched on in time follows its thrust within 0.1 % after 30
        // steps of 2 ms (the pitching hub keeps the flapping moving under it).
        let thrust = value(&output, "control_thrust");
        assert!(
            (thrust - 250.0).abs() < 1e-3 * 250.0,
            "{thrust} N:\n{output}"
        );
        results.push((output, sources));
    }
    // On 2 ranks the faults and the restart change nothing, bit for bit.
    let (plain, plain_sources) = launch(2, "plain");
    let history = |o: &str| -> Vec<String> {
        o.lines()
            .filter(|l| l.starts_with("history ") || l.starts_with("time_"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(history(&plain), history(&results[1].0));
    assert!(
        plain_sources == results[1].1,
        "2 ranks: the restarted sources differ"
    );
    let (serial, serial_sources) = &results[0];
    assert_matches_reference(serial, "mpi 1 rank");
    let scale = serial_sources.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (output, sources) in &results[1..] {
        // Totals are sums in a different order on more ranks: equal to round-off (1e-12).
        // The actuator line's too: its kernel sums are reduced, its cells split by the ranks.
        let keys = ["thrust", "torque", "ct", "collective", "beta0", "inflow"];
        let line = ["line_mean_thrust", "line_source_z"];
        for key in keys
            .into_iter()
            .chain(["control_thrust", "control_rpm"])
            .chain(line)
        {
            let (a, b) = (value(serial, key), value(output, key));
            assert!(
                (a - b).abs() <= 1e-12 * a.abs(),
                "{key}: {a} (1 rank) vs {b}\n{output}"
            );
        }
        // The time history, step by step (the flap equations' steps see sums
        // in another order: round-off, 1e-10 of the angles).
        let numbers = |o: &str| -> Vec<Vec<f64>> {
            o.lines()
                .filter_map(|l| l.strip_prefix("history "))
                .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
                .collect()
        };
        let (one, many) = (numbers(serial), numbers(output));
        assert_eq!(one.len(), 20, "{serial}");
        assert_eq!(one.len(), many.len());
        for (a, b) in one.iter().zip(&many) {
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x - y).abs() <= 1e-10 * x.abs().max(1e-3),
                    "history {a:?} vs {b:?}"
                );
            }
        }
        assert_eq!(value(serial, "disk_cells"), value(output, "disk_cells"));
        assert_eq!(sources.len(), serial_sources.len());
        let worst = sources
            .iter()
            .zip(serial_sources)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-12 * scale,
            "largest source difference {worst} (scale {scale})"
        );
    }
}

/// A host compiled against the vbm 0.1 header runs against this library and finds nothing
/// written past its `vbm_rotor_state`; against the current header, `_sized` writes exactly
/// the bytes it is given (also under valgrind when it is there).
#[test]
fn a_host_built_against_the_0_1_header_still_runs_and_nothing_is_written_past_its_struct() {
    let Some(cc) = tool("gcc") else { return };
    let out = build_dir();
    for (name, flags) in [
        ("old_header", vec!["-Itests/fixtures/abi"]),
        ("current_header", vec!["-Iinclude", "-DCURRENT"]),
    ] {
        let exe = out.join(name);
        let mut cmd = Command::new(&cc);
        cmd.args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-g"])
            .args(&flags)
            .arg("tests/c/old_header.c")
            .arg("-o")
            .arg(&exe);
        run(link_dynamic(&mut cmd));
        let output = run(Command::new(&exe).arg("examples/host_rotor.json"));
        assert!(output.contains("0 failed"), "{name}: {output}");
    }
}
