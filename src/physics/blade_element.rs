//! The blade-element source of one disk cell, averaged over a revolution
//! (`docs/theory/blade-element.md`).
//!
//! Velocity → disk-frame components (tilted into the flapped blade frame) → velocity triangle
//! U_T = Ωr − u_ψ, U_P = −u_nb + (r − eR)β̇ (the flap velocity, `docs/theory/flapping.md` eq. 2; u relative to the
//! element, which a turning hub moves at ω × r r̂),
//! φ = atan2(U_P, U_T) → α = θ − tan δ3·(β − β_p) − φ, Mach, Re → Cl, Cd from the
//! tables (blended by span), times the loss factor F, Cd kept ≥ the table minimum → lift and
//! drag per unit span turned through φ into dT' = L'cos φ − D'sin φ and dQ' = L'sin φ + D'cos φ
//! → the force on the blades F_cell = N_b (dT' n_b − dQ' ψ̂) ΔS / (2πr). The fluid receives
//! −F_cell; the source per unit volume is S = −F_cell / V.

use crate::airfoil::{Clamped, SectionCoefficients};
use crate::disk::DiskCell;
use crate::physics::motion::Controls;
use crate::physics::record::DiskRecord;
use crate::physics::table_disk;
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
    /// ∂/∂α of the force and the loads per unit span at the same flow; zero unless requested.
    /// With α = θ0 + θ1c cos ψ + θ1s sin ψ + …, the tangents of the pitch controls are these
    /// times 1, cos ψ and sin ψ (`docs/theory/trim.md`).
    pub alpha_slope: LoadSlope,
    /// ∂/∂β0, ∂/∂β1c, ∂/∂β1s of the force and the loads per unit span at the same flow (the
    /// flap angle and the flap velocity Ω dβ/dψ both move); zero unless requested.
    pub flap_slopes: [LoadSlope; 3],
}

/// How a cell's force and loads per unit span change with one control at a frozen flow.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadSlope {
    /// ∂F_cell/∂x \[N per unit of x].
    pub force: Vector3,
    /// ∂dT'/∂x [N/m per unit of x].
    pub dt: Real,
    /// ∂dQ'/∂x [N/m per unit of x].
    pub dq: Real,
}

impl LoadSlope {
    /// `self` times `w` plus `other` times `v`.
    #[inline]
    fn combine(&self, w: Real, other: &LoadSlope, v: Real) -> LoadSlope {
        LoadSlope {
            force: self.force * w + other.force * v,
            dt: self.dt * w + other.dt * v,
            dq: self.dq * w + other.dq * v,
        }
    }
}

