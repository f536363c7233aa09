//! vbm — an open virtual blade model for finite-volume CFD.
//!
//! A host solver hands vbm the velocity in its cells; vbm returns the time-averaged momentum
//! source of every rotor from blade-element theory with real airfoil tables. The theory and
//! its conventions are in `docs/theory/`; the call order in `docs/integration/`.
//!
//! The library is a stack of layers; each uses only itself and the layers below it (a test,
//! `tests/layers.rs`, fails on an upward use):
//!
//! | layer | what it holds |
//! | --- | --- |
//! | [`util`] | math types, the error vocabulary, JSON line lookup, the memory check |
//! | [`airfoil`] | section data (Cl, Cd, Cm over α × Mach × Re), file formats, post-stall |
//! | [`geometry`] | disk frames; host cell shapes and the exact cut of a disk through them |
//! | [`config`] | the JSON configuration (strict; every problem with its path and line) |
//! | [`rotor`] | a rotor as configured: blade, tip loss, flapping, coupling, selection, trim settings |
//! | [`disk`] | a rotor's located disk: disk cells, coverage, coupling stencils |
//! | [`physics`] | blade element, loads, flap balance and dynamics, trim controller |
//! | [`model`] | [`Model`]: rotors + host cells + the per-call pipeline; CSV output |
//! | [`standalone`] | built-in inflow models: a host of [`Model`] |
//! | [`capi`] | the C ABI (the only module with `unsafe` code) |
//!
//! The `vbm` program and the case runner (built-in flow solver, VTK) are the packages
//! `vbm-cli` and `vbm-case`, built on this crate's public API only.
#![deny(unsafe_code)]
#![deny(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod util;

pub mod airfoil;
pub mod geometry;

pub mod config;

pub mod rotor;

pub mod disk;

pub mod physics;

pub mod model;

pub mod standalone;

pub mod capi;

pub use model::{Model, Reducer, RotorState};
pub use util::error::{Error, ErrorKind, Result};
pub use util::math;
