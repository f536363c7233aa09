//! One aerodynamic coefficient (Cl, Cd or Cm) tabulated over angle of attack × Mach × Reynolds.
//!
//! Storage ([`Grid`]): Reynolds levels (ascending), each with its own ascending Mach list,
//! each (Re, Mach) pair holding one curve value(α) on its own α grid.
//!
//! Interpolation: linear in α, linear in Mach, linear in ln Re. Angles are wrapped into
//! [−180°, 180°); a curve that spans the full circle is periodic, any other curve clamps α at
//! its ends. Mach and Re are clamped (never extrapolated) outside the tabulated range, and every
//! clamp is reported in the returned [`Clamped`] flags.

use super::grid::{Grid, GridCurve};

/// Which inputs of one lookup fell outside the tabulated range and were clamped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Clamped(u8);

impl Clamped {
    /// Nothing clamped.
    pub const NONE: Clamped = Clamped(0);
    /// Angle of attack outside a curve that does not span ±180°.
    pub const ALPHA: Clamped = Clamped(1);
    /// Mach number outside the tabulated Mach range.
    pub const MACH: Clamped = Clamped(2);
    /// Reynolds number outside the tabulated Reynolds range.
    pub const REYNOLDS: Clamped = Clamped(4);

    /// True if every flag of `other` is set in `self`.
    pub fn contains(self, other: Clamped) -> bool {
        self.0 & other.0 == other.0
    }

    /// True if nothing was clamped.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }
}

impl std::ops::BitOr for Clamped {
    type Output = Clamped;
    fn bitor(self, rhs: Clamped) -> Clamped {
        Clamped(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for Clamped {
    fn bitor_assign(&mut self, rhs: Clamped) {
        self.0 |= rhs.0;
    }
}

/// One tabulated curve of a coefficient against angle of attack, at one Reynolds and Mach number.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Reynolds number of the curve; `None` for data that does not depend on Re.
    pub reynolds: Option<f64>,
    /// Mach number of the curve; `None` for data that does not depend on Mach.
    pub mach: Option<f64>,
    /// Angles of attack \[deg], strictly increasing, within [−180, 180].
    pub alpha_deg: Vec<f64>,
    /// Coefficient values, one per angle.
    pub value: Vec<f64>,
}

/// A borrowed view of one stored curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveView<'a> {
    /// Reynolds number, `None` if the coefficient does not depend on Re.
    pub reynolds: Option<f64>,
    /// Mach number, `None` if the coefficient does not depend on Mach.
    pub mach: Option<f64>,
    /// Angles of attack \[deg].
    pub alpha_deg: &'a [f64],
    /// Coefficient values.
    pub value: &'a [f64],
}

impl CurveView<'_> {
    /// An owned copy.
    pub fn to_curve(&self) -> Curve {
        Curve {
            reynolds: self.reynolds,
            mach: self.mach,
            alpha_deg: self.alpha_deg.to_vec(),
            value: self.value.to_vec(),
        }
    }

    /// True if the curve spans the full circle −180°…180° (and is then periodic).
    pub fn is_full_circle(&self) -> bool {
        spans_full_circle(self.alpha_deg)
    }
}

pub(super) fn spans_full_circle(alpha_deg: &[f64]) -> bool {
    alpha_deg.first() == Some(&-180.0) && alpha_deg.last() == Some(&180.0)
}

/// A coefficient tabulated over α × Mach × Re; see the module documentation.
#[derive(Clone, Debug)]
pub struct CoefficientTable {
    /// The curves as given, sorted by Re then Mach (for views and writers).
    curves: Vec<Curve>,
    /// The same data laid out for lookups.
    grid: Grid<1>,
}

impl CoefficientTable {
    /// Builds a table from curves in any order. Errors name the offending curve by its
    /// (Re, Mach) and say what is wrong: non-finite or non-increasing α, mixed presence of
    /// Re or Mach, repeated (Re, Mach) pairs, Re ≤ 0, Mach < 0.
    pub fn new(mut curves: Vec<Curve>) -> Result<Self, String> {
        for curve in &curves {
            check_curve(curve)?;
        }
        let key = |c: &Curve| (c.reynolds.unwrap_or(0.0), c.mach.unwrap_or(0.0));
        curves.sort_by(|a, b| key(a).partial_cmp(&key(b)).expect("checked finite"));
        let grid = Grid::new(
            curves
                .iter()
                .map(|c| GridCurve {
                    reynolds: c.reynolds,
                    mach: c.mach,
                    alpha_deg: c.alpha_deg.clone(),
                    value: c.value.iter().map(|&v| [v]).collect(),
                })
                .collect(),
        )?;
        Ok(CoefficientTable { curves, grid })
    }

