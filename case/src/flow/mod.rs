//! The built-in flow solver (`docs/theory/flow-solver.md`): a rectilinear grid and an incompressible steady solver
//! that hosts the rotors through the same public model API a C host uses.

pub mod coupled;
pub mod grid;
pub mod poisson;
pub mod solver;
pub mod sum;

pub use coupled::{largest_tip_radius, solver_grid, ConvergenceRecord, Coupled, Outcome};
pub use grid::{Axis, Grid};
pub use solver::{CellForcing, FlowSettings, FlowSolver, Side, StepResidual};
