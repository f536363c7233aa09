//! The math types vbm uses: f64 nalgebra vectors, so that signatures read like the physics.

/// Scalar type of every computation [f64].
pub type Real = f64;
/// A 3-vector in the host's global frame [SI units].
pub type Vector3 = nalgebra::Vector3<Real>;
/// A point in the host's global frame \[m].
pub type Point3 = nalgebra::Point3<Real>;
/// A rotation of the global frame.
pub type Rotation3 = nalgebra::Rotation3<Real>;

/// The `i`-th 3-vector of an interleaved array `x0, y0, z0, x1, …`.
#[inline]
pub fn vector_at(values: &[Real], i: usize) -> Vector3 {
    Vector3::new(values[3 * i], values[3 * i + 1], values[3 * i + 2])
}
