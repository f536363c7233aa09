//! C81 airfoil tables, the rotorcraft standard.
//!
//! Layout (fixed columns, 7 characters per number, so numbers may run into each other):
//! - line 1: name in columns 1–30, then six 2-digit counts: Mach and α counts for Cl, Cd, Cm
//!   (`ML NL MD ND MM NM`);
//! - per coefficient (Cl, then Cd, then Cm): a Mach line (7 blank columns, then the Mach
//!   numbers, 9 per line, continued on further lines that start with 7 blank columns), then one
//!   row per α: α in columns 1–7 and the values for each Mach number, 9 per line, continued the
//!   same way.
//!
//! C81 has no Reynolds dimension: the tables read here do not depend on Re. CRLF line endings
//! and Fortran `D` exponents are accepted.

use std::path::Path;

use crate::airfoil::{Airfoil, Curve, Provenance};
use crate::util::error::{Error, Result};

use super::text::{parse_number, Lines, MAX_RESERVED};

const FIELD: usize = 7;
const PER_LINE: usize = 9;
const NAME_WIDTH: usize = 30;
/// The largest count a 2-digit header field can hold.
pub const MAX_COUNT: usize = 99;

/// Reads a C81 file's text; `file` names it in errors.
pub fn read(text: &str, file: &Path) -> Result<Airfoil> {
    let mut lines = Lines::new(text, file);
    let (line_no, header) = lines.next_line("the header line (name and six counts)")?;
    let chars: Vec<char> = header.chars().collect();
    let name: String = chars
        .iter()
        .take(NAME_WIDTH)
        .collect::<String>()
        .trim()
        .to_string();
    let counts = header_counts(&chars).ok_or_else(|| {
        Error::parse(
            file,
            line_no,
            "expected six 2-digit counts (Mach and alpha counts for Cl, Cd, Cm) in columns 31-42 \
             after the 30-character name",
        )
    })?;
    let mut coefficients: [Vec<Curve>; 3] = Default::default();
    for (k, label) in ["Cl", "Cd", "Cm"].iter().enumerate() {
        let (n_mach, n_alpha) = (counts[2 * k], counts[2 * k + 1]);
        if n_mach == 0 || n_alpha == 0 {
            if k < 2 {
                return Err(Error::parse(
                    file,
                    line_no,
                    format!("the {label} block has {n_mach} Mach numbers and {n_alpha} angles; both must be > 0"),
                ));
            }
            continue;
        }
        coefficients[k] = read_block(&mut lines, label, n_mach, n_alpha)?;
    }
    if let Some((extra, _)) = lines.next_nonblank() {
        return Err(Error::parse(
            file,
            extra,
            "unexpected text after the last block; check the counts on line 1",
        ));
    }
    let [cl, cd, cm] = coefficients;
    let provenance = Provenance {
        source: format!("C81 file {}", file.display()),
        ..Provenance::default()
    };
    Airfoil::new(name, cl, cd, cm, provenance).map_err(|e| Error::invalid(file, e))
}

fn header_counts(chars: &[char]) -> Option<[usize; 6]> {
    let mut counts = [0usize; 6];
    let fixed: Option<()> = (0..6).try_for_each(|i| {
        let start = NAME_WIDTH + 2 * i;
        let field: String = chars.get(start..start + 2)?.iter().collect();
        counts[i] = field.trim().parse().ok()?;
        Some(())
    });
    if fixed.is_some() {
        return Some(counts);
    }
    // Some writers put wider, blank-separated counts after the name.
    let rest: String = chars.iter().skip(NAME_WIDTH).collect();
    let tokens: Vec<usize> = rest
        .split_whitespace()
        .map(|t| t.parse().ok())
        .collect::<Option<_>>()?;
    (tokens.len() == 6).then(|| {
        counts.copy_from_slice(&tokens);
        counts
    })
}

