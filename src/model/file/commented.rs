//! Commented TOML files written from the serde types that read them.
//!
//! A file format is its serde type plus one table of [`FieldDoc`]s: the type decides what is
//! written (so a written file always reads back to the same value), the table only adds the
//! comments a person editing the file needs.

use crate::error::{Error, Result};
use serde::Serialize;
use toml_edit::{DocumentMut, Item, Table, Value};

/// The column at which trailing comments start (wider `key = value` lines push them right).
const COMMENT_COLUMN: usize = 42;

/// A `key = value` wider than this gets its comment on the line above.
const LONG_LINE: usize = 72;

/// The comment on one key or table of a file format.
#[derive(Clone, Copy, Debug)]
pub struct FieldDoc {
    /// Dotted path of the key; the elements of an array of tables share their path
    /// (`link.mass` for every `[[link]]`).
    pub path: &'static str,
    /// Trailing comment on the key's line, or on the table's header.
    pub note: &'static str,
    /// Block comment above the key or table (lines without the leading `# `).
    pub above: &'static str,
    /// Shown commented out where the key or table is absent (e.g. `1.0` for a key, a whole
    /// `[table] …` block for a table, where `{path}` stands for the table's full path).
    pub absent: &'static str,
    /// A table written with a header (`[path]` or `[[path]]`); every other table is inline.
    pub section: bool,
}

impl FieldDoc {
    /// A key or table with a trailing comment.
    pub const fn new(path: &'static str, note: &'static str) -> Self {
        Self {
            path,
            note,
            above: "",
            absent: "",
            section: false,
        }
    }

    /// A table written with a header, with a comment on the header line.
    pub const fn section(path: &'static str, note: &'static str) -> Self {
        Self {
            section: true,
            ..Self::new(path, note)
        }
    }

    /// With a block comment above it.
    pub const fn above(self, above: &'static str) -> Self {
        Self { above, ..self }
    }

    /// With an example shown commented out when the key is absent.
    pub const fn absent(self, absent: &'static str) -> Self {
        Self { absent, ..self }
    }
}

/// The docs of a file format, each table under a path prefix (`""` for the file's own keys,
/// `"model."` for a model nested in a scenario file).
pub type DocTables<'a> = &'a [(&'a str, &'a [FieldDoc])];

/// Writes `value` as TOML: the tables `docs` marks as sections get headers, every other
/// table is written inline; the comments come from `docs`.
pub fn commented_toml<T: Serialize>(value: &T, docs: DocTables<'_>) -> Result<String> {
    let text = toml::to_string(value).map_err(|e| Error::input_line(format!("toml: {e}")))?;
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e| Error::input_line(format!("toml: {e}")))?;
    let docs = docs
        .iter()
        .flat_map(|(pre, list)| list.iter().map(move |d| (format!("{pre}{}", d.path), *d)))
        .collect();
    let layout = Layout { docs };
    layout.table(doc.as_table_mut(), "");
    Ok(doc.to_string())
}

/// Where headers go and which comments to attach.
struct Layout {
    /// Every doc with its full path.
    docs: Vec<(String, FieldDoc)>,
}

impl Layout {
    fn doc(&self, path: &str) -> Option<&FieldDoc> {
        self.docs.iter().find(|(p, _)| p == path).map(|(_, d)| d)
    }

    /// Lays out and comments the table at `prefix` (empty for the root, else ending in `.`).
    fn table(&self, table: &mut Table, prefix: &str) {
        let keys: Vec<String> = table.iter().map(|(k, _)| k.to_string()).collect();
        for key in &keys {
            let path = format!("{prefix}{key}");
            let section = self.is_section(&path);
            let item = table.get_mut(key).expect("key listed above");
            match item {
                Item::Table(t) if section => self.section(
                    t,
                    &path,
                    &self.absent_tables_before(&path, &keys, prefix),
                    true,
                ),
                Item::ArrayOfTables(a) if section => {
                    let before = self.absent_tables_before(&path, &keys, prefix);
                    for (i, t) in a.iter_mut().enumerate() {
                        self.section(t, &path, if i == 0 { &before } else { "" }, i == 0);
                    }
                }
                Item::Table(_) | Item::ArrayOfTables(_) => {
                    item.make_value();
                    if let Some(v) = item.as_value_mut() {
                        shortest_floats(v);
                    }
                    if let Some(mut k) = table.key_mut(key) {
                        k.leaf_decor_mut().clear();
                    }
                    self.key_comment(table, key, &path);
                }
                Item::Value(v) => {
                    shortest_floats(v);
                    self.key_comment(table, key, &path);
                }
                Item::None => {}
            }
        }
        let rank = |k: &toml_edit::Key| {
            let path = format!("{prefix}{}", k.get());
            self.docs.iter().position(|(p, _)| *p == path)
        };
        table.sort_values_by(|a, _, b, _| rank(a).cmp(&rank(b)));
        self.absent_keys(table, prefix);
    }

