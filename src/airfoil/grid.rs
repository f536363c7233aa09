//! Storage and lookup of N coefficients that share one α × Mach × Re grid.
//!
//! Reynolds levels (ascending), each with its own ascending Mach list; each (Re, Mach) pair
//! holds one curve with N values per angle (N = 1 for one coefficient, 2 for Cl and Cd
//! together). Two layouts, chosen when the grid is built:
//!
//! - **lattice**: when every curve spans the same α range and every node of every curve lies on
//!   one uniform α lattice (XFOIL sweeps, C81 tables on a common step, tables extended on a step),
//!   all curves are stored on that lattice, the points between a curve's nodes carrying its
//!   linear interpolant. One index computation then serves all curves of a lookup.
//! - **curves**: otherwise each curve keeps its own nodes, found through a bucket index of
//!   buckets no wider than the closest node spacing (one jump and at most one step).
//!
//! Both give the same piecewise-linear function of α (the lattice adds only points that lie on
//! it) and are exact at the nodes. Lookups neither allocate nor bisect. Curves are validated by
//! the caller (`coefficient::check_curve`): α strictly increasing in [−180°, 180°], finite values.

use super::coefficient::{describe_point, spans_full_circle, wrap_degrees, Clamped};

/// One curve to store: N values per angle.
#[derive(Clone, Debug)]
pub(crate) struct GridCurve<const N: usize> {
    pub reynolds: Option<f64>,
    pub mach: Option<f64>,
    pub alpha_deg: Vec<f64>,
    pub value: Vec<[f64; N]>,
}

/// Most buckets per curve in the α search index of the curves layout.
const MAX_BUCKETS: usize = 16384;
/// Most lattice points, relative to the longest curve (and at least `LATTICE_MIN`).
const LATTICE_GROWTH: usize = 4;
const LATTICE_MIN: usize = 1024;

#[derive(Clone, Debug)]
struct ReynoldsLevel {
    reynolds: Option<f64>,
    ln_reynolds: f64,
    /// Range into `machs` and, with the same indices, into the curves.
    first: usize,
    count: usize,
}

/// N coefficients over α × Mach × Re; see the module documentation.
#[derive(Clone, Debug)]
pub(crate) struct Grid<const N: usize> {
    levels: Vec<ReynoldsLevel>,
    machs: Vec<f64>,
    has_mach: bool,
    layout: Layout<N>,
    min_value: [f64; N],
}

#[derive(Clone, Debug)]
enum Layout<const N: usize> {
    Lattice(Lattice<N>),
    Curves(Curves<N>),
}

/// All curves on one uniform α lattice.
#[derive(Clone, Debug)]
struct Lattice<const N: usize> {
    /// Lattice angles [deg] (the nodes' own values where a node sits).
    alpha_deg: Vec<f64>,
    alpha_lo: f64,
    inv_step: f64,
    periodic: bool,
    /// Values, indexed `(curve_count · k + curve)`: all curves at one angle are adjacent.
    values: Vec<[f64; N]>,
    curve_count: usize,
}

/// Curves each on their own α grid.
#[derive(Clone, Debug)]
struct Curves<const N: usize> {
    index: Vec<CurveIndex>,
    nodes: Vec<Node<N>>,
    buckets: Vec<u16>,
}

#[derive(Clone, Debug)]
struct CurveIndex {
    alpha_lo: f64,
    inv_bucket_width: f64,
    start: u32,
    len: u32,
    bucket_start: u32,
    bucket_count: u32,
    periodic: bool,
    /// True if no bucket is wider than the closest node spacing (one step finds the interval).
    fine_index: bool,
}

/// One tabulated angle with its N values, stored together so one cache line serves both.
#[derive(Clone, Copy, Debug)]
struct Node<const N: usize> {
    alpha_deg: f64,
    /// 1 / (α of the next node − α of this one) [1/deg]; 0 for the last node.
    inv_spacing: f64,
    value: [f64; N],
}

