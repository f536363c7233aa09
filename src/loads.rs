//! Rotor loads and coefficients (SPEC §2), summed from exactly the forces applied as sources.
//!
//! With A = πR² and V_tip = ΩR: CT = T/(ρAV_tip²), CQ = Q/(ρAV_tip²R), CP = P/(ρAV_tip³),
//! CMx = Mx/(ρAV_tip²R), CMy = My/(ρAV_tip²R); propeller-style CT = T/(ρn²D⁴),
//! CP = P/(ρn³D⁵), J = V/(nD), η = TV/P. ρ is the configuration's density, or the
//! area-weighted mean over the disk cells of the densities the host passed.

use std::f64::consts::{PI, TAU};

use serde::Serialize;

use crate::math::{Real, Vector3};
use crate::rotor::{DiskCell, Rotor};

/// Number of values in a rotor's partial sums (see [`partial_sums`]).
pub const PARTIAL_SUMS: usize = 10;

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

/// The loads of one rotor from one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RotorLoads {
    /// Total force on the rotor (global frame) [N].
    pub force: [Real; 3],
    /// Total moment on the rotor about the hub (global frame) [N·m].
    pub moment: [Real; 3],
    /// Thrust T = F·n [N].
    pub thrust: Real,
    /// Shaft torque Q (positive: the torque the shaft must supply) [N·m].
    pub torque: Real,
    /// Power P = ΩQ [W].
    pub power: Real,
    /// Hub moment about x' [N·m].
    pub mx: Real,
    /// Hub moment about y' [N·m].
    pub my: Real,
    pub ct: Real,
    pub cq: Real,
    pub cp: Real,
    pub cmx: Real,
    pub cmy: Real,
    /// Propeller coefficients, for rotors marked as propellers.
    pub propeller: Option<PropellerCoefficients>,
    /// Reference density ρ (area-weighted mean over the disk cells) [kg/m³].
    pub density: Real,
    /// Number of disk cells.
    pub disk_cells: Real,
    /// Σ ΔS over the disk cells [m²].
    pub disk_area: Real,
}

/// The sums a rotor's loads are made of, in a fixed order, so that parallel hosts can add them
/// across ranks: force (3), moment (3), torque, Σ ρΔS, Σ ΔS, cell count.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PartialSums(pub [Real; PARTIAL_SUMS]);

impl PartialSums {
    /// Adds one disk cell: its force on the blades `force` [N], in-plane force per unit span
    /// `dq` [N/m] of one of `blades` blades, at density `rho`.
    #[inline]
    pub fn add_cell(
        &mut self,
        cell: &DiskCell,
        force: &Vector3,
        dq: Real,
        blades: Real,
        rho: Real,
    ) {
        let s = &mut self.0;
        let m = cell.offset.cross(force);
        s[0] += force.x;
        s[1] += force.y;
        s[2] += force.z;
        s[3] += m.x;
        s[4] += m.y;
        s[5] += m.z;
        s[6] += blades * dq * cell.area / TAU;
        s[7] += rho * cell.area;
        s[8] += cell.area;
        s[9] += 1.0;
    }

    /// Adds another set of sums.
    pub fn merge(&mut self, other: &PartialSums) {
        for (a, b) in self.0.iter_mut().zip(&other.0) {
            *a += b;
        }
    }
}

/// The loads from (globally summed) partial sums. `density`: the reference density when the
/// host passed none (the configuration's); otherwise the area-weighted mean is used.
pub fn finish(rotor: &Rotor, sums: &PartialSums, density: Option<Real>) -> RotorLoads {
    let s = &sums.0;
    let frame = &rotor.frame;
    let force = Vector3::new(s[0], s[1], s[2]);
    let moment = Vector3::new(s[3], s[4], s[5]);
    let density = match density {
        Some(rho) => rho,
        None if s[8] > 0.0 => s[7] / s[8],
        None => 0.0,
    };
    let radius = rotor.tip_radius();
    let area = PI * radius * radius;
    let tip_speed = rotor.omega * radius;
    let q_ref = density * area * tip_speed * tip_speed;
    let thrust = force.dot(&frame.normal);
    let torque = s[6];
    let power = rotor.omega * torque;
    let (mx, my) = (moment.dot(&frame.x_axis), moment.dot(&frame.y_axis));
    let propeller = rotor.propeller.then(|| {
        let n = rotor.omega / TAU;
        let d = 2.0 * radius;
        let advance_ratio = rotor.advance_speed.map(|v| v / (n * d));
        PropellerCoefficients {
            ct: thrust / (density * n * n * d.powi(4)),
            cp: power / (density * n * n * n * d.powi(5)),
            advance_ratio,
            efficiency: rotor
                .advance_speed
                .filter(|_| power != 0.0)
                .map(|v| thrust * v / power),
        }
    });
    RotorLoads {
        force: force.into(),
        moment: moment.into(),
        thrust,
        torque,
        power,
        mx,
        my,
        ct: thrust / q_ref,
        cq: torque / (q_ref * radius),
        cp: power / (q_ref * tip_speed),
        cmx: mx / (q_ref * radius),
        cmy: my / (q_ref * radius),
        propeller,
        density,
        disk_cells: s[9],
        disk_area: s[8],
    }
}
