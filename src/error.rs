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
    /// The 3D Delaunay kernel refused its points or surface (too few points, all coplanar, an
    /// open surface, ...).
    #[error("{context}{source}")]
    Delaunay3 {
        /// What the input was (a file name), followed by ": "; empty when none.
        context: String,
        /// What the kernel found.
        #[source]
        source: crate::delaunay::d3::D3Error,
    },
    /// Valid input asking for what is not built yet (exit code 1, as it is not the user's fault).
    #[error("{0}")]
    Unsupported(String),
    /// Something that should not happen on valid input (a bug, or a numerical breakdown).
    #[error("internal error: {0}")]
    Internal(String),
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
            Error::Input(_) | Error::Io { .. } | Error::Delaunay3 { .. }
        )
    }

    /// The same error with `context: ` put in front of its message (a file name, a key).
    pub fn context(self, context: impl std::fmt::Display) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{context}: {m}")),
            Error::Internal(m) => Error::Internal(format!("{context}: {m}")),
            Error::Unsupported(m) => Error::Unsupported(format!("{context}: {m}")),
            Error::Delaunay3 { context: c, source } => Error::Delaunay3 {
                context: format!("{context}: {c}"),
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
