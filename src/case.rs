//! Standalone cases (`vbm run`): a configuration with a `flow` and an `output` section, run on a
//! built-in inflow model, with the results written to the output folder.
//!
//! Outputs: `summary.json` (per rotor: loads, coefficients, angles, trim, clamping, inflow),
//! `disk_loading.csv` (every disk point of every rotor), `trim_history.csv`.

use std::path::Path;

use serde::Serialize;
use serde_json::json;

use crate::airfoil::ClampCounts;
use crate::config::{Config, FlowModel, Source};
use crate::error::{Error, Result};
use crate::inflow::{DiskGrid, InflowModel, InflowState, Standalone};
use crate::loads::RotorLoads;
use crate::model::Model;
use crate::output;
use crate::trim::TrimStatus;

/// One rotor's results.
#[derive(Clone, Debug, Serialize)]
pub struct RotorSummary {
    pub name: String,
    pub thrust: f64,
    pub torque: f64,
    pub power: f64,
    pub ct: f64,
    pub cq: f64,
    pub cp: f64,
    pub cmx: f64,
    pub cmy: f64,
    pub collective_deg: f64,
    pub cyclic_cos_deg: f64,
    pub cyclic_sin_deg: f64,
    pub trim: TrimSummary,
    pub loads: RotorLoads,
    pub clamping: ClampCounts,
    pub inflow: Option<InflowState>,
}

/// The trim outcome of a rotor.
#[derive(Clone, Debug, Serialize)]
pub struct TrimSummary {
    pub status: TrimStatus,
    pub iterations: usize,
    pub residual: f64,
}

/// What a run produced.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub rotors: Vec<RotorSummary>,
    pub flow: serde_json::Value,
    pub trim_updates: usize,
    pub files: Vec<String>,
}

/// Runs the case file at `path`, writing into `output` (default: the case's `output.dir`,
/// relative to the case's folder).
pub fn run(path: &Path, output: Option<&Path>) -> Result<RunSummary> {
    let (config, source) = Config::from_file(path)?;
    let Some(flow) = config.flow.clone() else {
        return Err(Error::Input(format!(
            "{}: a case needs a \"flow\" section, e.g. \"flow\": {{\"model\": \"bemt\", \"freestream\": [0, 0, 0]}}",
            path.display()
        )));
    };
    let inflow = match flow.model {
        FlowModel::Uniform => InflowModel::Uniform { longitudinal: flow.longitudinal },
        FlowModel::Bemt => InflowModel::Bemt { tip_loss: flow.bemt_tip_loss },
        FlowModel::PittPeters => InflowModel::PittPeters,
        FlowModel::Cfd => {
            return Err(Error::Input(format!(
                "{}: \"model\": \"cfd\" — the built-in flow solver is not yet available to vbm run; use \"uniform\", \"bemt\" or \"pitt-peters\"",
                path.display()
            )))
        }
    };
    let dir = match output {
        Some(dir) => dir.to_path_buf(),
        None => source
            .base_dir
            .join(config.output.as_ref().map_or("out", |o| o.dir.as_str())),
    };
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let model = Model::from_config(&config, &source, config.threads)?;
    let grid = DiskGrid {
        radial: flow.rings,
        azimuthal: flow.points_per_ring,
    };
    let mut run = Standalone::new(model, inflow, flow.freestream, grid)?;
    let updates = run.run(flow.trim_updates)?;
    let summary = summarize(&run, &flow, updates, &dir)?;
    write_outputs(&run, &summary, &dir)?;
    Ok(summary)
}

