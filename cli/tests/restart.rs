//! `vbm run` loses nothing: a run restarted from its checkpoint (`--restart`) equals the run that
//! was never stopped, bit for bit, on the built-in solver and in a time history; SIGINT and
//! SIGTERM stop a run with its outputs so far, marked interrupted, and exit 130 and 143; a run
//! killed with SIGKILL at any moment leaves the folder holding one whole set; a full device or
//! a read-only folder is an error naming the file, with the old set left whole; a folder with
//! files no run wrote is refused.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{reduced_case, run_quiet, scratch, vbm};

/// The files every set of a run on the built-in solver has, compared byte for byte.
const FLOW_FILES: [&str; 6] = [
    "disk_loading.csv",
    "convergence.csv",
    "trim_history.csv",
    "axis.csv",
    "flow.vtk",
    "disk.vtk",
];

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// A reduced copy of example `name` with `edit` applied, written to `dir/file`.
fn case_with(name: &str, dir: &Path, file: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let (_, mut case) = reduced_case(name, dir);
    edit(&mut case);
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(&case).unwrap()).unwrap();
    path
}

/// The hover on the built-in solver at 3 cells per radius, `iterations` iterations.
fn hover(dir: &Path, iterations: usize, checkpoint_every: usize) -> PathBuf {
    let file = format!("hover_{iterations}_{checkpoint_every}.json");
    case_with("hover.json", dir, &file, |case| {
        case["flow"]["max_iterations"] = iterations.into();
        case["output"]["checkpoint_every"] = checkpoint_every.into();
    })
}

fn restart(case: &Path, out: &Path, from: &Path) {
    let output = vbm()
        .args(["run", "--quiet"])
        .arg(case)
        .arg("-o")
        .arg(out)
        .arg("--restart")
        .arg(from)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for file in files {
        let (x, y) = (std::fs::read(a.join(file)), std::fs::read(b.join(file)));
        assert!(
            x.unwrap() == y.unwrap(),
            "{file} differs between {a:?} and {b:?}"
        );
    }
}

/// The summaries of `a` and `b` agree in everything but the wall time, the restart and the
/// folder's name in the file list.
fn assert_same_summary(a: &Path, b: &Path) {
    let (mut x, mut y) = (summary(a), summary(b));
    for s in [&mut x, &mut y] {
        let run = s["run"].as_object_mut().unwrap();
        run.remove("wall_time_s");
        run.remove("restarted");
        s.as_object_mut().unwrap().remove("files");
    }
    assert_eq!(x, y);
}

#[test]
fn a_flow_run_restarted_from_its_checkpoint_equals_the_run_never_stopped() {
    let dir = scratch("restart_flow");
    let (full, part) = (dir.join("full"), dir.join("part"));
    run_quiet(&hover(&dir, 24, 0), &full);
    run_quiet(&hover(&dir, 11, 0), &part);
    assert_eq!(summary(&part)["run"]["iterations"], 11);
    // Into the folder it restarts from: the checkpoint is read before the new set replaces it.
    restart(&hover(&dir, 24, 0), &part, &part);
    assert_same_files(&full, &part, &FLOW_FILES);
    assert_same_summary(&full, &part);
    let s = summary(&part);
    assert_eq!(s["status"], "complete");
    assert_eq!(s["run"]["restarted"]["at"], 11);
    // A checkpoint of another case is refused, naming what differs.
    let other = case_with("hover.json", &dir, "finer.json", |case| {
        case["flow"]["grid"]["cells_per_radius"] = 4.0.into();
    });
    let output = vbm()
        .args(["run", "--quiet"])
        .arg(&other)
        .arg("-o")
        .arg(dir.join("other"))
        .arg("--restart")
        .arg(&part)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && e.contains("grid"), "{e}");
}

