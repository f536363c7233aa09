//! The configuration: JSON describing the fluid and the rotors (every key in
//! `docs/guide/config-reference.md`).
//!
//! Parsing is strict: an unknown key is an error naming the key, where it is and the valid
//! keys; a missing required key names itself. After parsing, every value is checked and all
//! problems are reported at once, each with its JSON path and line. Units are SI, angles in
//! degrees.
//!
//! - [`schema`]: the structs, their defaults and doc comments (the reference);
//! - [`problems`]: JSON paths, lines and the problem list;
//! - `checks`: the value checks run after parsing;
//! - [`reference`](mod@reference): the reference tables and their Markdown.

mod checks;
pub mod problems;
pub mod reference;
pub mod schema;

use std::path::{Path, PathBuf};

use crate::util::error::{Error, Result};

pub use problems::{JsonPath, PathItem, Problem, Problems};
pub use schema::*;

/// Where a configuration came from: a file, or a string with a base folder.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file name for messages (`<string>` for text passed directly).
    pub origin: String,
    /// The folder that relative paths resolve against.
    pub base_dir: PathBuf,
}

impl Source {
    /// Reads the configuration file at `path`: its text and where it came from.
    pub fn read(path: &Path) -> Result<(String, Source)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let source = Source {
            origin: path.display().to_string(),
            base_dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        };
        Ok((text, source))
    }
}

/// How a configuration will be used, for the checks that depend on it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Usage {
    /// The program names every disk's cells itself (`set_rotor_cells`), as the standalone
    /// runner does: an embedded disk needs no slab thickness.
    pub named_cells: bool,
}

impl Config {
    /// Parses and checks a configuration's text. `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Config> {
        Config::parse_for(text, origin, Usage::default())
    }

    /// [`Config::parse`] for a configuration used as `usage` says.
    pub fn parse_for(text: &str, origin: &str, usage: Usage) -> Result<Config> {
        let config: Config = problems::deserialize(text, origin)?;
        let mut problems = Problems::new(text);
        config.check(&mut problems, usage);
        problems.into_result(origin)?;
        Ok(config)
    }

    /// Reads, parses and checks a configuration file.
    pub fn from_file(path: &Path) -> Result<(Config, Source)> {
        let (text, source) = Source::read(path)?;
        let config = Config::parse(&text, &source.origin)?;
        Ok((config, source))
    }
}
