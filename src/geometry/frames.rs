//! The disk frame of a rotor (`docs/theory/frames.md` eqs. 1–4): centre, axes x', y' and normal n, and the sense of
//! rotation that defines the azimuth.

use serde::{Deserialize, Serialize};

use crate::util::math::{Point3, Real, Rotation3, Vector3};

/// Sense of rotation of the blades about the disk normal n.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationSense {
    /// Right-handed about n (counter-clockwise seen from the +n side).
    #[default]
    Ccw,
    /// Left-handed about n (clockwise seen from the +n side).
    Cw,
}

impl RotationSense {
    /// +1 for ccw, −1 for cw.
    pub fn sign(self) -> Real {
        match self {
            RotationSense::Ccw => 1.0,
            RotationSense::Cw => -1.0,
        }
    }
}

/// Where a point lies in a disk frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskPosition {
    /// Distance from the axis, in the disk plane \[m].
    pub r: Real,
    /// Azimuth ψ \[rad] from x', in the sense of rotation, in (−π, π].
    pub psi: Real,
    /// Height above the disk plane along n \[m].
    pub h: Real,
}

/// A rotor's disk frame: natural orientation n = +z, turned first by the pitch angle about the
/// global Y axis, then by the bank angle about the turned x' axis (right-hand rule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskFrame {
    /// Disk centre (hub) \[m].
    pub centre: Point3,
    /// In-plane axis x' (azimuth origin).
    pub x_axis: Vector3,
    /// In-plane axis y' = n × x'.
    pub y_axis: Vector3,
    /// Disk normal n: the direction of the thrust on the rotor.
    pub normal: Vector3,
    /// Sense of rotation.
    pub sense: RotationSense,
}

impl DiskFrame {
    /// The frame from pitch and bank angles \[rad].
    pub fn from_angles(centre: Point3, pitch: Real, bank: Real, sense: RotationSense) -> Self {
        let rotation = Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), bank);
        DiskFrame {
            centre,
            x_axis: rotation * Vector3::x(),
            y_axis: rotation * Vector3::y(),
            normal: rotation * Vector3::z(),
            sense,
        }
    }

    /// The pitch and bank angles \[rad] that turn +z into `normal` (which need not be unit).
    /// `None` for a zero or non-finite vector.
    pub fn angles_from_normal(normal: Vector3) -> Option<(Real, Real)> {
        let n = normal.try_normalize(1e-300)?;
        // n = R_y(pitch) R_x(bank) z = (sin p cos b, −sin b, cos p cos b).
        let bank = (-n.y).clamp(-1.0, 1.0).asin();
        let pitch = n.x.atan2(n.z);
        Some((pitch, bank))
    }

    /// The position of point `x` in this frame.
    #[inline]
    pub fn position(&self, x: &Point3) -> DiskPosition {
        let d = x - self.centre;
        let a = self.x_axis.dot(&d);
        let b = self.y_axis.dot(&d);
        DiskPosition {
            r: (a * a + b * b).sqrt(),
            psi: (self.sense.sign() * b).atan2(a),
            h: self.normal.dot(&d),
        }
    }

    /// Unit radial vector r̂ at azimuth ψ \[rad].
    #[inline]
    pub fn radial(&self, psi: Real) -> Vector3 {
        let (s, c) = psi.sin_cos();
        self.x_axis * c + self.y_axis * (self.sense.sign() * s)
    }

    /// Unit tangential vector ψ̂ at azimuth ψ \[rad]: the direction the blade moves.
    #[inline]
    pub fn tangential(&self, psi: Real) -> Vector3 {
        let (s, c) = psi.sin_cos();
        self.x_axis * (-s) + self.y_axis * (self.sense.sign() * c)
    }
}
