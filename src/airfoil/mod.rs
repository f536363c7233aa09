//! Airfoil section data: tables of Cl, Cd, Cm over α × Mach × Re, file formats, post-stall
//! extension and a summary of the physical figures of a table.

mod coefficient;
pub mod compressibility;
pub mod format;
mod grid;
pub mod post_stall;
mod summary;
mod table;

pub use coefficient::{describe_point, wrap_degrees, Clamped, CoefficientTable, Curve, CurveView};
pub use summary::{summarize, CurveSummary};
pub use table::{Airfoil, ClampCounts, FlowSlopes, Provenance, SectionCoefficients, TableOrigin};
