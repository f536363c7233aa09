//! The `vbm` program's own parts, on top of the case runner (`vbm-case`) and the library's
//! public API: PNG plots, the terminal progress bar, clean stops on a signal and the performance report
//! (`vbm bench`).

pub mod benchmark;
pub mod png;
pub mod stop;
pub mod terminal;

pub use vbm_case::{Error, Result};