/// The source of one disk cell of `rotor` (disk normal `normal`) at velocity `u` [m/s] and
/// density `rho` [kg/m³] with blade pitch and flapping `controls`; the implicit coefficient
/// only if `implicit`, the result's α-slope only if `SLOPE`, its flap slopes only if `FLAP`
/// (which needs `SLOPE`).
/// The steps are those of `docs/theory/blade-element.md` (eqs. 1–9).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn cell_source<const SLOPE: bool, const FLAP: bool>(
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
        return prescribed_source(rotor, normal, cell, rho, controls);
    }
    let u = relative_velocity(u, controls, cell);
    let (u_r, u_psi, u_n) = (u.dot(&cell.radial), u.dot(&cell.tangential), u.dot(&normal));
    let blade = flapped_blade(rotor, controls, cell, normal, (u_r, u_n));
    let triangle = VelocityTriangle::new(
        controls.speed * cell.r - u_psi,
        blade.flap_velocity - blade.u_n,
        u_r,
        rotor.radial_in_mach_reynolds,
    );
    let theta = controls.pitch.at(cell.twist, cell.cos_psi, cell.sin_psi)
        + if rotor.flap.tan_delta3 == 0.0 {
            0.0
        } else {
            rotor.flap.pitch_coupling(blade.beta)
        };
    let alpha = theta - triangle.phi;
    let mach = triangle.speed_mr / fluid.speed_of_sound;
    let reynolds = rho * triangle.speed_mr * cell.chord / fluid.viscosity;

    let (section, slopes, along_speed) =
        section_coefficients::<SLOPE, FLAP>(rotor, cell, alpha, reynolds, mach);
    let loss = loss_factor(rotor, cell, triangle.sin_phi);
    let (cl, cd) = lift_and_drag(rotor, cell, &section, loss);
    let q = 0.5 * rho * triangle.speed2 * cell.chord;
    let (lift, drag) = (q * cl, q * cd);
    let (sin_phi, cos_phi) = (triangle.sin_phi, triangle.cos_phi);
    let dt = lift * cos_phi - drag * sin_phi;
    let dq = lift * sin_phi + drag * cos_phi;
    let share = cell.share;
    let force = (blade.normal * dt - cell.tangential * dq) * share;
    // Cd held at the tables' floor does not move with anything.
    let drag_loss = if rotor.loss_on_drag { loss } else { 1.0 };
    let floored = cd > section.cd * drag_loss;
    let alpha_slope = if SLOPE {
        let factors = (q, loss, drag_loss, floored);
        alpha_slope(cell, &blade, &triangle, factors, slopes)
    } else {
        LoadSlope::default()
    };
    let flap_slopes = if FLAP {
        let element = Element {
            triangle: &triangle,
            section: (section.cl, section.cd, slopes),
            along_speed,
            loss,
            floored,
            effective: (cl, cd),
            q,
            rho,
        };
        let flow = (normal, u_r, u_n);
        flap_slopes(
            rotor,
            controls,
            cell,
            flow,
            &blade,
            &element,
            &alpha_slope,
            dt,
        )
    } else {
        [LoadSlope::default(); 3]
    };
    let implicit = if implicit {
        let at = (alpha, reynolds, mach);
        implicit_coefficient(
            rotor,
            cell,
            rho,
            &triangle,
            at,
            (cl, cd, loss),
            blade.cos_beta,
        )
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
            phi: triangle.phi,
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
        alpha_slope,
        flap_slopes,
    }
}

/// ∂/∂α of a cell's force and loads per unit span (`docs/theory/trim.md` eq. 6): Cl·F and
/// Cd (·F_D) move with α, a Cd held at the tables' floor does not. `factors` are ½ρU²c, F, F_D
/// and whether Cd is floored, `slopes` the section's ∂Cl/∂α and ∂Cd/∂α [1/rad].
fn alpha_slope(
    cell: &DiskCell,
    blade: &FlappedBlade,
    triangle: &VelocityTriangle,
    (q, loss, drag_loss, floored): (Real, Real, Real, bool),
    [cl_alpha, cd_alpha]: [Real; 2],
) -> LoadSlope {
    let dcl = q * loss * cl_alpha;
    let dcd = if floored {
        0.0
    } else {
        q * drag_loss * cd_alpha
    };
    let (sin_phi, cos_phi) = (triangle.sin_phi, triangle.cos_phi);
    let ddt = dcl * cos_phi - dcd * sin_phi;
    let ddq = dcl * sin_phi + dcd * cos_phi;
    LoadSlope {
        force: (blade.normal * ddt - cell.tangential * ddq) * cell.share,
        dt: ddt,
        dq: ddq,
    }
}

/// A blade element's state that its flap slopes are taken from.
struct Element<'a> {
    triangle: &'a VelocityTriangle,
    /// The section's Cl and Cd before the loss factor, with their α-slopes [1/rad].
    section: (Real, Real, [Real; 2]),
    /// The section's d/d ln U of Cl and Cd at a fixed α (Mach and Reynolds numbers ∝ U).
    along_speed: [Real; 2],
    /// The loss factor F.
    loss: Real,
    /// Cd is held at the tables' floor.
    floored: bool,
    /// Cl and Cd after the loss factor and the floor.
    effective: (Real, Real),
    /// The dynamic pressure times the chord ½ρU²c [N/m].
    q: Real,
    /// Density [kg/m³].
    rho: Real,
}

/// Step of sin φ in the loss factor's central difference.
const SIN_PHI_STEP: Real = 1e-7;

