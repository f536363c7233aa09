//! The `vbm` program: `run` on the shipped cases writes every output, `check` lists every
//! problem of a bad configuration and exits non-zero, `airfoil show` reports the tables.

use std::path::Path;
use std::process::Command;

fn vbm() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vbm"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn run_writes_the_summary_disk_loading_and_trim_history_of_each_example() {
    for (case, target_ct) in [
        ("examples/hover.json", 0.0046),
        ("examples/forward_flight.json", 0.0055),
    ] {
        let out = scratch(&format!(
            "cli_{}",
            Path::new(case).file_stem().unwrap().to_string_lossy()
        ));
        let output = vbm().args(["run", case, "-o"]).arg(&out).output().unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let rotor = &summary["rotors"][0];
        for key in [
            "name",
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
            assert!(!rotor[key].is_null(), "{case}: summary lacks {key}");
        }
        assert_eq!(rotor["trim"]["status"], "converged", "{case}");
        assert!(
            (rotor["ct"].as_f64().unwrap() - target_ct).abs() < 1e-6,
            "{case}: CT {}",
            rotor["ct"]
        );
        assert!(rotor["trim"]["residual"].as_f64().unwrap() < 1e-6);
        let disk = std::fs::read_to_string(out.join("disk_loading.csv")).unwrap();
        assert!(disk.starts_with(
            "rotor,r,psi_deg,alpha_deg,phi_deg,mach,reynolds,cl,cd,loss_factor,dt,dq,area\n"
        ));
        assert!(
            disk.lines().count() > 1000,
            "{case}: {} disk rows",
            disk.lines().count()
        );
        let trim = std::fs::read_to_string(out.join("trim_history.csv")).unwrap();
        assert_eq!(
            trim.lines().count() as u64,
            1 + rotor["trim"]["iterations"].as_u64().unwrap()
        );
    }
}

#[test]
fn check_lists_every_problem_and_exits_non_zero() {
    let dir = scratch("cli_check");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/hover.json"))
            .unwrap();
    let bad = text
        .replace("\"blades\": 2", "\"blades\": 0")
        .replace(
            "\"chord\": 0.1905, \"twist_deg\": 0.0, \"airfoil\": \"naca0012\"},\n      {",
            "\"chord\": -0.1, \"twist_deg\": 0.0, \"airfoil\": \"naca0012\"},\n      {",
        )
        .replace("\"rpm\": 1250", "\"rpm\": -1250")
        .replace(
            "../airfoils/",
            &format!("{}/airfoils/", env!("CARGO_MANIFEST_DIR")),
        );
    let path = dir.join("bad.json");
    std::fs::write(&path, bad).unwrap();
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
