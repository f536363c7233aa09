//! XFOIL polar save files (`PACC` output), and assembling many polars into one airfoil.
//!
//! The header is found by content, not by line position: the `Mach = … Re = … Ncrit = …` line
//! (Re printed as mantissa and exponent, "1.000 e 6"), the column-name line (alpha, CL, CD,
//! …; 6.99 prints more columns than older versions, and `Cpmin` when CINC is on) and the dashed
//! separator below it; the data rows follow. Rows come in sweep order; they are sorted by α.

use std::path::{Path, PathBuf};

use serde_json::json;

use crate::airfoil::post_stall::{self, PostStall};
use crate::airfoil::{Airfoil, Curve, Provenance, TableOrigin};
use crate::util::error::{Error, Result};

use super::text::{parse_number, Lines};

/// One XFOIL polar: a sweep in α at fixed Reynolds and Mach number.
#[derive(Clone, Debug, PartialEq)]
pub struct XfoilPolar {
    /// Airfoil name from "Calculated polar for:".
    pub name: String,
    /// XFOIL version string, if printed.
    pub version: Option<String>,
    /// Reynolds number; `None` for an inviscid polar (Re = 0).
    pub reynolds: Option<f64>,
    /// Mach number.
    pub mach: f64,
    /// Transition criterion Ncrit (top; XFOIL 6.99 prints top and bottom).
    pub ncrit: Option<f64>,
    /// Rows sorted by α.
    pub rows: Vec<PolarRow>,
}

/// One converged point of a polar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarRow {
    /// Angle of attack \[deg].
    pub alpha_deg: f64,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
    /// Quarter-chord moment coefficient.
    pub cm: f64,
    /// Minimum surface pressure coefficient, if the polar has the `Cpmin` column.
    pub cp_min: Option<f64>,
    /// Line of the file it came from.
    pub line: usize,
}

/// Reads an XFOIL polar file's text; `file` names it in errors.
pub fn read_polar(text: &str, file: &Path) -> Result<XfoilPolar> {
    let mut lines = Lines::new(text, file);
    let mut name = String::new();
    let mut version = None;
    let mut conditions = None;
    let columns = loop {
        let Some((line_no, line)) = lines.next_nonblank() else {
            return Err(Error::parse(
                file,
                text.lines().count().max(1),
                "no column header (a line naming alpha, CL and CD) was found; is this an XFOIL polar (PACC) file?",
            ));
        };
        if let Some(rest) = line.split("Calculated polar for:").nth(1) {
            name = rest.trim().to_string();
        } else if line.contains("XFOIL") && line.contains("Version") {
            version = line.split("Version").nth(1).map(|v| v.trim().to_string());
        } else if line.contains("Mach =") && line.contains("Re =") {
            conditions = Some(parse_conditions(line).ok_or_else(|| {
                Error::parse(
                    file,
                    line_no,
                    "cannot read Mach, Re and Ncrit from this line",
                )
            })?);
        } else {
            let names: Vec<&str> = line.split_whitespace().collect();
            if ["alpha", "CL", "CD"].iter().all(|n| names.contains(n)) {
                let (sep_no, separator) =
                    lines.next_line("the dashed line under the column names")?;
                if !separator.trim().starts_with("---")
                    || separator.trim().contains(|c| c != '-' && c != ' ')
                {
                    return Err(Error::parse(
                        file,
                        sep_no,
                        "expected the dashed separator line under the column names",
                    ));
                }
                break (line_no, names);
            }
        }
    };
    let (header_line, names) = columns;
    let Some((mach, reynolds, ncrit)) = conditions else {
        return Err(Error::parse(
            file,
            header_line,
            "the \"Mach = ... Re = ...\" line was not found above the column names",
        ));
    };
    let mut rows = read_rows(&mut lines, &names, header_line, file)?;
    rows.sort_by(|a, b| a.alpha_deg.partial_cmp(&b.alpha_deg).expect("finite"));
    let mut polar = XfoilPolar {
        name,
        version,
        reynolds,
        mach,
        ncrit,
        rows: Vec::with_capacity(rows.len()),
    };
    merge_rows(&mut polar.rows, rows, file)?;
    Ok(polar)
}

