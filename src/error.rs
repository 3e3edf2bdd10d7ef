//! Error type shared by the library: every failure names what is wrong and where.

/// An error of the library. Input errors (`Input`) map to exit code 2 in the CLI,
/// runtime failures (`Diverged`) to exit code 1.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a file, field, flag or value. The message names the field and the problem.
    #[error("{}", printable(.0))]
    Input(String),
    /// A computation that could not go on (divergence, singularity); the message gives
    /// the time and state where it stopped.
    #[error("{}", printable(.0))]
    Diverged(String),
    /// The computation was cancelled through a [`crate::cancel::Cancel`] flag.
    #[error("interrupted")]
    Interrupted,
    /// An I/O failure, with the path involved.
    #[error("{}: {}", printable(.path), printable(&.source.to_string()))]
    Io {
        /// The path that failed.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Messages are one line and never show a bare `NaN`: a value that is not a number is said
/// in words, and line breaks and other control characters (which a message can quote from
/// the input) are written as escapes (`\n`).
fn printable(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    for c in msg.replace("NaN", "not-a-number").chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

impl Error {
    /// Shorthand for an input error naming `field`.
    pub fn input(field: &str, problem: impl std::fmt::Display) -> Self {
        Error::Input(format!("{field}: {problem}"))
    }
}

/// Result alias of the library.
pub type Result<T> = std::result::Result<T, Error>;

/// Rejects NaN, infinities and values `≤ 0`, naming `field`.
pub fn check_positive(field: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Error::input(
            field,
            format!("must be finite and > 0, got {x}"),
        ))
    }
}

/// Rejects NaN, infinities and values `< 0`, naming `field`.
pub fn check_non_negative(field: &str, x: f64) -> Result<()> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(Error::input(
            field,
            format!("must be finite and >= 0, got {x}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_one_line_even_when_they_quote_the_input() {
        // found by fuzzing: serde_json and roxmltree quote the offending text
        let e = Error::input("input.json", "unknown field `so\nso\t\"`");
        assert_eq!(e.to_string(), "input.json: unknown field `so\\nso\\t\"`");
        let e = Error::Io {
            path: "a\nb.csv".into(),
            source: std::io::Error::other("gone\r\n"),
        };
        assert_eq!(e.to_string(), "a\\nb.csv: gone\\r\\n");
        assert_eq!(
            Error::Diverged("state NaN".into()).to_string(),
            "state not-a-number"
        );
    }
}
