//! The one error a bad equation file produces: what is wrong, and the line and column.

use crate::error::Error;

/// A problem in an equation file, located by 1-based line and column (columns count
/// characters, not bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// Line of the problem, from 1.
    pub line: usize,
    /// Column of the problem, from 1.
    pub column: usize,
    /// What is wrong, in words.
    pub message: String,
}

impl SyntaxError {
    pub(super) fn at(pos: Pos, message: impl Into<String>) -> Self {
        SyntaxError {
            line: pos.line,
            column: pos.column,
            message: message.into(),
        }
    }
    /// The library error for this problem in the file `source`: `source:line:column: message`.
    pub fn into_error(self, source: &str) -> Error {
        Error::input_line(format!(
            "{source}:{}:{}: {}",
            self.line, self.column, self.message
        ))
    }
}

impl std::fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}, column {}: {}",
            self.line, self.column, self.message
        )
    }
}

impl std::error::Error for SyntaxError {}

/// A position in the file (1-based line and character column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Pos {
    pub line: usize,
    pub column: usize,
}
