//! What `vbm check` prints of a case: per rotor its frame, size, speed, blade motion, blade
//! table and airfoils; the flow and, on the built-in solver, the located disks.

use vbm::math::Real;
use vbm::Model;

use crate::case_file::{Case, FlowModel};
use crate::error::Result;
use crate::flow::Coupled;
use crate::runner::model_name;

/// What `vbm check` says of a blade table's extent, and of what carries it to the root and
/// the tip where it stops short.
fn blade_extent_line(blade: &vbm::config::BladeConfig, root: Real) -> String {
    let (Some(first), Some(last)) = (blade.stations.first(), blade.stations.last()) else {
        return String::new();
    };
    let (a, b) = (first.r_over_r, last.r_over_r);
    let mut line = format!(
        "  blade: {} stations from r/R = {a} to {b}",
        blade.stations.len()
    );
    if blade.extrapolate == vbm::config::Extrapolation::Constant {
        if a > root + 1e-9 {
            line.push_str(&format!(
                "; the first station's chord, twist and airfoil held from the root (r/R = {root:.4})"
            ));
        }
        if b < 1.0 - 1e-9 {
            line.push_str("; the last station's chord, twist and airfoil held to the tip");
        }
        line.push_str(" (blade.extrapolate = \"constant\")");
    }
    line + "\n"
}

/// What `vbm check` says of a rotor's blade motion: the model and what it will solve.
fn flapping_line(f: &vbm::rotor::FlapSettings, blades: u32) -> String {
    use vbm::rotor::FlapModel;
    let degrees = |x: f64| x.to_degrees();
    let velocity = if f.velocity {
        "flap velocity in the velocity triangle"
    } else {
        "flap velocity neglected"
    };
    let delta3 = degrees(f.tan_delta3.atan());
    match f.model {
        FlapModel::Prescribed => format!(
            "  flapping prescribed: β0 {:.3}°, β1c {:.3}°, β1s {:.3}°, δ3 {delta3:.1}°, {velocity}\n",
            degrees(f.initial.coning),
            degrees(f.initial.cos),
            degrees(f.initial.sin)
        ),
        FlapModel::Hinged => format!(
            "  flapping hinged, solved for β0, β1c, β1s: e = {:.4} m, Kβ {} N·m/rad, precone {:.2}°, Iβ {:.4} kg·m², Sβ {:.4} kg·m, δ3 {delta3:.1}°, {velocity}\n",
            f.hinge_offset,
            f.spring,
            degrees(f.precone),
            f.inertia,
            f.mass_moment
        ),
        FlapModel::Gimbal => format!(
            "  flapping gimbal ({blades} blades tilt together), solved for β1c, β1s: hub spring {} N·m/rad, coning = precone {:.2}°, δ3 {delta3:.1}°, {velocity}\n",
            f.hub_spring,
            degrees(f.precone)
        ),
    }
}

/// A description of what a configuration will do, for `vbm check`: rotors, frames, tables.
pub fn describe(case: &Case) -> Result<String> {
    let (config, source) = (&case.config, &case.source);
    let model = Model::from_config(config, source, Some(1))?;
    let mut out = String::new();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let f = model.disk(i).expect("in range").frame();
        let c = &config.rotors[i];
        out.push_str(&format!(
            "rotor {i} \"{}\": centre {:?}, normal [{:.4}, {:.4}, {:.4}], x' [{:.4}, {:.4}, {:.4}], {:?}\n",
            rotor.name(), c.centre, f.normal.x, f.normal.y, f.normal.z, f.x_axis.x, f.x_axis.y, f.x_axis.z, f.sense
        ));
        out.push_str(&format!(
            "  R = {} m, root {} m, {} blades, {} rpm (tip speed {:.2} m/s), mode {:?}, tip loss {:?}, trim {:?}\n",
            rotor.tip_radius(),
            rotor.root_radius(),
            rotor.blades(),
            c.rpm,
            rotor.tip_speed(),
            c.mode,
            rotor.tip_loss(),
            rotor.trim_settings().mode
        ));
        out.push_str(&flapping_line(rotor.flap_settings(), rotor.blades()));
        if let Some(blade) = &c.blade {
            out.push_str(&blade_extent_line(
                blade,
                rotor.root_radius() / rotor.tip_radius(),
            ));
        }
        for (name, path) in &c.airfoils {
            let index = c.airfoils.keys().position(|k| k == name).expect("own key");
            let a = &rotor.airfoils()[index];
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
    if let Some(flow) = &case.flow {
        if flow.model == FlowModel::Cfd {
            let coupled = Coupled::new(model, flow)?;
            let grid = &coupled.solver().grid;
            out.push_str(&format!(
                "flow: built-in solver, free stream {:?}, grid {:?} = {} cells, h = R/{}, viscosity {:.3e} m²/s\n",
                flow.freestream,
                grid.dims(),
                grid.cell_count(),
                flow.grid.cells_per_radius,
                coupled.solver().viscosity()
            ));
            let model = coupled.model();
            for (rotor, i) in model.rotors().iter().zip(0..) {
                let disk = model.disk(i).expect("in range");
                let coverage = disk.coverage().map_or(String::new(), |c| {
                    format!(
                        ", {:.2}% of the annulus area {:.4} m²",
                        100.0 * c.area / c.annulus_area,
                        c.annulus_area
                    )
                });
                out.push_str(&format!(
                    "  rotor \"{}\": {} disk cells, disk area {:.4} m²{coverage}\n",
                    rotor.name(),
                    disk.owned_cells().len(),
                    disk.owned_cells().iter().map(|c| c.area).sum::<Real>()
                ));
            }
            for w in model.warnings() {
                out.push_str(&format!("  warning: {w}\n"));
            }
        } else {
            out.push_str(&format!(
                "flow: {}, free stream {:?}, disk grid {} rings × {} points per rotor\n",
                model_name(flow.model),
                flow.freestream,
                flow.rings,
                flow.points_per_ring
            ));
        }
    }
    Ok(out)
}
