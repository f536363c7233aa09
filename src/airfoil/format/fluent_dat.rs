//! The commercial VBM's `.dat` airfoil file.
//!
//! ```text
//! naca0015          name (first line)
//! 2                 number of tables that follow (Cl and Cd tables together)
//! cl                label of the table: cl, cd (or cm)
//! 100000.0          Reynolds number
//! 0.1               Mach number
//! 41                number of rows
//! -180.00  0.0000   rows of "alpha_deg value"
//! ...
//! cd
//! ...
//! ```
//! Tables may come at any (Re, Mach); Cl and Cd need not share grids. Text after `!` or `#`
//! on a line is a comment.

use std::path::Path;

use crate::airfoil::{Airfoil, Curve, Provenance};
use crate::util::error::{Error, Result};

use super::text::{parse_number, tokens, Token, MAX_RESERVED};

/// Reads a `.dat` file's text; `file` names it in errors.
pub fn read(text: &str, file: &Path) -> Result<Airfoil> {
    let name_line = text
        .lines()
        .position(|l| !l.trim().is_empty())
        .ok_or_else(|| {
            Error::parse(
                file,
                1,
                "the file is empty; expected the airfoil name on the first line",
            )
        })?;
    let name = text
        .lines()
        .nth(name_line)
        .unwrap_or_default()
        .trim()
        .to_string();
    let body_start: usize = text.lines().take(name_line + 1).map(|l| l.len() + 1).sum();
    let body = text.get(body_start.min(text.len())..).unwrap_or_default();
    let mut reader = Reader {
        stream: tokens(body, &["!", "#"]).map(move |t| Token {
            line: t.line + name_line + 1,
            ..t
        }),
        file,
        last_line: text.lines().count().max(1),
    };
    let n_tables = reader.count("the number of tables")?;
    let [mut cl, mut cd, mut cm] = [Vec::new(), Vec::new(), Vec::new()];
    for table in 1..=n_tables {
        let label = reader.next(&format!("table {table} of {n_tables}"))?;
        let target = match label.text.to_ascii_lowercase().as_str() {
            "cl" => &mut cl,
            "cd" => &mut cd,
            "cm" => &mut cm,
            other => {
                return Err(Error::parse(
                    file,
                    label.line,
                    format!(
                        "table {table} of {n_tables}: label is {other:?}, expected cl, cd or cm"
                    ),
                ))
            }
        };
        let what = format!("table {table} ({})", label.text);
        target.push(reader.table(&what)?);
    }
    if let Some(extra) = reader.stream.next() {
        return Err(Error::parse(
            file,
            extra.line,
            format!("unexpected {:?} after the last of {n_tables} tables; check the table and row counts", extra.text),
        ));
    }
    let provenance = Provenance {
        source: format!("VBM .dat file {}", file.display()),
        ..Provenance::default()
    };
    Airfoil::new(name, cl, cd, cm, provenance).map_err(|e| Error::invalid(file, e))
}

/// The tokens of a `.dat` file's body, read one at a time with line-exact errors.
struct Reader<'a, I: Iterator<Item = Token<'a>>> {
    stream: I,
    file: &'a Path,
    /// The file's last line, where a truncated file's error points.
    last_line: usize,
}

impl<'a, I: Iterator<Item = Token<'a>>> Reader<'a, I> {
    /// The next token, which is `what`.
    fn next(&mut self, what: &str) -> Result<Token<'a>> {
        self.stream.next().ok_or_else(|| {
            Error::parse(
                self.file,
                self.last_line,
                format!("the file ends before {what} (truncated?)"),
            )
        })
    }

    /// `t` as the number `what`.
    fn number_of(&self, t: Token, what: &str) -> Result<f64> {
        parse_number(t.text).ok_or_else(|| {
            Error::parse(
                self.file,
                t.line,
                format!("{what} is {:?}, not a number", t.text),
            )
        })
    }

    /// The next token as the number `what`.
    fn number(&mut self, what: &str) -> Result<f64> {
        let t = self.next(what)?;
        self.number_of(t, what)
    }

    /// The next token as the whole number `what`.
    fn count(&mut self, what: &str) -> Result<usize> {
        let t = self.next(what)?;
        t.text.parse::<usize>().map_err(|_| {
            Error::parse(
                self.file,
                t.line,
                format!("{what} is {:?}, not a whole number", t.text),
            )
        })
    }

    /// One table after its label (`what` names it): Reynolds and Mach numbers, the row count
    /// and the rows "alpha value" with α increasing.
    fn table(&mut self, what: &str) -> Result<Curve> {
        let reynolds = self.number("the Reynolds number")?;
        let mach = self.number("the Mach number")?;
        let rows = self.count("the number of rows")?;
        let mut curve = Curve {
            reynolds: Some(reynolds),
            mach: Some(mach),
            alpha_deg: Vec::with_capacity(rows.min(MAX_RESERVED)),
            value: Vec::with_capacity(rows.min(MAX_RESERVED)),
        };
        for row in 1..=rows {
            let what = format!("row {row} of {rows} of {what}");
            let alpha_token = self.next(&what)?;
            let alpha = self
                .number_of(alpha_token, &format!("the angle of attack in {what}"))
                .map_err(|e| with_row_count_hint(e, rows))?;
            let value_token = self.next(&what)?;
            if value_token.line != alpha_token.line {
                return Err(Error::parse(
                    self.file,
                    alpha_token.line,
                    format!("{what} has one number; expected \"alpha value\" (is the row count {rows} too large?)"),
                ));
            }
            let value = self.number_of(value_token, &format!("the value in {what}"))?;
            if let Some(&previous) = curve.alpha_deg.last() {
                if alpha <= previous {
                    return Err(Error::parse(
                        self.file,
                        alpha_token.line,
                        format!("{what}: alpha {alpha} deg does not increase (previous row has {previous} deg)"),
                    ));
                }
            }
            curve.alpha_deg.push(alpha);
            curve.value.push(value);
        }
        Ok(curve)
    }
}

/// A parse error of an angle that is not a number, asking whether the row count is right.
fn with_row_count_hint(e: Error, rows: usize) -> Error {
    match e {
        Error::Parse {
            file,
            line,
            message,
        } => Error::Parse {
            file,
            line,
            message: format!("{message} (is the row count {rows} right?)"),
        },
        other => other,
    }
}
