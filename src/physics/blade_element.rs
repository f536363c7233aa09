//! The blade-element source of one disk cell (SPEC §3), averaged over a revolution.
//!
//! Velocity → disk-frame components (tilted into the flapped blade frame) → velocity triangle
//! U_T = Ωr − u_ψ, U_P = −u_nb + (r − eR)β̇ (the flap velocity, SPEC §14; u relative to the
//! element, which a turning hub moves at ω × r r̂, SPEC §15),
//! φ = atan2(U_P, U_T) → α = θ − tan δ3·(β − β_p) − φ, Mach, Re → Cl, Cd from the
//! tables (blended by span), times the loss factor F, Cd kept ≥ the table minimum → lift and
//! drag per unit span turned through φ into dT' = L'cos φ − D'sin φ and dQ' = L'sin φ + D'cos φ
//! → the force on the blades F_cell = N_b (dT' n_b − dQ' ψ̂) ΔS / (2πr). The fluid receives
//! −F_cell; the source per unit volume is S = −F_cell / V.

use crate::airfoil::{Clamped, SectionCoefficients};
use crate::disk::DiskCell;
use crate::physics::motion::Controls;
use crate::physics::record::DiskRecord;
use crate::rotor::tip_loss::root_loss_factor;
use crate::rotor::{Fluid, Loading, Rotor};
use crate::util::math::{Real, Vector3};

/// Step in α [rad] of the finite difference for the lift slope of the implicit coefficient.
const SLOPE_STEP: Real = 0.5 * std::f64::consts::PI / 180.0;

/// What one disk cell gives in one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellResult {
    /// Force on the blades from this cell's share of the disk \[N] (global frame).
    pub force: Vector3,
    /// ∂(S·n)/∂(u·n) [kg/(m³·s)], ≤ 0; 0 unless requested.
    pub implicit: Real,
    /// The blade-element state, for output.
    pub record: DiskRecord,
    /// Inputs clamped in the airfoil lookups.
    pub clamped: Clamped,
}

/// The source of one disk cell of `rotor` (disk normal `normal`) at velocity `u` [m/s] and
/// density `rho` [kg/m³] with blade pitch and flapping `controls`; the implicit coefficient
/// only if `implicit`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn cell_source(
    rotor: &Rotor,
    normal: Vector3,
    fluid: &Fluid,
    controls: &Controls,
    cell: &DiskCell,
    u: Vector3,
    rho: Real,
    implicit: bool,
) -> CellResult {
    if !matches!(rotor.loading, Loading::Bet) {
        return prescribed_source(rotor, normal, cell, rho);
    }
    // A turning hub moves the element at r r̂ by ω × r r̂: the air meets it at u − ω × r r̂.
    let hub = &controls.rates.hub;
    let u = if *hub == Vector3::zeros() {
        u
    } else {
        u - hub.cross(&cell.radial) * cell.r
    };
    let (u_r, u_psi, u_n) = (u.dot(&cell.radial), u.dot(&cell.tangential), u.dot(&normal));
    // Flapping tilts the blade about ψ̂ by β: span r̂_b = cos β r̂ + sin β n, normal
    // n_b = −sin β r̂ + cos β n; the blade moves along n_b at (r − eR)β̇.
    let (flap, flapping, rates) = (&rotor.flap, &controls.flapping, &controls.rates);
    let (blade_normal, u_nb, cos_beta, beta, flap_velocity) =
        if flapping.is_zero() && rates.flap_is_zero() {
            (normal, u_n, 1.0, 0.0, 0.0)
        } else {
            let beta = flapping.at(cell.cos_psi, cell.sin_psi);
            let (sb, cb) = beta.sin_cos();
            let arm = cell.r - flap.hinge_offset;
            let slope = flapping.slope(cell.cos_psi, cell.sin_psi);
            let rate = match (flap.velocity, rates.flap_is_zero()) {
                (false, _) => 0.0,
                (true, true) => arm * rotor.omega * slope,
                // β̇ = Ω dβ/dψ + β̇0 + β̇1c cos ψ + β̇1s sin ψ (multi-blade rates).
                (true, false) => {
                    let [r0, r1c, r1s] = rates.flap;
                    arm * (rotor.omega * slope + r0 + r1c * cell.cos_psi + r1s * cell.sin_psi)
                }
            };
            (
                normal * cb - cell.radial * sb,
                cb * u_n - sb * u_r,
                cb,
                beta,
                rate,
            )
        };
    let u_t = rotor.omega * cell.r - u_psi;
    let u_p = flap_velocity - u_nb;
    let phi = u_p.atan2(u_t);
    let speed2 = u_t * u_t + u_p * u_p;
    let speed = speed2.sqrt();
    // sin φ and cos φ from the components (no trigonometry); φ = 0 where U = 0.
    let (sin_phi, cos_phi) = if speed > 0.0 {
        (u_p / speed, u_t / speed)
    } else {
        (0.0, 1.0)
    };
    let speed_mr = if rotor.radial_in_mach_reynolds {
        (speed2 + u_r * u_r).sqrt()
    } else {
        speed
    };
    let theta = controls.pitch.at(cell.twist, cell.cos_psi, cell.sin_psi)
        + if flap.tan_delta3 == 0.0 {
            0.0
        } else {
            flap.pitch_coupling(beta)
        };
    let alpha = theta - phi;
    let mach = speed_mr / fluid.speed_of_sound;
    let reynolds = rho * speed_mr * cell.chord / fluid.viscosity;

    let section = section_coefficients(rotor, cell, alpha, reynolds, mach);
    let loss = if cell.radial_loss.is_nan() {
        let mut f = rotor
            .tip_loss
            .factor(cell.r, rotor.tip_radius(), rotor.blades, sin_phi);
        if let Some(tuning) = rotor.root_loss {
            f *= root_loss_factor(
                cell.r,
                rotor.blade.root_radius,
                rotor.blades,
                tuning,
                sin_phi,
            );
        }
        f
    } else {
        cell.radial_loss
    };
    let (a, b) = (cell.airfoils.0, cell.airfoils.1);
    let w = cell.airfoils.2;
    let cd_floor = (1.0 - w) * rotor.min_cd[a] + w * rotor.min_cd[b];
    let cl = section.cl * loss;
    let cd = if rotor.loss_on_drag {
        section.cd * loss
    } else {
        section.cd
    }
    .max(cd_floor);

    let q = 0.5 * rho * speed2 * cell.chord;
    let lift = q * cl;
    let drag = q * cd;
    let dt = lift * cos_phi - drag * sin_phi;
    let dq = lift * sin_phi + drag * cos_phi;
    let share = cell.share;
    let force = (blade_normal * dt - cell.tangential * dq) * share;

    let implicit = if implicit {
        // ∂dT'/∂U_P = ½ρc [U_T Cl U_P / U − a U_T² / U − Cd (U + U_P² / U)] with the local lift
        // slope a ≥ 0; then ∂(S·n)/∂u_n = (share cos²β / V) ∂dT'/∂U_P, kept ≤ 0.
        let up = section_coefficients(rotor, cell, alpha + SLOPE_STEP, reynolds, mach).cl;
        let down = section_coefficients(rotor, cell, alpha - SLOPE_STEP, reynolds, mach).cl;
        let slope = (loss * (up - down) / (2.0 * SLOPE_STEP)).max(0.0);
        let d_dt = if speed > 0.0 {
            0.5 * rho
                * cell.chord
                * (u_t * cl * u_p / speed
                    - slope * u_t * u_t / speed
                    - cd * (speed + u_p * u_p / speed))
        } else {
            0.0
        };
        (share * cos_beta * cos_beta * d_dt * cell.inv_volume).min(0.0)
    } else {
        0.0
    };
    CellResult {
        force,
        implicit,
        record: DiskRecord {
            cell: cell.cell,
            r: cell.r,
            psi: cell.psi,
            pitch: theta,
            alpha,
            phi,
            mach,
            reynolds,
            cl,
            cd,
            loss_factor: loss,
            dt,
            dq,
            area: cell.area,
            share,
        },
        clamped: section.clamped,
    }
}

