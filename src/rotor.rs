//! A rotor as the model holds it: disk frame, blade, airfoils, pitch, flapping, tip loss, and
//! the disk cells it has located with their precomputed geometry.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::airfoil::format;
use crate::airfoil::{Airfoil, ClampCounts};
use crate::blade::{Blade, Flapping, Pitch, Station};
use crate::config::{Problem, RotorConfig, TipLossModel};
use crate::error::{Error, Result};
use crate::frames::DiskFrame;
use crate::loads::RotorLoads;
use crate::math::{Point3, Real, Vector3};
use crate::sources::DiskRecord;
use crate::tip_loss::TipLoss;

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
}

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
    /// Twist at the collective's reference station [rad], subtracted from every twist.
    pub twist_reference: Real,
    /// Located cells.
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
            .stations
            .iter()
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
            selection: match &config.cells {
                Some(list) => Selection::List(list.clone()),
                None => Selection::Slab,
            },
            twist_reference,
            disk: Vec::new(),
            forces: Vec::new(),
            implicit: Vec::new(),
            records: Vec::new(),
            loads: RotorLoads::default(),
            clamp_counts: ClampCounts::default(),
        })
    }

    /// Tip radius R [m].
    pub fn tip_radius(&self) -> Real {
        self.blade.tip_radius
    }

    /// Finds the embedded disk cells among `n` cells with interleaved `centres` and `volumes`
    /// (already checked finite and positive), and precomputes their geometry.
    pub(crate) fn locate_embedded(&mut self, centres: &[Real], volumes: &[Real]) -> Result<()> {
        let n = volumes.len();
        let candidates: Vec<usize> = match &self.selection {
            Selection::Slab => (0..n).collect(),
            Selection::List(list) => {
                if let Some(&bad) = list.iter().find(|&&c| c >= n) {
                    return Err(Error::Input(format!(
                        "rotor \"{}\": listed cell {bad} does not exist (the host set {n} cells, indices 0..{})",
                        self.name,
                        n.saturating_sub(1)
                    )));
                }
                list.clone()
            }
        };
        self.disk.clear();
        for cell in candidates {
            let x = Point3::new(
                centres[3 * cell],
                centres[3 * cell + 1],
                centres[3 * cell + 2],
            );
            let pos = self.frame.position(&x);
            if pos.h.abs() > 0.5 * self.thickness || !self.blade.carries_load(pos.r) || pos.r <= 0.0
            {
                continue;
            }
            self.disk
                .push(self.disk_cell(cell, &x, volumes[cell], volumes[cell] / self.thickness));
        }
        let n = self.disk.len();
        self.forces = vec![Vector3::zeros(); n];
        self.implicit = vec![0.0; n];
        self.records = vec![DiskRecord::default(); n];
        Ok(())
    }

    /// The precomputed geometry of host cell `cell` at centre `x` with volume `volume`,
    /// representing disk area `area`.
    pub(crate) fn disk_cell(&self, cell: usize, x: &Point3, volume: Real, area: Real) -> DiskCell {
        let pos = self.frame.position(x);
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
            offset: x - self.frame.centre,
            area,
            inv_volume: 1.0 / volume,
            chord: section.chord,
            twist: section.twist - self.twist_reference,
            airfoils: section.airfoils,
            radial_loss,
        }
    }
}
