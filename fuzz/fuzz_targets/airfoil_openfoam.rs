//! OpenFoam airfoil files (see airfoil_common.rs).
#![no_main]
include!("airfoil_common.rs");

libfuzzer_sys::fuzz_target!(|data: &[u8]| check(data, Format::OpenFoam));
