//! Writing a scenario's results: `timeseries.csv`, `summary.json`, the paper's figures and
//! the interactive report.

use super::{Scenario, Summary, TimeSeries, run::SampleSink};
use super::{simulate_diagnosed, simulate_with};
use crate::cancel::Cancel;
use crate::closed_loop::ImpedanceMode;
use crate::error::{Error, Result};
use crate::output::{
    ImageFormat, Line, LineStyle, OutputEstimate, Outputs, Panel, SideView, TimeSeriesWriter,
    plot_panels, save_side_view, write_json,
};
use std::path::{Path, PathBuf};

impl SampleSink for TimeSeriesWriter {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        TimeSeriesWriter::push(self, row)
    }
}

/// Most rows kept in memory for the figures: more than a default run's 20 001, and a few
/// dozen per pixel of a 1200-pixel-wide plot.
const PLOT_ROWS: usize = 1 << 15;

/// The rows of a run kept for its figures, in bounded memory: every `stride`-th row, the
/// stride doubling (and every other kept row dropped) whenever more than [`PLOT_ROWS`] would
/// be kept, plus the last row, so a run of any length is drawn from end to end.
struct PlotRows {
    kept: TimeSeries,
    stride: usize,
    seen: usize,
    last: Vec<f64>,
}

impl PlotRows {
    fn new(columns: Vec<String>) -> Self {
        PlotRows {
            kept: TimeSeries::new(columns),
            stride: 1,
            seen: 0,
            last: Vec::new(),
        }
    }

    fn push(&mut self, row: &[f64]) {
        if self.seen.is_multiple_of(self.stride) {
            self.kept.data.extend_from_slice(row);
            if self.kept.len() > PLOT_ROWS {
                let nc = self.kept.columns.len();
                let halved: Vec<f64> = self
                    .kept
                    .data
                    .chunks(nc)
                    .step_by(2)
                    .flatten()
                    .copied()
                    .collect();
                self.kept.data = halved;
                self.stride *= 2;
            }
        }
        self.seen += 1;
        self.last.clear();
        self.last.extend_from_slice(row);
    }

    /// The kept rows with the last row of the run appended if the stride skipped it.
    fn into_series(mut self) -> TimeSeries {
        if self.seen > 0 && !(self.seen - 1).is_multiple_of(self.stride) {
            self.kept.data.extend_from_slice(&self.last);
        }
        self.kept
    }
}

/// Streams rows to a CSV file, keeps a bounded selection of them for the figures (none
/// without figures) and passes the run's progress on as a fraction of all `runs` runs,
/// `done` of which are complete.
struct Tee<'a> {
    csv: TimeSeriesWriter,
    plot: Option<PlotRows>,
    progress: &'a mut dyn FnMut(f64),
    done: usize,
    runs: usize,
}

impl SampleSink for Tee<'_> {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        self.csv.push(row)?;
        if let Some(p) = self.plot.as_mut() {
            p.push(row);
        }
        Ok(())
    }

    fn progress(&mut self, fraction: f64) {
        (self.progress)((self.done as f64 + fraction) / self.runs as f64);
    }
}

/// How [`run_to_dir_with`] writes: which figures and report, and where progress goes.
pub struct DirOptions<'a> {
    /// The figures and report to write.
    pub outputs: &'a Outputs,
    /// Told after every accepted step how far the whole command has got, in [0, 1].
    pub progress: &'a mut dyn FnMut(f64),
}

/// What [`run_to_dir`] wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Run `done` of `runs`: simulates `sc` into the CSV file `csv`.
fn run_one(
    sc: &Scenario,
    compensation: Option<bool>,
    csv: &Path,
    o: &mut DirOptions,
    (done, runs): (usize, usize),
) -> Result<(Summary, TimeSeries)> {
    let sys = sc.closed_loop(compensation)?;
    let columns = super::timeseries_columns(&sys);
    let mut tee = Tee {
        csv: TimeSeriesWriter::create(csv, &columns)?,
        plot: (o.outputs.figures.is_some() || o.outputs.report)
            .then(|| PlotRows::new(columns.clone())),
        progress: &mut *o.progress,
        done,
        runs,
    };
    let r = simulate_diagnosed(sc, compensation, Some(&mut tee), &Cancel::new());
    let flushed = tee.csv.finish();
    let summary = match r {
        Ok(r) => r.summary,
        Err(stopped) => {
            // a diverged run still leaves its summary, with the divergence and its cause
            if let (Some(summary), Some(dir)) = (&stopped.summary, csv.parent()) {
                write_json(dir.join("summary.json"), summary)?;
            }
            return Err(stopped.error);
        }
    };
    flushed?;
    let rows = tee
        .plot
        .map_or_else(|| TimeSeries::new(columns), PlotRows::into_series);
    Ok((summary, rows))
}

