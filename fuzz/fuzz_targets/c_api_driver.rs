// The C API driven by random calls (the `c_api` fuzz target; replayed on its corpus by
// tests/fuzz_corpus.rs): any order, sizes, NULLs (with n > 0), NaN, Inf, negative volumes,
// degenerate boxes. Every call must return a documented status (never VBM_ERR_PANIC), and
// every successful compute must hand back finite sources and implicit coefficients ≤ 0.

#[derive(arbitrary::Arbitrary, Debug)]
pub enum Call {
    SetCells {
        n: u8,
        null: bool,
    },
    SetBoxes {
        n: u8,
        null: bool,
    },
    Compute {
        n: u8,
        null: bool,
        implicit: bool,
        density: bool,
    },
    Pose {
        rotor: u8,
        centre: [f64; 3],
        pitch: f64,
        bank: f64,
    },
    State {
        rotor: u8,
    },
}

#[derive(arbitrary::Arbitrary, Debug)]
pub struct Input {
    pub floating: bool,
    pub prescribed: bool,
    pub values: Vec<f64>,
    pub calls: Vec<Call>,
}

/// A small analytic airfoil file, written once (the shipped tables take milliseconds to read,
/// which would slow the fuzzer a hundredfold).
fn foil() -> &'static str {
    static PATH: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let path = std::env::temp_dir().join("vbm_fuzz_foil.json");
        std::fs::write(
            &path,
            r#"{"format": "vbm-airfoil", "version": 1, "name": "lin", "tables": [{"cl":
               [[-180, 0], [-15, -1.4], [15, 1.4], [180, 0]], "cd": [[-180, 0.05], [0, 0.01], [180, 0.05]]}]}"#,
        )
        .unwrap();
        path.to_string_lossy().into_owned()
    })
}

fn config(floating: bool, prescribed: bool) -> std::ffi::CString {
    let foil = foil();
    let mode = if floating {
        r#""mode": "floating""#
    } else {
        r#""thickness": 0.2"#
    };
    let loading = if prescribed {
        r#""loading": "prescribed", "prescribed": {"uniform_ct": 0.005}"#.to_string()
    } else {
        format!(
            r#""blade": {{"stations": [{{"r_over_R": 0.2, "chord": 0.1, "twist_deg": 0, "airfoil": "a"}},
               {{"r_over_R": 1.0, "chord": 0.1, "twist_deg": -5, "airfoil": "a"}}]}},
               "airfoils": {{"a": "{foil}"}}, "pitch": {{"collective_deg": 8}},
               "trim": {{"mode": "full", "target": {{"ct": 0.004}}, "update_frequency": 2}}"#
        )
    };
    std::ffi::CString::new(format!(
        r#"{{"rotors": [{{"name": "f", "centre": [0, 0, 0], "tip_radius": 1, "root_radius": 0.2,
            "blades": 3, "rpm": 600, {mode}, {loading}}}]}}"#
    ))
    .unwrap()
}

fn documented(status: i32) {
    use vbm::capi::{VBM_ERR_UTF8, VBM_OK};
    assert!((VBM_OK..=VBM_ERR_UTF8).contains(&status), "status {status}");
}

/// Runs one input's calls on a fresh model, asserting the promises above.
pub fn drive(input: &Input) {
    use vbm::capi::*;
    let text = config(input.floating, input.prescribed);
    let mut m: *mut vbm_model = std::ptr::null_mut();
    let dot = std::ffi::CString::new(".").unwrap();
    // SAFETY: valid NUL-terminated strings and a writable handle slot.
    let status = unsafe { vbm_model_create_from_string(text.as_ptr(), dot.as_ptr(), &mut m) };
    assert_eq!(status, VBM_OK);
    // A value pool: the fuzzer's numbers, then a regular grid so that some calls are valid.
    let mut pool = input.values.clone();
    for k in 0..3 * 256 {
        pool.push(-1.2 + 2.4 * ((k * 37) % 101) as f64 / 100.0);
    }
    let at = |k: usize| pool[k % pool.len()];
    let big = 3 * 256;
    let centres: Vec<f64> = (0..big).map(at).collect();
    let volumes: Vec<f64> = (0..big)
        .map(|k| at(k + 7).abs() * 0.01 + if k % 5 == 0 { -1.0 } else { 0.0 })
        .collect();
    let lo: Vec<f64> = (0..big).map(|k| centres[k] - 0.1).collect();
    let hi: Vec<f64> = (0..big).map(|k| centres[k] + 0.1 * at(k + 3)).collect();
    let velocity: Vec<f64> = (0..big).map(|k| 30.0 * at(k + 11)).collect();
    let density: Vec<f64> = (0..big).map(|k| 1.2 + at(k + 13)).collect();
    let mut source = vec![0.0; big];
    let mut implicit = vec![0.0; big];
    let ptr = |v: &Vec<f64>, null: bool| if null { std::ptr::null() } else { v.as_ptr() };
    for call in input.calls.iter().take(64) {
        // SAFETY: every array holds at least 3 × 255 values, more than any n passed.
        let status = unsafe {
            match *call {
                Call::SetCells { n, null } => {
                    vbm_model_set_cells(m, n as usize, ptr(&centres, null), volumes.as_ptr())
                }
                Call::SetBoxes { n, null } => {
                    vbm_model_set_cell_boxes(m, n as usize, ptr(&lo, null), hi.as_ptr())
                }
                Call::Compute {
                    n,
                    null,
                    implicit: want,
                    density: rho,
                } => {
                    let d = if rho {
                        density.as_ptr()
                    } else {
                        std::ptr::null()
                    };
                    let imp = if want {
                        implicit.as_mut_ptr()
                    } else {
                        std::ptr::null_mut()
                    };
                    let s = vbm_model_compute_sources(
                        m,
                        n as usize,
                        ptr(&velocity, null),
                        d,
                        source.as_mut_ptr(),
                        imp,
                    );
                    if s == VBM_OK {
                        let n = n as usize;
                        assert!(source[..3 * n].iter().all(|v| v.is_finite()));
                        if want {
                            assert!(implicit[..n].iter().all(|a| a.is_finite() && *a <= 0.0));
                        }
                    }
                    s
                }
                Call::Pose {
                    rotor,
                    centre,
                    pitch,
                    bank,
                } => vbm_model_set_rotor_pose(m, rotor as usize % 2, centre.as_ptr(), pitch, bank),
                Call::State { rotor } => {
                    let mut state = std::mem::MaybeUninit::<vbm_rotor_state>::zeroed();
                    vbm_model_rotor_state(m, rotor as usize % 2, state.as_mut_ptr())
                }
            }
        };
        documented(status);
    }
    // SAFETY: the handle came from create and is destroyed once.
    unsafe { vbm_model_destroy(m) };
}
