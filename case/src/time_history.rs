//! Time histories (`flow.time`) on the inflow models and on the built-in solver: the march
//! from the steady trimmed state through the case's steps and events, `time_history.csv` (the
//! start and every step) and its plots.

use std::path::Path;

use vbm::math::Real;
use vbm::rotor::Pitch;
use vbm::standalone::Standalone;
use vbm::Model;

use crate::flow::Coupled;

use crate::case_file::{TimeConfig, TimeEvent};
use crate::error::Result;
use crate::outputs::Files;
use crate::report::{LineChart, Report, Series};

/// Columns of `time_history.csv` per rotor, after `t_s`.
const HISTORY_COLUMNS: [&str; 22] = [
    "thrust",
    "torque",
    "ct",
    "cq",
    "collective_deg",
    "beta0_deg",
    "beta1c_deg",
    "beta1s_deg",
    "lambda0",
    "lambda1c",
    "lambda1s",
    "omega_x_rad_s",
    "omega_y_rad_s",
    "omega_z_rad_s",
    "mx",
    "my",
    "aero_mx",
    "aero_my",
    "hub_thrust",
    "rpm",
    "power",
    "shaft_torque",
];

/// A run that marches in time: an inflow model's or the built-in solver's.
pub(crate) trait Marching {
    /// The rotors.
    fn model(&self) -> &Model;
    /// Time marched so far \[s].
    fn time(&self) -> Real;
    /// One step of `dt` \[s].
    fn advance(&mut self, dt: Real) -> Result<()>;
    /// Rotor `i`'s inflow ratios λ0, λ1c, λ1s (on the solver: its mean inflow over ΩR, no
    /// harmonics).
    fn inflow_ratios(&self, i: usize) -> [Real; 3];
    /// Sets rotor `i`'s pitch.
    fn set_rotor_pitch(&mut self, i: usize, pitch: Pitch) -> Result<()>;
    /// Sets rotor `i`'s hub angular velocity [rad/s].
    fn set_rotor_rates(&mut self, i: usize, rates: [Real; 3]) -> Result<()>;
    /// Sets the free stream [m/s].
    fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()>;
}

impl Marching for Standalone {
    fn model(&self) -> &Model {
        Standalone::model(self)
    }
    fn time(&self) -> Real {
        Standalone::time(self)
    }
    fn advance(&mut self, dt: Real) -> Result<()> {
        Ok(Standalone::advance(self, dt)?)
    }
    fn inflow_ratios(&self, i: usize) -> [Real; 3] {
        let s = self.inflow_state(i).expect("in range");
        [s.lambda0, s.lambda1c, s.lambda1s]
    }
    fn set_rotor_pitch(&mut self, i: usize, pitch: Pitch) -> Result<()> {
        Ok(Standalone::set_rotor_pitch(self, i, pitch)?)
    }
    fn set_rotor_rates(&mut self, i: usize, rates: [Real; 3]) -> Result<()> {
        Ok(Standalone::set_rotor_rates(self, i, rates)?)
    }
    fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()> {
        Ok(Standalone::set_freestream(self, freestream)?)
    }
}

impl Marching for Coupled {
    fn model(&self) -> &Model {
        Coupled::model(self)
    }
    fn time(&self) -> Real {
        Coupled::time(self)
    }
    fn advance(&mut self, dt: Real) -> Result<()> {
        Coupled::time_step(self, dt).map(|_| ())
    }
    fn inflow_ratios(&self, i: usize) -> [Real; 3] {
        let model = Coupled::model(self);
        let tip_speed =
            model.rotor_state(i).expect("in range").speed * model.rotors()[i].tip_radius();
        let inflow = model.rotor_loads(i).expect("in range").inflow;
        [inflow / tip_speed, 0.0, 0.0]
    }
    fn set_rotor_pitch(&mut self, i: usize, pitch: Pitch) -> Result<()> {
        Ok(self.model_mut().set_rotor_pitch(i, pitch)?)
    }
    fn set_rotor_rates(&mut self, i: usize, rates: [Real; 3]) -> Result<()> {
        Ok(self.model_mut().set_rotor_rates(i, rates)?)
    }
    fn set_freestream(&mut self, freestream: [Real; 3]) -> Result<()> {
        Coupled::set_freestream(self, freestream)
    }
}

