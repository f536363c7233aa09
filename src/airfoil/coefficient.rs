//! One aerodynamic coefficient (Cl, Cd or Cm) tabulated over angle of attack × Mach × Reynolds.
//!
//! Storage: Reynolds levels (ascending), each with its own ascending Mach list, each (Re, Mach)
//! pair holding one curve value(α) on its own α grid. All curves live in two flat arrays
//! (α and value) for cache locality; a uniform bucket index per curve turns the α search into
//! a constant-time jump plus a short scan, so lookups do not allocate and do not bisect.
//!
//! Interpolation: linear in α, linear in Mach, linear in ln Re. Angles are wrapped into
//! [−180°, 180°); a curve that spans the full circle is periodic, any other curve clamps α at
//! its ends. Mach and Re are clamped (never extrapolated) outside the tabulated range, and every
//! clamp is reported in the returned [`Clamped`] flags.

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
    /// Angles of attack [deg], strictly increasing, within [−180, 180].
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
    /// Angles of attack [deg].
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

fn spans_full_circle(alpha_deg: &[f64]) -> bool {
    alpha_deg.first() == Some(&-180.0) && alpha_deg.last() == Some(&180.0)
}

/// Buckets per tabulated point in the α search index.
const BUCKETS_PER_POINT: usize = 4;

#[derive(Clone, Debug)]
struct CurveIndex {
    start: usize,
    len: usize,
    periodic: bool,
    alpha_lo: f64,
    inv_bucket_width: f64,
    bucket_start: usize,
    bucket_count: usize,
}

#[derive(Clone, Debug)]
struct ReynoldsLevel {
    reynolds: Option<f64>,
    ln_reynolds: f64,
    /// Range into `machs` and, with the same indices, into `curves`.
    first: usize,
    count: usize,
}

/// A coefficient tabulated over α × Mach × Re; see the module documentation.
#[derive(Clone, Debug)]
pub struct CoefficientTable {
    levels: Vec<ReynoldsLevel>,
    machs: Vec<Option<f64>>,
    curves: Vec<CurveIndex>,
    alpha_deg: Vec<f64>,
    value: Vec<f64>,
    buckets: Vec<u32>,
    min_value: f64,
}

impl CoefficientTable {
    /// Builds a table from curves in any order. Errors name the offending curve by its
    /// (Re, Mach) and say what is wrong: non-finite or non-increasing α, mixed presence of
    /// Re or Mach, repeated (Re, Mach) pairs, Re ≤ 0, Mach < 0.
    pub fn new(mut curves: Vec<Curve>) -> Result<Self, String> {
        if curves.is_empty() {
            return Err("no curves".into());
        }
        for curve in &curves {
            check_curve(curve)?;
        }
        let has_re = curves[0].reynolds.is_some();
        let has_mach = curves[0].mach.is_some();
        if curves.iter().any(|c| c.reynolds.is_some() != has_re) {
            return Err(
                "some curves give a Reynolds number and others do not; give it for all or none"
                    .into(),
            );
        }
        if curves.iter().any(|c| c.mach.is_some() != has_mach) {
            return Err(
                "some curves give a Mach number and others do not; give it for all or none".into(),
            );
        }
        let key = |c: &Curve| (c.reynolds.unwrap_or(0.0), c.mach.unwrap_or(0.0));
        curves.sort_by(|a, b| key(a).partial_cmp(&key(b)).expect("finite keys"));
        if let Some(pair) = curves.windows(2).find(|w| key(&w[0]) == key(&w[1])) {
            return Err(format!(
                "{} is tabulated twice; keep one curve per (Re, Mach)",
                describe(&pair[0])
            ));
        }

        let mut table = CoefficientTable {
            levels: Vec::new(),
            machs: Vec::with_capacity(curves.len()),
            curves: Vec::with_capacity(curves.len()),
            alpha_deg: Vec::new(),
            value: Vec::new(),
            buckets: Vec::new(),
            min_value: f64::INFINITY,
        };
        for curve in &curves {
            let new_level = table
                .levels
                .last()
                .is_none_or(|level| level.reynolds != curve.reynolds);
            if new_level {
                table.levels.push(ReynoldsLevel {
                    reynolds: curve.reynolds,
                    ln_reynolds: curve.reynolds.map_or(0.0, f64::ln),
                    first: table.curves.len(),
                    count: 0,
                });
            }
            table.levels.last_mut().expect("pushed above").count += 1;
            table.machs.push(curve.mach);
            table.push_curve(curve);
        }
        Ok(table)
    }

    fn push_curve(&mut self, curve: &Curve) {
        let len = curve.alpha_deg.len();
        let alpha_lo = curve.alpha_deg[0];
        let span = curve.alpha_deg[len - 1] - alpha_lo;
        let bucket_count = BUCKETS_PER_POINT * len;
        let bucket_width = span / bucket_count as f64;
        let bucket_start = self.buckets.len();
        let mut node = 0;
        for k in 0..bucket_count {
            let bucket_lo = alpha_lo + k as f64 * bucket_width;
            while node + 2 < len && curve.alpha_deg[node + 1] <= bucket_lo {
                node += 1;
            }
            self.buckets.push(node as u32);
        }
        self.curves.push(CurveIndex {
            start: self.alpha_deg.len(),
            len,
            periodic: spans_full_circle(&curve.alpha_deg),
            alpha_lo,
            inv_bucket_width: 1.0 / bucket_width,
            bucket_start,
            bucket_count,
        });
        self.alpha_deg.extend_from_slice(&curve.alpha_deg);
        self.value.extend_from_slice(&curve.value);
        self.min_value = curve.value.iter().copied().fold(self.min_value, f64::min);
    }

