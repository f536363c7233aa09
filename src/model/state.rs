//! The model's run-time state as versioned JSON, for a host's checkpoint and restart: per
//! rotor the pose, angles and rates, advance speed, trim controller (settings, counters,
//! history), the flap equations' kept Jacobian and the clamp counts; and the clock. What the
//! host registers (cells, geometry, named disk cells, halo, reduction) is not in it: a
//! restarted host registers them again, as in its first run.
//!
//! A restore is checked against the model's configuration (the rotors, their blades and
//! airfoils must be the same; the first difference is named) and is atomic: an error changes
//! nothing. After it, the next `compute_sources` equals that of the run that saved the state,
//! bit for bit (every number is written with enough digits to be read back exactly).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::runtime::RotorRuntime;
use super::{Clock, Model};
use crate::airfoil::ClampCounts;
use crate::disk::Disk;
use crate::geometry::{DiskFrame, RotationSense};
use crate::physics::blade_flap::BladeFlap;
use crate::physics::drive::DriveState;
use crate::physics::flap_dynamics::Jacobian;
use crate::physics::motion::{Controls, DiskLoad, Rates};
use crate::physics::trim::RevolutionAverage;
use crate::physics::trim::{Trim, TrimRecord, TrimStatus};
use crate::rotor::{Flapping, Pitch, Rotor, TrimSettings};
use crate::util::error::{Error, Result};
use crate::util::math::{Point3, Real, Vector3};

/// The `format` of a saved state.
pub const STATE_FORMAT: &str = "vbm-state";
/// The version of the saved state this vbm writes (and the newest it reads).
pub const STATE_VERSION: u32 = 1;

/// A saved model state.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedModel {
    format: String,
    version: u32,
    /// Time advanced and the part the flap equations have not followed yet \[s]; `None` for
    /// a steady model.
    clock: Option<[Real; 2]>,
    rotors: Vec<SavedRotor>,
}

/// One rotor's saved state.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedRotor {
    identity: Identity,
    /// Disk centre \[m], in-plane axes x', y' and normal n.
    pose: SavedPose,
    /// θ0, θ1c, θ1s \[rad].
    pitch_rad: [Real; 3],
    /// β0, β1c, β1s \[rad].
    flapping_rad: [Real; 3],
    /// Rotor speed Ω \[rad/s].
    speed_rad_s: Real,
    /// β̇0, β̇1c, β̇1s \[rad/s].
    flap_rates_rad_s: [Real; 3],
    /// The hub's angular velocity, global frame \[rad/s].
    hub_rates_rad_s: [Real; 3],
    /// The apparent gravity g − a_hub, global frame \[m/s²].
    gravity_m_s2: [Real; 3],
    /// Flight speed along the axis \[m/s], if set.
    advance_speed_m_s: Option<Real>,
    trim: SavedTrim,
    /// The flap equations' kept Jacobian, 36 values column by column.
    flap_jacobian: Option<Vec<Real>>,
    /// Section lookups, and those clamped in α, Mach and Reynolds.
    clamp_counts: [u64; 4],
    /// The drive's controller memory (absent: not started).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    drive: Option<DriveState>,
    /// An actuator line's blade 0 azimuth \[rad] (absent: a disk).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    azimuth_rad: Option<Real>,
    /// A hinged actuator line's blades: each blade's flap angle \[rad] and rate \[rad/s]
    /// (absent: not started, or no such line).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    blade_flaps: Option<Vec<[Real; 2]>>,
    /// A trimmed actuator line's outputs integrated since its controller's last update
    /// (absent: none yet).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    trim_average: Option<RevolutionAverage>,
    /// An actuator line's filtered lifting-line correction of each element's velocity
    /// \[m/s] (absent: none yet, or no correction).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    line_correction: Option<Vec<[Real; 3]>>,
}