/// ∂/∂β0, ∂/∂β1c, ∂/∂β1s of a cell's force and loads per unit span (its thrust per unit
/// span `dt` [N/m]) at a frozen flow (`docs/theory/trim.md` eq. 7). The local flap angle β
/// moves the blade normal, the air's velocity along it and the δ3 pitch; the flap velocity
/// w = (r − eR)Ω dβ/dψ moves U_P; both act through U_P on φ, α, the speed (so the Mach and
/// Reynolds numbers: the section's derivative along the speed), the loss factor and the
/// dynamic pressure. `flow` holds the disk normal and the air's radial and normal
/// components [m/s].
#[allow(clippy::too_many_arguments)]
fn flap_slopes(
    rotor: &Rotor,
    controls: &Controls,
    cell: &DiskCell,
    (normal, u_r, u_n): (Vector3, Real, Real),
    blade: &FlappedBlade,
    element: &Element<'_>,
    alpha_slope: &LoadSlope,
    dt: Real,
) -> [LoadSlope; 3] {
    let t = element.triangle;
    if t.speed <= 0.0 {
        return [LoadSlope::default(); 3];
    }
    let (cl, cd, [cl_alpha, cd_alpha]) = element.section;
    let (cl_effective, cd_effective) = element.effective;
    let (q, loss) = (element.q, element.loss);
    let (lift, drag) = (q * cl_effective, q * cd_effective);
    // d/dU_P at a fixed pitch, U_T and radial component.
    let d_phi = t.u_t / t.speed2;
    let d_sin = t.cos_phi * t.cos_phi / t.speed;
    let d_cos = -t.sin_phi * t.cos_phi / t.speed;
    // d ln U/dU_P for the speed of the Mach and Reynolds numbers.
    let per_speed = if t.speed_mr > 0.0 {
        t.u_p / (t.speed_mr * t.speed_mr)
    } else {
        0.0
    };
    let [cl_speed, cd_speed] = element.along_speed;
    let d_cl_section = -cl_alpha * d_phi + cl_speed * per_speed;
    let d_cd_section = -cd_alpha * d_phi + cd_speed * per_speed;
    let d_loss = if cell.radial_loss.is_nan() {
        let at = |sin_phi: Real| loss_factor(rotor, cell, sin_phi);
        let (up, down) = (at(t.sin_phi + SIN_PHI_STEP), at(t.sin_phi - SIN_PHI_STEP));
        (up - down) / (2.0 * SIN_PHI_STEP) * d_sin
    } else {
        0.0
    };
    let d_cl = d_cl_section * loss + cl * d_loss;
    let d_cd = match (element.floored, rotor.loss_on_drag) {
        (true, _) => 0.0,
        (false, true) => d_cd_section * loss + cd * d_loss,
        (false, false) => d_cd_section,
    };
    let d_q = element.rho * cell.chord * t.u_p;
    let d_lift = d_q * cl_effective + q * d_cl;
    let d_drag = d_q * cd_effective + q * d_cd;
    let by_up_dt = d_lift * t.cos_phi + lift * d_cos - d_drag * t.sin_phi - drag * d_sin;
    let by_up_dq = d_lift * t.sin_phi + lift * d_sin + d_drag * t.cos_phi + drag * d_cos;
    let share = cell.share;
    // The flap velocity w: U_P = w − u_nb.
    let by_velocity = LoadSlope {
        force: (blade.normal * by_up_dt - cell.tangential * by_up_dq) * share,
        dt: by_up_dt,
        dq: by_up_dq,
    };
    // The local flap angle: U_P moves by sin β u_n + cos β u_r, the pitch by −tan δ3, the
    // blade normal by −sin β n − cos β r̂.
    let (sb, cb) = (blade.sin_beta, blade.cos_beta);
    let d_up = sb * u_n + cb * u_r;
    let d_theta = -rotor.flap.tan_delta3;
    let by_angle_dt = by_up_dt * d_up + alpha_slope.dt * d_theta;
    let by_angle_dq = by_up_dq * d_up + alpha_slope.dq * d_theta;
    let d_normal = -(normal * sb + cell.radial * cb);
    let by_angle = LoadSlope {
        force: (d_normal * dt + blade.normal * by_angle_dt - cell.tangential * by_angle_dq) * share,
        dt: by_angle_dt,
        dq: by_angle_dq,
    };
    // β = β0 + β1c cos ψ + β1s sin ψ, w = (r − eR)Ω(β1s cos ψ − β1c sin ψ) + rates.
    let arm = match rotor.flap.velocity {
        true => (cell.r - rotor.flap.hinge_offset) * controls.speed,
        false => 0.0,
    };
    let (c, s) = (cell.cos_psi, cell.sin_psi);
    [
        by_angle,
        by_angle.combine(c, &by_velocity, -arm * s),
        by_angle.combine(s, &by_velocity, arm * c),
    ]
}

