//! A rotor as the model holds it: disk frame, blade, airfoils, pitch, flapping, tip loss, and
//! the disk cells it has located with their precomputed geometry.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::airfoil::format;
use crate::airfoil::{Airfoil, ClampCounts};
use crate::blade::{Blade, Flapping, Pitch, Station};
use serde::Serialize;

use crate::config::{CoveragePolicy, DiskMode, LoadingKind, Problem, RotorConfig, TipLossModel};
use crate::error::{Error, Result};
use crate::frames::DiskFrame;
use crate::loads::RotorLoads;
use crate::locate::CellGeometry;
use crate::math::{Point3, Real, Vector3};
use crate::sources::DiskRecord;
use crate::tip_loss::TipLoss;
use crate::trim::{Trim, TrimSettings};

/// Fluid properties used by every rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Density where the host passes none [kg/m³].
    pub density: Real,
    /// Dynamic viscosity [Pa·s].
    pub viscosity: Real,
    /// Speed of sound [m/s].
    pub speed_of_sound: Real,
}

/// How a rotor selects its cells.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// Cells whose centre lies in the slab |h| ≤ thickness/2, root ≤ r ≤ tip.
    Slab,
    /// The listed cells (those inside root ≤ r ≤ tip and the slab carry load).
    List(Vec<usize>),
    /// The cells the disk surface cuts, with the exact disk area inside each.
    Floating(CoveragePolicy),
}

/// How well a floating disk is covered by the mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Coverage {
    /// Cells located.
    pub cells: usize,
    /// Σ ΔS over the located cells [m²].
    pub area: Real,
    /// The annulus area π(R² − r_root²) [m²].
    pub annulus_area: Real,
}

impl Coverage {
    /// The fraction of the annulus outside every cell.
    pub fn uncovered_fraction(&self) -> Real {
        (1.0 - self.area / self.annulus_area).max(0.0)
    }
}

/// Smallest radius of a blade element, as a fraction of the tip radius.
const MIN_RADIUS_FRACTION: Real = 1e-3;

/// Uncovered fractions below this count as full coverage (round-off of the area sums).
pub const COVERAGE_TOLERANCE: Real = 1e-9;

/// A located disk cell with the geometry that does not change between evaluations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskCell {
    /// Index of the host cell.
    pub cell: usize,
    /// Radius in the disk plane [m].
    pub r: Real,
    /// Azimuth ψ [rad].
    pub psi: Real,
    pub cos_psi: Real,
    pub sin_psi: Real,
    /// Unit radial vector r̂ (global).
    pub radial: Vector3,
    /// Unit tangential vector ψ̂ (global): the direction of blade motion.
    pub tangential: Vector3,
    /// Cell centre minus hub [m].
    pub offset: Vector3,
    /// Disk area ΔS that the cell represents [m²].
    pub area: Real,
    /// 1 / cell volume [1/m³].
    pub inv_volume: Real,
    /// Chord [m].
    pub chord: Real,
    /// Twist relative to the collective's reference station [rad].
    pub twist: Real,
    /// Inner and outer airfoil (indices into the rotor's airfoils) and the outer weight.
    pub airfoils: (usize, usize, Real),
    /// Tip (and root) loss factor where it depends on the radius only; NaN where it depends
    /// on the inflow angle and is computed per evaluation.
    pub radial_loss: Real,
}

/// Disk area of a cut cell, per (cell volume)^(2/3), below which the cell is left out.
const SLIVER_AREA: Real = 1e-9;

/// A rotor.
#[derive(Clone, Debug)]
pub struct Rotor {
    /// Name from the configuration.
    pub name: String,
    /// Disk frame.
    pub frame: DiskFrame,
    /// Blade geometry.
    pub blade: Blade,
    /// Airfoils referenced by the blade stations.
    pub airfoils: Vec<Arc<Airfoil>>,
    /// Smallest tabulated Cd of each airfoil (the floor kept under the tip-loss-scaled Cd).
    pub min_cd: Vec<Real>,
    /// Number of blades.
    pub blades: u32,
    /// Rotational speed Ω [rad/s].
    pub omega: Real,
    /// Slab thickness of the embedded disk [m].
    pub thickness: Real,
    /// Current blade pitch.
    pub pitch: Pitch,
    /// Prescribed flapping.
    pub flapping: Flapping,
    /// Tip-loss model.
    pub tip_loss: TipLoss,
    /// Root-loss tuning coefficient, if root loss is on.
    pub root_loss: Option<Real>,
    /// Multiply Cd by the loss factor too.
    pub loss_on_drag: bool,
    /// Use |u| including the radial component for Mach and Reynolds numbers.
    pub radial_in_mach_reynolds: bool,
    /// Report propeller coefficients.
    pub propeller: bool,
    /// Advance speed for J and η [m/s].
    pub advance_speed: Option<Real>,
    /// Cell selection rule.
    pub selection: Selection,
    /// Coverage of the disk by the mesh, after locating a floating disk.
    pub coverage: Option<Coverage>,
    /// Twist at the collective's reference station [rad], subtracted from every twist.
    pub twist_reference: Real,
    /// Located cells, sorted by host cell index.
    pub disk: Vec<DiskCell>,
    /// Force on the blades of each disk cell in the last evaluation [N] (order of `disk`).
    pub forces: Vec<Vector3>,
    /// ∂(S·n)/∂(u·n) of each disk cell in the last evaluation (0 unless requested).
    pub implicit: Vec<Real>,
    /// Blade-element state of each disk cell in the last evaluation.
    pub records: Vec<DiskRecord>,
    /// Loads of the last evaluation.
    pub loads: RotorLoads,
    /// Table clamping counted over all evaluations.
    pub clamp_counts: ClampCounts,
    /// Trim controller.
    pub trim: Trim,
    /// How the disk is loaded.
    pub loading: Loading,
}