/// What makes a rotor the same rotor: a state restores only onto its own configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Identity {
    name: String,
    blades: u32,
    tip_radius_m: Real,
    root_radius_m: Real,
    omega_rad_s: Real,
    rotation: RotationSense,
    flap_model: crate::rotor::FlapModel,
    /// Per station r/R, chord \[m], twist \[rad] and airfoil name.
    stations: Vec<(Real, Real, Real, String)>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedPose {
    centre_m: [Real; 3],
    x_axis: [Real; 3],
    y_axis: [Real; 3],
    normal: [Real; 3],
}

/// A trim controller's saved state (also the standalone runner's controllers).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SavedTrim {
    settings: TrimSettings,
    updates: u64,
    calls: u64,
    /// Per update: its number, the 12 numbers of `trim_history.csv` (collective, cosine and
    /// sine cyclic \[deg], CT, CMx, CMy, β0, β1c, β1s \[deg], rpm, residual, flap residual)
    /// and its status.
    history: Vec<(u32, [Number; 12], TrimStatus)>,
}

/// A number that may not be finite (a failed trim update records NaN outputs): written as a
/// JSON number, or as the text "NaN", "inf" or "-inf".
#[derive(Clone, Copy)]
struct Number(Real);

impl Serialize for Number {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self.0 {
            x if x.is_finite() => s.serialize_f64(x),
            x if x.is_nan() => s.serialize_str("NaN"),
            x if x > 0.0 => s.serialize_str("inf"),
            _ => s.serialize_str("-inf"),
        }
    }
}

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Value(Real),
            Text(String),
        }
        match Either::deserialize(d)? {
            Either::Value(x) => Ok(Number(x)),
            Either::Text(t) => match t.as_str() {
                "NaN" => Ok(Number(Real::NAN)),
                "inf" => Ok(Number(Real::INFINITY)),
                "-inf" => Ok(Number(Real::NEG_INFINITY)),
                other => Err(serde::de::Error::custom(format!(
                    "\"{other}\" is not a number (a number, \"NaN\", \"inf\" or \"-inf\")"
                ))),
            },
        }
    }
}

impl Identity {
    fn of(rotor: &Rotor) -> Self {
        let stations = rotor.blade.stations().iter().map(|s| {
            let foil = rotor.airfoils[s.airfoil].name().to_string();
            (s.r_over_r, s.chord, s.twist, foil)
        });
        Identity {
            name: rotor.name.clone(),
            blades: rotor.blades,
            tip_radius_m: rotor.blade.tip_radius,
            root_radius_m: rotor.blade.root_radius,
            omega_rad_s: rotor.omega,
            rotation: rotor.frame.sense,
            flap_model: rotor.flap.model,
            stations: stations.collect(),
        }
    }

    /// `Ok` if `self` (from the state) is `model`'s, else what differs first.
    fn check(&self, model: &Identity) -> std::result::Result<(), String> {
        let differ = |what: &str, saved: String, here: String| {
            Err(format!(
                "{what} is {saved} in the state but {here} in this model"
            ))
        };
        macro_rules! same {
            ($field:ident, $what:expr) => {
                if self.$field != model.$field {
                    return differ(
                        $what,
                        format!("{:?}", self.$field),
                        format!("{:?}", model.$field),
                    );
                }
            };
        }
        same!(name, "the name");
        same!(blades, "the number of blades");
        same!(tip_radius_m, "the tip radius [m]");
        same!(root_radius_m, "the root radius [m]");
        same!(omega_rad_s, "the rotor speed [rad/s]");
        same!(rotation, "the sense of rotation");
        same!(flap_model, "the flapping model");
        if self.stations.len() != model.stations.len() {
            let (a, b) = (self.stations.len(), model.stations.len());
            return differ("the number of blade stations", a.to_string(), b.to_string());
        }
        for (k, (a, b)) in self.stations.iter().zip(&model.stations).enumerate() {
            if a != b {
                let what = format!("blade station {k} (r/R, chord [m], twist [rad], airfoil)");
                return differ(&what, format!("{a:?}"), format!("{b:?}"));
            }
        }
        Ok(())
    }
}

