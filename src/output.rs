//! Output files written from the records of the last evaluation (no physics recomputed here):
//! disk loading and trim history as CSV, one row per disk cell or trim update, with the rotor's
//! name in the first column.

use std::path::Path;

use crate::error::{Error, Result};
use crate::flow::ConvergenceRecord;
use crate::sources::DiskRecord;
use crate::trim::TrimRecord;

/// Header of the disk-loading CSV.
pub const DISK_LOADING_HEADER: [&str; 13] = [
    "rotor",
    "r",
    "psi_deg",
    "alpha_deg",
    "phi_deg",
    "mach",
    "reynolds",
    "cl",
    "cd",
    "loss_factor",
    "dt",
    "dq",
    "area",
];

/// Header of the trim-history CSV.
pub const TRIM_HISTORY_HEADER: [&str; 10] = [
    "rotor",
    "iteration",
    "collective_deg",
    "cyclic_cos_deg",
    "cyclic_sin_deg",
    "ct",
    "cmx",
    "cmy",
    "residual",
    "status",
];

/// Writes disk-loading rows (rotor name, record) as CSV: r [m], ψ, α, φ [deg], Mach, Re, Cl,
/// Cd, loss factor, dT' and dQ' [N/m per blade], ΔS [m²].
pub fn write_disk_loading_csv<'a>(
    path: &Path,
    rows: impl IntoIterator<Item = (&'a str, &'a DiskRecord)>,
) -> Result<()> {
    write_csv(
        path,
        &DISK_LOADING_HEADER,
        rows.into_iter().map(|(rotor, r)| {
            let values = [
                r.r,
                r.psi.to_degrees(),
                r.alpha.to_degrees(),
                r.phi.to_degrees(),
                r.mach,
                r.reynolds,
                r.cl,
                r.cd,
                r.loss_factor,
                r.dt,
                r.dq,
                r.area,
            ];
            std::iter::once(rotor.to_string())
                .chain(values.iter().map(|v| v.to_string()))
                .collect()
        }),
    )
}

/// Writes trim-history rows (rotor name, record) as CSV: update, angles [deg], coefficients,
/// residual, status.
pub fn write_trim_history_csv<'a>(
    path: &Path,
    rows: impl IntoIterator<Item = (&'a str, &'a TrimRecord)>,
) -> Result<()> {
    write_csv(
        path,
        &TRIM_HISTORY_HEADER,
        rows.into_iter().map(|(rotor, t)| {
            let status = serde_json::to_value(t.status).expect("serialisable");
            let values = [
                t.collective_deg,
                t.cyclic_cos_deg,
                t.cyclic_sin_deg,
                t.ct,
                t.cmx,
                t.cmy,
                t.residual,
            ];
            std::iter::once(rotor.to_string())
                .chain(std::iter::once(t.iteration.to_string()))
                .chain(values.iter().map(|v| v.to_string()))
                .chain(std::iter::once(
                    status.as_str().unwrap_or_default().to_string(),
                ))
                .collect()
        }),
    )
}

/// Writes the flow solver's convergence history: iteration, residuals, pressure iterations,
/// load change, then thrust [N], CT, torque [N·m] and mean inflow u·n [m/s] of each rotor
/// (columns named after it).
pub fn write_convergence_csv(
    path: &Path,
    rotors: &[&str],
    history: &[ConvergenceRecord],
) -> Result<()> {
    let mut header: Vec<String> = [
        "iteration",
        "momentum_residual",
        "continuity_residual",
        "pressure_iterations",
        "load_change",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for name in rotors {
        header.extend(["thrust", "ct", "torque", "inflow"].map(|q| format!("{q}_{name}")));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(
        path,
        &header,
        history.iter().map(|r| {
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
            row
        }),
    )
}

fn write_csv(path: &Path, header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> Result<()> {
    let io = |e: csv::Error| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record(header).map_err(io)?;
    for row in rows {
        w.write_record(&row).map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}
