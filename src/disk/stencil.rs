//! How a disk meets the host's flow beyond its own cells: the velocity each blade element reads
//! taken around its disk cell (or at the disk plane) rather than at the cell's centre, and each
//! disk cell's force optionally spread along the disk normal over the host cells next to it (a
//! smooth, conservative kernel).
//!
//! A thin loaded disk changes the flow through it: the swirl jumps from zero to its wake value,
//! and a blade element sees the mean of the two (half the jump: momentum theory's a'). A host
//! whose convection is upwind-biased gives the loaded cell the value leaving it, the whole jump;
//! a central scheme gives about half. Read around the cell — linear, at its centre, between the
//! nearest cells upstream and downstream of it — the blade element sees the mean in either host,
//! and the axial velocity (smooth through the disk) to second order at the force. Read at the
//! disk plane, it sees the axial velocity where the disk is, and with the force shared by the
//! same two cells the force acts there too.
//!
//! A collocated host (Rhie–Chow face interpolation) cannot balance a force that jumps from one
//! cell to the next with its pressure gradient: the pressure decouples (a checkerboard) and the
//! velocity of the loaded cell is biased along the force. Spread over a few cells, the force
//! is smooth on the host's scale.
//!
//! For each disk cell i (volume V_i, size h_i = V_i^(1/3)) its column is the host cells j whose
//! centre projects onto the disk plane within h_i/2 of the projection of i's centre and lies
//! within a distance D_i of the plane. The force F_i goes to the column's cells with weights
//! w_ij = K(d_j/(W h_i)) V_j / Σ_j K V_j, K(t) = cos²(πt/2) for |t| < 1 (d_j the signed distance
//! from the plane, W = `spread_cells`), so Σ_j w_ij = 1: the total force is unchanged. The
//! implicit coefficient a_i follows the force: a_j = a_i w_ij V_i / V_j (Σ_j a_j V_j = a_i V_i).

use crate::disk::DiskCell;
use crate::geometry::frames::DiskFrame;
use crate::rotor::{Coupling, VelocityAt};
use crate::util::math::{Point3, Real, Vector3};

/// A host cell read or loaded on behalf of a disk cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// Host cell index.
    pub cell: usize,
    /// Its place in the model's merged disk-cell list (the sparse arrays).
    pub slot: usize,
    /// Weight: of its velocity in the disk cell's, or of the disk cell's force per unit
    /// volume in its source \[1/m³].
    pub weight: Real,
    /// For a loaded cell, the share of the disk cell's implicit coefficient, w V_i / V_j.
    pub implicit_weight: Real,
    /// The disk cell (index into the disk) it belongs to.
    pub from: usize,
}

/// The columns of a disk: what each disk cell reads, and every loaded host cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// Disk cell k reads `reads[read_start[k]..read_start[k + 1]]`.
    read_start: Vec<usize>,
    reads: Vec<Entry>,
    /// The loaded cells, sorted by host cell (then by disk cell).
    targets: Vec<Entry>,
    /// Disk cells that read at their centre although the plane or around was asked for: their
    /// column holds no host cell on one side.
    centre_reads: usize,
}

impl Columns {
    /// What disk cell `k` reads: its velocity is Σ weight × u(cell).
    #[inline]
    pub fn reads(&self, k: usize) -> &[Entry] {
        &self.reads[self.read_start[k]..self.read_start[k + 1]]
    }

    /// Every loaded host cell with its disk cell and weights, sorted by host cell.
    pub fn targets(&self) -> &[Entry] {
        &self.targets
    }

    /// How many disk cells read at their centre although the plane or around was asked for (no
    /// host cell next to them on one side: the mesh's edge, or another rank's cell that the
    /// host did not register as its halo).
    pub fn centre_reads(&self) -> usize {
        self.centre_reads
    }

    /// Every host cell read or loaded, mutable (to set the slots).
    pub(crate) fn entries_mut(&mut self) -> impl Iterator<Item = &mut Entry> {
        self.reads.iter_mut().chain(self.targets.iter_mut())
    }

    /// Every host cell read or loaded.
    pub(crate) fn entries(&self) -> impl Iterator<Item = &Entry> {
        self.reads.iter().chain(self.targets.iter())
    }
}

/// The spreading kernel K(t) = cos²(πt/2) on |t| < 1.
fn kernel(t: Real) -> Real {
    if t.abs() >= 1.0 {
        0.0
    } else {
        (0.5 * std::f64::consts::PI * t).cos().powi(2)
    }
}