impl SavedPose {
    fn of(frame: &DiskFrame) -> Self {
        SavedPose {
            centre_m: frame.centre.coords.into(),
            x_axis: frame.x_axis.into(),
            y_axis: frame.y_axis.into(),
            normal: frame.normal.into(),
        }
    }

    fn frame(&self, sense: RotationSense) -> DiskFrame {
        DiskFrame {
            centre: Point3::from(self.centre_m),
            x_axis: Vector3::from(self.x_axis),
            y_axis: Vector3::from(self.y_axis),
            normal: Vector3::from(self.normal),
            sense,
        }
    }
}

impl SavedTrim {
    pub(crate) fn of(trim: &Trim) -> Self {
        let history = trim.history.iter().map(|r| {
            let values = [
                r.collective_deg,
                r.cyclic_cos_deg,
                r.cyclic_sin_deg,
                r.ct,
                r.cmx,
                r.cmy,
                r.coning_deg,
                r.flap_cos_deg,
                r.flap_sin_deg,
                r.rpm,
                r.residual,
                r.flap_residual,
            ];
            (r.iteration, values.map(Number), r.status)
        });
        SavedTrim {
            settings: trim.settings,
            updates: trim.updates,
            calls: trim.calls,
            history: history.collect(),
        }
    }

    pub(crate) fn trim(&self) -> Trim {
        let history = self.history.iter().map(|(iteration, v, status)| {
            let v = v.map(|n| n.0);
            TrimRecord {
                iteration: *iteration,
                collective_deg: v[0],
                cyclic_cos_deg: v[1],
                cyclic_sin_deg: v[2],
                ct: v[3],
                cmx: v[4],
                cmy: v[5],
                coning_deg: v[6],
                flap_cos_deg: v[7],
                flap_sin_deg: v[8],
                rpm: v[9],
                residual: v[10],
                flap_residual: v[11],
                status: *status,
            }
        });
        Trim {
            settings: self.settings,
            history: history.collect(),
            updates: self.updates,
            calls: self.calls,
        }
    }
}

impl SavedRotor {
    fn of(rotor: &Rotor, disk: &Disk, runtime: &RotorRuntime) -> Self {
        let (c, counts) = (&runtime.controls, &runtime.clamp_counts);
        SavedRotor {
            identity: Identity::of(rotor),
            pose: SavedPose::of(disk.frame()),
            pitch_rad: [c.pitch.collective, c.pitch.cyclic_cos, c.pitch.cyclic_sin],
            flapping_rad: c.flapping.to_array(),
            speed_rad_s: c.speed,
            flap_rates_rad_s: c.rates.flap,
            hub_rates_rad_s: c.rates.hub.into(),
            gravity_m_s2: c.rates.gravity.into(),
            advance_speed_m_s: runtime.advance_speed,
            trim: SavedTrim::of(&runtime.trim),
            flap_jacobian: runtime.flap_jacobian.map(Jacobian::to_values),
            clamp_counts: [counts.lookups, counts.alpha, counts.mach, counts.reynolds],
            drive: (runtime.drive != DriveState::default()).then_some(runtime.drive),
            azimuth_rad: rotor.line().map(|_| runtime.azimuth),
            blade_flaps: (!runtime.blade_flaps.is_empty()).then(|| {
                (runtime.blade_flaps.iter())
                    .map(|b| [b.angle, b.rate])
                    .collect()
            }),
            trim_average: (runtime.revolution.time > 0.0).then(|| runtime.revolution.clone()),
            line_correction: (!runtime.line_correction.is_empty())
                .then(|| runtime.line_correction.iter().map(|&v| v.into()).collect()),
        }
    }