#[test]
fn a_time_history_restarted_half_way_equals_the_one_never_stopped() {
    let dir = scratch("restart_time");
    let steps = |n: usize| {
        move |case: &mut Value| {
            case["flow"]["time"]["steps"] = n.into();
        }
    };
    let full_case = case_with("pitch_rate.json", &dir, "full.json", steps(160));
    let part_case = case_with("pitch_rate.json", &dir, "part.json", steps(67));
    let (full, part) = (dir.join("full"), dir.join("part"));
    run_quiet(&full_case, &full);
    run_quiet(&part_case, &part);
    restart(&full_case, &part, &part);
    let files = ["time_history.csv", "disk_loading.csv", "trim_history.csv"];
    assert_same_files(&full, &part, &files);
    assert_same_summary(&full, &part);
    assert_eq!(summary(&part)["run"]["restarted"]["at"], 67);
}

/// Waits until `path` exists (the run has written its first set), at most 60 s.
fn wait_for(path: &Path, child: &mut Child) {
    let start = Instant::now();
    while !path.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(start.elapsed() < Duration::from_secs(60), "no {path:?}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .arg(format!("-{name}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
}

fn spawn_run(case: &Path, out: &Path) -> Child {
    vbm()
        .args(["run", "--quiet"])
        .arg(case)
        .arg("-o")
        .arg(out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn sigint_and_sigterm_stop_the_run_with_its_outputs_and_a_restart_finishes_it() {
    let dir = scratch("restart_signal");
    let case = hover(&dir, 40, 2);
    let full = dir.join("full");
    run_quiet(&case, &full);
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let out = dir.join(format!("stopped_{name}"));
        let mut child = spawn_run(&case, &out);
        wait_for(&out.join("checkpoint/run.json"), &mut child);
        signal(&child, name);
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(code), "SIG{name}");
        let s = summary(&out);
        assert_eq!(s["status"], "interrupted", "SIG{name}");
        let done = s["run"]["iterations"].as_u64().unwrap();
        assert!((2..40).contains(&done), "SIG{name}: {done} iterations");
        let notice = String::from_utf8_lossy(&output.stderr);
        assert!(
            notice.contains(&format!("interrupted after {done} iterations")),
            "{notice}"
        );
        assert!(notice.contains("--restart"), "{notice}");
        assert_consistent(&out);
        restart(&case, &out, &out);
        assert_same_files(&full, &out, &FLOW_FILES);
        assert_same_summary(&full, &out);
    }
}

/// The folder holds one whole set: a summary whose files all exist, nothing else, and tables
/// as long as its iterations.
fn assert_consistent(out: &Path) {
    let s = summary(out);
    let listed: Vec<String> = s["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let path = Path::new(f.as_str().unwrap());
            let name = path.strip_prefix(out).unwrap_or(path);
            name.to_string_lossy().into_owned()
        })
        .collect();
    for name in &listed {
        assert!(out.join(name).is_file(), "{name} is listed but missing");
    }
    for entry in std::fs::read_dir(out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let ours = name == "checkpoint" || listed.contains(&name);
        assert!(ours, "{name} is in the folder but not in its summary");
    }
    let iterations = s["run"]["iterations"].as_u64().unwrap() as usize;
    let rows = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    assert_eq!(rows.lines().count(), iterations + 1);
    let checkpoint: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint/run.json")).unwrap())
            .unwrap();
    let saved = checkpoint["progress"]["flow"]["history"]
        .as_array()
        .unwrap();
    assert_eq!(saved.len(), iterations, "the checkpoint is of another set");
}

#[test]
fn a_run_killed_at_any_moment_leaves_a_whole_set() {
    let dir = scratch("restart_kill");
    // A set every iteration: the run is writing most of the time.
    let case = hover(&dir, 60, 1);
    let out = dir.join("out");
    run_quiet(&case, &out);
    let mut seen = std::collections::BTreeSet::new();
    for k in 0..12 {
        let mut child = spawn_run(&case, &out);
        std::thread::sleep(Duration::from_millis(150 + 97 * k));
        let _ = child.kill();
        child.wait().unwrap();
        assert_consistent(&out);
        seen.insert(summary(&out)["run"]["iterations"].as_u64().unwrap());
    }
    assert!(
        seen.len() >= 3,
        "the kills all fell on the same set: {seen:?}"
    );
    // The next run clears what a killed one left beside the folder.
    run_quiet(&case, &out);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains("vbm-")), "{names:?}");
}

