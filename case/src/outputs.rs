//! The files every run writes from the model's records (no physics recomputed here): the disk
//! loading and trim history as CSV, the disk points as VTK, and the plots of both; on the flow
//! solver also its convergence, the flow along each rotor's axis and the field.

use std::path::{Path, PathBuf};

use vbm::math::Real;
use vbm::model::output;
use vbm::physics::DISK_RECORD_COLUMNS;
use vbm::Model;

use crate::error::{Error, Result};
use crate::flow::{ConvergenceRecord, Coupled};
use crate::report::{DiskMap, LineChart, Report, Series, TiltMarker};
use crate::vtk::{self, Field};

/// Files written, in order.
pub(crate) type Files = Vec<PathBuf>;

/// Every rotor's name.
fn names(model: &Model) -> Vec<&str> {
    model.rotors().iter().map(|r| r.name()).collect()
}

/// `disk_loading.csv` and `trim_history.csv`: every disk cell and every trim update of every
/// rotor, the rotor's name first.
fn write_tables(model: &Model, dir: &Path, files: &mut Files) -> Result<()> {
    let names = &names(model);
    let rotors = 0..model.rotor_count();
    let disk = rotors.clone().flat_map(|i| {
        let records = model.records(i).expect("in range");
        records.iter().map(move |r| (names[i], r))
    });
    let path = dir.join("disk_loading.csv");
    output::write_disk_loading_csv(&path, disk)?;
    files.push(path);
    let trim = rotors.flat_map(|i| {
        let history = model.trim_history(i).expect("in range");
        history.iter().map(move |t| (names[i], t))
    });
    let path = dir.join("trim_history.csv");
    output::write_trim_history_csv(&path, trim)?;
    files.push(path);
    Ok(())
}

/// `disk.vtk`: every rotor's disk points at their global position with their loads per unit
/// disk area, the rotor's index and every record column.
fn write_disk_vtk(model: &Model, dir: &Path, files: &mut Files) -> Result<()> {
    let (mut position, mut thrust, mut torque, mut rotor) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut columns: Vec<Vec<Real>> = vec![Vec::new(); DISK_RECORD_COLUMNS.len()];
    for i in 0..model.rotor_count() {
        let frame = model.disk(i).expect("in range").frame();
        for record in model.records(i).expect("in range") {
            let at = frame.centre + frame.radial(record.psi) * record.r;
            position.extend_from_slice(at.coords.as_slice());
            let (t, q) = per_unit_area(record);
            thrust.push(t);
            torque.push(q);
            rotor.push(i as Real);
            for (values, column) in columns.iter_mut().zip(&DISK_RECORD_COLUMNS) {
                values.push((column.value)(record));
            }
        }
    }
    let mut fields = vec![
        Field::scalar("thrust_per_area", &thrust),
        Field::scalar("torque_per_area", &torque),
        Field::scalar("rotor", &rotor),
    ];
    for (column, values) in DISK_RECORD_COLUMNS.iter().zip(&columns) {
        fields.push(Field::scalar(column.name, values));
    }
    let path = dir.join("disk.vtk");
    vtk::write_points(&path, "vbm rotor disks", &position, &fields)?;
    files.push(path);
    Ok(())
}

/// A disk point's thrust and torque per unit disk area: dT′·share/ΔS = N_b dT′/(2πr) \[Pa]
/// and dQ′·r·share/ΔS \[N/m].
fn per_unit_area(record: &vbm::physics::DiskRecord) -> (Real, Real) {
    let per_area = record.share / record.area;
    (record.dt * per_area, record.dq * record.r * per_area)
}

/// Each rotor's thrust per unit disk area over its disk; `marker` is the disk points' spacing
/// over the radius (their squares' size on the map).
fn plot_disk_maps(
    model: &Model,
    dir: &Path,
    marker: Real,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    for (i, name) in names(model).iter().enumerate() {
        let radius = model.rotors()[i].tip_radius();
        let frame = model.disk(i).expect("in range").frame();
        let points: Vec<(Real, Real, Real)> = model
            .records(i)
            .expect("in range")
            .iter()
            .map(|record| {
                let d = frame.radial(record.psi) * record.r;
                (
                    d.dot(&frame.x_axis),
                    d.dot(&frame.y_axis),
                    per_unit_area(record).0,
                )
            })
            .collect();
        let title = format!("{name}: thrust per unit disk area");
        let tilt = tilt_marker(model, i);
        let map = DiskMap {
            title: &title,
            quantity: "dT/dA [Pa]",
            points: &points,
            radius,
            marker: marker * radius,
            tilt: tilt.as_ref(),
        };
        files.extend(report.disk_map(dir, &format!("disk_loading_{name}"), &map)?);
    }
    Ok(())
}

