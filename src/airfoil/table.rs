//! An airfoil: Cl, Cd (and optionally Cm) tables with where the data came from.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::coefficient::{Clamped, CoefficientTable, Curve};
use super::grid::{Grid, GridCurve};

/// Lift and drag coefficients at one (α, Re, Mach), with the inputs that had to be clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionCoefficients {
    /// Lift coefficient [-].
    pub cl: f64,
    /// Drag coefficient [-].
    pub cd: f64,
    /// Inputs clamped to the tabulated range in any of the lookups.
    pub clamped: Clamped,
}

impl SectionCoefficients {
    /// Linear blend between two sections by span weight `w` ∈ [0, 1] (0 gives `a`, 1 gives `b`);
    /// the clamp flags are those of the sections that contribute.
    #[inline]
    pub fn blend(a: &Self, b: &Self, w: f64) -> Self {
        let mut clamped = Clamped::NONE;
        if w < 1.0 {
            clamped |= a.clamped;
        }
        if w > 0.0 {
            clamped |= b.clamped;
        }
        SectionCoefficients {
            cl: (1.0 - w) * a.cl + w * b.cl,
            cd: (1.0 - w) * a.cd + w * b.cd,
            clamped,
        }
    }
}

/// Counts of lookups and of clamped inputs, for diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ClampCounts {
    /// Section lookups made.
    pub lookups: u64,
    /// Lookups whose angle of attack was clamped.
    pub alpha: u64,
    /// Lookups whose Mach number was clamped.
    pub mach: u64,
    /// Lookups whose Reynolds number was clamped.
    pub reynolds: u64,
}

impl ClampCounts {
    /// Counts one lookup with its clamp flags.
    #[inline]
    pub fn record(&mut self, clamped: Clamped) {
        self.lookups += 1;
        self.alpha += clamped.contains(Clamped::ALPHA) as u64;
        self.mach += clamped.contains(Clamped::MACH) as u64;
        self.reynolds += clamped.contains(Clamped::REYNOLDS) as u64;
    }

    /// Adds another set of counts.
    pub fn merge(&mut self, other: &ClampCounts) {
        self.lookups += other.lookups;
        self.alpha += other.alpha;
        self.mach += other.mach;
        self.reynolds += other.reynolds;
    }
}

/// Where an airfoil's data came from and how it was produced.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// What produced the numbers, e.g. "XFOIL 6.99" or "C81 file naca0012.c81".
    #[serde(default)]
    pub source: String,
    /// The script or command that generated the file, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<String>,
    /// Settings of the generating tool (e.g. XFOIL's Ncrit, panel count, iteration limit).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub settings: BTreeMap<String, serde_json::Value>,
    /// The post-stall model applied to extend the tables to ±180°, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub post_stall: Option<serde_json::Value>,
    /// Free-form remarks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Per-table records (which file, measured α range, dropped points).
    #[serde(skip)]
    pub tables: Vec<TableOrigin>,
}

/// Where one (Re, Mach) table came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableOrigin {
    /// Reynolds number of the table it describes.
    #[serde(skip)]
    pub reynolds: Option<f64>,
    /// Mach number of the table it describes.
    #[serde(skip)]
    pub mach: Option<f64>,
    /// Source files of this table.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
    /// α range \[deg] of the source data before any post-stall extension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data_alpha_deg: Option<[f64; 2]>,
    /// Requested angles \[deg] that the source tool did not converge; they were dropped.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dropped_alpha_deg: Vec<f64>,
}

/// An airfoil section: lift, drag and (optional) moment tables over α × Mach × Re.
#[derive(Clone, Debug)]
pub struct Airfoil {
    name: String,
    cl: CoefficientTable,
    cd: CoefficientTable,
    cm: Option<CoefficientTable>,
    /// Cl and Cd stored together when they share every grid (one α search per curve).
    fused: Option<Grid<2>>,
    provenance: Provenance,
}

