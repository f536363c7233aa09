//! What the `vbm` program's tests share: the program, scratch folders, reduced example cases.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// The `vbm` program, run from the repository's root.
pub fn vbm() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vbm"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    c
}

/// An empty folder `name` in the build's scratch space.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of example `name` in `dir` with absolute airfoil paths and, on the flow solver, a
/// coarse grid and few iterations (`vbm run` must still write every output).
pub fn reduced_case(name: &str, dir: &Path) -> (std::path::PathBuf, Value) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let mut case: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("examples").join(name)).unwrap())
            .unwrap();
    for rotor in case["rotors"].as_array_mut().unwrap() {
        if let Some(airfoils) = rotor["airfoils"].as_object_mut() {
            for path in airfoils.values_mut() {
                let absolute = root.join("examples").join(path.as_str().unwrap());
                *path = Value::from(absolute.to_string_lossy().into_owned());
            }
        }
    }
    if case["flow"]["model"] == "cfd" {
        case["flow"]["grid"]["cells_per_radius"] = Value::from(3.0);
        case["flow"]["max_iterations"] = Value::from(30);
    }

    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    (path, case)
}

/// Runs `vbm run --quiet path -o out` and asserts that it succeeds.
pub fn run_quiet(path: &Path, out: &Path) {
    let output = vbm()
        .args(["run", "--quiet"])
        .arg(path)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}: {}",
        path.display(),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A CSV file's header and rows, as text.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// A numeric CSV file's header and rows.
pub fn read_numbers(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = read_csv(path);
    let numbers = rows
        .iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, numbers)
}

/// Writes `case` to `path`, runs it into `out` (asserting success) and asserts that it wrote
/// every one of `files`.
pub fn run_writing(path: &Path, case: &Value, out: &Path, files: &[&str]) {
    std::fs::write(path, serde_json::to_string_pretty(case).unwrap()).unwrap();
    run_quiet(path, out);
    for file in files {
        assert!(out.join(file).is_file(), "no {file}");
    }
}
