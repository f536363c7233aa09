//! Any text as a configuration: an error with a message, or a configuration; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    if let Err(e) = vbm::config::Config::parse(text, "<fuzz>") {
        assert!(!e.to_string().is_empty());
    }
});
