//! Rotor loads and coefficients (`docs/theory/frames.md` eqs. 7–9), summed from exactly the forces applied as sources.
//!
//! With A = πR² and V_tip = ΩR: CT = T/(ρAV_tip²), CQ = Q/(ρAV_tip²R), CP = P/(ρAV_tip³),
//! CMx = Mx/(ρAV_tip²R), CMy = My/(ρAV_tip²R); propeller-style CT = T/(ρn²D⁴),
//! CP = P/(ρn³D⁵), J = V/(nD), η = TV/P. ρ is the configuration's density, or the
//! area-weighted mean over the disk cells of the densities the host passed.
//!
//! With computed flapping (hinged, gimbal) Mx and My are the moments the hub transmits
//! ([`crate::physics::flap`]): zero for a central hinge without spring; `moment` stays Σ r × F of the
//! applied sources. H = −F·x' and Y = F·y' are the in-plane hub forces.

use std::f64::consts::{PI, TAU};

use serde::Serialize;

use crate::disk::DiskCell;
use crate::geometry::frames::DiskFrame;
use crate::physics::flap::{BladeMotion, FlapAngles, FlapMoments};
use crate::physics::motion::{HubRates, Rates};
use crate::rotor::blade::Flapping;
use crate::rotor::Rotor;
use crate::util::math::{Real, Vector3};

/// Propeller-style coefficients (n in rev/s, D = 2R).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PropellerCoefficients {
    /// T/(ρn²D⁴).
    pub ct: Real,
    /// P/(ρn³D⁵).
    pub cp: Real,
    /// Advance ratio V/(nD), if the advance speed is known.
    pub advance_ratio: Option<Real>,
    /// Propulsive efficiency TV/P, if the advance speed is known and P ≠ 0.
    pub efficiency: Option<Real>,
}

/// Wind- or tidal-turbine coefficients on the swept area A = πR² and the free stream V (the
/// advance speed: the wind arriving against the disk normal, which points upstream), with the
/// thrust along the flow and the power extracted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TurbineCoefficients {
    /// Tip-speed ratio λ = ΩR/V.
    pub tip_speed_ratio: Real,
    /// Power coefficient CP = −P/(½ρAV³) (positive for a turbine extracting power).
    pub cp: Real,
    /// Thrust coefficient CT = −T/(½ρAV²) (positive for the thrust along the flow).
    pub ct: Real,
}

/// The loads of one rotor from one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RotorLoads {
    /// Total force on the rotor (global frame) \[N].
    pub force: [Real; 3],
    /// Total moment on the rotor about the hub (global frame) [N·m].
    pub moment: [Real; 3],
    /// Thrust T = F·n \[N] (aerodynamic: the sum of the applied forces).
    pub thrust: Real,
    /// The force along n the hub receives \[N]: the thrust less the blades' inertial force of
    /// coning in time and plus their apparent weight (hinged and gimballed rotors; else T).
    pub hub_thrust: Real,
    /// Shaft torque Q (positive: the torque the shaft must supply) [N·m].
    pub torque: Real,
    /// Power P = ΩQ \[W].
    pub power: Real,
    /// Hub moment about x' [N·m].
    pub mx: Real,
    /// Hub moment about y' [N·m].
    pub my: Real,
    /// The aerodynamic moment about x', `moment`·x' [N·m] (equal to `mx` unless the flapping is
    /// computed).
    pub aero_mx: Real,
    /// The aerodynamic moment about y', `moment`·y' [N·m].
    pub aero_my: Real,
    /// Thrust coefficient T/(ρπR²(ΩR)²).
    pub ct: Real,
    /// Torque coefficient Q/(ρπR²(ΩR)²R).
    pub cq: Real,
    /// Power coefficient P/(ρπR²(ΩR)³).
    pub cp: Real,
    /// Hub moment coefficient about x', Mx/(ρπR²(ΩR)²R).
    pub cmx: Real,
    /// Hub moment coefficient about y', My/(ρπR²(ΩR)²R).
    pub cmy: Real,
    /// In-plane hub force H along −x' \[N].
    pub h_force: Real,
    /// In-plane hub force Y along y' \[N].
    pub y_force: Real,
    /// The flapping the rotor was evaluated at.
    pub flapping: FlapAngles,
    /// One blade's aerodynamic flap-moment and shear harmonics about the hinge.
    pub flap_moments: FlapMoments,
    /// The flap equation's residuals (β0, β1c, β1s rows) in units of ρπR²(ΩR)²R/N_b; zero
    /// for prescribed flapping.
    pub flap_residual: [Real; 3],
    /// The multi-blade flap accelerations β̈0, β̈1c, β̈1s [rad/s²] of a time-accurate run (zero
    /// when steady).
    pub flap_accelerations: [Real; 3],
    /// Propeller coefficients, for rotors marked as propellers.
    pub propeller: Option<PropellerCoefficients>,
    /// Turbine coefficients, for rotors marked as turbines whose advance speed (the wind) is
    /// known and positive.
    pub turbine: Option<TurbineCoefficients>,
    /// Reference density ρ (area-weighted mean over the disk cells) [kg/m³].
    pub density: Real,
    /// Number of disk cells.
    pub disk_cells: Real,
    /// Σ ΔS over the disk cells \[m²].
    pub disk_area: Real,
    /// Mean speed of the air through the disk against n, Σ ΔS (−u·n) / Σ ΔS, from the
    /// velocities the host passed [m/s]: the axial flight speed plus the induced velocity.
    pub inflow: Real,
}