impl<const N: usize> Grid<N> {
    /// Stores curves given in any order. Errors: no curves, mixed presence of Re or Mach,
    /// a repeated (Re, Mach) pair, a curve too long for the index.
    pub fn new(mut curves: Vec<GridCurve<N>>) -> Result<Self, String> {
        if curves.is_empty() {
            return Err("no curves".into());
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
        if let Some(c) = curves
            .iter()
            .find(|c| c.alpha_deg.len() > usize::from(u16::MAX))
        {
            return Err(format!(
                "{} has {} points; at most {} are supported",
                describe_point(c.reynolds, c.mach),
                c.alpha_deg.len(),
                u16::MAX
            ));
        }
        let key = |c: &GridCurve<N>| (c.reynolds.unwrap_or(0.0), c.mach.unwrap_or(0.0));
        curves.sort_by(|a, b| key(a).partial_cmp(&key(b)).expect("finite keys"));
        if let Some(pair) = curves.windows(2).find(|w| key(&w[0]) == key(&w[1])) {
            return Err(format!(
                "{} is tabulated twice; keep one curve per (Re, Mach)",
                describe_point(pair[0].reynolds, pair[0].mach)
            ));
        }

        let mut levels: Vec<ReynoldsLevel> = Vec::new();
        for (i, curve) in curves.iter().enumerate() {
            match levels.last_mut() {
                Some(level) if level.reynolds == curve.reynolds => level.count += 1,
                _ => levels.push(ReynoldsLevel {
                    reynolds: curve.reynolds,
                    ln_reynolds: curve.reynolds.map_or(0.0, f64::ln),
                    first: i,
                    count: 1,
                }),
            }
        }
        let mut min_value = [f64::INFINITY; N];
        for row in curves.iter().flat_map(|c| &c.value) {
            for (m, v) in min_value.iter_mut().zip(row) {
                *m = m.min(*v);
            }
        }
        let layout = match Lattice::build(&curves) {
            Some(lattice) => Layout::Lattice(lattice),
            None => Layout::Curves(Curves::build(&curves)),
        };
        Ok(Grid {
            levels,
            machs: curves.iter().map(|c| c.mach.unwrap_or(0.0)).collect(),
            has_mach,
            layout,
            min_value,
        })
    }

    /// The N values at angle of attack `alpha_deg` [deg], Mach number `mach` and natural log of
    /// the Reynolds number `ln_reynolds`, with the inputs that were clamped.
    #[inline]
    pub fn lookup(&self, alpha_deg: f64, mach: f64, ln_reynolds: f64) -> ([f64; N], Clamped) {
        let (sample, clamped) = self.sample::<false, false>(alpha_deg, mach, ln_reynolds);
        (sample.value, clamped)
    }

    /// As [`Grid::lookup`] with, if `SLOPE` (else zeros), the slopes ∂/∂α of the interpolant
    /// [1/deg] (one-sided at a node: the interval above it; zero where α was clamped): the
    /// derivative of the same piecewise-linear function the values come from. If `FLOW`,
    /// likewise its derivatives along the Mach number and ln Re (the interval below at a
    /// tabulated one; zero along a clamped or single-valued axis).
    #[inline(always)]
    pub fn sample<const SLOPE: bool, const FLOW: bool>(
        &self,
        alpha_deg: f64,
        mach: f64,
        ln_reynolds: f64,
    ) -> (Sample<N>, Clamped) {
        let alpha = wrap_degrees(alpha_deg);
        let mut clamped = Clamped::NONE;
        let (lower, t_re, re_rate) = if self.levels.len() == 1 {
            (0, 0.0, 0.0)
        } else {
            let ln_re = |i: usize| self.levels[i].ln_reynolds;
            let (i, t, out) = bracket(self.levels.len(), ln_re, ln_reynolds);
            if out {
                clamped |= Clamped::REYNOLDS;
            }
            (i, t, rate(out, ln_re(i), ln_re(i + 1)))
        };
        let by_mach = |s: &mut Sample<N>, d: [f64; N]| s.by_mach = d;
        let by_ln_re = |s: &mut Sample<N>, d: [f64; N]| s.by_ln_reynolds = d;
        let sample = match &self.layout {
            Layout::Lattice(lattice) => {
                let (k, t_alpha, per_deg) = lattice.locate(alpha, &mut clamped);
                blend_along::<N, FLOW>((t_re, re_rate), by_ln_re, |j| {
                    let (i, t_mach, rate) = self.mach_bracket(lower + j, mach, &mut clamped);
                    blend_along::<N, FLOW>((t_mach, rate), by_mach, |m| {
                        lattice.sample::<SLOPE>(i + m, k, t_alpha, per_deg)
                    })
                })
            }
            Layout::Curves(curves) => blend_along::<N, FLOW>((t_re, re_rate), by_ln_re, |j| {
                let (i, t_mach, rate) = self.mach_bracket(lower + j, mach, &mut clamped);
                blend_along::<N, FLOW>((t_mach, rate), by_mach, |m| {
                    curves.sample::<SLOPE>(i + m, alpha, &mut clamped)
                })
            }),
        };
        (sample, clamped)
    }

    /// The first of the two curves of Reynolds level `level` around `mach`, the weight of the
    /// second and the weight's rate per unit Mach (0 where the Mach number is clamped).
    #[inline(always)]
    fn mach_bracket(&self, level: usize, mach: f64, clamped: &mut Clamped) -> (usize, f64, f64) {
        let level = &self.levels[level];
        if !self.has_mach {
            return (level.first, 0.0, 0.0);
        }
        let machs = &self.machs[level.first..level.first + level.count];
        let (i, t, out) = bracket(machs.len(), |i| machs[i], mach);
        if out {
            *clamped |= Clamped::MACH;
        }
        let rate = match machs.len() {
            1 => 0.0,
            _ => rate(out, machs[i], machs[i + 1]),
        };
        (level.first + i, t, rate)
    }

    /// The smallest tabulated value of each of the N coefficients.
    pub fn min_value(&self) -> [f64; N] {
        self.min_value
    }
}

impl<const N: usize> Lattice<N> {
    /// The lattice layout of `curves`, if they share an α range and one uniform lattice holds
    /// every node without too many points.
    fn build(curves: &[GridCurve<N>]) -> Option<Self> {
        let first = &curves[0].alpha_deg;
        let (lo, hi) = (first[0], first[first.len() - 1]);
        if first.len() < 2
            || curves
                .iter()
                .any(|c| c.alpha_deg[0] != lo || c.alpha_deg[c.alpha_deg.len() - 1] != hi)
        {
            return None;
        }
        let step = curves
            .iter()
            .map(|c| min_spacing(&c.alpha_deg))
            .fold(f64::INFINITY, f64::min);
        let on_lattice = curves.iter().flat_map(|c| &c.alpha_deg).all(|&a| {
            let q = (a - lo) / step;
            (q - q.round()).abs() <= 1e-9 * q.max(1.0)
        });
        let points = ((hi - lo) / step).round() as usize + 1;
        let longest = curves.iter().map(|c| c.alpha_deg.len()).max().unwrap_or(0);
        if !on_lattice || points > (LATTICE_GROWTH * longest).max(LATTICE_MIN) {
            return None;
        }
        let mut alpha_deg: Vec<f64> = (0..points).map(|k| lo + k as f64 * step).collect();
        alpha_deg[points - 1] = hi;
        let mut values = vec![[0.0; N]; points * curves.len()];
        for (j, curve) in curves.iter().enumerate() {
            let xs = &curve.alpha_deg;
            for i in 0..xs.len() - 1 {
                let k0 = ((xs[i] - lo) / step).round() as usize;
                let k1 = ((xs[i + 1] - lo) / step).round() as usize;
                alpha_deg[k0] = xs[i];
                let (y0, y1) = (curve.value[i], curve.value[i + 1]);
                values[k0 * curves.len() + j] = y0;
                for k in k0 + 1..k1 {
                    let t = (alpha_deg[k] - xs[i]) / (xs[i + 1] - xs[i]);
                    values[k * curves.len() + j] =
                        std::array::from_fn(|n| (1.0 - t) * y0[n] + t * y1[n]);
                }
            }
            values[(points - 1) * curves.len() + j] = curve.value[xs.len() - 1];
        }
        Some(Lattice {
            alpha_deg,
            alpha_lo: lo,
            inv_step: 1.0 / step,
            periodic: spans_full_circle(first),
            values,
            curve_count: curves.len(),
        })
    }

