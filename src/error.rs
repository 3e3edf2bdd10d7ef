//! Error type shared by the library: every failure names what is wrong and where.

/// An error of the library. Input errors (`Input`) map to exit code 2 in the CLI,
/// runtime failures (`Diverged`) to exit code 1. Each prints as one line.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a file, field, flag or value. Prints as `origin: field: message` (the
    /// parts that are there).
    #[error("{}", printable(&input_text(.origin.as_deref(), .field, .message)))]
    Input {
        /// The file or document the field belongs to, when there is one.
        origin: Option<String>,
        /// The field, key, flag or element that is wrong (empty when the message says it).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A computation that could not go on (divergence, singularity).
    #[error("{}", printable(.reason))]
    Diverged {
        /// When it stopped (s), if known.
        t: Option<f64>,
        /// The state there, entry by entry (name, value), if known.
        state: Vec<(String, f64)>,
        /// What happened, as one line that also gives the time and state.
        reason: String,
    },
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

/// `origin: field: message`, leaving out the parts that are empty.
fn input_text(origin: Option<&str>, field: &str, message: &str) -> String {
    let mut s = String::new();
    for part in [origin.unwrap_or(""), field] {
        if !part.is_empty() {
            s.push_str(part);
            s.push_str(": ");
        }
    }
    s.push_str(message);
    s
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
    /// An input error naming `field`.
    pub fn input(field: &str, problem: impl std::fmt::Display) -> Self {
        Error::Input {
            origin: None,
            field: field.to_string(),
            message: problem.to_string(),
        }
    }

    /// An input error from a line `field: message` (the field is what stands before the
    /// first `": "`; a line without one is the message alone).
    pub fn input_line(line: impl Into<String>) -> Self {
        let line = line.into();
        let (field, message) = match line.split_once(": ") {
            Some((f, m)) => (f.to_string(), m.to_string()),
            None => (String::new(), line),
        };
        Error::Input {
            origin: None,
            field,
            message,
        }
    }

    /// The same input error, said of the file or document `origin`.
    pub fn in_origin(self, origin: &str) -> Self {
        match self {
            Error::Input { field, message, .. } => Error::Input {
                origin: Some(origin.to_string()),
                field,
                message,
            },
            other => other,
        }
    }

    /// A divergence described by `reason`, with no time or state attached.
    pub fn diverged(reason: impl Into<String>) -> Self {
        Error::Diverged {
            t: None,
            state: Vec::new(),
            reason: reason.into(),
        }
    }

    /// A divergence at time `t` in state `state` (name, value), described by `reason`.
    pub fn diverged_at(reason: impl Into<String>, t: f64, state: Vec<(String, f64)>) -> Self {
        Error::Diverged {
            t: Some(t),
            state,
            reason: reason.into(),
        }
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

    /// An input error keeps its parts apart and prints them as one line.
    #[test]
    fn input_errors_are_typed() {
        let e = Error::input_line("wall.normal: must be non-zero").in_origin("my.toml");
        let Error::Input {
            origin,
            field,
            message,
        } = &e
        else {
            panic!("an input error")
        };
        assert_eq!(
            (origin.as_deref(), field.as_str(), message.as_str()),
            (Some("my.toml"), "wall.normal", "must be non-zero")
        );
        assert_eq!(e.to_string(), "my.toml: wall.normal: must be non-zero");
        assert_eq!(Error::input_line("no field").to_string(), "no field");
        assert_eq!(
            Error::input("t_end", "must be positive").to_string(),
            "t_end: must be positive"
        );
    }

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
            Error::diverged("state NaN").to_string(),
            "state not-a-number"
        );
    }
}