/// The sums a rotor's loads are made of, so that parallel hosts can add them across ranks
/// (how they cross: `model::reduction`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PartialSums {
    /// Σ force on the blades (global frame) \[N].
    pub force: Vector3,
    /// Σ moment about the hub (global frame) [N·m].
    pub moment: Vector3,
    /// Σ shaft torque [N·m].
    pub torque: Real,
    /// Σ ρ ΔS [kg/m].
    pub density_area: Real,
    /// Σ ΔS \[m²].
    pub area: Real,
    /// Number of disk cells.
    pub cells: Real,
    /// N_b times one blade's flap-moment harmonics about the hinge:
    /// Σ (r − eR) dT' N_bΔS/(2πr) × (1, 2cos ψ, 2sin ψ) [N·m]; summed for computed flapping only.
    pub flap_moment: [Real; 3],
    /// N_b times one blade's normal-force harmonics: Σ dT' N_bΔS/(2πr) × (1, 2cos ψ, 2sin ψ)
    /// \[N]; summed for computed flapping only.
    pub flap_shear: [Real; 3],
    /// Σ ΔS (−u·n): the volume flow through the disk against n [m³/s].
    pub inflow_area: Real,
}

impl PartialSums {
    /// Adds one disk cell: its force on the blades `force` \[N], the normal and in-plane forces
    /// per unit span `dt`, `dq` [N/m] of one blade, at density `rho` and with the air crossing
    /// the disk at `inflow` = −u·n [m/s]; with `hinge_offset` (eR \[m], computed flapping only)
    /// the flap sums too.
    #[inline]
    pub fn add_cell(
        &mut self,
        cell: &DiskCell,
        force: &Vector3,
        (dt, dq): (Real, Real),
        hinge_offset: Option<Real>,
        (rho, inflow): (Real, Real),
    ) {
        self.add_loads(cell, force, (dt, dq), hinge_offset);
        self.density_area += rho * cell.area;
        self.area += cell.area;
        self.cells += 1.0;
        self.inflow_area += inflow * cell.area;
    }