/// The radial thrust and torque of all rotors, and the trim residual per update; `marker` as
/// for [`plot_disk_maps`] (the radial width each disk point is spread over).
fn plot_radial_and_trim(
    model: &Model,
    dir: &Path,
    marker: Real,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    let names = names(model);
    let (mut thrust, mut torque) = (Vec::new(), Vec::new());
    for (i, name) in names.iter().enumerate() {
        let width = marker * model.rotors()[i].tip_radius();
        let (t, q) = radial_distribution(model, i, width);
        let series = |points| Series {
            name: name.to_string(),
            points,
        };
        thrust.push(series(t));
        torque.push(series(q));
    }
    for (stem, title, y_label, series) in [
        (
            "radial_thrust",
            "Radial thrust distribution",
            "dT/dr [N/m]",
            &thrust,
        ),
        (
            "radial_torque",
            "Radial torque distribution",
            "dQ/dr [N]",
            &torque,
        ),
    ] {
        let chart = LineChart {
            title,
            x_label: "r/R",
            y_label,
            series,
            log_y: false,
        };
        files.extend(report.line_chart(dir, stem, &chart)?);
    }
    let residuals: Vec<Series> = names
        .iter()
        .enumerate()
        .map(|(i, name)| Series {
            name: format!("{name} residual"),
            points: model
                .trim_history(i)
                .expect("in range")
                .iter()
                .map(|t| (t.iteration as Real, t.residual))
                .collect(),
        })
        .collect();
    let trim = LineChart {
        title: "Trim convergence",
        x_label: "trim update",
        y_label: "|target − coefficients|",
        series: &residuals,
        log_y: true,
    };
    files.extend(report.line_chart(dir, "trim_convergence", &trim)?);
    Ok(())
}

/// Everything a run writes from the rotors, in this order: the tables, the disk maps,
/// `disk.vtk`, the radial and trim plots.
pub(crate) fn write_rotors(
    model: &Model,
    dir: &Path,
    marker: Real,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    write_tables(model, dir, files)?;
    plot_disk_maps(model, dir, marker, report, files)?;
    write_disk_vtk(model, dir, files)?;
    if model.rotors().iter().any(|r| r.line().is_some()) {
        let path = dir.join("blade_loads.csv");
        output::write_blade_loads_csv(&path, model)?;
        files.push(path);
        let path = dir.join("blades.vtk");
        write_blades_vtk(model, &path)?;
        files.push(path);
    }
    plot_radial_and_trim(model, dir, marker, report, files)
}

/// Writes every actuator line's elements as VTK points at `path`: where their forces act, with
/// the force per unit span along the normal and in the plane, the rotor and blade, and every
/// record column.
pub(crate) fn write_blades_vtk(model: &Model, path: &Path) -> Result<()> {
    let (mut position, mut rotor, mut blade) = (Vec::new(), Vec::new(), Vec::new());
    let mut columns: Vec<Vec<Real>> = vec![Vec::new(); DISK_RECORD_COLUMNS.len()];
    for (i, r) in model.rotors().iter().enumerate() {
        let (Some(line), Some((positions, _))) = (r.line(), model.line_elements(i)) else {
            continue;
        };
        for (e, (x, record)) in positions
            .iter()
            .zip(model.records(i).expect("in range"))
            .enumerate()
        {
            position.extend_from_slice(x.coords.as_slice());
            rotor.push(i as Real);
            blade.push((e / line.points + 1) as Real);
            for (values, column) in columns.iter_mut().zip(&DISK_RECORD_COLUMNS) {
                values.push((column.value)(record));
            }
        }
    }
    let mut fields = vec![
        Field::scalar("rotor", &rotor),
        Field::scalar("blade", &blade),
    ];
    for (column, values) in DISK_RECORD_COLUMNS.iter().zip(&columns) {
        fields.push(Field::scalar(column.name, values));
    }
    vtk::write_points(path, "vbm actuator-line elements", &position, &fields)
}

/// Points (x, y) of a curve.
type Curve = Vec<(Real, Real)>;

/// Radial distributions of rotor `index`: dT/dr [N/m] and dQ/dr \[N] against r/R, from the
/// disk records, each spread evenly over the radial width `width` \[m] of its cell or ring
/// and binned in 40 rings (so that disk cells coarser than the bins leave no gaps).
fn radial_distribution(model: &Model, index: usize, width: Real) -> (Curve, Curve) {
    let rotor = &model.rotors()[index];
    let (root, tip) = (rotor.root_radius(), rotor.tip_radius());
    let bins = 40;
    let bin = (tip - root) / bins as Real;
    let mut thrust = vec![0.0; bins];
    let mut torque = vec![0.0; bins];
    for r in model.records(index).expect("in range") {
        // A disk point carries dT′·share of thrust and dQ′·r·share of torque.
        let (t, q) = (r.dt * r.share, r.dq * r.r * r.share);
        let (lo, hi) = ((r.r - 0.5 * width).max(root), (r.r + 0.5 * width).min(tip));
        let span = (hi - lo).max(1e-12 * tip);
        for k in 0..bins {
            let (a, b) = (root + k as Real * bin, root + (k + 1) as Real * bin);
            let overlap = (b.min(hi) - a.max(lo)).max(0.0) / span;
            thrust[k] += overlap * t / bin;
            torque[k] += overlap * q / bin;
        }
    }
    let x = |k: usize| (root + (k as Real + 0.5) * bin) / tip;
    (
        (0..bins).map(|k| (x(k), thrust[k])).collect(),
        (0..bins).map(|k| (x(k), torque[k])).collect(),
    )
}

