//! The blades of an actuator line at one instant (`docs/theory/actuator-line.md`): each
//! blade k at azimuth ψ_k = ψ + 2πk/N_b, each element a blade element of span dr at its
//! flapped position, and the Gaussian kernel that spreads its force over the host cells.

use std::f64::consts::{PI, TAU};

use crate::disk::{disk_area_share, DiskCell};
use crate::geometry::frames::DiskFrame;
use crate::physics::motion::Controls;
use crate::rotor::Rotor;
use crate::util::math::{Point3, Real, Vector3};

/// The loads at the root of one blade of an actuator line, from its elements.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeLoads {
    /// Thrust along the disk normal \[N].
    pub thrust: Real,
    /// Flap moment about the flap hinge (the hub without one) [N·m], positive flapping up.
    pub flap_moment: Real,
    /// Lag moment about the same point [N·m]: the torque the blade's drag and induced drag
    /// take from the shaft.
    pub lag_moment: Real,
}

/// The azimuth of blade `k` of `blades` when blade 0 is at `psi` \[rad], in (−π, π].
#[inline]
pub fn blade_azimuth(psi: Real, k: usize, blades: u32) -> Real {
    let a = (psi + TAU * k as Real / blades as Real).rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

/// The blade element of span `dr` \[m] at span station `r` \[m] of a blade at azimuth `psi`
/// \[rad] of `rotor` (its disk at `frame`), as a disk cell of share dr: the disk's blade
/// element evaluates it unchanged and its force is the element's. The tip-loss model applies
/// only if `tip_loss`.
pub(crate) fn element(
    rotor: &Rotor,
    frame: &DiskFrame,
    (r, dr): (Real, Real),
    psi: Real,
    tip_loss: bool,
) -> DiskCell {
    let section = rotor.blade.section(r);
    let radial = frame.radial(psi);
    let (sin_psi, cos_psi) = psi.sin_cos();
    // The area a blade's element stands for in the revolution's average: share = dr.
    let area = TAU * r * dr / rotor.blades() as Real;
    debug_assert!((disk_area_share(rotor.blades(), area, r) - dr).abs() <= 1e-12 * dr);
    let radial_loss = match tip_loss {
        false => 1.0,
        true if rotor.tip_loss.is_radial_only() && rotor.root_loss.is_none() => rotor
            .tip_loss
            .factor(r, rotor.tip_radius(), rotor.blades(), 0.0),
        true => Real::NAN,
    };
    DiskCell {
        cell: usize::MAX,
        slot: usize::MAX,
        r,
        psi,
        cos_psi,
        sin_psi,
        radial,
        tangential: frame.tangential(psi),
        offset: radial * r,
        area,
        share: dr,
        inv_volume: 0.0,
        chord: section.chord,
        twist: section.twist - rotor.twist_reference,
        airfoils: section.airfoils,
        radial_loss,
    }
}

/// Where the force of `element` acts: on the flapped blade, at its span station's radius in
/// the disk plane and (r − e)·sin β above it (hinge offset e, flapping of `controls`).
#[inline]
pub(crate) fn element_position(
    rotor: &Rotor,
    frame: &DiskFrame,
    element: &DiskCell,
    controls: &Controls,
) -> Point3 {
    let beta = controls.flapping.at(element.cos_psi, element.sin_psi);
    let height = (element.r - rotor.flap.hinge_offset) * beta.sin();
    frame.centre + element.offset + frame.normal * height
}

/// The Gaussian kernel's weight at squared distance `d2` \[m²] for width `epsilon` \[m],
/// without its normalisation (each element's weights are normalised over the cells they
/// touch).
#[inline]
pub fn kernel_weight(d2: Real, epsilon: Real) -> Real {
    (-d2 / (epsilon * epsilon)).exp()
}

/// The elements of a straight blade whose kernels reach one host cell, and their kernel
/// weights. Blade k's element j sits at x_j = x_0 + jΔ, so a cell at x sees
/// d_j² = A − 2jB + j²C (A = |x − x_0|², B = (x − x_0)·Δ, C = |Δ|²), and the weights
/// w_j = exp(−d_j²/ε²) follow from the first by w_j+1 = w_j g_j, g_j+1 = g_j q with
/// q = exp(−2C/ε²): two exponentials per cell instead of one per cell and element.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellSpan {
    /// The cell (index into the disk's cells).
    pub cell: u32,
    /// The first element (of the blade) the cell is within reach of.
    pub first: u16,
    /// How many elements in a row from the first.
    pub count: u16,
    /// The first element's weight w_first.
    pub weight: Real,
    /// The first element's ratio g_first = w_first+1 / w_first.
    pub ratio: Real,
}

