//! The pressure Poisson equation of the flow solver, L p = b on a rectilinear grid, with
//! (L p)_c = Σ_faces A/δ (p_c − p_nb): no term across inlet and wall faces (Neumann), p_nb = 0
//! across outlet faces at half a cell (Dirichlet). Solved by conjugate gradients preconditioned
//! with one geometric multigrid V-cycle: cells paired along every axis (an odd last cell joins
//! its neighbour's pair), the operator rediscretised on each coarse grid, residuals summed into
//! coarse cells, corrections injected back; damped Jacobi smoothing.

use rayon::prelude::*;

use super::grid::{Axis, Grid};
use super::solver::Side;
use crate::math::Real;

/// Fewest values per parallel task: smaller arrays (coarse levels) stay on one thread, where
/// splitting them would cost more in scheduling than it saves.
const MIN_LEN: usize = 8192;
/// Smallest number of cells of a level worth coarsening further.
const COARSEST: usize = 64;
/// Jacobi damping and sweeps per level (before and after the coarse correction).
const OMEGA: Real = 0.8;
/// Jacobi sweeps standing in for a solve on the coarsest level (at most 64 cells).
const COARSE_SWEEPS: usize = 300;
const SWEEPS: usize = 3;

/// One level: the operator's coefficients per cell and the map to the next coarser level.
#[derive(Clone, Debug)]
struct Level {
    dims: [usize; 3],
    /// Per cell: coefficients to the (−x, +x, −y, +y, −z, +z) neighbours (0 where none).
    coefficients: Vec<[Real; 6]>,
    diagonal: Vec<Real>,
    /// Coarse cell of each cell (empty on the coarsest level).
    parent: Vec<u32>,
}

/// The Poisson operator on a grid and its multigrid hierarchy.
#[derive(Clone, Debug)]
pub struct Poisson {
    levels: Vec<Level>,
}

impl Poisson {
    /// The operator on `grid` with the given domain sides.
    pub fn new(grid: &Grid, sides: [[Side; 2]; 3]) -> Self {
        let mut levels = Vec::new();
        let mut current = grid.clone();
        loop {
            let mut level = discretise(&current, sides);
            let coarse = coarsen(&current);
            if current.cell_count() <= COARSEST || coarse.cell_count() == current.cell_count() {
                levels.push(level);
                break;
            }
            level.parent = parents(&current, &coarse);
            levels.push(level);
            current = coarse;
        }
        Poisson { levels }
    }

    /// (L x)
    pub fn apply(&self, x: &[Real], out: &mut [Real]) {
        apply(&self.levels[0], x, out);
    }

    /// Solves L x = b to `tolerance` × |b| by multigrid-preconditioned conjugate gradients,
    /// starting from `x`. Returns the iterations, or None if the iteration broke down.
    pub fn solve(
        &self,
        b: &[Real],
        x: &mut [Real],
        tolerance: Real,
        max_iterations: usize,
    ) -> Option<usize> {
        let n = b.len();
        let mut ax = vec![0.0; n];
        self.apply(x, &mut ax);
        let mut r: Vec<Real> = b
            .par_iter()
            .zip(ax.par_iter())
            .map(|(b, a)| b - a)
            .collect();
        let norm_b = norm(b).max(1e-300);
        let mut z = vec![0.0; n];
        self.precondition(&r, &mut z);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        for iteration in 0..max_iterations {
            if norm(&r) <= tolerance * norm_b {
                return Some(iteration);
            }
            self.apply(&p, &mut ax);
            let pap = dot(&p, &ax);
            if pap.is_nan() || pap <= 0.0 {
                return None;
            }
            let alpha = rz / pap;
            x.par_iter_mut()
                .zip(p.par_iter())
                .with_min_len(MIN_LEN)
                .for_each(|(x, p)| *x += alpha * p);
            r.par_iter_mut()
                .zip(ax.par_iter())
                .with_min_len(MIN_LEN)
                .for_each(|(r, a)| *r -= alpha * a);
            self.precondition(&r, &mut z);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            p.par_iter_mut()
                .zip(z.par_iter())
                .with_min_len(MIN_LEN)
                .for_each(|(p, z)| *p = z + beta * *p);
        }
        (norm(&r) <= tolerance * norm_b).then_some(max_iterations)
    }

    /// z ≈ L⁻¹ r by one V-cycle from z = 0 (a symmetric cycle, so CG stays valid).
    fn precondition(&self, r: &[Real], z: &mut [Real]) {
        z.fill(0.0);
        self.cycle(0, r, z);
    }

