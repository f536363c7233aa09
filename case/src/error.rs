//! Errors of the case runner: the library's, and those of what only the runner does (a case
//! that cannot run, the built-in solver diverging, writing its files and plots). Each has an
//! [`ErrorKind`] from the library's one list, so the program's exit code and the Python
//! exception class come from the same place as the C status.

use std::path::{Path, PathBuf};

use vbm::ErrorKind;

/// Result with the case runner's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can stop a run, with what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An error of the vbm library (configuration, airfoil files, cells, sources).
    #[error(transparent)]
    Model(#[from] vbm::Error),
    /// A case or a solver setting that cannot be run (no flow section, a grid that does not
    /// contain the rotors, …).
    #[error("{0}")]
    Case(String),
    /// The built-in flow solver diverged or its pressure solve failed.
    #[error("{0}")]
    Diverged(String),
    /// An output file could not be written.
    #[error("{}: {source}{}", path.display(), what_to_do(source))]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn (the font, the drawing backend).
    #[error("{}: plot: {message}", path.display())]
    Plot {
        /// The image file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// What kind of problem this is: a case that cannot run is a configuration problem, a plot
    /// that cannot be drawn an output problem.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Model(e) => e.kind(),
            Error::Case(_) => ErrorKind::Config,
            Error::Diverged(_) => ErrorKind::Diverged,
            Error::Io { .. } | Error::Plot { .. } => ErrorKind::Io,
        }
    }
}

/// What to do about a write the system refused, for the message.
fn what_to_do(e: &std::io::Error) -> &'static str {
    use std::io::ErrorKind::*;
    match e.kind() {
        StorageFull | QuotaExceeded => {
            "; the device is full: free some space or write elsewhere (-o); the output folder still holds the last complete set"
        }
        PermissionDenied | ReadOnlyFilesystem => {
            "; no permission to write there: choose another output folder (-o); the output folder still holds the last complete set"
        }
        _ => "",
    }
}