    /// The lattice interval of `alpha` [deg], the weight of its upper end and 1/(its width)
    /// [1/deg] (0 where α is clamped). At the last point the weight is 1, so that point's
    /// values come back exactly.
    #[inline(always)]
    fn locate(&self, alpha: f64, clamped: &mut Clamped) -> (usize, f64, f64) {
        let xs = &self.alpha_deg;
        let last = xs.len() - 1;
        if alpha <= xs[0] || alpha >= xs[last] {
            let outside = alpha < xs[0] || alpha > xs[last];
            if !self.periodic && outside {
                *clamped |= Clamped::ALPHA;
            }
            let k = if alpha <= xs[0] { 0 } else { last - 1 };
            let per_deg = match outside && !self.periodic {
                true => 0.0,
                false => 1.0 / (xs[k + 1] - xs[k]),
            };
            return (k, if alpha <= xs[0] { 0.0 } else { 1.0 }, per_deg);
        }
        let mut k = (((alpha - self.alpha_lo) * self.inv_step) as usize).min(last - 1);
        // Rounding can land one point off.
        k -= (k > 0 && xs[k] > alpha) as usize;
        k += (k + 1 < last && xs[k + 1] <= alpha) as usize;
        let width = xs[k + 1] - xs[k];
        (k, (alpha - xs[k]) / width, 1.0 / width)
    }

