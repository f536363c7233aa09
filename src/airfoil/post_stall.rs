//! Post-stall extension of attached-flow tables to the full circle α ∈ [−180°, 180°].
//!
//! Each curve is extended on its own beyond its last (and before its first) tabulated angle
//! α_s, starting from the tabulated value there, so the extension is continuous at the joins:
//!
//! - from α_s to ±90° — Viterna–Corrigan, with the constants fitted to the join point:
//!   Cl = A1 sin 2α + A2 cos²α / sin α, A1 = Cd_max / 2,
//!   A2 = (Cl_s − Cd_max sin α_s cos α_s) sin α_s / cos² α_s;
//!   Cd = Cd_max sin²α + B2 cos α, B2 = (Cd_s − Cd_max sin² α_s) / cos α_s;
//! - from ±90° to ±180° — a flat plate: Cl = (Cd_max / 2) sin 2α,
//!   Cd = Cd_max sin²α + Cd_reverse cos²α.
//!
//! Both pieces give Cl = 0, Cd = Cd_max at ±90°, and the flat plate is periodic, so the curves
//! are continuous at ±90° and across ±180°. Cm follows a flat plate with its centre of pressure
//! at mid-chord, Cm = −Cd_max sin α / 4, plus the join offset (Cm_s minus that), fading
//! linearly to zero at ±90°. A join at or beyond ±90° (or on the wrong side of 0°) uses the flat
//! plate plus a join offset that fades linearly to zero at ±180° (±90° for the wrong side).

use serde::{Deserialize, Serialize};
use serde_json::json;

use super::coefficient::Curve;
use super::table::Airfoil;

/// Parameters of the post-stall model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PostStall {
    /// Drag coefficient of the section normal to the flow (α = 90°) [-]; 2.0 for a 2-D plate.
    pub cd_max: f64,
    /// Drag coefficient in reversed flow (α = 180°) [-].
    pub cd_reverse: f64,
    /// Angle step of the generated points \[deg].
    pub step_deg: f64,
}

impl Default for PostStall {
    fn default() -> Self {
        PostStall {
            cd_max: 2.0,
            cd_reverse: 0.05,
            step_deg: 2.0,
        }
    }
}

/// Which coefficient a curve holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coefficient {
    /// Lift coefficient Cl.
    Lift,
    /// Drag coefficient Cd.
    Drag,
    /// Pitching-moment coefficient Cm (quarter chord).
    Moment,
}

fn sin_deg(a: f64) -> f64 {
    exact_quarter(a, f64::sin, |q| [0.0, 1.0, 0.0, -1.0][q])
}

fn cos_deg(a: f64) -> f64 {
    exact_quarter(a, f64::cos, |q| [1.0, 0.0, -1.0, 0.0][q])
}

/// Evaluates a trigonometric function of `a` [deg], exactly at multiples of 90°.
fn exact_quarter(a: f64, f: fn(f64) -> f64, at_quarter: fn(usize) -> f64) -> f64 {
    let quarters = a / 90.0;
    if quarters.fract() == 0.0 {
        at_quarter(quarters.rem_euclid(4.0) as usize)
    } else {
        f(a.to_radians())
    }
}

impl PostStall {
    /// Flat-plate value of a coefficient at `alpha` \[deg].
    pub fn flat_plate(&self, kind: Coefficient, alpha: f64) -> f64 {
        let (s, c) = (sin_deg(alpha), cos_deg(alpha));
        match kind {
            Coefficient::Lift => self.cd_max * s * c,
            Coefficient::Drag => self.cd_max * s * s + self.cd_reverse * c * c,
            Coefficient::Moment => -0.25 * self.cd_max * s,
        }
    }