fn read_block(lines: &mut Lines, label: &str, n_mach: usize, n_alpha: usize) -> Result<Vec<Curve>> {
    let what = format!("the {label} Mach-number line");
    let (first_line, machs) = read_values(lines, n_mach, &what, None)?;
    for (j, pair) in machs.windows(2).enumerate() {
        if pair[1] <= pair[0] {
            return Err(lines.error_at(
                first_line,
                format!(
                    "{label} Mach number {} ({}) does not increase after {}",
                    j + 2,
                    pair[1],
                    pair[0]
                ),
            ));
        }
    }
    let mut alphas = Vec::with_capacity(n_alpha.min(MAX_RESERVED));
    let mut rows = Vec::with_capacity(n_alpha.min(MAX_RESERVED));
    for i in 0..n_alpha {
        let what = format!("{label} row {} of {n_alpha}", i + 1);
        let mut alpha = 0.0;
        let (line, values) = read_values(lines, n_mach, &what, Some(&mut alpha))?;
        if let Some(&previous) = alphas.last() {
            if alpha <= previous {
                return Err(lines.error_at(
                    line,
                    format!("{label} alpha {alpha} deg does not increase (previous row has {previous} deg)"),
                ));
            }
        }
        if !(-180.0..=180.0).contains(&alpha) {
            return Err(lines.error_at(
                line,
                format!("{label} alpha {alpha} deg is outside [-180, 180]"),
            ));
        }
        alphas.push(alpha);
        rows.push(values);
    }
    Ok(machs
        .iter()
        .enumerate()
        .map(|(j, &mach)| Curve {
            reynolds: None,
            mach: Some(mach),
            alpha_deg: alphas.clone(),
            value: rows.iter().map(|row| row[j]).collect(),
        })
        .collect())
}

/// Reads `n` values in 7-column fields, 9 per line, over as many lines as needed. The first
/// 7 columns of the first line hold α when `alpha` is given and must be blank otherwise; the
/// first 7 columns of continuation lines are skipped. Returns the first line's number.
fn read_values(
    lines: &mut Lines,
    n: usize,
    what: &str,
    mut alpha: Option<&mut f64>,
) -> Result<(usize, Vec<f64>)> {
    let mut values = Vec::with_capacity(n.min(MAX_RESERVED));
    let mut first = 0;
    while values.len() < n {
        let (line_no, line) = lines.next_line(what)?;
        let chars: Vec<char> = line.chars().collect();
        if values.is_empty() {
            first = line_no;
            if let Some(alpha) = alpha.as_deref_mut() {
                let field = field_text(&chars, 0);
                *alpha = parse_number(&field).ok_or_else(|| {
                    lines.error_at(
                        line_no,
                        format!("{what}: alpha in columns 1-7 is {field:?}, not a number"),
                    )
                })?;
            }
        }
        let on_this_line = (n - values.len()).min(PER_LINE);
        for f in 0..on_this_line {
            let column = FIELD * (f + 1);
            let field = field_text(&chars, column);
            if field.is_empty() {
                return Err(lines.error_at(
                    line_no,
                    format!(
                        "{what}: value {} of {n} (columns {}-{}) is missing; the line is too short",
                        values.len() + 1,
                        column + 1,
                        column + FIELD
                    ),
                ));
            }
            let value = parse_number(&field).ok_or_else(|| {
                lines.error_at(
                    line_no,
                    format!(
                        "{what}: value {} of {n} (columns {}-{}) is {field:?}, not a number",
                        values.len() + 1,
                        column + 1,
                        column + FIELD
                    ),
                )
            })?;
            values.push(value);
        }
    }
    Ok((first, values))
}

fn field_text(chars: &[char], start: usize) -> String {
    chars
        .iter()
        .skip(start)
        .take(FIELD)
        .collect::<String>()
        .trim()
        .to_string()
}

/// Options of the C81 writer.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Reynolds number to write (C81 holds one); required when the tables depend on Re.
    pub reynolds: Option<f64>,
    /// α grid \[deg] to write; by default the union of the tables' own grids, or, where that
    /// holds more than 99 angles, [`rotor_alpha_grid`].
    pub alpha_deg: Option<Vec<f64>>,
}

/// The α grid \[deg] written when a table's own grids hold too many angles for C81: every 1°
/// over ±20°, every 5° to ±40°, every 10° beyond (77 angles).
pub fn rotor_alpha_grid() -> Vec<f64> {
    let fine = (-20..=20).map(f64::from);
    let medium = (-8..=8)
        .map(|k| 5.0 * k as f64)
        .filter(|a: &f64| a.abs() > 20.0);
    let coarse = (-18..=18)
        .map(|k| 10.0 * k as f64)
        .filter(|a: &f64| a.abs() > 40.0);
    let mut grid: Vec<f64> = fine.chain(medium).chain(coarse).collect();
    grid.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    grid
}

