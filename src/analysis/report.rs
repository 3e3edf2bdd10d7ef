//! Writing a spectrum: `spectrum.json`, the figures (convergence of the exponents, the
//! paper's Figs. 3–6, and the attribution of each exponent to state coordinates) and the
//! interactive report.

use crate::error::Result;
use crate::lyapunov::{LyapunovOptions, Spectrum};
use crate::output::report::{
    HeatmapData, Page, PageKind, decimation, display_values, write_report, y_range_from,
};
use crate::output::{
    Heatmap, ImageFormat, Line, MapKind, Outputs, Panel, plot_heatmap, plot_panels, write_json,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `spectrum.json`: the spectrum with what was analysed and how.
#[derive(Clone, Debug, Serialize)]
pub struct SpectrumReport<'a> {
    /// What was analysed (scenario or system name).
    pub system: String,
    /// The engine settings.
    pub options: &'a LyapunovOptions,
    /// For the states named in the paper's figures (φ, θ, ψ, a), the exponent whose Lyapunov
    /// vector puts the largest weight on that state: "the exponent of the pitch angle".
    pub exponent_of_state: BTreeMap<String, f64>,
    /// The spectrum.
    #[serde(flatten)]
    pub spectrum: &'a Spectrum,
}

impl<'a> SpectrumReport<'a> {
    /// The report of spectrum `s` of `system` computed with `options`.
    pub fn new(system: &str, s: &'a Spectrum, options: &'a LyapunovOptions) -> Self {
        let mut by_state = BTreeMap::new();
        for st in paper_states(s) {
            if let Some(i) = exponent_index_of_state(s, st) {
                by_state.insert(st.to_string(), s.exponents[i]);
            }
        }
        SpectrumReport {
            system: system.to_string(),
            options,
            exponent_of_state: by_state,
            spectrum: s,
        }
    }
}

/// The states whose exponents the paper's figures show: the Euler angles and the joint
/// angle(s), `a` for the paper's arm, `q_<joint>` for several joints.
fn paper_states(s: &Spectrum) -> Vec<&str> {
    let joints = s
        .state_names
        .iter()
        .filter(|n| n.starts_with("q_") && !n.starts_with("q_d_"))
        .map(String::as_str);
    ["phi", "theta", "psi", "a"]
        .into_iter()
        .chain(joints)
        .collect()
}

/// The index of the exponent whose vector puts the largest weight on `state`.
pub fn exponent_index_of_state(s: &Spectrum, state: &str) -> Option<usize> {
    let weight = |i: usize| {
        s.attribution[i]
            .weights
            .iter()
            .find(|w| w.state == state)
            .map(|w| w.weight)
            .unwrap_or(0.0)
    };
    (0..s.attribution.len())
        .filter(|&i| weight(i) > 0.0)
        .max_by(|&a, &b| weight(a).total_cmp(&weight(b)))
}

/// Writes `spectrum.json`, the figures `convergence`, `convergence_states` (the exponents of
/// φ, θ, ψ and the joint, paper Figs. 3–6, when those states exist) and `attribution` in the
/// format of `outputs.figures`, and `report.html` (with `outputs.report`) into `dir`;
/// returns the files.
pub fn write_spectrum(
    dir: &Path,
    system: &str,
    s: &Spectrum,
    options: &LyapunovOptions,
    outputs: &Outputs,
) -> Result<Vec<PathBuf>> {
    let report = SpectrumReport::new(system, s, options);
    let mut files = vec![dir.join("spectrum.json")];
    write_json(&files[0], &report)?;
    if s.history.t.is_empty() {
        return Ok(files);
    }
    if let Some(format) = outputs.figures {
        files.extend(write_spectrum_figures(dir, system, s, format)?);
    }
    if outputs.report {
        let path = dir.join("report.html");
        write_report(&path, &spectrum_page(system, s))?;
        files.push(path);
    }
    Ok(files)
}

/// The legend entry of exponent `i`: its value and dominant state.
fn exponent_label(s: &Spectrum, i: usize) -> String {
    format!(
        "λ{} = {:.4} ({})",
        i + 1,
        s.exponents[i],
        s.attribution
            .get(i)
            .map(|a| a.dominant.as_str())
            .unwrap_or("")
    )
}

/// The running estimate of exponent `i` over the history.
fn exponent_series(s: &Spectrum, i: usize) -> Vec<f64> {
    s.history.exponents.iter().map(|row| row[i]).collect()
}

/// Where the vertical range of a convergence plot starts: after the first tenth of the run,
/// whose short averages would set the scale otherwise.
fn y_range_start(s: &Spectrum) -> f64 {
    let t = &s.history.t;
    match (t.first(), t.last()) {
        (Some(a), Some(b)) => a + 0.1 * (b - a),
        _ => 0.0,
    }
}

/// The attribution heatmap: the weight of each state (rows, named, the first on top) in each
/// exponent's vector (columns).
fn attribution_map(system: &str, s: &Spectrum) -> Heatmap {
    let n = s.state_names.len();
    let k = s.exponents.len();
    // rows: states, columns: exponents
    let mut values = vec![0.0; n * k];
    for (i, a) in s.attribution.iter().enumerate() {
        for w in &a.weights {
            if let Some(c) = s.state_names.iter().position(|x| *x == w.state) {
                values[(n - 1 - c) * k + i] = w.weight;
            }
        }
    }
    Heatmap {
        title: format!("{system}: attribution of the exponents to the states"),
        x_label: "exponent (1 = largest)".into(),
        y_label: "state".into(),
        value_label: "weight in the Lyapunov vector".into(),
        x: (1..=k).map(|c| c as f64).collect(),
        y: (0..n).map(|c| c as f64).collect(),
        values,
        contour_zero: false,
        x_names: (1..=k).map(|c| format!("λ{c}")).collect(),
        y_names: s.state_names.iter().rev().cloned().collect(),
        map: MapKind::Sequential,
        ..Heatmap::default()
    }
}

