//! The interactive HTML reports (`report.html`) that `muav simulate`, `muav lyapunov` and
//! `muav sweep` write beside their other outputs.
//!
//! A report is one self-contained file that opens offline in any current browser: the page
//! (`assets/report/`), the data as JSON, uPlot for the interactive plots and, for a
//! simulation's 3-D animation, three.js (both vendored in `assets/js/` with their licences)
//! are all inlined; nothing is fetched. The layers above fill a [`Page`] with what they
//! computed; this module only assembles the file.

use std::path::Path;

use serde::Serialize;

use super::files::{create_parent_dirs, io_failure};
use crate::error::Result;

/// The report page (HTML with placeholders), its style and its script.
const TEMPLATE: &str = include_str!("../../assets/report/report.html");
const STYLE: &str = include_str!("../../assets/report/report.css");
const SCRIPT: &str = include_str!("../../assets/report/report.js");
/// uPlot 1.6 (MIT), the interactive plots.
const UPLOT_JS: &str = include_str!("../../assets/js/uplot.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/js/uplot.min.css");
/// three.js (MIT), bundled to what the 3-D animation uses.
const THREE_JS: &str = include_str!("../../assets/js/three.min.js");

/// What a report shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PageKind {
    /// A simulation: 3-D animation, time series, summary table.
    Simulate,
    /// A Lyapunov spectrum: convergence, attribution, table.
    Lyapunov,
    /// A stability map.
    Sweep,
}

/// One report: its title, kind and data (read by `assets/report/report.js`).
#[derive(Clone, Debug, Serialize)]
pub struct Page<T: Serialize> {
    /// Page title.
    pub title: String,
    /// What the page shows.
    pub kind: PageKind,
    /// Sentences shown under the title (what was run, how the data were thinned).
    pub notes: Vec<String>,
    /// The kind's data.
    pub data: T,
}

/// JSON text that is safe inside a `<script>` element: no `</` can close it early.
fn script_safe_json(value: &impl Serialize) -> Result<String> {
    let json = serde_json::to_string(value)
        .map_err(|e| crate::error::Error::input_line(format!("report data: {e}")))?;
    Ok(json.replace("</", "<\\/"))
}

/// The HTML text of `page`.
pub fn render<T: Serialize>(page: &Page<T>) -> Result<String> {
    let three = if page.kind == PageKind::Simulate {
        THREE_JS
    } else {
        ""
    };
    let title = html_escape(&page.title);
    // The data go in last, so that no placeholder text inside them is replaced.
    Ok(TEMPLATE
        .replace("{{TITLE}}", &title)
        .replace("{{STYLE}}", STYLE)
        .replace("{{UPLOT_CSS}}", UPLOT_CSS)
        .replace("{{UPLOT_JS}}", UPLOT_JS)
        .replace("{{THREE_JS}}", three)
        .replace("{{SCRIPT}}", SCRIPT)
        .replace("{{DATA}}", &script_safe_json(page)?))
}

/// Writes `page` to `path`, creating the parent directories.
pub fn write_report<T: Serialize>(path: &Path, page: &Page<T>) -> Result<()> {
    let html = render(page)?;
    create_parent_dirs(path)?;
    std::fs::write(path, html).map_err(|e| io_failure(path, e.to_string()))
}

/// `text` with the characters that HTML gives a meaning escaped.
fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Values rounded to single precision for display: halves the size of the embedded JSON and
/// is far finer than a screen pixel. Non-finite values become `null` (a gap in a plot).
pub fn display_values(values: &[f64]) -> Vec<Option<f32>> {
    values
        .iter()
        .map(|&v| (v.is_finite() && v.abs() < 1e30).then_some(v as f32))
        .collect()
}

/// The indices of every `stride`-th of `n` samples, with the last always kept, where
/// `stride` is the smallest that leaves at most `max` samples.
pub fn decimation(n: usize, max: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(max.max(2) - 1).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// A heatmap as the page draws it (uPlot axes, cells coloured by the same maps as the
/// figures).
#[derive(Clone, Debug, Serialize)]
pub struct HeatmapData {
    x: Vec<f64>,
    y: Vec<f64>,
    values: Vec<Option<f64>>,
    marked: Vec<bool>,
    x_label: String,
    y_label: String,
    value_label: String,
    x_names: Vec<String>,
    y_names: Vec<String>,
    diverging: bool,
    mark_label: String,
}

impl HeatmapData {
    /// The page's copy of `h`; `diverging` picks the blue–white–red map (else viridis).
    pub fn new(h: &super::Heatmap, diverging: bool) -> Self {
        HeatmapData {
            x: h.x.clone(),
            y: h.y.clone(),
            values: h
                .values
                .iter()
                .map(|v| v.is_finite().then_some(*v))
                .collect(),
            marked: h.marked.clone(),
            x_label: h.x_label.clone(),
            y_label: h.y_label.clone(),
            value_label: h.value_label.clone(),
            x_names: h.x_names.clone(),
            y_names: h.y_names.clone(),
            diverging,
            mark_label: h.mark_label.clone(),
        }
    }
}

/// The vertical range `[lo, hi]` of `series` (each sampled at `xs`) over the samples at
/// x ≥ `x0`, with a 5 % margin: what a plot shows when its first moments would stretch it.
pub fn y_range_from(xs: &[f64], series: &[Vec<f64>], x0: f64) -> [f64; 2] {
    let values = series.iter().flat_map(|s| {
        s.iter()
            .zip(xs)
            .filter(move |(_, x)| **x >= x0)
            .map(|(v, _)| *v)
    });
    let (lo, hi) = super::axis::padded_range(super::axis::extent(values), 0.05);
    [lo, hi]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn libraries_cannot_close_their_script_element() {
        for (name, code) in [("three", THREE_JS), ("uplot", UPLOT_JS), ("report", SCRIPT)] {
            assert!(!code.contains("</script"), "{name} contains </script");
        }
    }

    #[test]
    fn data_cannot_close_the_script_element() {
        let page = Page {
            title: "a <b> & c".into(),
            kind: PageKind::Sweep,
            notes: vec!["</script><script>alert(1)</script>".into()],
            data: 1,
        };
        let html = render(&page).unwrap();
        assert_eq!(
            html.matches("</script>").count(),
            TEMPLATE.matches("</script>").count()
        );
        assert!(html.contains("a &lt;b&gt; &amp; c"));
    }

    #[test]
    fn decimation_keeps_ends_and_bound() {
        assert_eq!(decimation(5, 10), vec![0, 1, 2, 3, 4]);
        let idx = decimation(20_001, 2001);
        assert!(idx.len() <= 2002, "{}", idx.len());
        assert_eq!(idx[0], 0);
        assert_eq!(*idx.last().unwrap(), 20_000);
        assert!(decimation(0, 10).is_empty());
    }
}
