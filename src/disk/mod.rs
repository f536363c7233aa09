//! A located disk: the frame of a rotor's disk at its current pose and the host cells it
//! covers, each with the geometry that does not change between evaluations (radius, azimuth,
//! unit vectors, disk area, section), its coverage of the annulus, and the coupling stencils
//! ([`stencil`]) of the cells next to it. Rebuilt by `set_cells` and by every pose change.
//! Uses [`crate::rotor`] and the layers below it.

use std::f64::consts::TAU;

use rayon::prelude::*;
use serde::Serialize;

pub mod line;
pub mod stencil;

pub use line::LineCells;
pub use stencil::{Columns, Entry};

use crate::config::CoveragePolicy;
use crate::geometry::cells::CellGeometry;
use crate::geometry::frames::DiskFrame;
use crate::rotor::{Rotor, Selection};
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};
use stencil::columns;

/// How well a disk is covered by the cells that represent it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Coverage {
    /// Cells the host registered (all ranks after the reduction).
    pub host_cells: usize,
    /// Cells located.
    pub cells: usize,
    /// Σ ΔS over the located cells \[m²].
    pub area: Real,
    /// The annulus area π(R² − r_root²) \[m²].
    pub annulus_area: Real,
    /// Disk cells that read the velocity at their centre although the coupling asks for the
    /// disk plane (no host cell across the plane next to them).
    pub centre_reads: usize,
}

impl Coverage {
    /// The fraction of the annulus outside every cell.
    pub fn uncovered_fraction(&self) -> Real {
        (1.0 - self.area / self.annulus_area).max(0.0)
    }
}

/// Uncovered fractions below this count as full coverage of a floating disk (round-off of the
/// exact area sums).
pub const COVERAGE_TOLERANCE: Real = 1e-9;

/// Largest |1 − Σ ΔS / annulus area| of an embedded disk without a warning: its ΔS = V/t
/// represents the annulus only as well as whole cells fill the slab.
pub const EMBEDDED_COVERAGE_TOLERANCE: Real = 0.05;

/// Smallest radius of a blade element, as a fraction of the tip radius.
const MIN_RADIUS_FRACTION: Real = 1e-3;

/// Disk area of a cut cell, per (cell volume)^(2/3), below which the cell is left out.
const SLIVER_AREA: Real = 1e-9;

/// A cell's share of the rotor's time-averaged load, N_b·ΔS/(2πr): the force on the blades of
/// a disk cell is this share times the force per unit span of one blade (`docs/theory/blade-element.md` eq. 8).
#[inline]
pub fn disk_area_share(blades: u32, area: Real, r: Real) -> Real {
    blades as Real * area / (TAU * r)
}

/// A located disk cell with the geometry that does not change between evaluations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskCell {
    /// Index of the host cell.
    pub cell: usize,
    /// Index of the host cell in the model's merged list of disk cells
    /// ([`Model::disk_cells`](crate::Model::disk_cells)): where the sparse arrays hold it.
    pub slot: usize,
    /// Radius of the blade element in the disk plane \[m].
    pub r: Real,
    /// Azimuth ψ \[rad].
    pub psi: Real,
    /// cos ψ.
    pub cos_psi: Real,
    /// sin ψ.
    pub sin_psi: Real,
    /// Unit radial vector r̂ (global).
    pub radial: Vector3,
    /// Unit tangential vector ψ̂ (global): the direction of blade motion.
    pub tangential: Vector3,
    /// The blade element's position minus the hub, r·r̂ in the disk plane \[m]: the moment arm
    /// of the cell's force (the force acts on the blade, not at the host cell's centre, which
    /// may sit off the disk plane or, for a cut cell, away from the area centroid).
    pub offset: Vector3,
    /// Disk area ΔS that the cell represents \[m²].
    pub area: Real,
    /// The cell's share of the rotor, N_b·ΔS/(2πr) \[m] ([`disk_area_share`]).
    pub share: Real,
    /// 1 / cell volume [1/m³].
    pub inv_volume: Real,
    /// Chord \[m].
    pub chord: Real,
    /// Twist relative to the collective's reference station \[rad].
    pub twist: Real,
    /// Inner and outer airfoil (indices into the rotor's airfoils) and the outer weight.
    pub airfoils: (usize, usize, Real),
    /// Tip (and root) loss factor where it depends on the radius only; NaN where it depends
    /// on the inflow angle and is computed per evaluation.
    pub radial_loss: Real,
}