/// A time history in progress: its rows so far (the start, then one per step), the steps
/// taken and the events applied.
pub(crate) struct TimeMarch {
    pub rows: Vec<Vec<Real>>,
    pub step: usize,
    pub events_applied: usize,
}

impl TimeMarch {
    /// A march from `run`'s steady state.
    pub fn start(run: &impl Marching) -> Self {
        TimeMarch {
            rows: vec![row(run)],
            step: 0,
            events_applied: 0,
        }
    }

    /// Rotor `i`'s thrust \[N] averaged over the steps of the history's last revolution of
    /// `model` (at its current speed); `None` before a whole revolution has been marched.
    pub fn last_revolution_thrust(&self, model: &Model, i: usize) -> Option<Real> {
        let period = std::f64::consts::TAU / model.rotor_state(i)?.speed;
        let end = self.rows.last()?[0];
        let start = self.rows.get(1)?[0];
        if end - start < period * (1.0 - 1e-9) {
            return None;
        }
        let column = 1 + i * HISTORY_COLUMNS.len();
        let last: Vec<Real> = (self.rows[1..].iter())
            .filter(|r| r[0] > end - period * (1.0 - 1e-9))
            .map(|r| r[column])
            .collect();
        Some(last.iter().sum::<Real>() / last.len() as Real)
    }

    /// True once every step of `time` is taken.
    pub fn done(&self, time: &TimeConfig) -> bool {
        self.step >= time.steps
    }

    /// The next step of `time`, the events due at its start applied first.
    pub fn step(&mut self, run: &mut impl Marching, time: &TimeConfig) -> Result<()> {
        let mut events: Vec<&TimeEvent> = time.events.iter().collect();
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        let start = self.step as Real * time.dt;
        while let Some(event) = events
            .get(self.events_applied)
            .filter(|e| e.t <= start + 1e-9 * time.dt)
        {
            apply(run, event)?;
            self.events_applied += 1;
        }
        run.advance(time.dt)?;
        self.rows.push(row(run));
        self.step += 1;
        Ok(())
    }

    /// Writes `time_history.csv` (the start and every step so far), the plot of CT and λ0 of
    /// each rotor against t relative to the start and, with computed flapping, the plot of
    /// β0, β1c, β1s.
    pub fn write(
        &self,
        run: &impl Marching,
        dir: &Path,
        report: &Report,
        files: &mut Files,
    ) -> Result<()> {
        let names: Vec<String> = run
            .model()
            .rotors()
            .iter()
            .map(|r| r.name().to_string())
            .collect();
        let path = dir.join("time_history.csv");
        write_csv(&path, &names, &line_columns(run.model()), &self.rows)?;
        files.push(path);
        plot_blade_over_azimuth(run.model(), &self.rows, dir, report, files)?;
        let rotors = run.model().rotors();
        let flapping: Vec<usize> = (0..names.len())
            .filter(|&i| rotors[i].flap_settings().is_computed())
            .collect();
        let driven: Vec<usize> = (0..names.len())
            .filter(|&i| rotors[i].drive().is_some())
            .collect();
        plot(&self.rows, &names, [&flapping, &driven], dir, report, files)
    }
}

