//! A run-time update of one rotor from JSON: the keys of its configuration section a host may
//! change while it runs (`rpm`, `pitch`, prescribed `flapping`, `advance_speed`, `trim`),
//! parsed and checked as the case file is (an error names the key and its line in the
//! update) and applied all at once or not at all. JSON keeps the C ABI stable as keys are
//! added.
//!
//! The keys given replace the rotor's current values; in `pitch` and `flapping` each angle
//! separately, in `trim` each key (its `target` object as a whole, since its first targets
//! exclude each other).

use serde::Deserialize;

use super::Model;
use crate::config::problems::deserialize;
use crate::config::{JsonPath, Problems, TrimConfig};
use crate::physics::motion::Controls;
use crate::rotor::{TrimReference, TrimSettings};
use crate::util::error::Result;
use crate::util::math::Real;

/// The run-time keys of a rotor section, as an update gives them.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotorUpdate {
    /// Rotor speed [rev/min] (> 0).
    rpm: Option<Real>,
    /// Blade pitch \[deg].
    pitch: Option<PitchUpdate>,
    /// Flapping \[deg] (for a computed model the starting point).
    flapping: Option<FlappingUpdate>,
    /// Flight speed along the axis [m/s], or null for the configured one.
    #[serde(default, deserialize_with = "present")]
    advance_speed: Option<Option<Real>>,
    /// Trim keys, parsed as a trim section (checks the keys and their types).
    trim: Option<TrimConfig>,
}

/// The pitch angles an update may set \[deg].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PitchUpdate {
    collective_deg: Option<Real>,
    cyclic_cos_deg: Option<Real>,
    cyclic_sin_deg: Option<Real>,
}

/// The flapping angles an update may set \[deg].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FlappingUpdate {
    coning_deg: Option<Real>,
    cos_deg: Option<Real>,
    sin_deg: Option<Real>,
}

/// A key that is present, with a value or null.
fn present<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<Option<Real>>, D::Error> {
    Option::<Real>::deserialize(d).map(Some)
}

/// What an accepted update puts in place.
struct Updated {
    controls: Controls,
    advance_speed: Option<Option<Real>>,
    trim: Option<TrimSettings>,
}

impl Model {
    /// Changes rotor `index` while the run goes on, from a JSON object of the run-time keys of
    /// its configuration section: `rpm`, `pitch` (`collective_deg`, `cyclic_cos_deg`,
    /// `cyclic_sin_deg`), prescribed `flapping` (`coning_deg`, `cos_deg`, `sin_deg`),
    /// `advance_speed` (null for the configured one) and `trim` (any of its keys; its `target`
    /// as a whole). Checked as the case file is — an error names the key and its line — and
    /// atomic: a refused update changes nothing. The trim controller keeps its history and
    /// goes on from the new settings; e.g.
    /// `{"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 120}}}`.
    pub fn update_rotor(&mut self, index: usize, json: &str) -> Result<()> {
        self.check_rotor("update_rotor", index)?;
        let origin = format!("the update of rotor \"{}\"", self.rotors[index].name);
        let update: RotorUpdate = deserialize(json, &origin)?;
        let mut problems = Problems::new(json);
        let updated = self.updated(index, &update, json, &mut problems);
        problems.into_result(&origin)?;
        let runtime = &mut self.runtimes[index];
        if update.flapping.is_some() {
            runtime.blade_flaps.clear();
        }
        runtime.controls = updated.controls;
        if let Some(speed) = updated.advance_speed {
            runtime.advance_speed = speed.or(self.rotors[index].advance_speed);
        }
        if let Some(settings) = updated.trim {
            runtime.trim.settings = settings;
        }
        Ok(())
    }

    /// Rotor `index`'s state with `update` applied, its problems recorded in `p`.
    fn updated(&self, index: usize, update: &RotorUpdate, json: &str, p: &mut Problems) -> Updated {
        let root = JsonPath::default();
        let (rotor, runtime) = (&self.rotors[index], &self.runtimes[index]);
        let mut controls = runtime.controls;
        if let Some(rpm) = update.rpm {
            if rpm.is_finite() && rpm > 0.0 {
                controls.speed = rpm * std::f64::consts::TAU / 60.0;
            } else {
                p.add(
                    &root.key("rpm"),
                    format!("must be a positive number of rev/min, got {rpm}"),
                );
            }
        }
        if let Some(u) = &update.pitch {
            let at = root.key("pitch");
            let c = &mut controls.pitch;
            let angles = [
                ("collective_deg", u.collective_deg, &mut c.collective),
                ("cyclic_cos_deg", u.cyclic_cos_deg, &mut c.cyclic_cos),
                ("cyclic_sin_deg", u.cyclic_sin_deg, &mut c.cyclic_sin),
            ];
            set_angles(&at, angles, None, p);
        }
        if let Some(u) = &update.flapping {
            let at = root.key("flapping");
            let f = &mut controls.flapping;
            let angles = [
                ("coning_deg", u.coning_deg, &mut f.coning),
                ("cos_deg", u.cos_deg, &mut f.cos),
                ("sin_deg", u.sin_deg, &mut f.sin),
            ];
            let limit = crate::physics::flap::FLAP_LIMIT.to_degrees();
            set_angles(&at, angles, Some(limit), p);
        }
        if let Some(Some(v)) = update.advance_speed {
            p.finite(&root.key("advance_speed"), v);
        }
        let trim = update.trim.as_ref().map(|_| {
            let merged = merged_trim(runtime.trim.settings.to_config(), json);
            merged.check(rotor.flap.model, &root.key("trim"), p);
            let reference = TrimReference {
                speed: rotor.omega,
                radius: rotor.tip_radius(),
                density: self.fluid.density,
            };
            let mut settings = TrimSettings::from_config(&merged, rotor.flap.model, &reference);
            settings.flap = runtime.trim.settings.flap;
            settings
        });
        Updated {
            controls,
            advance_speed: update.advance_speed,
            trim,
        }
    }
}