/// A host cell near the disk: its index, signed distance from the plane and in-plane position.
struct Candidate {
    cell: usize,
    distance: Real,
    plane: (Real, Real),
}

/// The host cells near a disk, bucketed by their in-plane position (buckets as wide as the
/// largest disk cell), so that each disk cell's column is found among 3 × 3 buckets.
struct Neighbourhood<'a> {
    frame: &'a DiskFrame,
    centres: &'a [Real],
    bucket: Real,
    buckets: std::collections::HashMap<(i64, i64), Vec<Candidate>>,
}

impl<'a> Neighbourhood<'a> {
    /// The host cells (`centres` 3n \[m]) within `depth` \[m] of the plane at `frame` and
    /// within `radius` \[m] of its axis, in buckets of width `bucket` \[m].
    fn new(
        frame: &'a DiskFrame,
        centres: &'a [Real],
        (depth, radius, bucket): (Real, Real, Real),
    ) -> Self {
        let mut near = Neighbourhood {
            frame,
            centres,
            bucket: bucket.max(Real::MIN_POSITIVE),
            buckets: Default::default(),
        };
        for c in 0..centres.len() / 3 {
            let x = near.centre(c);
            let distance = (x - frame.centre).dot(&frame.normal);
            if distance.abs() > depth {
                continue;
            }
            let plane = near.in_plane(&x);
            if (plane.0 * plane.0 + plane.1 * plane.1).sqrt() > radius {
                continue;
            }
            let candidate = Candidate {
                cell: c,
                distance,
                plane,
            };
            near.buckets
                .entry(near.key(plane))
                .or_default()
                .push(candidate);
        }
        near
    }

    fn centre(&self, c: usize) -> Point3 {
        let x = &self.centres[3 * c..3 * c + 3];
        Point3::new(x[0], x[1], x[2])
    }

    fn in_plane(&self, x: &Point3) -> (Real, Real) {
        let d = x - self.frame.centre;
        (d.dot(&self.frame.x_axis), d.dot(&self.frame.y_axis))
    }

    fn key(&self, (a, b): (Real, Real)) -> (i64, i64) {
        (
            (a / self.bucket).floor() as i64,
            (b / self.bucket).floor() as i64,
        )
    }

    /// Disk cell `i`'s column (size `h` \[m]): the host cells whose centre projects onto the
    /// plane within h/2 of `i`'s and lies within `reach` \[m] of the plane (and `i` itself).
    fn column<'s>(&'s self, i: usize, h: Real, reach: Real, out: &mut Vec<&'s Candidate>) {
        out.clear();
        let own = self.in_plane(&self.centre(i));
        let (ka, kb) = self.key(own);
        for a in ka - 1..=ka + 1 {
            for b in kb - 1..=kb + 1 {
                for cand in self.buckets.get(&(a, b)).into_iter().flatten() {
                    let (da, db) = (cand.plane.0 - own.0, cand.plane.1 - own.1);
                    let off = (da * da + db * db).sqrt();
                    if (off <= 0.5 * h || cand.cell == i) && cand.distance.abs() <= reach {
                        out.push(cand);
                    }
                }
            }
        }
    }
}

/// The columns of the disk cells `cells` of a disk at `frame` (tip radius `tip` \[m]), the first
/// `owned_cells` of them this rank's, among the host's cells (`centres` 3n \[m], `volumes` n
/// \[m³]), of which the first `owned` are this rank's: the others (a parallel host's halo) are
/// read, never loaded (`docs/theory/coupling.md`).
pub(crate) fn columns(
    coupling: &Coupling,
    frame: &DiskFrame,
    tip: Real,
    (cells, owned_cells): (&[DiskCell], usize),
    (centres, volumes, owned): (&[Real], &[Real], usize),
) -> Columns {
    let size = |c: usize| volumes[c].cbrt();
    let reach = |h: Real| h * coupling.spread_cells.max(2.0);
    let largest = cells.iter().map(|d| size(d.cell)).fold(0.0, Real::max);
    let near = Neighbourhood::new(frame, centres, (reach(largest), tip + largest, largest));
    let mut out = Columns::default();
    let (mut column, mut shares) = (Vec::new(), Vec::new());
    for (k, disk_cell) in cells.iter().enumerate() {
        let i = disk_cell.cell;
        let h = size(i);
        near.column(i, h, reach(h), &mut column);
        out.read_start.push(out.reads.len());
        let entry = |cell: usize, weight: Real, implicit_weight: Real| Entry {
            cell,
            slot: 0,
            weight,
            implicit_weight,
            from: k,
        };
        // The velocity at the plane (or around the disk cell, at its centre): linear between
        // the nearest cell on each side.
        let at = match coupling.velocity {
            VelocityAt::Around => (near.centre(i) - frame.centre).dot(&frame.normal),
            _ => 0.0,
        };
        let bracket = bracket(coupling, &column, (i, h), at);
        match bracket {
            Some(pair) => out.reads.extend(pair.map(|(cell, w)| entry(cell, w, 0.0))),
            None => {
                out.centre_reads +=
                    usize::from(coupling.velocity != VelocityAt::Cell && k < owned_cells);
                out.reads.push(entry(i, 1.0, 0.0));
            }
        }
        force_shares(coupling, &column, volumes, (i, h), bracket, &mut shares);
        for &(cell, w) in shares.iter().filter(|&&(c, w)| c < owned && w > 0.0) {
            let v = volumes[cell];
            out.targets.push(entry(cell, w / v, w * volumes[i] / v));
        }
    }
    out.read_start.push(out.reads.len());
    out.targets.sort_by_key(|t| (t.cell, t.from));
    out
}

