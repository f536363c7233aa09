//! An actuator line as configured (`docs/theory/actuator-line.md`): how many elements each
//! blade has, the width of the force kernel and whether the tip-loss model applies. The
//! elements' placement and kernel are [`crate::physics::actuator_line`].

use crate::config::{LineConfig, LineCorrection, LineVelocity};
use crate::util::math::Real;

/// A rotor's actuator-line settings.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSettings {
    /// Elements per blade, of equal span.
    pub points: usize,
    /// Width ε of the Gaussian force kernel \[m]; `None`: twice the mean size of the cells
    /// the disk passes through.
    pub epsilon: Option<Real>,
    /// Where the elements read the velocity.
    pub velocity: LineVelocity,
    /// Apply the rotor's tip-loss model to the elements.
    pub tip_loss: bool,
    /// The filtered lifting-line correction's relaxation from step to step, if it applies.
    pub correction: Option<Real>,
}

impl LineSettings {
    /// The settings of a (checked) configuration.
    pub(crate) fn from_config(config: &LineConfig) -> Self {
        LineSettings {
            points: config.points,
            epsilon: config.epsilon,
            velocity: config.velocity,
            tip_loss: config.tip_loss,
            correction: (config.correction == LineCorrection::Filtered)
                .then_some(config.correction_relaxation),
        }
    }

    /// The width \[m] of the Gaussian an element reads the velocity with, for a force kernel
    /// of width `epsilon` \[m] among cells of mean size `cell_size` \[m].
    pub fn velocity_width(&self, epsilon: Real, cell_size: Real) -> Real {
        match self.velocity {
            LineVelocity::Cell => (0.5 * cell_size).min(epsilon),
            LineVelocity::Kernel => epsilon,
        }
    }

    /// Element `j`'s span station r \[m] (its middle) and span dr \[m] on the loaded span from
    /// `root` to `tip` \[m]: equal spans.
    #[inline]
    pub fn element(&self, j: usize, (root, tip): (Real, Real)) -> (Real, Real) {
        let span = (tip - root) / self.points as Real;
        (root + (j as Real + 0.5) * span, span)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_elements_tile_the_loaded_span_in_equal_parts() {
        let line = LineSettings {
            points: 4,
            epsilon: None,
            velocity: LineVelocity::Cell,
            tip_loss: false,
            correction: None,
        };
        let elements: Vec<_> = (0..4).map(|j| line.element(j, (0.2, 1.0))).collect();
        assert_eq!(elements[0], (0.30000000000000004, 0.2));
        assert!((elements[3].0 - 0.9).abs() < 1e-15);
        let total: Real = elements.iter().map(|e| e.1).sum();
        assert!((total - 0.8).abs() < 1e-15);
    }
}
