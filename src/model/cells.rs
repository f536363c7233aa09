//! The host's cells and the rotors located in them: registering the cells (centres and
//! volumes, then boxes or polyhedra for floating disks, then the halo of a parallel host),
//! naming a rotor's own cells, moving a rotor, and the coverage of every disk.

use super::reduction::sum_all;
use super::Model;
use crate::disk::{line, Coverage, Disk};
use crate::geometry::{CellGeometry, DiskFrame};
use crate::rotor::Selection;
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real};

impl Model {
    /// Registers the host's `n = volumes.len()` cells: `centres` holds 3n interleaved
    /// coordinates \[m], `volumes` n volumes \[m³] (> 0). Locates every rotor's disk cells.
    pub fn set_cells(&mut self, centres: &[Real], volumes: &[Real]) -> Result<()> {
        let n = volumes.len();
        if centres.len() != 3 * n {
            return Err(Error::size(format!(
                "{} centre values for {n} cells; expected {} (3 × {n})",
                centres.len(),
                3 * n
            ))
            .in_call("set_cells"));
        }
        if let Some(i) = volumes.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::input(format!(
                "cell {i} has volume {}; volumes must be finite and > 0",
                volumes[i]
            ))
            .in_call("set_cells"));
        }
        if let Some(k) = centres.iter().position(|v| !v.is_finite()) {
            return Err(Error::input(format!(
                "cell {} has a non-finite centre coordinate {} ({})",
                k / 3,
                centres[k],
                ["x", "y", "z"][k % 3]
            ))
            .in_call("set_cells"));
        }
        crate::util::memory::check_fits(
            &format!("keeping the {n} cells' centres and volumes"),
            (n * CELL_BYTES) as f64,
            crate::util::memory::available_bytes(),
            "register the cells of this rank only (a parallel host), or fewer cells",
        )
        .map_err(|e| e.in_call("set_cells"))?;
        // A geometry of another cell count no longer describes the cells; new cells have no halo.
        let geometry = self.geometry.as_ref().filter(|g| g.len() == n);
        let keeps_geometry = geometry.is_some();
        let (disks, warnings) = self.locate_all(centres, volumes, geometry, 0)?;
        if !keeps_geometry {
            self.geometry = None;
        }
        self.halo = 0;
        self.set_disks(disks, warnings);
        self.cells = Some((centres.to_vec(), volumes.to_vec()));
        Ok(())
    }

    /// Registers the cells' geometry as axis-aligned boxes (3n interleaved min and max
    /// corners \[m]), for floating disks. The cells are the same as those of `set_cells`.
    pub fn set_cell_boxes(&mut self, min: &[Real], max: &[Real]) -> Result<()> {
        check_geometry_fits("set_cell_boxes", min.len() / 3)?;
        self.set_geometry(CellGeometry::boxes(min, max)?)
    }

    /// Registers the cells' geometry as polyhedra in CSR form (see
    /// [`CellGeometry::polyhedra`]), for floating disks.
    pub fn set_cell_polyhedra(
        &mut self,
        cell_faces: &[usize],
        face_nodes: &[usize],
        nodes: &[usize],
        vertices: &[Real],
    ) -> Result<()> {
        check_geometry_fits("set_cell_polyhedra", cell_faces.len().saturating_sub(1))?;
        self.set_geometry(CellGeometry::polyhedra(
            cell_faces, face_nodes, nodes, vertices,
        )?)
    }

    /// Locates the rotors in the registered cells with `geometry`; on success it becomes the
    /// model's (nothing changes on an error).
    fn set_geometry(&mut self, geometry: CellGeometry) -> Result<()> {
        if let Some((centres, volumes)) = &self.cells {
            let (disks, warnings) =
                self.locate_all(centres, volumes, Some(&geometry), self.halo)?;
            self.set_disks(disks, warnings);
        }
        self.geometry = Some(geometry);
        Ok(())
    }

    /// Marks the last `count` registered cells as a parallel host's halo: copies of cells other
    /// ranks own, which a rotor's coupling may read (the cells next to a disk cell along the
    /// normal, of `"velocity": "around"` and `"plane"`) but which are never disk cells, never
    /// loaded and never counted. With a one-layer halo that read is partition-invariant. The arrays of every call
    /// keep all registered cells (halo included, the host fills their velocity; their source
    /// is 0). `set_cells` clears it; locates every rotor again.
    pub fn set_halo_cells(&mut self, count: usize) -> Result<()> {
        let Some((centres, volumes)) = &self.cells else {
            return Err(Error::order(
                "set_halo_cells was called before set_cells: register the cells (halo last) first",
            ));
        };
        if count > volumes.len() {
            return Err(Error::size(format!(
                "{count} halo cells, but only {} cells are registered",
                volumes.len()
            ))
            .in_call("set_halo_cells"));
        }
        let (disks, warnings) = self.locate_all(centres, volumes, self.geometry.as_ref(), count)?;
        self.set_disks(disks, warnings);
        self.halo = count;
        Ok(())
    }

    /// Makes `disks` the rotors' located disks (per-cell buffers sized to them).
    fn set_disks(&mut self, disks: Vec<Disk>, warnings: Vec<Option<String>>) {
        for (last, disk) in self.last.iter_mut().zip(&disks) {
            last.resize(disk);
        }
        self.disks = disks;
        self.warnings = warnings;
        self.index_disk_cells();
    }

    /// Merges the disks' cells into `disk_cells` and gives each disk cell its slot there.
    fn index_disk_cells(&mut self) {
        let mut merged: Vec<usize> = self.disks.iter().flat_map(Disk::host_cells).collect();
        merged.sort_unstable();
        merged.dedup();
        for disk in &mut self.disks {
            disk.set_slots(&merged);
        }
        self.disk_cells = merged;
    }

    /// Moves rotor `index` to a new pose (centre \[m], pitch and bank \[rad]) and locates its
    /// cells again, querying the existing cell index.
    pub fn set_rotor_pose(
        &mut self,
        index: usize,
        centre: [Real; 3],
        pitch: Real,
        bank: Real,
    ) -> Result<()> {
        self.check_rotor("set_rotor_pose", index)?;
        if !(centre.iter().all(|v| v.is_finite()) && pitch.is_finite() && bank.is_finite()) {
            return Err(Error::input(format!(
                "centre {centre:?}, pitch {pitch}, bank {bank} must be finite"
            ))
            .in_call("set_rotor_pose"));
        }
        let sense = self.disks[index].frame().sense;
        let frame = DiskFrame::from_angles(Point3::from(centre), pitch, bank, sense);
        self.relocate(index, frame)
    }

    /// Locates rotor `index` again with its disk at `frame` (or only moves the disk before
    /// `set_cells`); nothing changes on an error.
    fn relocate(&mut self, index: usize, frame: DiskFrame) -> Result<()> {
        match self.locate_at(index, frame)? {
            Some((disk, warning)) => self.place(index, disk, warning),
            None => self.disks[index] = Disk::unlocated(frame),
        }
        Ok(())
    }

    /// Rotor `index`'s disk located in the registered cells at `frame`, with its coverage
    /// warning (`None` before `set_cells`); the model is left as it is.
    pub(super) fn locate_at(
        &self,
        index: usize,
        frame: DiskFrame,
    ) -> Result<Option<(Disk, Option<String>)>> {
        let Some((centres, volumes)) = &self.cells else {
            return Ok(None);
        };
        let (rotor, selection) = (&self.rotors[index], &self.selections[index]);
        let hosts = (
            centres.as_slice(),
            volumes.as_slice(),
            volumes.len() - self.halo,
        );
        let width = self.line_widths(&[(index, frame)], hosts)?[0];
        let mut disk = match width {
            Some(widths) => Disk::locate_line(rotor, frame, hosts, widths),
            None => Disk::locate(rotor, selection, frame, hosts, self.geometry.as_ref())?,
        };
        self.reduce_coverage(std::slice::from_mut(&mut disk))?;
        let warning = disk.check_coverage(rotor, selection)?;
        Ok(Some((disk, warning)))
    }

    /// Makes `disk` (with its coverage `warning`) rotor `index`'s located disk.
    pub(super) fn place(&mut self, index: usize, disk: Disk, warning: Option<String>) {
        self.last[index].resize(&disk);
        self.disks[index] = disk;
        self.warnings[index] = warning;
        self.index_disk_cells();
    }

    /// Names rotor `index`'s disk cells instead of its configured selection: `cells` are host
    /// cell indices (ascending, each once) and `areas` the disk area ΔS \[m²] each stands for
    /// (finite, > 0); the blade element of each sits at the cell's centre. For hosts that find
    /// their disk cells themselves (a marked zone, a disk-point grid). The cells are located
    /// at once if `set_cells` was called, and again after every `set_cells` and pose change.
    pub fn set_rotor_cells(&mut self, index: usize, cells: &[usize], areas: &[Real]) -> Result<()> {
        self.check_rotor("set_rotor_cells", index)?;
        if cells.len() != areas.len() {
            return Err(Error::size(format!(
                "{} cells but {} areas; give one area per cell",
                cells.len(),
                areas.len()
            ))
            .in_call("set_rotor_cells"));
        }
        if let Some(k) = areas.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(Error::input(format!(
                "the area of cell {} is {}; areas must be finite and > 0",
                cells[k], areas[k]
            ))
            .in_call("set_rotor_cells"));
        }
        if let Some(k) = cells.windows(2).position(|w| w[0] >= w[1]) {
            return Err(Error::input(format!(
                "cells must be ascending without repeats; {} is followed by {}",
                cells[k],
                cells[k + 1]
            ))
            .in_call("set_rotor_cells"));
        }
        let named = Selection::Named {
            cells: cells.to_vec(),
            areas: areas.to_vec(),
        };
        let previous = std::mem::replace(&mut self.selections[index], named);
        let frame = *self.disks[index].frame();
        self.relocate(index, frame).inspect_err(|_| {
            self.selections[index] = previous;
        })
    }

    /// Every rotor located in the cells (`centres` 3n [m], `volumes` n [m³], the last `halo`
    /// of them a parallel host's halo) and `geometry`, with the coverage warnings; the model
    /// itself is left as it is. Floating rotors wait for the geometry.
    fn locate_all(
        &self,
        centres: &[Real],
        volumes: &[Real],
        geometry: Option<&CellGeometry>,
        halo: usize,
    ) -> Result<(Vec<Disk>, Vec<Option<String>>)> {
        let mut disks = Vec::with_capacity(self.rotors.len());
        let owned = volumes.len() - halo;
        let frames: Vec<_> = self.disks.iter().map(|d| *d.frame()).enumerate().collect();
        let widths = self.line_widths(&frames, (centres, volumes, owned))?;
        for (i, (rotor, selection)) in self.rotors.iter().zip(&self.selections).enumerate() {
            let frame = frames[i].1;
            disks.push(match widths[i] {
                Some(epsilon) => {
                    Disk::locate_line(rotor, frame, (centres, volumes, owned), epsilon)
                }
                None if selection.is_floating() && geometry.is_none() => Disk::unlocated(frame),
                None => Disk::locate(rotor, selection, frame, (centres, volumes, owned), geometry)?,
            });
        }
        self.reduce_coverage(&mut disks)?;
        let warnings = self
            .rotors
            .iter()
            .zip(&self.selections)
            .zip(&disks)
            .map(|((rotor, selection), disk)| disk.check_coverage(rotor, selection))
            .collect::<Result<_>>()?;
        Ok((disks, warnings))
    }

    /// The kernel widths \[m] of each actuator line among the rotors `located` (index, frame),
    /// `None` for a disk, from the sizes of the cells (`centres` 3n \[m], `volumes` n \[m³], the
    /// first `owned` this rank's) summed across the ranks in one reduction.
    fn line_widths(
        &self,
        located: &[(usize, DiskFrame)],
        cells: (&[Real], &[Real], usize),
    ) -> Result<Vec<Option<(Real, Real)>>> {
        let is_line = |i: usize| self.rotors[i].line().is_some();
        if !located.iter().any(|&(i, _)| is_line(i)) {
            return Ok(vec![None; located.len()]);
        }
        let mut sums: Vec<Real> = located
            .iter()
            .flat_map(|&(i, frame)| match is_line(i) {
                true => line::cell_size_sums(&self.rotors[i], &frame, cells),
                false => [0.0; 2],
            })
            .collect();
        sum_all(&mut sums, self.reducer.as_ref(), &mut Vec::new())?;
        located
            .iter()
            .zip(sums.chunks(2))
            .map(|(&(i, _), s)| match is_line(i) {
                true => line::kernel_widths(&self.rotors[i], [s[0], s[1]]).map(Some),
                false => Ok(None),
            })
            .collect()
    }

    /// Sums the disks' coverage (cells, area, centre reads) across the ranks of a parallel host.
    fn reduce_coverage(&self, disks: &mut [Disk]) -> Result<()> {
        let mut coverage: Vec<Coverage> = disks
            .iter()
            .map(|d| d.coverage().unwrap_or_default())
            .collect();
        sum_all(&mut coverage, self.reducer.as_ref(), &mut Vec::new())?;
        for (disk, summed) in disks.iter_mut().zip(coverage) {
            if disk.coverage().is_some() {
                disk.set_coverage(summed);
            }
        }
        Ok(())
    }
}

/// Bytes the model keeps per registered cell: its centre and volume.
const CELL_BYTES: usize = 4 * std::mem::size_of::<Real>();

/// Bytes per cell of a floating disk's cell geometry: the bounds (6 values) and the BVH over
/// them, with its build's scratch.
const GEOMETRY_BYTES: usize = 160;

/// The cell geometry of `n` cells fits in the machine's memory (else a size error, before
/// anything is allocated).
fn check_geometry_fits(function: &'static str, n: usize) -> Result<()> {
    crate::util::memory::check_fits(
        &format!("the geometry and bounding-volume hierarchy of {n} cells"),
        (n as f64) * GEOMETRY_BYTES as f64,
        crate::util::memory::available_bytes(),
        "register the cells of this rank only (a parallel host), or fewer cells",
    )
    .map_err(|e| e.in_call(function))
}
