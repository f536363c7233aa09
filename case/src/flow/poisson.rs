//! The pressure equation of the flow solver, L p = b on a rectilinear grid, with
//! (L p)_c = Σ_faces w A/δ (p_c − p_nb) for a per-face weight w (the local pseudo-time step):
//! no term across inlet and wall faces (Neumann), p_nb = 0 across outlet faces at half a cell
//! (Dirichlet). Solved by conjugate gradients preconditioned with one geometric multigrid
//! V-cycle: cells paired along every axis (an odd last cell joins its neighbour's pair), coarse
//! operators by aggregation of the fine one (halved, which is the rediscretised operator on a
//! uniform grid), red-black Gauss–Seidel smoothing (red–black before the coarse correction,
//! black–red after, so the cycle is symmetric) and a dense Cholesky solve on the coarsest level.
//! All work arrays are allocated once.

use rayon::prelude::*;

use super::grid::{face_index, Axis, Grid};
use super::solver::Side;
use vbm::math::Real;

/// Fewest values per parallel task: smaller arrays (coarse levels) stay on one thread, where
/// splitting them would cost more in scheduling than it saves.
const MIN_LEN: usize = 8192;
/// Largest level solved directly.
const COARSEST: usize = 100;
/// Gauss–Seidel sweeps per level before and after the coarse correction.
const SWEEPS: usize = 2;

/// One level: the operator per cell, the map to the next coarser level and work arrays.
#[derive(Clone, Debug)]
struct Level {
    dims: [usize; 3],
    /// Per cell: coefficients to the (−x, +x, −y, +y, −z, +z) neighbours (0 where none).
    coefficients: Vec<[Real; 6]>,
    diagonal: Vec<Real>,
    /// Coarse cell of each cell (empty on the coarsest level).
    parent: Vec<u32>,
    rhs: Vec<Real>,
    solution: Vec<Real>,
    scratch: Vec<Real>,
}

/// The Poisson operator on a grid, its multigrid hierarchy and the solver's work arrays.
#[derive(Clone, Debug)]
pub struct Poisson {
    grid: Grid,
    sides: [[Side; 2]; 3],
    levels: Vec<Level>,
    /// Cholesky factor (row-major lower triangle) of the coarsest operator.
    coarse_factor: Vec<Real>,
    cg: [Vec<Real>; 4],
}

impl Poisson {
    /// The operator on `grid` with the given domain sides and unit face weights.
    pub fn new(grid: &Grid, sides: [[Side; 2]; 3]) -> Self {
        let mut levels = Vec::new();
        let mut current = grid.clone();
        loop {
            let n = current.cell_count();
            let coarse = coarsen(&current);
            let last = n <= COARSEST || coarse.cell_count() == n;
            levels.push(Level {
                dims: current.dims(),
                coefficients: vec![[0.0; 6]; n],
                diagonal: vec![0.0; n],
                parent: if last {
                    Vec::new()
                } else {
                    parents(&current, &coarse)
                },
                rhs: vec![0.0; n],
                solution: vec![0.0; n],
                scratch: vec![0.0; n],
            });
            if last {
                break;
            }
            current = coarse;
        }
        let n = grid.cell_count();
        let mut poisson = Poisson {
            grid: grid.clone(),
            sides,
            levels,
            coarse_factor: Vec::new(),
            cg: std::array::from_fn(|_| vec![0.0; n]),
        };
        let dims = grid.dims();
        let ones: [Vec<Real>; 3] = std::array::from_fn(|d| {
            let mut f = dims;
            f[d] += 1;
            vec![1.0; f[0] * f[1] * f[2]]
        });
        poisson.set_weights(&ones);
        poisson
    }

    /// Rebuilds the operator for face weights `weights[d][face]` (layout of the solver's face
    /// arrays).
    pub fn set_weights(&mut self, weights: &[Vec<Real>; 3]) {
        discretise(&self.grid, self.sides, weights, &mut self.levels[0]);
        for k in 1..self.levels.len() {
            let (fine, coarse) = self.levels.split_at_mut(k);
            aggregate(&fine[k - 1], &mut coarse[0]);
        }
        cholesky(
            self.levels.last().expect("≥ 1 level"),
            &mut self.coarse_factor,
        );
    }