    /// The run-time state it holds, checked (finite angles and rates, a whole Jacobian).
    fn runtime(&self) -> std::result::Result<RotorRuntime, String> {
        let vectors = [
            ("pitch_rad", self.pitch_rad),
            ("flapping_rad", self.flapping_rad),
            ("flap_rates_rad_s", self.flap_rates_rad_s),
            ("hub_rates_rad_s", self.hub_rates_rad_s),
            ("gravity_m_s2", self.gravity_m_s2),
        ];
        if let Some((key, v)) = vectors
            .iter()
            .find(|(_, v)| !v.iter().all(|x| x.is_finite()))
        {
            return Err(format!("{key} {v:?} is not finite"));
        }
        if !(self.speed_rad_s.is_finite() && self.speed_rad_s > 0.0) {
            return Err(format!(
                "speed_rad_s {} is not a positive number",
                self.speed_rad_s
            ));
        }
        let p = &self.pose;
        let axes = [p.centre_m, p.x_axis, p.y_axis, p.normal];
        if !axes.iter().flatten().all(|x| x.is_finite()) {
            return Err("the pose is not finite".into());
        }
        let flap_jacobian = match &self.flap_jacobian {
            None => None,
            Some(values) => Some(Jacobian::from_values(values).ok_or_else(|| {
                format!(
                    "flap_jacobian has {} values; it needs 36 finite ones",
                    values.len()
                )
            })?),
        };
        let drive = self.drive.unwrap_or_default();
        if !drive.is_finite() {
            return Err(format!("the drive's state {drive:?} is not finite"));
        }
        let azimuth = self.azimuth_rad.unwrap_or(0.0);
        if !azimuth.is_finite() {
            return Err(format!("azimuth_rad {azimuth} is not finite"));
        }
        let blade_flaps = self.blade_flaps.clone().unwrap_or_default();
        if blade_flaps.iter().flatten().any(|v| !v.is_finite())
            || !(blade_flaps.is_empty() || blade_flaps.len() == self.identity.blades as usize)
        {
            return Err(format!(
                "blade_flaps {blade_flaps:?} needs one finite angle and rate per blade ({})",
                self.identity.blades
            ));
        }
        let line_correction: Vec<Vector3> = (self.line_correction.iter().flatten())
            .map(|&v| Vector3::from(v))
            .collect();
        if line_correction
            .iter()
            .any(|v| !v.iter().all(|x| x.is_finite()))
        {
            return Err("line_correction is not finite".into());
        }
        let revolution = self.trim_average.clone().unwrap_or_default();
        if !revolution.is_finite() {
            return Err("trim_average is not finite".into());
        }
        let [pitch, flapping] = [self.pitch_rad, self.flapping_rad];
        let [lookups, alpha, mach, reynolds] = self.clamp_counts;
        Ok(RotorRuntime {
            controls: Controls {
                pitch: Pitch {
                    collective: pitch[0],
                    cyclic_cos: pitch[1],
                    cyclic_sin: pitch[2],
                },
                flapping: Flapping {
                    coning: flapping[0],
                    cos: flapping[1],
                    sin: flapping[2],
                },
                speed: self.speed_rad_s,
                rates: Rates {
                    flap: self.flap_rates_rad_s,
                    hub: Vector3::from(self.hub_rates_rad_s),
                    gravity: Vector3::from(self.gravity_m_s2),
                },
                disk_load: DiskLoad::default(),
            },
            advance_speed: self.advance_speed_m_s,
            trim: self.trim.trim(),
            flap_jacobian,
            drive,
            clamp_counts: ClampCounts {
                lookups,
                alpha,
                mach,
                reynolds,
            },
            azimuth,
            blade_flaps: (blade_flaps.into_iter())
                .map(|[angle, rate]| BladeFlap { angle, rate })
                .collect(),
            revolution,
            line_correction,
        })
    }
}

/// A restored rotor, checked, before it is put in place: its state and, if its pose moved,
/// its disk located there.
struct Restored {
    runtime: RotorRuntime,
    frame: DiskFrame,
    located: Option<(Disk, Option<String>)>,
}

impl Model {
    /// The run-time state of every rotor and the clock as versioned JSON (see the module
    /// documentation; `docs/integration/restart.md`).
    pub fn save_state(&self) -> String {
        serde_json::to_string(&self.saved()).expect("a saved state serialises")
    }

