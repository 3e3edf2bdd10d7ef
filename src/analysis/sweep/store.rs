//! A sweep shard on disk, written so that a killed run loses no finished cell: every cell is
//! appended to the shard's CSV and flushed as it completes, and a resumed run reuses every
//! complete row of the file and computes only the missing cells.
//!
//! Files of a shard (named by [`Shard::csv_name`]): the CSV (header
//! [`csv_columns`](super::csv_columns), one row per cell) and beside it the metadata `.json`:
//! the axes, the shard, the settings, a fingerprint of everything that determines a cell's
//! result, and, once the shard is complete, `"complete": true` and the cells that failed with
//! the reason. While the shard runs, the rows are in the order the cells finished; the
//! complete shard is rewritten sorted by `(j, i)`, so the finished file does not depend on
//! the threads, on interruptions or on resumption: it is bitwise that of an uninterrupted run.
//!
//! A resumed run reuses a row only when the metadata's fingerprint is this sweep's, the row
//! names a cell of this shard at bitwise its grid coordinates, and it has exponents (a failed
//! cell is recomputed, so that its reason is recorded again). A last line cut off by the kill
//! (no newline) is dropped and recomputed.

use super::{
    Cell, LOST_CONTROL_COLUMN, Row, Shard, ShardTable, Sweep, csv_columns, shard_fingerprint,
};
use crate::error::{Error, Result};
use crate::output::{TimeSeriesWriter, write_json};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What [`Sweep::run_to_dir`] did.
#[derive(Clone, Debug)]
pub struct ShardRun {
    /// Every cell of the shard, sorted by `(j, i)`.
    pub cells: Vec<Cell>,
    /// How many of them were reused from an earlier run.
    pub reused: usize,
    /// The CSV file.
    pub csv: PathBuf,
    /// The metadata file beside it.
    pub metadata: PathBuf,
}

impl Cell {
    /// The cell of a CSV row written by [`Cell::csv_row`] with `k` exponents (`None` if the
    /// row is not one). The exponents are the leading non-empty fields; the failure reason
    /// is not in the row.
    pub fn from_row(row: &Row, k: usize) -> Option<Cell> {
        if row.len() != 5 + k {
            return None;
        }
        let index = |v: Option<f64>| {
            v.filter(|v| *v >= 0.0 && v.fract() == 0.0 && *v < 1e15)
                .map(|v| v as usize)
        };
        Some(Cell {
            i: index(row[0])?,
            j: index(row[1])?,
            x: row[2]?,
            y: row[3]?,
            exponents: row[4..4 + k].iter().map_while(|v| *v).collect(),
            lost_control: row[4 + k],
            failure: None,
        })
    }
}

impl Sweep {
    /// A fingerprint of everything that determines the cells of `shard` (base scenario,
    /// axes, settings), the same for the same binary and inputs.
    pub fn fingerprint(&self, shard: Shard) -> String {
        let mut h = DefaultHasher::new();
        format!(
            "{:?}|{:?}|{:?}|{:?}|{shard:?}",
            self.base, self.x, self.y, self.options
        )
        .hash(&mut h);
        format!("{:016x}", h.finish())
    }

    /// The metadata of `shard`; `cells` (when complete) adds the completion record.
    fn metadata(&self, shard: Shard, cells: Option<&[Cell]>) -> serde_json::Value {
        let axis = |a: &super::Axis| serde_json::json!({"name": a.name, "min": a.min, "max": a.max, "count": a.count});
        let mut m = serde_json::json!({
            "x": axis(&self.x),
            "y": axis(&self.y),
            "shard": shard.index,
            "shards": shard.count,
            "scenario": self.base.name,
            "t_end": self.options.t_end,
            "k": self.k(),
            "stop_at_lost_control": self.options.stop_at_envelope,
            "options": self.options,
            "fingerprint": self.fingerprint(shard),
            "complete": cells.is_some(),
        });
        if let Some(cells) = cells {
            let failed: Vec<_> = cells
                .iter()
                .filter_map(|c| {
                    c.failure.as_ref().map(|why| {
                        serde_json::json!({"i": c.i, "j": c.j, "x": c.x, "y": c.y, "reason": why})
                    })
                })
                .collect();
            m["cells"] = cells.len().into();
            m["lost_control"] = cells
                .iter()
                .filter(|c| c.lost_control.is_some())
                .count()
                .into();
            m["failed"] = failed.into();
        }
        m
    }

    /// Exponents per cell.
    fn k(&self) -> usize {
        self.options.k.unwrap_or(1)
    }

