//! Output files written from the records of the last evaluation (no physics recomputed here):
//! disk loading and trim history as CSV, one row per disk cell or trim update, with the rotor's
//! name in the first column. (The built-in solver's convergence history is the program's.)

use std::path::Path;

use crate::physics::blade_element::DiskRecord;
use crate::physics::trim::TrimRecord;
use crate::util::error::{Error, Result};

/// Header of the disk-loading CSV.
pub const DISK_LOADING_HEADER: [&str; 14] = [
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
    "pitch_deg",
];

/// Header of the trim-history CSV.
pub const TRIM_HISTORY_HEADER: [&str; 14] = [
    "rotor",
    "iteration",
    "collective_deg",
    "cyclic_cos_deg",
    "cyclic_sin_deg",
    "ct",
    "cmx",
    "cmy",
    "beta0_deg",
    "beta1c_deg",
    "beta1s_deg",
    "residual",
    "flap_residual",
    "status",
];

/// Writes disk-loading rows (rotor name, record) as CSV: r \[m], ψ, α, φ \[deg], Mach, Re, Cl,
/// Cd, loss factor, dT' and dQ' [N/m per blade], ΔS \[m²], effective pitch θ \[deg].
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
                r.pitch.to_degrees(),
            ];
            std::iter::once(rotor.to_string())
                .chain(values.iter().map(|v| v.to_string()))
                .collect()
        }),
    )
}

/// Writes trim-history rows (rotor name, record) as CSV: update, pitch after it \[deg], CT,
/// CMx, CMy before it, flapping after it \[deg], trim and flap residuals, status.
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
                t.coning_deg,
                t.flap_cos_deg,
                t.flap_sin_deg,
                t.residual,
                t.flap_residual,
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
