//! The C API driven by random calls (see c_api_driver.rs).
#![no_main]
include!("c_api_driver.rs");

libfuzzer_sys::fuzz_target!(|input: Input| drive(&input));
