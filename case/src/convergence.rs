//! The built-in solver's convergence history as CSV (`convergence.csv`).

use std::path::Path;

use crate::error::{Error, Result};
use crate::flow::ConvergenceRecord;

/// Writes the flow solver's convergence history: iteration, residuals, pressure iterations,
/// load change, then thrust [N], CT, torque [N·m] and mean inflow −u·n [m/s] of each rotor
/// (columns named after it).
pub fn write_convergence_csv(
    path: &Path,
    rotors: &[&str],
    history: &[ConvergenceRecord],
) -> Result<()> {
    let io = |e: csv::Error| Error::io(path, std::io::Error::other(e.to_string()));
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    let mut header: Vec<String> = [
        "iteration",
        "momentum_residual",
        "continuity_residual",
        "pressure_iterations",
        "load_change",
    ]
    .map(String::from)
    .to_vec();
    for name in rotors {
        header.extend(["thrust", "ct", "torque", "inflow"].map(|q| format!("{q}_{name}")));
    }
    w.write_record(&header).map_err(io)?;
    for r in history {
        let mut row = vec![
            r.iteration.to_string(),
            r.residual.momentum.to_string(),
            r.residual.continuity.to_string(),
            r.residual.pressure_iterations.to_string(),
            r.load_change.to_string(),
        ];
        for k in 0..r.thrust.len() {
            row.extend([r.thrust[k], r.ct[k], r.torque[k], r.inflow[k]].map(|v| v.to_string()));
        }
        w.write_record(&row).map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}
