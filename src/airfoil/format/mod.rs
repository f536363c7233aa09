//! Airfoil file formats: readers for vbm's own JSON, C81, XFOIL polars, the commercial VBM's
//! `.dat`, OpenFOAM lookup profiles and plain α–Cl–Cd columns; writers for vbm's own format
//! and C81.

pub mod c81;
pub mod columns;
pub mod fluent_dat;
pub mod openfoam;
pub mod own;
mod text;
pub mod xfoil;

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::airfoil::Airfoil;
use crate::util::error::{Error, Result};

/// A supported airfoil file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// vbm's own JSON (`.json`).
    Vbm,
    /// C81 (`.c81`).
    C81,
    /// XFOIL polar save file (`.pol`).
    Xfoil,
    /// The commercial VBM's `.dat`.
    FluentDat,
    /// OpenFOAM `lookupProfile` data.
    OpenFoam,
    /// Plain α–Cl–Cd(–Cm) columns.
    Columns,
}

impl Format {
    /// Every format, for messages.
    pub const ALL: [Format; 6] = [
        Format::Vbm,
        Format::C81,
        Format::Xfoil,
        Format::FluentDat,
        Format::OpenFoam,
        Format::Columns,
    ];

    /// The format's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Vbm => "vbm",
            Format::C81 => "c81",
            Format::Xfoil => "xfoil",
            Format::FluentDat => "dat",
            Format::OpenFoam => "openfoam",
            Format::Columns => "columns",
        }
    }

    /// Guesses the format of a text from its content.
    pub fn detect(text: &str) -> Format {
        let trimmed = text.trim_start();
        if trimmed.starts_with('{') {
            return Format::Vbm;
        }
        if text.contains("Calculated polar for")
            || (text.contains("alpha") && text.contains("CL") && text.contains("------"))
        {
            return Format::Xfoil;
        }
        if trimmed.starts_with('(') || trimmed.starts_with("//") || text.contains("lookup") {
            return Format::OpenFoam;
        }
        let mut lines = text.lines().filter(|l| !l.trim().is_empty()).skip(1);
        let count = lines
            .next()
            .map(|l| l.split_whitespace().next().unwrap_or(""));
        let label = lines.next().map(|l| l.trim().to_ascii_lowercase());
        if count.is_some_and(|c| c.parse::<usize>().is_ok())
            && label
                .is_some_and(|l| l.starts_with("cl") || l.starts_with("cd") || l.starts_with("cm"))
        {
            return Format::FluentDat;
        }
        if columns::looks_like(text) {
            return Format::Columns;
        }
        Format::C81
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
                format!(
                    "unknown airfoil format {s:?}; expected one of {}",
                    names.join(", ")
                )
            })
    }
}

/// Reads an airfoil file, detecting its format from the content unless `format` is given.
pub fn load(path: &Path, format: Option<Format>) -> Result<Airfoil> {
    load_with(path, format, &columns::Options::default())
}

/// [`load`] with what the caller knows of a plain-columns file (α's unit, the Reynolds
/// number).
pub fn load_with(
    path: &Path,
    format: Option<Format>,
    options: &columns::Options,
) -> Result<Airfoil> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let format = format.unwrap_or_else(|| Format::detect(&text));
    parse_with(&text, path, format, options)
}

/// Parses the text of an airfoil file in `format`; `path` names it in errors.
pub fn parse(text: &str, path: &Path, format: Format) -> Result<Airfoil> {
    parse_with(text, path, format, &columns::Options::default())
}

/// [`parse`] with what the caller knows of a plain-columns file.
pub fn parse_with(
    text: &str,
    path: &Path,
    format: Format,
    options: &columns::Options,
) -> Result<Airfoil> {
    let stem = || {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    match format {
        Format::Columns => columns::read(text, path, &stem(), options),
        Format::Vbm => own::read(text, path),
        Format::C81 => c81::read(text, path),
        Format::FluentDat => fluent_dat::read(text, path),
        Format::OpenFoam => openfoam::read(text, path, &stem()),
        Format::Xfoil => {
            let polar = xfoil::read_polar(text, path)?;
            let assembly = xfoil::Assembly {
                name: None,
                sweep: None,
                drop_supersonic: false,
                post_stall: None,
                provenance: Default::default(),
            };
            Ok(xfoil::assemble(&[(path.to_path_buf(), polar)], &assembly)?.0)
        }
    }
}

/// Writes an airfoil file in `format` (vbm or C81).
pub fn save(
    airfoil: &Airfoil,
    path: &Path,
    format: Format,
    c81_options: &c81::WriteOptions,
) -> Result<()> {
    let text = match format {
        Format::Vbm => own::write(airfoil),
        Format::C81 => c81::write(airfoil, c81_options).map_err(|e| Error::invalid(path, e))?,
        other => {
            return Err(Error::invalid(
                path,
                format!("vbm writes the vbm and c81 formats, not {other}"),
            ))
        }
    };
    crate::util::files::write_text(path, &text)
}
