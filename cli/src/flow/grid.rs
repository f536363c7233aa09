//! The built-in solver's mesh: a rectilinear Cartesian grid, uniform in a core box around the
//! rotors and stretched geometrically toward the domain boundaries.

use crate::error::{Error, Result};
use vbm::math::Real;

/// The face coordinates of one axis (n cells, n + 1 faces), ascending.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub faces: Vec<Real>,
}

impl Axis {
    /// Uniform spacing `h` over [core_lo, core_hi] (widened to whole cells), cells growing by
    /// `growth` per cell outward until `lo` and `hi` are reached (the last cell is cut there).
    pub fn stretched(
        lo: Real,
        hi: Real,
        core_lo: Real,
        core_hi: Real,
        h: Real,
        growth: Real,
    ) -> Result<Axis> {
        if !(lo < core_lo && core_lo < core_hi && core_hi < hi && h > 0.0 && growth >= 1.0) {
            return Err(Error::Case(format!(
                "grid axis: need lo < core_lo < core_hi < hi, h > 0, growth ≥ 1; got {lo}, {core_lo}, {core_hi}, {hi}, h = {h}, growth = {growth}"
            )));
        }
        let cells = ((core_hi - core_lo) / h).ceil() as usize;
        let start = 0.5 * (core_lo + core_hi) - 0.5 * cells as Real * h;
        let mut faces: Vec<Real> = (0..=cells).map(|i| start + i as Real * h).collect();
        let mut step = h;
        let mut left = Vec::new();
        let mut x = faces[0];
        while x > lo {
            step *= growth;
            x = (x - step).max(lo);
            if x - lo < 0.3 * step {
                x = lo;
            }
            left.push(x);
        }
        step = h;
        let mut x = *faces.last().expect("cells ≥ 1");
        while x < hi {
            step *= growth;
            x = (x + step).min(hi);
            if hi - x < 0.3 * step {
                x = hi;
            }
            faces.push(x);
        }
        left.reverse();
        left.extend(faces);
        Ok(Axis { faces: left })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.faces.len() - 1
    }

    /// Centre of cell i.
    #[inline]
    pub fn centre(&self, i: usize) -> Real {
        0.5 * (self.faces[i] + self.faces[i + 1])
    }

    /// Width of cell i.
    #[inline]
    pub fn width(&self, i: usize) -> Real {
        self.faces[i + 1] - self.faces[i]
    }
}

/// A rectilinear grid: three axes; cell (i, j, k) has index i + nx (j + ny k).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub axes: [Axis; 3],
}

impl Grid {
    /// Cells per axis.
    pub fn dims(&self) -> [usize; 3] {
        [
            self.axes[0].cells(),
            self.axes[1].cells(),
            self.axes[2].cells(),
        ]
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        let [a, b, c] = self.dims();
        a * b * c
    }

    /// Index of cell (i, j, k).
    #[inline]
    pub fn cell(&self, i: usize, j: usize, k: usize) -> usize {
        let [nx, ny, _] = self.dims();
        i + nx * (j + ny * k)
    }

    /// Cell centres (3n interleaved), volumes (n), box minima and maxima (3n each).
    pub fn cell_arrays(&self) -> (Vec<Real>, Vec<Real>, Vec<Real>, Vec<Real>) {
        let [nx, ny, nz] = self.dims();
        let n = nx * ny * nz;
        let (mut centres, mut volumes) = (Vec::with_capacity(3 * n), Vec::with_capacity(n));
        let (mut min, mut max) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
        let [ax, ay, az] = &self.axes;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    centres.extend([ax.centre(i), ay.centre(j), az.centre(k)]);
                    volumes.push(ax.width(i) * ay.width(j) * az.width(k));
                    min.extend([ax.faces[i], ay.faces[j], az.faces[k]]);
                    max.extend([ax.faces[i + 1], ay.faces[j + 1], az.faces[k + 1]]);
                }
            }
        }
        (centres, volumes, min, max)
    }
}

/// Faces per axis of the velocity component `d` (n_d + 1 along d).
#[inline(always)]
pub(crate) fn face_dims(dims: [usize; 3], d: usize) -> [usize; 3] {
    let mut f = dims;
    f[d] += 1;
    f
}

/// Number of faces of component `d`.
pub(crate) fn face_count(dims: [usize; 3], d: usize) -> usize {
    let f = face_dims(dims, d);
    f[0] * f[1] * f[2]
}

/// Index of the `d`-face at lattice position `q`.
#[inline(always)]
pub(crate) fn face_index(dims: [usize; 3], d: usize, q: [usize; 3]) -> usize {
    let f = face_dims(dims, d);
    q[0] + f[0] * (q[1] + f[1] * q[2])
}

/// Lattice position of `d`-face `index`.
#[inline(always)]
pub(crate) fn face_position(dims: [usize; 3], d: usize, index: usize) -> [usize; 3] {
    let f = face_dims(dims, d);
    [index % f[0], (index / f[0]) % f[1], index / (f[0] * f[1])]
}
