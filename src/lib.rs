//! vbm — an open virtual blade model for finite-volume CFD.
//!
//! A host solver hands vbm the velocity in its cells; vbm returns the time-averaged momentum
//! source of every rotor from blade-element theory with real airfoil tables. This crate is
//! organised one concept per module; see `README.md` and the design in `SPEC.md`.
//!
//! - [`airfoil`]: section data (Cl, Cd, Cm over α × Mach × Re), file formats, post-stall model.
#![deny(unsafe_code)]

pub mod airfoil;
pub mod error;
pub mod json_line;

pub use error::{Error, Result};