/// How a rotor's disk is loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum Loading {
    /// Blade elements with airfoil tables.
    Bet,
    /// Thrust coefficient spread evenly over the annulus.
    UniformCt(Real),
    /// dCT/d(r/R) and dCQ/d(r/R) tabulated over r/R, linear between points, zero outside.
    Radial {
        r_over_r: Vec<Real>,
        dct_dr: Vec<Real>,
        dcq_dr: Vec<Real>,
    },
}

/// Loads airfoil files once per path.
#[derive(Default)]
pub(crate) struct AirfoilCache(BTreeMap<PathBuf, Arc<Airfoil>>);

impl AirfoilCache {
    fn get(&mut self, path: &Path) -> Result<Arc<Airfoil>> {
        if let Some(a) = self.0.get(path) {
            return Ok(a.clone());
        }
        let airfoil = Arc::new(format::load(path, None)?);
        self.0.insert(path.to_path_buf(), airfoil.clone());
        Ok(airfoil)
    }
}

impl Rotor {
    /// Builds a rotor from its (checked) configuration; `index` is its place in `rotors` and
    /// `base_dir` the folder relative airfoil paths resolve against.
    pub(crate) fn from_config(
        config: &RotorConfig,
        index: usize,
        base_dir: &Path,
        cache: &mut AirfoilCache,
        origin: &str,
    ) -> Result<Rotor> {
        let names: Vec<&String> = config.airfoils.keys().collect();
        let mut airfoils = Vec::with_capacity(names.len());
        for name in &names {
            let path = base_dir.join(&config.airfoils[*name]);
            let airfoil = cache.get(&path).map_err(|e| Error::Config {
                origin: origin.to_string(),
                problems: vec![Problem {
                    path: format!("rotors[{index}].airfoils.{name}"),
                    line: None,
                    message: format!("cannot load the airfoil: {e}"),
                }],
            })?;
            airfoils.push(airfoil);
        }
        let stations = config
            .blade
            .iter()
            .flat_map(|b| &b.stations)
            .map(|s| Station {
                r_over_r: s.r_over_r,
                chord: s.chord,
                twist: s.twist_deg.to_radians(),
                airfoil: names
                    .iter()
                    .position(|n| **n == s.airfoil)
                    .expect("checked by the configuration"),
            })
            .collect();
        let blade = Blade::new(stations, config.root_radius, config.tip_radius);
        let centre = Point3::from(config.centre);
        let (pitch, bank) = match config.normal {
            Some(n) => DiskFrame::angles_from_normal(Vector3::from(n)).expect("checked non-zero"),
            None => (
                config.pitch_deg.unwrap_or(0.0).to_radians(),
                config.bank_deg.unwrap_or(0.0).to_radians(),
            ),
        };
        let frame = DiskFrame::from_angles(centre, pitch, bank, config.rotation);
        let twist_reference = config
            .pitch
            .collective_reference_r_over_r
            .map_or(0.0, |x| blade.section(x * config.tip_radius).twist);
        let tip_loss = match config.tip_loss.model {
            TipLossModel::None => TipLoss::None,
            TipLossModel::Quadratic => TipLoss::Quadratic {
                limit: config.tip_loss.limit,
            },
            TipLossModel::Prandtl => TipLoss::Prandtl {
                tuning: config.tip_loss.tuning,
            },
        };
        Ok(Rotor {
            name: config.name.clone(),
            frame,
            blade,
            min_cd: airfoils.iter().map(|a| a.min_cd()).collect(),
            airfoils,
            blades: config.blades,
            omega: config.rpm * std::f64::consts::TAU / 60.0,
            thickness: config.thickness.unwrap_or(0.0),
            pitch: Pitch {
                collective: config.pitch.collective_deg.to_radians(),
                cyclic_cos: config.pitch.cyclic_cos_deg.to_radians(),
                cyclic_sin: config.pitch.cyclic_sin_deg.to_radians(),
            },
            flapping: Flapping {
                coning: config.flapping.coning_deg.to_radians(),
                cos: config.flapping.cos_deg.to_radians(),
                sin: config.flapping.sin_deg.to_radians(),
            },
            tip_loss,
            root_loss: config.tip_loss.root_loss.then_some(config.tip_loss.tuning),
            loss_on_drag: config.tip_loss.apply_to_drag,
            radial_in_mach_reynolds: config.radial_velocity_in_mach_reynolds,
            propeller: config.propeller,
            advance_speed: config.advance_speed,
            selection: match (config.mode, &config.cells) {
                (DiskMode::Floating, _) => Selection::Floating(config.coverage),
                (DiskMode::Embedded, Some(list)) => Selection::List(list.clone()),
                (DiskMode::Embedded, None) => Selection::Slab,
            },
            coverage: None,
            twist_reference,
            disk: Vec::new(),
            forces: Vec::new(),
            implicit: Vec::new(),
            records: Vec::new(),
            loads: RotorLoads::default(),
            clamp_counts: ClampCounts::default(),
            loading: match (config.loading, &config.prescribed) {
                (LoadingKind::Prescribed, Some(p)) => match p.uniform_ct {
                    Some(ct) => Loading::UniformCt(ct),
                    None => Loading::Radial {
                        r_over_r: p.r_over_r.clone(),
                        dct_dr: p.dct_dr.clone(),
                        dcq_dr: if p.dcq_dr.is_empty() {
                            vec![0.0; p.r_over_r.len()]
                        } else {
                            p.dcq_dr.clone()
                        },
                    },
                },
                _ => Loading::Bet,
            },
            trim: Trim::new(TrimSettings {
                mode: config.trim.mode,
                target: [
                    config.trim.target.ct,
                    config.trim.target.cmx,
                    config.trim.target.cmy,
                ],
                update_frequency: config.trim.update_frequency,
                relaxation: config.trim.relaxation,
                perturbation: config.trim.perturbation_deg.to_radians(),
                max_step: config.trim.max_step_deg.to_radians(),
                collective_limits: config.trim.collective_limits_deg.map(f64::to_radians),
                cyclic_limit: config.trim.cyclic_limit_deg.to_radians(),
                tolerance: config.trim.tolerance,
            }),
        })
    }