/// A blade's kernel geometry for cells in reach: elements `points` at x_0 + jΔ, a Gaussian of
/// width `width` \[m] cut at `reach` \[m].
#[derive(Clone, Copy, Debug)]
pub struct BladeKernel {
    /// C = |Δ|² \[m²].
    step2: Real,
    /// ε \[m] and 1/ε² \[1/m²].
    width: Real,
    inv_width2: Real,
    /// q = exp(−2C/ε²).
    ratio_step: Real,
    reach2: Real,
    points: usize,
}

impl BladeKernel {
    /// The kernel of width `width` \[m] cut at `reach` \[m] of `points` elements spaced by
    /// `delta` \[m].
    pub fn new(delta: &Vector3, points: usize, width: Real, reach: Real) -> Self {
        let step2 = delta.norm_squared();
        let inv_width2 = 1.0 / (width * width);
        BladeKernel {
            step2,
            width,
            inv_width2,
            ratio_step: (-2.0 * step2 * inv_width2).exp(),
            reach2: reach * reach,
            points,
        }
    }

    /// The span of elements within reach of a cell with A = `a` \[m²] and B = `b` \[m²]
    /// ([`CellSpan`]), `None` if there is none: its first element, count, first weight and
    /// ratio.
    #[inline]
    pub fn span(&self, a: Real, b: Real) -> Option<(usize, usize, Real, Real)> {
        let c = self.step2;
        let last = (self.points - 1) as Real;
        let (lo, hi) = if c > 0.0 {
            // A − 2jB + j²C ≤ r²: j within s of B/C.
            let centre = b / c;
            let d2_min = a - b * centre;
            let room = self.reach2 - d2_min;
            if room < 0.0 {
                return None;
            }
            let s = (room / c).sqrt();
            ((centre - s).ceil().max(0.0), (centre + s).floor().min(last))
        } else if a <= self.reach2 {
            (0.0, last)
        } else {
            return None;
        };
        if lo > hi {
            return None;
        }
        let d2 = a - 2.0 * lo * b + lo * lo * c;
        let weight = kernel_weight(d2, self.width);
        let ratio = match hi > lo {
            true => (-(c * (2.0 * lo + 1.0) - 2.0 * b) * self.inv_width2).exp(),
            false => 1.0,
        };
        Some((lo as usize, (hi - lo) as usize + 1, weight, ratio))
    }

    /// Calls `visit(j, w_j)` for each element of the span (`first`, `count`, `weight`,
    /// `ratio`), in order.
    #[inline]
    pub fn for_each_weight(
        &self,
        (first, count, weight, ratio): (usize, usize, Real, Real),
        mut visit: impl FnMut(usize, Real),
    ) {
        let (mut w, mut g) = (weight, ratio);
        for j in first..first + count {
            visit(j, w);
            w *= g;
            g *= self.ratio_step;
        }
    }
}

/// The filtered lifting-line correction's optimal kernel width, in chords (Martínez-Tossas and
/// Meneveau 2019).
pub const OPTIMAL_WIDTH_CHORDS: Real = 0.25;