/// What [`run_to_dir`] will write for `sc`, estimated before the run: one row per sample
/// (`t_end · output_rate + 1`, twice for the coupling comparison) of every column of
/// [`timeseries_columns`](super::timeseries_columns). Errors: the scenario is invalid.
pub fn output_estimate(sc: &Scenario) -> Result<OutputEstimate> {
    sc.validate()?;
    let columns = super::timeseries_columns(&sc.closed_loop(None)?).len();
    let rows = (sc.t_end * sc.output_rate).floor() + 1.0;
    Ok(if sc.compare_compensation {
        OutputEstimate::csv(
            "timeseries.csv and timeseries_uncompensated.csv",
            2.0 * rows,
            columns,
        )
    } else {
        OutputEstimate::csv("timeseries.csv", rows, columns)
    })
}

/// Runs `sc` and writes `timeseries.csv`, `summary.json`, the figures (in the format of
/// `outputs.figures`, if any) and `report.html` (if `outputs.report`) into `dir`. The
/// `coupling` comparison (paper Fig. 7) runs twice: `timeseries.csv` holds the compensated
/// run, `timeseries_uncompensated.csv` the other. A failing run keeps the CSV rows written up
/// to the failure.
pub fn run_to_dir(sc: &Scenario, dir: &Path, outputs: &Outputs) -> Result<Written> {
    run_to_dir_with(
        sc,
        dir,
        &mut DirOptions {
            outputs,
            progress: &mut |_| {},
        },
    )
}

/// [`run_to_dir`] with its progress reported (see [`DirOptions`]).
pub fn run_to_dir_with(sc: &Scenario, dir: &Path, o: &mut DirOptions) -> Result<Written> {
    let outputs = o.outputs;
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let mut files = vec![dir.join("timeseries.csv")];
    let mut uncompensated = None;
    let (summary, ts) = if sc.compare_compensation {
        let unc_path = dir.join("timeseries_uncompensated.csv");
        let (s_off, ts_off) = run_one(sc, Some(false), &unc_path, o, (0, 2))?;
        files.push(unc_path);
        let (mut s_on, ts_on) = run_one(sc, Some(true), &files[0], o, (1, 2))?;
        s_on.add_comparison(&s_off);
        uncompensated = Some(ts_off);
        (s_on, ts_on)
    } else {
        run_one(sc, None, &files[0], o, (0, 1))?
    };
    files.extend(write_summary_and_figures(
        sc,
        &summary,
        (&ts, uncompensated.as_ref()),
        dir,
        outputs,
    )?);
    Ok(Written { summary, files })
}

/// Writes `summary.json`, the figures (in `outputs.figures`, if any) and `report.html` (if
/// `outputs.report`) of a run of `sc` sampled in `ts` (and, for the coupling comparison, the
/// run without compensation) into `dir`; returns the files.
fn write_summary_and_figures(
    sc: &Scenario,
    summary: &Summary,
    (ts, uncompensated): (&TimeSeries, Option<&TimeSeries>),
    dir: &Path,
    outputs: &Outputs,
) -> Result<Vec<PathBuf>> {
    let sp = dir.join("summary.json");
    write_json(&sp, summary)?;
    let mut files = vec![sp];
    let specs = figure_specs(sc, ts, uncompensated)?;
    if let Some(format) = outputs.figures {
        files.extend(write_figures(&specs, dir, format)?);
        if !sc.system.environment.surfaces.is_empty() {
            let path = dir.join(format!("side_view.{}", format.extension()));
            save_side_view(&path, &final_side_view(sc, ts)?, (900, 700))?;
            files.push(path);
        }
    }
    if outputs.report {
        let path = dir.join("report.html");
        super::report::write_simulate_report(&path, sc, summary, ts, &specs)?;
        files.push(path);
    }
    Ok(files)
}

