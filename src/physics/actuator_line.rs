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
    fn the_kernel_falls_to_e_to_the_minus_nine_at_its_reach() {
        assert_eq!(kernel_weight(0.0, 0.5), 1.0);
        assert!((kernel_weight(0.25, 0.5) - (-1.0f64).exp()).abs() < 1e-15);
        assert!((kernel_weight(9.0 * 0.25, 0.5) - (-9.0f64).exp()).abs() < 1e-18);
    }
}
