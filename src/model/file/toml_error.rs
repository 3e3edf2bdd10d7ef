//! TOML parse and type errors as one line: `source:line:column: field.path: problem`.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Parses `text` as TOML into `T`; a failure is one line naming the file, line, column and the
/// dotted field path (array entries as `link[1]`), e.g.
/// `model.toml:7:8: link[1].mass: invalid type: string "x", expected f64`.
pub fn parse_toml<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| describe_toml_error(text, source, &e))
}

/// Turns a `toml` error on `text` into one line: position, field path and the problem.
pub fn describe_toml_error(text: &str, source: &str, err: &toml::de::Error) -> Error {
    let mut message = err.message().trim().replace('\n', "; ");
    let mut out = source.to_string();
    if let Some(span) = err.span() {
        // An empty span at 0 is the whole document (a missing top-level field): no position.
        if span != (0..0) {
            let (line, column) = line_column(text, span.start);
            out.push_str(&format!(":{line}:{column}"));
        }
        {
            // The recovering parser gives a tree even for a syntax error, to name its field.
            let (doc, _) = DeTable::parse_recoverable(text);
            let mut path = Vec::new();
            if locate_in_table(doc.get_ref(), &span, &mut path) {
                // "missing field `x`" is reported on the table: name the field itself.
                if let Some(field) = backticked(&message, "missing field ") {
                    path.push(field.to_string());
                    message = "missing (required field)".into();
                } else if let Some(field) = backticked(&message, "unknown field ") {
                    let rest = message[("unknown field ".len() + field.len() + 2)..]
                        .trim_start_matches(", ")
                        .to_string();
                    message = if rest.is_empty() {
                        "unknown field".into()
                    } else {
                        format!("unknown field ({rest})")
                    };
                }
                out.push_str(&format!(": {}", join_path(&path)));
            } else if let Some(field) = backticked(&message, "missing field ") {
                out.push_str(&format!(": {field}"));
                message = "missing (required field)".into();
            }
        }
    }
    Error::input_line(format!("{out}: {message}"))
}

/// The name between backticks after `prefix`, if `message` starts with it.
fn backticked<'a>(message: &'a str, prefix: &str) -> Option<&'a str> {
    let rest = message.strip_prefix(prefix)?.strip_prefix('`')?;
    rest.split('`').next()
}

/// 1-based line and column (in characters) of byte offset `at`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The dotted path of `path`'s keys; a key longer than 40 characters (after a syntax error
/// the recovering parser can take much of the file for one) is cut to its start and `…`.
fn join_path(path: &[String]) -> String {
    let mut s = String::new();
    for p in path {
        let p = &match p.char_indices().nth(40) {
            Some((k, _)) => format!("{}…", &p[..k]),
            None => p.clone(),
        };
        if p.starts_with('[') || s.is_empty() {
            s.push_str(p);
        } else {
            s.push('.');
            s.push_str(p);
        }
    }
    s
}

/// Whether `inner` lies inside `outer`; an empty span only matches an empty span.
fn within(inner: &Range<usize>, outer: &Range<usize>) -> bool {
    outer.start <= inner.start
        && inner.end <= outer.end
        && (inner.start < inner.end || outer.start == outer.end || inner.start > outer.start)
}

/// Appends to `path` the deepest key whose key or value holds `span`.
fn locate_in_table(table: &DeTable<'_>, span: &Range<usize>, path: &mut Vec<String>) -> bool {
    for (key, value) in table.iter() {
        path.push(key.get_ref().to_string());
        if locate_in_value(value, span, path) || within(span, &key.span()) {
            return true;
        }
        path.pop();
    }
    false
}

fn locate_in_value(
    value: &Spanned<DeValue<'_>>,
    span: &Range<usize>,
    path: &mut Vec<String>,
) -> bool {
    let inside = match value.get_ref() {
        DeValue::Table(t) => locate_in_table(t, span, path),
        DeValue::Array(a) => a.iter().enumerate().any(|(i, item)| {
            path.push(format!("[{i}]"));
            let found = locate_in_value(item, span, path);
            if !found {
                path.pop();
            }
            found
        }),
        _ => false,
    };
    inside || within(span, &value.span())
}