/// Writes an airfoil as C81. Values are written to the 7 characters a field holds (as many
/// significant digits as fit); reading the text back and writing it again gives the same text.
pub fn write(airfoil: &Airfoil, options: &WriteOptions) -> std::result::Result<String, String> {
    let depends_on_re = airfoil.cl().depends_on_reynolds() || airfoil.cd().depends_on_reynolds();
    let ln_re = match options.reynolds {
        Some(re) if re > 0.0 => re.ln(),
        Some(re) => return Err(format!("the Reynolds number to write must be > 0, got {re}")),
        None if depends_on_re => {
            return Err("the tables depend on the Reynolds number and C81 holds one: choose the Reynolds number to write".into())
        }
        None => 0.0,
    };
    let mut tables = vec![airfoil.cl(), airfoil.cd()];
    tables.extend(airfoil.cm());
    let mut blocks = Vec::new();
    let mut counts = Vec::new();
    for table in tables {
        let mut machs: Vec<f64> = table.curves().map(|c| c.mach.unwrap_or(0.0)).collect();
        let mut alphas: Vec<f64> = match &options.alpha_deg {
            Some(grid) => grid.clone(),
            None => table
                .curves()
                .flat_map(|c| c.alpha_deg.iter().copied())
                .collect(),
        };
        for list in [&mut machs, &mut alphas] {
            list.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
            list.dedup();
        }
        if options.alpha_deg.is_none() && alphas.len() > MAX_COUNT {
            alphas = rotor_alpha_grid();
        }
        if machs.len() > MAX_COUNT || alphas.len() > MAX_COUNT {
            return Err(format!(
                "C81 holds at most {MAX_COUNT} Mach numbers and {MAX_COUNT} angles per block; this table has {} and {}",
                machs.len(),
                alphas.len()
            ));
        }
        let mut block = String::new();
        push_fields(&mut block, None, &machs);
        for &alpha in &alphas {
            let row: Vec<f64> = machs
                .iter()
                .map(|&m| table.lookup(alpha, m, ln_re).0)
                .collect();
            push_fields(&mut block, Some(alpha), &row);
        }
        counts.push((machs.len(), alphas.len()));
        blocks.push(block);
    }
    counts.resize(3, (0, 0));
    let name: String = airfoil.name().chars().take(NAME_WIDTH).collect();
    let mut out = format!("{name:<NAME_WIDTH$}");
    for (m, a) in counts {
        out.push_str(&format!("{m:>2}{a:>2}"));
    }
    out.push('\n');
    out.extend(blocks);
    Ok(out)
}

fn push_fields(out: &mut String, alpha: Option<f64>, values: &[f64]) {
    for (i, chunk) in values.chunks(PER_LINE).enumerate() {
        match (i, alpha) {
            (0, Some(a)) => out.push_str(&format!("{:>7}", format_field(a))),
            _ => out.push_str(&" ".repeat(FIELD)),
        }
        for &v in chunk {
            out.push_str(&format!("{:>7}", format_field(v)));
        }
        out.push('\n');
    }
}

/// The most precise text of `v` that fits 7 characters.
pub fn format_field(v: f64) -> String {
    for decimals in (0..=6).rev() {
        let mut s = format!("{v:.decimals$}");
        if s.contains('.') {
            s = s.trim_end_matches('0').to_string();
        }
        if let Some(rest) = s.strip_prefix("0.") {
            s = format!(".{rest}");
        } else if let Some(rest) = s.strip_prefix("-0.") {
            s = format!("-.{rest}");
        }
        if s == "-." || s == "." || s == "-" {
            s = "0.".to_string();
        }
        if s.len() <= FIELD {
            return s;
        }
    }
    for digits in (0..=2).rev() {
        let s = format!("{v:.digits$e}");
        if s.len() <= FIELD {
            return s;
        }
    }
    format!("{v:.0e}")
}
