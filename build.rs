//! Gives the shared library the soname `libvbm.so.<major>`, so that a host records the ABI it
//! was linked against and a library of another major version is never loaded in its place.
//! The link `target/<profile>/libvbm.so.<major>` → `libvbm.so` is made beside the build output,
//! so that hosts linked in the tree (the tests, the examples) find it at run time.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux") {
        return;
    }
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").expect("set by cargo");
    let soname = format!("libvbm.so.{major}");
    println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,{soname}");
    // OUT_DIR is target/<profile>/build/vbm-<hash>/out.
    let out_dir = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("set by cargo"));
    if let Some(profile_dir) = out_dir.ancestors().nth(3) {
        link_soname(&profile_dir.join(&soname));
    }
}

#[cfg(unix)]
fn link_soname(link: &std::path::Path) {
    if std::fs::symlink_metadata(link).is_err() {
        // A failure only means that in-tree hosts need the link made by hand.
        let _ = std::os::unix::fs::symlink("libvbm.so", link);
    }
}

#[cfg(not(unix))]
fn link_soname(_: &std::path::Path) {}