    /// (L x)
    pub fn apply(&self, x: &[Real], out: &mut [Real]) {
        apply(&self.levels[0], x, out);
    }

    /// Solves L x = b to `tolerance` × |b| by multigrid-preconditioned conjugate gradients,
    /// starting from `x`. Returns the iterations, or None if the iteration broke down.
    pub fn solve(
        &mut self,
        b: &[Real],
        x: &mut [Real],
        tolerance: Real,
        max_iterations: usize,
    ) -> Option<usize> {
        let mut cg = std::mem::take(&mut self.cg);
        let result = self.conjugate_gradients(b, x, tolerance, max_iterations, &mut cg);
        self.cg = cg;
        result
    }

    fn conjugate_gradients(
        &mut self,
        b: &[Real],
        x: &mut [Real],
        tolerance: Real,
        max_iterations: usize,
        [r, z, p, ax]: &mut [Vec<Real>; 4],
    ) -> Option<usize> {
        self.apply(x, ax);
        r.par_iter_mut()
            .zip(b.par_iter().zip(ax.par_iter()))
            .with_min_len(MIN_LEN)
            .for_each(|(r, (b, a))| *r = b - a);
        let norm_b = norm(b).max(1e-300);
        self.precondition(r, z);
        p.copy_from_slice(z);
        let mut rz = dot(r, z);
        for iteration in 0..max_iterations {
            if norm(r) <= tolerance * norm_b {
                return Some(iteration);
            }
            self.apply(p, ax);
            let pap = dot(p, ax);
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
            self.precondition(r, z);
            let rz_new = dot(r, z);
            let beta = rz_new / rz;
            rz = rz_new;
            p.par_iter_mut()
                .zip(z.par_iter())
                .with_min_len(MIN_LEN)
                .for_each(|(p, z)| *p = z + beta * *p);
        }
        (norm(r) <= tolerance * norm_b).then_some(max_iterations)
    }

    /// z ≈ L⁻¹ r by one V-cycle from z = 0 (a symmetric cycle, so CG stays valid).
    fn precondition(&mut self, r: &[Real], z: &mut [Real]) {
        self.levels[0].rhs.copy_from_slice(r);
        v_cycle(&mut self.levels, &self.coarse_factor);
        z.copy_from_slice(&self.levels[0].solution);
    }
}