    /// A table with a header: its comments (the block comment above the `first` of an array of
    /// tables only), then its content.
    fn section(&self, t: &mut Table, path: &str, absent_before: &str, first: bool) {
        t.set_implicit(false);
        let above = self.doc(path).filter(|_| first).map_or("", |d| d.above);
        let mut prefix = String::from("\n");
        prefix += absent_before;
        prefix += &comment_block(above);
        t.decor_mut().set_prefix(prefix);
        if let Some(d) = self.doc(path).filter(|d| !d.note.is_empty()) {
            let width = path.len() + 2;
            let pad = COMMENT_COLUMN.saturating_sub(width).max(2);
            t.decor_mut()
                .set_suffix(format!("{:pad$}# {}", "", d.note, pad = pad));
        }
        self.table(t, &format!("{path}."));
    }

    /// The trailing comment and block comment of the value at `key`.
    fn key_comment(&self, table: &mut Table, key: &str, path: &str) {
        let Some(d) = self.doc(path) else { return };
        if !d.above.is_empty()
            && let Some(mut k) = table.key_mut(key)
        {
            k.leaf_decor_mut().set_prefix(comment_block(d.above));
        }
        if d.note.is_empty() {
            return;
        }
        let Some(v) = table.get_mut(key).and_then(Item::as_value_mut) else {
            return;
        };
        let width = key.len() + 3 + v.clone().decorated("", "").to_string().len();
        if width > LONG_LINE {
            let above = format!("{}{}", comment_block(d.above), comment_block(d.note));
            if let Some(mut k) = table.key_mut(key) {
                k.leaf_decor_mut().set_prefix(above);
            }
            return;
        }
        let pad = COMMENT_COLUMN.saturating_sub(width).max(2);
        v.decor_mut()
            .set_suffix(format!("{:pad$}# {}", "", d.note, pad = pad));
    }

    /// Commented-out examples of the keys documented under `prefix` that `table` lacks, and
    /// of the absent sections documented after its last present one, after its last value.
    fn absent_keys(&self, table: &mut Table, prefix: &str) {
        let mut lines = String::new();
        let mut sections = String::new();
        for (path, d) in self.direct_children(prefix) {
            let key = &path[prefix.len()..];
            if d.section && table.contains_key(key) {
                sections.clear();
            } else if d.section && !d.absent.is_empty() {
                let text = d.absent.replace("{path}", path);
                sections += &format!("\n#\n{}", comment_block(&text).trim_end());
            } else if !d.section && !d.absent.is_empty() && !table.contains_key(key) {
                let kv = format!("{key} = {}", d.absent);
                let pad = COMMENT_COLUMN.saturating_sub(kv.len() + 2).max(2);
                lines += &format!("\n# {kv}{:pad$}# {}", "", d.note, pad = pad);
            }
        }
        lines += &sections;
        let last = table.iter().filter(|(_, i)| i.is_value()).last();
        let Some(last) = last.map(|(k, _)| k.to_string()) else {
            return;
        };
        if let Some(v) = table.get_mut(&last).and_then(Item::as_value_mut)
            && !lines.is_empty()
        {
            let suffix = v.decor().suffix().and_then(|s| s.as_str()).unwrap_or("");
            let suffix = format!("{suffix}{lines}");
            v.decor_mut().set_suffix(suffix);
        }
    }

    /// The commented-out headers of the absent sections documented between the previous
    /// present section and `path` (siblings under `prefix`, in `docs` order; `present` lists
    /// the keys the table has).
    fn absent_tables_before(&self, path: &str, present: &[String], prefix: &str) -> String {
        let mut pending = String::new();
        for (p, d) in self.direct_children(prefix) {
            if p == path {
                return pending;
            }
            let here = present.iter().any(|k| *k == p[prefix.len()..]);
            if d.section && here {
                pending.clear();
            } else if d.section && !d.absent.is_empty() {
                pending += &comment_block(&d.absent.replace("{path}", p));
                pending += "\n";
            }
        }
        String::new()
    }

    fn is_section(&self, path: &str) -> bool {
        self.doc(path).is_some_and(|d| d.section)
    }

    /// The docs of the keys directly under `prefix`, with their full paths.
    fn direct_children<'s>(
        &'s self,
        prefix: &'s str,
    ) -> impl Iterator<Item = (&'s str, &'s FieldDoc)> {
        self.docs
            .iter()
            .filter(move |(p, _)| {
                p.strip_prefix(prefix)
                    .is_some_and(|rest| !rest.is_empty() && !rest.contains('.'))
            })
            .map(|(p, d)| (p.as_str(), d))
    }
}

/// Writes every finite float in `v` with Rust's shortest round-trip digits (`1e-6`, not
/// `0.000001`); the value reads back bit for bit.
fn shortest_floats(v: &mut Value) {
    match v {
        Value::Float(f) if f.value().is_finite() => {
            if let Ok(short) = format!("{:?}", *f.value()).parse::<Value>() {
                *v = short;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(shortest_floats),
        Value::InlineTable(t) => t.iter_mut().for_each(|(_, v)| shortest_floats(v)),
        _ => {}
    }
}

/// `text` as `# ` comment lines.
fn comment_block(text: &str) -> String {
    text.lines()
        .map(|l| {
            if l.is_empty() {
                "#\n".to_string()
            } else {
                format!("# {l}\n")
            }
        })
        .collect()
}
