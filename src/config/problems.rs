//! Where a configuration problem is: JSON paths, their lines in the text, and the list of
//! problems a check collects so that all of them are reported at once.

use std::fmt;

use serde::de::DeserializeOwned;

pub use crate::util::error::Problem;
use crate::util::error::{Error, Result};
use crate::util::json_line::{line_of, Step};

/// A path into the configuration, e.g. `rotors[0].blade.stations[2].chord`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct JsonPath(Vec<PathItem>);

/// One step of a [`JsonPath`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathItem {
    /// An object key.
    Key(String),
    /// An array index.
    Index(usize),
}

impl JsonPath {
    /// This path extended by a key.
    pub fn key(&self, key: &str) -> JsonPath {
        let mut items = self.0.clone();
        items.push(PathItem::Key(key.to_string()));
        JsonPath(items)
    }

    /// This path extended by an array index.
    pub fn index(&self, index: usize) -> JsonPath {
        let mut items = self.0.clone();
        items.push(PathItem::Index(index));
        JsonPath(items)
    }

    fn steps(&self) -> Vec<Step<'_>> {
        self.0
            .iter()
            .map(|item| match item {
                PathItem::Key(k) => Step::Key(k),
                PathItem::Index(i) => Step::Index(*i),
            })
            .collect()
    }
}

impl fmt::Display for JsonPath {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for (i, item) in self.0.iter().enumerate() {
            match item {
                PathItem::Key(k) if i == 0 => write!(f, "{k}")?,
                PathItem::Key(k) => write!(f, ".{k}")?,
                PathItem::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// Collects problems while checking a parsed configuration against its text.
pub struct Problems<'a> {
    text: &'a str,
    list: Vec<Problem>,
}

impl<'a> Problems<'a> {
    /// An empty list for the configuration text `text` (where lines are looked up).
    pub fn new(text: &'a str) -> Self {
        Problems {
            text,
            list: Vec::new(),
        }
    }

    /// Records a problem at `path`.
    pub fn add(&mut self, path: &JsonPath, message: impl Into<String>) {
        self.list.push(Problem {
            path: path.to_string(),
            line: line_of(self.text, &path.steps()),
            message: message.into(),
        });
    }

    /// Checks `value > 0` (and finite).
    pub fn positive(&mut self, path: &JsonPath, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.add(path, format!("must be > 0, got {value}"));
        }
    }

    /// Checks `value ≥ 0` (and finite).
    pub fn non_negative(&mut self, path: &JsonPath, value: f64) {
        if !(value.is_finite() && value >= 0.0) {
            self.add(path, format!("must be ≥ 0, got {value}"));
        }
    }

    /// Checks that `value` is finite.
    pub fn finite(&mut self, path: &JsonPath, value: f64) {
        if !value.is_finite() {
            self.add(path, format!("must be a finite number, got {value}"));
        }
    }

    /// `Ok` if nothing was found, else [`Error::Config`] with every problem; `origin` names the
    /// configuration in messages.
    pub fn into_result(self, origin: &str) -> Result<()> {
        if self.list.is_empty() {
            Ok(())
        } else {
            Err(Error::Config {
                origin: origin.to_string(),
                problems: self.list,
            })
        }
    }
}

/// Deserializes `text` into `T`; a failure is [`Error::Config`] with the JSON path and line of
/// the offending value (an unknown key names the valid ones). `origin` names the text in
/// messages.
pub fn deserialize<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let full = inner.to_string();
        let message = match full.rfind(" at line ") {
            Some(cut) => full[..cut].to_string(),
            None => full,
        };
        Error::Config {
            origin: origin.to_string(),
            problems: vec![Problem {
                path: if path == "." { String::new() } else { path },
                line: Some(inner.line().max(1)),
                message,
            }],
        }
    })
}