/// The side view at the end of a run of `sc` sampled in `ts`, with the tip's path and the
/// contact force at the last sample (for scenarios with surfaces, drawn as circles).
fn final_side_view(sc: &Scenario, ts: &TimeSeries) -> Result<SideView> {
    let sys = sc.closed_loop(None)?;
    let n = sys.plant().n_model_state();
    let width = ts.columns.len();
    let rows = ts.len();
    if rows == 0 {
        return Err(Error::input("timeseries", "no samples to draw"));
    }
    let x = &ts.data[(rows - 1) * width + 1..(rows - 1) * width + 1 + n];
    let mut ws = crate::plant::PlantWorkspace::new(sys.plant());
    let obs = sys.plant().observe(x, &mut ws)?;
    let world = |axis: &str| -> Result<Vec<f64>> {
        let tip = ts.column(&format!("tip_{axis}"))?;
        let reference = ts.column(&format!("{axis}_ref"))?;
        Ok(tip.iter().zip(&reference).map(|(a, b)| a + b).collect())
    };
    let (tx, tz) = (world("x")?, world("z")?);
    let t = ts.column("t")?;
    let f_d = match sc.system.options.impedance {
        crate::closed_loop::ImpedanceMode::Force { f_d } => f_d,
        crate::closed_loop::ImpedanceMode::Trajectory => 0.0,
    };
    let extras = super::SideViewExtras {
        time: t[rows - 1],
        station: [0, 1, 2].map(|k| sc.system.references.position[k].eval(t[rows - 1])[0]),
        contact_force: obs.contact.f,
        force_desired: f_d,
        force: [0, 1, 2].map(|k| obs.contact.force[k]),
        trail: tx.iter().zip(&tz).map(|(x, z)| [*x, *z]).collect(),
    };
    Ok(super::side_view(&sys, x, extras))
}

/// What [`simulate_in_memory`] returns: the summary, the samples, and for the coupling
/// comparison the samples of the run without compensation.
#[derive(Clone, Debug)]
pub struct MemoryRun {
    /// The summary (`summary.json`).
    pub summary: Summary,
    /// The samples (`timeseries.csv`).
    pub samples: TimeSeries,
    /// The run without compensation (`timeseries_uncompensated.csv`), if compared.
    pub uncompensated: Option<TimeSeries>,
}

/// Runs `sc` as [`run_to_dir`] does but keeps every sample in memory (no files), checking
/// `cancel` after every step.
pub fn simulate_in_memory(sc: &Scenario, cancel: &Cancel) -> Result<MemoryRun> {
    let one = |compensation: Option<bool>| -> Result<(Summary, TimeSeries)> {
        let sys = sc.closed_loop(compensation)?;
        let mut ts = TimeSeries::new(super::timeseries_columns(&sys));
        let r = simulate_with(sc, compensation, Some(&mut ts), cancel)?;
        Ok((r.summary, ts))
    };
    if sc.compare_compensation {
        let (s_off, ts_off) = one(Some(false))?;
        let (mut summary, samples) = one(Some(true))?;
        summary.add_comparison(&s_off);
        Ok(MemoryRun {
            summary,
            samples,
            uncompensated: Some(ts_off),
        })
    } else {
        let (summary, samples) = one(None)?;
        Ok(MemoryRun {
            summary,
            samples,
            uncompensated: None,
        })
    }
}