impl Airfoil {
    /// Builds an airfoil from its coefficient curves; `cm` may be empty. Errors say which
    /// coefficient and which curve is wrong.
    pub fn new(
        name: impl Into<String>,
        cl: Vec<Curve>,
        cd: Vec<Curve>,
        cm: Vec<Curve>,
        provenance: Provenance,
    ) -> Result<Self, String> {
        let cl = CoefficientTable::new(cl).map_err(|e| format!("Cl: {e}"))?;
        let cd = CoefficientTable::new(cd).map_err(|e| format!("Cd: {e}"))?;
        let cm = if cm.is_empty() {
            None
        } else {
            Some(CoefficientTable::new(cm).map_err(|e| format!("Cm: {e}"))?)
        };
        let fused = fuse(&cl, &cd);
        Ok(Airfoil {
            name: name.into(),
            cl,
            cd,
            cm,
            fused,
            provenance,
        })
    }

    /// Lift and drag coefficients at angle of attack `alpha` \[rad], Reynolds number `reynolds`
    /// and Mach number `mach`. Allocation-free; the hot path of blade-element evaluation.
    #[inline]
    pub fn lookup(&self, alpha: f64, reynolds: f64, mach: f64) -> SectionCoefficients {
        self.lookup_deg(alpha.to_degrees(), reynolds, mach)
    }

    /// As [`Airfoil::lookup`] with the angle of attack in degrees.
    #[inline]
    pub fn lookup_deg(&self, alpha_deg: f64, reynolds: f64, mach: f64) -> SectionCoefficients {
        self.sample_deg::<false, false>(alpha_deg, reynolds, mach).0
    }

    /// As [`Airfoil::lookup`], with the slopes ∂Cl/∂α and ∂Cd/∂α of the interpolant [1/rad]
    /// (one-sided at a tabulated angle: the interval above it; zero where α was clamped).
    #[inline]
    pub fn sample(&self, alpha: f64, reynolds: f64, mach: f64) -> (SectionCoefficients, [f64; 2]) {
        let (c, slopes) = self.sample_deg::<true, false>(alpha.to_degrees(), reynolds, mach);
        (c, slopes.alpha_per_rad())
    }

    /// As [`Airfoil::sample`], with also the derivatives of the interpolant along the flow
    /// ([`FlowSlopes`]).
    #[inline]
    pub fn sample_with_flow(
        &self,
        alpha: f64,
        reynolds: f64,
        mach: f64,
    ) -> (SectionCoefficients, [f64; 2], FlowSlopes) {
        let (c, slopes) = self.sample_deg::<true, true>(alpha.to_degrees(), reynolds, mach);
        (c, slopes.alpha_per_rad(), slopes.flow)
    }

    /// The coefficients at `alpha_deg` \[deg] and, if `SLOPE` (else zeros), their slopes
    /// [1/deg]; if `FLOW` (else zeros), their derivatives along the flow.
    #[inline(always)]
    fn sample_deg<const SLOPE: bool, const FLOW: bool>(
        &self,
        alpha_deg: f64,
        reynolds: f64,
        mach: f64,
    ) -> (SectionCoefficients, Slopes) {
        let ln_re = reynolds.max(f64::MIN_POSITIVE).ln();
        let (cl, cd, slopes, clamped) = match &self.fused {
            Some(fused) => {
                let (s, clamped) = fused.sample::<SLOPE, FLOW>(alpha_deg, mach, ln_re);
                let [cl, cd] = s.value;
                let flow = FlowSlopes {
                    mach: s.by_mach,
                    ln_reynolds: s.by_ln_reynolds,
                };
                (
                    cl,
                    cd,
                    Slopes {
                        alpha_deg: s.slope,
                        flow,
                    },
                    clamped,
                )
            }
            None => {
                let (cl, dcl, [lm, lr], c1) = self.cl.sample::<SLOPE, FLOW>(alpha_deg, mach, ln_re);
                let (cd, dcd, [dm, dr], c2) = self.cd.sample::<SLOPE, FLOW>(alpha_deg, mach, ln_re);
                let flow = FlowSlopes {
                    mach: [lm, dm],
                    ln_reynolds: [lr, dr],
                };
                let slopes = Slopes {
                    alpha_deg: [dcl, dcd],
                    flow,
                };
                (cl, cd, slopes, c1 | c2)
            }
        };
        (SectionCoefficients { cl, cd, clamped }, slopes)
    }

