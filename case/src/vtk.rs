//! ParaView output in the legacy VTK format: the built-in solver's field as a rectilinear grid
//! (binary, big-endian, cell data) and the rotor disks as polydata points (ASCII, point data).

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::flow::Grid;
use vbm::math::Real;

/// A named cell or point field: 1 (scalar) or 3 (vector) values per item.
pub struct Field<'a> {
    /// Field name.
    pub name: &'a str,
    /// Values per point or cell (1 or 3).
    pub components: usize,
    /// The values, interleaved.
    pub values: &'a [Real],
}

impl<'a> Field<'a> {
    /// One value per point or cell.
    pub fn scalar(name: &'a str, values: &'a [Real]) -> Self {
        Field {
            name,
            components: 1,
            values,
        }
    }

    /// Three interleaved values per point or cell.
    pub fn vector(name: &'a str, values: &'a [Real]) -> Self {
        Field {
            name,
            components: 3,
            values,
        }
    }
}

fn binary_block(out: &mut Vec<u8>, values: impl Iterator<Item = Real>) {
    for v in values {
        out.extend_from_slice(&(v as f32).to_be_bytes());
    }
    out.push(b'\n');
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    file.write_all(bytes).map_err(|e| Error::io(path, e))
}

fn field_header(field: &Field) -> String {
    if field.components == 3 {
        format!("VECTORS {} float\n", field.name)
    } else {
        format!("SCALARS {} float 1\nLOOKUP_TABLE default\n", field.name)
    }
}

/// Writes the grid with per-cell `fields` (cell order i + nx (j + ny k)).
pub fn write_rectilinear(path: &Path, title: &str, grid: &Grid, fields: &[Field]) -> Result<()> {
    let dims = grid.dims();
    let n = grid.cell_count();
    let mut out = Vec::new();
    out.extend_from_slice(
        format!(
            "# vtk DataFile Version 3.0\n{title}\nBINARY\nDATASET RECTILINEAR_GRID\nDIMENSIONS {} {} {}\n",
            dims[0] + 1,
            dims[1] + 1,
            dims[2] + 1
        )
        .as_bytes(),
    );
    for (axis, name) in grid.axes.iter().zip(["X", "Y", "Z"]) {
        out.extend_from_slice(
            format!("{name}_COORDINATES {} float\n", axis.faces.len()).as_bytes(),
        );
        binary_block(&mut out, axis.faces.iter().copied());
    }
    out.extend_from_slice(format!("CELL_DATA {n}\n").as_bytes());
    for field in fields {
        check_length(path, field, n)?;
        out.extend_from_slice(field_header(field).as_bytes());
        binary_block(&mut out, field.values.iter().copied());
    }
    write_file(path, &out)
}

/// Writes points (3m coordinates) as vertices with per-point `fields`.
pub fn write_points(path: &Path, title: &str, points: &[Real], fields: &[Field]) -> Result<()> {
    let m = points.len() / 3;
    let mut text =
        format!("# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {m} float\n");
    for p in points.chunks(3) {
        text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    text.push_str(&format!("VERTICES {m} {}\n", 2 * m));
    for i in 0..m {
        text.push_str(&format!("1 {i}\n"));
    }
    text.push_str(&format!("POINT_DATA {m}\n"));
    for field in fields {
        check_length(path, field, m)?;
        text.push_str(&field_header(field));
        for v in field.values.chunks(field.components) {
            let line: Vec<String> = v.iter().map(|x| format!("{}", *x as f32)).collect();
            text.push_str(&line.join(" "));
            text.push('\n');
        }
    }
    write_file(path, text.as_bytes())
}

fn check_length(path: &Path, field: &Field, items: usize) -> Result<()> {
    if field.values.len() == field.components * items {
        Ok(())
    } else {
        Err(Error::Case(format!(
            "{}: field {} has {} values for {items} items of {} components",
            path.display(),
            field.name,
            field.values.len(),
            field.components
        )))
    }
}
