//! Plain α–Cl–Cd columns, as CCBlade, pyBEMT and QBlade users carry their polars: one row
//! per angle of attack with α, Cl, Cd and optionally Cm, separated by whitespace, commas,
//! semicolons or tabs; lines starting with `#`, `!` or `%` are comments.
//!
//! Any other line that does not start with a number is a header: a header naming the
//! columns (`alpha`, `cl`, `cd`, `cm`, in any order, e.g. `Alpha(deg),Cl,Cd,Cdp,Cm`) maps them;
//! a header giving a Reynolds number (`Re = 1e6`, `Reynolds number: 500000`) starts a table
//! at that Reynolds number, so that one file may hold several. α is in degrees or radians: as
//! the column header says (`deg`, `rad`), as the caller says, or else detected from the lift
//! slope (about 2π per radian, 0.11 per degree); what was used, and why, is in the airfoil's
//! provenance.

use std::path::Path;

use crate::airfoil::{Airfoil, Curve, Provenance};
use crate::util::error::{Error, Result};

use super::text::parse_number;

/// How α is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AngleUnit {
    /// Degrees.
    Degrees,
    /// Radians.
    Radians,
}

/// What the caller knows of a columns file.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// The unit of α, if known (else stated in the file or detected).
    pub alpha: Option<AngleUnit>,
    /// The Reynolds number of a file that gives none.
    pub reynolds: Option<f64>,
}

/// Lift slope per unit of α above which α counts as radians: a real airfoil has about
/// 2π/rad = 0.11/deg, so 1 is far from both.
const RADIAN_SLOPE: f64 = 1.0;

/// The column of each coefficient in a row.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layout {
    alpha: usize,
    cl: usize,
    cd: usize,
    cm: Option<usize>,
    /// The unit the header states for α.
    unit: Option<AngleUnit>,
}

const DEFAULT_LAYOUT: Layout = Layout {
    alpha: 0,
    cl: 1,
    cd: 2,
    cm: None,
    unit: None,
};

/// One table of the file: its Reynolds number and rows (α as read, Cl, Cd, Cm) with lines.
#[derive(Default)]
struct Table {
    reynolds: Option<f64>,
    line: usize,
    rows: Vec<(usize, [f64; 4])>,
    has_cm: bool,
}

/// True if `text` looks like plain columns: every line that starts with a number holds the
/// same count (≥ 3) of numbers.
pub fn looks_like(text: &str) -> bool {
    let mut counts = data_lines(text).map(|(_, fields)| fields.len());
    match counts.next() {
        Some(first) if first >= 3 => counts.all(|c| c == first),
        _ => false,
    }
}

/// The lines that start with a number, split into fields, with their line numbers.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> + '_ {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, fields(l)))
        .filter(|(_, f)| f.first().is_some_and(|t| parse_number(t).is_some()))
}

/// The fields of a line: split at whitespace, commas, semicolons and tabs; none for a
/// comment.
fn fields(line: &str) -> Vec<&str> {
    let line = line.trim();
    if line.starts_with(['#', '!', '%']) {
        return Vec::new();
    }
    line.split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|t| !t.is_empty())
        .collect()
}

/// Reads plain columns from `text` (from `file`, named `name`).
pub fn read(text: &str, file: &Path, name: &str, options: &Options) -> Result<Airfoil> {
    let (tables, layout) = tables(text, file, options)?;
    let (unit, why) = angle_unit(&tables, &layout, options);
    let to_deg = |a: f64| match unit {
        AngleUnit::Degrees => a,
        AngleUnit::Radians => a.to_degrees(),
    };
    let has_cm = tables.iter().all(|t| t.has_cm);
    let (mut cl, mut cd, mut cm) = (Vec::new(), Vec::new(), Vec::new());
    for table in &tables {
        let alpha: Vec<f64> = table.rows.iter().map(|(_, r)| to_deg(r[0])).collect();
        if let Some(&(line, _)) = alpha
            .iter()
            .zip(&table.rows)
            .find(|(a, _)| a.abs() > 180.0 + 1e-9)
            .map(|(_, row)| row)
        {
            return Err(Error::parse(
                file,
                line,
                format!("α is beyond ±180° (read in {})", unit_name(unit)),
            ));
        }
        let reynolds = table.reynolds.or(options.reynolds);
        let curve = |k: usize| Curve {
            reynolds,
            mach: None,
            alpha_deg: alpha.clone(),
            value: table.rows.iter().map(|(_, r)| r[k]).collect(),
        };
        cl.push(curve(1));
        cd.push(curve(2));
        if has_cm {
            cm.push(curve(3));
        }
    }
    let provenance = Provenance {
        source: format!("plain columns {}", file.display()),
        notes: vec![format!("α read in {} ({why})", unit_name(unit))],
        ..Provenance::default()
    };
    Airfoil::new(name, cl, cd, cm, provenance).map_err(|e| Error::invalid(file, e))
}