#[test]
fn a_folder_with_files_no_run_wrote_is_refused_and_kept() {
    let dir = scratch("restart_foreign");
    let out = dir.join("out");
    let case = case_with("hover_bemt.json", &dir, "hover_bemt.json", |_| {});
    run_quiet(&case, &out);
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let output = vbm()
        .args(["run", "--quiet"])
        .arg(&case)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && e.contains("notes.txt"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_consistent_listing(&out, &["notes.txt"]);
}

/// Every file the summary of `out` lists exists (besides `extra`, nothing else is there).
fn assert_consistent_listing(out: &Path, extra: &[&str]) {
    let s = summary(out);
    let mut names = vec!["summary.json".to_string()];
    for f in s["files"].as_array().unwrap() {
        let path = Path::new(f.as_str().unwrap());
        assert!(path.is_file(), "{path:?} is listed but missing");
        names.push(path.file_name().unwrap().to_string_lossy().into_owned());
    }
    for entry in std::fs::read_dir(out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            names.contains(&name) || extra.contains(&name.as_str()) || name == "checkpoint",
            "{name}"
        );
    }
}

/// A small file system of `kb` kilobytes at `at` (tmpfs; needs root). False after saying why
/// the test is skipped; under VBM_REQUIRE_ALL=1 not being able to is a failure.
fn mount_tmpfs(at: &Path, kb: usize, options: &str) -> bool {
    std::fs::create_dir_all(at).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            &format!("size={kb}k{options}"),
            "tmpfs",
        ])
        .arg(at)
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        let message = "cannot mount a small tmpfs (needs root): the full-device and read-only folder test is skipped";
        if std::env::var_os("VBM_REQUIRE_ALL").is_some_and(|v| v == "1") {
            panic!("{message}");
        }
        eprintln!("{message}");
    }
    mounted
}

fn unmount(at: &Path) {
    let _ = Command::new("umount").arg(at).status();
}

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let path = e.unwrap().path();
            let name = path.file_name()?.to_string_lossy().into_owned();
            Some((name, std::fs::read(&path).ok()?))
        })
        .collect();
    files.sort();
    files
}

#[test]
fn a_full_device_or_a_read_only_folder_is_an_error_naming_the_file_and_the_old_set_stays() {
    let dir = scratch("restart_full_device");
    let device = dir.join("device");
    // Room for the standalone set (2.4 MB), not for the flow solver's (3.6 MB) beside it.
    if !mount_tmpfs(&device, 4000, "") {
        return;
    }
    let small = case_with("hover_bemt.json", &dir, "small.json", |_| {});
    let large = case_with("hover.json", &dir, "large.json", |case| {
        case["flow"]["grid"]["cells_per_radius"] = 5.0.into();
        case["flow"]["max_iterations"] = 3.into();
    });
    let out = device.join("out");
    let result = std::panic::catch_unwind(|| {
        run_quiet(&small, &out);
        let before = snapshot(&out);
        let refused = |why: &str, needle: &str| {
            let output = vbm()
                .args(["run", "--quiet"])
                .arg(&large)
                .arg("-o")
                .arg(&out)
                .output()
                .unwrap();
            let e = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(10 + 5), "{why}: {e}");
            assert!(
                e.contains(needle) && e.contains(device.to_str().unwrap()),
                "{why}: {e}"
            );
            assert!(
                e.contains("still holds the last complete set"),
                "{why}: {e}"
            );
            assert!(snapshot(&out) == before, "{why}: the old set changed");
            let left: Vec<_> = std::fs::read_dir(&device).unwrap().collect();
            assert_eq!(left.len(), 1, "{why}: a staging folder was left");
        };
        refused("full device", "No space left on device");
        let remount = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&device)
            .status()
            .unwrap();
        assert!(remount.success());
        refused("read-only folder", "Read-only file system");
    });
    unmount(&device);
    if let Err(panic) = result {
        std::panic::resume_unwind(panic);
    }
}