/// A rotor's disk at its current pose with the cells it covers.
#[derive(Clone, Debug)]
pub struct Disk {
    frame: DiskFrame,
    cells: Vec<DiskCell>,
    /// How many of `cells` (the first) are this rank's; the rest are halo cells the disk cuts,
    /// evaluated only to load this rank's cells next to them (see [`Disk::locate`]).
    owned: usize,
    coverage: Option<Coverage>,
    /// The host cells each disk cell reads and loads beyond itself (none: only itself).
    columns: Option<Columns>,
    /// An actuator line's cells and the grid over them (none for a disk).
    line: Option<LineCells>,
}

impl Disk {
    /// A disk at `frame` with no cells yet.
    pub(crate) fn unlocated(frame: DiskFrame) -> Disk {
        Disk {
            frame,
            cells: Vec::new(),
            owned: 0,
            coverage: None,
            columns: None,
            line: None,
        }
    }

    /// The disk frame (hub, axes, normal n, rotation sense).
    pub fn frame(&self) -> &DiskFrame {
        &self.frame
    }

    /// The located cells, sorted by host cell index (each at most once): this rank's, then
    /// any halo cells the disk cuts.
    pub fn cells(&self) -> &[DiskCell] {
        &self.cells
    }

    /// This rank's located cells (the first of [`Disk::cells`]): the ones counted in the
    /// loads, records and coverage.
    pub fn owned_cells(&self) -> &[DiskCell] {
        &self.cells[..self.owned]
    }

    /// The host cells each disk cell reads and loads beyond itself, for a rotor whose coupling
    /// spreads its forces or reads the velocity around its cells or at the plane (none: each
    /// only itself).
    pub fn columns(&self) -> Option<&Columns> {
        self.columns.as_ref()
    }

