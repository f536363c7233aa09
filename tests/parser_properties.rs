//! Property tests on the input parsers (airfoil formats and the configuration), run in CI
//! beside the fuzz regression inputs: random tables survive the writers and readers, and
//! random damage to valid files gives an error naming the file and a line inside it — or a
//! table whose lookups are finite — never a panic.

mod common;

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use vbm::airfoil::format::{self, c81, own, Format};
use vbm::airfoil::{Airfoil, Curve, Provenance};
use vbm::config::Config;
use vbm::Error;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/airfoils")
        .join(name)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// An α grid [deg] on a 0.25° lattice (every node fits a 7-character C81 field exactly),
/// strictly increasing, 2 to 40 nodes inside ±180°.
fn alpha_grid() -> impl Strategy<Value = Vec<f64>> {
    (-720i32..0, prop::collection::vec(1i32..80, 1..40)).prop_map(|(start, steps)| {
        let mut quarters = vec![start];
        for s in steps {
            let next = quarters.last().unwrap() + s;
            if next > 720 {
                break;
            }
            quarters.push(next);
        }
        quarters.into_iter().map(|q| f64::from(q) * 0.25).collect()
    })
}

/// Curves of one coefficient at 1–3 Mach numbers, each with its own α grid; values are
/// multiples of 1e-4 inside `range` (exact in 7 characters).
fn curves(range: std::ops::Range<i32>) -> impl Strategy<Value = Vec<Curve>> {
    let mach = prop::sample::subsequence(vec![0.0, 0.3, 0.5, 0.7], 1..=3);
    mach.prop_flat_map(move |machs| {
        let per_mach: Vec<_> = machs
            .into_iter()
            .map(|m| {
                let range = range.clone();
                alpha_grid().prop_flat_map(move |alpha| {
                    let n = alpha.len();
                    prop::collection::vec(range.clone(), n).prop_map(move |v| Curve {
                        reynolds: None,
                        mach: Some(m),
                        alpha_deg: alpha.clone(),
                        value: v.into_iter().map(|x| f64::from(x) * 1e-4).collect(),
                    })
                })
            })
            .collect();
        per_mach
    })
}

/// A random table: Cl, positive Cd, and Cm (empty half of the time).
fn table() -> impl Strategy<Value = Airfoil> {
    (
        curves(-30_000..30_000),
        curves(1..20_000),
        prop::option::of(curves(-3_000..3_000)),
        "[A-Za-z0-9 _-]{1,20}",
    )
        .prop_map(|(cl, cd, cm, name)| {
            Airfoil::new(
                name.trim(),
                cl,
                cd,
                cm.unwrap_or_default(),
                Provenance::default(),
            )
            .unwrap()
        })
}

/// One kind of damage to a text.
#[derive(Clone, Debug)]
enum Damage {
    /// Remove line `0` (modulo the line count).
    DeleteLine(usize),
    /// Repeat line `0`.
    DuplicateLine(usize),
    /// Replace `1` bytes at `0` (modulo the length) by a token.
    Replace(usize, usize, String),
    /// Keep only the first `0` bytes (modulo the length).
    Truncate(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    let token = prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("1e400".to_string()),
        Just("99999999999".to_string()),
        Just("\n".to_string()),
        Just("\"\"".to_string()),
        Just("{".to_string()),
        Just("]".to_string()),
        "[-+0-9.eE ,:\n]{0,8}",
        "[a-z_\"]{1,6}",
    ];
    prop_oneof![
        any::<usize>().prop_map(Damage::DeleteLine),
        any::<usize>().prop_map(Damage::DuplicateLine),
        (any::<usize>(), 0usize..12, token).prop_map(|(at, n, t)| Damage::Replace(at, n, t)),
        any::<usize>().prop_map(Damage::Truncate),
    ]
}