/// The rows of a polar after its column header (`names`, on `header_line`): alpha, CL, CD,
/// CM and, if there, Cpmin of each.
fn read_rows(
    lines: &mut Lines,
    names: &[&str],
    header_line: usize,
    file: &Path,
) -> Result<Vec<PolarRow>> {
    let column = |n: &str| names.iter().position(|c| *c == n);
    let (i_alpha, i_cl, i_cd) = (
        column("alpha").unwrap(),
        column("CL").unwrap(),
        column("CD").unwrap(),
    );
    let i_cm = column("CM").ok_or_else(|| Error::parse(file, header_line, "no CM column"))?;
    let i_cp_min = column("Cpmin");

    let mut rows: Vec<PolarRow> = Vec::new();
    while let Some((line_no, line)) = lines.next_nonblank() {
        let values: Vec<f64> = line
            .split_whitespace()
            .map(parse_number)
            .collect::<Option<_>>()
            .ok_or_else(|| {
                Error::parse(file, line_no, format!("{line:?} is not a row of numbers"))
            })?;
        if values.len() != names.len() {
            return Err(Error::parse(
                file,
                line_no,
                format!(
                    "expected {} numbers (one per column), found {}",
                    names.len(),
                    values.len()
                ),
            ));
        }
        rows.push(PolarRow {
            alpha_deg: values[i_alpha],
            cl: values[i_cl],
            cd: values[i_cd],
            cm: values[i_cm],
            cp_min: i_cp_min.map(|i| values[i]),
            line: line_no,
        });
    }
    Ok(rows)
}

/// Merges sorted `rows` into sorted `into`; a repeated α must repeat the same numbers.
fn merge_rows(into: &mut Vec<PolarRow>, rows: Vec<PolarRow>, file: &Path) -> Result<()> {
    into.extend(rows);
    into.sort_by(|a, b| a.alpha_deg.partial_cmp(&b.alpha_deg).expect("finite"));
    let mut merged: Vec<PolarRow> = Vec::with_capacity(into.len());
    for row in into.drain(..) {
        match merged.last() {
            Some(last) if last.alpha_deg == row.alpha_deg => {
                if (last.cl, last.cd, last.cm) != (row.cl, row.cd, row.cm) {
                    return Err(Error::parse(
                        file,
                        row.line,
                        format!(
                            "alpha {} deg appears twice with different coefficients (also on line {}); keep one",
                            row.alpha_deg, last.line
                        ),
                    ));
                }
            }
            _ => merged.push(row),
        }
    }
    *into = merged;
    Ok(())
}

/// Reads "Mach =   0.300     Re =     1.000 e 6     Ncrit =   9.000  9.000".
fn parse_conditions(line: &str) -> Option<(f64, Option<f64>, Option<f64>)> {
    let after = |key: &str| line.split(key).nth(1);
    let mach = parse_number(after("Mach =")?.split_whitespace().next()?)?;
    let re_text = after("Re =")?;
    let re_text = re_text.split("Ncrit").next()?.replace(' ', "");
    let reynolds = parse_number(&re_text)?;
    let ncrit = after("Ncrit =")
        .and_then(|t| t.split_whitespace().next())
        .and_then(parse_number);
    Some((mach, (reynolds > 0.0).then_some(reynolds), ncrit))
}

/// Sonic pressure coefficient Cp* at free-stream Mach `mach` (air, γ = 1.4): where the local
/// flow reaches Mach 1. Below it XFOIL's Karman–Tsien compressibility correction does not hold.
pub fn sonic_cp(mach: f64) -> f64 {
    const GAMMA: f64 = 1.4;
    if mach <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let m2 = mach * mach;
    let ratio = (2.0 + (GAMMA - 1.0) * m2) / (GAMMA + 1.0);
    2.0 / (GAMMA * m2) * (ratio.powf(GAMMA / (GAMMA - 1.0)) - 1.0)
}

