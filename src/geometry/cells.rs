//! Floating-disk cell location (`docs/theory/floating-disk.md`): which cells the disk surface cuts, and the exact disk
//! area ΔS inside each.
//!
//! Cells are registered once as axis-aligned boxes or as polyhedra (faces as vertex loops).
//! They are sorted along a Morton curve and grouped in clusters of `MIN_CLUSTER` (16) cells or more
//! (at most `MAX_LEAVES` (2¹⁸) clusters, so that the tree of a huge mesh stays cache-sized); a parry3d
//! BVH over the cluster bounding boxes is queried with the disk's bounding box and plane, then
//! each candidate cell is cut by the disk plane. Every face the plane crosses gives one segment
//! of the cell's section (between the points where the face's edges cross the plane), oriented
//! so that the section lies on its left; ΔS is the area of the section inside the annulus
//! root ≤ r ≤ tip, summed segment by segment with exact circular arcs. Neighbouring cells share
//! their faces' segments with opposite orientations, so the areas tile the disk exactly (to
//! round-off) on any mesh that covers it. A vertex on the plane counts as above it, so a face
//! lying in the plane belongs to exactly one of its two cells. Re-locating a moved disk queries
//! the same BVH again; nothing is rebuilt.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as PVector;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use rayon::prelude::*;

use crate::geometry::frames::DiskFrame;
use crate::util::error::{Error, Result};
use crate::util::math::{Real, Vector3};

/// Fewest cells per BVH leaf.
pub(crate) const MIN_CLUSTER: usize = 16;

/// Most BVH leaves: beyond 16 × 2¹⁸ ≈ 4 M cells the clusters grow (a power of two) instead of
/// the tree (building a tree of 1 M leaves took 9 times as long as one of 250 k).
pub(crate) const MAX_LEAVES: usize = 1 << 18;

/// How the cells' shapes are stored.
#[derive(Clone, Debug)]
enum Shapes {
    /// Axis-aligned boxes: the bounding boxes are the cells.
    Boxes,
    /// Polyhedra in CSR form.
    Polyhedra {
        cell_faces: Vec<usize>,
        face_nodes: Vec<usize>,
        nodes: Vec<usize>,
        vertices: Vec<Real>,
    },
}

/// The cells' geometry and the BVH over them.
#[derive(Clone)]
pub struct CellGeometry {
    shapes: Shapes,
    /// Per cell: min and max corner of the bounding box.
    bounds: Vec<[Real; 6]>,
    /// Cells in Morton order; cluster k is `order[k·cluster ..]`.
    order: Vec<u32>,
    /// Cells per BVH leaf.
    cluster: usize,
    bvh: Bvh,
}

/// One cell cut by a disk: its index, the disk area inside it \[m²] and the area centroid (disk
/// frame in-plane coordinates x', y' \[m]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cut {
    /// The host's cell index (0-based).
    pub cell: usize,
    /// Disk area inside the cell \[m²].
    pub area: Real,
    /// Centroid of that area, in-plane disk coordinates (x', y') \[m].
    pub centroid: (Real, Real),
}

