//! The fuzz corpora as regression inputs (CI runs these, not the fuzzer): every committed
//! input of every target in `fuzz/corpus/` goes through the target's own checks — the same
//! source files, included from `fuzz/fuzz_targets/` — on the stable toolchain.

use std::path::{Path, PathBuf};

use arbitrary::{Arbitrary, Unstructured};
use vbm::airfoil::format::Format;

#[allow(dead_code)]
#[path = "../fuzz/fuzz_targets/airfoil_common.rs"]
mod airfoil_common;

#[allow(dead_code)]
#[path = "../fuzz/fuzz_targets/c_api_driver.rs"]
mod c_api_driver;

/// The inputs of one target's corpus, sorted by name.
fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .collect();
    files.sort();
    assert!(
        files.len() >= 50,
        "{}: only {} inputs; the committed corpus is missing",
        dir.display(),
        files.len()
    );
    files
        .into_iter()
        .map(|path| {
            let data = std::fs::read(&path).unwrap();
            (path, data)
        })
        .collect()
}

fn replay_airfoil(target: &str, format: Format) {
    for (path, data) in corpus(target) {
        let outcome = std::panic::catch_unwind(|| airfoil_common::check(&data, format));
        assert!(outcome.is_ok(), "{} failed its check", path.display());
    }
}

#[test]
fn airfoil_vbm_corpus() {
    replay_airfoil("airfoil_vbm", Format::Vbm);
}

#[test]
fn airfoil_c81_corpus() {
    replay_airfoil("airfoil_c81", Format::C81);
}

#[test]
fn airfoil_xfoil_corpus() {
    replay_airfoil("airfoil_xfoil", Format::Xfoil);
}

#[test]
fn airfoil_dat_corpus() {
    replay_airfoil("airfoil_dat", Format::FluentDat);
}

#[test]
fn airfoil_openfoam_corpus() {
    replay_airfoil("airfoil_openfoam", Format::OpenFoam);
}

/// As the `config_json` target: any text is a configuration or an error with a message.
#[test]
fn config_json_corpus() {
    for (path, data) in corpus("config_json") {
        let Ok(text) = std::str::from_utf8(&data) else {
            continue;
        };
        if let Err(e) = vbm::config::Config::parse(text, "<fuzz>") {
            assert!(!e.to_string().is_empty(), "{}", path.display());
        }
    }
}

/// As the `c_api` target: the bytes decoded into a call sequence exactly as libFuzzer's
/// `fuzz_target!` decodes them, then driven through the C API.
#[test]
fn c_api_corpus() {
    for (path, data) in corpus("c_api") {
        let Ok(input) = c_api_driver::Input::arbitrary_take_rest(Unstructured::new(&data)) else {
            continue;
        };
        let outcome = std::panic::catch_unwind(|| c_api_driver::drive(&input));
        assert!(outcome.is_ok(), "{} failed: {input:?}", path.display());
    }
}