    /// The values of curve `curve` at weight `t` in lattice interval `k` (1/width `per_deg`),
    /// with their slopes.
    #[inline(always)]
    fn sample<const SLOPE: bool>(&self, curve: usize, k: usize, t: f64, per_deg: f64) -> Sample<N> {
        let lo = &self.values[k * self.curve_count + curve];
        let hi = &self.values[(k + 1) * self.curve_count + curve];
        Sample::of_curve(
            std::array::from_fn(|n| (1.0 - t) * lo[n] + t * hi[n]),
            std::array::from_fn(|n| slope::<SLOPE>(lo[n], hi[n], per_deg)),
        )
    }
}

impl<const N: usize> Curves<N> {
    fn build(curves: &[GridCurve<N>]) -> Self {
        let mut out = Curves {
            index: Vec::with_capacity(curves.len()),
            nodes: Vec::new(),
            buckets: Vec::new(),
        };
        for curve in curves {
            out.push(curve);
        }
        out
    }

    fn push(&mut self, curve: &GridCurve<N>) {
        let xs = &curve.alpha_deg;
        let len = xs.len();
        let alpha_lo = xs[0];
        let span = xs[len - 1] - alpha_lo;
        // Buckets no wider than the closest node spacing hold at most one node each, so a
        // lookup finds its interval with one jump and at most one step.
        let spacing = min_spacing(xs);
        let wanted = if span > 0.0 {
            (span / spacing).ceil() as usize + 1
        } else {
            1
        };
        let bucket_count = wanted.clamp(len, MAX_BUCKETS);
        let bucket_width = span / bucket_count as f64;
        let bucket_start = self.buckets.len();
        let mut node = 0;
        for k in 0..bucket_count {
            let bucket_lo = alpha_lo + k as f64 * bucket_width;
            while node + 2 < len && xs[node + 1] <= bucket_lo {
                node += 1;
            }
            self.buckets.push(node as u16);
        }
        self.index.push(CurveIndex {
            alpha_lo,
            inv_bucket_width: if span > 0.0 { 1.0 / bucket_width } else { 0.0 },
            start: self.nodes.len() as u32,
            len: len as u32,
            bucket_start: bucket_start as u32,
            bucket_count: bucket_count as u32,
            periodic: spans_full_circle(xs),
            fine_index: span <= 0.0 || bucket_width <= spacing,
        });
        self.nodes.extend((0..len).map(|i| Node {
            alpha_deg: xs[i],
            inv_spacing: if i + 1 < len {
                1.0 / (xs[i + 1] - xs[i])
            } else {
                0.0
            },
            value: curve.value[i],
        }));
    }

    /// The values of curve `curve` at `alpha` [deg], with their slopes.
    #[inline(always)]
    fn sample<const SLOPE: bool>(
        &self,
        curve: usize,
        alpha: f64,
        clamped: &mut Clamped,
    ) -> Sample<N> {
        let c = &self.index[curve];
        let nodes = &self.nodes[c.start as usize..(c.start + c.len) as usize];
        let (first, last) = (nodes[0].alpha_deg, nodes[nodes.len() - 1].alpha_deg);
        if alpha <= first || alpha >= last {
            let outside = alpha < first || alpha > last;
            if !c.periodic && outside {
                *clamped |= Clamped::ALPHA;
            }
            // The end node and the interval next to it (a one-node curve is flat).
            let (end, n0, n1) = match alpha <= first {
                true => (&nodes[0], &nodes[0], &nodes[1.min(nodes.len() - 1)]),
                false => {
                    let below = &nodes[nodes.len().saturating_sub(2)];
                    (&nodes[nodes.len() - 1], below, &nodes[nodes.len() - 1])
                }
            };
            let per_deg = match outside && !c.periodic {
                true => 0.0,
                false => n0.inv_spacing,
            };
            return Sample::of_curve(
                end.value,
                std::array::from_fn(|n| slope::<SLOPE>(n0.value[n], n1.value[n], per_deg)),
            );
        }
        let last_interval = nodes.len() - 2;
        let k =
            (((alpha - c.alpha_lo) * c.inv_bucket_width) as usize).min(c.bucket_count as usize - 1);
        let mut i = usize::from(self.buckets[c.bucket_start as usize + k]);
        // Rounding in k can land one bucket high; a fine bucket holds at most one node.
        i -= (i > 0 && nodes[i].alpha_deg > alpha) as usize;
        i += (i < last_interval && nodes[i + 1].alpha_deg <= alpha) as usize;
        if !c.fine_index {
            while i < last_interval && nodes[i + 1].alpha_deg <= alpha {
                i += 1;
            }
        }
        let (n0, n1) = (&nodes[i], &nodes[i + 1]);
        // t = 0 exactly at a node; the last node was returned above, so values at nodes are exact.
        let t = (alpha - n0.alpha_deg) * n0.inv_spacing;
        Sample::of_curve(
            std::array::from_fn(|n| (1.0 - t) * n0.value[n] + t * n1.value[n]),
            std::array::from_fn(|n| slope::<SLOPE>(n0.value[n], n1.value[n], n0.inv_spacing)),
        )
    }
}

fn min_spacing(alpha_deg: &[f64]) -> f64 {
    alpha_deg
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
}

/// N interpolated values with their slopes ∂/∂α [1/deg] and their derivatives along the
/// Mach number and ln Re.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sample<const N: usize> {
    /// The values.
    pub value: [f64; N],
    /// Their slopes in α [1/deg].
    pub slope: [f64; N],
    /// ∂/∂M.
    pub by_mach: [f64; N],
    /// ∂/∂ln Re.
    pub by_ln_reynolds: [f64; N],
}