/// The sum −(1/4π) Σ_e ΔΓ_e k_i(d)/d at each of one blade's elements: elements at the span
/// stations `stations` \[m] (equal spans `span` \[m]) with bound circulations `circulation`
/// (vectors along each element's lift \[m²/s]), vortices of strength ΔΓ_e = Γ_e − Γ_e−1
/// trailing from the element edges s_e (Γ = 0 beyond root and tip), d = r_i − s_e, and the
/// regularisation `kernel(i, d)` (`docs/theory/actuator-line.md` eq. 6).
fn trailing(
    (stations, span): (&[Real], Real),
    circulation: &[Vector3],
    kernel: impl Fn(usize, Real) -> Real,
    out: &mut [Vector3],
) {
    let n = stations.len();
    let root_edge = stations[0] - 0.5 * span;
    for (i, w) in out.iter_mut().enumerate().take(n) {
        let mut sum = Vector3::zeros();
        for e in 0..=n {
            let inner = if e > 0 {
                circulation[e - 1]
            } else {
                Vector3::zeros()
            };
            let outer = if e < n {
                circulation[e]
            } else {
                Vector3::zeros()
            };
            let d = stations[i] - (root_edge + e as Real * span);
            sum += (outer - inner) * (kernel(i, d) / d);
        }
        *w = sum * (-1.0 / (4.0 * PI));
    }
}

/// The velocity \[m/s] the trailing vorticity of one blade induces at each of its elements
/// with the vortices regularised by a Gaussian of width `width` \[m], eq. 6 of
/// `docs/theory/actuator-line.md`: the lifting line's induction as a flow resolving that
/// kernel sees it.
pub fn trailing_induction(
    (stations, span): (&[Real], Real),
    circulation: &[Vector3],
    width: Real,
    out: &mut [Vector3],
) {
    let kernel = |_: usize, d: Real| 1.0 - (-d * d / (width * width)).exp();
    trailing((stations, span), circulation, kernel, out);
}

/// The filtered lifting-line correction \[m/s] at each element of one blade: the induction of
/// its trailing vorticity regularised at the optimal width ε_opt,i = 0.25 c_i (`chords` \[m])
/// less that at the force kernel's width max(ε, ε_opt,i), which is what the flow holds
/// (Martínez-Tossas and Meneveau 2019).
pub fn correction_velocities(
    (stations, span): (&[Real], Real),
    circulation: &[Vector3],
    (epsilon, chords): (Real, &[Real]),
    out: &mut [Vector3],
) {
    let kernel = |i: usize, d: Real| {
        let optimal = OPTIMAL_WIDTH_CHORDS * chords[i];
        let flow = epsilon.max(optimal);
        let d2 = d * d;
        (-d2 / (flow * flow)).exp() - (-d2 / (optimal * optimal)).exp()
    };
    trailing((stations, span), circulation, kernel, out);
}

