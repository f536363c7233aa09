//! Output files written from the records of the last evaluation (no physics recomputed here):
//! disk loading and trim history as CSV, one row per disk cell or trim update, with the rotor's
//! name in the first column, each file written whole or not at all. (The built-in solver's
//! convergence history is the program's.)

use std::path::Path;

use crate::physics::record::{DiskRecord, RecordColumn, DISK_RECORD_COLUMNS};
use crate::physics::trim::TrimRecord;
use crate::util::error::Result;
use crate::util::files::write_atomically;

/// Header of the trim-history CSV.
pub const TRIM_HISTORY_HEADER: [&str; 15] = [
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
    "rpm",
    "residual",
    "flap_residual",
    "status",
];

/// The disk-loading CSV's header: `rotor`, then the record columns that the CSV holds.
pub fn disk_loading_header() -> Vec<&'static str> {
    std::iter::once("rotor")
        .chain(csv_columns().map(|c| c.name))
        .collect()
}

fn csv_columns() -> impl Iterator<Item = &'static RecordColumn> {
    DISK_RECORD_COLUMNS.iter().filter(|c| c.in_csv)
}

/// Writes disk-loading rows (rotor name, record) as CSV, one column per
/// [`DISK_RECORD_COLUMNS`] entry that the CSV holds.
pub fn write_disk_loading_csv<'a>(
    path: &Path,
    rows: impl IntoIterator<Item = (&'a str, &'a DiskRecord)>,
) -> Result<()> {
    write_csv(
        path,
        &disk_loading_header(),
        rows.into_iter().map(|(rotor, r)| {
            std::iter::once(rotor.to_string())
                .chain(csv_columns().map(|c| (c.value)(r).to_string()))
                .collect()
        }),
    )
}

/// The blade-loads CSV's header: `rotor`, `blade`, `element`, the element's position \[m],
/// then the record columns that the disk-loading CSV holds.
pub fn blade_loads_header() -> Vec<&'static str> {
    ["rotor", "blade", "element", "x_m", "y_m", "z_m"]
        .into_iter()
        .chain(csv_columns().map(|c| c.name))
        .collect()
}

/// Writes every actuator line's elements of `model`'s last evaluation as CSV (the
/// [`blade_loads_header`]): blade by blade (from 1), root to tip, where each element's force
/// acts and its blade-element record.
pub fn write_blade_loads_csv(path: &Path, model: &crate::Model) -> Result<()> {
    let mut rows = Vec::new();
    for (i, rotor) in model.rotors().iter().enumerate() {
        let (Some(line), Some((positions, _))) = (rotor.line(), model.line_elements(i)) else {
            continue;
        };
        let records = model.records(i).expect("in range");
        for (e, (x, r)) in positions.iter().zip(records).enumerate() {
            let head = [
                rotor.name().to_string(),
                (e / line.points + 1).to_string(),
                (e % line.points + 1).to_string(),
                x.x.to_string(),
                x.y.to_string(),
                x.z.to_string(),
            ];
            let values = csv_columns().map(|c| (c.value)(r).to_string());
            rows.push(head.into_iter().chain(values).collect());
        }
    }
    write_csv(path, &blade_loads_header(), rows.into_iter())
}

/// Writes trim-history rows (rotor name, record) as CSV: update, pitch after it \[deg], CT,
/// CMx, CMy before it, flapping after it \[deg], rotor speed after it [rev/min], trim and flap
/// residuals, status.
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
                t.rpm,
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

/// Writes a CSV file whole or not at all ([`write_atomically`]).
fn write_csv(path: &Path, header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> Result<()> {
    write_atomically(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(&row)?;
        }
        csv.flush()
    })
}