/// One row of the history: t, then per rotor the [`HISTORY_COLUMNS`].
fn row(run: &impl Marching) -> Vec<Real> {
    let mut values = vec![run.time()];
    for i in 0..run.model().rotor_count() {
        let state = run.model().rotor_state(i).expect("in range");
        let [lambda0, lambda1c, lambda1s] = run.inflow_ratios(i);
        let (l, f, w) = (&state.loads, &state.loads.flapping, &state.rates.hub);
        values.extend([
            l.thrust,
            l.torque,
            l.ct,
            l.cq,
            state.pitch.collective.to_degrees(),
            f.coning_deg,
            f.cos_deg,
            f.sin_deg,
            lambda0,
            lambda1c,
            lambda1s,
            w.x,
            w.y,
            w.z,
            l.mx,
            l.my,
            l.aero_mx,
            l.aero_my,
            l.hub_thrust,
            state.speed * 60.0 / std::f64::consts::TAU,
            l.power,
            state.shaft_torque,
        ]);
    }
    for i in lines(run.model()) {
        let model = run.model();
        let psi = model
            .records(i)
            .expect("in range")
            .first()
            .map_or(0.0, |r| r.psi);
        values.push(psi.to_degrees().rem_euclid(360.0));
        let blades = model.line_elements(i).expect("a line").1;
        for k in 0..model.rotors()[i].blades() as usize {
            let b = blades.get(k).copied().unwrap_or_default();
            values.extend([b.thrust, b.flap_moment, b.lag_moment]);
        }
    }
    values
}

/// The actuator-line rotors of `model`.
fn lines(model: &Model) -> impl Iterator<Item = usize> + '_ {
    (0..model.rotor_count()).filter(|&i| model.rotors()[i].line().is_some())
}

/// The columns after every rotor's [`HISTORY_COLUMNS`]: per actuator line, blade 1's azimuth
/// at the middle of the step and each blade's root thrust, flap and lag moments.
fn line_columns(model: &Model) -> Vec<String> {
    let mut columns = Vec::new();
    for i in lines(model) {
        let rotor = &model.rotors()[i];
        let name = rotor.name();
        columns.push(format!("azimuth_deg_{name}"));
        for k in 1..=rotor.blades() {
            for load in ["thrust", "flap_moment", "lag_moment"] {
                columns.push(format!("blade{k}_{load}_{name}"));
            }
        }
    }
    columns
}

/// Per actuator line, blade 1's root thrust and flap moment over the last revolution of the
/// history against its azimuth, each over its mean (`blade_azimuth_<rotor>` plot).
fn plot_blade_over_azimuth(
    model: &Model,
    rows: &[Vec<Real>],
    dir: &Path,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    let columns = line_columns(model);
    let first = 1 + model.rotor_count() * HISTORY_COLUMNS.len();
    let Some(end) = rows.last().map(|r| r[0]) else {
        return Ok(());
    };
    for i in lines(model) {
        let name = model.rotors()[i].name();
        let at = |c: String| first + columns.iter().position(|n| *n == c).expect("a column");
        let psi = at(format!("azimuth_deg_{name}"));
        let period = std::f64::consts::TAU / model.rotor_state(i).expect("in range").speed;
        // The last revolution, after the start row.
        let last: Vec<&Vec<Real>> = rows[1..].iter().filter(|r| r[0] > end - period).collect();
        let mut series = Vec::new();
        for (load, label) in [
            ("thrust", "root thrust"),
            ("flap_moment", "root flap moment"),
        ] {
            let c = at(format!("blade1_{load}_{name}"));
            let mean = last.iter().map(|r| r[c]).sum::<Real>() / last.len().max(1) as Real;
            let mut points: Vec<(Real, Real)> = last
                .iter()
                .map(|r| (r[psi], if mean != 0.0 { r[c] / mean } else { r[c] }))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series {
                name: format!("{name}: blade 1 {label} / its mean ({mean:.4e})"),
                points,
            });
        }
        let title = format!("{name}: blade 1 over the last revolution");
        let chart = LineChart {
            title: &title,
            x_label: "azimuth ψ [deg]",
            y_label: "load / its revolution mean",
            series: &series,
            log_y: false,
        };
        files.extend(report.line_chart(dir, &format!("blade_azimuth_{name}"), &chart)?);
    }
    Ok(())
}

