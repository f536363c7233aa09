//! The `vbm` program's parts, on top of the `vbm` library's public API: standalone cases
//! (`vbm run`, `vbm check`), the built-in flow solver hosting the rotors as a C host would,
//! PNG plots, VTK output and the performance report (`vbm bench`).

pub mod benchmark;
pub mod case;
pub mod case_file;
pub mod convergence;
pub mod error;
pub mod flow;
pub mod grid_study;
pub mod plot;
pub mod vtk;

pub use error::{Error, Result};
