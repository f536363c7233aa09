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
    /// Kármán–Tsien on both surfaces of a thin section carrying Cl evenly:
    /// Cl₀ β / (β² − (k Cl₀/2)²), k = M²/(2(1 + β)).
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
                // Cp = Cp₀/(β + k Cp₀) on the upper (Cp₀ = −Cl/2) and lower (+Cl/2) surfaces;
                // their difference. |k Cl/2| is held below β/2, where the upper surface's
                // denominator would vanish (a Cl beyond any attached flow at that Mach number).
                let k = m * m / (2.0 * (1.0 + beta));
                let x = (0.5 * k * cl).clamp(-0.5 * beta, 0.5 * beta);
                cl * beta / (beta * beta - x * x)
            }
        }
    }

    /// ∂(corrected Cl)/∂Cl at `cl` and Mach `mach`: the factor a lift slope is corrected by.
    #[inline]
    pub fn slope(self, cl: f64, mach: f64) -> f64 {
        let m = mach.clamp(0.0, MAX_CORRECTED_MACH);
        let beta = (1.0 - m * m).sqrt();
        match self {
            Compressibility::None => 1.0,
            Compressibility::PrandtlGlauert => 1.0 / beta,
            Compressibility::KarmanTsien => {
                let k = m * m / (2.0 * (1.0 + beta));
                let x = 0.5 * k * cl;
                let held = x.abs() > 0.5 * beta;
                let x = x.clamp(-0.5 * beta, 0.5 * beta);
                let d = beta * beta - x * x;
                // d/dCl of Cl β/d, with x = kCl/2 unless it is held.
                let dx = if held { 0.0 } else { 0.5 * k };
                beta / d + cl * beta * 2.0 * x * dx / (d * d)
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
        // Kármán–Tsien on both surfaces: Cp₀ = ∓0.4, k = 0.25/(2(1 + β)).
        let k = 0.25 / (2.0 * (1.0 + beta));
        let kt = 0.4 / (beta - 0.4 * k) + 0.4 / (beta + 0.4 * k);
        let got = Compressibility::KarmanTsien.correct(0.8, 0.5);
        assert!((got - kt).abs() < 1e-14, "{got} vs {kt}");
        // More lift than Prandtl–Glauert (the suction side gains more than the pressure side
        // loses), odd in Cl, and Prandtl–Glauert as Cl → 0.
        let pg = Compressibility::PrandtlGlauert.correct(0.8, 0.5);
        assert!(got > pg && got < 1.01 * pg, "{got} vs {pg}");
        assert_eq!(Compressibility::KarmanTsien.correct(-0.8, 0.5), -got);
        let small = Compressibility::KarmanTsien.correct(1e-6, 0.5);
        assert!((small / (1e-6 / beta) - 1.0).abs() < 1e-12);
        // Bounded however large the Cl at a high Mach number.
        let high = Compressibility::KarmanTsien.correct(20.0, 0.95);
        assert!(high.is_finite() && high > 0.0);
        // At M = 0 nothing changes; beyond 0.95 the factor is held.
        assert_eq!(Compressibility::PrandtlGlauert.correct(0.8, 0.0), 0.8);
        assert_eq!(
            Compressibility::PrandtlGlauert.correct(0.8, 2.0),
            Compressibility::PrandtlGlauert.correct(0.8, MAX_CORRECTED_MACH)
        );
    }

    #[test]
    fn the_slopes_are_the_derivatives_of_the_corrections() {
        let h = 1e-6;
        for model in [
            Compressibility::None,
            Compressibility::PrandtlGlauert,
            Compressibility::KarmanTsien,
        ] {
            // Attached lift at M 0.5, and a Cl the Kármán–Tsien form holds at M 0.95.
            for (cl, mach) in [(0.8, 0.5), (-0.3, 0.7), (20.0, 0.95)] {
                let numeric =
                    (model.correct(cl + h, mach) - model.correct(cl - h, mach)) / (2.0 * h);
                let exact = model.slope(cl, mach);
                assert!(
                    (exact - numeric).abs() < 1e-7 * numeric.abs().max(1.0),
                    "{model:?} at Cl {cl}, M {mach}: {exact} vs {numeric}"
                );
            }
        }
    }
}
