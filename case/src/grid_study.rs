//! Grid-convergence studies of the built-in solver: a case run on several grids and, per rotor,
//! the observed order of convergence, the Richardson-extrapolated loads and the grid-convergence
//! index of the finest grid (Roache's GCI, computed by the procedure of Celik et al. 2008,
//! which allows refinement ratios that are not constant).
//!
//! For the three finest grids h₁ < h₂ < h₃ with values f₁, f₂, f₃: r₂₁ = h₂/h₁, r₃₂ = h₃/h₂,
//! ε₂₁ = f₂ − f₁, ε₃₂ = f₃ − f₂, s = sign(ε₃₂/ε₂₁); the order p solves
//! p = |ln|ε₃₂/ε₂₁| + q(p)| / ln r₂₁ with q(p) = ln((r₂₁ᵖ − s)/(r₃₂ᵖ − s)); then
//! f_ext = (r₂₁ᵖ f₁ − f₂)/(r₂₁ᵖ − 1) and GCI = 1.25 |(f₁ − f₂)/f₁| / (r₂₁ᵖ − 1). Values that
//! oscillate (s < 0) are flagged and get the conservative GCI 1.25 (max − min)/|f₁|.

use std::path::{Path, PathBuf};

use serde::Serialize;
use vbm::math::Real;

use crate::case_file::{Case, FlowModel};
use crate::error::{Error, Result};
use crate::report::{LineChart, Report, Series};
use crate::runner::{run_case, RotorSummary};

/// The Richardson estimate of one quantity from its values on the three finest grids.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Richardson {
    /// Observed order p.
    pub observed_order: Real,
    /// Extrapolated value f_ext (h → 0).
    pub extrapolated: Real,
    /// Grid-convergence index of the finest grid, as a fraction of its value (for oscillating
    /// values the conservative 1.25 × their range over the three grids / |f₁|).
    pub gci_fine: Real,
    /// True if the three values converge monotonically (s > 0), false if they oscillate.
    pub monotone: bool,
}

/// Changes smaller than this, relative to the values, are round-off: nothing to extrapolate.
const ROUND_OFF: Real = 1e-12;

/// The estimate from grid sizes `h` and values `f`, finest first; `None` when the values do
/// not change beyond round-off (nothing to extrapolate) or the order cannot be found.
pub fn richardson(h: [Real; 3], f: [Real; 3]) -> Option<Richardson> {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    let (e21, e32) = (f[1] - f[0], f[2] - f[1]);
    let scale = f.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    let noise = ROUND_OFF * scale;
    if e21.abs() <= noise || e32.abs() <= noise || r21 <= 1.0 || r32 <= 1.0 {
        return None;
    }
    let s = (e32 / e21).signum();
    let ratio = (e32 / e21).abs().ln();
    let mut p = ratio.abs() / r21.ln();
    for _ in 0..200 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = (ratio + q).abs() / r21.ln();
        if !next.is_finite() {
            return None;
        }
        let done = (next - p).abs() < 1e-12 * p.max(1.0);
        p = next;
        if done {
            break;
        }
    }
    let rp = r21.powf(p);
    if !(p > 0.0 && rp > 1.0) {
        return None;
    }
    let monotone = s > 0.0;
    let range = f.iter().fold(Real::NEG_INFINITY, |m: Real, v| m.max(*v))
        - f.iter().fold(Real::INFINITY, |m: Real, v| m.min(*v));
    Some(Richardson {
        observed_order: p,
        extrapolated: (rp * f[0] - f[1]) / (rp - 1.0),
        gci_fine: if monotone {
            1.25 * ((f[0] - f[1]) / f[0]).abs() / (rp - 1.0)
        } else {
            1.25 * range / f[0].abs()
        },
        monotone,
    })
}

/// One quantity of one rotor across the grids.
#[derive(Clone, Debug, Serialize)]
pub struct Quantity {
    /// Name (as in summary.json).
    pub name: String,
    /// Value on each grid, coarsest first.
    pub values: Vec<Real>,
    /// The estimate from the three finest grids, if there is one.
    pub richardson: Option<Richardson>,
}