/// The source of a prescribed-loading disk (an actuator disk): with q = ρπR²(ΩR)², uniform
/// CT gives the pressure jump Δp = CT q / (π(R² − r₀²)) over ΔS; a radial table gives
/// dT/dr = q (dCT/dx)/R and dQ/dr = q R (dCQ/dx)/R, shared as ΔS/(2πr) of the annulus.
fn prescribed_source(rotor: &Rotor, normal: Vector3, cell: &DiskCell, rho: Real) -> CellResult {
    let radius = rotor.tip_radius();
    let q = rho * std::f64::consts::PI * radius * radius * (rotor.omega * radius).powi(2);
    let blades = rotor.blades as Real;
    // Per unit span and blade, as the blade-element records: dT' and dQ' [N/m].
    let (dt, dq) = match &rotor.loading {
        Loading::UniformCt(ct) => {
            let root = rotor.blade.root_radius;
            let pressure = ct * q / (std::f64::consts::PI * (radius * radius - root * root));
            (pressure * std::f64::consts::TAU * cell.r / blades, 0.0)
        }
        Loading::Radial {
            r_over_r,
            dct_dr,
            dcq_dr,
        } => {
            let x = cell.r / radius;
            let at = |values: &[Real]| interpolate(r_over_r, values, x);
            (
                q * at(dct_dr) / radius / blades,
                q * at(dcq_dr) / cell.r / blades,
            )
        }
        Loading::Bet => unreachable!("handled by cell_source"),
    };
    let force = (normal * dt - cell.tangential * dq) * cell.share;
    CellResult {
        force,
        implicit: 0.0,
        record: DiskRecord {
            cell: cell.cell,
            r: cell.r,
            psi: cell.psi,
            loss_factor: 1.0,
            dt,
            dq,
            area: cell.area,
            share: cell.share,
            ..DiskRecord::default()
        },
        clamped: Clamped::NONE,
    }
}

/// Linear interpolation of `values` over ascending `xs` at `x`; zero outside [xs₀, xs_last].
fn interpolate(xs: &[Real], values: &[Real], x: Real) -> Real {
    if x < xs[0] || x > xs[xs.len() - 1] {
        return 0.0;
    }
    let i = xs
        .windows(2)
        .position(|w| x <= w[1])
        .unwrap_or(xs.len() - 2);
    let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
    (1.0 - t) * values[i] + t * values[i + 1]
}

/// Cl and Cd of the cell's section, blended between its two airfoils by span weight.
#[inline]
fn section_coefficients(
    rotor: &Rotor,
    cell: &DiskCell,
    alpha: Real,
    reynolds: Real,
    mach: Real,
) -> SectionCoefficients {
    let (a, b, w) = cell.airfoils;
    let lookup = |k: usize| {
        let mut c = rotor.airfoils[k].lookup(alpha, reynolds, mach);
        c.cl = rotor.compressibility[k].correct(c.cl, mach);
        c
    };
    let inner = lookup(a);
    if a == b || w == 0.0 {
        return inner;
    }
    SectionCoefficients::blend(&inner, &lookup(b), w)
}
