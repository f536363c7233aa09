//! Errors of the program: the library's, and those of what only the program does (a case that
//! cannot run, the built-in solver diverging, writing plots and VTK files).

use std::path::{Path, PathBuf};

/// Result with the program's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can stop a run of the program, with what to do about it.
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
    #[error("{}: {source}", path.display())]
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
        /// The PNG file.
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
}
