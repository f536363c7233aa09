//! vbm — an open virtual blade model for finite-volume CFD.
//!
//! A host solver hands vbm the velocity in its cells; vbm returns the time-averaged momentum
//! source of every rotor from blade-element theory with real airfoil tables. This crate is
//! organised one concept per module; see `README.md` and the design in `SPEC.md`.
//!
//! - [`capi`]: the C ABI (the only module with `unsafe` code).
//! - [`config`]: the JSON configuration (strict; every problem reported with its path).
//! - [`frames`]: disk frames (pitch/bank or normal, rotation sense, azimuth).
//! - [`blade`]: blade stations, pitch and flapping angles.
//! - [`flap`]: blade motion: flapping models, the flap equation's balance, hub moments.
//! - [`flap_dynamics`]: the flap equations in time (multi-blade coordinates, SDIRK2).
//! - [`airfoil`]: section data (Cl, Cd, Cm over α × Mach × Re), file formats, post-stall model.
//! - [`tip_loss`]: tip- and root-loss factors.
//! - [`locate`]: floating-disk cell location (BVH, exact disk area per cut cell).
//! - [`rotor`]: a rotor as configured (immutable).
//! - [`disk`]: a rotor's located disk: frame at the current pose, disk cells and their geometry.
//! - `evaluation`: what a rotor's evaluations leave (pitch, per-cell results, loads, trim).
//! - [`sources`]: the blade-element source of one disk cell.
//! - [`loads`]: rotor loads and coefficients.
//! - [`trim`]: trim of collective and cyclic to target coefficients.
//! - [`model`]: rotors + host cells + per-call evaluation.
//! - [`inflow`]: built-in inflow models and the standalone runner.
//! - [`output`]: CSV output of disk loading and trim history.
//! - [`memory`]: what a request needs against the memory the machine has.
//!
//! The `vbm` program (case runner, built-in flow solver, plots, VTK, benchmarks) is the
//! `vbm-cli` package in `cli/`, built on this crate's public API only.
#![deny(unsafe_code)]
#![deny(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod airfoil;
pub mod blade;
pub mod capi;
pub mod config;
pub mod coupling;
pub mod disk;
pub mod error;
mod evaluation;
pub mod flap;
pub mod flap_dynamics;
pub mod frames;
pub mod inflow;
pub mod json_line;
pub mod loads;
pub mod locate;
pub mod math;
pub mod memory;
pub mod model;
pub mod output;
pub mod rotor;
pub mod sources;
pub mod tip_loss;
pub mod trim;

pub use error::{Error, Result};
pub use model::{Model, RotorState};