fn unit_name(unit: AngleUnit) -> &'static str {
    match unit {
        AngleUnit::Degrees => "degrees",
        AngleUnit::Radians => "radians",
    }
}

/// The file's tables and column layout; every row checked.
fn tables(text: &str, file: &Path, options: &Options) -> Result<(Vec<Table>, Layout)> {
    let mut layout = DEFAULT_LAYOUT;
    let mut tables: Vec<Table> = Vec::new();
    let mut width = None;
    for (i, line) in text.lines().enumerate() {
        let (number, f) = (i + 1, fields(line));
        let Some(first) = f.first() else { continue };
        if parse_number(first).is_none() {
            if let Some(found) = header_layout(&f) {
                layout = found;
            }
            if let Some(re) = header_reynolds(line) {
                tables.push(Table {
                    reynolds: Some(re),
                    line: number,
                    ..Table::default()
                });
            }
            continue;
        }
        let needed = [layout.alpha, layout.cl, layout.cd]
            .into_iter()
            .chain(layout.cm)
            .max()
            .unwrap_or(2)
            + 1;
        if f.len() < needed {
            return Err(Error::parse(
                file,
                number,
                format!(
                    "a row needs {needed} columns (α, Cl, Cd{}), found {}",
                    if layout.cm.is_some() { ", Cm" } else { "" },
                    f.len()
                ),
            ));
        }
        if let Some(w) = width.filter(|w| *w != f.len()) {
            return Err(Error::parse(
                file,
                number,
                format!("{} columns where the rows before have {w}", f.len()),
            ));
        }
        width = Some(f.len());
        let value = |k: usize, what: &str| {
            parse_number(f[k]).ok_or_else(|| {
                Error::parse(
                    file,
                    number,
                    format!("{what} in column {} is {:?}, not a number", k + 1, f[k]),
                )
            })
        };
        let cm_column = layout
            .cm
            .or((f.len() >= 4 && layout == DEFAULT_LAYOUT).then_some(3));
        let row = [
            value(layout.alpha, "α")?,
            value(layout.cl, "Cl")?,
            value(layout.cd, "Cd")?,
            cm_column.map_or(Ok(0.0), |k| value(k, "Cm"))?,
        ];
        if row[2] < 0.0 {
            return Err(Error::parse(
                file,
                number,
                format!("Cd {} is negative", row[2]),
            ));
        }
        if tables.is_empty() {
            tables.push(Table {
                reynolds: None,
                line: number,
                ..Table::default()
            });
        }
        let table = tables.last_mut().expect("one pushed");
        if let Some(&(_, previous)) = table.rows.last() {
            if row[0] <= previous[0] {
                return Err(Error::parse(
                    file,
                    number,
                    format!(
                        "α {} does not increase (the row before has {})",
                        row[0], previous[0]
                    ),
                ));
            }
        }
        table.has_cm = cm_column.is_some();
        table.rows.push((number, row));
    }
    tables.retain(|t| !t.rows.is_empty());
    if tables.is_empty() {
        return Err(Error::parse(
            file,
            text.lines().count().max(1),
            "no rows of numbers (α, Cl, Cd) found",
        ));
    }
    if let Some(t) = tables.iter().find(|t| t.rows.len() < 2) {
        return Err(Error::parse(
            file,
            t.line,
            "a table needs at least two rows",
        ));
    }
    if options.reynolds.is_none() && tables.len() > 1 && tables.iter().any(|t| t.reynolds.is_none())
    {
        return Err(Error::parse(
            file,
            tables[0].line,
            "several tables, but not each with its Reynolds number (a header line \"Re = …\")",
        ));
    }
    Ok((tables, layout))
}

/// The layout a header line of column names gives, if it names α, Cl and Cd.
fn header_layout(fields: &[&str]) -> Option<Layout> {
    let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
    let find = |wanted: &[&str]| {
        names.iter().position(|n| {
            let stem: String = n.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
            wanted.contains(&stem.as_str())
        })
    };
    let alpha = find(&["alpha", "aoa", "a", "angle"])?;
    let unit = if names[alpha].contains("rad") {
        Some(AngleUnit::Radians)
    } else if names[alpha].contains("deg") {
        Some(AngleUnit::Degrees)
    } else {
        None
    };
    Some(Layout {
        alpha,
        cl: find(&["cl"])?,
        cd: find(&["cd"])?,
        cm: find(&["cm"]),
        unit,
    })
}

/// The Reynolds number a header line gives (`Re = 1e6`, `Re: 3.5e5`, `Reynolds number
/// 500000`), if any.
fn header_reynolds(line: &str) -> Option<f64> {
    let lower = line.to_ascii_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| c.is_whitespace() || c == '=' || c == ':' || c == ',')
        .filter(|w| !w.is_empty())
        .collect();
    let at = words
        .iter()
        .position(|w| *w == "re" || w.starts_with("reynolds"))?;
    words[at + 1..]
        .iter()
        .take(2)
        .find_map(|w| parse_number(w))
        .filter(|re| *re > 0.0)
}

