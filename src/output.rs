//! Output files written from the records of the last evaluation (no physics recomputed here):
//! disk loading and trim history as CSV.

use std::path::Path;

use crate::error::{Error, Result};
use crate::sources::DiskRecord;
use crate::trim::TrimRecord;

/// Writes disk-loading records as CSV: cell, r [m], psi [deg], alpha [deg], phi [deg], mach,
/// reynolds, cl, cd, loss_factor, dt [N/m], dq [N/m], area [m²].
pub fn write_disk_loading_csv<'a>(
    path: &Path,
    records: impl Iterator<Item = &'a DiskRecord>,
) -> Result<()> {
    let io = |e: csv::Error| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record([
        "cell",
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
    ])
    .map_err(io)?;
    for r in records {
        w.write_record(&[
            r.cell.to_string(),
            r.r.to_string(),
            r.psi.to_degrees().to_string(),
            r.alpha.to_degrees().to_string(),
            r.phi.to_degrees().to_string(),
            r.mach.to_string(),
            r.reynolds.to_string(),
            r.cl.to_string(),
            r.cd.to_string(),
            r.loss_factor.to_string(),
            r.dt.to_string(),
            r.dq.to_string(),
            r.area.to_string(),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes a trim history as CSV: iteration, angles [deg], coefficients, residual, status.
pub fn write_trim_history_csv(path: &Path, history: &[TrimRecord]) -> Result<()> {
    let io = |e: csv::Error| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    for record in history {
        w.serialize(record).map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}
