//! Line-by-line reading for the text formats, so that every complaint about a malformed file
//! names the file and the line ("mesh.msh:12: expected 4 numbers, found 3").

use std::str::FromStr;

use crate::error::Error;

/// Longest message kept from a damaged file, in characters: quoting a whole garbled line tells
/// the user no more than its start.
const MESSAGE_CHARS: usize = 200;

/// `msg` as one printable line: control characters (newlines, carriage returns, terminal
/// escapes), which a quoted piece of a damaged file may hold, written as escapes, and the
/// whole cut to [`MESSAGE_CHARS`].
pub(crate) fn one_line(msg: impl std::fmt::Display) -> String {
    let msg = msg.to_string();
    let mut out = String::with_capacity(msg.len().min(4 * MESSAGE_CHARS));
    for (n, c) in msg.chars().enumerate() {
        if n == MESSAGE_CHARS {
            out.push_str("...");
            break;
        }
        match c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
            true => out.extend(c.escape_debug()),
            false => out.push(c),
        }
    }
    out
}

/// The non-blank lines of a file, with their 1-based numbers; `#` starts a comment when asked.
pub(crate) struct Lines<'a> {
    name: String,
    iter: std::iter::Enumerate<std::str::Lines<'a>>,
    comments: bool,
    /// Number of the last line returned (0 before the first).
    pub line: usize,
}

impl<'a> Lines<'a> {
    pub fn new(name: impl Into<String>, text: &'a str, comments: bool) -> Self {
        Lines {
            name: name.into(),
            iter: text.lines().enumerate(),
            comments,
            line: 0,
        }
    }

    /// The next non-blank line (comment stripped), or None at the end of the file.
    pub fn next_line(&mut self) -> Option<&'a str> {
        for (i, l) in self.iter.by_ref() {
            let l = if self.comments {
                l.split('#').next().unwrap_or("")
            } else {
                l
            };
            let l = l.trim();
            if !l.is_empty() {
                self.line = i + 1;
                return Some(l);
            }
        }
        None
    }

    /// The next non-blank line; at the end of the file an error saying what was expected.
    pub fn expect(&mut self, what: &str) -> Result<&'a str, Error> {
        match self.next_line() {
            Some(l) => Ok(l),
            None => Err(Error::input(format!(
                "{}: unexpected end of file, expected {what}",
                self.name
            ))),
        }
    }

    /// An input error at the last line returned.
    pub fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::input(format!("{}:{}: {}", self.name, self.line, one_line(msg)))
    }

    /// The numbers of `line`: exactly `n` of them, or at least `n` when `at_least`.
    pub fn numbers<T: FromStr>(
        &self,
        line: &str,
        n: usize,
        at_least: bool,
    ) -> Result<Vec<T>, Error> {
        let mut out = Vec::with_capacity(n.min(64));
        for tok in line.split_whitespace() {
            match tok.parse::<T>() {
                Ok(v) => out.push(v),
                Err(_) => return Err(self.err(format!("'{tok}' is not a valid number"))),
            }
        }
        if out.len() == n || (at_least && out.len() > n) {
            Ok(out)
        } else {
            let plural = if n == 1 { "" } else { "s" };
            let more = if at_least { "at least " } else { "" };
            Err(self.err(format!(
                "expected {more}{n} number{plural}, found {}",
                out.len()
            )))
        }
    }

    /// The next line, parsed as exactly `n` numbers.
    pub fn next_numbers<T: FromStr>(&mut self, n: usize, what: &str) -> Result<Vec<T>, Error> {
        let l = self.expect(what)?;
        self.numbers(l, n, false)
    }
}

/// Parses one token as a number, with the error naming the line.
pub(crate) fn parse_one<T: FromStr>(lines: &Lines<'_>, tok: &str) -> Result<T, Error> {
    tok.parse::<T>()
        .map_err(|_| lines.err(format!("'{tok}' is not a valid number")))
}
