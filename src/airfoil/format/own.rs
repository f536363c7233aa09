//! vbm's own airfoil file: one JSON file per airfoil, holding every (Re, Mach) table and
//! where the data came from.
//!
//! ```json
//! {
//!   "format": "vbm-airfoil",
//!   "version": 1,
//!   "name": "NACA 0012",
//!   "provenance": {"source": "XFOIL 6.99", "generator": "airfoils/generate.sh",
//!                  "settings": {"ncrit": 9, "panels": 200}, "post_stall": {...}, "notes": []},
//!   "tables": [
//!     {"reynolds": 1000000.0, "mach": 0.3,
//!      "origin": {"files": ["xfoil/naca0012/re1e6_m0.3_up.pol"],
//!                 "data_alpha_deg": [-18.5, 17.0], "dropped_alpha_deg": [17.5]},
//!      "cl": [[-180.0, 0.0], [-178.0, 0.069], ...],
//!      "cd": [[-180.0, 0.05], ...],
//!      "cm": [[-180.0, 0.0], ...]}
//!   ]
//! }
//! ```
//!
//! Each coefficient is a list of `[alpha_deg, value]` rows with strictly increasing α; a table
//! may omit any coefficient (Cl, Cd and Cm may have different α grids and (Re, Mach) sets).
//! `reynolds` and `mach` may be omitted (for all tables of a coefficient) when the data does not
//! depend on them. Numbers are written in shortest round-trip form, so writing and reading
//! back gives the identical tables.

use std::collections::BTreeSet;
use std::path::Path;

use serde::{Deserialize, Deserializer};

use crate::airfoil::{Airfoil, Curve, Provenance, TableOrigin};
use crate::util::error::{Error, Result};
use crate::util::json_line::{line_of, Step};

const FORMAT_TAG: &str = "vbm-airfoil";
const VERSION: u32 = 1;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    format: String,
    version: u32,
    name: String,
    #[serde(default)]
    provenance: Provenance,
    tables: Vec<TableIn>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableIn {
    #[serde(default)]
    reynolds: Option<f64>,
    #[serde(default)]
    mach: Option<f64>,
    #[serde(default)]
    origin: Option<TableOrigin>,
    #[serde(default)]
    cl: Option<Rows>,
    #[serde(default)]
    cd: Option<Rows>,
    #[serde(default)]
    cm: Option<Rows>,
}

/// `[[alpha_deg, value], ...]`.
struct Rows {
    alpha_deg: Vec<f64>,
    value: Vec<f64>,
}

impl<'de> Deserialize<'de> for Rows {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let pairs = Vec::<[f64; 2]>::deserialize(deserializer)?;
        Ok(Rows {
            alpha_deg: pairs.iter().map(|p| p[0]).collect(),
            value: pairs.iter().map(|p| p[1]).collect(),
        })
    }
}

