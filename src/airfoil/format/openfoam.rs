//! OpenFOAM `lookupProfile` data: a list `((alpha_deg Cd Cl) ...)` — note Cd before Cl.
//!
//! The list may stand alone in a file or follow a `data` keyword inside a profile dictionary;
//! `//` and `/* */` comments are ignored. The data has no Reynolds or Mach dimension.

use std::path::Path;

use crate::airfoil::{Airfoil, Curve, Provenance};
use crate::util::error::{Error, Result};

use super::text::parse_number;

/// A punctuation mark or word of the OpenFOAM text, with its line.
#[derive(Debug, PartialEq)]
enum Item {
    Open(usize),
    Close(usize),
    Word(usize, String),
}

fn items(text: &str) -> Vec<Item> {
    let mut out = Vec::new();
    let mut in_block_comment = false;
    for (i, mut line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut rest = String::new();
        loop {
            if in_block_comment {
                match line.find("*/") {
                    Some(end) => {
                        line = &line[end + 2..];
                        in_block_comment = false;
                    }
                    None => break,
                }
            } else {
                let cut_line = line.find("//");
                let cut_block = line.find("/*");
                match (cut_line, cut_block) {
                    (Some(l), Some(b)) if b < l => {
                        rest.push_str(&line[..b]);
                        rest.push(' ');
                        line = &line[b + 2..];
                        in_block_comment = true;
                    }
                    (None, Some(b)) => {
                        rest.push_str(&line[..b]);
                        rest.push(' ');
                        line = &line[b + 2..];
                        in_block_comment = true;
                    }
                    (Some(l), _) => {
                        rest.push_str(&line[..l]);
                        break;
                    }
                    (None, None) => {
                        rest.push_str(line);
                        break;
                    }
                }
            }
        }
        let spaced = rest
            .replace('(', " ( ")
            .replace(')', " ) ")
            .replace(';', " ; ");
        for word in spaced.split_whitespace() {
            out.push(match word {
                "(" => Item::Open(line_no),
                ")" => Item::Close(line_no),
                w => Item::Word(line_no, w.to_string()),
            });
        }
    }
    out
}

/// The entry `(alpha_deg Cd Cl)` opened at `items[*pos]` (on `line`), with `*pos` moved past
/// its closing parenthesis.
fn entry(items: &[Item], pos: &mut usize, file: &Path, line: usize) -> Result<[f64; 3]> {
    let mut numbers = Vec::with_capacity(3);
    *pos += 1;
    while let Some(Item::Word(l, w)) = items.get(*pos) {
        let v = parse_number(w)
            .ok_or_else(|| Error::parse(file, *l, format!("{w:?} is not a number")))?;
        numbers.push(v);
        *pos += 1;
    }
    match items.get(*pos) {
        Some(Item::Close(_)) => *pos += 1,
        _ => return Err(Error::parse(file, line, "entry is not closed with \")\"")),
    }
    numbers.try_into().map_err(|numbers: Vec<f64>| {
        Error::parse(
            file,
            line,
            format!(
                "entry has {} numbers; expected 3: (alpha_deg Cd Cl)",
                numbers.len()
            ),
        )
    })
}

/// Reads an OpenFOAM lookup profile's text; `file` names it in errors.
pub fn read(text: &str, file: &Path, name: &str) -> Result<Airfoil> {
    let items = items(text);
    let line_of = |item: &Item| match item {
        Item::Open(l) | Item::Close(l) | Item::Word(l, _) => *l,
    };
    let last_line = text.lines().count().max(1);
    let data_at = items
        .iter()
        .position(|i| matches!(i, Item::Word(_, w) if w == "data"));
    let start = match data_at {
        Some(k) => k + 1,
        None => items
            .iter()
            .position(|i| matches!(i, Item::Open(_)))
            .unwrap_or(items.len()),
    };
    let mut pos = start;
    match items.get(pos) {
        Some(Item::Open(_)) => pos += 1,
        Some(other) => {
            return Err(Error::parse(
                file,
                line_of(other),
                "expected \"(\" to open the data list",
            ))
        }
        None => {
            return Err(Error::parse(
                file,
                last_line,
                "no data list found; expected ((alpha Cd Cl) ...)",
            ))
        }
    }
    let mut alpha = Vec::new();
    let mut cd = Vec::new();
    let mut cl = Vec::new();
    loop {
        match items.get(pos) {
            Some(Item::Close(_)) => break,
            Some(Item::Open(line)) => {
                let (line, numbers) = (*line, entry(&items, &mut pos, file, *line)?);
                if let Some(&previous) = alpha.last() {
                    if numbers[0] <= previous {
                        return Err(Error::parse(
                            file,
                            line,
                            format!("alpha {} deg does not increase (previous entry has {previous} deg)", numbers[0]),
                        ));
                    }
                }
                alpha.push(numbers[0]);
                cd.push(numbers[1]);
                cl.push(numbers[2]);
            }
            Some(Item::Word(l, w)) => {
                return Err(Error::parse(
                    file,
                    *l,
                    format!("unexpected {w:?}; expected (alpha Cd Cl)"),
                ))
            }
            None => {
                return Err(Error::parse(
                    file,
                    last_line,
                    "the file ends inside the data list (missing \")\"?)",
                ))
            }
        }
    }
    let curve = |value| Curve {
        reynolds: None,
        mach: None,
        alpha_deg: alpha.clone(),
        value,
    };
    let provenance = Provenance {
        source: format!("OpenFOAM lookup profile {}", file.display()),
        ..Provenance::default()
    };
    Airfoil::new(
        name,
        vec![curve(cl)],
        vec![curve(cd)],
        Vec::new(),
        provenance,
    )
    .map_err(|e| Error::invalid(file, e))
}