/// How to assemble XFOIL polars into an airfoil.
#[derive(Clone, Debug)]
pub struct Assembly {
    /// Airfoil name (default: the name in the first polar).
    pub name: Option<String>,
    /// The α sweep that was requested, (from, to, step) \[deg], to report what did not converge.
    pub sweep: Option<(f64, f64, f64)>,
    /// Drop points whose minimum Cp is below the sonic Cp (needs the Cpmin column).
    pub drop_supersonic: bool,
    /// Post-stall model to extend each polar to ±180° (`None`: keep the XFOIL range only).
    pub post_stall: Option<PostStall>,
    /// Provenance to record (source and settings are completed from the polars).
    pub provenance: Provenance,
}

/// What assembling dropped, per (Re, Mach) table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AssemblyReport {
    /// (Re, Mach, requested angles that XFOIL did not converge \[deg]).
    pub not_converged: Vec<(Option<f64>, f64, Vec<f64>)>,
    /// (Re, Mach, converged angles dropped as locally supersonic \[deg]).
    pub supersonic: Vec<(Option<f64>, f64, Vec<f64>)>,
    /// (Re, Mach) tables left out because fewer than 2 usable points remained.
    pub empty_tables: Vec<(Option<f64>, f64)>,
}

/// Merges polars of one airfoil (any number per (Re, Mach), e.g. an upward and a downward
/// sweep), drops what the assembly says, extends post-stall, and builds the airfoil.
pub fn assemble(
    polars: &[(PathBuf, XfoilPolar)],
    assembly: &Assembly,
) -> Result<(Airfoil, AssemblyReport)> {
    let Some((first_file, first)) = polars.first() else {
        return Err(Error::invalid(
            Path::new("<polars>"),
            "no polar files given",
        ));
    };
    let groups = group_polars(polars)?;
    let mut report = AssemblyReport::default();
    let mut provenance = assembly.provenance.clone();
    let [mut cl, mut cd, mut cm] = [Vec::new(), Vec::new(), Vec::new()];
    for PolarGroup {
        reynolds,
        mach,
        files,
        mut rows,
    } in groups
    {
        let mut origin = drop_unusable(assembly, (reynolds, mach, &files), &mut rows, &mut report);
        if rows.len() < 2 {
            report.empty_tables.push((reynolds, mach));
            continue;
        }
        origin.data_alpha_deg = Some([rows[0].alpha_deg, rows[rows.len() - 1].alpha_deg]);
        let alpha: Vec<f64> = rows.iter().map(|r| r.alpha_deg).collect();
        let curve = |value: Vec<f64>| Curve {
            reynolds,
            mach: Some(mach),
            alpha_deg: alpha.clone(),
            value,
        };
        cl.push(curve(rows.iter().map(|r| r.cl).collect()));
        cd.push(curve(rows.iter().map(|r| r.cd).collect()));
        cm.push(curve(rows.iter().map(|r| r.cm).collect()));
        provenance.tables.push(origin);
    }

    if cl.is_empty() {
        return Err(Error::invalid(
            first_file,
            "no table has 2 or more usable points",
        ));
    }
    describe(&mut provenance, assembly, first, &report);
    let name = assembly.name.clone().unwrap_or_else(|| first.name.clone());
    let mut airfoil =
        Airfoil::new(name, cl, cd, cm, provenance).map_err(|e| Error::invalid(first_file, e))?;
    if let Some(model) = &assembly.post_stall {
        airfoil = post_stall::extend(&airfoil, model);
    }
    Ok((airfoil, report))
}