/// Writes a run kept in memory as [`run_to_dir`] would have: `timeseries.csv` (and
/// `timeseries_uncompensated.csv`), `summary.json`, and the figures and report `outputs`
/// asks for. Returns the files.
pub fn write_run(
    sc: &Scenario,
    run: &MemoryRun,
    dir: &Path,
    outputs: &Outputs,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let mut files = Vec::new();
    let mut csv = |name: &str, ts: &TimeSeries| -> Result<()> {
        let p = dir.join(name);
        let mut w = TimeSeriesWriter::create(&p, &ts.columns)?;
        for row in ts.data.chunks(ts.columns.len().max(1)) {
            w.push(row)?;
        }
        w.finish()?;
        files.push(p);
        Ok(())
    };
    csv("timeseries.csv", &run.samples)?;
    if let Some(u) = &run.uncompensated {
        csv("timeseries_uncompensated.csv", u)?;
    }
    files.extend(write_summary_and_figures(
        sc,
        &run.summary,
        (&run.samples, run.uncompensated.as_ref()),
        dir,
        outputs,
    )?);
    Ok(files)
}

/// One curve of a figure: a column of a time series (of the run, or of the comparison run
/// without coupling compensation) against time.
#[derive(Clone, Debug)]
pub struct CurveSpec {
    /// Legend entry.
    pub label: String,
    /// Column name in `timeseries.csv`.
    pub column: String,
    /// Drawn dashed (a reference or set point).
    pub dashed: bool,
    /// The values, sampled at the run's times.
    pub values: Vec<f64>,
}

/// One panel of a figure.
#[derive(Clone, Debug)]
pub struct PanelSpec {
    /// Caption.
    pub caption: String,
    /// Vertical axis description with unit.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<CurveSpec>,
}

/// One figure of a simulation (one PNG/SVG/PDF file, one group of plots in the report).
#[derive(Clone, Debug)]
pub struct FigureSpec {
    /// File name without extension.
    pub file: String,
    /// Title.
    pub title: String,
    /// Panels, stacked.
    pub panels: Vec<PanelSpec>,
    /// Nominal size in pixels.
    pub size: (u32, u32),
    /// Sample times of the curves.
    pub t: Vec<f64>,
}

/// A curve of column `col` of `ts`; an error naming the column when the run has none such.
fn curve(ts: &TimeSeries, col: &str, label: &str, dashed: bool) -> Result<CurveSpec> {
    Ok(CurveSpec {
        label: label.to_string(),
        column: col.to_string(),
        dashed,
        values: ts.column(col)?,
    })
}

/// A panel of the curves (the first missing column's error if any is missing).
fn panel(caption: &str, y_label: &str, curves: Vec<Result<CurveSpec>>) -> Result<PanelSpec> {
    Ok(PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        curves: curves.into_iter().collect::<Result<_>>()?,
    })
}

/// The paper's figures for a run of `sc` (sampled in `ts`): position, attitude, thrust, the
/// joint angles and torques of every joint, and — with a wall — the tip and the contact
/// force; with the comparison run `uncompensated`, the pitch with and without compensation.
pub fn figure_specs(
    sc: &Scenario,
    ts: &TimeSeries,
    uncompensated: Option<&TimeSeries>,
) -> Result<Vec<FigureSpec>> {
    let t = ts.column("t")?;
    let touches = sc.system.wall.is_some() || !sc.system.environment.surfaces.is_empty();
    let figures = [
        uncompensated.map(|off| compensation_figure(ts, off, t.len())),
        Some(position_figure(ts)),
        Some(attitude_figure(ts)),
        Some(thrust_figure(ts)),
        touches.then(|| tip_figure(ts)),
        Some(joint_figure(sc, ts)),
        touches.then(|| contact_force_figure(sc, ts, t.len())),
        Some(joint_torque_figure(sc, ts)),
    ];
    figures
        .into_iter()
        .flatten()
        .map(|f| {
            let f = f?;
            Ok(FigureSpec {
                file: f.file.to_string(),
                title: format!("{}: {}", sc.name, f.title),
                panels: f.panels,
                size: (1200, f.height),
                t: t.clone(),
            })
        })
        .collect()
}

/// One figure before it is named after the scenario and given the time axis.
struct Figure {
    file: &'static str,
    title: &'static str,
    panels: Vec<PanelSpec>,
    height: u32,
}