    /// The coefficient at angle of attack `alpha_deg` [deg], Mach number `mach` and natural log
    /// of the Reynolds number `ln_reynolds`, with the inputs that were clamped.
    #[inline]
    pub fn lookup(&self, alpha_deg: f64, mach: f64, ln_reynolds: f64) -> (f64, Clamped) {
        let alpha = wrap_degrees(alpha_deg);
        let mut clamped = Clamped::NONE;
        let (lower, t_re) = if self.levels.len() == 1 {
            (0, 0.0)
        } else {
            let (i, t, out) = bracket(
                self.levels.len(),
                |i| self.levels[i].ln_reynolds,
                ln_reynolds,
            );
            if out {
                clamped |= Clamped::REYNOLDS;
            }
            (i, t)
        };
        let value = blend_pair(t_re, |j| {
            self.level_value(lower + j, alpha, mach, &mut clamped)
        });
        (value, clamped)
    }

    #[inline]
    fn level_value(&self, level: usize, alpha: f64, mach: f64, clamped: &mut Clamped) -> f64 {
        let level = &self.levels[level];
        let machs = &self.machs[level.first..level.first + level.count];
        let (i, t) = match machs[0] {
            None => (0, 0.0),
            Some(_) => {
                let (i, t, out) = bracket(machs.len(), |i| machs[i].unwrap_or(0.0), mach);
                if out {
                    *clamped |= Clamped::MACH;
                }
                (i, t)
            }
        };
        blend_pair(t, |j| self.curve_value(level.first + i + j, alpha, clamped))
    }

    #[inline]
    fn curve_value(&self, curve: usize, alpha: f64, clamped: &mut Clamped) -> f64 {
        let c = &self.curves[curve];
        let xs = &self.alpha_deg[c.start..c.start + c.len];
        let ys = &self.value[c.start..c.start + c.len];
        if c.len == 1 {
            if alpha != xs[0] {
                *clamped |= Clamped::ALPHA;
            }
            return ys[0];
        }
        let mut a = alpha;
        if a < xs[0] || a > xs[c.len - 1] {
            if !c.periodic {
                *clamped |= Clamped::ALPHA;
            }
            a = a.clamp(xs[0], xs[c.len - 1]);
        }
        let k = (((a - c.alpha_lo) * c.inv_bucket_width) as usize).min(c.bucket_count - 1);
        let mut i = self.buckets[c.bucket_start + k] as usize;
        while i > 0 && xs[i] > a {
            i -= 1;
        }
        while i + 2 < c.len && xs[i + 1] <= a {
            i += 1;
        }
        let t = (a - xs[i]) / (xs[i + 1] - xs[i]);
        (1.0 - t) * ys[i] + t * ys[i + 1]
    }

    /// The smallest tabulated value over all curves.
    pub fn min_value(&self) -> f64 {
        self.min_value
    }

    /// True if the table has more than one Reynolds level, or a Reynolds number at all.
    pub fn depends_on_reynolds(&self) -> bool {
        self.levels[0].reynolds.is_some()
    }

    /// True if the curves carry Mach numbers.
    pub fn depends_on_mach(&self) -> bool {
        self.machs[0].is_some()
    }

    /// Every stored curve, ordered by Reynolds number then Mach number.
    pub fn curves(&self) -> impl Iterator<Item = CurveView<'_>> + '_ {
        self.levels.iter().flat_map(move |level| {
            (level.first..level.first + level.count).map(move |i| {
                let c = &self.curves[i];
                CurveView {
                    reynolds: level.reynolds,
                    mach: self.machs[i],
                    alpha_deg: &self.alpha_deg[c.start..c.start + c.len],
                    value: &self.value[c.start..c.start + c.len],
                }
            })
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

/// Wraps an angle [deg] into [−180, 180).
#[inline]
pub fn wrap_degrees(alpha_deg: f64) -> f64 {
    if (-180.0..180.0).contains(&alpha_deg) {
        alpha_deg
    } else {
        alpha_deg - 360.0 * ((alpha_deg + 180.0) / 360.0).floor()
    }
}

/// (1 − t)·f(0) + t·f(1), evaluating only the terms with a non-zero weight.
#[inline]
fn blend_pair(t: f64, mut f: impl FnMut(usize) -> f64) -> f64 {
    if t == 0.0 {
        f(0)
    } else if t == 1.0 {
        f(1)
    } else {
        (1.0 - t) * f(0) + t * f(1)
    }
}

/// Finds `i` and weight `t` with x ≈ (1 − t)·v(i) + t·v(i + 1) over `n ≥ 1` ascending values,
/// clamping x to the range (third result: true if it was outside).
#[inline]
fn bracket(n: usize, v: impl Fn(usize) -> f64, x: f64) -> (usize, f64, bool) {
    if n == 1 {
        return (0, 0.0, x != v(0));
    }
    if x <= v(0) {
        return (0, 0.0, x < v(0));
    }
    if x >= v(n - 1) {
        return (n - 2, 1.0, x > v(n - 1));
    }
    let mut i = 0;
    while v(i + 1) < x {
        i += 1;
    }
    let (lo, hi) = (v(i), v(i + 1));
    (i, (x - lo) / (hi - lo), false)
}
