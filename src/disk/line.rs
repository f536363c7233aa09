//! The host cells of an actuator line (`docs/theory/actuator-line.md`): every cell whose
//! centre lies within R + 3ε of the hub (where any element's truncated kernel can reach,
//! whatever the blades' azimuth and flapping), with a bucket grid over their centres that
//! finds the cells within 3ε of a point at a cost that does not grow with the mesh.

use super::{Disk, DiskCell};
use crate::geometry::frames::DiskFrame;
use crate::rotor::Rotor;
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};

/// The kernel is truncated at this many ε from the element.
pub const KERNEL_REACH: Real = 3.0;

/// Most buckets per cell of the grid, and the fewest it may always have.
const MAX_BUCKETS_PER_CELL: usize = 8;
const MIN_BUCKETS: usize = 4096;

/// The host cells an actuator line can load, and the grid that finds them.
#[derive(Clone, Debug)]
pub struct LineCells {
    /// Width ε of the force kernel \[m].
    epsilon: Real,
    /// Width of the Gaussian the elements read the velocity with \[m].
    velocity_width: Real,
    /// The cells' centres, in the order of the disk's cells \[m].
    centres: Vec<Point3>,
    /// The grid's lowest corner \[m] and its bucket edge (the kernel's reach 3ε) \[m].
    origin: Point3,
    bucket: Real,
    /// Buckets along x, y, z.
    dims: [usize; 3],
    /// Bucket b holds the cells `members[starts[b]..starts[b + 1]]` (indices into the disk's
    /// cells, ascending).
    starts: Vec<u32>,
    members: Vec<u32>,
}

impl LineCells {
    /// The grid over `centres` for a force kernel of width `epsilon` \[m], the velocity read
    /// with a Gaussian of width `velocity_width` \[m].
    fn new(centres: Vec<Point3>, (epsilon, velocity_width): (Real, Real)) -> Self {
        let mut lo = Point3::new(Real::MAX, Real::MAX, Real::MAX);
        let mut hi = Point3::new(Real::MIN, Real::MIN, Real::MIN);
        for c in &centres {
            lo = lo.inf(c);
            hi = hi.sup(c);
        }
        if centres.is_empty() {
            (lo, hi) = (Point3::origin(), Point3::origin());
        }
        // Buckets of the kernel's reach, or larger where a narrow kernel would make more
        // buckets than cells.
        let most = (MAX_BUCKETS_PER_CELL * centres.len()).max(MIN_BUCKETS) as Real;
        let extent = hi - lo;
        let volume = (extent.x * extent.y * extent.z).max(0.0);
        let bucket = (KERNEL_REACH * epsilon).max((volume / most).cbrt());
        let dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / bucket).floor() as usize + 1);
        let mut grid = LineCells {
            epsilon,
            velocity_width,
            centres,
            origin: lo,
            bucket,
            dims,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            members: Vec::new(),
        };
        // Counting sort of the cells by bucket: members of a bucket stay ascending.
        let index: Vec<usize> = grid.centres.iter().map(|c| grid.bucket_of(c)).collect();
        for &b in &index {
            grid.starts[b + 1] += 1;
        }
        for b in 1..grid.starts.len() {
            grid.starts[b] += grid.starts[b - 1];
        }
        let mut next = grid.starts.clone();
        grid.members = vec![0; index.len()];
        for (k, &b) in index.iter().enumerate() {
            grid.members[next[b] as usize] = k as u32;
            next[b] += 1;
        }
        grid
    }

    /// The force kernel's width ε \[m].
    pub fn epsilon(&self) -> Real {
        self.epsilon
    }

    /// The width of the Gaussian the elements read the velocity with \[m].
    pub fn velocity_width(&self) -> Real {
        self.velocity_width
    }

    /// The centre of the disk's cell `k` \[m].
    pub fn centre(&self, k: usize) -> &Point3 {
        &self.centres[k]
    }

    fn coordinates(&self, x: &Point3) -> [isize; 3] {
        [0, 1, 2].map(|k| ((x[k] - self.origin[k]) / self.bucket).floor() as isize)
    }

    fn bucket_of(&self, x: &Point3) -> usize {
        let [i, j, k] = self.coordinates(x).map(|v| v.max(0) as usize);
        let [i, j, k] = [
            i.min(self.dims[0] - 1),
            j.min(self.dims[1] - 1),
            k.min(self.dims[2] - 1),
        ];
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// Calls `visit(k, x)` for every cell `k` (index into the disk's cells) whose centre `x`
    /// lies within the kernel's reach 3ε of the segment from `a` to `b` (a blade), bucket by
    /// bucket in a fixed order; buckets wholly beyond the reach are skipped unread.
    pub fn for_each_near_segment(
        &self,
        (a, b): (&Point3, &Point3),
        mut visit: impl FnMut(usize, &Point3),
    ) {
        let reach = KERNEL_REACH * self.epsilon;
        let (lo, hi) = (a.inf(b), a.sup(b));
        let first = self.coordinates(&(lo - Vector3::repeat(reach)));
        let last = self.coordinates(&(hi + Vector3::repeat(reach)));
        let range = |axis: usize| {
            let top = self.dims[axis] as isize - 1;
            first[axis].clamp(0, top.max(0))..=last[axis].clamp(-1, top)
        };
        // A bucket's cells lie within half its diagonal of its centre.
        let half_diagonal = 0.5 * self.bucket * (3.0 as Real).sqrt();
        let bucket_reach2 = (reach + half_diagonal).powi(2);
        let reach2 = reach * reach;
        for k in range(2) {
            for j in range(1) {
                for i in range(0) {
                    let corner = [i, j, k].map(|v| (v as Real + 0.5) * self.bucket);
                    let centre = self.origin + Vector3::from(corner);
                    if segment_distance2(&centre, (a, b)) > bucket_reach2 {
                        continue;
                    }
                    let bucket =
                        ((k as usize * self.dims[1]) + j as usize) * self.dims[0] + i as usize;
                    let members = &self.members
                        [self.starts[bucket] as usize..self.starts[bucket + 1] as usize];
                    for &m in members {
                        let x = &self.centres[m as usize];
                        if segment_distance2(x, (a, b)) <= reach2 {
                            visit(m as usize, x);
                        }
                    }
                }
            }
        }
    }
}

