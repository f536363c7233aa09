//! The NREL 5-MW reference turbine (Jonkman et al. 2009, NREL/TP-500-38060) on BEMT:
//! `examples/nrel5mw.json` against the steady power and thrust curve FAST/AeroDyn published
//! for it, the blade pitch that gives rated power, and a wind step in time with the baseline
//! generator-torque law and pitch controller (`examples/nrel5mw_gust.json`).

mod common;

use std::path::{Path, PathBuf};

use common::rel;
use vbm::config::{Config, Source, Usage};
use vbm::standalone::{DiskGrid, InflowModel, Standalone};
use vbm::Model;

/// The published steady operating points (FAST with AeroDyn, as tabulated in the tests of
/// WISDEM/CCBlade, `test/test_ccblade.py`): wind speed [m/s], rotor speed [rpm], blade pitch
/// [deg], rotor power [kW], rotor thrust [kN]. The thrust is the low-speed shaft's, which
/// includes the rotor's weight along the 5° tilted shaft (110 t · g · sin 5° = 94.05 kN):
/// taken off below for the aerodynamic thrust.
const PUBLISHED: [(f64, f64, f64, f64, f64); 23] = [
    (3.0, 6.972, 0.0, 42.9, 171.7),
    (4.0, 7.183, 0.0, 188.2, 215.9),
    (5.0, 7.506, 0.0, 427.9, 268.9),
    (6.0, 7.942, 0.0, 781.3, 330.3),
    (7.0, 8.469, 0.0, 1257.6, 398.6),
    (8.0, 9.156, 0.0, 1876.2, 478.0),
    (9.0, 10.296, 0.0, 2668.0, 579.2),
    (10.0, 11.431, 0.0, 3653.0, 691.5),
    (11.0, 11.890, 0.0, 4833.2, 790.6),
    (12.0, 12.100, 3.823, 5296.6, 690.0),
    (13.0, 12.100, 6.602, 5296.6, 608.4),
    (14.0, 12.100, 8.668, 5296.6, 557.9),
    (15.0, 12.100, 10.450, 5296.6, 520.5),
    (16.0, 12.100, 12.055, 5296.6, 491.2),
    (17.0, 12.100, 13.536, 5296.6, 467.7),
    (18.0, 12.100, 14.920, 5296.6, 448.4),
    (19.0, 12.100, 16.226, 5296.6, 432.3),
    (20.0, 12.100, 17.473, 5296.7, 418.8),
    (21.0, 12.100, 18.699, 5296.6, 406.7),
    (22.0, 12.100, 19.941, 5296.6, 395.3),
    (23.0, 12.100, 21.177, 5296.6, 385.1),
    (24.0, 12.100, 22.347, 5296.6, 376.7),
    (25.0, 12.100, 23.469, 5296.7, 369.3),
];
/// The rotor's weight along the tilted shaft in the published thrust [kN].
const WEIGHT_ALONG_SHAFT: f64 = 94.05;
/// Rated (mechanical) power [W].
const RATED_POWER: f64 = 5_296_610.0;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// A case's rotors on BEMT (swirl, tip and hub loss) in a wind `wind` [m/s] along +x.
fn on_bemt(case: &str, wind: f64, grid: DiskGrid) -> Standalone {
    let (text, source) = Source::read(&example(case)).unwrap();
    let usage = Usage { named_cells: true };
    let config = Config::parse_for(&text, &source.origin, usage).unwrap_or_else(|e| panic!("{e}"));
    let model = Model::from_config(&config, &source, Some(1)).unwrap_or_else(|e| panic!("{e}"));
    let inflow = InflowModel::Bemt {
        tip_loss: true,
        swirl: true,
    };
    Standalone::new(model, inflow, [wind, 0.0, 0.0], grid).unwrap_or_else(|e| panic!("{e}"))
}

const GRID: DiskGrid = DiskGrid {
    radial: 40,
    azimuthal: 36,
};