fn v_cycle(levels: &mut [Level], coarse_factor: &[Real]) {
    let (level, rest) = levels.split_first_mut().expect("≥ 1 level");
    if rest.is_empty() {
        cholesky_solve(coarse_factor, &level.rhs, &mut level.solution);
        return;
    }
    level.solution.fill(0.0);
    for _ in 0..SWEEPS {
        gauss_seidel(level, 0);
        gauss_seidel(level, 1);
    }
    apply_operator(
        level.dims,
        &level.coefficients,
        &level.diagonal,
        &level.solution,
        &mut level.scratch,
    );
    let coarse = &mut rest[0];
    let (fine_dims, rhs, ax) = (level.dims, &level.rhs, &level.scratch);
    let coarse_nx = coarse.dims[0];
    coarse
        .rhs
        .par_chunks_mut(coarse_nx)
        .enumerate()
        .with_min_len(MIN_LEN / coarse_nx + 1)
        .for_each(|(row, out)| {
            for (i, out) in out.iter_mut().enumerate() {
                *out = 0.0;
                for_children(fine_dims, coarse.dims, [i, row], |c| *out += rhs[c] - ax[c]);
            }
        });
    v_cycle(rest, coarse_factor);
    let correction = &rest[0].solution;
    level
        .solution
        .par_iter_mut()
        .zip(level.parent.par_iter())
        .with_min_len(MIN_LEN)
        .for_each(|(x, &p)| *x += correction[p as usize]);
    for _ in 0..SWEEPS {
        gauss_seidel(level, 1);
        gauss_seidel(level, 0);
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    debug_assert_eq!(a.len(), b.len());
    super::sum::ordered_sum(a.len(), |i| a[i] * b[i])
}

fn norm(a: &[Real]) -> Real {
    dot(a, a).sqrt()
}

/// Neighbour offsets in the order of `Level::coefficients`.
#[inline]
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

/// Σ_nb a_nb x_nb of cell c, without branches: a missing neighbour has a zero coefficient,
/// and its index is clamped into the array.
#[inline(always)]
fn off_diagonal(dims: [usize; 3], a: &[Real; 6], x: &[Real], c: usize) -> Real {
    let (plane, last) = (dims[0] * dims[1], x.len() - 1);
    a[0] * x[c.saturating_sub(1)]
        + a[1] * x[(c + 1).min(last)]
        + a[2] * x[c.saturating_sub(dims[0])]
        + a[3] * x[(c + dims[0]).min(last)]
        + a[4] * x[c.saturating_sub(plane)]
        + a[5] * x[(c + plane).min(last)]
}

fn apply(level: &Level, x: &[Real], out: &mut [Real]) {
    apply_operator(level.dims, &level.coefficients, &level.diagonal, x, out);
}

fn apply_operator(
    dims: [usize; 3],
    coefficients: &[[Real; 6]],
    diagonal: &[Real],
    x: &[Real],
    out: &mut [Real],
) {
    out.par_chunks_mut(dims[0])
        .enumerate()
        .with_min_len(MIN_LEN / dims[0] + 1)
        .for_each(|(row, out)| {
            let first = row * dims[0];
            for (i, o) in out.iter_mut().enumerate() {
                let c = first + i;
                *o = diagonal[c] * x[c] - off_diagonal(dims, &coefficients[c], x, c);
            }
        });
}

/// Gauss–Seidel update of the cells of one colour ((i + j + k) mod 2 = `colour`) of
/// L x = rhs, x = `solution`; the other colour is copied.
fn gauss_seidel(level: &mut Level, colour: usize) {
    let dims = level.dims;
    let [nx, ny, _] = dims;
    let Level {
        coefficients,
        diagonal,
        rhs,
        solution,
        scratch,
        ..
    } = level;
    scratch
        .par_chunks_mut(nx)
        .enumerate()
        .with_min_len(MIN_LEN / nx + 1)
        .for_each(|(row, out)| {
            let (j, k) = (row % ny, row / ny);
            let first = row * nx;
            out.copy_from_slice(&solution[first..first + nx]);
            // The first cell of this colour in the row, then every other one.
            let start = (colour + 2 - (j + k) % 2) % 2;
            for i in (start..nx).step_by(2) {
                let c = first + i;
                out[i] = (rhs[c] + off_diagonal(dims, &coefficients[c], solution, c)) / diagonal[c];
            }
        });
    std::mem::swap(solution, scratch);
}

/// The fine operator on `grid` with face weights into `level`.
fn discretise(grid: &Grid, sides: [[Side; 2]; 3], weights: &[Vec<Real>; 3], level: &mut Level) {
    let dims = grid.dims();
    let [nx, ny, _] = dims;
    level
        .coefficients
        .par_iter_mut()
        .zip(level.diagonal.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(c, (coef, diag))| {
            let q = [c % nx, (c / nx) % ny, c / (nx * ny)];
            *coef = [0.0; 6];
            *diag = 0.0;
            for a in 0..3 {
                let axis = &grid.axes[a];
                let (e1, e2) = ((a + 1) % 3, (a + 2) % 3);
                let area = grid.axes[e1].width(q[e1]) * grid.axes[e2].width(q[e2]);
                for high in [false, true] {
                    let mut face = q;
                    face[a] += high as usize;
                    let w = weights[a][face_index(dims, a, face)];
                    let at_boundary = if high { q[a] + 1 == dims[a] } else { q[a] == 0 };
                    if at_boundary {
                        if sides[a][high as usize] == Side::Outlet {
                            *diag += w * area / (0.5 * axis.width(q[a]));
                        }
                        continue;
                    }
                    let nb = if high { q[a] + 1 } else { q[a] - 1 };
                    let k = w * area / (axis.centre(q[a]) - axis.centre(nb)).abs();
                    coef[2 * a + high as usize] = k;
                    *diag += k;
                }
            }
        });
}

/// The coarse operator: half the sum of the fine operator over each pair of aggregates.
fn aggregate(fine: &Level, coarse: &mut Level) {
    let (fine_dims, coarse_dims) = (fine.dims, coarse.dims);
    let coarse_nx = coarse_dims[0];
    coarse
        .coefficients
        .par_chunks_mut(coarse_nx)
        .zip(coarse.diagonal.par_chunks_mut(coarse_nx))
        .enumerate()
        .with_min_len(MIN_LEN / coarse_nx + 1)
        .for_each(|(row, (coefficients, diagonal))| {
            for (i, (coef, diag)) in coefficients.iter_mut().zip(diagonal).enumerate() {
                let parent = i + row * coarse_nx;
                *coef = [0.0; 6];
                *diag = 0.0;
                for_children(fine_dims, coarse_dims, [i, row], |c| {
                    *diag += 0.5 * fine.diagonal[c];
                    for (m, &a) in fine.coefficients[c].iter().enumerate() {
                        if a == 0.0 {
                            continue;
                        }
                        if fine.parent[neighbour(fine_dims, c, m)] as usize == parent {
                            *diag -= 0.5 * a;
                        } else {
                            coef[m] += 0.5 * a;
                        }
                    }
                });
            }
        });
}

/// Calls `visit` with each fine cell of the coarse cell `i` of coarse row `row` (rows along
/// x, row = j + ny k), in the fine cells' order: along every axis a coarse cell holds fine
/// cells 2I and 2I + 1, and the last one also an odd last fine cell.
#[inline(always)]
fn for_children(
    fine: [usize; 3],
    coarse: [usize; 3],
    [i, row]: [usize; 2],
    mut visit: impl FnMut(usize),
) {
    let range = |index: usize, a: usize| {
        let end = if index + 1 == coarse[a] {
            fine[a]
        } else {
            2 * index + 2
        };
        2 * index..end
    };
    let (j, k) = (row % coarse[1], row / coarse[1]);
    for fk in range(k, 2) {
        for fj in range(j, 1) {
            let first = fine[0] * (fj + fine[1] * fk);
            for fi in range(i, 0) {
                visit(first + fi);
            }
        }
    }
}

/// The dense Cholesky factor of a (small) level's operator, into `a` (n × n, row-major).
fn cholesky(level: &Level, a: &mut Vec<Real>) {
    let n = level.diagonal.len();
    a.clear();
    a.resize(n * n, 0.0);
    for c in 0..n {
        a[c * n + c] = level.diagonal[c];
        for (m, &k) in level.coefficients[c].iter().enumerate() {
            if k != 0.0 {
                a[c * n + neighbour(level.dims, c, m)] = -k;
            }
        }
    }
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        // A pure-Neumann operator is singular; a tiny floor keeps the factor usable.
        let d = d.max(1e-12 * a[j * n + j].abs()).max(1e-300).sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
}

fn cholesky_solve(factor: &[Real], b: &[Real], x: &mut [Real]) {
    let n = b.len();
    for i in 0..n {
        let s: Real = (0..i).map(|k| factor[i * n + k] * x[k]).sum();
        x[i] = (b[i] - s) / factor[i * n + i];
    }
    for i in (0..n).rev() {
        let s: Real = (i + 1..n).map(|k| factor[k * n + i] * x[k]).sum();
        x[i] = (x[i] - s) / factor[i * n + i];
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
    use crate::flow::grid::face_count;

    #[test]
    fn recovers_a_known_solution_on_a_stretched_grid_with_varying_weights() {
        let axis = |lo, hi| Axis::stretched(lo, hi, -1.0, 1.0, 0.2, 1.2).unwrap();
        let grid = Grid {
            axes: [axis(-4.0, 4.0), axis(-3.0, 3.5), axis(-5.0, 2.0)],
        };
        let sides = [
            [Side::Slip; 2],
            [Side::Inlet, Side::Slip],
            [Side::Inlet, Side::Outlet],
        ];
        let mut poisson = Poisson::new(&grid, sides);
        assert!(poisson.levels.len() >= 3, "{} levels", poisson.levels.len());
        let dims = grid.dims();
        let weights = std::array::from_fn(|d| {
            (0..face_count(dims, d))
                .map(|f| 0.5 + ((f * 31) % 17) as Real / 10.0)
                .collect()
        });
        poisson.set_weights(&weights);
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
        assert!(iterations < 60, "{iterations} iterations");
    }
}
