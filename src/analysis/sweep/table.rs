//! Reading a sweep table back: the CSV a sweep or one of its shards writes (header
//! `i, j, x, y, lambda1…, lost_control_s`, one row per finished cell, an empty field for a
//! missing value), as `sweep merge` and a resumed sweep need it.
//!
//! Each row is written whole and ends with a newline, so a table whose last line has no
//! newline was cut off while that row was being written (a killed run). That line is
//! reported as torn ([`ShardTable::torn`]) instead of failing the whole table; every other
//! defect (a field that is not a number, a row with the wrong number of fields) is an input
//! error naming the file and the row.

use super::Row;
use crate::error::{Error, Result};
use std::path::Path;

/// The cells of a sweep table: its column names and every complete row.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardTable {
    /// Column names, in order.
    pub header: Vec<String>,
    /// The complete rows, in file order, a value per column (`None`: an empty field).
    pub rows: Vec<Row>,
    /// The 1-based line number of a last line cut off before its newline (not in `rows`);
    /// `None` when the table ends with a complete row.
    pub torn: Option<usize>,
}

impl ShardTable {
    /// Reads the table at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::parse(&bytes, &path.display().to_string())
    }

    /// Parses the text of a table; `origin` (the file name) starts every error message.
    pub fn parse(bytes: &[u8], origin: &str) -> Result<Self> {
        let (complete, torn_tail) = match bytes.iter().rposition(|&b| b == b'\n') {
            Some(k) => bytes.split_at(k + 1),
            None => (&bytes[..0], bytes),
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(complete);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| Error::input_line(format!("{origin}: {e}")))?
            .iter()
            .map(String::from)
            .collect();
        if header.is_empty() {
            return Err(Error::input_line(format!(
                "{origin}: no complete header line (an empty or cut-off file)"
            )));
        }
        let mut rows = Vec::new();
        for (k, record) in reader.records().enumerate() {
            let record =
                record.map_err(|e| Error::input_line(format!("{origin}: row {}: {e}", k + 1)))?;
            rows.push(parse_row(&record).ok_or_else(|| {
                Error::input_line(format!("{origin}: row {}: not a number", k + 1))
            })?);
        }
        let torn = (!torn_tail.is_empty()).then(|| line_count(complete) + 1);
        Ok(ShardTable { header, rows, torn })
    }
}

/// The grid size `(x count, y count)` from the metadata JSON a sweep writes beside each
/// table (`{"x": {"count": …}, "y": {"count": …}, …}`); `origin` names the file in errors.
pub fn grid_size(json: &str, origin: &str) -> Result<(usize, usize)> {
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| Error::input_line(format!("{origin}: {e}")))?;
    let count = |axis: &str| {
        v[axis]["count"]
            .as_u64()
            .and_then(|c| usize::try_from(c).ok())
            .ok_or_else(|| Error::input_line(format!("{origin}: {axis}.count missing")))
    };
    Ok((count("x")?, count("y")?))
}

/// Whether the shard of the metadata JSON `json` finished (`"complete": true`; metadata
/// without the field, from before shards recorded it, counts as complete); `origin` names
/// the file in errors.
pub fn shard_complete(json: &str, origin: &str) -> Result<bool> {
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| Error::input_line(format!("{origin}: {e}")))?;
    Ok(v["complete"].as_bool().unwrap_or(true))
}

/// The fingerprint of the sweep that wrote the metadata JSON `json`
/// ([`Sweep::fingerprint`](super::Sweep::fingerprint); `None` for metadata without one);
/// `origin` names the file in errors.
pub fn shard_fingerprint(json: &str, origin: &str) -> Result<Option<String>> {
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| Error::input_line(format!("{origin}: {e}")))?;
    Ok(v["fingerprint"].as_str().map(String::from))
}

/// The numbers of one record (an empty field is `None`); `None` if a field is not a number.
fn parse_row(record: &csv::StringRecord) -> Option<Row> {
    record
        .iter()
        .map(|v| {
            if v.is_empty() {
                Some(None)
            } else {
                v.parse::<f64>().ok().map(Some)
            }
        })
        .collect()
}

/// The number of lines in `bytes` (newline-terminated).
fn line_count(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complete_table() {
        let t =
            ShardTable::parse(b"i,j,a,f,lambda1,lost_control_s\n0,1,0.5,2,-0.25,\n", "t").unwrap();
        assert_eq!(t.header.len(), 6);
        assert_eq!(
            t.rows,
            vec![vec![
                Some(0.0),
                Some(1.0),
                Some(0.5),
                Some(2.0),
                Some(-0.25),
                None
            ]]
        );
        assert_eq!(t.torn, None);
    }

    #[test]
    fn torn_last_line_is_reported_not_parsed() {
        // "-0.2" would parse as a number: the missing newline, not the fields, tells
        let t = ShardTable::parse(b"i,j,a,f,lambda1\n0,0,0,0,-1\n1,0,1,0,-0.2", "t").unwrap();
        assert_eq!(t.rows.len(), 1);
        assert_eq!(t.torn, Some(3));
    }

    #[test]
    fn defects_name_the_file_and_row() {
        let e = ShardTable::parse(b"i,j,a,f,lambda1\n0,0,0,0,x\n", "s.csv").unwrap_err();
        assert_eq!(e.to_string(), "s.csv: row 1: not a number");
        let e = ShardTable::parse(b"i,j,a,f,lambda1\n0,0,0\n1,0,1,0,2\n", "s.csv").unwrap_err();
        assert!(e.to_string().starts_with("s.csv: row 1: "), "{e}");
        let e = ShardTable::parse(b"i,j,a,f", "s.csv").unwrap_err();
        assert!(e.to_string().contains("no complete header"), "{e}");
    }
}
