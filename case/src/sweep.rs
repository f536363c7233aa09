//! Sweeps: one case run over a range of one of its values — the rotor speed, the collective,
//! the free-stream speed (a propeller's advance speed, a turbine's wind) or any key of the case
//! file — with one table (`sweep.csv`) and one plot (`sweep.png`) of every rotor's loads and
//! coefficients against it. Points run in parallel, one thread each; their own output folders
//! are kept only on request.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde_json::Value;
use vbm::math::Real;

use crate::case_file::Case;
use crate::error::{Error, Result};
use crate::report::{LineChart, Report, Series};
use crate::runner::{run_case, RunSummary};

/// What a sweep varies and over which values.
#[derive(Clone, Debug, PartialEq)]
pub struct Over {
    /// The key, as given: `rpm`, `collective`, `speed`, or a path into the case file such as
    /// `rotors[0].pitch.cyclic_sin_deg` or `flow.freestream[0]`.
    pub key: String,
    /// The values, in order.
    pub values: Vec<Real>,
}

impl Over {
    /// Parses `KEY=FROM:TO:STEP` (TO included where the steps land on it).
    pub fn parse(text: &str) -> std::result::Result<Over, String> {
        let (key, range) = text
            .split_once('=')
            .ok_or_else(|| format!("{text:?}: give KEY=FROM:TO:STEP, e.g. rpm=1000:3000:250"))?;
        let numbers: Vec<Real> = range
            .split(':')
            .map(|v| v.trim().parse::<Real>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| format!("{range:?}: {e}; give FROM:TO:STEP"))?;
        let [from, to, step] = numbers[..] else {
            return Err(format!("{range:?}: give FROM:TO:STEP (three numbers)"));
        };
        if !(step.is_finite() && step != 0.0 && from.is_finite() && to.is_finite())
            || (to - from) / step < 0.0
        {
            return Err(format!(
                "{range:?}: the step must be finite, non-zero and lead from {from} to {to}"
            ));
        }
        let count = ((to - from) / step + 1e-9).floor() as usize + 1;
        if count > MAX_POINTS {
            return Err(format!(
                "{count} points; a sweep takes at most {MAX_POINTS}"
            ));
        }
        let values = (0..count).map(|k| from + k as Real * step).collect();
        Ok(Over {
            key: key.trim().to_string(),
            values,
        })
    }
}

/// Most points of one sweep.
const MAX_POINTS: usize = 1000;

/// One point of a sweep: the value and what the run gave.
pub struct Point {
    /// The swept value.
    pub value: Real,
    /// The run's summary.
    pub summary: RunSummary,
}

/// The columns of `sweep.csv` per rotor, by name, and how each is read (NaN where a rotor has
/// none: J and η of a rotor that is not a propeller, λ of one that is not a turbine).
type Reading = fn(&crate::runner::RotorSummary) -> Real;
const COLUMNS: [(&str, Reading); 13] = [
    ("thrust_N", |r| r.thrust),
    ("torque_Nm", |r| r.torque),
    ("power_W", |r| r.power),
    ("ct", |r| r.ct),
    ("cp", |r| r.cp),
    ("collective_deg", |r| r.collective_deg),
    ("rpm", |r| r.rpm),
    ("propeller_ct", |r| {
        r.loads.propeller.map_or(Real::NAN, |p| p.ct)
    }),
    ("propeller_cp", |r| {
        r.loads.propeller.map_or(Real::NAN, |p| p.cp)
    }),
    ("advance_ratio", |r| {
        r.loads
            .propeller
            .and_then(|p| p.advance_ratio)
            .unwrap_or(Real::NAN)
    }),
    ("efficiency", |r| {
        r.loads
            .propeller
            .and_then(|p| p.efficiency)
            .unwrap_or(Real::NAN)
    }),
    ("tip_speed_ratio", |r| {
        r.loads.turbine.map_or(Real::NAN, |t| t.tip_speed_ratio)
    }),
    ("turbine_cp", |r| {
        r.loads.turbine.map_or(Real::NAN, |t| t.cp)
    }),
];

