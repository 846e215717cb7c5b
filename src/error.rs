//! The one error type users see. Every variant names what is wrong and where (file, key, line,
//! vertex, marker); the binary maps `Error::is_input` to exit code 2 and the rest to 1.

use std::path::PathBuf;

/// Everything that can stop bubblemesh, as the user should read it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: the message names the file, key or line and what is wrong.
    #[error("{0}")]
    Input(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// Valid input asking for what is not built yet (exit code 1, as it is not the user's fault).
    #[error("{0}")]
    Unsupported(String),
    /// Something that should not happen on valid input (a bug, or a numerical breakdown).
    #[error("internal error: {0}")]
    Internal(String),
    /// A sparse Cholesky solve failed: `message` says what it means for the problem, the
    /// source what the solver met. A singular stiffness is the user's (`input`); the rest are
    /// internal, and read as [`Error::Internal`] does.
    #[error("{}{message}", if *.input { "" } else { "internal error: " })]
    LinearSolve {
        /// What the failure means for the problem.
        message: String,
        /// True when the user's input is at fault.
        input: bool,
        /// What the solver met.
        #[source]
        source: crate::fem::linsolve::SpdError,
    },
}

impl Error {
    /// A bad-input error with the given message.
    pub fn input(msg: impl Into<String>) -> Self {
        Error::Input(msg.into())
    }

    /// An internal error with the given message.
    pub fn internal(msg: impl Into<String>) -> Self {
        Error::Internal(msg.into())
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// True when the user's input is at fault (exit code 2); false for internal failures (1).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_) | Error::Io { .. } | Error::LinearSolve { input: true, .. }
        )
    }

    /// The same error with `context: ` put in front of its message (a file name, a key).
    pub fn context(self, context: impl std::fmt::Display) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{context}: {m}")),
            Error::Internal(m) => Error::Internal(format!("{context}: {m}")),
            Error::Unsupported(m) => Error::Unsupported(format!("{context}: {m}")),
            Error::LinearSolve {
                message,
                input,
                source,
            } => Error::LinearSolve {
                message: format!("{context}: {message}"),
                input,
                source,
            },
            Error::Io { path, source } => {
                Error::Input(format!("{context}: {}: {source}", path.display()))
            }
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
