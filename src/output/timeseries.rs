//! Streaming CSV writer for time series (`timeseries.csv`) and other row-by-row
//! tables (sweep grids, running Lyapunov estimates).
//!
//! Rows are flushed to the file every [`TimeSeriesWriter::DEFAULT_FLUSH_ROWS`] rows, at least
//! once a second while rows arrive, when a row is refused, on [`TimeSeriesWriter::finish`] and
//! when the writer is dropped, so a run that fails midway keeps everything it wrote.

use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::files::{create_parent_dirs, io_error, io_failure};
use crate::error::{Error, Result};

/// A CSV file written one row of numbers at a time under a fixed header.
///
/// Numbers are written in the shortest form that parses back to the same `f64` (plain
/// decimal for magnitudes in [1e-5, 1e16), scientific otherwise), so a read-back is bitwise
/// equal. NaN and infinities are never written: such a row is refused with an error naming
/// the column and the row's time (its first column).
pub struct TimeSeriesWriter {
    path: PathBuf,
    columns: Vec<String>,
    /// `None` only after `finish`.
    writer: Option<csv::Writer<File>>,
    /// Formatting buffer, reused for every field.
    field: String,
    rows: usize,
    rows_since_flush: usize,
    flush_rows: usize,
    last_flush: Instant,
}

/// Longest time rows stay unflushed while new rows arrive.
const FLUSH_PERIOD: Duration = Duration::from_secs(1);

impl TimeSeriesWriter {
    /// Rows between two flushes unless changed with [`Self::with_flush_rows`].
    pub const DEFAULT_FLUSH_ROWS: usize = 64;

    /// Creates (or truncates) the CSV file `path`, creating missing parent directories, and
    /// writes the header `columns`. Errors: no column, an empty or repeated column name, or
    /// the file cannot be created.
    pub fn create(path: impl AsRef<Path>, columns: &[impl AsRef<str>]) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let file = path.display().to_string();
        let columns: Vec<String> = columns.iter().map(|c| c.as_ref().to_string()).collect();
        if columns.is_empty() {
            return Err(Error::input(
                &file,
                "a time series needs at least one column",
            ));
        }
        for (k, name) in columns.iter().enumerate() {
            if name.trim().is_empty() {
                return Err(Error::input(&file, format!("column {k} has an empty name")));
            }
            if columns[..k].contains(name) {
                return Err(Error::input(
                    &file,
                    format!("column '{name}' appears twice"),
                ));
            }
        }
        create_parent_dirs(&path)?;
        let handle = File::create(&path).map_err(|e| io_error(&path, e))?;
        let mut writer = csv::Writer::from_writer(handle);
        writer
            .write_record(&columns)
            .map_err(|e| csv_error(&path, e))?;
        let mut series = TimeSeriesWriter {
            path,
            columns,
            writer: Some(writer),
            field: String::with_capacity(32),
            rows: 0,
            rows_since_flush: 0,
            flush_rows: Self::DEFAULT_FLUSH_ROWS,
            last_flush: Instant::now(),
        };
        series.flush()?;
        Ok(series)
    }

    /// The same writer flushing every `rows` rows (at least 1).
    pub fn with_flush_rows(mut self, rows: usize) -> Self {
        self.flush_rows = rows.max(1);
        self
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The header.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Rows written so far (the header not counted).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Appends one row, `row[k]` under column `k`. Errors: a wrong number of values
    /// ([`Error::Input`]), a non-finite value ([`Error::Diverged`], naming the column and the
    /// row's time; the row is not written and earlier rows are flushed), or a write failure.
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        self.write_row(row.len(), |k| Some(row[k]))
    }

    /// Appends one row in which some fields have no value (`None`, written as an empty
    /// field: a sweep cell without exponents, a time that did not occur). Errors as
    /// [`push`](Self::push).
    pub fn push_optional(&mut self, row: &[Option<f64>]) -> Result<()> {
        self.write_row(row.len(), |k| row[k])
    }

    /// Appends the row of `len` fields `field(k)` (`None`: empty).
    fn write_row(&mut self, len: usize, field: impl Fn(usize) -> Option<f64>) -> Result<()> {
        if len != self.columns.len() {
            return Err(Error::input(
                &self.path.display().to_string(),
                format!(
                    "row {} has {} values for {} columns",
                    self.rows + 1,
                    len,
                    self.columns.len()
                ),
            ));
        }
        if let Some(k) = (0..len).position(|k| field(k).is_some_and(|v| !v.is_finite())) {
            let first = field(0).map_or_else(String::new, |v| v.to_string());
            let refusal = Error::diverged(format!(
                "{}: column '{}' is {} at {} = {} (row {}); the row was not written",
                self.path.display(),
                self.columns[k],
                field(k).unwrap_or_default(),
                self.columns[0],
                first,
                self.rows + 1
            ));
            self.flush()?;
            return Err(refusal);
        }
        let Some(writer) = self.writer.as_mut() else {
            return Err(io_failure(
                &self.path,
                "the time series was already finished",
            ));
        };
        for k in 0..len {
            self.field.clear();
            if let Some(v) = field(k) {
                write_round_trip(&mut self.field, v);
            }
            writer
                .write_field(self.field.as_bytes())
                .map_err(|e| csv_error(&self.path, e))?;
        }
        writer
            .write_record(None::<&[u8]>)
            .map_err(|e| csv_error(&self.path, e))?;
        self.rows += 1;
        self.rows_since_flush += 1;
        if self.rows_since_flush >= self.flush_rows || self.last_flush.elapsed() >= FLUSH_PERIOD {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes everything pushed so far to the file.
    pub fn flush(&mut self) -> Result<()> {
        if let Some(writer) = self.writer.as_mut() {
            writer.flush().map_err(|e| io_error(&self.path, e))?;
        }
        self.rows_since_flush = 0;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Moves the file to `to` (replacing a file there), everything pushed so far flushed
    /// first; later rows go on into it. Lets a table be written whole beside the file it
    /// replaces, so that the old one stays intact until the new one is.
    pub fn rename(&mut self, to: impl AsRef<Path>) -> Result<()> {
        self.flush()?;
        let to = to.as_ref().to_path_buf();
        std::fs::rename(&self.path, &to).map_err(|e| io_error(&to, e))?;
        self.path = to;
        Ok(())
    }

    /// Flushes and closes the file, reporting any write failure (dropping the writer flushes
    /// too, but can only ignore failures).
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        self.writer = None;
        Ok(())
    }
}

impl Drop for TimeSeriesWriter {
    fn drop(&mut self) {
        // A failure here cannot be reported; `finish` is the way to see it.
        let _ = self.flush();
    }
}

/// Appends `v` in its shortest round-trip form: Rust's shortest representation, plain decimal
/// for magnitudes in [1e-5, 1e16) (and zero), scientific otherwise (where plain decimal would
/// spell out long runs of zeros).
fn write_round_trip(out: &mut String, v: f64) {
    let magnitude = v.abs();
    // Writing to a String cannot fail.
    let _ = if magnitude == 0.0 || (1e-5..1e16).contains(&magnitude) {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

/// A CSV failure on `path` as an I/O error naming it.
fn csv_error(path: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(source) => io_error(path, source),
        other => io_failure(path, format!("{other:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_form_parses_back_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            -2.5e-7,
            1e-5,
            9.999e15,
            1e16,
            6.02214076e23,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
        ] {
            let mut s = String::new();
            write_round_trip(&mut s, v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} written as {s}");
            assert!(s.len() <= 24, "{v} written as {s}");
        }
    }
}