/// Draws the convergence, per-state convergence and attribution figures in `format`.
fn write_spectrum_figures(
    dir: &Path,
    system: &str,
    s: &Spectrum,
    format: ImageFormat,
) -> Result<Vec<PathBuf>> {
    let ext = format.extension();
    let mut files = Vec::new();
    let k = s.exponents.len();
    let from = y_range_start(s);
    let mut p = Panel::new("running estimates", "t [s]", "λ [1/s]").with_y_range_from(from);
    for i in 0..k {
        p = p.with_line(Line::new(
            exponent_label(s, i),
            s.history.t.clone(),
            exponent_series(s, i),
        ));
    }
    let path = dir.join(format!("convergence.{ext}"));
    plot_panels(
        &path,
        &format!("{system}: convergence of the Lyapunov exponents"),
        &[p],
        1,
        (1400, 900),
    )?;
    files.push(path);
    let present: Vec<(&str, usize)> = paper_states(s)
        .into_iter()
        .filter_map(|st| exponent_index_of_state(s, st).map(|i| (st, i)))
        .collect();
    if !present.is_empty() {
        let panels: Vec<Panel> = present
            .iter()
            .map(|&(st, i)| {
                Panel::new(format!("exponent of {st}"), "t [s]", "λ [1/s]")
                    .with_line(Line::new(
                        exponent_label(s, i),
                        s.history.t.clone(),
                        exponent_series(s, i),
                    ))
                    .with_y_range_from(from)
            })
            .collect();
        let path = dir.join(format!("convergence_states.{ext}"));
        plot_panels(
            &path,
            &format!("{system}: exponents of roll, pitch, yaw and joint (paper Figs. 3–6)"),
            &panels,
            2,
            (1400, 900),
        )?;
        files.push(path);
    }
    let path = dir.join(format!("attribution.{ext}"));
    let size = (
        1400,
        (300 + 34 * s.state_names.len() as u32).clamp(600, 1400),
    );
    plot_heatmap(&path, &attribution_map(system, s), size)?;
    files.push(path);
    Ok(files)
}

/// One row of the report's spectrum table.
#[derive(Serialize)]
struct ExponentRow {
    name: String,
    value: f64,
    dominant: String,
    weights: String,
}

/// The data of a spectrum's report page.
#[derive(Serialize)]
struct SpectrumData {
    t: Vec<Option<f32>>,
    exponents: Vec<Vec<Option<f32>>>,
    labels: Vec<String>,
    y_range: [f64; 2],
    y_range_from: f64,
    table: Vec<ExponentRow>,
    attribution: Option<HeatmapData>,
    sum: f64,
    trace: Option<f64>,
    kaplan_yorke: f64,
}

/// Most points of a convergence curve in the report.
const REPORT_POINTS: usize = 2000;

/// The report page of spectrum `s` of `system`.
fn spectrum_page(system: &str, s: &Spectrum) -> Page<SpectrumData> {
    let k = s.exponents.len();
    let idx = decimation(s.history.t.len(), REPORT_POINTS);
    let pick = |v: &[f64]| -> Vec<f64> { idx.iter().map(|&j| v[j]).collect() };
    let series: Vec<Vec<f64>> = (0..k).map(|i| exponent_series(s, i)).collect();
    let from = y_range_start(s);
    let table = (0..k)
        .map(|i| ExponentRow {
            name: format!("λ{}", i + 1),
            value: s.exponents[i],
            dominant: s
                .attribution
                .get(i)
                .map(|a| a.dominant.clone())
                .unwrap_or_default(),
            weights: s
                .attribution
                .get(i)
                .map(|a| {
                    a.weights
                        .iter()
                        .take(3)
                        .map(|w| format!("{} {:.2}", w.state, w.weight))
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .unwrap_or_default(),
        })
        .collect();
    let mut notes = vec![format!(
        "{k} exponents averaged over {} s ({} QR steps).",
        s.averaging_time, s.qr_steps
    )];
    if idx.len() < s.history.t.len() {
        notes.push(format!(
            "The convergence plot shows {} of the {} points of spectrum.json's history.",
            idx.len(),
            s.history.t.len()
        ));
    }
    if let Some(l) = &s.lost_control {
        notes.push(format!(
            "The vehicle lost control at t = {:.4} s ({}); the exponents average up to then.",
            l.t, l.reason
        ));
    }
    Page {
        title: format!("muav lyapunov: {system}"),
        kind: PageKind::Lyapunov,
        notes,
        data: SpectrumData {
            t: display_values(&pick(&s.history.t)),
            exponents: series.iter().map(|v| display_values(&pick(v))).collect(),
            labels: (0..k).map(|i| exponent_label(s, i)).collect(),
            y_range: y_range_from(&s.history.t, &series, from),
            y_range_from: from,
            table,
            attribution: (!s.attribution.is_empty())
                .then(|| HeatmapData::new(&attribution_map(system, s), false)),
            sum: s.sum,
            trace: s.trace_average,
            kaplan_yorke: s.kaplan_yorke_dimension,
        },
    }
}