    /// Adds one disk cell's loads only (force, moment, torque, the flap sums): what a
    /// tangent of the sums (their change with a control at a frozen flow) is made of.
    #[inline]
    pub fn add_loads(
        &mut self,
        cell: &DiskCell,
        force: &Vector3,
        (dt, dq): (Real, Real),
        hinge_offset: Option<Real>,
    ) {
        if let Some(offset) = hinge_offset {
            let shear = dt * cell.share;
            let moment = (cell.r - offset) * shear;
            let harmonics = [1.0, 2.0 * cell.cos_psi, 2.0 * cell.sin_psi];
            for (k, weight) in harmonics.into_iter().enumerate() {
                self.flap_moment[k] += moment * weight;
                self.flap_shear[k] += shear * weight;
            }
        }
        self.force += force;
        self.moment += cell.offset.cross(force);
        self.torque += dq * cell.r * cell.share;
    }

    /// These sums plus `scale` times the tangent `tangent` (whose density, area and cell
    /// terms are zero).
    pub fn along(&self, tangent: &PartialSums, scale: Real) -> PartialSums {
        let mut out = *self;
        out.force += tangent.force * scale;
        out.moment += tangent.moment * scale;
        out.torque += tangent.torque * scale;
        for k in 0..3 {
            out.flap_moment[k] += tangent.flap_moment[k] * scale;
            out.flap_shear[k] += tangent.flap_shear[k] * scale;
        }
        out
    }

    /// Adds another set of sums.
    pub fn merge(&mut self, other: &PartialSums) {
        self.force += other.force;
        self.moment += other.moment;
        self.torque += other.torque;
        self.density_area += other.density_area;
        self.area += other.area;
        self.cells += other.cells;
        self.inflow_area += other.inflow_area;
        for k in 0..3 {
            self.flap_moment[k] += other.flap_moment[k];
            self.flap_shear[k] += other.flap_shear[k];
        }
    }
}

/// What loads are taken at: the flapping, the rates (flapping rates, the hub's motion), the
/// flight speed along the axis for J and η [m/s], and whether the blades move in time (then
/// their accelerations enter the hub loads).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LoadsAt<'a> {
    /// The flapping evaluated.
    pub flapping: &'a Flapping,
    /// The flapping rates and the hub's motion.
    pub rates: &'a Rates,
    /// The rotor speed Ω [rad/s].
    pub speed: Real,
    /// The flight speed along the axis [m/s], if known.
    pub advance_speed: Option<Real>,
    /// The flap equations are followed in time.
    pub in_time: bool,
}

/// The loads of `rotor` with its disk at `frame` and its blades as `at` says, from (globally
/// summed) partial sums (`docs/theory/frames.md` eqs. 7–9, `docs/theory/flapping.md`
/// eqs. 8–9). `density`: the reference density when the host passed none (the
/// configuration's); otherwise the area-weighted mean is used.
pub(crate) fn finish(
    rotor: &Rotor,
    frame: &DiskFrame,
    at: &LoadsAt,
    sums: &PartialSums,
    density: Option<Real>,
) -> RotorLoads {
    let (force, moment) = (sums.force, sums.moment);
    let density = match density {
        Some(rho) => rho,
        None if sums.area > 0.0 => sums.density_area / sums.area,
        None => 0.0,
    };
    let radius = rotor.tip_radius();
    let area = PI * radius * radius;
    let tip_speed = at.speed * radius;
    let q_ref = density * area * tip_speed * tip_speed;
    let thrust = force.dot(&frame.normal);
    let torque = sums.torque;
    let power = at.speed * torque;
    let blade = blade_loads(rotor, frame, at, sums, q_ref * radius);
    let (mx, my) = (
        blade.hub_moment.dot(&frame.x_axis),
        blade.hub_moment.dot(&frame.y_axis),
    );
    let propeller = rotor.propeller.then(|| {
        let n = at.speed / TAU;
        let d = 2.0 * radius;
        let advance_ratio = at.advance_speed.map(|v| v / (n * d));
        PropellerCoefficients {
            ct: thrust / (density * n * n * d.powi(4)),
            cp: power / (density * n * n * n * d.powi(5)),
            advance_ratio,
            efficiency: at
                .advance_speed
                .filter(|_| power != 0.0)
                .map(|v| thrust * v / power),
        }
    });
    RotorLoads {
        force: force.into(),
        moment: moment.into(),
        thrust,
        hub_thrust: thrust + blade.hub_thrust_inertia,
        torque,
        power,
        mx,
        my,
        aero_mx: moment.dot(&frame.x_axis),
        aero_my: moment.dot(&frame.y_axis),
        ct: thrust / q_ref,
        cq: torque / (q_ref * radius),
        cp: power / (q_ref * tip_speed),
        cmx: mx / (q_ref * radius),
        cmy: my / (q_ref * radius),
        h_force: -force.dot(&frame.x_axis),
        y_force: force.dot(&frame.y_axis),
        flapping: FlapAngles::from(*at.flapping),
        flap_moments: blade.moments,
        flap_residual: blade.residual,
        flap_accelerations: blade.accelerations,
        propeller,
        turbine: rotor
            .turbine
            .then_some(at.advance_speed)
            .flatten()
            .filter(|v| *v > 0.0)
            .map(|v| {
                let q = 0.5 * density * area * v * v;
                TurbineCoefficients {
                    tip_speed_ratio: tip_speed / v,
                    cp: -power / (q * v),
                    ct: -thrust / q,
                }
            }),
        density,
        disk_cells: sums.cells,
        disk_area: sums.area,
        inflow: if sums.area > 0.0 {
            sums.inflow_area / sums.area
        } else {
            0.0
        },
    }
}