    /// Quarter-chord moment coefficient at `alpha_deg` \[deg], `reynolds`, `mach` (0 where the
    /// airfoil has no Cm data).
    pub fn cm_deg(&self, alpha_deg: f64, reynolds: f64, mach: f64) -> (f64, Clamped) {
        match &self.cm {
            Some(table) => table.lookup(alpha_deg, mach, reynolds.max(f64::MIN_POSITIVE).ln()),
            None => (0.0, Clamped::NONE),
        }
    }

    /// The airfoil's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The lift coefficient table.
    pub fn cl(&self) -> &CoefficientTable {
        &self.cl
    }

    /// The drag coefficient table.
    pub fn cd(&self) -> &CoefficientTable {
        &self.cd
    }

    /// The moment coefficient table, if the data has one.
    pub fn cm(&self) -> Option<&CoefficientTable> {
        self.cm.as_ref()
    }

    /// The smallest drag coefficient in the tables (the floor that blade elements keep Cd above).
    pub fn min_cd(&self) -> f64 {
        self.cd.min_value()
    }

    /// Where the data came from.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// Replaces the provenance record.
    pub fn set_provenance(&mut self, provenance: Provenance) {
        self.provenance = provenance;
    }

    /// The curves of Cl, Cd and Cm (empty if absent), as owned copies.
    pub fn to_curves(&self) -> [Vec<Curve>; 3] {
        let own = |t: &CoefficientTable| t.curves().map(|c| c.to_curve()).collect();
        [
            own(&self.cl),
            own(&self.cd),
            self.cm.as_ref().map(own).unwrap_or_default(),
        ]
    }
}

/// How Cl and Cd of a table's interpolant change along the flow at a fixed α: ∂/∂M and
/// ∂/∂ln Re (zero along an axis the table does not have or where the input was clamped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowSlopes {
    /// ∂Cl/∂M and ∂Cd/∂M.
    pub mach: [f64; 2],
    /// ∂Cl/∂ln Re and ∂Cd/∂ln Re.
    pub ln_reynolds: [f64; 2],
}

/// The derivatives of one sample: in α [1/deg] and along the flow.
struct Slopes {
    alpha_deg: [f64; 2],
    flow: FlowSlopes,
}

impl Slopes {
    /// ∂Cl/∂α and ∂Cd/∂α [1/rad].
    fn alpha_per_rad(&self) -> [f64; 2] {
        let per_rad = 180.0 / std::f64::consts::PI;
        self.alpha_deg.map(|s| s * per_rad)
    }
}

/// Cl and Cd stored together, if they share their (Re, Mach) points and α grids.
fn fuse(cl: &CoefficientTable, cd: &CoefficientTable) -> Option<Grid<2>> {
    let same_grid = cl.curves().count() == cd.curves().count()
        && cl.curves().zip(cd.curves()).all(|(x, y)| {
            x.reynolds == y.reynolds && x.mach == y.mach && x.alpha_deg == y.alpha_deg
        });
    if !same_grid {
        return None;
    }
    let curves = cl
        .curves()
        .zip(cd.curves())
        .map(|(l, d)| GridCurve {
            reynolds: l.reynolds,
            mach: l.mach,
            alpha_deg: l.alpha_deg.to_vec(),
            value: l.value.iter().zip(d.value).map(|(&l, &d)| [l, d]).collect(),
        })
        .collect();
    Grid::new(curves).ok()
}