/// The nearest character boundary at or below `at`.
fn boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(text: &str, damage: &Damage) -> String {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    match damage {
        Damage::DeleteLine(i) => {
            let i = i % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != i)
                .map(|(_, l)| *l)
                .collect()
        }
        Damage::DuplicateLine(i) => {
            let i = i % lines.len();
            let mut out: Vec<&str> = lines.clone();
            out.insert(i, lines[i]);
            out.concat()
        }
        Damage::Replace(at, n, token) => {
            let start = boundary(text, at % text.len());
            let end = boundary(text, (start + n).min(text.len()));
            format!("{}{token}{}", &text[..start], &text[end..])
        }
        Damage::Truncate(at) => text[..boundary(text, at % text.len())].to_string(),
    }
}

/// The promise every reader keeps: an error that names the file (and, for a parse error, a
/// line that exists or the one after the last), or a table whose lookups are finite for
/// any finite (α, Re, M), including ones far outside the table.
fn assert_error_or_usable(text: &str, path: &Path, format: Format) -> Result<(), TestCaseError> {
    let name = path.display().to_string();
    match format::parse(text, path, format) {
        Err(e) => {
            let message = e.to_string();
            prop_assert!(message.starts_with(&name), "{message}");
            if let Error::Parse { line, .. } = e {
                let lines = text.lines().count();
                prop_assert!(
                    (1..=lines + 1).contains(&line),
                    "line {line} of {lines}: {message}"
                );
            }
        }
        Ok(airfoil) => {
            for alpha in [-1e4, -180.0, -95.0, -12.5, 0.0, 3.3, 45.0, 180.0, 7e5] {
                for (re, mach) in [(0.0, 0.0), (2e5, 0.3), (1e9, 1.5), (-5.0, -0.1)] {
                    let c = airfoil.lookup_deg(alpha, re, mach);
                    let cm = airfoil.cm_deg(alpha, re, mach).0;
                    prop_assert!(
                        c.cl.is_finite() && c.cd.is_finite() && cm.is_finite(),
                        "α {alpha}, Re {re}, M {mach}: {c:?}, Cm {cm}"
                    );
                }
            }
        }
    }
    Ok(())
}

/// A valid file of every format the readers take.
fn valid_files() -> Vec<(PathBuf, Format)> {
    vec![
        (fixture("sample.c81"), Format::C81),
        (fixture("sample.dat"), Format::FluentDat),
        (fixture("sample_xfoil66.pol"), Format::Xfoil),
        (fixture("sample_openfoam"), Format::OpenFoam),
        (
            Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json"),
            Format::Vbm,
        ),
    ]
}

proptest! {
    #![proptest_config(common::properties(64))]

    /// vbm's own format keeps every node and value bit for bit, and writing is stable.
    #[test]
    fn own_format_round_trip_is_exact(a in table()) {
        let text = own::write(&a);
        let b = own::read(&text, Path::new("t.json")).unwrap();
        prop_assert_eq!(a.to_curves(), b.to_curves());
        prop_assert_eq!(a.name(), b.name());
        prop_assert_eq!(own::write(&b), text);
    }

    /// C81 samples each coefficient on the union of its α grids and Mach numbers; values on a
    /// 1e-4 lattice fit the 7-character fields, so the table read back equals the original at
    /// every written node, and a second write gives the same text.
    #[test]
    fn c81_round_trip_keeps_every_node(a in table()) {
        let text = c81::write(&a, &c81::WriteOptions::default()).unwrap();
        let b = c81::read(&text, Path::new("t.c81")).unwrap();
        prop_assert_eq!(&c81::write(&b, &c81::WriteOptions::default()).unwrap(), &text);
        let pairs = [(a.cl(), b.cl())].into_iter()
            .chain([(a.cd(), b.cd())])
            .chain(a.cm().zip(b.cm()));
        for (original, back) in pairs {
            for curve in back.curves() {
                let mach = curve.mach.unwrap_or(0.0);
                for (alpha, value) in curve.alpha_deg.iter().zip(curve.value) {
                    let expected = original.lookup(*alpha, mach, 0.0).0;
                    prop_assert!((value - expected).abs() < 5.1e-5,
                        "M {mach}, α {alpha}: read {value}, table {expected}");
                }
            }
        }
    }

    /// Damage to a valid file of any format: an error naming the file and a line, or a
    /// table that gives finite coefficients everywhere.
    #[test]
    fn damaged_airfoil_files_give_errors_or_usable_tables(
        which in 0usize..5,
        damages in prop::collection::vec(damage(), 1..4),
    ) {
        let (path, format) = &valid_files()[which];
        let mut text = read(path);
        for d in &damages {
            if text.is_empty() { break; }
            text = apply(&text, d);
        }
        assert_error_or_usable(&text, path, *format)?;
    }

    /// The same promise for files vbm wrote itself from random tables.
    #[test]
    fn damaged_written_tables_give_errors_or_usable_tables(
        a in table(),
        as_c81 in any::<bool>(),
        damages in prop::collection::vec(damage(), 1..3),
    ) {
        let (mut text, format, path) = if as_c81 {
            (c81::write(&a, &c81::WriteOptions::default()).unwrap(), Format::C81, "w.c81")
        } else {
            (own::write(&a), Format::Vbm, "w.json")
        };
        for d in &damages {
            if text.is_empty() { break; }
            text = apply(&text, d);
        }
        assert_error_or_usable(&text, Path::new(path), format)?;
    }
}

