//! Compressibility corrections of the lift of tables measured at one Mach number
//! (`docs/theory/airfoil-data.md` eqs. 3–4): opt-in, for tables without a Mach axis (tables with one already carry it).

use serde::Deserialize;

/// Largest Mach number a correction is evaluated at (β = √(1 − M²) ≥ 0.31): beyond it the
/// linear theory is meaningless and the factor is held.
pub const MAX_CORRECTED_MACH: f64 = 0.95;

/// How a single-Mach table's Cl is corrected for the local Mach number M.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Compressibility {
    /// No correction.
    #[default]
    None,
    /// Prandtl–Glauert: Cl / β, β = √(1 − M²).
    PrandtlGlauert,
    /// Kármán–Tsien: Cl / (β + M²/(1 + β) · Cl/2).
    KarmanTsien,
}

impl Compressibility {
    /// The corrected lift coefficient of `cl` (the table's, incompressible) at Mach `mach`.
    #[inline]
    pub fn correct(self, cl: f64, mach: f64) -> f64 {
        let m = mach.clamp(0.0, MAX_CORRECTED_MACH);
        let beta = (1.0 - m * m).sqrt();
        match self {
            Compressibility::None => cl,
            Compressibility::PrandtlGlauert => cl / beta,
            Compressibility::KarmanTsien => {
                let denominator = beta + m * m / (1.0 + beta) * 0.5 * cl;
                // Large negative Cl at high Mach would flip the sign: keep Prandtl–Glauert there.
                if denominator > 0.5 * beta {
                    cl / denominator
                } else {
                    cl / beta
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corrections_have_their_closed_forms() {
        let beta = 0.75f64.sqrt();
        assert_eq!(Compressibility::None.correct(0.8, 0.5), 0.8);
        assert_eq!(
            Compressibility::PrandtlGlauert.correct(0.8, 0.5),
            0.8 / beta
        );
        let kt = 0.8 / (beta + 0.25 / (1.0 + beta) * 0.4);
        assert!((Compressibility::KarmanTsien.correct(0.8, 0.5) - kt).abs() < 1e-15);
        // At M = 0 nothing changes; beyond 0.95 the factor is held.
        assert_eq!(Compressibility::PrandtlGlauert.correct(0.8, 0.0), 0.8);
        assert_eq!(
            Compressibility::PrandtlGlauert.correct(0.8, 2.0),
            Compressibility::PrandtlGlauert.correct(0.8, MAX_CORRECTED_MACH)
        );
    }
}