impl<const N: usize> Sample<N> {
    /// Values and α-slopes of one curve (which has no Mach or Reynolds extent).
    #[inline(always)]
    fn of_curve(value: [f64; N], slope: [f64; N]) -> Self {
        Sample {
            value,
            slope,
            by_mach: [0.0; N],
            by_ln_reynolds: [0.0; N],
        }
    }

    /// (1 − t)·a + t·b, values and slopes alike (and, if `FLOW`, the flow derivatives; else
    /// they stay zero).
    #[inline(always)]
    fn lerp<const FLOW: bool>(a: &Self, b: &Self, t: f64) -> Self {
        let mix = |x: &[f64; N], y: &[f64; N]| std::array::from_fn(|n| (1.0 - t) * x[n] + t * y[n]);
        let flow = |x: &[f64; N], y: &[f64; N]| if FLOW { mix(x, y) } else { [0.0; N] };
        Sample {
            value: mix(&a.value, &b.value),
            slope: mix(&a.slope, &b.slope),
            by_mach: flow(&a.by_mach, &b.by_mach),
            by_ln_reynolds: flow(&a.by_ln_reynolds, &b.by_ln_reynolds),
        }
    }
}

/// The slope (`hi` − `lo`)·`per_deg` of an interval if `SLOPE`, else 0.
#[inline(always)]
fn slope<const SLOPE: bool>(lo: f64, hi: f64, per_deg: f64) -> f64 {
    if SLOPE {
        (hi - lo) * per_deg
    } else {
        0.0
    }
}

/// (1 − t)·f(0) + t·f(1), evaluating only the terms with a non-zero weight.
#[inline(always)]
fn blend_pair<const N: usize, const FLOW: bool>(
    t: f64,
    mut f: impl FnMut(usize) -> Sample<N>,
) -> Sample<N> {
    if t == 0.0 {
        f(0)
    } else if t == 1.0 {
        f(1)
    } else {
        Sample::lerp::<FLOW>(&f(0), &f(1), t)
    }
}

/// As [`blend_pair`] over an axis at (weight t, its rate per unit of the axis); if `FLOW` and
/// the rate is not zero, with the derivative (f(1) − f(0))·rate along the axis put by `put`.
#[inline(always)]
fn blend_along<const N: usize, const FLOW: bool>(
    (t, rate): (f64, f64),
    put: impl Fn(&mut Sample<N>, [f64; N]),
    mut f: impl FnMut(usize) -> Sample<N>,
) -> Sample<N> {
    if !FLOW || rate == 0.0 {
        return blend_pair::<N, FLOW>(t, f);
    }
    let (a, b) = (f(0), f(1));
    let mut out = Sample::lerp::<true>(&a, &b, t);
    put(
        &mut out,
        std::array::from_fn(|n| (b.value[n] - a.value[n]) * rate),
    );
    out
}

/// The rate 1/(hi − lo) of a bracket's weight, 0 if the input was `out` of the range.
#[inline(always)]
fn rate(out: bool, lo: f64, hi: f64) -> f64 {
    if out {
        0.0
    } else {
        1.0 / (hi - lo)
    }
}

/// Finds `i` and weight `t` with x ≈ (1 − t)·v(i) + t·v(i + 1) over `n ≥ 1` ascending values,
/// clamping x to the range (third result: true if it was outside).
#[inline(always)]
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
    // Branch-free count of the interior values below x: the loop length does not depend on x.
    let i = (1..n - 1).map(|j| (v(j) < x) as usize).sum::<usize>();
    let (lo, hi) = (v(i), v(i + 1));
    (i, (x - lo) / (hi - lo), false)
}