/// The point a disk cell reads, at distance `at` \[m] from the plane (0: the plane; around
/// cell `i` of size `h` \[m]: its own centre, itself and the cells of its own layer — within
/// 1e-9 h of it along the normal — left out), between the nearest cells of its column on
/// either side: (cell, weight) twice, or `None` where one side has no cell (or the coupling
/// reads the cell itself). At the plane without spreading the force goes to the same two
/// cells with the same weights, so that the blade element reads and loads the host at one
/// point, the plane (a share on another rank's cell is loaded there: that rank evaluates this
/// disk cell from its halo too).
fn bracket(
    coupling: &Coupling,
    column: &[&Candidate],
    (i, h): (usize, Real),
    at: Real,
) -> Option<[(usize, Real); 2]> {
    let around = coupling.velocity == VelocityAt::Around;
    // Around a cell, only the layers above and below it: a neighbour of its own layer (the
    // points of a flat disk grid, whose centres differ along n by round-off) is no side.
    let layer = 1e-9 * h;
    let beside = column
        .iter()
        .filter(|c| !(around && (c.cell == i || (c.distance - at).abs() <= layer)));
    let above = beside
        .clone()
        .filter(|c| c.distance >= at)
        .min_by(|a, b| a.distance.total_cmp(&b.distance));
    let below = beside
        .filter(|c| c.distance < at)
        .max_by(|a, b| a.distance.total_cmp(&b.distance));
    match (coupling.velocity, above, below) {
        (VelocityAt::Plane | VelocityAt::Around, Some(up), Some(down)) => {
            let span = up.distance - down.distance;
            Some([
                (down.cell, (up.distance - at) / span),
                (up.cell, (at - down.distance) / span),
            ])
        }
        _ => None,
    }
}

/// Each loaded cell's share w of disk cell `i`'s force (size `h` \[m]) into `shares`: the
/// spreading kernel's along the normal, normalised over the whole column (a share on another
/// rank's cell is loaded by that rank, from its halo copy of this disk cell); else the plane's
/// two cells of `bracket`; else the disk cell's own.
fn force_shares(
    coupling: &Coupling,
    column: &[&Candidate],
    volumes: &[Real],
    (i, h): (usize, Real),
    bracket: Option<[(usize, Real); 2]>,
    shares: &mut Vec<(usize, Real)>,
) {
    let width = coupling.spread_cells * h;
    let total: Real = if width > 0.0 {
        column
            .iter()
            .map(|c| kernel(c.distance / width) * volumes[c.cell])
            .sum()
    } else {
        0.0
    };
    shares.clear();
    if total > 0.0 {
        shares.extend(
            column
                .iter()
                .map(|c| (c.cell, kernel(c.distance / width) * volumes[c.cell] / total)),
        );
    } else if let Some(pair) =
        bracket.filter(|_| width == 0.0 && coupling.velocity == VelocityAt::Plane)
    {
        shares.extend(pair);
    } else {
        shares.push((i, 1.0));
    }
}

/// The velocity disk cell `k` reads: Σ weight × u at its entries, each found by `at`.
#[inline]
pub(crate) fn velocity(reads: &[Entry], at: impl Fn(&Entry) -> Vector3) -> Vector3 {
    reads
        .iter()
        .fold(Vector3::zeros(), |u, e| u + at(e) * e.weight)
}