/// Every object key of a JSON document with its path, skipping the free-form maps whose
/// keys are names chosen by the user (airfoil names).
fn struct_keys(value: &serde_json::Value, path: &str, out: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, child) in map {
                let child_path = format!("{path}.{key}");
                out.push((path.to_string(), key.clone()));
                // Airfoil names are free; `flow` and `output` are the program's sections, which
                // the library accepts unread (`vbm_cli::case_file` checks their keys).
                if !matches!(key.as_str(), "airfoils" | "flow" | "output") {
                    struct_keys(child, &child_path, out);
                }
            }
        }
        serde_json::Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                struct_keys(item, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

fn rename_key(value: &mut serde_json::Value, path: &[&str], key: &str, new_key: &str) {
    let mut node = value;
    for step in path {
        node = match step.parse::<usize>() {
            Ok(i) => &mut node[i],
            Err(_) => &mut node[*step],
        };
    }
    let map = node.as_object_mut().unwrap();
    let child = map.remove(key).unwrap();
    map.insert(new_key.to_string(), child);
}

fn example(name: &str) -> String {
    read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
}

proptest! {
    #![proptest_config(common::properties(64))]

    /// A misspelt key anywhere in a valid configuration is refused, and the message names
    /// the misspelt key (so the user finds it) — wherever it sits.
    #[test]
    fn a_misspelt_key_anywhere_is_named(
        which in 0usize..4,
        pick in any::<prop::sample::Index>(),
        suffix in "[a-z]{1,3}",
    ) {
        let file = ["hover.json", "forward_flight.json", "tiltrotor.json", "host_rotor.json"][which];
        let mut value: serde_json::Value = serde_json::from_str(&example(file)).unwrap();
        let mut keys = Vec::new();
        struct_keys(&value, "", &mut keys);
        let (parent, key) = pick.get(&keys).clone();
        let new_key = format!("{key}{suffix}");
        let steps: Vec<&str> = parent
            .split(['.', '[', ']'])
            .filter(|s| !s.is_empty())
            .collect();
        rename_key(&mut value, &steps, &key, &new_key);
        let text = serde_json::to_string_pretty(&value).unwrap();
        let error = Config::parse(&text, file).unwrap_err().to_string();
        prop_assert!(error.starts_with(file), "{error}");
        prop_assert!(error.contains(&new_key) || error.contains(&format!("`{key}`")),
            "{parent}.{key} → {new_key}: {error}");
    }

    /// Damage to a valid configuration's text: an error naming the file, never a panic.
    #[test]
    fn damaged_configurations_give_errors_naming_the_file(
        which in 0usize..4,
        damages in prop::collection::vec(damage(), 1..4),
    ) {
        let file = ["hover.json", "forward_flight.json", "tiltrotor.json", "host_rotor.json"][which];
        let mut text = example(file);
        for d in &damages {
            if text.is_empty() { break; }
            text = apply(&text, d);
        }
        if let Err(e) = Config::parse(&text, file) {
            let message = e.to_string();
            prop_assert!(message.starts_with(file), "{message}");
        }
    }
}
