//! Checkpoint and restart: a state saved by `save_state` and put back by `restore_state` on a
//! new model of the same configuration gives the next `compute_sources` of the run that saved
//! it, bit for bit (a trimming rotor in forward flight; a hinged rotor in time with body rates
//! and a pose change); a state that is not the model's is refused, naming what differs, and
//! changes nothing.

mod common;

use common::*;
use serde_json::{json, Value};
use std::path::Path;
use vbm::Model;

/// The host: a polar mesh around the disk and a forward-flight velocity that varies over it.
struct Host {
    centres: Vec<f64>,
    volumes: Vec<f64>,
    velocity: Vec<f64>,
}

impl Host {
    fn new() -> Self {
        let (centres, volumes) = polar_mesh(0.15, 1.1, 12, 36, 2, 0.1);
        let velocity = centres
            .chunks(3)
            .flat_map(|x| [12.0 + 0.8 * x[1], -0.5 * x[0], -3.0 - 0.6 * x[0]])
            .collect();
        Host {
            centres,
            volumes,
            velocity,
        }
    }

    fn model(&self, text: &str) -> Model {
        let mut m = Model::from_json(text, Path::new("/"), Some(2)).unwrap();
        m.set_cells(&self.centres, &self.volumes).unwrap();
        m
    }

    /// One host iteration: the sources and implicit coefficients of every cell.
    fn call(&self, m: &mut Model) -> (Vec<f64>, Vec<f64>) {
        let n = self.volumes.len();
        let (mut source, mut implicit) = (vec![0.0; 3 * n], vec![0.0; n]);
        m.compute_sources(&self.velocity, None, &mut source, Some(&mut implicit))
            .unwrap();
        (source, implicit)
    }
}

fn foil_dir(name: &str) -> String {
    let dir = scratch(name);
    let file = linear_airfoil(&dir, "flat", 5.7, 0.011);
    dir.join(file).to_str().unwrap().to_string()
}

/// A rotor trimmed to CT, CMx, CMy with an update every second call.
fn trimmed_rotor(foil: &str) -> Value {
    let mut rotor = rotor_json(foil, 0.1);
    patch(
        &mut rotor,
        json!({"trim": {"mode": "full", "target": {"ct": 0.006, "cmx": 0.0002, "cmy": -0.0001},
                        "update_frequency": 2, "relaxation": 0.7},
               "tip_loss": {"model": "prandtl"}}),
    );
    rotor
}

/// A hinged rotor that follows its flap equations in time.
fn hinged_rotor(foil: &str) -> Value {
    let mut rotor = rotor_json(foil, 0.1);
    patch(
        &mut rotor,
        json!({"blades": 4, "root_radius": 0.2,
               "flapping": {"model": "hinged", "hinge_offset": 0.05, "lock_number": 6.0,
                            "coning_deg": 2.0}}),
    );
    rotor
}

/// Every observable of rotor 0 after a call, as text (bitwise: `{:?}` of f64 round-trips).
fn observed(m: &Model) -> String {
    format!(
        "{:?}\n{:?}\n{:?}\n{:?}",
        m.rotor_state(0).unwrap(),
        m.trim_history(0).unwrap(),
        m.records(0).unwrap(),
        m.cell_forces(0).unwrap()
    )
}

#[test]
fn a_trimming_rotor_in_forward_flight_restarts_bit_for_bit() {
    let foil = foil_dir("restart_trim");
    let text = config(vec![trimmed_rotor(&foil)]);
    let host = Host::new();
    let mut through = host.model(&text);
    let mut first = host.model(&text);
    for _ in 0..5 {
        assert_eq!(host.call(&mut through), host.call(&mut first));
    }
    let state = first.save_state();
    assert_eq!(
        state,
        through.save_state(),
        "the same run saves the same state"
    );
    drop(first);
    let mut second = host.model(&text);
    second.restore_state(&state).unwrap();
    assert_eq!(
        second.save_state(),
        state,
        "what is restored is saved again unchanged"
    );
    for call in 5..12 {
        let (a, b) = (host.call(&mut through), host.call(&mut second));
        assert!(a == b, "call {call}: the restarted sources differ");
        assert_eq!(observed(&through), observed(&second), "call {call}");
    }
    let s = second.rotor_state(0).unwrap();
    assert_eq!(s.trim_iterations, 6, "12 calls, an update every second one");
    assert!(
        s.pitch.cyclic_cos != 0.0 && s.pitch.cyclic_sin != 0.0,
        "{s:?}"
    );
}