    /// The extended value at `alpha` \[deg] beyond a join at (`join_alpha` \[deg], `join_value`),
    /// on the side of the join that `alpha` lies on (α beyond the join, away from 0°).
    pub fn beyond(&self, kind: Coefficient, join_alpha: f64, join_value: f64, alpha: f64) -> f64 {
        let side = if alpha >= join_alpha { 1.0 } else { -1.0 };
        let quarter = 90.0 * side;
        let viterna_range = side * join_alpha > 0.0 && side * join_alpha < 90.0;
        if !viterna_range {
            // Flat plate plus a fading join offset.
            let end = if side * join_alpha >= 90.0 {
                180.0 * side
            } else {
                quarter
            };
            let fade = ((end - alpha) / (end - join_alpha)).clamp(0.0, 1.0);
            let offset = join_value - self.flat_plate(kind, join_alpha);
            return self.flat_plate(kind, alpha) + offset * fade;
        }
        if side * alpha >= 90.0 {
            return self.flat_plate(kind, alpha);
        }
        let (s, c) = (sin_deg(alpha), cos_deg(alpha));
        let (ss, cs) = (sin_deg(join_alpha), cos_deg(join_alpha));
        match kind {
            Coefficient::Lift => {
                let a1 = 0.5 * self.cd_max;
                let a2 = (join_value - self.cd_max * ss * cs) * ss / (cs * cs);
                a1 * 2.0 * s * c + a2 * c * c / s
            }
            Coefficient::Drag => {
                let b2 = (join_value - self.cd_max * ss * ss) / cs;
                self.cd_max * s * s + b2 * c
            }
            Coefficient::Moment => {
                let fade = (quarter - alpha) / (quarter - join_alpha);
                let offset = join_value - self.flat_plate(kind, join_alpha);
                self.flat_plate(kind, alpha) + offset * fade
            }
        }
    }

    /// Extends one curve to [−180°, 180°]; a curve that already spans it is returned as is.
    pub fn extend_curve(&self, kind: Coefficient, curve: &Curve) -> Curve {
        let n = curve.alpha_deg.len();
        let (lo, hi) = (curve.alpha_deg[0], curve.alpha_deg[n - 1]);
        if lo == -180.0 && hi == 180.0 {
            return curve.clone();
        }
        let (v_lo, v_hi) = (curve.value[0], curve.value[n - 1]);
        let step = self.step_deg;
        // Points on multiples of the step, strictly beyond the joins, and ±180°.
        let above: Vec<f64> = grid_between(hi, 180.0, step);
        let below: Vec<f64> = grid_between(-180.0, lo, step);
        let mut out = Curve {
            reynolds: curve.reynolds,
            mach: curve.mach,
            alpha_deg: Vec::with_capacity(n + above.len() + below.len()),
            value: Vec::with_capacity(n + above.len() + below.len()),
        };
        let at_180 = if hi < 180.0 {
            self.beyond(kind, hi, v_hi, 180.0)
        } else {
            v_hi
        };
        for &a in &below {
            let v = if a == -180.0 {
                at_180
            } else {
                self.beyond(kind, lo, v_lo, a)
            };
            out.alpha_deg.push(a);
            out.value.push(v);
        }
        out.alpha_deg.extend_from_slice(&curve.alpha_deg);
        out.value.extend_from_slice(&curve.value);
        if lo == -180.0 && hi < 180.0 {
            // Keep the curve periodic: the value at +180° is the tabulated one at −180°.
            for &a in &above {
                out.alpha_deg.push(a);
                out.value.push(if a == 180.0 {
                    v_lo
                } else {
                    self.beyond(kind, hi, v_hi, a)
                });
            }
        } else {
            for &a in &above {
                out.alpha_deg.push(a);
                out.value.push(self.beyond(kind, hi, v_hi, a));
            }
        }
        out
    }

    /// A record of this model for provenance metadata.
    pub fn describe(&self) -> serde_json::Value {
        json!({
            "model": "Viterna-Corrigan to +/-90 deg, flat plate beyond (vbm post_stall)",
            "cd_max": self.cd_max,
            "cd_reverse": self.cd_reverse,
            "step_deg": self.step_deg,
        })
    }
}

/// Multiples of `step` strictly between `from` and `to`, plus `to` or `from` where that is ±180.
fn grid_between(from: f64, to: f64, step: f64) -> Vec<f64> {
    let mut points = Vec::new();
    if from == -180.0 && to > -180.0 {
        points.push(-180.0);
    }
    let mut k = (from / step).floor() as i64 + 1;
    while (k as f64) * step < to {
        let a = k as f64 * step;
        if a > from {
            points.push(a);
        }
        k += 1;
    }
    if to == 180.0 && from < 180.0 {
        points.push(180.0);
    }
    points
}

/// Extends every curve of an airfoil to the full circle and records the model in its provenance.
pub fn extend(airfoil: &Airfoil, model: &PostStall) -> Airfoil {
    let [cl, cd, cm] = airfoil.to_curves();
    let ext = |kind, curves: Vec<Curve>| -> Vec<Curve> {
        curves.iter().map(|c| model.extend_curve(kind, c)).collect()
    };
    let mut provenance = airfoil.provenance().clone();
    provenance.post_stall = Some(model.describe());
    Airfoil::new(
        airfoil.name(),
        ext(Coefficient::Lift, cl),
        ext(Coefficient::Drag, cd),
        ext(Coefficient::Moment, cm),
        provenance,
    )
    .expect("extending valid curves keeps them valid")
}