/// Adds element `element`'s force `force` \[N] on the blade, whose root loads the blade's
/// `loads` hold, with its load per span `dt` \[N/m] along the blade normal and `dq` \[N/m]
/// against the rotation.
#[inline]
pub(crate) fn add_to_blade(
    loads: &mut BladeLoads,
    element: &DiskCell,
    (dt, dq): (Real, Real),
    normal: &Vector3,
    force: &Vector3,
    hinge: Real,
) {
    let arm = element.r - hinge;
    loads.thrust += force.dot(normal);
    loads.flap_moment += arm * dt * element.share;
    loads.lag_moment += arm * dq * element.share;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blade_azimuths_are_spaced_evenly_and_wrapped() {
        assert_eq!(blade_azimuth(0.0, 0, 4), 0.0);
        assert!((blade_azimuth(0.0, 1, 4) - PI / 2.0).abs() < 1e-15);
        assert!((blade_azimuth(0.0, 2, 4) - PI).abs() < 1e-15);
        assert!((blade_azimuth(0.0, 3, 4) + PI / 2.0).abs() < 1e-15);
        assert!((blade_azimuth(7.0 * TAU + 0.1, 0, 2) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn the_blade_kernel_s_recurrence_gives_each_element_s_weight() {
        // Ten elements along a tilted line, cells around them: the span holds exactly the
        // elements within reach, with the Gaussian of each one's distance.
        let (x0, delta) = (Point3::new(0.1, -0.2, 0.05), Vector3::new(0.03, 0.04, 0.01));
        let (width, reach) = (0.12, 0.36);
        let kernel = BladeKernel::new(&delta, 10, width, reach);
        for x in [
            Point3::new(0.2, 0.0, 0.1),
            Point3::new(0.45, 0.2, 0.0),
            Point3::new(-0.3, -0.3, 0.2),
            Point3::new(2.0, 0.0, 0.0),
        ] {
            let d = x - x0;
            let expected: Vec<(usize, Real)> = (0..10)
                .map(|j| (j, (x - (x0 + delta * j as Real)).norm_squared()))
                .filter(|(_, d2)| *d2 <= reach * reach)
                .map(|(j, d2)| (j, kernel_weight(d2, width)))
                .collect();
            let mut found = Vec::new();
            if let Some(span) = kernel.span(d.norm_squared(), d.dot(&delta)) {
                kernel.for_each_weight(span, |j, w| found.push((j, w)));
            }
            assert_eq!(found.len(), expected.len(), "{x}");
            for ((j, w), (k, v)) in found.iter().zip(&expected) {
                assert_eq!(j, k);
                assert!((w - v).abs() <= 1e-13 * v, "{j}: {w} vs {v}");
            }
        }
        // One element: within reach or not.
        let single = BladeKernel::new(&Vector3::zeros(), 1, width, reach);
        let (first, count, weight, ratio) = single.span(0.01, 0.0).unwrap();
        assert_eq!((first, count, ratio), (0, 1, 1.0));
        assert!((weight - kernel_weight(0.01, width)).abs() < 1e-15);
        assert_eq!(single.span(0.2, 0.0), None);
    }

    #[test]
    fn a_constant_circulation_induces_the_horseshoe_vortex_s_downwash() {
        // Γ constant from 0 to b along the span, lift along +z: two trailing vortices at the
        // ends, w(s) = −(Γ/4π)(1/s + 1/(b − s)) along z for a sharp line; a Gaussian core of
        // width ε multiplies each by 1 − exp(−d²/ε²).
        let (n, b, gamma) = (20, 2.0, 3.0);
        let span = b / n as Real;
        let stations: Vec<Real> = (0..n).map(|j| (j as Real + 0.5) * span).collect();
        let circulation = vec![Vector3::new(0.0, 0.0, gamma); n];
        let mut w = vec![Vector3::zeros(); n];
        for width in [1e-9, 0.3] {
            trailing_induction((&stations, span), &circulation, width, &mut w);
            for (s, w) in stations.iter().zip(&w) {
                let core = |d: Real| 1.0 - (-d * d / (width * width)).exp();
                let exact = -gamma / (4.0 * PI) * (core(*s) / s + core(b - s) / (b - s));
                assert!((w.z - exact).abs() < 1e-13, "{s}: {} vs {exact}", w.z);
                assert_eq!((w.x, w.y), (0.0, 0.0));
            }
        }
        // The correction is the sharp core's induction less the wide one's: more downwash.
        let chords = vec![0.04; n];
        let mut du = vec![Vector3::zeros(); n];
        correction_velocities((&stations, span), &circulation, (0.3, &chords), &mut du);
        let mut sharp = vec![Vector3::zeros(); n];
        trailing_induction((&stations, span), &circulation, 0.01, &mut sharp);
        trailing_induction((&stations, span), &circulation, 0.3, &mut w);
        for i in 0..n {
            assert!((du[i].z - (sharp[i].z - w[i].z)).abs() < 1e-12, "{i}");
            assert!(du[i].z < 0.0);
        }
    }

    #[test]
    fn the_kernel_falls_to_e_to_the_minus_nine_at_its_reach() {
        assert_eq!(kernel_weight(0.0, 0.5), 1.0);
        assert!((kernel_weight(0.25, 0.5) - (-1.0f64).exp()).abs() < 1e-15);
        assert!((kernel_weight(9.0 * 0.25, 0.5) - (-9.0f64).exp()).abs() < 1e-18);
    }
}