    /// Tip radius R [m].
    pub fn tip_radius(&self) -> Real {
        self.blade.tip_radius
    }

    /// True if the rotor is a floating disk (it needs the cells' geometry).
    pub fn is_floating(&self) -> bool {
        matches!(self.selection, Selection::Floating(_))
    }

    /// Turns the disk to a new pose: centre [m], pitch and bank [rad]. The cells must be
    /// located again ([`Rotor::locate`]).
    pub fn set_pose(&mut self, centre: Point3, pitch: Real, bank: Real) {
        self.frame = DiskFrame::from_angles(centre, pitch, bank, self.frame.sense);
    }

    /// Finds the disk cells among `n` host cells with interleaved `centres` and `volumes`
    /// (checked finite and positive) and precomputes their geometry. A floating disk needs
    /// `geometry`; its local coverage is recorded, to be checked (after a parallel host's
    /// reduction) by [`Rotor::check_coverage`].
    pub(crate) fn locate(
        &mut self,
        centres: &[Real],
        volumes: &[Real],
        geometry: Option<&CellGeometry>,
    ) -> Result<()> {
        let n = volumes.len();
        let centre_of =
            |c: usize| Point3::new(centres[3 * c], centres[3 * c + 1], centres[3 * c + 2]);
        let mut disk = Vec::new();
        match &self.selection {
            Selection::Floating(_) => {
                let Some(geometry) = geometry else {
                    return Err(Error::Order(format!(
                        "rotor \"{}\" is a floating disk: register the cells' geometry (set_cell_boxes or set_cell_polyhedra) before computing sources",
                        self.name
                    )));
                };
                if geometry.len() != n {
                    return Err(Error::Size(format!(
                        "rotor \"{}\": the cell geometry holds {} cells but set_cells registered {n}; give both for the same cells",
                        self.name,
                        geometry.len()
                    )));
                }
                let (root, tip) = (self.blade.root_radius, self.tip_radius());
                for cut in geometry.cut(&self.frame, root, tip) {
                    // Cells the disk only grazes (an edge or a corner) carry no load.
                    if cut.area <= SLIVER_AREA * volumes[cut.cell].powf(2.0 / 3.0) {
                        continue;
                    }
                    let (a, b) = cut.centroid;
                    let at = self.frame.centre + self.frame.x_axis * a + self.frame.y_axis * b;
                    disk.push(self.disk_cell(
                        cut.cell,
                        &at,
                        &centre_of(cut.cell),
                        volumes[cut.cell],
                        cut.area,
                    ));
                }
                let coverage = Coverage {
                    cells: disk.len(),
                    area: disk.iter().map(|d| d.area).sum(),
                    annulus_area: std::f64::consts::PI * (tip * tip - root * root),
                };
                self.coverage = Some(coverage);
            }
            selection => {
                let candidates: Vec<usize> = match selection {
                    Selection::List(list) => {
                        if let Some(&bad) = list.iter().find(|&&c| c >= n) {
                            return Err(Error::Input(format!(
                                "rotor \"{}\": listed cell {bad} does not exist (the host set {n} cells, indices 0..{})",
                                self.name,
                                n.saturating_sub(1)
                            )));
                        }
                        let mut list = list.clone();
                        list.sort_unstable();
                        list.dedup();
                        list
                    }
                    _ => (0..n).collect(),
                };
                for cell in candidates {
                    let x = centre_of(cell);
                    let pos = self.frame.position(&x);
                    if pos.h.abs() > 0.5 * self.thickness
                        || !self.blade.carries_load(pos.r)
                        || pos.r <= 0.0
                    {
                        continue;
                    }
                    disk.push(self.disk_cell(
                        cell,
                        &x,
                        &x,
                        volumes[cell],
                        volumes[cell] / self.thickness,
                    ));
                }
            }
        }
        self.disk = disk;
        let n = self.disk.len();
        self.forces = vec![Vector3::zeros(); n];
        self.implicit = vec![0.0; n];
        self.records = vec![DiskRecord::default(); n];
        Ok(())
    }