    /// [`Model::save_state`] as a JSON value, to nest in a larger state.
    pub(crate) fn save_state_value(&self) -> serde_json::Value {
        serde_json::to_value(self.saved()).expect("a saved state serialises")
    }

    fn saved(&self) -> SavedModel {
        SavedModel {
            format: STATE_FORMAT.into(),
            version: STATE_VERSION,
            clock: self.clock.map(|c| [c.time, c.pending]),
            rotors: (0..self.rotors.len())
                .map(|i| SavedRotor::of(&self.rotors[i], &self.disks[i], &self.runtimes[i]))
                .collect(),
        }
    }

    /// Puts back a state from [`Model::save_state`] of a model of the same configuration:
    /// the rotors' angles, rates, trim controllers and poses (their disks located again where
    /// they moved) and the clock. Refused, changing nothing, if the text is not such a state,
    /// if its version is newer, or if its rotors are not this model's (the first difference
    /// is named).
    pub fn restore_state(&mut self, text: &str) -> Result<()> {
        let saved = serde_json::from_str(text).map_err(|e| {
            refused(format!(
                "is not valid: {e} (a state is the text save_state wrote)"
            ))
        })?;
        self.restore_saved(saved)
    }

    /// [`Model::restore_state`] from a JSON value.
    pub(crate) fn restore_state_value(&mut self, value: serde_json::Value) -> Result<()> {
        let saved =
            serde_json::from_value(value).map_err(|e| refused(format!("is not valid: {e}")))?;
        self.restore_saved(saved)
    }

    fn restore_saved(&mut self, saved: SavedModel) -> Result<()> {
        let bad = refused;
        if saved.format != STATE_FORMAT {
            return Err(bad(format!(
                "has format \"{}\", not \"{STATE_FORMAT}\"",
                saved.format
            )));
        }
        if saved.version == 0 || saved.version > STATE_VERSION {
            return Err(bad(format!(
                "has version {}; this vbm reads versions 1 to {STATE_VERSION}",
                saved.version
            )));
        }
        let (count, here) = (saved.rotors.len(), self.rotors.len());
        if count != here {
            return Err(bad(format!(
                "holds {count} rotors, but this model has {here}: restore a state onto a model of the same configuration"
            )));
        }
        let clock = match saved.clock {
            None => None,
            Some([time, pending]) if time.is_finite() && pending.is_finite() && pending >= 0.0 => {
                Some(Clock { time, pending })
            }
            Some(c) => return Err(bad(format!("has the clock {c:?} s, which is not finite"))),
        };
        let mut restored = Vec::with_capacity(count);
        for (i, s) in saved.rotors.iter().enumerate() {
            let rotor = &self.rotors[i];
            let name = &rotor.name;
            s.identity
                .check(&Identity::of(rotor))
                .map_err(|why| bad(format!("does not match rotor {i} (\"{name}\"): {why}")))?;
            let runtime = s
                .runtime()
                .map_err(|why| bad(format!("of rotor {i} (\"{name}\") is not usable: {why}")))?;
            let frame = s.pose.frame(rotor.frame.sense);
            let moved = frame != *self.disks[i].frame();
            let located = if moved {
                self.locate_at(i, frame)?
            } else {
                None
            };
            restored.push(Restored {
                runtime,
                frame,
                located,
            });
        }
        for (i, r) in restored.into_iter().enumerate() {
            match r.located {
                Some((disk, warning)) => self.place(i, disk, warning),
                None if r.frame != *self.disks[i].frame() => {
                    self.disks[i] = Disk::unlocated(r.frame)
                }
                None => {}
            }
            self.runtimes[i] = r.runtime;
            self.stop_warnings[i] = None;
            self.speed_warnings[i] = None;
        }
        self.clock = clock;
        Ok(())
    }
}

/// The error of a state that cannot be restored, for `why`.
fn refused(why: String) -> Error {
    Error::input(format!("the saved state {why}")).in_call("restore_state")
}