/// Pitch without and with coupling compensation (paper Fig. 7); `off` is the run without,
/// sampled at the same rate over the same interval (`n` samples).
fn compensation_figure(ts: &TimeSeries, off: &TimeSeries, n: usize) -> Result<Figure> {
    let mut p = panel(
        "pitch with and without coupling compensation",
        "θ [rad]",
        vec![curve(ts, "theta", "with compensation", false)],
    )?;
    let mut c = curve(off, "theta", "without compensation", false)?;
    c.column = "theta_uncompensated".into();
    c.values.resize(n, f64::NAN);
    p.curves.insert(0, c);
    Ok(Figure {
        file: "pitch_compensation",
        title: "pitch (paper Fig. 7)",
        panels: vec![p],
        height: 600,
    })
}

/// A panel of the column `c` (shown as `symbol`) against its reference `c_ref`.
fn with_reference(
    ts: &TimeSeries,
    title: &str,
    unit: &str,
    c: &str,
    symbol: &str,
) -> Result<PanelSpec> {
    panel(
        title,
        unit,
        vec![
            curve(ts, c, symbol, false),
            curve(
                ts,
                &format!("{c}_ref"),
                &format!("{symbol} reference"),
                true,
            ),
        ],
    )
}

/// The vehicle position (paper Figs. 10/17).
fn position_figure(ts: &TimeSeries) -> Result<Figure> {
    let panels = ["x", "y", "z"]
        .iter()
        .map(|&c| with_reference(ts, &format!("position {c}"), &format!("{c} [m]"), c, c))
        .collect::<Result<_>>()?;
    Ok(Figure {
        file: "position",
        title: "vehicle position (paper Figs. 10/17)",
        panels,
        height: 1000,
    })
}

/// The vehicle attitude (paper Figs. 11/18).
fn attitude_figure(ts: &TimeSeries) -> Result<Figure> {
    let angles = [
        ("phi", "φ", "roll"),
        ("theta", "θ", "pitch"),
        ("psi", "ψ", "yaw"),
    ];
    let panels = angles
        .iter()
        .map(|&(c, g, what)| {
            with_reference(ts, &format!("{what} {g}"), &format!("{g} [rad]"), c, g)
        })
        .collect::<Result<_>>()?;
    Ok(Figure {
        file: "attitude",
        title: "attitude (paper Figs. 11/18)",
        panels,
        height: 1000,
    })
}

/// Total thrust and the mixer outputs (paper Figs. 12/19) for the paper's four rotors, the
/// body torque for other layouts, and every rotor's thrust.
fn thrust_figure(ts: &TimeSeries) -> Result<Figure> {
    let n_rotors = ts
        .columns
        .iter()
        .filter(|c| c.starts_with("thrust_"))
        .count();
    let middle = if n_rotors == 4 {
        panel(
            "mixer outputs U2, U3, U4 (eq. 4)",
            "U2, U3, U4 [N]",
            vec![
                curve(ts, "U2", "U2 = F2 − F4", false),
                curve(ts, "U3", "U3 = F3 − F1", false),
                // dashed: U4 often lies on U2 (both zero), which shows between the dashes
                curve(ts, "U4", "U4 = F1 − F2 + F3 − F4", true),
            ],
        )?
    } else {
        panel(
            "body torque",
            "τ [N·m]",
            vec![
                curve(ts, "U2", "τ_x", false),
                curve(ts, "U3", "τ_y", false),
                curve(ts, "U4", "τ_z", true),
            ],
        )?
    };
    let rotors = (1..=n_rotors)
        .map(|i| curve(ts, &format!("thrust_{i}"), &format!("F{i}"), i % 2 == 0))
        .collect();
    let panels = vec![
        panel(
            "total thrust U1",
            "U1 [N]",
            vec![curve(ts, "U1", "U1", false)],
        )?,
        middle,
        panel("rotor thrusts", "F_i [N]", rotors)?,
    ];
    let title = if n_rotors == 4 {
        "thrust and U1–U4 (paper Figs. 12/19)"
    } else {
        "thrust, body torque and rotor thrusts"
    };
    Ok(Figure {
        file: "thrust",
        title,
        panels,
        height: 1100,
    })
}