    /// Checks a floating disk's (global) coverage against its policy: a warning, or an
    /// error. None for other disks.
    pub(crate) fn check_coverage(&self) -> Result<Option<String>> {
        let (Selection::Floating(policy), Some(coverage)) = (&self.selection, &self.coverage)
        else {
            return Ok(None);
        };
        let policy = *policy;
        let uncovered = coverage.uncovered_fraction();
        if coverage.cells == 0 {
            return Err(Error::Input(format!(
                "rotor \"{}\": the floating disk (centre {:?}, radius {}) cuts no cell: it lies entirely outside the mesh",
                self.name,
                [self.frame.centre.x, self.frame.centre.y, self.frame.centre.z],
                self.tip_radius()
            )));
        }
        if uncovered > COVERAGE_TOLERANCE {
            let message = format!(
                "rotor \"{}\": {:.6}% of the disk area lies outside the mesh (located {} cells, disk area {} of {} m²)",
                self.name,
                100.0 * uncovered,
                coverage.cells,
                coverage.area,
                coverage.annulus_area
            );
            return match policy {
                CoveragePolicy::Warn => Ok(Some(message)),
                CoveragePolicy::Error => Err(Error::Input(message)),
            };
        }
        Ok(None)
    }

    /// The precomputed geometry of host cell `cell` (centre `centre`, volume `volume`)
    /// representing disk area `area` whose blade element sits at `at`.
    pub(crate) fn disk_cell(
        &self,
        cell: usize,
        at: &Point3,
        centre: &Point3,
        volume: Real,
        area: Real,
    ) -> DiskCell {
        let mut pos = self.frame.position(at);
        // A floating cell's area centroid may sit a hair outside the annulus (or at the axis of
        // a disk without cut-out); the blade element stays on the loaded span.
        let min_r = self
            .blade
            .root_radius
            .max(MIN_RADIUS_FRACTION * self.tip_radius());
        pos.r = pos.r.clamp(min_r, self.tip_radius());
        let section = self.blade.section(pos.r);
        let radial_loss = if self.tip_loss.is_radial_only() && self.root_loss.is_none() {
            self.tip_loss
                .factor(pos.r, self.tip_radius(), self.blades, 0.0)
        } else {
            Real::NAN
        };
        let (sin_psi, cos_psi) = pos.psi.sin_cos();
        DiskCell {
            cell,
            r: pos.r,
            psi: pos.psi,
            cos_psi,
            sin_psi,
            radial: self.frame.radial(pos.psi),
            tangential: self.frame.tangential(pos.psi),
            offset: centre - self.frame.centre,
            area,
            inv_volume: 1.0 / volume,
            chord: section.chord,
            twist: section.twist - self.twist_reference,
            airfoils: section.airfoils,
            radial_loss,
        }
    }
}