    /// Every host cell the disk reads or loads, each at least once.
    pub fn host_cells(&self) -> impl Iterator<Item = usize> + '_ {
        let beyond = self
            .columns
            .iter()
            .flat_map(|c| c.entries().map(|e| e.cell));
        self.cells.iter().map(|c| c.cell).chain(beyond)
    }

    /// Coverage of the disk by this rank's cells, or after the reduction by all ranks' (none
    /// for host-named cells).
    pub fn coverage(&self) -> Option<Coverage> {
        self.coverage
    }

    /// Sets each cell's slot: its position in `merged`, the ascending disk cells of every
    /// rotor (which holds each of this disk's cells).
    pub(crate) fn set_slots(&mut self, merged: &[usize]) {
        let mut slots = merged.iter().enumerate();
        for cell in &mut self.cells {
            // Both lists ascend, so one forward pass finds every slot.
            let (slot, _) = slots
                .find(|(_, &c)| c == cell.cell)
                .expect("the merged list holds every disk cell");
            cell.slot = slot;
        }
        for entry in self.columns.iter_mut().flat_map(Columns::entries_mut) {
            entry.slot = merged
                .binary_search(&entry.cell)
                .expect("the merged list holds every read and loaded cell");
        }
    }

    pub(crate) fn set_coverage(&mut self, coverage: Coverage) {
        self.coverage = Some(coverage);
    }

    /// Finds the disk cells of `rotor`, selected by `selection`, with its disk at `frame`,
    /// among `n` host cells with interleaved `centres` and `volumes` (checked finite and
    /// positive), and precomputes their geometry. A floating disk needs `geometry`; its local
    /// coverage is recorded, to be checked (after a parallel host's reduction) by
    /// [`Disk::check_coverage`].
    /// The first `owned` cells are this rank's; the rest are a parallel host's halo (other
    /// ranks' cells). A rotor whose coupling reaches beyond its disk cells also locates the halo
    /// cells the disk cuts: each rank evaluates them as their owner does, so that the share of
    /// their force that falls on this rank's cells is loaded here (they are never counted).
    pub(crate) fn locate(
        rotor: &Rotor,
        selection: &Selection,
        frame: DiskFrame,
        (centres, volumes, owned): (&[Real], &[Real], usize),
        geometry: Option<&CellGeometry>,
    ) -> Result<Disk> {
        let mut disk = Disk::unlocated(frame);
        let (root, tip) = (rotor.root_radius(), rotor.tip_radius());
        let hosts = HostCells {
            centres,
            volumes,
            locatable: if rotor.coupling.is_cell_only() {
                owned
            } else {
                volumes.len()
            },
        };
        let cells = match selection {
            Selection::Floating(_) => disk.floating_cells(rotor, &hosts, geometry)?,
            Selection::Named {
                cells: named,
                areas,
            } => {
                check_listed(rotor, named, owned)?;
                let cell = |(&c, &area): (&usize, &Real)| {
                    disk.cell(rotor, c, &hosts.centre(c), volumes[c], area)
                };
                named.iter().zip(areas).map(cell).collect()
            }
            Selection::List(list, _) => {
                check_listed(rotor, list, owned)?;
                let mut list = list.clone();
                list.sort_unstable();
                list.dedup();
                disk.slab_cells(rotor, &hosts, list.into_par_iter())
            }
            Selection::Slab(_) => {
                disk.slab_cells(rotor, &hosts, (0..hosts.locatable).into_par_iter())
            }
        };
        // Every selection gives its cells in ascending order: this rank's come first.
        debug_assert!(cells.windows(2).all(|w| w[0].cell < w[1].cell));
        disk.owned = cells.partition_point(|c| c.cell < owned);
        // Host-named cells come with their areas; every other selection is checked for how
        // well its cells stand for the annulus.
        if !matches!(selection, Selection::Named { .. }) {
            disk.coverage = Some(Coverage {
                host_cells: owned,
                cells: disk.owned,
                area: cells[..disk.owned].iter().map(|d| d.area).sum(),
                annulus_area: std::f64::consts::PI * (tip * tip - root * root),
                centre_reads: 0,
            });
        }
        if !rotor.coupling.is_cell_only() {
            let columns = columns(
                &rotor.coupling,
                &disk.frame,
                tip,
                (&cells, disk.owned),
                (centres, volumes, owned),
            );
            if let Some(coverage) = &mut disk.coverage {
                coverage.centre_reads = columns.centre_reads();
            }
            disk.columns = Some(columns);
        }
        disk.cells = cells;
        Ok(disk)
    }

    /// A floating disk's cells: those its surface cuts (`docs/theory/floating-disk.md`), each
    /// with the exact disk area inside it and its blade element at that area's centroid.
    fn floating_cells(
        &self,
        rotor: &Rotor,
        hosts: &HostCells,
        geometry: Option<&CellGeometry>,
    ) -> Result<Vec<DiskCell>> {
        let n = hosts.volumes.len();
        let Some(geometry) = geometry else {
            return Err(Error::order(format!(
                "rotor \"{}\" is a floating disk: register the cells' geometry (set_cell_boxes or set_cell_polyhedra) before computing sources",
                rotor.name()
            )));
        };
        if geometry.len() != n {
            return Err(Error::size(format!(
                "rotor \"{}\": the cell geometry holds {} cells but set_cells registered {n}; give both for the same cells",
                rotor.name(),
                geometry.len()
            )));
        }
        let mut cells = Vec::new();
        let frame = &self.frame;
        for cut in geometry.cut(frame, rotor.root_radius(), rotor.tip_radius()) {
            if cut.cell >= hosts.locatable {
                continue;
            }
            // Cells the disk only grazes (an edge or a corner) carry no load.
            let volume = hosts.volumes[cut.cell];
            if cut.area <= SLIVER_AREA * volume.powf(2.0 / 3.0) {
                continue;
            }
            let (a, b) = cut.centroid;
            let at = frame.centre + frame.x_axis * a + frame.y_axis * b;
            cells.push(self.cell(rotor, cut.cell, &at, volume, cut.area));
        }
        Ok(cells)
    }

    /// The cells among `candidates` whose centre lies in the embedded disk's slab on the loaded
    /// span, each with ΔS = V / thickness.
    fn slab_cells(
        &self,
        rotor: &Rotor,
        hosts: &HostCells,
        candidates: impl IndexedParallelIterator<Item = usize>,
    ) -> Vec<DiskCell> {
        let thickness = rotor.thickness();
        candidates
            .filter_map(|cell| {
                let x = hosts.centre(cell);
                let pos = self.frame.position(&x);
                if pos.h.abs() > 0.5 * thickness || !rotor.blade.carries_load(pos.r) || pos.r <= 0.0
                {
                    return None;
                }
                let volume = hosts.volumes[cell];
                Some(self.cell(rotor, cell, &x, volume, volume / thickness))
            })
            .collect()
    }

    /// Checks a disk's (global) coverage against its policy: nothing, a warning, or an error.
    /// A floating disk's areas are exact (any uncovered part is outside the mesh); an embedded
    /// disk's ΔS = V/t represent the annulus to within
    /// [`EMBEDDED_COVERAGE_TOLERANCE`]; a disk that selects no cell is always an error.
    pub(crate) fn check_coverage(
        &self,
        rotor: &Rotor,
        selection: &Selection,
    ) -> Result<Option<String>> {
        let Some(coverage) = &self.coverage else {
            return Ok(None);
        };
        if coverage.host_cells == 0 {
            // No cells registered yet (or a host with none): nothing to cover.
            return Ok(None);
        }
        let centre = [
            self.frame.centre.x,
            self.frame.centre.y,
            self.frame.centre.z,
        ];
        let (policy, floating) = match selection {
            Selection::Floating(p) => (*p, true),
            Selection::Slab(p) | Selection::List(_, p) => (*p, false),
            Selection::Named { .. } => return Ok(None),
        };
        if coverage.cells == 0 {
            return Err(Error::input(if floating {
                format!(
                    "rotor \"{}\": the floating disk (centre {centre:?}, radius {}) cuts no cell: it lies entirely outside the mesh",
                    rotor.name(),
                    rotor.tip_radius()
                )
            } else {
                format!(
                    "rotor \"{}\": the embedded disk (centre {centre:?}, radius {}) selects no cell: no cell centre lies in its slab |n·(x − c)| ≤ t/2 with thickness t = {} m inside root ≤ r ≤ tip. Make the thickness at least the cell size across the disk, or use \"mode\": \"floating\" (exact areas of the cells the disk cuts)",
                    rotor.name(),
                    rotor.tip_radius(),
                    rotor.thickness()
                )
            }));
        }
        let represented = coverage.area / coverage.annulus_area;
        let message = if floating && represented > 1.0 + COVERAGE_TOLERANCE {
            // Exact areas cannot exceed the annulus unless the cells overlap.
            Some(format!(
                "rotor \"{}\": the located cells hold {:.6}% of the disk area (disk area {} of {} m² in {} cells): the cells overlap at the disk. Boxes computed as centre ± h/2 overlap by round-off where the disk lies in a plane of cell faces, and both layers take the disk: compute each cell's box from its vertices",
                rotor.name(),
                100.0 * represented,
                coverage.area,
                coverage.annulus_area,
                coverage.cells
            ))
        } else if floating {
            let uncovered = coverage.uncovered_fraction();
            (uncovered > COVERAGE_TOLERANCE).then(|| {
                format!(
                    "rotor \"{}\": {:.6}% of the disk area lies outside the mesh (located {} cells, disk area {} of {} m²)",
                    rotor.name(),
                    100.0 * uncovered,
                    coverage.cells,
                    coverage.area,
                    coverage.annulus_area
                )
            })
        } else {
            ((represented - 1.0).abs() > EMBEDDED_COVERAGE_TOLERANCE).then(|| {
                format!(
                    "rotor \"{}\": the embedded disk's {} cells stand for {:.1}% of the annulus area (Σ V/t = {:.6} of {:.6} m²): the slab (thickness {} m) holds {} cell layers than it is thick. Match the thickness to whole cells, or use \"mode\": \"floating\"",
                    rotor.name(),
                    coverage.cells,
                    100.0 * represented,
                    coverage.area,
                    coverage.annulus_area,
                    rotor.thickness(),
                    if represented < 1.0 { "fewer" } else { "more" }
                )
            })
        };
        let message = match (message, policy) {
            (Some(m), CoveragePolicy::Error) => return Err(Error::input(m)),
            (message, _) => message,
        };
        let centre_reads = (coverage.centre_reads > 0).then(|| {
            format!(
                "rotor \"{}\": {} of its {} disk cells read the velocity at their centre, not around it or at the disk plane as their coupling asks: no host cell lies next to them on one side along the normal. A parallel host registers the one layer of other ranks' cells round its own with set_halo_cells (vbm_model_set_halo_cells); at the mesh's edge, extend the mesh past the disk",
                rotor.name(),
                coverage.centre_reads,
                coverage.cells
            )
        });
        Ok(match (message, centre_reads) {
            (Some(a), Some(b)) => Some(format!("{a}; {b}")),
            (a, b) => a.or(b),
        })
    }

    /// The precomputed geometry of host cell `cell` (volume `volume`) representing disk area
    /// `area` whose blade element sits at `at` (projected onto the disk plane).
    fn cell(&self, rotor: &Rotor, cell: usize, at: &Point3, volume: Real, area: Real) -> DiskCell {
        let tip = rotor.tip_radius();
        let mut pos = self.frame.position(at);
        // A floating cell's area centroid may sit a hair outside the annulus (or at the axis of
        // a disk without cut-out); the blade element stays on the loaded span.
        let min_r = rotor.root_radius().max(MIN_RADIUS_FRACTION * tip);
        pos.r = pos.r.clamp(min_r, tip);
        let section = rotor.blade.section(pos.r);
        let radial_loss = if rotor.tip_loss.is_radial_only() && rotor.root_loss.is_none() {
            rotor.tip_loss.factor(pos.r, tip, rotor.blades(), 0.0)
        } else {
            Real::NAN
        };
        let (sin_psi, cos_psi) = pos.psi.sin_cos();
        DiskCell {
            cell,
            slot: 0,
            r: pos.r,
            psi: pos.psi,
            cos_psi,
            sin_psi,
            radial: self.frame.radial(pos.psi),
            tangential: self.frame.tangential(pos.psi),
            offset: self.frame.radial(pos.psi) * pos.r,
            area,
            share: disk_area_share(rotor.blades(), area, pos.r),
            inv_volume: 1.0 / volume,
            chord: section.chord,
            twist: section.twist - rotor.twist_reference,
            airfoils: section.airfoils,
            radial_loss,
        }
    }
}

/// The host's cells as a disk is located among them.
struct HostCells<'a> {
    /// Centres, 3 per cell \[m].
    centres: &'a [Real],
    /// Volumes \[m³].
    volumes: &'a [Real],
    /// How many (the first) may be disk cells: this rank's, or with a coupling that reaches
    /// beyond its cells also the halo's.
    locatable: usize,
}

impl HostCells<'_> {
    fn centre(&self, c: usize) -> Point3 {
        let x = &self.centres[3 * c..3 * c + 3];
        Point3::new(x[0], x[1], x[2])
    }
}

/// Checks that every listed cell exists among the host's `n` cells.
fn check_listed(rotor: &Rotor, list: &[usize], n: usize) -> Result<()> {
    match list.iter().find(|&&c| c >= n) {
        Some(&bad) => Err(Error::input(format!(
            "rotor \"{}\": listed cell {bad} does not exist (the host set {n} cells, indices 0..{})",
            rotor.name(),
            n.saturating_sub(1)
        ))),
        None => Ok(()),
    }
}