/// The end effector (paper Figs. 13/20): along world x for the paper's arm, along every
/// axis where the run has them.
fn tip_figure(ts: &TimeSeries) -> Result<Figure> {
    let axes: &[&str] = if ts.columns.iter().any(|c| c == "tip_y") {
        &["x", "y", "z"]
    } else {
        &["x"]
    };
    let panels: Vec<PanelSpec> = axes
        .iter()
        .map(|a| {
            panel(
                &format!("tip along world {a} from the position reference"),
                &format!("{a} [m]"),
                vec![
                    curve(
                        ts,
                        &format!("tip_{a}_ref"),
                        &format!("reference {a}_r"),
                        true,
                    ),
                    curve(
                        ts,
                        &format!("tip_{a}_des"),
                        &format!("desired {a}_d = {a}_r + c"),
                        false,
                    ),
                    curve(ts, &format!("tip_{a}"), "actual", false),
                ],
            )
        })
        .collect::<Result<_>>()?;
    let height = 200 + 400 * panels.len() as u32;
    Ok(Figure {
        file: "tip",
        title: "end-effector position (paper Figs. 13/20)",
        panels,
        height,
    })
}

/// The joint angles against their references (paper Figs. 14/21).
fn joint_figure(sc: &Scenario, ts: &TimeSeries) -> Result<Figure> {
    let m = &sc.system.model;
    let panels = (0..m.n_joints())
        .map(|k| {
            let name = &m.links[k].joint.name;
            panel(
                &format!("joint {name}"),
                "q [rad]",
                vec![
                    curve(ts, &m.joint_label(k, "a_ref", "q_ref"), "desired q_d", true),
                    curve(ts, &m.joint_label(k, "a", "q"), "actual q", false),
                ],
            )
        })
        .collect::<Result<_>>()?;
    Ok(Figure {
        file: "joint",
        title: "joint angle (paper Figs. 14/21)",
        panels,
        height: 200 + 400 * m.n_joints().max(1) as u32,
    })
}

/// The contact force, with F_d under force tracking (paper Figs. 15/22); `n` samples.
fn contact_force_figure(sc: &Scenario, ts: &TimeSeries, n: usize) -> Result<Figure> {
    let mut curves = vec![curve(ts, "contact_force", "f", false)];
    if let ImpedanceMode::Force { f_d } = sc.system.options.impedance {
        curves.push(Ok(CurveSpec {
            label: "desired F_d".into(),
            column: "F_d".into(),
            dashed: true,
            values: vec![f_d; n],
        }));
    }
    Ok(Figure {
        file: "contact_force",
        title: "contact force (paper Figs. 15/22)",
        panels: vec![panel("contact force", "f [N]", curves)?],
        height: 600,
    })
}

/// The joint torques (paper Figs. 16/23).
fn joint_torque_figure(sc: &Scenario, ts: &TimeSeries) -> Result<Figure> {
    let m = &sc.system.model;
    let torques: Vec<Result<CurveSpec>> = (0..m.n_joints())
        .map(|k| {
            let label = format!("T {}", m.links[k].joint.name);
            curve(ts, &m.joint_label(k, "joint_torque", "tau"), &label, false)
        })
        .collect();
    Ok(Figure {
        file: "joint_torque",
        title: "joint torque (paper Figs. 16/23)",
        panels: vec![panel("joint torque", "T [N·m]", torques)?],
        height: 600,
    })
}

/// Draws the figures of `specs` into `dir` in `format`; returns the files written.
pub fn write_figures(
    specs: &[FigureSpec],
    dir: &Path,
    format: ImageFormat,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for f in specs {
        let panels: Vec<Panel> = f
            .panels
            .iter()
            .map(|p| {
                let mut panel = Panel::new(&p.caption, "t [s]", &p.y_label);
                for c in &p.curves {
                    let line = Line::new(&c.label, f.t.clone(), c.values.clone());
                    panel = panel.with_line(if c.dashed {
                        line.styled(LineStyle::Dashed)
                    } else {
                        line
                    });
                }
                panel
            })
            .collect();
        let path = dir.join(format!("{}.{}", f.file, format.extension()));
        plot_panels(&path, &f.title, &panels, 1, f.size)?;
        out.push(path);
    }
    Ok(out)
}