/// The air's velocity relative to the blade element: a turning hub moves the element at
/// r r̂ by ω × r r̂, so the air meets it at u − ω × r r̂ (`docs/theory/blade-element.md` eq. 1).
#[inline]
fn relative_velocity(u: Vector3, controls: &Controls, cell: &DiskCell) -> Vector3 {
    let hub = &controls.rates.hub;
    if *hub == Vector3::zeros() {
        u
    } else {
        u - hub.cross(&cell.radial) * cell.r
    }
}

/// The flapped blade at a disk cell: its normal, the air's velocity along it, and how it moves.
struct FlappedBlade {
    /// The blade normal n_b = −sin β r̂ + cos β n.
    normal: Vector3,
    /// The air's velocity along n_b [m/s].
    u_n: Real,
    /// sin β and cos β.
    sin_beta: Real,
    cos_beta: Real,
    /// The flap angle β \[rad].
    beta: Real,
    /// The element's flap velocity (r − eR)β̇ along n_b [m/s] (0 without `flapping.velocity`).
    flap_velocity: Real,
}

/// Flapping tilts the blade about ψ̂ by β: span r̂_b = cos β r̂ + sin β n, normal
/// n_b = −sin β r̂ + cos β n; the blade moves along n_b at (r − eR)β̇, with
/// β̇ = Ω dβ/dψ + β̇0 + β̇1c cos ψ + β̇1s sin ψ (multi-blade rates;
/// `docs/theory/flapping.md` eq. 2). `u` holds the air's radial and normal components.
#[inline]
fn flapped_blade(
    rotor: &Rotor,
    controls: &Controls,
    cell: &DiskCell,
    normal: Vector3,
    (u_r, u_n): (Real, Real),
) -> FlappedBlade {
    let (flap, flapping, rates) = (&rotor.flap, &controls.flapping, &controls.rates);
    if flapping.is_zero() && rates.flap_is_zero() {
        return FlappedBlade {
            normal,
            u_n,
            sin_beta: 0.0,
            cos_beta: 1.0,
            beta: 0.0,
            flap_velocity: 0.0,
        };
    }
    let beta = flapping.at(cell.cos_psi, cell.sin_psi);
    let (sb, cb) = beta.sin_cos();
    let arm = cell.r - flap.hinge_offset;
    let slope = flapping.slope(cell.cos_psi, cell.sin_psi);
    let rate = match (flap.velocity, rates.flap_is_zero()) {
        (false, _) => 0.0,
        (true, true) => arm * controls.speed * slope,
        (true, false) => {
            let [r0, r1c, r1s] = rates.flap;
            arm * (controls.speed * slope + r0 + r1c * cell.cos_psi + r1s * cell.sin_psi)
        }
    };
    FlappedBlade {
        normal: normal * cb - cell.radial * sb,
        u_n: cb * u_n - sb * u_r,
        sin_beta: sb,
        cos_beta: cb,
        beta,
        flap_velocity: rate,
    }
}

/// The velocity triangle of a blade element (`docs/theory/blade-element.md` eq. 2).
struct VelocityTriangle {
    /// In-plane speed of the air toward the blade U_T [m/s].
    u_t: Real,
    /// Through-flow U_P [m/s], positive when the air passes along −n_b.
    u_p: Real,
    /// Inflow angle φ = atan2(U_P, U_T) \[rad].
    phi: Real,
    /// U² = U_T² + U_P² [m²/s²].
    speed2: Real,
    /// U [m/s].
    speed: Real,
    /// sin φ and cos φ (0 and 1 where U = 0).
    sin_phi: Real,
    cos_phi: Real,
    /// The speed for Mach and Reynolds numbers: U, or with the radial component |u| [m/s].
    speed_mr: Real,
}

