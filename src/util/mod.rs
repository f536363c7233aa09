//! The bottom layer: the math types, the error vocabulary, files written whole, line lookup
//! in JSON text and the memory check. Everything else builds on these; they use nothing of vbm's.

pub mod error;
pub mod files;
pub(crate) mod json_line;
pub mod math;
pub mod memory;