    /// The complete cells of an existing shard file that this sweep can reuse.
    fn reusable(&self, shard: Shard, csv: &Path, metadata: &Path) -> Result<Vec<Cell>> {
        if !csv.exists() {
            return Ok(Vec::new());
        }
        let table = ShardTable::read(csv)?;
        if table.rows.is_empty() {
            // nothing to reuse (a run stopped before its first cell, whatever metadata is there)
            return Ok(Vec::new());
        }
        let text = std::fs::read_to_string(metadata).map_err(|e| Error::Io {
            path: metadata.display().to_string(),
            source: e,
        })?;
        let written = shard_fingerprint(&text, &metadata.display().to_string())?;
        if written.as_deref() != Some(self.fingerprint(shard).as_str()) {
            return Err(Error::input(
                "--resume",
                format!(
                    "{} was written by a different sweep (other axes, settings, scenario or \
                     program version): choose another --out or run without --resume",
                    csv.display()
                ),
            ));
        }
        let k = self.k();
        if table.header != csv_columns(&self.x.name, &self.y.name, k) {
            return Err(Error::input(
                "--resume",
                format!("{}: columns differ from this sweep's", csv.display()),
            ));
        }
        let mut seen = BTreeMap::new();
        for row in &table.rows {
            let Some(c) = Cell::from_row(row, k) else {
                continue;
            };
            let on_grid = c.i < self.x.count
                && c.j < self.y.count
                && shard.contains(c.i, c.j, self.x.count)
                && c.x.to_bits() == self.x.value(c.i).to_bits()
                && c.y.to_bits() == self.y.value(c.j).to_bits();
            if on_grid && !c.exponents.is_empty() {
                seen.entry((c.j, c.i)).or_insert(c);
            }
        }
        Ok(seen.into_values().collect())
    }

    /// Computes shard `shard` of the map into `dir` (see the module docs): each finished
    /// cell appended to the CSV and flushed; with `resume`, the complete cells of an existing
    /// file of the same sweep reused. `progress(done, total)` is called as cells finish (from
    /// worker threads). The caller checks the sweep first ([`Sweep::check`]).
    pub fn run_to_dir(
        &self,
        shard: Shard,
        dir: &Path,
        resume: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<ShardRun> {
        let csv = dir.join(shard.csv_name());
        let metadata = csv.with_extension("json");
        let reused = if resume {
            self.reusable(shard, &csv, &metadata)?
        } else {
            Vec::new()
        };
        let columns = csv_columns(&self.x.name, &self.y.name, self.k());
        // the reused rows first, into a new file that replaces the old one only when written
        let writer = rewrite(&csv, &columns, &reused)?;
        write_json(&metadata, &self.metadata(shard, None))?;
        let have: std::collections::BTreeSet<(usize, usize)> =
            reused.iter().map(|c| (c.i, c.j)).collect();
        let missing: Vec<(usize, usize)> = self
            .shard_cells(shard.index, shard.count)
            .into_iter()
            .filter(|ij| !have.contains(ij))
            .collect();
        let total = reused.len() + missing.len();
        let done = AtomicUsize::new(reused.len());
        let writer = Mutex::new(writer);
        let k = self.k();
        let mut cells: Vec<Cell> = missing
            .par_iter()
            .map(|&(i, j)| {
                let c = self.cell(i, j)?;
                writer
                    .lock()
                    .map_err(|_| Error::input_line("a sweep thread failed"))?
                    .push_optional(&c.csv_row(k))?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                Ok(c)
            })
            .collect::<Result<Vec<_>>>()?;
        writer
            .into_inner()
            .map_err(|_| Error::input_line("a sweep thread failed"))?
            .finish()?;
        cells.extend(reused.iter().cloned());
        cells.sort_by_key(|c| (c.j, c.i));
        rewrite(&csv, &columns, &cells)?.finish()?;
        write_json(&metadata, &self.metadata(shard, Some(&cells)))?;
        Ok(ShardRun {
            cells,
            reused: reused.len(),
            csv,
            metadata,
        })
    }
}

/// Writes `columns` and the rows of `cells` to a temporary file beside `csv`, flushed, and
/// moves it over `csv` (so the old file stays whole until the new one is); returns the writer,
/// which goes on appending to `csv` and flushes after every row.
fn rewrite(csv: &Path, columns: &[String], cells: &[Cell]) -> Result<TimeSeriesWriter> {
    let k = columns.len() - 5;
    debug_assert_eq!(
        columns.last().map(String::as_str),
        Some(LOST_CONTROL_COLUMN)
    );
    let tmp = csv.with_extension("csv.partial");
    let mut w = TimeSeriesWriter::create(&tmp, columns)?.with_flush_rows(1);
    for c in cells {
        w.push_optional(&c.csv_row(k))?;
    }
    w.rename(csv)?;
    Ok(w)
}
