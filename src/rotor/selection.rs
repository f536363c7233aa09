//! How a rotor selects its host cells: a slab, a list, a floating disk, or cells the host names.

use crate::config::CoveragePolicy;
use crate::util::math::Real;

/// How a rotor selects its cells.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// Cells whose centre lies in the slab |h| ≤ thickness/2, root ≤ r ≤ tip; the policy for
    /// a slab whose cells do not represent the annulus.
    Slab(CoveragePolicy),
    /// The listed cells (those inside root ≤ r ≤ tip and the slab carry load), with the
    /// coverage policy.
    List(Vec<usize>, CoveragePolicy),
    /// The cells the disk surface cuts, with the exact disk area inside each.
    Floating(CoveragePolicy),
    /// Cells named by the host with the disk area \[m²] each stands for (ascending cell
    /// indices, no repeats; see `Model::set_rotor_cells`).
    Named {
        /// Host cell indices.
        cells: Vec<usize>,
        /// Disk area ΔS of each \[m²].
        areas: Vec<Real>,
    },
}

impl Selection {
    /// True for a floating disk (its cells are found from the cells' geometry).
    pub fn is_floating(&self) -> bool {
        matches!(self, Selection::Floating(_))
    }
}