/// Puts each angle an update gives \[deg] (finite, and at most `limit` in size if given) into
/// its place \[rad]; a bad one is a problem at its key under `at`.
fn set_angles(
    at: &JsonPath,
    angles: [(&str, Option<Real>, &mut Real); 3],
    limit: Option<Real>,
    p: &mut Problems,
) {
    for (key, value, slot) in angles {
        let Some(deg) = value else { continue };
        match limit {
            Some(l) if !(deg.is_finite() && deg.abs() <= l) => p.add(
                &at.key(key),
                format!("must be finite and at most {l}° in size, got {deg}"),
            ),
            _ if !deg.is_finite() => p.add(&at.key(key), format!("must be finite, got {deg}")),
            _ => *slot = deg.to_radians(),
        }
    }
}

/// The trim section `current` with the keys of the update `json`'s `trim` object put over it
/// (its `target` replacing the current one whole).
fn merged_trim(current: TrimConfig, json: &str) -> TrimConfig {
    let mut merged = serde_json::to_value(current).expect("a trim section serialises");
    let update: serde_json::Value = serde_json::from_str(json).expect("parsed before");
    if let (Some(into), Some(keys)) = (merged.as_object_mut(), update["trim"].as_object()) {
        for (key, value) in keys {
            into.insert(key.clone(), value.clone());
        }
    }
    serde_json::from_value(merged).expect("the keys were parsed as a trim section before")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hover() -> Model {
        let text = r#"{"fluid": {"density": 1.2}, "rotors": [{"name": "main", "centre": [0, 0, 0],
            "tip_radius": 1.0, "blades": 2, "rpm": 600, "mode": "floating",
            "loading": "prescribed", "prescribed": {"uniform_ct": 0.005},
            "trim": {"mode": "none"}}]}"#;
        Model::from_json(text, std::path::Path::new("."), Some(1)).unwrap()
    }

    #[test]
    fn an_update_sets_every_key_it_gives_and_keeps_the_others() {
        let mut m = hover();
        m.update_rotor(
            0,
            r#"{"rpm": 900, "pitch": {"collective_deg": 8}, "advance_speed": 12.5,
                "trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 120}}}"#,
        )
        .unwrap();
        let r = &m.runtimes[0];
        assert_eq!(r.controls.speed, 900.0 * std::f64::consts::TAU / 60.0);
        assert_eq!(r.controls.pitch.collective, 8f64.to_radians());
        assert_eq!(r.controls.pitch.cyclic_cos, 0.0);
        assert_eq!(r.advance_speed, Some(12.5));
        let s = r.trim.settings;
        assert!(s.speed_control);
        assert_eq!(s.target[0], 120.0);
        assert_eq!(s.first, crate::rotor::FirstTarget::Thrust);
        // ρπR²(Ω₀R)² at the configured 600 rpm.
        let force = 1.2 * std::f64::consts::PI * (600.0 * std::f64::consts::TAU / 60.0).powi(2);
        assert!((s.first_scale - force).abs() < 1e-9 * force);
        // A later trim update changes one key and keeps the others.
        m.update_rotor(0, r#"{"trim": {"relaxation": 0.5}}"#)
            .unwrap();
        let s = m.runtimes[0].trim.settings;
        assert!(s.speed_control && s.target[0] == 120.0 && s.relaxation == 0.5);
    }

    #[test]
    fn a_refused_update_names_the_key_and_its_line_and_changes_nothing() {
        let mut m = hover();
        let before = m.runtimes[0].clone();
        let bad = "{\"pitch\": {\"collective_deg\": 4},\n \"rpm\": -3}";
        let e = m.update_rotor(0, bad).unwrap_err().to_string();
        assert!(
            e.contains("rpm") && e.contains("line 2") && e.contains("-3"),
            "{e}"
        );
        let unknown = m.update_rotor(0, r#"{"rpmm": 3}"#).unwrap_err().to_string();
        assert!(
            unknown.contains("rpmm") && unknown.contains("rpm"),
            "{unknown}"
        );
        let ct = r#"{"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"ct": 0.01}}}"#;
        let e = m.update_rotor(0, ct).unwrap_err().to_string();
        assert!(e.contains("trim.target.ct") && e.contains("thrust"), "{e}");
        let full = r#"{"trim": {"mode": "full", "controls": ["rpm"], "target": {"thrust": 1}}}"#;
        let e = m.update_rotor(0, full).unwrap_err().to_string();
        assert!(e.contains("trim.controls") && e.contains("cyclic"), "{e}");
        let flap = r#"{"flapping": {"cos_deg": 45}}"#;
        assert!(m
            .update_rotor(0, flap)
            .unwrap_err()
            .to_string()
            .contains("flapping.cos_deg"));
        let after = &m.runtimes[0];
        assert_eq!(after.controls, before.controls);
        assert_eq!(after.trim.settings, before.trim.settings);
    }
}