impl VelocityTriangle {
    #[inline]
    fn new(u_t: Real, u_p: Real, u_r: Real, radial_in_mach_reynolds: bool) -> Self {
        let speed2 = u_t * u_t + u_p * u_p;
        let speed = speed2.sqrt();
        // sin φ and cos φ from the components (no trigonometry); φ = 0 where U = 0.
        let (sin_phi, cos_phi) = if speed > 0.0 {
            (u_p / speed, u_t / speed)
        } else {
            (0.0, 1.0)
        };
        VelocityTriangle {
            u_t,
            u_p,
            phi: u_p.atan2(u_t),
            speed2,
            speed,
            sin_phi,
            cos_phi,
            speed_mr: if radial_in_mach_reynolds {
                (speed2 + u_r * u_r).sqrt()
            } else {
                speed
            },
        }
    }
}

/// The tip (and root) loss factor F at the cell (`docs/theory/tip-loss.md`): precomputed where
/// it depends on the radius only, else from sin φ.
#[inline]
fn loss_factor(rotor: &Rotor, cell: &DiskCell, sin_phi: Real) -> Real {
    if !cell.radial_loss.is_nan() {
        return cell.radial_loss;
    }
    let mut f = rotor
        .tip_loss
        .factor(cell.r, rotor.tip_radius(), rotor.blades, sin_phi);
    if let Some(tuning) = rotor.root_loss {
        let root = rotor.blade.root_radius;
        f *= root_loss_factor(cell.r, root, rotor.blades, tuning, sin_phi);
    }
    f
}

/// Cl and Cd after the loss factor `loss` (on Cd too where the rotor asks), Cd kept at least
/// the tables' minimum (`docs/theory/blade-element.md` eq. 5).
#[inline]
fn lift_and_drag(
    rotor: &Rotor,
    cell: &DiskCell,
    section: &SectionCoefficients,
    loss: Real,
) -> (Real, Real) {
    let (a, b, w) = cell.airfoils;
    let cd_floor = (1.0 - w) * rotor.min_cd[a] + w * rotor.min_cd[b];
    let cd = if rotor.loss_on_drag {
        section.cd * loss
    } else {
        section.cd
    };
    (section.cl * loss, cd.max(cd_floor))
}

/// ∂(S·n)/∂(u·n) of the cell [kg/(m³·s)], ≤ 0 (`docs/theory/blade-element.md` eqs. 11–12):
/// ∂dT'/∂U_P = ½ρc [U_T Cl U_P / U − a U_T² / U − Cd (U + U_P² / U)] with the local lift slope
/// a ≥ 0 (central differences at (α, Re, M) = `at`), times share cos²β / V.
#[inline]
fn implicit_coefficient(
    rotor: &Rotor,
    cell: &DiskCell,
    rho: Real,
    triangle: &VelocityTriangle,
    (alpha, reynolds, mach): (Real, Real, Real),
    (cl, cd, loss): (Real, Real, Real),
    cos_beta: Real,
) -> Real {
    let up = section_coefficients::<false, false>(rotor, cell, alpha + SLOPE_STEP, reynolds, mach)
        .0
        .cl;
    let down =
        section_coefficients::<false, false>(rotor, cell, alpha - SLOPE_STEP, reynolds, mach)
            .0
            .cl;
    let slope = (loss * (up - down) / (2.0 * SLOPE_STEP)).max(0.0);
    let VelocityTriangle {
        u_t, u_p, speed, ..
    } = *triangle;
    let d_dt = if speed > 0.0 {
        0.5 * rho
            * cell.chord
            * (u_t * cl * u_p / speed
                - slope * u_t * u_t / speed
                - cd * (speed + u_p * u_p / speed))
    } else {
        0.0
    };
    (cell.share * cos_beta * cos_beta * d_dt * cell.inv_volume).min(0.0)
}

