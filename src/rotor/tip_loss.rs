//! Tip- and root-loss factors F (`docs/theory/tip-loss.md`) that multiply a blade section's Cl (and Cd on request).

use std::f64::consts::FRAC_2_PI;

use crate::util::math::Real;

/// Smallest |sin φ| used in the Prandtl exponent, so that F → 1 as φ → 0 without dividing by 0.
const MIN_SIN_PHI: Real = 1e-12;

/// The tip-loss model of a rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TipLoss {
    /// F = 1.
    None,
    /// F = 1 for r/R ≤ B, F = 1 − ((r/R − B)/(1 − B))² beyond; `limit` is B.
    Quadratic {
        /// The limit B, 0 < B < 1.
        limit: Real,
    },
    /// Modified Prandtl: F = (2/π) arccos(exp(−f)), f = C·N_b·(R − r)/(2 r |sin φ|), with the
    /// tuning coefficient C = `tuning` ≥ 1 (1 is classical Prandtl).
    Prandtl {
        /// The tuning coefficient C ≥ 1.
        tuning: Real,
    },
}

impl TipLoss {
    /// The factor F at radius `r` \[m] of a rotor of tip radius `tip` \[m] with `blades` blades,
    /// where the inflow angle φ has |sin φ| = `sin_phi` (the caller has it as U_P/U). In [0, 1].
    #[inline]
    pub fn factor(&self, r: Real, tip: Real, blades: u32, sin_phi: Real) -> Real {
        match *self {
            TipLoss::None => 1.0,
            TipLoss::Quadratic { limit } => {
                let x = r / tip;
                if x <= limit {
                    1.0
                } else {
                    let s = (x - limit) / (1.0 - limit);
                    (1.0 - s * s).max(0.0)
                }
            }
            TipLoss::Prandtl { tuning } => {
                let f = tuning * blades as Real * (tip - r).max(0.0)
                    / (2.0 * r * sin_phi.abs().max(MIN_SIN_PHI));
                prandtl(f)
            }
        }
    }

    /// True if the factor depends only on the radius (it can be computed once per cell).
    pub fn is_radial_only(&self) -> bool {
        !matches!(self, TipLoss::Prandtl { .. })
    }
}

/// Root loss of the Prandtl form about the root radius r₀:
/// F = (2/π) arccos(exp(−f)), f = C·N_b·(r − r₀)/(2 r₀ |sin φ|) (1 where r₀ = 0), with
/// |sin φ| = `sin_phi`.
#[inline]
pub fn root_loss_factor(r: Real, root: Real, blades: u32, tuning: Real, sin_phi: Real) -> Real {
    if root <= 0.0 {
        return 1.0;
    }
    let f = tuning * blades as Real * (r - root).max(0.0)
        / (2.0 * root * sin_phi.abs().max(MIN_SIN_PHI));
    prandtl(f)
}

/// (2/π) arccos(e^(−f)). Where x = e^(−f) < 10⁻³ (most of an inboard span), as
/// 1 − (2/π) arcsin x from the series x + x³/6 + 3x⁵/40 + 5x⁷/112, within 0.03 x⁹ < 10⁻²⁸ of
/// it, which saves the arccos.
#[inline]
fn prandtl(f: Real) -> Real {
    let x = (-f).exp().clamp(0.0, 1.0);
    if x < 1e-3 {
        let z = x * x;
        let arcsin = x * (1.0 + z * (1.0 / 6.0 + z * (3.0 / 40.0 + z * (5.0 / 112.0))));
        return 1.0 - FRAC_2_PI * arcsin;
    }
    FRAC_2_PI * x.acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prandtl_factor_is_two_over_pi_arccos_of_e_to_the_minus_f() {
        // Across the switch to the series at e^(−f) = 10⁻³ (f ≈ 6.9) and far beyond it.
        for k in 0..=2000 {
            let f = 0.01 * k as Real;
            let direct = FRAC_2_PI * (-f).exp().acos();
            let got = prandtl(f);
            assert!((got - direct).abs() <= 2.3e-16, "f {f}: {got} vs {direct}");
        }
        assert_eq!(prandtl(0.0), 0.0);
        assert_eq!(prandtl(800.0), 1.0);
    }
}