/// The tip-path plane's tilt of rotor `index` for its disk map: toward the blade's highest
/// point, ψ = atan2(β1s, β1c), tilted by √(β1c² + β1s²); none for an untilted rotor.
fn tilt_marker(model: &Model, index: usize) -> Option<TiltMarker> {
    let f = model.rotor_state(index)?.flapping;
    let tilt = f.cos.hypot(f.sin);
    if tilt < 1e-4 {
        return None;
    }
    let frame = model.disk(index)?.frame();
    let high = frame.radial(f.sin.atan2(f.cos));
    Some(TiltMarker {
        direction: (high.dot(&frame.x_axis), high.dot(&frame.y_axis)),
        label: format!(
            "tip-path plane up {:.2}° (β0 {:.2}°)",
            tilt.to_degrees(),
            f.coning.to_degrees()
        ),
    })
}

/// The flow solver's outputs: `convergence.csv`, `axis.csv`, `flow.vtk` (velocity, pressure,
/// source) and the residual plot.
pub(crate) fn write_flow(
    coupled: &Coupled,
    dir: &Path,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    let names = names(coupled.model());
    let path = dir.join("convergence.csv");
    crate::convergence::write_convergence_csv(&path, &names, coupled.history())?;
    files.push(path);
    let (velocity, pressure) = (coupled.velocity(), coupled.pressure());
    let path = dir.join("axis.csv");
    write_axis_csv(&path, coupled, &velocity, &pressure)?;
    files.push(path);
    let path = dir.join("flow.vtk");
    write_field(coupled, &path, &velocity, &pressure)?;
    files.push(path);
    let history = coupled.history();
    let curve = |name: &str, f: fn(&ConvergenceRecord) -> Real| Series {
        name: name.into(),
        points: history
            .iter()
            .map(|r| (r.iteration as Real, f(r)))
            .collect(),
    };
    let series = [
        curve("momentum", |r| r.residual.momentum),
        curve("continuity", |r| r.residual.continuity),
        curve("load change", |r| r.load_change),
    ];
    let chart = LineChart {
        title: "Flow solver convergence",
        x_label: "iteration",
        y_label: "residual",
        series: &series,
        log_y: true,
    };
    files.extend(report.line_chart(dir, "residuals", &chart)?);
    Ok(())
}

/// Writes the flow of `coupled` (velocity, pressure, source per cell) as a VTK rectilinear
/// grid at `path` (a time-accurate run's snapshot).
pub(crate) fn write_flow_field(coupled: &Coupled, path: &Path) -> Result<()> {
    write_field(coupled, path, &coupled.velocity(), &coupled.pressure())
}

fn write_field(coupled: &Coupled, path: &Path, velocity: &[Real], pressure: &[Real]) -> Result<()> {
    let source = coupled.source();
    let fields = [
        Field::vector("velocity", velocity),
        Field::scalar("pressure", pressure),
        Field::vector("source", &source),
    ];
    let title = "vbm built-in flow solver";
    vtk::write_rectilinear(path, title, &coupled.solver().grid, &fields)
}

/// Writes, per rotor, the flow along its axis through the hub: at every half cell of the core
/// grid, the distance s from the hub along n \[m], the point, the speed of the air against n
/// (−u·n, the inflow) [m/s] and the pressure \[Pa], trilinear between cell centres.
fn write_axis_csv(
    path: &Path,
    coupled: &Coupled,
    velocity: &[Real],
    pressure: &[Real],
) -> Result<()> {
    let grid = &coupled.solver().grid;
    let step = 0.5
        * grid
            .axes
            .iter()
            .flat_map(|a| (0..a.cells()).map(|i| a.width(i)))
            .fold(Real::INFINITY, Real::min);
    let mut text = String::from("rotor,s_m,x_m,y_m,z_m,inflow_m_s,pressure_pa\n");
    let model = coupled.model();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let frame = model.disk(i).expect("in range").frame();
        let at = |s: Real| {
            let x = frame.centre + frame.normal * s;
            let point = [x.x, x.y, x.z];
            let u = grid.interpolate(velocity, 3, point)?;
            let p = grid.interpolate(pressure, 1, point)?;
            let inflow = -(u[0] * frame.normal.x + u[1] * frame.normal.y + u[2] * frame.normal.z);
            Some((point, inflow, p[0]))
        };
        // From the upstream end of the grid to the downstream one.
        let first = (1..)
            .take_while(|k| at(-(*k as Real) * step).is_some())
            .count() as i64;
        for k in -first.. {
            let s = k as Real * step;
            let Some((x, inflow, p)) = at(s) else { break };
            text.push_str(&format!(
                "{},{s},{},{},{},{inflow},{p}\n",
                rotor.name(),
                x[0],
                x[1],
                x[2]
            ));
        }
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}
