//! How a rotor's forces and velocities meet the host's cells, as configured (the stencils
//! built from it are [`crate::disk::stencil`]).

pub use crate::config::VelocityAt;
use crate::util::math::Real;

/// A rotor's coupling to the host flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    /// Half-width W of the spreading kernel along the normal, in disk-cell sizes (0: each
    /// force stays in its disk cell).
    pub spread_cells: Real,
    /// Where the blade elements read the velocity.
    pub velocity: VelocityAt,
}

impl Coupling {
    /// True if every disk cell reads and loads only itself.
    pub fn is_cell_only(&self) -> bool {
        self.spread_cells == 0.0 && self.velocity == VelocityAt::Cell
    }
}