#[test]
fn a_hinged_rotor_in_time_with_body_rates_and_a_moved_disk_restarts_bit_for_bit() {
    let foil = foil_dir("restart_time");
    let text = config(vec![hinged_rotor(&foil)]);
    let host = Host::new();
    let steps = |m: &mut Model, range: std::ops::Range<usize>| {
        let mut out = Vec::new();
        for step in range {
            if step == 2 {
                m.set_rotor_rates(0, [0.3, -0.2, 0.0]).unwrap();
                m.set_rotor_acceleration(0, [0.0, 0.0, 4.0]).unwrap();
                m.set_rotor_pose(0, [0.01, 0.0, 0.0], 0.02, -0.01).unwrap();
            }
            m.advance(2e-3).unwrap();
            out.push((host.call(m), observed(m)));
        }
        out
    };
    let mut through = host.model(&text);
    let whole = steps(&mut through, 0..10);
    let mut first = host.model(&text);
    steps(&mut first, 0..6);
    // Saved with a time step announced but not yet taken: the restart takes it.
    first.advance(2e-3).unwrap();
    let state = first.save_state();
    let mut second = host.model(&text);
    second.restore_state(&state).unwrap();
    assert_eq!(second.time(), first.time());
    assert_eq!(
        second.disk(0).unwrap().host_cells().collect::<Vec<_>>(),
        first.disk(0).unwrap().host_cells().collect::<Vec<_>>(),
        "the moved disk is located where it was"
    );
    let announced = (host.call(&mut second), observed(&second));
    assert!(
        announced == whole[6],
        "step 6 (announced before the save) differs"
    );
    let rest = steps(&mut second, 7..10);
    for (k, (a, b)) in whole[7..].iter().zip(&rest).enumerate() {
        assert!(a == b, "step {} after the restart differs", 7 + k);
    }
    let s = second.rotor_state(0).unwrap();
    assert!(s.rates.flap.iter().all(|r| *r != 0.0), "{s:?}");
    assert_eq!(s.rates.hub, vbm::math::Vector3::new(0.3, -0.2, 0.0));
}

/// A state that is not the model's is refused with what differs, and changes nothing.
#[test]
fn a_state_of_another_configuration_is_refused_naming_what_differs() {
    let foil = foil_dir("restart_refused");
    let host = Host::new();
    let text = config(vec![trimmed_rotor(&foil)]);
    let mut source = host.model(&text);
    host.call(&mut source);
    let state = source.save_state();
    let refuse = |rotors: Vec<Value>, state: &str, expect: &str| {
        let mut m = host.model(&config(rotors));
        let before = m.save_state();
        let e = m.restore_state(state).unwrap_err();
        assert_eq!(e.kind(), vbm::ErrorKind::Input);
        assert!(e.to_string().contains(expect), "{e}\n(expected: {expect})");
        assert_eq!(
            m.save_state(),
            before,
            "a refused restore changed the model"
        );
    };
    let mut blades = trimmed_rotor(&foil);
    patch(&mut blades, json!({"blades": 4}));
    refuse(
        vec![blades],
        &state,
        "does not match rotor 0 (\"test\"): the number of blades is 3 in the state but 4 in this model",
    );
    let dir = scratch("restart_refused_other");
    let other = dir.join(linear_airfoil(&dir, "other", 5.7, 0.011));
    let mut foil_changed = trimmed_rotor(&foil);
    patch(
        &mut foil_changed,
        json!({"airfoils": {"foil": other.to_str().unwrap()}}),
    );
    refuse(
        vec![foil_changed],
        &state,
        "blade station 0 (r/R, chord [m], twist [rad], airfoil) is (0.2, 0.08, 0.0, \"flat\") in the state but (0.2, 0.08, 0.0, \"other\")",
    );
    let mut second = trimmed_rotor(&foil);
    patch(&mut second, json!({"name": "coaxial"}));
    refuse(
        vec![trimmed_rotor(&foil), second],
        &state,
        "holds 1 rotors, but this model has 2",
    );
    let newer = state.replace("\"version\":1", "\"version\":2");
    refuse(
        vec![trimmed_rotor(&foil)],
        &newer,
        "has version 2; this vbm reads versions 1 to 1",
    );
    refuse(
        vec![trimmed_rotor(&foil)],
        "{\"format\": ",
        "is not valid: ",
    );
    let unknown = state.replacen("\"clock\"", "\"clocks\"", 1);
    refuse(
        vec![trimmed_rotor(&foil)],
        &unknown,
        "unknown field `clocks`",
    );
    let nan = state.replacen("\"pitch_rad\":[", "\"pitch_rad\":[\"x\",", 1);
    refuse(vec![trimmed_rotor(&foil)], &nan, "is not valid");
}

/// A failed trim update's NaN outputs survive the round trip, as text.
#[test]
fn a_state_with_a_failed_trim_update_round_trips() {
    let foil = foil_dir("restart_nan");
    let host = Host::new();
    let mut rotor = trimmed_rotor(&foil);
    patch(&mut rotor, json!({"trim": {"update_frequency": 1}}));
    let text = config(vec![rotor]);
    let mut m = host.model(&text);
    let mut trim = m.trim(0).unwrap().clone();
    host.call(&mut m);
    trim.history = m.trim_history(0).unwrap().to_vec();
    trim.history[0].ct = f64::NAN;
    trim.history[0].cmx = f64::INFINITY;
    trim.history[0].cmy = f64::NEG_INFINITY;
    trim.updates = 1;
    m.set_trim(0, trim).unwrap();
    let state = m.save_state();
    assert!(state.contains("\"NaN\",\"inf\",\"-inf\""), "{state}");
    let mut back = host.model(&text);
    back.restore_state(&state).unwrap();
    let r = back.trim_history(0).unwrap()[0];
    assert!(r.ct.is_nan() && r.cmx == f64::INFINITY && r.cmy == f64::NEG_INFINITY);
    assert_eq!(back.save_state(), state);
}