/// The source of a prescribed-loading disk (an actuator disk) at the rotor speed Ω of
/// `controls` [rad/s]: with q = ρπR²(ΩR)², uniform
/// CT gives the pressure jump Δp = CT q / (π(R² − r₀²)) over ΔS; a radial table gives
/// dT/dr = q (dCT/dx)/R and dQ/dr = q R (dCQ/dx)/R, shared as ΔS/(2πr) of the annulus; a
/// performance curve gives thrust and in-plane force per unit area `disk_load` × the radial
/// weights ([`table_disk::weights`]).
fn prescribed_source(
    rotor: &Rotor,
    normal: Vector3,
    cell: &DiskCell,
    rho: Real,
    controls: &Controls,
) -> CellResult {
    let radius = rotor.tip_radius();
    let q = rho * std::f64::consts::PI * radius * radius * (controls.speed * radius).powi(2);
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
        Loading::PropellerCurve(_) | Loading::CtCurve(_) => {
            let (w_t, w_q) = table_disk::weights(rotor, cell.r);
            let per_span = std::f64::consts::TAU * cell.r / blades;
            let load = controls.disk_load;
            (load.thrust * w_t * per_span, load.torque * w_q * per_span)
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
        alpha_slope: LoadSlope::default(),
        flap_slopes: [LoadSlope::default(); 3],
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

/// Cl and Cd of the cell's section, blended between its two airfoils by span weight, with
/// their slopes ∂Cl/∂α and ∂Cd/∂α [1/rad] if `SLOPE` (else zero) and, if `FLOW` (else zero),
/// their derivatives along the log of the speed at a fixed α, d/d ln U = M ∂/∂M + ∂/∂ln Re
/// (both numbers grow with the speed; the compressibility correction's own Mach term included).
#[inline(always)]
fn section_coefficients<const SLOPE: bool, const FLOW: bool>(
    rotor: &Rotor,
    cell: &DiskCell,
    alpha: Real,
    reynolds: Real,
    mach: Real,
) -> (SectionCoefficients, [Real; 2], [Real; 2]) {
    let (a, b, w) = cell.airfoils;
    // A turbine's sections are mirrored: its tables read α' = −α (= φ − θ, the wind-energy
    // convention) and their lift turns the rotor (`docs/theory/blade-element.md`).
    let (sign, alpha) = if rotor.turbine {
        (-1.0, -alpha)
    } else {
        (1.0, alpha)
    };
    let lookup = |k: usize| {
        let correction = rotor.compressibility[k];
        let airfoil = &rotor.airfoils[k];
        let (mut c, slopes, along) = match (SLOPE, FLOW) {
            (_, true) => {
                let (c, [dcl, dcd], flow) = airfoil.sample_with_flow(alpha, reynolds, mach);
                let factor = correction.slope(c.cl, mach);
                let by_ln_speed = |n: usize| mach * flow.mach[n] + flow.ln_reynolds[n];
                let step = MACH_STEP * mach.max(1.0);
                let by_mach = (correction.correct(c.cl, mach + step)
                    - correction.correct(c.cl, mach - step))
                    / (2.0 * step);
                let along = [
                    sign * (factor * by_ln_speed(0) + by_mach * mach),
                    by_ln_speed(1),
                ];
                (c, [factor * dcl, sign * dcd], along)
            }
            (true, false) => {
                let (c, [dcl, dcd]) = airfoil.sample(alpha, reynolds, mach);
                // Cl = sign·K(Cl'(sign·α)) and Cd = Cd'(sign·α): the signs cancel in ∂Cl/∂α.
                (
                    c,
                    [correction.slope(c.cl, mach) * dcl, sign * dcd],
                    [0.0; 2],
                )
            }
            (false, false) => (airfoil.lookup(alpha, reynolds, mach), [0.0; 2], [0.0; 2]),
        };
        c.cl = sign * correction.correct(c.cl, mach);
        (c, slopes, along)
    };
    let inner = lookup(a);
    if a == b || w == 0.0 {
        return inner;
    }
    let outer = lookup(b);
    let mix = |x: &[Real; 2], y: &[Real; 2]| std::array::from_fn(|n| (1.0 - w) * x[n] + w * y[n]);
    let coefficients = SectionCoefficients::blend(&inner.0, &outer.0, w);
    (
        coefficients,
        mix(&inner.1, &outer.1),
        mix(&inner.2, &outer.2),
    )
}

/// Step of the compressibility correction's central difference in the Mach number.
const MACH_STEP: Real = 1e-6;
