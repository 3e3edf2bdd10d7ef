//! Writing a stability map: its heatmap, `report.html`, and the merge of shard files into
//! one map on disk.

use super::{MapGrid, MergedMap, merge_files, parameter_label};
use crate::error::{Error, Result};
use crate::output::report::{HeatmapData, Page, PageKind, write_report};
use crate::output::{Heatmap, MapKind, Outputs, TimeSeriesWriter, plot_heatmap};
use std::path::{Path, PathBuf};

/// The data of a sweep's report page.
#[derive(serde::Serialize)]
struct SweepData {
    map: HeatmapData,
    lost_control_s: Vec<Option<f64>>,
}

/// The heatmap of the maximal exponent over `grid`, the zero level drawn and the cells where
/// the vehicle lost control marked, on the diverging colour map (white at zero) so that maps
/// of the same exponent compare.
pub fn map_heatmap(grid: &MapGrid) -> Heatmap {
    let (xname, yname) = (grid.x_name.as_str(), grid.y_name.as_str());
    Heatmap {
        title: format!(
            "maximal Lyapunov exponent over {} × {}{}",
            xname.replace('_', " "),
            yname.replace('_', " "),
            if grid.run.is_empty() {
                String::new()
            } else {
                format!(" ({})", grid.run)
            }
        ),
        x_label: parameter_label(xname),
        y_label: parameter_label(yname),
        value_label: "λ1 [1/s]".into(),
        x: grid.xs.clone(),
        y: grid.ys.clone(),
        values: grid.lambda1.clone(),
        contour_zero: true,
        marked: grid.lost.iter().map(Option::is_some).collect(),
        mark_label: "lost control".into(),
        map: MapKind::Diverging,
        ..Heatmap::default()
    }
}

/// Writes the heatmap of `grid` (in the format of `outputs.figures`) and `report.html`
/// (with `outputs.report`) into `dir`, which must exist; returns the files.
pub fn write_map(dir: &Path, grid: MapGrid, outputs: &Outputs) -> Result<Vec<PathBuf>> {
    let h = map_heatmap(&grid);
    let mut files = Vec::new();
    if let Some(format) = outputs.figures {
        let p = dir.join(format!("heatmap.{}", format.extension()));
        plot_heatmap(&p, &h, (1200, 1000))?;
        files.push(p);
    }
    if outputs.report {
        let positive = h.values.iter().filter(|v| **v > 0.0).count();
        let lost_count = grid.lost.iter().filter(|l| l.is_some()).count();
        let page = Page {
            // the figure's title: both parameters, the scenario and the averaging time
            title: format!("muav sweep: {}", h.title),
            kind: PageKind::Sweep,
            notes: vec![format!(
                "{} cells: {positive} with λ1 > 0, {lost_count} where the vehicle lost control (ringed; \
                 their exponent averages up to the loss). Zero level: where λ1 changes sign.",
                h.values.len()
            )],
            data: SweepData {
                map: HeatmapData::new(&h, true),
                lost_control_s: grid.lost,
            },
        };
        let p = dir.join("report.html");
        write_report(&p, &page)?;
        files.push(p);
    }
    Ok(files)
}

/// What [`merge_to_dir`] wrote.
#[derive(Clone, Debug)]
pub struct MergeWritten {
    /// The merged map.
    pub map: MergedMap,
    /// The merged table, `sweep.csv`.
    pub csv: PathBuf,
    /// The heatmap and report written beside it.
    pub files: Vec<PathBuf>,
}

/// Merges the shard CSV `files` ([`merge_files`]) into `dir` (created if missing):
/// `sweep.csv` with every cell, and the heatmap and report of [`write_map`].
pub fn merge_to_dir(files: &[PathBuf], dir: &Path, outputs: &Outputs) -> Result<MergeWritten> {
    let map = merge_files(files)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let csv = dir.join("sweep.csv");
    let mut w = TimeSeriesWriter::create(&csv, &map.header)?;
    for r in &map.rows {
        w.push_optional(r)?;
    }
    w.finish()?;
    let files = write_map(dir, MapGrid::from_merged(&map)?, outputs)?;
    Ok(MergeWritten { map, csv, files })
}
