//! The one error type users see. Every variant names what is wrong and where (file, key, line,
//! vertex, marker), and the precise errors of the stages below travel inside it as sources
//! (`std::error::Error::source`), so a caller can tell them apart while the user reads one line.
//! The binary maps `Error::is_input` to exit code 2 and the rest to 1.

use crate::size::ExprError;
use std::path::PathBuf;

/// Everything that can stop bubblemesh, as the user should read it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: the message names the file, key or line and what is wrong.
    #[error("{0}")]
    Input(String),
    /// A size, load or support expression that does not parse; `at` names where it came from
    /// (`size.expr`, `--size`, `bc[0].value[1]: "x +"`).
    #[error("{at}: {source}")]
    Expression {
        /// The key or flag and, where it helps, the expression itself.
        at: String,
        /// What the parser said, with the offset.
        #[source]
        source: ExprError,
    },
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
    /// open surface, ...): bad input.
    #[error("{0}")]
    Delaunay3(#[source] crate::delaunay::d3::D3Error),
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
    /// An error with the file, key or step it happened in put in front (`lshape.toml: ...`;
    /// an internal error still starts with "internal error: ").
    #[error("{}", self.contexts_then_message())]
    Context {
        /// Where: a file name, a key, a step.
        context: String,
        /// The error itself, kept whole.
        #[source]
        source: Box<Error>,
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

    /// An expression that did not parse, found at `at`.
    pub fn expression(at: impl Into<String>, source: ExprError) -> Self {
        Error::Expression {
            at: at.into(),
            source,
        }
    }

    /// True when the user's input is at fault (exit code 2); false for internal failures (1).
    pub fn is_input(&self) -> bool {
        match self {
            Error::Input(_) | Error::Expression { .. } | Error::Io { .. } => true,
            Error::Delaunay3(_) => true,
            Error::LinearSolve { input, .. } => *input,
            Error::Unsupported(_) | Error::Internal(_) => false,
            Error::Context { source, .. } => source.is_input(),
        }
    }

    /// The same error with `context: ` put in front of its message (a file name, a key); the
    /// error itself is kept as the source.
    pub fn context(self, context: impl std::fmt::Display) -> Self {
        Error::Context {
            context: context.to_string(),
            source: Box::new(self),
        }
    }

    /// `internal error: ` (for an internal root), then the contexts, outermost first, then the
    /// root's own message.
    fn contexts_then_message(&self) -> String {
        let mut line = String::new();
        let mut e = self;
        while let Error::Context { context, source } = e {
            line.push_str(context);
            line.push_str(": ");
            e = source;
        }
        match e {
            Error::Internal(m)
            | Error::LinearSolve {
                message: m,
                input: false,
                ..
            } => format!("internal error: {line}{m}"),
            e => format!("{line}{e}"),
        }
    }

    /// The innermost error of this crate under the contexts: the one that says what happened.
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Quoted strings longer than this many characters are shortened in a message.
const QUOTE_MAX: usize = 60;

/// `msg` with every quoted string (between unescaped double quotes) longer than [`QUOTE_MAX`]
/// characters cut to its start, an ellipsis and its length: a parser that echoes a bad value
/// had made a one-line error of a 40,000-character string as long as the string.
pub fn shorten_quoted(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(4 * QUOTE_MAX));
    let mut quoted: Option<String> = None;
    let mut escaped = false;
    for c in msg.chars() {
        match quoted.as_mut() {
            None => {
                out.push(c);
                if c == '"' {
                    quoted = Some(String::new());
                }
            }
            Some(q) if c == '"' && !escaped => {
                let n = q.chars().count();
                if n > QUOTE_MAX {
                    out.extend(q.chars().take(QUOTE_MAX / 2));
                    out.push_str(&format!("...\" ({n} characters)"));
                } else {
                    out.push_str(q);
                    out.push('"');
                }
                quoted = None;
            }
            Some(q) => {
                escaped = c == '\\' && !escaped;
                q.push(c);
            }
        }
    }
    if let Some(q) = quoted {
        out.push_str(&q);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn context_keeps_the_source_and_the_line() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        let e = Error::io("a.msh", io).context("p.toml");
        assert_eq!(e.to_string(), "p.toml: a.msh: No such file");
        assert!(e.is_input());
        let inner = e.source().expect("the context keeps its source");
        assert!(inner.source().is_some(), "and the I/O error under it");
        assert!(matches!(e.root(), Error::Io { .. }));
        let e = Error::internal("pivot").context("step 2").context("l.toml");
        assert_eq!(e.to_string(), "internal error: l.toml: step 2: pivot");
        assert!(!e.is_input());
    }

    #[test]
    fn long_quoted_values_are_shortened() {
        let long = "x".repeat(40_000);
        let msg = format!("invalid type: string \"{long}\", expected a sequence");
        assert_eq!(
            shorten_quoted(&msg),
            format!(
                "invalid type: string \"{}...\" (40000 characters), expected a sequence",
                "x".repeat(30)
            )
        );
        let short = r#"unknown field `hh`, expected one of "h", "expr" and "a \"b\" c""#;
        assert_eq!(shorten_quoted(short), short);
        assert_eq!(shorten_quoted("an open \"quote"), "an open \"quote");
    }

    #[test]
    fn an_expression_error_says_where_and_at_which_character() {
        let source = crate::size::Expr::parse("x +").unwrap_err();
        let e = Error::expression("size.expr", source);
        assert!(e.to_string().starts_with("size.expr: "));
        assert!(e.to_string().contains("at character"));
        assert!(e.is_input());
        assert!(e.source().is_some());
    }
}