/// Runs the case file `path` at every value of `over` into `dir` (`sweep.csv`, `sweep.png`;
/// with `keep_points` also each point's outputs in `dir/point_<k>/`).
pub fn run(
    path: &Path,
    over: &Over,
    dir: &Path,
    keep_points: bool,
    report: &Report,
) -> Result<Vec<Point>> {
    let (text, source) = vbm::config::Source::read(path)?;
    let base: Value =
        serde_json::from_str(&text).map_err(|e| Error::Case(format!("{}: {e}", path.display())))?;
    let cases: Vec<Case> = over
        .values
        .iter()
        .map(|&value| {
            let mut point = base.clone();
            set(&mut point, &over.key, value)?;
            // One thread per point: the points run side by side.
            point["threads"] = Value::from(1);
            Case::parse(&point.to_string(), source.clone())
                .map_err(|e| Error::Case(format!("{} = {value}: {e}", over.key)))
        })
        .collect::<Result<_>>()?;
    let scratch = dir.join("points");
    let quiet = Report {
        plotter: if keep_points { report.plotter } else { None },
        progress: None,
        interrupt: report.interrupt,
    };
    let summaries: Vec<RunSummary> = cases
        .par_iter()
        .enumerate()
        .map(|(k, case)| run_case(case, &scratch.join(format!("point_{k}")), &quiet))
        .collect::<Result<_>>()?;
    if !keep_points {
        let _ = std::fs::remove_dir_all(&scratch);
    }
    let points: Vec<Point> = over
        .values
        .iter()
        .zip(summaries)
        .map(|(&value, summary)| Point { value, summary })
        .collect();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    write_table(&points, &over.key, &dir.join("sweep.csv"))?;
    plot(&points, &over.key, dir, report)?;
    Ok(points)
}

/// Sets `key` of the case `case` to `value`: `rpm` and `collective` on every rotor (its trim
/// switched off, which would move them), `speed`
/// as the free stream's magnitude (its direction kept, or against the first rotor's normal if
/// it is zero), or a path of object keys and `[index]` steps.
fn set(case: &mut Value, key: &str, value: Real) -> Result<()> {
    let rotors = || case["rotors"].as_array().map_or(0, Vec::len);
    match key {
        // A swept rotor speed or collective is held: the trim that would move it is off.
        "rpm" => (0..rotors()).for_each(|i| {
            case["rotors"][i]["rpm"] = value.into();
            case["rotors"][i]["trim"]["mode"] = "none".into();
        }),
        "collective" => (0..rotors()).for_each(|i| {
            case["rotors"][i]["pitch"]["collective_deg"] = value.into();
            case["rotors"][i]["trim"]["mode"] = "none".into();
        }),
        "speed" => {
            let current: Vec<Real> = (0..3)
                .map(|k| case["flow"]["freestream"][k].as_f64().unwrap_or(0.0))
                .collect();
            let size = current.iter().map(|c| c * c).sum::<Real>().sqrt();
            let direction: Vec<Real> = if size > 0.0 {
                current.iter().map(|c| c / size).collect()
            } else {
                let normal = &case["rotors"][0]["normal"];
                (0..3)
                    .map(|k| -normal[k].as_f64().unwrap_or(if k == 2 { 1.0 } else { 0.0 }))
                    .collect()
            };
            case["flow"]["freestream"] = direction.iter().map(|d| d * value).collect();
        }
        path => *slot(case, path)? = value.into(),
    }
    Ok(())
}

