//! Merging shard files into one map, and the grid a heatmap of a map is drawn from.

use super::{
    Axis, Cell, LOST_CONTROL_COLUMN, Row, ShardTable, grid_size, merge_shards, shard_complete,
};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The shards of a map merged: the header and every cell's row, sorted by `(j, i)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MergedMap {
    /// Column names (the shards').
    pub header: Vec<String>,
    /// One row per cell, row-major with `j` the slow index.
    pub rows: Vec<Row>,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// The base scenario and duration of each run, as the first shard's metadata names
    /// them (`"lyapunov-sine, T = 20 s"`; empty when it does not).
    pub run: String,
}

/// The grid of a map for its heatmap: axis values, the maximal exponent per cell (NaN where
/// a cell has none) and the cells where the vehicle lost control, row-major with y the slow
/// index.
#[derive(Clone, Debug, PartialEq)]
pub struct MapGrid {
    /// Parameter of the x axis.
    pub x_name: String,
    /// Parameter of the y axis.
    pub y_name: String,
    /// Values along x.
    pub xs: Vec<f64>,
    /// Values along y.
    pub ys: Vec<f64>,
    /// λ1 per cell (NaN: none).
    pub lambda1: Vec<f64>,
    /// When the vehicle lost control in the cell (s), `None` where it kept control.
    pub lost: Vec<Option<f64>>,
    /// What each cell ran, for the title (`"lyapunov-sine, T = 20 s"`; may be empty).
    pub run: String,
}

impl MapGrid {
    /// The grid of the cells of a whole map over axes `x` and `y`.
    pub fn from_cells(x: &Axis, y: &Axis, cells: &[Cell]) -> Self {
        let n = x.count * y.count;
        let mut g = MapGrid {
            x_name: x.name.clone(),
            y_name: y.name.clone(),
            xs: (0..x.count).map(|i| x.value(i)).collect(),
            ys: (0..y.count).map(|j| y.value(j)).collect(),
            lambda1: vec![f64::NAN; n],
            lost: vec![None; n],
            run: String::new(),
        };
        for c in cells {
            let k = c.j * x.count + c.i;
            if let Some(l) = c.exponents.first() {
                g.lambda1[k] = *l;
            }
            g.lost[k] = c.lost_control;
        }
        g
    }

    /// The grid of a merged map.
    pub fn from_merged(m: &MergedMap) -> Result<Self> {
        let value = |r: &Row, c: usize| r.get(c).copied().flatten();
        let coordinate = |r: &Row, c: usize| {
            value(r, c)
                .ok_or_else(|| Error::input("shard", format!("a cell has no {}", m.header[c])))
        };
        let lost_column = m.header.iter().position(|h| h == LOST_CONTROL_COLUMN);
        Ok(MapGrid {
            x_name: m.header[2].clone(),
            y_name: m.header[3].clone(),
            xs: (0..m.nx)
                .map(|i| coordinate(&m.rows[i], 2))
                .collect::<Result<_>>()?,
            ys: (0..m.ny)
                .map(|j| coordinate(&m.rows[j * m.nx], 3))
                .collect::<Result<_>>()?,
            lambda1: m
                .rows
                .iter()
                .map(|r| value(r, 4).unwrap_or(f64::NAN))
                .collect(),
            lost: m
                .rows
                .iter()
                .map(|r| lost_column.and_then(|c| value(r, c)))
                .collect(),
            run: m.run.clone(),
        })
    }
}

/// The grid size `(nx, ny)` and completeness recorded in a shard's metadata file.
fn shard_metadata(csv: &Path) -> Result<((usize, usize), bool)> {
    let m = csv.with_extension("json");
    let text = std::fs::read_to_string(&m).map_err(|e| Error::Io {
        path: m.display().to_string(),
        source: e,
    })?;
    let origin = m.display().to_string();
    Ok((grid_size(&text, &origin)?, shard_complete(&text, &origin)?))
}

/// The base scenario and run duration a shard's metadata records, as `"NAME, T = 20 s"`
/// (empty where the metadata lacks them).
fn shard_run(csv: &Path) -> String {
    let text = std::fs::read_to_string(csv.with_extension("json")).unwrap_or_default();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
    match (v["scenario"].as_str(), v["options"]["t_end"].as_f64()) {
        (Some(s), Some(t)) => run_label(s, t),
        _ => String::new(),
    }
}

/// `"NAME, T = 20 s"`: the scenario of a map and the duration of its runs.
pub fn run_label(scenario: &str, t_end: f64) -> String {
    format!("{scenario}, T = {t_end} s")
}

/// Merges shard CSV files (each with its metadata `.json` beside it) into one map; every
/// cell must appear exactly once, and every shard must be complete.
pub fn merge_files(files: &[PathBuf]) -> Result<MergedMap> {
    if files.is_empty() {
        return Err(Error::input("merge", "name the shard CSV files"));
    }
    let mut header: Option<Vec<String>> = None;
    let mut dims: Option<(usize, usize)> = None;
    let mut rows = Vec::new();
    for f in files {
        let (d, complete) = shard_metadata(f)?;
        if !complete {
            return Err(Error::input_line(format!(
                "{}: the shard did not finish (run it again with --resume)",
                f.display()
            )));
        }
        if dims.is_some_and(|d0| d0 != d) {
            return Err(Error::input_line(format!(
                "{}: grid differs from the first shard's",
                f.display()
            )));
        }
        dims = Some(d);
        let t = ShardTable::read(f)?;
        if let Some(line) = t.torn {
            return Err(Error::input_line(format!(
                "{}: line {line} is incomplete (the sweep was interrupted): run the shard again with --resume",
                f.display()
            )));
        }
        if header.as_ref().is_some_and(|h0| *h0 != t.header) {
            return Err(Error::input_line(format!(
                "{}: columns differ from the first shard's",
                f.display()
            )));
        }
        header = Some(t.header);
        rows.extend(t.rows);
    }
    let header = header.unwrap_or_default();
    if header.len() < 5 {
        return Err(Error::input(
            "merge",
            "a sweep CSV has the columns i, j, the two parameters and lambda1 at least",
        ));
    }
    let (nx, ny) = dims.unwrap_or((0, 0));
    let rows = merge_shards(&rows, nx, ny)?;
    Ok(MergedMap {
        header,
        rows,
        nx,
        ny,
        run: shard_run(&files[0]),
    })
}