/// What the blades' motion makes of the loads.
struct BladeLoads {
    /// One blade's aerodynamic flap moments.
    moments: FlapMoments,
    /// The moment the hub transmits (global) [N·m].
    hub_moment: Vector3,
    /// The hub's force along n beyond the aerodynamic thrust \[N].
    hub_thrust_inertia: Real,
    /// The flap equation's residuals in units of `moment_scale`/N_b.
    residual: [Real; 3],
    /// β̈0, β̈1c, β̈1s [rad/s²] (zero in a steady run).
    accelerations: [Real; 3],
}

/// The flap harmonics, the residuals of the flap equation, the blades' accelerations in time,
/// and the hub's moment and extra thrust; with prescribed flapping the hub moment is the
/// aerodynamic one. `moment_scale` is ρπR²(ΩR)²R.
fn blade_loads(
    rotor: &Rotor,
    frame: &DiskFrame,
    at: &LoadsAt,
    sums: &PartialSums,
    moment_scale: Real,
) -> BladeLoads {
    let flap = rotor.flap_settings();
    let per_blade = 1.0 / rotor.blades as Real;
    let moments = FlapMoments {
        moment: sums.flap_moment.map(|m| m * per_blade),
        shear: sums.flap_shear.map(|s| s * per_blade),
    };
    if !flap.is_computed() {
        return BladeLoads {
            moments,
            hub_moment: sums.moment,
            hub_thrust_inertia: 0.0,
            residual: [0.0; 3],
            accelerations: [0.0; 3],
        };
    }
    let hub = HubRates::of(at.rates, frame);
    let omega = at.speed;
    let residual = flap.residuals(at.flapping, &moments, omega, &hub);
    let accelerations = if at.in_time && flap.inertia > 0.0 {
        flap.accelerations((at.flapping, &at.rates.flap), &moments, omega, &hub)
    } else {
        [0.0; 3]
    };
    let motion = BladeMotion {
        flapping: *at.flapping,
        rates: at.rates.flap,
        accelerations,
    };
    let axes = (frame.x_axis, frame.tangential(0.0), frame.normal);
    let flap_reference = moment_scale * per_blade;
    BladeLoads {
        moments,
        hub_moment: flap.hub_moment((rotor.blades, &motion), &moments, omega, &hub, axes),
        hub_thrust_inertia: flap.hub_thrust_inertia(rotor.blades, &motion, &hub),
        residual: if flap_reference > 0.0 {
            residual.map(|r| r / flap_reference)
        } else {
            [0.0; 3]
        },
        accelerations,
    }
}
