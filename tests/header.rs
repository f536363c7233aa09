//! include/vbm.h is what cbindgen generates from src/capi/mod.rs (CI fails when it drifts), and its
//! version macros match Cargo.toml. Regenerate with `VBM_BLESS=1 cargo test --test header`.

use std::path::Path;

#[test]
fn header_is_current_and_versions_match() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_src(root.join("src/capi/mod.rs"))
        .with_config(config)
        .generate()
        .expect("cbindgen parses src/capi/mod.rs")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = root.join("include/vbm.h");
    if std::env::var_os("VBM_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(committed == generated, "include/vbm.h differs from what cbindgen generates: run `VBM_BLESS=1 cargo test --test header` and commit it");
    let version = env!("CARGO_PKG_VERSION");
    let parts: Vec<&str> = version.split('.').collect();
    for (name, value) in ["MAJOR", "MINOR", "PATCH"].iter().zip(&parts) {
        assert!(
            committed.contains(&format!("#define VBM_VERSION_{name} {value}\n")),
            "VBM_VERSION_{name} is not {value}: update cbindgen.toml"
        );
    }
    assert!(committed.contains(&format!("#define VBM_VERSION_STRING \"{version}\"")));
    let pc = std::fs::read_to_string(root.join("packaging/vbm.pc.in")).unwrap();
    assert!(
        pc.contains(&format!("Version: {version}\n")),
        "packaging/vbm.pc.in has another version than {version}"
    );
}

/// The Fortran module binds every function of the C header, by its exact C name.
#[test]
fn fortran_module_binds_every_c_function() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(root.join("include/vbm.h")).unwrap();
    let module = std::fs::read_to_string(root.join("include/vbm.f90")).unwrap();
    // Every `vbm_name(` in a declaration (not in a comment).
    let mut functions: Vec<&str> = header
        .lines()
        .filter(|line| !line.trim_start().starts_with("//"))
        .flat_map(|line| line.match_indices("vbm_").map(move |(at, _)| &line[at..]))
        .filter_map(|rest| {
            let end = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))?;
            rest[end..].starts_with('(').then(|| &rest[..end])
        })
        .collect();
    functions.sort_unstable();
    functions.dedup();
    assert!(functions.len() >= 15, "{functions:?}");
    for name in functions {
        assert!(
            module.contains(&format!("bind(c, name=\"{name}\")")),
            "include/vbm.f90 has no binding for {name}"
        );
    }
}
