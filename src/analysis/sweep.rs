//! Stability maps: the maximal Lyapunov exponent (or the full spectrum) of a scenario's closed
//! loop over a grid of two parameters, in parallel (rayon), in shards that a cluster job
//! array can compute separately ([`Shard`]; [`Sweep::run_to_dir`] writes each finished cell
//! at once and resumes an interrupted shard) and [`merge_files`] combines ([`ShardTable`] reads a
//! shard's CSV back).
//!
//! The default map is the paper's question made quantitative: arm-motion amplitude A (rad)
//! × angular frequency Ω (rad/s) of the joint reference `a_d = A sin(Ω t)` on `lyapunov-sine`.
//! A sampled-data loop (`controller.rate`, MPC) is mapped by the exponents of the product of
//! its period maps, the continuous loop's settings of the cells other than the times unused.

use super::Target;
use crate::cancel::Cancel;
use crate::closed_loop::JointReferenceMode;
use crate::control::Signal;
use crate::error::{Error, Result};
use crate::lyapunov::{AdSystem, LyapunovOptions, TangentScheme, lyapunov_spectrum};
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

mod check;
mod map;
mod merge;
mod shard;
mod store;
pub use map::{MergeWritten, map_heatmap, merge_to_dir, write_map};
pub use merge::{MapGrid, MergedMap, merge_files, run_label};
pub use shard::Shard;
pub use store::ShardRun;
mod table;
pub use table::{ShardTable, grid_size, shard_complete, shard_fingerprint};

/// A parameter a sweep can vary, by name.
pub const PARAMETERS: [(&str, &str); 9] = [
    (
        "amplitude",
        "amplitude A (rad) of the joint reference a_d = A sin(Ω t) + offset",
    ),
    (
        "angular_frequency",
        "angular frequency Ω = 2π f (rad/s) of the joint reference (alias: frequency)",
    ),
    (
        "arm_mass",
        "arm link mass m2 (kg) of the first link; arm_mass.JOINT for the link a joint carries",
    ),
    (
        "attitude_kp",
        "attitude-loop proportional gain (all three angles)",
    ),
    (
        "attitude_kd",
        "attitude-loop derivative gain (all three angles)",
    ),
    (
        "joint_kp",
        "joint-loop proportional gain (all joints; joint_kp.JOINT for one)",
    ),
    (
        "joint_kd",
        "joint-loop derivative gain (all joints; joint_kd.JOINT for one)",
    ),
    ("position_kp", "horizontal position-loop proportional gain"),
    ("wall_stiffness", "wall stiffness k_e (N/m)"),
];

/// An axis label with the unit for a parameter name (the name itself if unknown).
pub fn parameter_label(name: &str) -> String {
    match name {
        "amplitude" => "joint amplitude A [rad]".into(),
        "angular_frequency" | "frequency" => "joint angular frequency Ω [rad/s]".into(),
        "arm_mass" => "arm mass m2 [kg]".into(),
        "attitude_kp" => "attitude Kp [1/s²]".into(),
        "attitude_kd" => "attitude Kd [1/s]".into(),
        "joint_kp" => "joint Kp [N·m/rad]".into(),
        "joint_kd" => "joint Kd [N·m·s/rad]".into(),
        "position_kp" => "position Kp [1/s²]".into(),
        "wall_stiffness" => "wall stiffness k_e [N/m]".into(),
        other => other.into(),
    }
}

/// The first joint's sine reference (made a sine if it is another signal).
fn joint_sine<'a>(sc: &'a mut Scenario, name: &str) -> Result<&'a mut Signal> {
    match &mut sc.system.options.joint_reference {
        JointReferenceMode::Direct(v) if !v.is_empty() => {
            if !matches!(v[0], Signal::Sine { .. }) {
                v[0] = Signal::Sine {
                    amplitude: 0.0,
                    frequency: 0.0,
                    phase: 0.0,
                    offset: 0.0,
                };
            }
            Ok(&mut v[0])
        }
        _ => Err(Error::input(
            name,
            "needs a scenario with a direct joint reference (e.g. lyapunov-sine)",
        )),
    }
}