/// The unit of α and why: the caller's, the header's, or detected from the lift slope (the
/// largest |ΔCl/Δα| between neighbouring rows within ±0.3 of the zero-lift region), or from
/// the range of α where the slope says nothing.
fn angle_unit(tables: &[Table], layout: &Layout, options: &Options) -> (AngleUnit, String) {
    if let Some(unit) = options.alpha {
        return (unit, "as given".into());
    }
    if let Some(unit) = layout.unit {
        return (unit, "as its column header says".into());
    }
    let rows = &tables[0].rows;
    let slope = rows
        .windows(2)
        .filter(|w| w[0].1[1].abs() < 0.3 || w[1].1[1].abs() < 0.3)
        .map(|w| ((w[1].1[1] - w[0].1[1]) / (w[1].1[0] - w[0].1[0])).abs())
        .fold(0.0, f64::max);
    if slope > 0.0 {
        let unit = if slope > RADIAN_SLOPE {
            AngleUnit::Radians
        } else {
            AngleUnit::Degrees
        };
        return (
            unit,
            format!("detected: the lift slope is {slope:.3} per unit of α"),
        );
    }
    let widest = rows.iter().map(|(_, r)| r[0].abs()).fold(0.0, f64::max);
    if widest <= std::f64::consts::PI {
        (
            AngleUnit::Radians,
            format!("detected: every |α| ≤ π, the largest {widest}"),
        )
    } else {
        (
            AngleUnit::Degrees,
            format!("detected: |α| reaches {widest}"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(text: &str, options: &Options) -> Result<Airfoil> {
        read(text, Path::new("polar.txt"), "polar", options)
    }

    #[test]
    fn degrees_and_radians_are_told_apart_by_the_lift_slope() {
        let rows = |scale: f64| {
            (-4..=8)
                .map(|a| {
                    let alpha = a as f64;
                    format!("{} {} {}\n", alpha * scale, 0.11 * alpha, 0.008)
                })
                .collect::<String>()
        };
        for (scale, unit) in [(1.0, "degrees"), (1f64.to_radians(), "radians")] {
            let foil = read_text(&rows(scale), &Options::default()).unwrap();
            let note = &foil.provenance().notes[0];
            assert!(note.contains(unit) && note.contains("detected"), "{note}");
            let c = foil.lookup_deg(4.0, 1e6, 0.0);
            assert!((c.cl - 0.44).abs() < 1e-12, "{unit}: {}", c.cl);
        }
    }

    #[test]
    fn a_header_names_the_columns_and_the_unit_and_each_reynolds_number_starts_a_table() {
        let text = "# polar of a test foil\nRe = 3e5\nAlpha(rad), Cd, Cl\n0.0, 0.01, 0.0\n0.1, 0.012, 0.6\nRe = 1e6\nAlpha(rad), Cd, Cl\n0.0, 0.008, 0.0\n0.1, 0.009, 0.65\n";
        let foil = read_text(text, &Options::default()).unwrap();
        assert!(foil.provenance().notes[0].contains("column header"));
        let at = |re: f64| foil.lookup_deg(0.1f64.to_degrees(), re, 0.0);
        assert!((at(3e5).cl - 0.6).abs() < 1e-12 && (at(3e5).cd - 0.012).abs() < 1e-12);
        assert!((at(1e6).cl - 0.65).abs() < 1e-12 && (at(1e6).cd - 0.009).abs() < 1e-12);
    }

    #[test]
    fn bad_rows_are_errors_naming_their_line() {
        let cases = [
            ("0 0 0.01\n1 0.1\n", 2, "columns"),
            ("0 0 0.01\n1 0.1 x\n", 2, "not a number"),
            ("0 0 0.01\n0 0.1 0.01\n", 2, "does not increase"),
            ("0 0 0.01\n1 0.1 -0.01\n", 2, "negative"),
            ("# nothing\n", 1, "no rows"),
        ];
        for (text, line, what) in cases {
            let e = read_text(text, &Options::default())
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("polar.txt:{line}:")) && e.contains(what),
                "{text:?}: {e}"
            );
        }
    }

    #[test]
    fn detection_tells_columns_from_c81() {
        assert!(looks_like(
            "alpha cl cd\n-2 -0.2 0.01\n0 0 0.008\n2 0.2 0.01\n"
        ));
        // A C81 table's Mach row has one value fewer than its rows.
        assert!(!looks_like(
            "NACA 0012 0303\n      0.0 0.5 0.8\n-180 0.0 0.0 0.0\n"
        ));
    }
}