/// The value at `path` (`a.b[2].c`) in `case`; its objects and arrays must exist up to the
/// last step, which may be a new key.
fn slot<'a>(case: &'a mut Value, path: &str) -> Result<&'a mut Value> {
    let unknown = || {
        Error::Case(format!(
            "--over {path}: no such key in the case (give rpm, collective, speed, or a path such as rotors[0].pitch.collective_deg)"
        ))
    };
    let mut at = case;
    for part in path.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            at = at
                .as_object_mut()
                .ok_or_else(unknown)?
                .entry(name)
                .or_insert(Value::Null);
        }
        for index in indices.split('[').skip(1) {
            let k: usize = index.trim_end_matches(']').parse().map_err(|_| unknown())?;
            at = at
                .as_array_mut()
                .and_then(|a| a.get_mut(k))
                .ok_or_else(unknown)?;
        }
    }
    Ok(at)
}

/// `sweep.csv`: the swept value, then per rotor its columns (`<rotor>:<column>`).
fn write_table(points: &[Point], key: &str, path: &Path) -> Result<()> {
    let names: Vec<String> = points[0]
        .summary
        .rotors
        .iter()
        .map(|r| r.name.clone())
        .collect();
    let mut text = std::iter::once(key.to_string())
        .chain(
            names
                .iter()
                .flat_map(|n| COLUMNS.iter().map(move |(c, _)| format!("{n}:{c}"))),
        )
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for p in points {
        let row = std::iter::once(p.value).chain(
            p.summary
                .rotors
                .iter()
                .flat_map(|r| COLUMNS.iter().map(move |(_, of)| of(r))),
        );
        let cells: Vec<String> = row
            .map(|v| {
                if v.is_finite() {
                    v.to_string()
                } else {
                    String::new()
                }
            })
            .collect();
        text += &cells.join(",");
        text.push('\n');
    }
    Ok(vbm::util::files::write_text(path, &text)?)
}

/// `sweep.png`: every rotor's CT and CP against the swept value (and η for a propeller,
/// CP on the wind for a turbine).
fn plot(points: &[Point], key: &str, dir: &Path, report: &Report) -> Result<Option<PathBuf>> {
    let mut series = Vec::new();
    for (i, rotor) in points[0].summary.rotors.iter().enumerate() {
        for (column, of) in COLUMNS {
            let wanted = matches!(column, "ct" | "cp" | "efficiency" | "turbine_cp");
            let curve: Vec<(Real, Real)> = points
                .iter()
                .map(|p| (p.value, of(&p.summary.rotors[i])))
                .filter(|(_, y)| y.is_finite())
                .collect();
            if wanted && !curve.is_empty() {
                series.push(Series {
                    name: format!("{}: {column}", rotor.name),
                    points: curve,
                });
            }
        }
    }
    let title = format!("sweep over {key}");
    let chart = LineChart {
        title: &title,
        x_label: key,
        y_label: "coefficient",
        series: &series,
        log_y: false,
    };
    report.line_chart(dir, "sweep", &chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_keys_parse_and_bad_ones_say_why() {
        let o = Over::parse("rpm=1000:2000:250").unwrap();
        assert_eq!(o.values, vec![1000.0, 1250.0, 1500.0, 1750.0, 2000.0]);
        assert_eq!(
            Over::parse("speed=10:0:-5").unwrap().values,
            vec![10.0, 5.0, 0.0]
        );
        for bad in ["rpm", "rpm=1:2", "rpm=1:2:0", "rpm=2:1:1", "rpm=a:2:1"] {
            assert!(Over::parse(bad).is_err(), "{bad}");
        }
        let mut case = serde_json::json!({"rotors": [{"rpm": 1, "pitch": {}}],
            "flow": {"freestream": [0.0, 0.0, -3.0]}});
        set(&mut case, "speed", 5.0).unwrap();
        assert_eq!(
            case["flow"]["freestream"],
            serde_json::json!([0.0, 0.0, -5.0])
        );
        set(&mut case, "rotors[0].pitch.cyclic_sin_deg", 2.0).unwrap();
        assert_eq!(case["rotors"][0]["pitch"]["cyclic_sin_deg"], 2.0);
        let e = set(&mut case, "rotors[3].rpm", 2.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("rotors[3].rpm"), "{e}");
    }
}