/// Sets the named parameter of `sc` to `value`.
pub fn apply_parameter(sc: &mut Scenario, name: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::input(name, "value must be finite"));
    }
    if let Some((base, joint)) = name.split_once('.') {
        return apply_joint_parameter(sc, name, base, joint, value);
    }
    match name {
        "amplitude" => {
            if let Signal::Sine { amplitude, .. } = joint_sine(sc, name)? {
                *amplitude = value;
            }
        }
        "angular_frequency" | "frequency" => {
            // Scenario signals give their frequency in Hz; the sweep's parameter is Ω = 2π f.
            if let Signal::Sine { frequency, .. } = joint_sine(sc, name)? {
                *frequency = value / std::f64::consts::TAU;
            }
        }
        "arm_mass" => {
            let l = sc
                .system
                .model
                .links
                .first_mut()
                .ok_or_else(|| Error::input(name, "the model has no arm"))?;
            l.body.mass = value;
        }
        "attitude_kp" => sc
            .system
            .gains
            .attitude
            .iter_mut()
            .for_each(|p| p.kp = value),
        "attitude_kd" => sc
            .system
            .gains
            .attitude
            .iter_mut()
            .for_each(|p| p.kd = value),
        "joint_kp" => joint_gains(sc)?.iter_mut().for_each(|p| p.kp = value),
        "joint_kd" => joint_gains(sc)?.iter_mut().for_each(|p| p.kd = value),
        "position_kp" => sc.system.gains.position_xy.kp = value,
        "wall_stiffness" => {
            // the wall's and every surface's stiffness; damping and friction stay
            if sc.system.wall.is_none() && sc.system.environment.surfaces.is_empty() {
                return Err(Error::input(name, "the scenario has no wall or surface"));
            }
            if let Some(w) = sc.system.wall {
                sc.system.wall = Some(w.with_stiffness(value)?);
            }
            for s in &mut sc.system.environment.surfaces {
                *s = s.clone().with_law(s.law().with_stiffness(value)?);
            }
        }
        _ => {
            return Err(Error::input(
                "parameter",
                format!(
                    "unknown parameter '{name}' (known: {})",
                    PARAMETERS
                        .iter()
                        .map(|p| p.0)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The scenario's joint gains as one triple per joint (a single triple or the tip rule
/// resolved first), to set one of them.
fn joint_gains(sc: &mut Scenario) -> Result<&mut Vec<crate::control::Pid>> {
    use crate::control::JointGains;
    if !matches!(sc.system.gains.joint, JointGains::Each(_)) {
        let resolved = sc.closed_loop(None)?.joint_gains().clone();
        sc.system.gains.joint = JointGains::Each(resolved.as_slice().to_vec());
    }
    match &mut sc.system.gains.joint {
        JointGains::Each(v) => Ok(v),
        _ => unreachable!("resolved above"),
    }
}

/// A per-joint parameter `base.joint` (`joint_kp.elbow`, `joint_kd.elbow`, `arm_mass.elbow`:
/// the mass of the link the joint carries).
fn apply_joint_parameter(
    sc: &mut Scenario,
    name: &str,
    base: &str,
    joint: &str,
    value: f64,
) -> Result<()> {
    let Some(k) = sc
        .system
        .model
        .links
        .iter()
        .position(|l| l.joint.name == joint)
    else {
        let known: Vec<&str> = sc
            .system
            .model
            .links
            .iter()
            .map(|l| l.joint.name.as_str())
            .collect();
        return Err(Error::input(
            name,
            format!(
                "the model has no joint '{joint}' (joints: {})",
                known.join(", ")
            ),
        ));
    };
    match base {
        "joint_kp" => joint_gains(sc)?[k].kp = value,
        "joint_kd" => joint_gains(sc)?[k].kd = value,
        "arm_mass" => sc.system.model.links[k].body.mass = value,
        _ => {
            return Err(Error::input(
                name,
                "per-joint parameters are joint_kp.JOINT, joint_kd.JOINT and arm_mass.JOINT",
            ));
        }
    }
    Ok(())
}

/// The Lyapunov settings of one sweep cell: `k` exponents over `t_end`, QR every `dt_qr`,
/// without covariant vectors and with a minimal history (a map needs the exponents only),
/// the state at `rtol = atol = 2e-5`, and the Jacobian-free tangent scheme with the tangent
/// vectors at 1e-3 ([`TangentScheme::JacobianFree`]); a run ends where the vehicle loses
/// control ([`LyapunovOptions::stop_at_envelope`], [`Cell::lost_control`]).
///
/// A map needs few exponents, so whole Jacobians are wasted on it, and the Jacobian-free
/// scheme's own tangent steps cost about a fifth less than the augmented scheme's at the same
/// accuracy; the state tolerance keeps a factor of five from where the map starts to change,
/// and ending the tumbling runs saves another fifth (method and figures:
/// `docs/performance.md`).
pub fn cell_options(t_end: f64, transient: f64, dt_qr: f64, k: usize) -> LyapunovOptions {
    LyapunovOptions {
        t_end,
        transient,
        dt_qr,
        k: Some(k),
        clv: false,
        history_max: 2,
        tangent_scheme: TangentScheme::JacobianFree,
        rtol: 2e-5,
        atol: 2e-5,
        tangent_rtol: Some(1e-3),
        tangent_atol: Some(1e-3),
        ..LyapunovOptions::default()
    }
}

/// The settings of a stability map as `muav sweep` (and the Python package) take them; the
/// defaults are those of the flags: 20 s per cell, no transient, QR every 0.01 s, the maximal
/// exponent, the tolerances and scheme of [`cell_options`], runs ending where the vehicle
/// loses control.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// Duration of each run (s).
    pub t_end: f64,
    /// Transient discarded (s).
    pub transient: f64,
    /// QR interval (s).
    pub dt_qr: f64,
    /// Exponents per cell.
    pub k: usize,
    /// Relative and absolute tolerance of the state (`None`: the cell's).
    pub rtol: Option<f64>,
    /// Relative and absolute tolerance of the tangent vectors (`None`: the cell's).
    pub tangent_rtol: Option<f64>,
    /// The tangent scheme (`None`: the cell's).
    pub scheme: Option<TangentScheme>,
    /// End each cell where the vehicle loses control.
    pub stop_at_lost_control: bool,
}

impl Default for SweepSettings {
    fn default() -> Self {
        SweepSettings {
            t_end: 20.0,
            transient: 0.0,
            dt_qr: 0.01,
            k: 1,
            rtol: None,
            tangent_rtol: None,
            scheme: None,
            stop_at_lost_control: true,
        }
    }
}

impl SweepSettings {
    /// The Lyapunov settings of every cell: [`cell_options`] with these overrides.
    pub fn options(&self) -> LyapunovOptions {
        let mut options = cell_options(self.t_end, self.transient, self.dt_qr, self.k);
        if let Some(s) = self.scheme {
            options.tangent_scheme = s;
        }
        if let Some(v) = self.rtol {
            options.rtol = v;
            options.atol = v;
        }
        if let Some(v) = self.tangent_rtol {
            options.tangent_rtol = Some(v);
            options.tangent_atol = Some(v);
        }
        options.stop_at_envelope = self.stop_at_lost_control;
        options
    }
}

/// The parameter's name as the outputs write it: `frequency` is accepted for
/// `angular_frequency` (rad/s), and written out in full so that it is not mistaken for the
/// `frequency` (Hz) of scenario signals.
pub fn canonical_name(name: &str) -> &str {
    if name == "frequency" {
        "angular_frequency"
    } else {
        name
    }
}

/// One axis of the grid: `count` values evenly spaced from `min` to `max`.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Parameter name (see [`PARAMETERS`]).
    pub name: String,
    /// First value.
    pub min: f64,
    /// Last value.
    pub max: f64,
    /// Number of values (≥ 1).
    pub count: usize,
}

impl Axis {
    /// Parses `name:min:max:count`.
    pub fn parse(s: &str, flag: &str) -> Result<Self> {
        let p: Vec<&str> = s.split(':').collect();
        if p.len() != 4 {
            return Err(Error::input(
                flag,
                format!("expected name:min:max:count, got '{s}'"),
            ));
        }
        let num = |v: &str, what: &str| {
            v.parse::<f64>()
                .map_err(|_| Error::input(flag, format!("{what} '{v}' is not a number")))
        };
        let count = p[3]
            .parse::<usize>()
            .map_err(|_| Error::input(flag, format!("count '{}' is not a whole number", p[3])))?;
        let a = Axis {
            name: canonical_name(p[0]).to_string(),
            min: num(p[1], "min")?,
            max: num(p[2], "max")?,
            count,
        };
        if a.count == 0 || !a.min.is_finite() || !a.max.is_finite() {
            return Err(Error::input(flag, "needs finite bounds and count ≥ 1"));
        }
        Ok(a)
    }

    /// The k-th value.
    pub fn value(&self, k: usize) -> f64 {
        if self.count == 1 {
            self.min
        } else {
            self.min + (self.max - self.min) * k as f64 / (self.count - 1) as f64
        }
    }
}

/// A sweep: base scenario, two axes, Lyapunov settings.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The scenario whose closed loop is analysed at every grid point.
    pub base: Scenario,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Lyapunov settings (`k = Some(1)` for the maximal exponent).
    pub options: LyapunovOptions,
}

/// The result at one grid point.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Column index.
    pub i: usize,
    /// Row index.
    pub j: usize,
    /// Parameter values.
    pub x: f64,
    /// Parameter values.
    pub y: f64,
    /// The exponents (descending); empty when the run failed.
    pub exponents: Vec<f64>,
    /// When the vehicle lost control (left the simulator's flight envelope,
    /// [`Envelope`](crate::closed_loop::Envelope)): the time (s). The run ended there and the
    /// exponents are finite-time exponents up to it. `None` when it kept control to the end.
    pub lost_control: Option<f64>,
    /// Why the run failed (no exponents); `None` when it did not.
    pub failure: Option<String>,
}

impl Cell {
    /// The cell's CSV row under [`csv_columns`] with `k` exponents: `i, j, x, y, λ1…λk,
    /// lost_control_s`; a failed run has no exponents, a run that kept control no time.
    pub fn csv_row(&self, k: usize) -> Row {
        let mut row = vec![
            Some(self.i as f64),
            Some(self.j as f64),
            Some(self.x),
            Some(self.y),
        ];
        row.extend((0..k).map(|m| self.exponents.get(m).copied()));
        row.push(self.lost_control);
        row
    }
}

impl Sweep {
    /// The size of the table that shard `shard` writes, for an [`OutputLimit`](crate::output::OutputLimit)
    /// to check before any cell is computed.
    pub fn output_estimate(&self, shard: Shard) -> crate::output::OutputEstimate {
        let cells = self.shard_cells(shard.index, shard.count).len();
        let columns = csv_columns(&self.x.name, &self.y.name, self.options.k.unwrap_or(1)).len();
        crate::output::OutputEstimate::csv(shard.csv_name(), cells as f64, columns)
    }

    /// Grid cell indices of shard `shard` of `shards` (interleaved, for balance).
    pub fn shard_cells(&self, shard: usize, shards: usize) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for j in 0..self.y.count {
            for i in 0..self.x.count {
                if (j * self.x.count + i) % shards == shard {
                    v.push((i, j));
                }
            }
        }
        v
    }

    /// Computes one cell: the spectrum of the closed loop with both parameters set. A run in
    /// which the vehicle loses control ends there (with
    /// [`LyapunovOptions::stop_at_envelope`], the default) and says when; a run that fails
    /// (or loses control within the transient) gives no exponents rather than stopping the
    /// sweep.
    pub fn cell(&self, i: usize, j: usize) -> Result<Cell> {
        let (xv, yv) = (self.x.value(i), self.y.value(j));
        let mut sc = self.base.clone();
        apply_parameter(&mut sc, &self.x.name, xv)?;
        apply_parameter(&mut sc, &self.y.name, yv)?;
        let (exponents, lost_control, failure) = match cell_spectrum(sc, &self.options) {
            Ok(s) => (s.exponents, s.lost_control.map(|l| l.t), None),
            Err(e @ Error::Input { .. }) => return Err(e),
            Err(e) => (Vec::new(), None, Some(e.to_string())),
        };
        Ok(Cell {
            i,
            j,
            x: xv,
            y: yv,
            exponents,
            lost_control,
            failure,
        })
    }

    /// Computes the cells of shard `shard`/`shards` in parallel; `progress(done, total)` is
    /// called as cells finish (from worker threads).
    pub fn run(
        &self,
        shard: usize,
        shards: usize,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Vec<Cell>> {
        self.run_with(shard, shards, progress, &Cancel::new())
    }

    /// [`Sweep::run`], checking `cancel` before each cell: a raised flag ends the sweep with
    /// [`Error::Interrupted`] once the cells under way are done.
    pub fn run_with(
        &self,
        shard: usize,
        shards: usize,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: &Cancel,
    ) -> Result<Vec<Cell>> {
        if shards == 0 || shard >= shards {
            return Err(Error::input(
                "--shard",
                format!("needs i/N with 0 ≤ i < N (got {shard}/{shards})"),
            ));
        }
        // check the parameters once before the parallel run
        let mut probe = self.base.clone();
        apply_parameter(&mut probe, &self.x.name, self.x.min)?;
        apply_parameter(&mut probe, &self.y.name, self.y.min)?;
        self.options
            .check(Target::ClosedLoop(Box::new(probe)).dim()?)?;
        let cells = self.shard_cells(shard, shards);
        let total = cells.len();
        let done = AtomicUsize::new(0);
        let mut out: Vec<Cell> = cells
            .par_iter()
            .map(|&(i, j)| {
                cancel.check()?;
                let c = self.cell(i, j);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                c
            })
            .collect::<Result<Vec<_>>>()?;
        out.sort_by_key(|c| (c.j, c.i));
        Ok(out)
    }
}

/// The spectrum of one cell's closed loop `sc`: of the continuous loop, or, for a
/// sampled-data loop (`controller.rate`, MPC), of the product of its period maps.
fn cell_spectrum(sc: Scenario, options: &LyapunovOptions) -> Result<crate::lyapunov::Spectrum> {
    if sc.system.options.rate > 0.0 {
        return Target::ClosedLoop(Box::new(sc)).spectrum(options, &mut |_| Ok(()));
    }
    let sys = sc.continuous_closed_loop("a stability map")?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    lyapunov_spectrum(&mut AdSystem::new(sys), &x0, options)
}

/// One row of a sweep table, a value per column (`None`: an empty field).
pub type Row = Vec<Option<f64>>;

/// Name of the CSV column of the time at which the vehicle lost control.
pub const LOST_CONTROL_COLUMN: &str = "lost_control_s";

/// Column names of a sweep CSV with `k` exponents: `i, j, x, y, lambda1…lambdak,
/// lost_control_s` (see [`Cell::csv_row`]).
pub fn csv_columns(x: &str, y: &str, k: usize) -> Vec<String> {
    let mut c = vec![
        "i".to_string(),
        "j".to_string(),
        x.to_string(),
        y.to_string(),
    ];
    c.extend((1..=k).map(|m| format!("lambda{m}")));
    c.push(LOST_CONTROL_COLUMN.to_string());
    c
}

/// Merges shard tables (rows `i, j, x, y, …`, any order; empty fields `None`) into one
/// complete grid of `nx × ny` cells; missing or duplicate cells are errors.
///
/// Memory grows with the rows read, never with the grid size the metadata claims, so a
/// corrupt count cannot make the merge allocate more than the shards hold.
pub fn merge_shards(rows: &[Row], nx: usize, ny: usize) -> Result<Vec<Row>> {
    let mut cells = std::collections::BTreeMap::new();
    for r in rows {
        let (Some(&Some(ri)), Some(&Some(rj))) = (r.first(), r.get(1)) else {
            return Err(Error::input("shard", "row without its cell indices i, j"));
        };
        if r.len() < 4 {
            return Err(Error::input("shard", "row has fewer than 4 columns"));
        }
        let (i, j) = (ri as usize, rj as usize);
        if ri != i as f64 || rj != j as f64 || i >= nx || j >= ny {
            return Err(Error::input(
                "shard",
                format!("cell ({ri}, {rj}) is outside the {nx}×{ny} grid"),
            ));
        }
        if cells.insert((j, i), r).is_some() {
            return Err(Error::input(
                "shard",
                format!("cell ({i}, {j}) appears twice"),
            ));
        }
    }
    // Cells are unique and inside the grid, so the grid is complete exactly when their
    // count is nx·ny; otherwise the first gap in (j, i) order names a missing cell.
    if nx.checked_mul(ny) != Some(cells.len()) {
        let first_missing = cells
            .keys()
            .map(|&(j, i)| j.saturating_mul(nx).saturating_add(i))
            .enumerate()
            .find(|&(k, cell)| k != cell)
            .map_or(cells.len(), |(k, _)| k);
        return Err(Error::input(
            "shard",
            format!(
                "cell ({}, {}) is missing: merge every shard",
                first_missing % nx,
                first_missing / nx
            ),
        ));
    }
    Ok(cells.into_values().cloned().collect())
}
