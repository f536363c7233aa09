//! vbm's case runner, on top of the `vbm` library's public API: case files (a configuration
//! with `flow` and `output` sections), runs on the built-in flow solver (a host of the rotors
//! as a C program would be) or a built-in inflow model, grid studies, and their CSV, JSON and
//! VTK outputs. The `vbm` program and the Python package both run cases through it; what they
//! show beyond the files (a progress bar, PNG plots) they hand in as a [`Report`].

pub mod case_file;
pub mod checkpoint;
pub mod convergence;
pub mod describe;
pub mod error;
pub mod flow;
pub mod grid_study;
pub mod output_set;
mod outputs;
pub mod report;
pub mod runner;
mod summary;
pub mod sweep;
mod time_history;
pub mod vtk;

pub use case_file::Case;
pub use describe::describe;
pub use error::{Error, Result};
pub use report::{Interrupt, Plotter, Progress, Report, Series, TiltMarker};
pub use runner::{output_dir, restart_case, run, run_case, RotorSummary, RunSummary, TrimSummary};
pub use summary::RunStatus;