/// One rotor's quantities.
#[derive(Clone, Debug, Serialize)]
pub struct RotorStudy {
    /// Rotor name.
    pub name: String,
    /// Its loads and angles.
    pub quantities: Vec<Quantity>,
}

/// One grid of the study.
#[derive(Clone, Debug, Serialize)]
pub struct GridRun {
    /// Cells per radius of the grid.
    pub cells_per_radius: Real,
    /// Cell size h = R/cells_per_radius of the largest rotor \[m].
    pub h: Real,
    /// Grid cells.
    pub cells: usize,
    /// Whether the run converged.
    pub converged: bool,
    /// The run's output folder.
    pub dir: String,
}

/// A whole study: the grids and the rotors.
#[derive(Clone, Debug, Serialize)]
pub struct GridStudy {
    /// The grids, coarsest first.
    pub grids: Vec<GridRun>,
    /// Per rotor, its quantities.
    pub rotors: Vec<RotorStudy>,
    /// Files written (besides each grid's).
    pub files: Vec<String>,
}

/// How a study reads one quantity from a run's rotor summary.
type Reading = fn(&RotorSummary) -> Real;

/// The quantities a study reports, by name (as in summary.json).
const QUANTITIES: [(&str, Reading); 6] = [
    ("thrust", |r| r.thrust),
    ("torque", |r| r.torque),
    ("power", |r| r.power),
    ("ct", |r| r.ct),
    ("collective_deg", |r| r.collective_deg),
    ("inflow", |r| r.loads.inflow),
];

/// Runs `case` (a built-in solver case) on each of `cells_per_radius` (at least three distinct
/// values) into `dir/grid_<value>/`, then writes `grid_study.json` and `grid_study.png` into
/// `dir`.
pub fn run(
    case: &Case,
    cells_per_radius: &[Real],
    dir: &Path,
    report: &Report,
) -> Result<GridStudy> {
    let flow = case.flow()?;
    if flow.model != FlowModel::Cfd {
        return Err(Error::Case(
            "a grid study needs the built-in solver (\"flow\": {\"model\": \"cfd\", …}); the inflow models have no grid".into(),
        ));
    }
    let mut sizes: Vec<Real> = cells_per_radius.to_vec();
    sizes.sort_by(Real::total_cmp);
    sizes.dedup();
    if sizes.len() < 3 || sizes.iter().any(|c| !(c.is_finite() && *c > 0.0)) {
        return Err(Error::Case(format!(
            "a grid study needs at least three different positive cells-per-radius values, got {cells_per_radius:?} (e.g. --grid-study 8,12,16)"
        )));
    }
    let radius = case
        .config
        .rotors
        .iter()
        .map(|r| r.tip_radius)
        .fold(0.0, Real::max);
    let (mut grids, mut summaries) = (Vec::new(), Vec::new());
    for &cells in &sizes {
        let mut grid_case = case.clone();
        if let Some(flow) = grid_case.flow.as_mut() {
            flow.grid.cells_per_radius = cells;
        }
        let grid_dir = dir.join(format!("grid_{cells}"));
        report.note(|| {
            format!(
                "grid study: {cells} cells per radius → {}",
                grid_dir.display()
            )
        });
        let summary = run_case(&grid_case, &grid_dir, report)?;
        grids.push(GridRun {
            cells_per_radius: cells,
            h: radius / cells,
            cells: summary.run["grid_cells"].as_u64().unwrap_or(0) as usize,
            converged: summary.run["converged"].as_bool().unwrap_or(false),
            dir: grid_dir.display().to_string(),
        });
        summaries.push(summary);
    }
    let k = sizes.len();
    let h = [grids[k - 1].h, grids[k - 2].h, grids[k - 3].h];
    let rotors = summaries[0]
        .rotors
        .iter()
        .enumerate()
        .map(|(i, rotor)| RotorStudy {
            name: rotor.name.clone(),
            quantities: QUANTITIES
                .iter()
                .map(|&(name, of)| {
                    let values: Vec<Real> = summaries.iter().map(|s| of(&s.rotors[i])).collect();
                    let f = [values[k - 1], values[k - 2], values[k - 3]];
                    Quantity {
                        name: name.into(),
                        richardson: richardson(h, f),
                        values,
                    }
                })
                .collect(),
        })
        .collect();
    let mut study = GridStudy {
        grids,
        rotors,
        files: Vec::new(),
    };
    let json = dir.join("grid_study.json");
    let text = serde_json::to_string_pretty(&study).expect("serialisable");
    std::fs::write(&json, text + "\n").map_err(|e| Error::io(&json, e))?;
    study.files.push(json.display().to_string());
    if let Some(png) = plot_study(&study, dir, report)? {
        study.files.push(png.display().to_string());
    }
    Ok(study)
}

