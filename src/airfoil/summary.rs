//! The physical figures of an airfoil table, per (Re, Mach): lift slope, Cl(0), Cl_max, Cd_min.

use serde::Serialize;

use super::table::Airfoil;

/// Figures of one (Re, Mach) lift curve and the drag curve at the same point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveSummary {
    /// Reynolds number (`None`: the data does not depend on Re).
    pub reynolds: Option<f64>,
    /// Mach number (`None`: the data does not depend on Mach).
    pub mach: Option<f64>,
    /// α range of the Cl curve \[deg].
    pub alpha_range_deg: [f64; 2],
    /// True if the Cl curve spans −180°…180°.
    pub full_circle: bool,
    /// Least-squares lift slope over −2°…2° [1/rad].
    pub lift_slope_per_rad: f64,
    /// Cl at α = 0.
    pub cl_at_zero: f64,
    /// Largest Cl and the angle \[deg] where it occurs, searched over |α| ≤ 30° within the
    /// source data's α range (where the provenance records it: the post-stall extension is
    /// not searched).
    pub cl_max: (f64, f64),
    /// Smallest Cl and its angle \[deg], over the same range.
    pub cl_min: (f64, f64),
    /// Smallest Cd and its angle \[deg], over the same range.
    pub cd_min: (f64, f64),
}

/// Half-width of the α window [deg] for the lift slope.
const SLOPE_WINDOW_DEG: f64 = 2.0;
/// |α| limit [deg] of the attached-flow range searched for Cl and Cd extremes.
const ATTACHED_DEG: f64 = 30.0;

/// One summary per Cl curve of the airfoil.
pub fn summarize(airfoil: &Airfoil) -> Vec<CurveSummary> {
    airfoil
        .cl()
        .curves()
        .map(|curve| {
            let ln_re = curve.reynolds.map_or(0.0, f64::ln);
            let mach = curve.mach.unwrap_or(0.0);
            let cl = |a: f64| airfoil.cl().lookup(a, mach, ln_re).0;
            let cd = |a: f64| airfoil.cd().lookup(a, mach, ln_re).0;
            let samples: Vec<(f64, f64)> = (-8..=8)
                .map(|k| k as f64 * SLOPE_WINDOW_DEG / 8.0)
                .map(|a| (a.to_radians(), cl(a)))
                .collect();
            let n = samples.len() as f64;
            let (sx, sy) = samples
                .iter()
                .fold((0.0, 0.0), |(x, y), s| (x + s.0, y + s.1));
            let (mx, my) = (sx / n, sy / n);
            let sxy: f64 = samples.iter().map(|s| (s.0 - mx) * (s.1 - my)).sum();
            let sxx: f64 = samples.iter().map(|s| (s.0 - mx) * (s.0 - mx)).sum();
            let data_range = airfoil
                .provenance()
                .tables
                .iter()
                .find(|o| o.reynolds == curve.reynolds && o.mach == curve.mach)
                .and_then(|o| o.data_alpha_deg)
                .unwrap_or([-180.0, 180.0]);
            let (lo, hi) = (
                data_range[0].max(-ATTACHED_DEG),
                data_range[1].min(ATTACHED_DEG),
            );
            let attached: Vec<f64> = (-(ATTACHED_DEG as i32) * 4..=(ATTACHED_DEG as i32) * 4)
                .map(|k| k as f64 * 0.25)
                .filter(|a| (lo..=hi).contains(a))
                .collect();
            let extreme = |f: &dyn Fn(f64) -> f64, better: fn(f64, f64) -> bool| {
                attached
                    .iter()
                    .fold((f(attached[0]), attached[0]), |best, &a| {
                        let v = f(a);
                        if better(v, best.0) {
                            (v, a)
                        } else {
                            best
                        }
                    })
            };
            CurveSummary {
                reynolds: curve.reynolds,
                mach: curve.mach,
                alpha_range_deg: [
                    curve.alpha_deg[0],
                    curve.alpha_deg[curve.alpha_deg.len() - 1],
                ],
                full_circle: curve.is_full_circle(),
                lift_slope_per_rad: sxy / sxx,
                cl_at_zero: cl(0.0),
                cl_max: extreme(&cl, |v, b| v > b),
                cl_min: extreme(&cl, |v, b| v < b),
                cd_min: extreme(&cd, |v, b| v < b),
            }
        })
        .collect()
}