/// The polars grouped by (Re, Mach) in order of first appearance, each group's rows merged.
fn group_polars(polars: &[(PathBuf, XfoilPolar)]) -> Result<Vec<PolarGroup>> {
    let mut groups: Vec<PolarGroup> = Vec::new();
    for (file, polar) in polars {
        let index = match groups
            .iter()
            .position(|g| g.reynolds == polar.reynolds && g.mach == polar.mach)
        {
            Some(i) => i,
            None => {
                groups.push(PolarGroup {
                    reynolds: polar.reynolds,
                    mach: polar.mach,
                    files: Vec::new(),
                    rows: Vec::new(),
                });
                groups.len() - 1
            }
        };
        groups[index].files.push(file.clone());
        merge_rows(&mut groups[index].rows, polar.rows.clone(), file)?;
    }

    Ok(groups)
}

/// Drops from one group's `rows` (at Re, Mach, from `files`) the requested angles XFOIL did
/// not converge and, if the assembly asks, the locally supersonic points; reports them and
/// returns the table's origin.
fn drop_unusable(
    assembly: &Assembly,
    (reynolds, mach, files): (Option<f64>, f64, &[PathBuf]),
    rows: &mut Vec<PolarRow>,
    report: &mut AssemblyReport,
) -> TableOrigin {
    let mut origin = TableOrigin {
        reynolds,
        mach: Some(mach),
        files: files.iter().map(|f| f.display().to_string()).collect(),
        ..TableOrigin::default()
    };
    if let Some((from, to, step)) = assembly.sweep {
        let missing = requested_angles(from, to, step)
            .filter(|a| !rows.iter().any(|r| (r.alpha_deg - a).abs() < 1e-6))
            .collect::<Vec<_>>();
        if !missing.is_empty() {
            report.not_converged.push((reynolds, mach, missing.clone()));
        }
        origin.dropped_alpha_deg = missing;
    }
    if assembly.drop_supersonic {
        let cp_star = sonic_cp(mach);
        let supersonic: Vec<f64> = rows
            .iter()
            .filter(|r| r.cp_min.is_some_and(|cp| cp < cp_star))
            .map(|r| r.alpha_deg)
            .collect();
        if !supersonic.is_empty() {
            rows.retain(|r| !r.cp_min.is_some_and(|cp| cp < cp_star));
            report.supersonic.push((reynolds, mach, supersonic.clone()));
            origin.dropped_alpha_deg.extend(supersonic);
            origin
                .dropped_alpha_deg
                .sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        }
    }
    origin
}

/// The provenance's notes and settings from the assembly, the first polar and the report.
fn describe(
    provenance: &mut Provenance,
    assembly: &Assembly,
    first: &XfoilPolar,
    report: &AssemblyReport,
) {
    for (reynolds, mach) in &report.empty_tables {
        provenance.notes.push(format!(
            "no table at Re = {}, Mach = {mach}: fewer than 2 usable points",
            reynolds.map_or("inviscid".to_string(), |r| format!("{r:e}"))
        ));
    }
    if provenance.source.is_empty() {
        provenance.source = match &first.version {
            Some(v) => format!("XFOIL {v}"),
            None => "XFOIL".to_string(),
        };
    }
    if let Some(ncrit) = first.ncrit {
        provenance
            .settings
            .entry("ncrit".into())
            .or_insert(json!(ncrit));
    }
    if assembly.drop_supersonic {
        provenance.notes.push(
            "points with Cpmin below the sonic Cp (locally supersonic flow, beyond XFOIL's Karman-Tsien correction) were dropped"
                .into(),
        );
    }
}

/// The polars of one (Re, Mach) point, merged.
struct PolarGroup {
    reynolds: Option<f64>,
    mach: f64,
    files: Vec<PathBuf>,
    rows: Vec<PolarRow>,
}

fn requested_angles(from: f64, to: f64, step: f64) -> impl Iterator<Item = f64> {
    let (lo, hi) = (from.min(to), from.max(to));
    let step = step.abs().max(1e-9);
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    (0..=n).map(move |k| lo + k as f64 * step)
}