/// The squared distance \[m²] from `x` to the segment from `a` to `b`.
#[inline]
fn segment_distance2(x: &Point3, (a, b): (&Point3, &Point3)) -> Real {
    let (d, e) = (x - a, b - a);
    let length2 = e.norm_squared();
    let t = if length2 > 0.0 {
        (d.dot(&e) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (d - e * t).norm_squared()
}

/// The sums for the default kernel width of `rotor`'s line with its disk at `frame`: the sizes
/// V^⅓ \[m] of this rank's cells (the first `owned` of `centres` 3n \[m], `volumes` n \[m³])
/// that the disk passes through (centre within half its size of the plane, r ≤ R), and their
/// count.
pub(crate) fn cell_size_sums(
    rotor: &Rotor,
    frame: &DiskFrame,
    (centres, volumes, owned): (&[Real], &[Real], usize),
) -> [Real; 2] {
    let mut sums = [0.0; 2];
    for c in 0..owned {
        let x = Point3::new(centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]);
        let pos = frame.position(&x);
        let size = volumes[c].cbrt();
        if pos.r <= rotor.tip_radius() && pos.h.abs() <= 0.5 * size {
            sums[0] += size;
            sums[1] += 1.0;
        }
    }
    sums
}

/// The widths \[m] of `rotor`'s line kernels from the global `sums` of [`cell_size_sums`]: the
/// force kernel's ε (the configured one, else twice the mean cell size h) and the velocity
/// reading's.
pub(crate) fn kernel_widths(rotor: &Rotor, sums: [Real; 2]) -> Result<(Real, Real)> {
    let line = rotor.line().expect("a line rotor");
    if sums[1] == 0.0 {
        return Err(Error::input(format!(
            "rotor \"{}\": its disk (centre {:?}, radius {} m) passes through no cell, so the actuator line has no cells to act on: place the rotor inside the mesh",
            rotor.name(),
            rotor.frame.centre.coords.as_slice(),
            rotor.tip_radius()
        )));
    }
    let cell_size = sums[0] / sums[1];
    let epsilon = line.epsilon.unwrap_or(2.0 * cell_size);
    Ok((epsilon, line.velocity_width(epsilon, cell_size)))
}

impl Disk {
    /// An actuator line's "disk": the frame, and as its cells this rank's cells (the first
    /// `owned` of `centres` 3n \[m], `volumes` n \[m³]) within R + 3ε of the hub, with the grid
    /// over their centres for the kernel `widths` ([`kernel_widths`]).
    pub(crate) fn locate_line(
        rotor: &Rotor,
        frame: DiskFrame,
        (centres, volumes, owned): (&[Real], &[Real], usize),
        widths: (Real, Real),
    ) -> Disk {
        let epsilon = widths.0;
        let mut disk = Disk::unlocated(frame);
        let reach = rotor.tip_radius() + KERNEL_REACH * epsilon;
        let mut points = Vec::new();
        for c in 0..owned {
            let x = Point3::new(centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]);
            if (x - frame.centre).norm() > reach {
                continue;
            }
            points.push(x);
            disk.cells.push(DiskCell {
                cell: c,
                slot: 0,
                r: 0.0,
                psi: 0.0,
                cos_psi: 1.0,
                sin_psi: 0.0,
                radial: frame.x_axis,
                tangential: frame.y_axis,
                offset: Vector3::zeros(),
                area: 0.0,
                share: 0.0,
                inv_volume: 1.0 / volumes[c],
                chord: 0.0,
                twist: 0.0,
                airfoils: (0, 0, 0.0),
                radial_loss: 1.0,
            });
        }
        disk.owned = disk.cells.len();
        disk.line = Some(LineCells::new(points, widths));
        disk
    }

    /// An actuator line's cells and grid (none for a disk).
    pub fn line(&self) -> Option<&LineCells> {
        self.line.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_finds_exactly_the_cells_within_the_kernels_reach_of_a_segment() {
        // Scattered points; the grid's answer against a scan of all of them.
        let points: Vec<Point3> = (0..2000)
            .map(|i| {
                let t = i as Real;
                Point3::new(
                    (t * 0.618).fract() * 3.0,
                    (t * 0.414).fract() * 2.0,
                    (t * 0.732).fract(),
                )
            })
            .collect();
        let grid = LineCells::new(points.clone(), (0.1, 0.1));
        let segments = [
            (Point3::new(1.0, 1.0, 0.5), Point3::new(2.2, 0.3, 0.6)),
            (Point3::new(-0.2, 0.1, 0.0), Point3::new(-0.2, 0.1, 0.0)),
            (Point3::new(2.9, 1.9, 1.2), Point3::new(0.5, 1.7, 0.2)),
            (Point3::new(-1.0, -1.0, -1.0), Point3::new(-0.5, -1.0, -1.0)),
        ];
        for (a, b) in segments {
            let mut found = Vec::new();
            grid.for_each_near_segment((&a, &b), |k, x| {
                assert_eq!(*x, points[k]);
                found.push(k);
            });
            found.sort_unstable();
            let expected: Vec<usize> = (0..points.len())
                .filter(|&k| segment_distance2(&points[k], (&a, &b)).sqrt() <= 0.3)
                .collect();
            assert_eq!(found, expected);
            // Inside the cloud a segment finds cells; far outside it, none.
            assert_eq!(expected.is_empty(), a.x < -0.5, "{a} {b}");
        }
        // The distance to a segment: beyond an end, the distance to that end.
        let (a, b) = (Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0));
        assert_eq!(
            segment_distance2(&Point3::new(0.5, 0.3, 0.0), (&a, &b)),
            0.09
        );
        assert!((segment_distance2(&Point3::new(2.0, 1.0, 0.0), (&a, &b)) - 2.0).abs() < 1e-15);
    }
}