#[test]
fn the_power_and_thrust_curve_is_the_published_one_from_cut_in_to_21_m_s() {
    let mut run = on_bemt("nrel5mw.json", 8.0, GRID);
    println!("  U    P [kW] (published)      T [kN] (published)");
    for (wind, rpm, pitch, power, thrust) in PUBLISHED {
        let update = format!(r#"{{"rpm": {rpm}, "pitch": {{"collective_deg": {pitch}}}}}"#);
        run.update_rotor(0, &update).unwrap();
        run.set_freestream([wind, 0.0, 0.0]).unwrap();
        run.run(0).unwrap();
        let loads = run.model().rotor_state(0).unwrap().loads;
        // A turbine: the power and thrust it extracts are −P and −T.
        let (p, t) = (-loads.power / 1e3, -loads.thrust / 1e3);
        let t_ref = thrust - WEIGHT_ALONG_SHAFT;
        let turbine = loads.turbine.expect("a turbine's coefficients");
        println!(
            "{wind:4.0} {p:8.1} ({power:6.1}) {:+5.1} %  {t:6.1} ({t_ref:5.1}) {:+5.1} %  λ {:.2} CP {:.3}",
            100.0 * (p - power) / power,
            100.0 * (t - t_ref) / t_ref,
            turbine.tip_speed_ratio,
            turbine.cp
        );
        // λ and CP on the free stream, by their definitions.
        let omega_r = rpm * std::f64::consts::TAU / 60.0 * 63.0;
        assert!(rel(turbine.tip_speed_ratio, omega_r / wind) < 1e-12);
        let swept = 0.5 * 1.225 * std::f64::consts::PI * 63.0f64.powi(2) * wind.powi(3);
        assert!(rel(turbine.cp, 1e3 * p / swept) < 1e-12);
        if wind <= 21.0 {
            // Within 3 % (and 3 kW at cut-in, where 43 kW is the difference of two large
            // torques) in power and 2 % in thrust.
            assert!(
                (p - power).abs() < 0.03 * power + 3.0,
                "{wind} m/s: {p} kW vs {power}"
            );
            assert!(
                (t - t_ref).abs() < 0.02 * t_ref,
                "{wind} m/s: {t} kN vs {t_ref}"
            );
        }
    }
}

#[test]
fn the_pitch_for_rated_power_is_the_published_one() {
    // Above rated the controller holds rated power at 12.1 rpm: trim the collective to it.
    for (wind, published, within) in [
        (14.0, 8.668, 0.15),
        (18.0, 14.920, 0.15),
        (25.0, 23.469, 0.6),
    ] {
        let mut run = on_bemt("nrel5mw.json", wind, GRID);
        let trim = format!(
            r#"{{"rpm": 12.1, "pitch": {{"collective_deg": {published}}}, "trim": {{"mode": "thrust", "target": {{"power": {}}}, "relaxation": 1.0, "tolerance": 1e-9}}}}"#,
            -RATED_POWER
        );
        run.update_rotor(0, &trim).unwrap();
        run.run(30).unwrap();
        let state = run.model().rotor_state(0).unwrap();
        let pitch = state.pitch.collective.to_degrees();
        println!("{wind} m/s: {pitch:.3}° for rated power (published {published}°)");
        assert!(
            rel(-state.loads.power, RATED_POWER) < 1e-6,
            "{}",
            state.loads.power
        );
        assert!(
            (pitch - published).abs() < within,
            "{wind} m/s: {pitch}° vs {published}°"
        );
    }
}

#[test]
fn a_wind_step_settles_back_to_rated_speed_and_power_at_the_pitch_of_the_steady_trim() {
    // The gust example's turbine (generator law and pitch controller) from its published
    // 14 m/s operating point; the wind steps to 18 m/s at t = 2 s; 40 s in steps of 0.1 s
    // on a coarser disk grid than the example's.
    let grid = DiskGrid {
        radial: 20,
        azimuthal: 12,
    };
    let mut run = on_bemt("nrel5mw_gust.json", 14.0, grid);
    run.run(0).unwrap();
    let (mut peak, mut t) = (0.0f64, 0.0f64);
    while t < 40.0 - 1e-9 {
        if (t - 2.0).abs() < 1e-9 {
            run.set_freestream([18.0, 0.0, 0.0]).unwrap();
        }
        run.advance(0.1).unwrap();
        t += 0.1;
        peak = peak.max(run.model().rotor_state(0).unwrap().speed);
    }
    let state = run.model().rotor_state(0).unwrap();
    let rpm = |w: f64| w * 60.0 / std::f64::consts::TAU;
    let pitch = state.pitch.collective.to_degrees();
    // The pitch that gives rated power at 18 m/s and 12.1 rpm on the same grid.
    let mut steady = on_bemt("nrel5mw.json", 18.0, grid);
    let trim = format!(
        r#"{{"rpm": 12.1, "pitch": {{"collective_deg": 15}}, "trim": {{"mode": "thrust", "target": {{"power": {}}}, "relaxation": 1.0, "tolerance": 1e-10}}}}"#,
        -RATED_POWER
    );
    steady.update_rotor(0, &trim).unwrap();
    steady.run(30).unwrap();
    let trimmed = steady
        .model()
        .rotor_state(0)
        .unwrap()
        .pitch
        .collective
        .to_degrees();
    println!(
        "after 40 s: {:.4} rpm (peak {:.3}), {pitch:.3}° (steady trim {trimmed:.3}°, published 14.92°), {:.1} kW, shaft {:.1} kN·m",
        rpm(state.speed),
        rpm(peak),
        -state.loads.power / 1e3,
        state.shaft_torque / 1e3
    );
    // The controller's reference speed 1173.7 rpm / 97, and rated power.
    assert!(
        (rpm(state.speed) - 1173.7 / 97.0).abs() < 0.01,
        "{} rpm",
        rpm(state.speed)
    );
    assert!(
        rel(-state.loads.power, RATED_POWER) < 2e-3,
        "{}",
        state.loads.power
    );
    assert!((pitch - trimmed).abs() < 0.02, "{pitch}° vs {trimmed}°");
    // The step overspeeds the rotor by some percent before the pitch catches up.
    assert!(
        rpm(peak) > 12.6 && rpm(peak) < 14.5,
        "peak {} rpm",
        rpm(peak)
    );
}

#[test]
fn a_turbine_on_an_inflow_model_without_the_turbulent_wake_state_is_warned_about() {
    let (text, source) = Source::read(&example("nrel5mw.json")).unwrap();
    let config = Config::parse_for(&text, &source.origin, Usage { named_cells: true }).unwrap();
    let warnings = |inflow| {
        let model = Model::from_config(&config, &source, Some(1)).unwrap();
        Standalone::new(model, inflow, [8.0, 0.0, 0.0], GRID)
            .unwrap()
            .warnings()
    };
    let uniform = warnings(InflowModel::Uniform { longitudinal: None });
    assert!(
        uniform.len() == 1 && uniform[0].contains("is a turbine") && uniform[0].contains("bemt"),
        "{uniform:?}"
    );
    let bemt = warnings(InflowModel::Bemt {
        tip_loss: true,
        swirl: true,
    });
    assert!(bemt.is_empty(), "{bemt:?}");
}
