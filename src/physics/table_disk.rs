//! Table-driven disks (`docs/theory/blade-element.md`, "Performance curves"): a propeller's
//! K_T(J), K_Q(J) or a turbine's C_T(U), C_P(U) turned into the thrust and torque of the
//! disk in one call, and spread over its cells by radial weights normalised over the cells the
//! disk has, so that its totals are the curve's on any mesh and any partition.

use crate::disk::DiskCell;
use crate::physics::motion::DiskLoad;
use crate::rotor::{Loading, Rotor};
use crate::util::math::{Real, Vector3};

/// What a table-driven disk sums over its own cells before a call's evaluation (then over the
/// ranks): Σ ΔS, Σ ΔS (−u·n), Σ ΔS ρ, Σ ΔS w_T, Σ ΔS w_Q r.
pub(crate) const SUMS: usize = 5;

/// The radial weights (w_T, w_Q) of a table-driven disk at radius `r` \[m]: a cell's thrust
/// per unit area goes with w_T, its in-plane force per unit area with w_Q. A propeller curve
/// takes Goldstein's optimum, w_T = r*√(1 − r*) with r* = (r − r₀)/(R − r₀), and
/// w_Q = w_T R/r (the shape of STAR-CCM+'s body-force propeller); a turbine curve is even,
/// w_T = 1, with w_Q = r/R.
pub(crate) fn weights(rotor: &Rotor, r: Real) -> (Real, Real) {
    let (root, tip) = (rotor.root_radius(), rotor.tip_radius());
    match rotor.loading() {
        Loading::PropellerCurve(_) => {
            let s = ((r - root) / (tip - root)).clamp(0.0, 1.0);
            let w = s * (1.0 - s).sqrt();
            (w, w * tip / r.max(Real::MIN_POSITIVE))
        }
        _ => (1.0, r / tip),
    }
}

/// Adds disk cell `cell` at velocity `u` [m/s] and density `rho` [kg/m³] (disk normal
/// `normal`) to `sums`.
pub(crate) fn add(
    rotor: &Rotor,
    normal: Vector3,
    cell: &DiskCell,
    u: Vector3,
    rho: Real,
    sums: &mut [Real],
) {
    let (w_t, w_q) = weights(rotor, cell.r);
    let area = cell.area;
    sums[0] += area;
    sums[1] -= area * u.dot(&normal);
    sums[2] += area * rho;
    sums[3] += area * w_t;
    sums[4] += area * w_q * cell.r;
}

/// The disk's load in this call from its global `sums` ([`SUMS`]) at rotor speed `speed`
/// [rad/s]: a propeller's T = ρn²D⁴K_T(J), Q = ρn²D⁵K_Q(J) at J = V/(nD), V the advance speed
/// `advance` (else the disk-averaged velocity U); a turbine's thrust ½ρAU²C_T(U) along the
/// flow and power ½ρAU³C_P(U) taken out (A = πR², U ≥ 0). ρ is `reference` or the disk's
/// area-weighted mean. Zero where the disk has no area.
pub(crate) fn load(
    rotor: &Rotor,
    sums: &[Real],
    speed: Real,
    advance: Option<Real>,
    reference: Option<Real>,
) -> DiskLoad {
    let [area, flux, density_area, weight_t, weight_q] = [0, 1, 2, 3, 4].map(|k| sums[k]);
    if !(area > 0.0 && weight_t > 0.0 && weight_q > 0.0) {
        return DiskLoad::default();
    }
    let (u, rho) = (flux / area, reference.unwrap_or(density_area / area));
    let radius = rotor.tip_radius();
    let (thrust, torque) = match rotor.loading() {
        Loading::PropellerCurve(curve) => {
            let (n, d) = (speed / std::f64::consts::TAU, 2.0 * radius);
            let (kt, kq) = curve.at(advance.unwrap_or(u) / (n * d));
            (rho * n * n * d.powi(4) * kt, rho * n * n * d.powi(5) * kq)
        }
        Loading::CtCurve(curve) => {
            let u = u.max(0.0);
            let (ct, cp) = curve.at(u);
            let q = 0.5 * rho * std::f64::consts::PI * radius * radius * u * u;
            (-q * ct, -q * u * cp / speed)
        }
        _ => return DiskLoad::default(),
    };
    DiskLoad {
        thrust: thrust / weight_t,
        torque: torque / weight_q,
    }
}
