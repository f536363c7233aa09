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

    /// The two cells whose centres bracket `x` and the weight of the second (linear
    /// interpolation between centres, held constant beyond the outer centres); `None` outside
    /// the faces.
    fn bracket(&self, x: Real) -> Option<(usize, usize, Real)> {
        let last = self.cells() - 1;
        if !(self.faces[0] <= x && x <= self.faces[last + 1]) {
            return None;
        }
        // The first cell whose centre lies above x.
        let (mut above, mut end) = (0, last + 1);
        while above < end {
            let mid = (above + end) / 2;
            if self.centre(mid) <= x {
                above = mid + 1;
            } else {
                end = mid;
            }
        }
        Some(match above {
            0 => (0, 0, 0.0),
            a if a > last => (last, last, 0.0),
            a => {
                let (lo, hi) = (self.centre(a - 1), self.centre(a));
                (a - 1, a, (x - lo) / (hi - lo))
            }
        })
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

    /// The cell-centre field `values` (`components` per cell) at `point` [m], interpolated
    /// trilinearly between cell centres; `None` outside the grid.
    pub fn interpolate(
        &self,
        values: &[Real],
        components: usize,
        point: [Real; 3],
    ) -> Option<Vec<Real>> {
        let [bx, by, bz] = [0, 1, 2].map(|d| self.axes[d].bracket(point[d]));
        let ((i0, i1, wx), (j0, j1, wy), (k0, k1, wz)) = (bx?, by?, bz?);
        let mut out = vec![0.0; components];
        for (k, fz) in [(k0, 1.0 - wz), (k1, wz)] {
            for (j, fy) in [(j0, 1.0 - wy), (j1, wy)] {
                for (i, fx) in [(i0, 1.0 - wx), (i1, wx)] {
                    let c = self.cell(i, j, k);
                    for (o, v) in out.iter_mut().zip(&values[components * c..]) {
                        *o += fx * fy * fz * v;
                    }
                }
            }
        }
        Some(out)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A stretched grid reproduces a linear field exactly between the cell centres, holds it
    /// constant beyond the outer centres, and has no value outside its faces.
    #[test]
    fn interpolation_is_exact_for_linear_fields() {
        let axis = |lo, hi| Axis::stretched(lo, hi, -0.5, 0.5, 0.1, 1.2).unwrap();
        let grid = Grid {
            axes: [axis(-3.0, 2.0), axis(-2.0, 2.0), axis(-1.0, 4.0)],
        };
        let (centres, ..) = grid.cell_arrays();
        let field = |x: &[Real]| [1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2], -x[2]];
        let values: Vec<Real> = centres.chunks(3).flat_map(field).collect();
        for point in [[0.03, -0.41, 0.27], [1.2, 0.9, -0.6], [-2.1, 1.3, 2.9]] {
            let got = grid.interpolate(&values, 2, point).unwrap();
            let want = field(&point);
            assert!((got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12);
        }
        let last = grid.axes[0].centre(grid.axes[0].cells() - 1);
        let beyond = grid.interpolate(&values, 2, [1.99, 0.0, 0.0]).unwrap();
        assert!((beyond[0] - field(&[last, 0.0, 0.0])[0]).abs() < 1e-12);
        assert!(grid.interpolate(&values, 2, [2.01, 0.0, 0.0]).is_none());
    }
}