impl CellGeometry {
    /// Axis-aligned box cells: `min` and `max` hold 3n interleaved corners \[m].
    pub fn boxes(min: &[Real], max: &[Real]) -> Result<Self> {
        if min.len() != max.len() || min.len() % 3 != 0 {
            return Err(Error::size(format!(
                "{} min and {} max values; expected the same number, 3 per cell",
                min.len(),
                max.len()
            ))
            .in_call("set_cell_boxes"));
        }
        // Built in parallel: the first touch of this memory (48 bytes a cell) is part of the cost.
        let bounds: Vec<[Real; 6]> = min
            .par_chunks_exact(3)
            .zip(max.par_chunks_exact(3))
            .map(|(lo, hi)| [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]])
            .collect();
        let valid =
            |b: &[Real; 6]| b.iter().all(|v| v.is_finite()) && (0..3).all(|k| b[k + 3] > b[k]);
        if let Some(i) = bounds.par_iter().position_first(|b| !valid(b)) {
            let b = &bounds[i];
            return Err(Error::input(format!(
                "cell {i} has min {:?} and max {:?}; each max must exceed its min, all finite",
                &b[..3],
                &b[3..]
            ))
            .in_call("set_cell_boxes"));
        }
        Ok(CellGeometry::build(Shapes::Boxes, bounds))
    }

    /// Polyhedral cells in CSR form: cell i has faces `cell_faces[i]..cell_faces[i+1]`, face f
    /// has the vertex loop `nodes[face_nodes[f]..face_nodes[f+1]]`, indices into `vertices`
    /// (3 coordinates each \[m]). Loops may run either way; faces need not be planar.
    pub fn polyhedra(
        cell_faces: &[usize],
        face_nodes: &[usize],
        nodes: &[usize],
        vertices: &[Real],
    ) -> Result<Self> {
        let fail = |m: String| Err(Error::input(m).in_call("set_cell_polyhedra"));
        if cell_faces.is_empty() || face_nodes.is_empty() || vertices.len() % 3 != 0 {
            return fail(format!(
                "need n + 1 cell offsets, f + 1 face offsets and 3 coordinates per vertex; got {}, {} and {} values",
                cell_faces.len(),
                face_nodes.len(),
                vertices.len()
            ));
        }
        let (faces, n_nodes, n_vertices) = (face_nodes.len() - 1, nodes.len(), vertices.len() / 3);
        if let Some(i) = cell_faces
            .windows(2)
            .position(|w| w[1] < w[0] || w[1] > faces)
        {
            return fail(format!(
                "cell {i} has face offsets {}..{}; offsets must not decrease and must not exceed the {faces} faces",
                cell_faces[i],
                cell_faces[i + 1]
            ));
        }
        if let Some(f) = face_nodes
            .windows(2)
            .position(|w| w[1] < w[0] + 3 || w[1] > n_nodes)
        {
            return fail(format!(
                "face {f} has node offsets {}..{}; a face needs ≥ 3 nodes within the {n_nodes} given",
                face_nodes[f],
                face_nodes[f + 1]
            ));
        }
        if let Some(k) = nodes.iter().position(|&v| v >= n_vertices) {
            return fail(format!(
                "node entry {k} refers to vertex {}, but there are {n_vertices}",
                nodes[k]
            ));
        }
        if let Some(k) = vertices.iter().position(|v| !v.is_finite()) {
            return fail(format!("vertex {} has a non-finite coordinate", k / 3));
        }
        let n = cell_faces.len() - 1;
        let mut bounds = Vec::with_capacity(n);
        for i in 0..n {
            let mut b = [
                Real::INFINITY,
                Real::INFINITY,
                Real::INFINITY,
                Real::NEG_INFINITY,
                Real::NEG_INFINITY,
                Real::NEG_INFINITY,
            ];
            for f in cell_faces[i]..cell_faces[i + 1] {
                for &v in &nodes[face_nodes[f]..face_nodes[f + 1]] {
                    for k in 0..3 {
                        b[k] = b[k].min(vertices[3 * v + k]);
                        b[k + 3] = b[k + 3].max(vertices[3 * v + k]);
                    }
                }
            }
            if cell_faces[i + 1] - cell_faces[i] < 4 {
                return fail(format!(
                    "cell {i} has {} faces; a polyhedron needs ≥ 4",
                    cell_faces[i + 1] - cell_faces[i]
                ));
            }
            bounds.push(b);
        }
        let shapes = Shapes::Polyhedra {
            cell_faces: cell_faces.to_vec(),
            face_nodes: face_nodes.to_vec(),
            nodes: nodes.to_vec(),
            vertices: vertices.to_vec(),
        };
        Ok(CellGeometry::build(shapes, bounds))
    }

    fn build(shapes: Shapes, bounds: Vec<[Real; 6]>) -> Self {
        Self::build_with_leaves(shapes, bounds, MAX_LEAVES)
    }

    fn build_with_leaves(shapes: Shapes, bounds: Vec<[Real; 6]>, max_leaves: usize) -> Self {
        let n = bounds.len();
        let centre = |b: &[Real; 6]| -> [Real; 3] { std::array::from_fn(|k| b[k] + b[k + 3]) };
        let (lo, hi) = bounds.par_iter().map(|b| (centre(b), centre(b))).reduce(
            || ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]),
            |(lo, hi), (l, h)| {
                (
                    std::array::from_fn(|k| lo[k].min(l[k])),
                    std::array::from_fn(|k| hi[k].max(h[k])),
                )
            },
        );
        // Sorted as one u64 each: the Morton key of the centre (10 bits per axis, 2³⁰ positions)
        // above the cell index (unique, so the unstable sort is deterministic).
        let mut keyed: Vec<u64> = bounds
            .par_iter()
            .enumerate()
            .map(|(i, b)| {
                let c = centre(b);
                let q = |k: usize| {
                    let span = (hi[k] - lo[k]).max(Real::MIN_POSITIVE);
                    (((c[k] - lo[k]) / span) * 1023.0) as u64
                };
                morton(q(0), q(1), q(2)) << 32 | i as u64
            })
            .collect();
        keyed.par_sort_unstable();
        let order: Vec<u32> = keyed.par_iter().map(|&k| k as u32).collect();
        let cluster = n.div_ceil(max_leaves).next_power_of_two().max(MIN_CLUSTER);
        let leaves: Vec<Aabb> = order
            .par_chunks(cluster)
            .map(|cluster| {
                let mut b = bounds[cluster[0] as usize];
                for &c in &cluster[1..] {
                    let o = &bounds[c as usize];
                    for k in 0..3 {
                        b[k] = b[k].min(o[k]);
                        b[k + 3] = b[k + 3].max(o[k + 3]);
                    }
                }
                Aabb::new(
                    PVector::new(b[0], b[1], b[2]),
                    PVector::new(b[3], b[4], b[5]),
                )
            })
            .collect();
        let bvh = if n == 0 {
            Bvh::new()
        } else {
            Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves)
        };
        CellGeometry {
            shapes,
            bounds,
            order,
            cluster,
            bvh,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.bounds.len()
    }

    /// True if there are no cells.
    pub fn is_empty(&self) -> bool {
        self.bounds.is_empty()
    }

    /// Every cell the disk of `frame` cuts within root ≤ r ≤ tip \[m], with the disk area inside
    /// it, ordered by cell index.
    pub fn cut(&self, frame: &DiskFrame, root: Real, tip: Real) -> Vec<Cut> {
        let n = frame.normal;
        let c = frame.centre;
        // The disk's bounding box: the circle of radius tip spans tip·√(1 − n_k²) along axis k.
        let reach: [Real; 3] = std::array::from_fn(|k| {
            tip * (1.0 - n[k] * n[k]).max(0.0).sqrt() * (1.0 + 1e-12) + 1e-12
        });
        let disk_box = [
            c.x - reach[0],
            c.y - reach[1],
            c.z - reach[2],
            c.x + reach[0],
            c.y + reach[1],
            c.z + reach[2],
        ];
        let touches = |b: &[Real; 6]| {
            let overlaps = (0..3).all(|k| b[k] <= disk_box[k + 3] && b[k + 3] >= disk_box[k]);
            let centre_dist: Real = (0..3)
                .map(|k| n[k] * (0.5 * (b[k] + b[k + 3]) - c[k]))
                .sum();
            let half: Real = (0..3).map(|k| n[k].abs() * 0.5 * (b[k + 3] - b[k])).sum();
            overlaps && centre_dist.abs() <= half * (1.0 + 1e-12) + 1e-12
        };
        let node_touches = |node: &BvhNode| {
            let (mn, mx) = (node.mins(), node.maxs());
            touches(&[mn.x, mn.y, mn.z, mx.x, mx.y, mx.z])
        };
        // The BVH gives the clusters near the disk; their cells are tested in parallel.
        let leaves: Vec<u32> = match self.is_empty() {
            true => Vec::new(),
            false => self.bvh.leaves(node_touches).collect(),
        };
        let mut candidates: Vec<usize> = leaves
            .par_iter()
            .flat_map_iter(|&leaf| {
                let start = leaf as usize * self.cluster;
                let end = (start + self.cluster).min(self.order.len());
                self.order[start..end]
                    .iter()
                    .map(|&i| i as usize)
                    .filter(|&i| touches(&self.bounds[i]))
            })
            .collect();
        candidates.par_sort_unstable();
        candidates
            .par_iter()
            .map_init(Vec::new, |segments, &cell| {
                segments.clear();
                self.section_segments(cell, frame, segments);
                let (area, mx, my) = annulus_moments(segments, root, tip);
                (area > 0.0).then(|| Cut {
                    cell,
                    area,
                    centroid: (mx / area, my / area),
                })
            })
            .flatten()
            .collect()
    }

    /// The oriented segments (in-plane coordinates) of the section of `cell` by the disk plane.
    fn section_segments(&self, cell: usize, frame: &DiskFrame, out: &mut Vec<[Real; 4]>) {
        let project = |p: &Vector3| {
            let d = p - frame.centre.coords;
            (
                frame.normal.dot(&d),
                frame.x_axis.dot(&d),
                frame.y_axis.dot(&d),
            )
        };
        match &self.shapes {
            Shapes::Boxes => {
                let b = &self.bounds[cell];
                let corner = |i: usize| {
                    Vector3::new(
                        b[3 * (i & 1)],
                        b[1 + 3 * ((i >> 1) & 1)],
                        b[2 + 3 * ((i >> 2) & 1)],
                    )
                };
                let corners: [(Real, Real, Real); 8] = std::array::from_fn(|i| project(&corner(i)));
                const FACES: [[usize; 4]; 6] = [
                    [0, 2, 6, 4],
                    [1, 3, 7, 5],
                    [0, 1, 5, 4],
                    [2, 3, 7, 6],
                    [0, 1, 3, 2],
                    [4, 5, 7, 6],
                ];
                for face in FACES {
                    face_segments(face.iter().map(|&i| corners[i]), out);
                }
            }
            Shapes::Polyhedra {
                cell_faces,
                face_nodes,
                nodes,
                vertices,
            } => {
                for f in cell_faces[cell]..cell_faces[cell + 1] {
                    let loop_points = nodes[face_nodes[f]..face_nodes[f + 1]].iter().map(|&v| {
                        project(&Vector3::new(
                            vertices[3 * v],
                            vertices[3 * v + 1],
                            vertices[3 * v + 2],
                        ))
                    });
                    face_segments(loop_points, out);
                }
            }
        }
        orient_outward(out);
    }
}