    /// The coefficient at angle of attack `alpha_deg` \[deg], Mach number `mach` and natural log
    /// of the Reynolds number `ln_reynolds`, with the inputs that were clamped.
    #[inline]
    pub fn lookup(&self, alpha_deg: f64, mach: f64, ln_reynolds: f64) -> (f64, Clamped) {
        let ([value], clamped) = self.grid.lookup(alpha_deg, mach, ln_reynolds);
        (value, clamped)
    }

    /// As [`CoefficientTable::lookup`], with the slope ∂/∂α of the interpolant [1/deg] if
    /// `SLOPE` (else 0) and, if `FLOW` (else zeros), its derivatives ∂/∂M and ∂/∂ln Re.
    #[inline]
    pub fn sample<const SLOPE: bool, const FLOW: bool>(
        &self,
        alpha_deg: f64,
        mach: f64,
        ln_reynolds: f64,
    ) -> (f64, f64, [f64; 2], Clamped) {
        let (s, clamped) = self
            .grid
            .sample::<SLOPE, FLOW>(alpha_deg, mach, ln_reynolds);
        let flow = [s.by_mach[0], s.by_ln_reynolds[0]];
        (s.value[0], s.slope[0], flow, clamped)
    }

    /// The smallest tabulated value over all curves.
    pub fn min_value(&self) -> f64 {
        self.grid.min_value()[0]
    }

    /// True if the curves carry Reynolds numbers.
    pub fn depends_on_reynolds(&self) -> bool {
        self.curves[0].reynolds.is_some()
    }

    /// True if the curves carry Mach numbers.
    pub fn depends_on_mach(&self) -> bool {
        self.curves[0].mach.is_some()
    }

    /// Every stored curve, ordered by Reynolds number then Mach number.
    pub fn curves(&self) -> impl Iterator<Item = CurveView<'_>> + '_ {
        self.curves.iter().map(|c| CurveView {
            reynolds: c.reynolds,
            mach: c.mach,
            alpha_deg: &c.alpha_deg,
            value: &c.value,
        })
    }

    /// The curve tabulated at exactly (`reynolds`, `mach`), if there is one.
    pub fn curve_at(&self, reynolds: Option<f64>, mach: Option<f64>) -> Option<CurveView<'_>> {
        self.curves()
            .find(|c| c.reynolds == reynolds && c.mach == mach)
    }
}

/// Describes a curve by its Reynolds and Mach number, for messages.
pub fn describe(curve: &Curve) -> String {
    describe_point(curve.reynolds, curve.mach)
}

/// "Re = 1e6, Mach = 0.3" (or the parts that exist), for messages.
pub fn describe_point(reynolds: Option<f64>, mach: Option<f64>) -> String {
    match (reynolds, mach) {
        (Some(re), Some(m)) => format!("the curve at Re = {re:e}, Mach = {m}"),
        (Some(re), None) => format!("the curve at Re = {re:e}"),
        (None, Some(m)) => format!("the curve at Mach = {m}"),
        (None, None) => "the curve".to_string(),
    }
}

fn check_curve(curve: &Curve) -> Result<(), String> {
    let what = describe(curve);
    if curve.alpha_deg.is_empty() {
        return Err(format!("{what} has no points"));
    }
    if curve.alpha_deg.len() != curve.value.len() {
        return Err(format!(
            "{what} has {} angles but {} values",
            curve.alpha_deg.len(),
            curve.value.len()
        ));
    }
    if let Some(re) = curve.reynolds {
        if !(re.is_finite() && re > 0.0) {
            return Err(format!(
                "{what}: Reynolds number must be finite and > 0, got {re}"
            ));
        }
    }
    if let Some(m) = curve.mach {
        if !(m.is_finite() && m >= 0.0) {
            return Err(format!(
                "{what}: Mach number must be finite and ≥ 0, got {m}"
            ));
        }
    }
    for (i, (&a, &v)) in curve.alpha_deg.iter().zip(&curve.value).enumerate() {
        if !a.is_finite() || !(-180.0..=180.0).contains(&a) {
            return Err(format!(
                "{what}: angle of attack {a} deg at point {} is outside [-180, 180]",
                i + 1
            ));
        }
        if !v.is_finite() {
            return Err(format!(
                "{what}: value {v} at alpha = {a} deg is not finite"
            ));
        }
        if i > 0 && a <= curve.alpha_deg[i - 1] {
            return Err(format!(
                "{what}: angle of attack {a} deg at point {} does not increase (previous {} deg)",
                i + 1,
                curve.alpha_deg[i - 1]
            ));
        }
    }
    Ok(())
}

/// Wraps an angle \[deg] into [−180, 180).
#[inline]
pub fn wrap_degrees(alpha_deg: f64) -> f64 {
    if (-180.0..180.0).contains(&alpha_deg) {
        alpha_deg
    } else {
        alpha_deg - 360.0 * ((alpha_deg + 180.0) / 360.0).floor()
    }
}
