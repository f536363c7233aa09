//! Line and token readers shared by the text formats; they keep line numbers for errors.

use std::path::Path;

use crate::util::error::Error;

/// Most values reserved ahead from a count read in a file (a count is checked against the
/// values that follow, never trusted for an allocation).
pub const MAX_RESERVED: usize = 4096;

/// Lines of a text (CR of CRLF endings removed) with 1-based line numbers.
pub struct Lines<'a> {
    file: &'a Path,
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    last: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `text`, which came from `file`.
    pub fn new(text: &'a str, file: &'a Path) -> Self {
        Lines {
            file,
            lines: text.lines().enumerate(),
            last: 0,
        }
    }

    /// The next line, or an error saying the file ended before `what`.
    pub fn next_line(&mut self, what: &str) -> Result<(usize, &'a str), Error> {
        match self.lines.next() {
            Some((i, line)) => {
                self.last = i + 1;
                Ok((i + 1, line))
            }
            None => Err(Error::parse(
                self.file,
                self.last + 1,
                format!("the file ends before {what} (truncated?)"),
            )),
        }
    }

    /// The next line that is not blank, if any.
    pub fn next_nonblank(&mut self) -> Option<(usize, &'a str)> {
        for (i, line) in self.lines.by_ref() {
            self.last = i + 1;
            if !line.trim().is_empty() {
                return Some((i + 1, line));
            }
        }
        None
    }

    /// A parse error at `line` of this file.
    pub fn error_at(&self, line: usize, message: impl Into<String>) -> Error {
        Error::parse(self.file, line, message)
    }
}

/// A whitespace-separated token with its 1-based line number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Token<'a> {
    pub line: usize,
    pub text: &'a str,
}

/// Whitespace-separated tokens of `text`, skipping what `is_comment` cuts off each line.
pub fn tokens<'a>(
    text: &'a str,
    comment_start: &'a [&'a str],
) -> impl Iterator<Item = Token<'a>> + 'a {
    text.lines().enumerate().flat_map(move |(i, line)| {
        let cut = comment_start
            .iter()
            .filter_map(|c| line.find(c))
            .min()
            .unwrap_or(line.len());
        line[..cut]
            .split_whitespace()
            .map(move |text| Token { line: i + 1, text })
    })
}

/// A finite number, accepting Fortran `D` exponents; `None` if it is not one.
pub fn parse_number(text: &str) -> Option<f64> {
    let text = text.trim();
    let value: f64 = if text.contains(['D', 'd']) {
        text.replace(['D', 'd'], "E").parse().ok()?
    } else {
        text.parse().ok()?
    };
    value.is_finite().then_some(value)
}