    fn cycle(&self, k: usize, b: &[Real], x: &mut [Real]) {
        let level = &self.levels[k];
        if k + 1 == self.levels.len() {
            for _ in 0..COARSE_SWEEPS {
                jacobi(level, b, x);
            }
            return;
        }
        for _ in 0..SWEEPS {
            jacobi(level, b, x);
        }
        let n = b.len();
        let mut ax = vec![0.0; n];
        apply(level, x, &mut ax);
        let coarse_n = self.levels[k + 1].diagonal.len();
        let mut coarse_b = vec![0.0; coarse_n];
        for c in 0..n {
            coarse_b[level.parent[c] as usize] += b[c] - ax[c];
        }
        let mut coarse_x = vec![0.0; coarse_n];
        self.cycle(k + 1, &coarse_b, &mut coarse_x);
        // With constant interpolation the Galerkin coarse operator is twice the rediscretised
        // one (4 fine faces of area A/4 at half the spacing per coarse face): halve the correction.
        x.par_iter_mut()
            .zip(level.parent.par_iter())
            .with_min_len(MIN_LEN)
            .for_each(|(x, &p)| *x += 0.5 * coarse_x[p as usize]);
        for _ in 0..SWEEPS {
            jacobi(level, b, x);
        }
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.par_iter()
        .zip(b.par_iter())
        .with_min_len(MIN_LEN)
        .map(|(a, b)| a * b)
        .sum()
}

fn norm(a: &[Real]) -> Real {
    dot(a, a).sqrt()
}

/// Neighbour offsets in the order of `Level::coefficients`.
fn neighbour(dims: [usize; 3], c: usize, m: usize) -> usize {
    let (nx, ny) = (dims[0], dims[1]);
    match m {
        0 => c - 1,
        1 => c + 1,
        2 => c - nx,
        3 => c + nx,
        4 => c - nx * ny,
        _ => c + nx * ny,
    }
}

fn apply(level: &Level, x: &[Real], out: &mut [Real]) {
    let dims = level.dims;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(c, o)| {
            let coefficients = &level.coefficients[c];
            let mut sum = level.diagonal[c] * x[c];
            for (m, &a) in coefficients.iter().enumerate() {
                if a != 0.0 {
                    sum -= a * x[neighbour(dims, c, m)];
                }
            }
            *o = sum;
        });
}

/// One damped Jacobi sweep on L x = b.
fn jacobi(level: &Level, b: &[Real], x: &mut [Real]) {
    let dims = level.dims;
    let old = x.to_vec();
    x.par_iter_mut()
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(c, x)| {
            let mut off = 0.0;
            for (m, &a) in level.coefficients[c].iter().enumerate() {
                if a != 0.0 {
                    off += a * old[neighbour(dims, c, m)];
                }
            }
            let jacobi = (b[c] + off) / level.diagonal[c];
            *x = (1.0 - OMEGA) * old[c] + OMEGA * jacobi;
        });
}

/// The operator's coefficients on `grid`.
fn discretise(grid: &Grid, sides: [[Side; 2]; 3]) -> Level {
    let dims = grid.dims();
    let [nx, ny, _] = dims;
    let n = grid.cell_count();
    let mut coefficients = vec![[0.0; 6]; n];
    let mut diagonal = vec![0.0; n];
    coefficients
        .par_iter_mut()
        .zip(diagonal.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(c, (coef, diag))| {
            let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
            for a in 0..3 {
                let axis = &grid.axes[a];
                let (e1, e2) = ((a + 1) % 3, (a + 2) % 3);
                let area = grid.axes[e1].width(q[e1]) * grid.axes[e2].width(q[e2]);
                for high in [false, true] {
                    let at_boundary = if high { q[a] + 1 == dims[a] } else { q[a] == 0 };
                    if at_boundary {
                        if sides[a][high as usize] == Side::Outlet {
                            *diag += area / (0.5 * axis.width(q[a]));
                        }
                        continue;
                    }
                    let nb = if high { q[a] + 1 } else { q[a] - 1 };
                    let k = area / (axis.centre(q[a]) - axis.centre(nb)).abs();
                    coef[2 * a + high as usize] = k;
                    *diag += k;
                }
            }
        });
    Level {
        dims,
        coefficients,
        diagonal,
        parent: Vec::new(),
    }
}

/// Pairs of cells along an axis: every other face kept (an odd last cell joins the last pair).
fn coarsen_axis(axis: &Axis) -> Axis {
    let n = axis.cells();
    if n < 2 {
        return axis.clone();
    }
    let mut faces: Vec<Real> = axis.faces.iter().step_by(2).copied().collect();
    if n % 2 == 1 {
        *faces.last_mut().expect("≥ 2 faces") = axis.faces[n];
    }
    Axis { faces }
}

fn coarsen(grid: &Grid) -> Grid {
    Grid {
        axes: std::array::from_fn(|a| coarsen_axis(&grid.axes[a])),
    }
}

/// The coarse cell of each fine cell.
fn parents(fine: &Grid, coarse: &Grid) -> Vec<u32> {
    let [nx, ny, nz] = fine.dims();
    let cd = coarse.dims();
    let map = |i: usize, a: usize| (i / 2).min(cd[a] - 1);
    let mut out = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                out.push(coarse.cell(map(i, 0), map(j, 1), map(k, 2)) as u32);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_solution_on_a_stretched_grid() {
        let axis = |lo, hi| Axis::stretched(lo, hi, -1.0, 1.0, 0.2, 1.2).unwrap();
        let grid = Grid {
            axes: [axis(-4.0, 4.0), axis(-3.0, 3.5), axis(-5.0, 2.0)],
        };
        let sides = [
            [Side::Slip; 2],
            [Side::Inlet, Side::Slip],
            [Side::Inlet, Side::Outlet],
        ];
        let poisson = Poisson::new(&grid, sides);
        assert!(poisson.levels.len() >= 3, "{} levels", poisson.levels.len());
        let n = grid.cell_count();
        let exact: Vec<Real> = (0..n)
            .map(|c| ((c * 7919) % 1000) as Real / 1000.0 - 0.5)
            .collect();
        let mut b = vec![0.0; n];
        poisson.apply(&exact, &mut b);
        let mut x = vec![0.0; n];
        let iterations = poisson.solve(&b, &mut x, 1e-12, 500).expect("converges");
        let error = x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, Real::max);
        assert!(
            error < 1e-8,
            "max error {error} after {iterations} iterations"
        );
        assert!(iterations < 120, "{iterations} iterations");
    }
}