impl Rows {
    /// Checks α: within [−180, 180] and strictly increasing; the error gives the row index.
    fn check(&self) -> std::result::Result<(), (usize, String)> {
        for (j, &alpha) in self.alpha_deg.iter().enumerate() {
            if !(-180.0..=180.0).contains(&alpha) {
                return Err((j, format!("alpha {alpha} deg is outside [-180, 180]")));
            }
            if j > 0 && alpha <= self.alpha_deg[j - 1] {
                return Err((
                    j,
                    format!(
                        "alpha {alpha} deg does not increase (previous row has {} deg); \
                         rows must be sorted by strictly increasing alpha",
                        self.alpha_deg[j - 1]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Reads an airfoil from the text of a vbm airfoil file; `file` names it in errors.
pub fn read(text: &str, file: &Path) -> Result<Airfoil> {
    let parsed: FileIn = serde_json::from_str(text).map_err(|e| json_error(file, &e))?;
    if parsed.format != FORMAT_TAG {
        return Err(Error::parse(
            file,
            1,
            format!(
                "\"format\" is \"{}\", expected \"{FORMAT_TAG}\"",
                parsed.format
            ),
        ));
    }
    if parsed.version != VERSION {
        return Err(Error::invalid(
            file,
            format!(
                "vbm airfoil format version {} is not supported (this vbm reads version {VERSION})",
                parsed.version
            ),
        ));
    }
    let mut provenance = parsed.provenance;
    let [mut cl, mut cd, mut cm] = [Vec::new(), Vec::new(), Vec::new()];
    for (i, table) in parsed.tables.into_iter().enumerate() {
        if table.cl.is_none() && table.cd.is_none() && table.cm.is_none() {
            return Err(Error::invalid(
                file,
                format!("tables[{i}] has none of \"cl\", \"cd\", \"cm\""),
            ));
        }
        for (label, rows) in [("cl", &table.cl), ("cd", &table.cd), ("cm", &table.cm)] {
            if let Some(Err((row, message))) = rows.as_ref().map(Rows::check) {
                let path = [
                    Step::Key("tables"),
                    Step::Index(i),
                    Step::Key(label),
                    Step::Index(row),
                ];
                let line = line_of(text, &path).unwrap_or(1);
                return Err(Error::parse(
                    file,
                    line,
                    format!("tables[{i}].{label}[{row}]: {message}"),
                ));
            }
        }
        let curve = |rows: Rows| Curve {
            reynolds: table.reynolds,
            mach: table.mach,
            alpha_deg: rows.alpha_deg,
            value: rows.value,
        };
        cl.extend(table.cl.map(curve));
        cd.extend(table.cd.map(curve));
        cm.extend(table.cm.map(curve));
        if let Some(mut origin) = table.origin {
            origin.reynolds = table.reynolds;
            origin.mach = table.mach;
            provenance.tables.push(origin);
        }
    }
    Airfoil::new(parsed.name, cl, cd, cm, provenance).map_err(|e| Error::invalid(file, e))
}

/// Turns a serde_json error into a parse error at its line, without repeating the position.
pub(crate) fn json_error(file: &Path, e: &serde_json::Error) -> Error {
    let full = e.to_string();
    let message = match full.rfind(" at line ") {
        Some(cut) => format!("{} (column {})", &full[..cut], e.column()),
        None => full,
    };
    Error::parse(file, e.line().max(1), message)
}

/// Writes an airfoil in vbm's own format: one row per line, shortest round-trip numbers.
pub fn write(airfoil: &Airfoil) -> String {
    let number = |x: f64| serde_json::to_string(&x).expect("finite numbers serialise");
    let mut out = String::new();
    out.push_str("{\n");
    out.push_str(&format!(
        "  \"format\": \"{FORMAT_TAG}\",\n  \"version\": {VERSION},\n"
    ));
    out.push_str(&format!(
        "  \"name\": {},\n",
        serde_json::to_string(airfoil.name()).expect("strings serialise")
    ));
    let provenance = serde_json::to_string_pretty(airfoil.provenance()).expect("serialisable");
    out.push_str(&format!(
        "  \"provenance\": {},\n",
        provenance.replace('\n', "\n  ")
    ));
    out.push_str("  \"tables\": [");

    let coefficients = [
        ("cl", Some(airfoil.cl())),
        ("cd", Some(airfoil.cd())),
        ("cm", airfoil.cm()),
    ];
    let key = |re: Option<f64>, m: Option<f64>| (re.map(f64::to_bits), m.map(f64::to_bits));
    let mut points = BTreeSet::new();
    let mut ordered = Vec::new();
    for (_, table) in coefficients.iter() {
        for curve in table.iter().flat_map(|t| t.curves()) {
            if points.insert(key(curve.reynolds, curve.mach)) {
                ordered.push((curve.reynolds, curve.mach));
            }
        }
    }
    ordered.sort_by(|a, b| {
        (a.0.unwrap_or(0.0), a.1.unwrap_or(0.0))
            .partial_cmp(&(b.0.unwrap_or(0.0), b.1.unwrap_or(0.0)))
            .expect("finite")
    });

    for (t, &(reynolds, mach)) in ordered.iter().enumerate() {
        out.push_str(if t == 0 { "\n    {" } else { ",\n    {" });
        let mut fields = Vec::new();
        if let Some(re) = reynolds {
            fields.push(format!("\"reynolds\": {}", number(re)));
        }
        if let Some(m) = mach {
            fields.push(format!("\"mach\": {}", number(m)));
        }
        let origin = airfoil
            .provenance()
            .tables
            .iter()
            .find(|o| key(o.reynolds, o.mach) == key(reynolds, mach));
        if let Some(origin) = origin {
            fields.push(format!(
                "\"origin\": {}",
                serde_json::to_string(origin).expect("serialisable")
            ));
        }
        for (label, table) in coefficients.iter() {
            let Some(curve) = table.and_then(|t| t.curve_at(reynolds, mach)) else {
                continue;
            };
            let rows: Vec<String> = curve
                .alpha_deg
                .iter()
                .zip(curve.value)
                .map(|(&a, &v)| format!("        [{}, {}]", number(a), number(v)))
                .collect();
            fields.push(format!("\"{label}\": [\n{}\n      ]", rows.join(",\n")));
        }
        out.push_str("\n      ");
        out.push_str(&fields.join(",\n      "));
        out.push_str("\n    }");
    }
    out.push_str("\n  ]\n}\n");
    out
}
