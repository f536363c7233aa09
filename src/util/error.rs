//! Errors of the library: values that carry where the problem is and what to do about it,
//! and the one list of error kinds every side of vbm (C, Python, the program) maps from.

use std::fmt;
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
        problems: Vec<Problem>,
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
    /// A call that could not be carried out: a bad value, an array of the wrong size, an index
    /// out of range, a call out of order, an iteration that diverged, a refused resource.
    #[error("{0}")]
    Call(Box<CallError>),
}

/// A failed call: its kind, the call and the cell it concerns where known, and the message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CallError {
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// The call that failed (`set_cells`; a C host sees the C name), if known.
    pub call: Option<&'static str>,
    /// The host cell the problem is in, if it is in one.
    pub cell: Option<usize>,
    /// What is wrong and what to do about it.
    pub message: String,
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.call {
            Some(call) => write!(f, "{call}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// What kind of problem an error is. The C status codes, the Python exception classes and the
/// exit codes of the `vbm` program all come from this one list ([`ErrorKind::ALL`]); the docs'
/// table of them is generated from it too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A required pointer was NULL (C only).
    Null,
    /// An array length does not fit the others (e.g. 3n velocity values for n cells).
    Size,
    /// A value is invalid (NaN velocity, negative volume, a bad time step, ...).
    Input,
    /// The configuration (or a case file) has problems: unknown or missing keys, bad values.
    Config,
    /// A file could not be read or written.
    Io,
    /// A file could not be parsed (the file and line are in the message).
    Parse,
    /// A call came before what it needs (e.g. computing sources before the cells are set).
    Order,
    /// An index is out of range (e.g. a rotor that does not exist).
    Range,
    /// A string is not valid UTF-8 (C only).
    Utf8,
    /// A bug in vbm, caught before it crossed the boundary.
    Internal,
    /// An iteration diverged or found no solution (inflow, flap equations, the flow solver).
    Diverged,
    /// The system refused a resource (worker threads, memory).
    System,
}

/// How one [`ErrorKind`] is seen from each side: C, Python and the `vbm` program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindNames {
    /// The kind.
    pub kind: ErrorKind,
    /// The C status code (never renumbered).
    pub status: i32,
    /// Its name in `vbm.h`.
    pub status_name: &'static str,
    /// The Python exception class in `vbm.errors`.
    pub exception: &'static str,
    /// The `vbm` program's exit code.
    pub exit_code: u8,
}

impl ErrorKind {
    /// Every kind with its C status, Python exception and exit code, by status.
    pub const ALL: [KindNames; 12] = [
        names(ErrorKind::Null, 1, "VBM_ERR_NULL", "InputError"),
        names(ErrorKind::Size, 2, "VBM_ERR_SIZE", "SizeError"),
        names(ErrorKind::Input, 3, "VBM_ERR_INPUT", "InputError"),
        names(ErrorKind::Config, 4, "VBM_ERR_CONFIG", "ConfigError"),
        names(ErrorKind::Io, 5, "VBM_ERR_IO", "IoError"),
        names(ErrorKind::Parse, 6, "VBM_ERR_PARSE", "ParseError"),
        names(ErrorKind::Order, 7, "VBM_ERR_ORDER", "OrderError"),
        names(ErrorKind::Range, 8, "VBM_ERR_RANGE", "RangeError"),
        names(ErrorKind::Utf8, 9, "VBM_ERR_UTF8", "InputError"),
        names(ErrorKind::Internal, 10, "VBM_ERR_PANIC", "InternalError"),
        names(ErrorKind::Diverged, 11, "VBM_ERR_DIVERGED", "DivergedError"),
        names(ErrorKind::System, 12, "VBM_ERR_SYSTEM", "SystemError"),
    ];

    /// How this kind is seen from C, Python and the program.
    pub const fn names(self) -> &'static KindNames {
        &Self::ALL[self as usize]
    }

    /// The C status code.
    pub const fn status(self) -> i32 {
        self.names().status
    }

    /// The Python exception class name (in `vbm.errors`).
    pub const fn exception(self) -> &'static str {
        self.names().exception
    }

    /// The `vbm` program's exit code: 10 + the C status.
    pub const fn exit_code(self) -> u8 {
        self.names().exit_code
    }
}

const fn names(
    kind: ErrorKind,
    status: i32,
    status_name: &'static str,
    exception: &'static str,
) -> KindNames {
    KindNames {
        kind,
        status,
        status_name,
        exception,
        exit_code: 10 + status as u8,
    }
}

fn list(problems: &[Problem]) -> String {
    problems.iter().map(|p| format!("\n  - {p}")).collect()
}

impl Error {
    /// What kind of problem this is (an airfoil that would not load: the kind of why).
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Io { .. } => ErrorKind::Io,
            Error::Parse { .. } | Error::Invalid { .. } => ErrorKind::Parse,
            Error::Config { .. } => ErrorKind::Config,
            Error::Airfoil { source, .. } => source.kind(),
            Error::Call(e) => e.kind,
        }
    }

    /// A failed call of `kind` with `message` (what is wrong and what to do).
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error::Call(Box::new(CallError {
            kind,
            call: None,
            cell: None,
            message: message.into(),
        }))
    }

    /// A bad value ([`ErrorKind::Input`]).
    pub fn input(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Input, message)
    }

    /// An array of the wrong length ([`ErrorKind::Size`]).
    pub fn size(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Size, message)
    }

    /// An index out of range ([`ErrorKind::Range`]).
    pub fn range(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Range, message)
    }

    /// A call out of order ([`ErrorKind::Order`]).
    pub fn order(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Order, message)
    }

    /// An iteration that diverged ([`ErrorKind::Diverged`]).
    pub fn diverged(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Diverged, message)
    }

    /// A resource the system refused ([`ErrorKind::System`]).
    pub fn system(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::System, message)
    }

    /// This error as the failure of `call` (a method name: `set_cells`; the C API gives its
    /// own name, `vbm_model_set_cells`). Errors that are not a call's keep their own context.
    pub fn in_call(mut self, call: &'static str) -> Self {
        if let Error::Call(e) = &mut self {
            e.call = Some(call);
        }
        self
    }

    /// This error as one in host cell `cell`.
    pub fn at_cell(mut self, cell: usize) -> Self {
        if let Error::Call(e) = &mut self {
            e.cell = Some(cell);
        }
        self
    }

    /// The call's context, for errors of a call.
    pub fn call_error(&self) -> Option<&CallError> {
        match self {
            Error::Call(e) => Some(e),
            _ => None,
        }
    }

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

/// One problem found in a configuration (or a program's case file): where, and what.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where the problem is (empty: the whole document).
    pub path: String,
    /// 1-based line of the value, where known.
    pub line: Option<usize>,
    /// What is wrong and what is expected.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match (self.path.is_empty(), self.line) {
            (true, Some(line)) => write!(f, "line {line}: {}", self.message),
            (true, None) => write!(f, "{}", self.message),
            (false, Some(line)) => write!(f, "{} (line {line}): {}", self.path, self.message),
            (false, None) => write!(f, "{}: {}", self.path, self.message),
        }
    }
}