/// CT of every rotor against h, with the Richardson fit f_ext + C hᵖ through the finest grid
/// where CT converges monotonically.
fn plot_study(study: &GridStudy, dir: &Path, report: &Report) -> Result<Option<PathBuf>> {
    let h: Vec<Real> = study.grids.iter().map(|g| g.h).collect();
    let mut series = Vec::new();
    for rotor in &study.rotors {
        let ct = rotor
            .quantities
            .iter()
            .find(|q| q.name == "ct")
            .expect("CT is a listed quantity");
        series.push(Series {
            name: format!("{}: CT", rotor.name),
            points: h.iter().copied().zip(ct.values.iter().copied()).collect(),
        });
        // A fit through oscillating values would mean nothing.
        if let Some(r) = ct.richardson.filter(|r| r.monotone) {
            let (h1, f1) = (h[h.len() - 1], ct.values[ct.values.len() - 1]);
            let c = (f1 - r.extrapolated) / h1.powf(r.observed_order);
            let top = h[0];
            series.push(Series {
                name: format!(
                    "{}: Richardson, p = {:.2}, CT(h → 0) = {:.6}",
                    rotor.name, r.observed_order, r.extrapolated
                ),
                points: (0..=40)
                    .map(|j| {
                        let x = top * j as Real / 40.0;
                        (x, r.extrapolated + c * x.powf(r.observed_order))
                    })
                    .collect(),
            });
        }
    }
    let chart = LineChart {
        title: "Grid convergence",
        x_label: "cell size h [m]",
        y_label: "CT",
        series: &series,
        log_y: false,
    };
    report.line_chart(dir, "grid_study", &chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(h) = 2 + 0.3 h^1.7 on grids of non-constant ratio: the order, the limit and the GCI
    /// (1.25 × the finest grid's relative error) come out exactly.
    #[test]
    fn richardson_recovers_a_known_order_and_limit() {
        let h = [0.1, 0.15, 0.25];
        let f = h.map(|h: Real| 2.0 + 0.3 * h.powf(1.7));
        let r = richardson(h, f).unwrap();
        assert!((r.observed_order - 1.7).abs() < 1e-9, "{r:?}");
        assert!((r.extrapolated - 2.0).abs() < 1e-12, "{r:?}");
        let error = (f[0] - 2.0) / f[0];
        assert!((r.gci_fine - 1.25 * error).abs() < 1e-9, "{r:?}");
        assert!(r.monotone);
        // Oscillating values are flagged; unchanged ones have no estimate.
        let r = richardson([0.1, 0.2, 0.4], [1.0, 1.1, 0.7]).unwrap();
        assert!(!r.monotone);
        assert!((r.gci_fine - 1.25 * 0.4).abs() < 1e-12, "{r:?}");
        assert!(richardson([0.1, 0.2, 0.4], [1.0, 1.0, 1.0]).is_none());
        assert!(richardson([0.1, 0.2, 0.4], [1.0, 1.0 + 2e-16, 1.0 - 2e-16]).is_none());
    }
}
