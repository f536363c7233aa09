//! Errors of the library: values that carry where the problem is and what to do about it.

use std::path::{Path, PathBuf};

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in vbm, with enough context to find and fix it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// Malformed input at a known line of a file (1-based).
    #[error("{}:{line}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// What was wrong, what was expected.
        message: String,
    },
    /// Well-formed input that cannot be used, with no single line to blame.
    #[error("{}: {message}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// Problems in a configuration, all of them, each with its JSON path.
    #[error("{origin}: {} problem(s) in the configuration:{}", problems.len(), list(problems))]
    Config {
        /// The configuration file, or `<string>`.
        origin: String,
        /// Every problem found.
        problems: Vec<crate::config::Problem>,
    },
    /// An airfoil file named by a configuration could not be loaded; `source` says why (an
    /// I/O or a parse error).
    #[error("{origin}: 1 problem(s) in the configuration:\n  - {key}: cannot load the airfoil: {source}")]
    Airfoil {
        /// The configuration file, or `<string>`.
        origin: String,
        /// JSON path of the airfoil's key, e.g. `rotors[0].airfoils.naca0012`.
        key: String,
        /// Why the file could not be loaded.
        #[source]
        source: Box<Error>,
    },
    /// Bad values passed to a call (NaN velocity, negative volume, ...).
    #[error("{0}")]
    Input(String),
    /// An array whose length does not fit the others (e.g. 3n velocity values for n cells).
    #[error("{0}")]
    Size(String),
    /// An index out of range (e.g. a rotor that does not exist).
    #[error("{0}")]
    Range(String),
    /// A call made before what it needs (e.g. computing sources before the cells are set).
    #[error("{0}")]
    Order(String),
    /// An iteration that diverged or found no solution (inflow, momentum balance).
    #[error("{0}")]
    Diverged(String),
    /// The system refused a resource (worker threads).
    #[error("{0}")]
    System(String),
}

fn list(problems: &[crate::config::Problem]) -> String {
    problems.iter().map(|p| format!("\n  - {p}")).collect()
}

impl Error {
    /// A parse error at `line` of `file`.
    pub fn parse(file: &Path, line: usize, message: impl Into<String>) -> Self {
        Error::Parse {
            file: file.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    /// A whole-file error in `file`.
    pub fn invalid(file: &Path, message: impl Into<String>) -> Self {
        Error::Invalid {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