/// An event's free stream, and its collective and body rates on every rotor.
fn apply(run: &mut impl Marching, event: &TimeEvent) -> Result<()> {
    if let Some(freestream) = event.freestream {
        run.set_freestream(freestream)?;
    }
    for i in 0..run.model().rotor_count() {
        if let Some(collective) = event.collective_deg {
            let pitch = run.model().rotor_state(i).expect("in range").pitch;
            let collective = collective.to_radians();
            run.set_rotor_pitch(
                i,
                Pitch {
                    collective,
                    ..pitch
                },
            )?;
        }
        if let Some(rates) = event.rates {
            run.set_rotor_rates(i, rates)?;
        }
    }
    Ok(())
}

fn write_csv(path: &Path, names: &[String], more: &[String], rows: &[Vec<Real>]) -> Result<()> {
    let mut text = String::from("t_s");
    for name in names {
        for column in HISTORY_COLUMNS {
            text.push_str(&format!(",{column}_{name}"));
        }
    }
    for column in more {
        text.push_str(&format!(",{column}"));
    }
    for values in rows {
        let line: Vec<String> = values.iter().map(|v| v.to_string()).collect();
        text.push('\n');
        text.push_str(&line.join(","));
    }
    text.push('\n');
    vbm::util::files::write_text(path, &text).map_err(Into::into)
}

/// The plots of the history: CT and λ0 of each rotor relative to the start, the flapping of
/// the rotors `flapping` and the speed, collective and power of the rotors `driven` (none: no
/// such plot).
fn plot(
    rows: &[Vec<Real>],
    names: &[String],
    [flapping, driven]: [&[usize]; 2],
    dir: &Path,
    report: &Report,
    files: &mut Files,
) -> Result<()> {
    // Column `name` of rotor `i` against t, times `scale`.
    let column = |i: usize, name: &str, scale: Real| -> Vec<(Real, Real)> {
        let c = 1
            + i * HISTORY_COLUMNS.len()
            + HISTORY_COLUMNS
                .iter()
                .position(|n| *n == name)
                .expect("a history column");
        rows.iter().map(|v| (v[0], scale * v[c])).collect()
    };
    // Relative to the start where the start is not zero.
    let relative = |i: usize, name: &str, label: &str| -> Series {
        let start = column(i, name, 1.0)[0].1;
        let (scale, label) = if start != 0.0 {
            (1.0 / start, format!("{}: {label} / {label}(0)", names[i]))
        } else {
            (1.0, format!("{}: {label}", names[i]))
        };
        Series {
            name: label,
            points: column(i, name, scale),
        }
    };
    let mut series = Vec::new();
    for i in 0..names.len() {
        series.push(relative(i, "ct", "CT"));
        series.push(relative(i, "lambda0", "λ0"));
    }
    let chart = LineChart {
        title: "Time history",
        x_label: "t [s]",
        y_label: "relative to the steady start",
        series: &series,
        log_y: false,
    };
    files.extend(report.line_chart(dir, "time_history", &chart)?);
    if !driven.is_empty() {
        let mut series = Vec::new();
        for &i in driven {
            series.push(relative(i, "rpm", "Ω"));
            series.push(relative(i, "power", "P"));
            series.push(relative(i, "collective_deg", "θ0"));
        }
        let chart = LineChart {
            title: "Rotor speed, power and collective",
            x_label: "t [s]",
            y_label: "relative to the steady start",
            series: &series,
            log_y: false,
        };
        files.extend(report.line_chart(dir, "time_drive", &chart)?);
    }
    if flapping.is_empty() {
        return Ok(());
    }
    let mut series = Vec::new();
    for &i in flapping {
        for (name, label) in [
            ("beta0_deg", "β0"),
            ("beta1c_deg", "β1c"),
            ("beta1s_deg", "β1s"),
        ] {
            series.push(Series {
                name: format!("{}: {label}", names[i]),
                points: column(i, name, 1.0),
            });
        }
    }
    let chart = LineChart {
        title: "Flapping",
        x_label: "t [s]",
        y_label: "angle [deg]",
        series: &series,
        log_y: false,
    };
    files.extend(report.line_chart(dir, "time_flapping", &chart)?);
    Ok(())
}