/// Interleaves the low 21 bits of three integers.
/// The 30-bit Morton key of three 10-bit coordinates (bits interleaved x, y, z from the lowest).
fn morton(x: u64, y: u64, z: u64) -> u64 {
    fn spread(mut v: u64) -> u64 {
        v &= 0x3ff;
        v = (v | v << 16) & 0x0300_00ff;
        v = (v | v << 8) & 0x0300_f00f;
        v = (v | v << 4) & 0x030c_30c3;
        v = (v | v << 2) & 0x0924_9249;
        v
    }
    spread(x) | spread(y) << 1 | spread(z) << 2
}

/// Adds the segments where one face (its vertex loop as (height, x', y')) crosses the plane.
/// Walking the loop, each maximal run of vertices at or above the plane starts at one crossing
/// and ends at another; the segment joins them. Orientation is fixed later.
fn face_segments(points: impl Iterator<Item = (Real, Real, Real)>, out: &mut Vec<[Real; 4]>) {
    let mut loop_points: [(Real, Real, Real); 64] = [(0.0, 0.0, 0.0); 64];
    let mut len = 0;
    let mut overflow: Vec<(Real, Real, Real)> = Vec::new();
    for p in points {
        if len < loop_points.len() {
            loop_points[len] = p;
        } else {
            overflow.push(p);
        }
        len += 1;
    }
    let all: Vec<(Real, Real, Real)>;
    let pts: &[(Real, Real, Real)] = if overflow.is_empty() {
        &loop_points[..len]
    } else {
        all = loop_points.iter().copied().chain(overflow).collect();
        &all
    };
    let above = |p: &(Real, Real, Real)| p.0 >= 0.0;
    let m = pts.len();
    // Start the walk at a vertex below the plane, if any.
    let Some(start) = (0..m).find(|&i| !above(&pts[i])) else {
        return;
    };
    if pts.iter().all(|p| !above(p)) {
        return;
    }
    let crossing = |a: &(Real, Real, Real), b: &(Real, Real, Real)| {
        let t = a.0 / (a.0 - b.0);
        (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
    };
    let mut entry: Option<(Real, Real)> = None;
    for k in 0..m {
        let a = &pts[(start + k) % m];
        let b = &pts[(start + k + 1) % m];
        match (above(a), above(b)) {
            (false, true) => entry = Some(crossing(a, b)),
            (true, false) => {
                let exit = crossing(a, b);
                if let Some(e) = entry.take() {
                    if e != exit {
                        out.push([e.0, e.1, exit.0, exit.1]);
                    }
                }
            }
            _ => {}
        }
    }
}

/// Orients every segment so that the section lies on its left (counter-clockwise boundary seen
/// from +n): the mean of the segment end points is inside a convex section.
fn orient_outward(segments: &mut [[Real; 4]]) {
    if segments.is_empty() {
        return;
    }
    let k = 2.0 * segments.len() as Real;
    let (cx, cy) = segments
        .iter()
        .fold((0.0, 0.0), |(x, y), s| (x + s[0] + s[2], y + s[1] + s[3]));
    let (cx, cy) = (cx / k, cy / k);
    for s in segments.iter_mut() {
        let cross = (s[2] - s[0]) * (cy - s[1]) - (s[3] - s[1]) * (cx - s[0]);
        if cross < 0.0 {
            *s = [s[2], s[3], s[0], s[1]];
        }
    }
}

/// Area and first moments (about the disk centre, in-plane) of the region bounded by
/// `segments` inside the annulus root ≤ r ≤ tip.
pub fn annulus_moments(segments: &[[Real; 4]], root: Real, tip: Real) -> (Real, Real, Real) {
    let (a, mx, my) = circle_moments(segments, tip);
    if root <= 0.0 {
        return (a, mx, my);
    }
    let (b, nx, ny) = circle_moments(segments, root);
    (a - b, mx - nx, my - ny)
}

/// Area and first moments of the region bounded by counter-clockwise `segments` inside the
/// circle of radius `radius` about the origin: the sum over segments of (triangle origin–P–Q) ∩
/// circle, with straight parts inside the circle and circular arcs outside.
pub fn circle_moments(segments: &[[Real; 4]], radius: Real) -> (Real, Real, Real) {
    let r2 = radius * radius;
    let mut total = (0.0, 0.0, 0.0);
    let mut add = |p: (Real, Real), q: (Real, Real)| {
        let mid = (0.5 * (p.0 + q.0), 0.5 * (p.1 + q.1));
        if mid.0 * mid.0 + mid.1 * mid.1 <= r2 {
            let area = 0.5 * (p.0 * q.1 - p.1 * q.0);
            total.0 += area;
            total.1 += area * (p.0 + q.0) / 3.0;
            total.2 += area * (p.1 + q.1) / 3.0;
        } else {
            let theta_p = p.1.atan2(p.0);
            let dtheta = (p.0 * q.1 - p.1 * q.0).atan2(p.0 * q.0 + p.1 * q.1);
            let theta_q = theta_p + dtheta;
            let k = r2 * radius / 3.0;
            total.0 += 0.5 * r2 * dtheta;
            total.1 += k * (theta_q.sin() - theta_p.sin());
            total.2 += k * (theta_p.cos() - theta_q.cos());
        }
    };
    for s in segments {
        let (p, q) = ((s[0], s[1]), (s[2], s[3]));
        // Where the segment P + t(Q − P) crosses the circle, for t in (0, 1).
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let a = dx * dx + dy * dy;
        if a == 0.0 {
            continue;
        }
        let b = p.0 * dx + p.1 * dy;
        let c = p.0 * p.0 + p.1 * p.1 - r2;
        let disc = b * b - a * c;
        let mut cuts = [0.0, 1.0, 1.0, 1.0];
        let mut count = 1;
        if disc > 0.0 {
            let root = disc.sqrt();
            for t in [(-b - root) / a, (-b + root) / a] {
                if t > 0.0 && t < 1.0 {
                    cuts[count] = t;
                    count += 1;
                }
            }
        }
        cuts[count] = 1.0;
        for w in 0..count {
            let (t0, t1) = (cuts[w], cuts[w + 1]);
            add(
                (p.0 + t0 * dx, p.1 + t0 * dy),
                (p.0 + t1 * dx, p.1 + t1 * dy),
            );
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::frames::RotationSense;
    use crate::util::math::Point3;

    /// Large clusters (the layout of meshes beyond 4 M cells) find exactly the cells and
    /// areas that the default 16-cell clusters find.
    #[test]
    fn cluster_size_does_not_change_the_cut() {
        let side = 24;
        let h = 1.0 / side as Real;
        let mut min = Vec::new();
        let mut max = Vec::new();
        for k in 0..side {
            for j in 0..side {
                for i in 0..side {
                    let lo = [i, j, k].map(|q| q as Real * h);
                    min.extend(lo);
                    max.extend(lo.map(|x| x + h));
                }
            }
        }
        let bounds = |min: &[Real], max: &[Real]| -> Vec<[Real; 6]> {
            (0..min.len() / 3)
                .map(|i| {
                    let (a, b) = (&min[3 * i..3 * i + 3], &max[3 * i..3 * i + 3]);
                    [a[0], a[1], a[2], b[0], b[1], b[2]]
                })
                .collect()
        };
        let small = CellGeometry::build(Shapes::Boxes, bounds(&min, &max));
        let large = CellGeometry::build_with_leaves(Shapes::Boxes, bounds(&min, &max), 64);
        assert_eq!(small.cluster, MIN_CLUSTER);
        assert_eq!(large.cluster, 256);
        let frame =
            DiskFrame::from_angles(Point3::new(0.5, 0.5, 0.5), 0.7, 0.4, RotationSense::Ccw);
        let a = small.cut(&frame, 0.05, 0.4);
        assert!(a.len() > 500, "{} cells", a.len());
        assert_eq!(a, large.cut(&frame, 0.05, 0.4));
    }
}