fn summarize(
    run: &Standalone,
    flow: &crate::config::FlowConfig,
    updates: usize,
    dir: &Path,
) -> Result<RunSummary> {
    let model = run.model();
    let rotors = (0..model.rotor_count())
        .map(|i| {
            let s = model.rotor_state(i).expect("in range");
            let l = s.loads;
            RotorSummary {
                name: s.name.clone(),
                thrust: l.thrust,
                torque: l.torque,
                power: l.power,
                ct: l.ct,
                cq: l.cq,
                cp: l.cp,
                cmx: l.cmx,
                cmy: l.cmy,
                collective_deg: s.pitch.collective.to_degrees(),
                cyclic_cos_deg: s.pitch.cyclic_cos.to_degrees(),
                cyclic_sin_deg: s.pitch.cyclic_sin.to_degrees(),
                trim: TrimSummary {
                    status: s.trim_status,
                    iterations: s.trim_iterations,
                    residual: s.trim_residual,
                },
                loads: l,
                clamping: s.clamp_counts,
                inflow: run.inflow_state(i).cloned(),
            }
        })
        .collect();
    let files = ["summary.json", "disk_loading.csv", "trim_history.csv"]
        .iter()
        .map(|f| dir.join(f).display().to_string())
        .collect();
    Ok(RunSummary {
        rotors,
        flow: json!({
            "model": format!("{:?}", flow.model).to_lowercase(),
            "freestream": flow.freestream,
            "rings": flow.rings,
            "points_per_ring": flow.points_per_ring,
            "inflow_iterations": run.inflow_iterations,
        }),
        trim_updates: updates,
        files,
    })
}

fn write_outputs(run: &Standalone, summary: &RunSummary, dir: &Path) -> Result<()> {
    let model = run.model();
    let json_path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary).expect("serialisable");
    std::fs::write(&json_path, text + "\n").map_err(|e| Error::io(&json_path, e))?;
    let names: Vec<&str> = summary.rotors.iter().map(|r| r.name.as_str()).collect();
    let names = &names;
    let disk = (0..model.rotor_count()).flat_map(|i| {
        model
            .records(i)
            .expect("in range")
            .map(move |r| (names[i], r))
    });
    output::write_disk_loading_csv(&dir.join("disk_loading.csv"), disk)?;
    let trim = (0..model.rotor_count()).flat_map(|i| {
        model
            .trim_history(i)
            .expect("in range")
            .iter()
            .map(move |t| (names[i], t))
    });
    output::write_trim_history_csv(&dir.join("trim_history.csv"), trim)
}

/// A description of what a configuration will do, for `vbm check`: rotors, frames, tables.
pub fn describe(config: &Config, source: &Source) -> Result<String> {
    let model = Model::from_config(config, source, Some(1))?;
    let mut out = String::new();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let f = &rotor.frame;
        let c = &config.rotors[i];
        out.push_str(&format!(
            "rotor {i} \"{}\": centre {:?}, normal [{:.4}, {:.4}, {:.4}], x' [{:.4}, {:.4}, {:.4}], {:?}\n",
            rotor.name, c.centre, f.normal.x, f.normal.y, f.normal.z, f.x_axis.x, f.x_axis.y, f.x_axis.z, f.sense
        ));
        out.push_str(&format!(
            "  R = {} m, root {} m, {} blades, {} rpm (tip speed {:.2} m/s), mode {:?}, tip loss {:?}, trim {:?}\n",
            rotor.tip_radius(),
            rotor.blade.root_radius,
            rotor.blades,
            c.rpm,
            rotor.omega * rotor.tip_radius(),
            c.mode,
            rotor.tip_loss,
            rotor.trim.settings.mode
        ));
        for (name, path) in &c.airfoils {
            let index = c.airfoils.keys().position(|k| k == name).expect("own key");
            let a = &rotor.airfoils[index];
            let res: Vec<f64> = a.cl().curves().filter_map(|k| k.reynolds).collect();
            let machs: Vec<f64> = a.cl().curves().filter_map(|k| k.mach).collect();
            let range = |v: &[f64]| {
                if v.is_empty() {
                    "any".to_string()
                } else {
                    format!(
                        "{}..{}",
                        v.iter().cloned().fold(f64::INFINITY, f64::min),
                        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    )
                }
            };
            out.push_str(&format!(
                "  airfoil {name} ({path}): \"{}\", {} Cl curves, Re {}, Mach {}\n",
                a.name(),
                a.cl().curves().count(),
                range(&res),
                range(&machs)
            ));
        }
    }
    if let Some(flow) = &config.flow {
        out.push_str(&format!(
            "flow: {:?}, free stream {:?}, disk grid {} rings × {} points per rotor\n",
            flow.model, flow.freestream, flow.rings, flow.points_per_ring
        ));
    }
    Ok(out)
}
