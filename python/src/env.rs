//! The native cores of the Gymnasium environments (`muav/envs/__init__.py` wraps them):
//! `WallContactCore`, one environment, and `WallContactBatchCore`, N environments stepped in
//! parallel in Rust without the GIL, writing into preallocated numpy arrays.

use crate::errors::IntoPyResult;
use crate::scenario::Scenario;
use muav::task::{
    ActionMode, AutoresetMode, BatchOutput, Overrides, Range, Realism, RewardWeights, SensorLevels,
    TaskBatch, TaskConfig, TaskEnv, WallContactTask,
};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::Arc;

/// The settings of the task over the scenario's defaults: a dict with every key (None: the
/// default), as `muav/envs/__init__.py` passes it.
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
pub struct Settings {
    control_period: Option<f64>,
    time_limit: Option<f64>,
    wall_distance: Option<(f64, f64)>,
    stiffness: Option<(f64, f64)>,
    force: Option<(f64, f64)>,
    reward_weights: Option<HashMap<String, Option<f64>>>,
    reward_scale: Option<f64>,
    max_position_error: Option<f64>,
    max_joint_torque: Option<f64>,
    tip_range: Option<f64>,
    force_range: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    observation_noise: Option<HashMap<String, f64>>,
    observation_bias_walk: Option<HashMap<String, f64>>,
    observation_delay: Option<i64>,
    action_delay: Option<i64>,
    motor_time_constant: Option<f64>,
    randomize: Option<HashMap<String, (f64, f64)>>,
}

fn range((lo, hi): (f64, f64)) -> Range {
    Range { lo, hi }
}

fn value_error(field: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {message}"))
}

/// Checks that every key of `given` is in `known`, naming `field`.
fn known_keys<V>(field: &str, given: &HashMap<String, V>, known: &[&str]) -> PyResult<()> {
    let mut unknown: Vec<&String> = given
        .keys()
        .filter(|k| !known.contains(&k.as_str()))
        .collect();
    unknown.sort();
    match unknown.first() {
        None => Ok(()),
        Some(k) => Err(value_error(
            field,
            format!("unknown key \"{k}\" (known: {})", known.join(", ")),
        )),
    }
}

fn reward_weights(w: &mut RewardWeights, given: &HashMap<String, Option<f64>>) -> PyResult<()> {
    let known = [
        "force",
        "band",
        "band_width",
        "station",
        "attitude",
        "action",
        "max_cost_rate",
        "termination_penalty",
    ];
    known_keys("reward_weights", given, &known)?;
    for (k, v) in given {
        if k == "termination_penalty" {
            w.termination_penalty = *v;
            continue;
        }
        let v = v.ok_or_else(|| value_error(&format!("reward_weights.{k}"), "must be a number"))?;
        match k.as_str() {
            "force" => w.force = v,
            "band" => w.band = v,
            "band_width" => w.band_width = v,
            "station" => w.station = v,
            "attitude" => w.attitude = v,
            "action" => w.action = v,
            _ => w.max_cost_rate = v,
        }
    }
    Ok(())
}

fn sensor_levels(field: &str, given: &HashMap<String, f64>) -> PyResult<SensorLevels> {
    let mut s = SensorLevels::default();
    let known = s.named().map(|(n, _)| n);
    known_keys(field, given, &known)?;
    for (k, &v) in given {
        match k.as_str() {
            "attitude" => s.attitude = v,
            "position" => s.position = v,
            "joint" => s.joint = v,
            "gyro" => s.gyro = v,
            "velocity" => s.velocity = v,
            "joint_rate" => s.joint_rate = v,
            _ => s.force = v,
        }
    }
    Ok(s)
}

fn delay(field: &str, v: i64) -> PyResult<usize> {
    usize::try_from(v)
        .ok()
        .filter(|&d| d <= 1000)
        .ok_or_else(|| value_error(field, format!("must be an int in [0, 1000] (got {v})")))
}

fn realism(s: &Settings) -> PyResult<Realism> {
    let mut r = Realism::default();
    if let Some(v) = &s.observation_noise {
        r.observation_noise = sensor_levels("observation_noise", v)?;
    }
    if let Some(v) = &s.observation_bias_walk {
        r.observation_bias_walk = sensor_levels("observation_bias_walk", v)?;
    }
    if let Some(v) = s.observation_delay {
        r.observation_delay = delay("observation_delay", v)?;
    }
    if let Some(v) = s.action_delay {
        r.action_delay = delay("action_delay", v)?;
    }
    r.motor_time_constant = s.motor_time_constant;
    if let Some(given) = &s.randomize {
        let known = r.randomize.named().map(|(n, _)| n);
        known_keys("randomize", given, &known)?;
        let d = &mut r.randomize;
        for (k, &v) in given {
            let v = range(v);
            match k.as_str() {
                "vehicle_mass" => d.vehicle_mass = v,
                "vehicle_inertia" => d.vehicle_inertia = v,
                "arm_mass" => d.arm_mass = v,
                "k_t" => d.k_t = v,
                "k_q" => d.k_q = v,
                _ => d.motor_time_constant = v,
            }
        }
    }
    Ok(r)
}

fn task(
    scenario: Option<&Scenario>,
    mode: &str,
    s: Option<&Bound<'_, PyDict>>,
) -> PyResult<Arc<WallContactTask>> {
    let sc = match scenario {
        Some(sc) => sc.inner.clone(),
        None => muav::scenario::builtin("force-tracking").py()?,
    };
    let mode = ActionMode::parse(mode).py()?;
    let mut c: TaskConfig = WallContactTask::default_config(&sc, mode).py()?;
    let s: Settings = match s {
        Some(d) => d.extract()?,
        None => Settings::default(),
    };
    macro_rules! set {
        ($f:ident) => {
            if let Some(v) = s.$f {
                c.$f = v;
            }
        };
    }
    set!(control_period);
    set!(time_limit);
    set!(max_position_error);
    set!(max_joint_torque);
    set!(tip_range);
    set!(force_range);
    set!(rtol);
    set!(atol);
    if let Some(v) = s.wall_distance {
        c.wall_distance = range(v);
    }
    if let Some(v) = s.stiffness {
        c.stiffness = range(v);
    }
    if let Some(v) = s.force {
        c.force = range(v);
    }
    if let Some(w) = &s.reward_weights {
        reward_weights(&mut c.reward, w)?;
    }
    if let Some(v) = s.reward_scale {
        c.reward.scale = v;
    }
    c.realism = realism(&s)?;
    Ok(Arc::new(WallContactTask::new(&sc, c).py()?))
}

fn overrides(
    wall_distance: Option<f64>,
    stiffness: Option<f64>,
    force_desired: Option<f64>,
) -> Overrides {
    Overrides {
        wall_distance,
        stiffness,
        force_desired,
    }
}

fn levels<'py>(py: Python<'py>, s: &SensorLevels) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in s.named() {
        d.set_item(k, v)?;
    }
    Ok(d)
}

fn describe<'py>(py: Python<'py>, t: &WallContactTask) -> PyResult<Bound<'py, PyDict>> {
    let c = t.config();
    let d = PyDict::new(py);
    d.set_item("action_mode", c.action_mode.name())?;
    d.set_item("control_period", c.control_period)?;
    d.set_item("time_limit", c.time_limit)?;
    d.set_item("max_steps", c.max_steps())?;
    d.set_item("wall_distance", (c.wall_distance.lo, c.wall_distance.hi))?;
    d.set_item("stiffness", (c.stiffness.lo, c.stiffness.hi))?;
    d.set_item("force", (c.force.lo, c.force.hi))?;
    let w = &c.reward;
    let rw = PyDict::new(py);
    for (k, v) in [
        ("force", w.force),
        ("band", w.band),
        ("band_width", w.band_width),
        ("station", w.station),
        ("attitude", w.attitude),
        ("action", w.action),
        ("max_cost_rate", w.max_cost_rate),
        ("termination_penalty", c.termination_penalty()),
    ] {
        rw.set_item(k, v)?;
    }
    d.set_item("reward_weights", rw)?;
    d.set_item("reward_scale", w.scale)?;
    d.set_item("max_position_error", c.max_position_error)?;
    d.set_item("max_joint_torque", c.max_joint_torque)?;
    d.set_item("tip_range", c.tip_range)?;
    d.set_item("force_range", c.force_range)?;
    d.set_item("rtol", c.rtol)?;
    d.set_item("atol", c.atol)?;
    let r = &c.realism;
    d.set_item("observation_noise", levels(py, &r.observation_noise)?)?;
    d.set_item(
        "observation_bias_walk",
        levels(py, &r.observation_bias_walk)?,
    )?;
    d.set_item("observation_delay", r.observation_delay)?;
    d.set_item("action_delay", r.action_delay)?;
    d.set_item("motor_time_constant", r.motor_time_constant)?;
    let rd = PyDict::new(py);
    for (k, v) in r.randomize.named() {
        rd.set_item(k, (v.lo, v.hi))?;
    }
    d.set_item("randomize", rd)?;
    d.set_item("action_names", t.action_names())?;
    d.set_item("neutral_action", t.neutral_action())?;
    d.set_item("observation_names", t.observation_names())?;
    let (lo, hi) = t.observation_bounds();
    d.set_item("observation_low", lo)?;
    d.set_item("observation_high", hi)?;
    Ok(d)
}

/// Whether `dtype` names float32 (true) or float64 (false).
fn single_precision(dtype: &str) -> PyResult<bool> {
    match dtype {
        "float32" => Ok(true),
        "float64" => Ok(false),
        _ => Err(value_error(
            "dtype",
            format!("must be \"float32\" or \"float64\" (got \"{dtype}\")"),
        )),
    }
}

/// A 1-D observation array of `v` in the chosen precision.
fn obs_array<'py>(py: Python<'py>, v: Vec<f64>, f32: bool) -> Bound<'py, PyAny> {
    if f32 {
        v.into_iter()
            .map(|x| x as f32)
            .collect::<Vec<f32>>()
            .into_pyarray(py)
            .into_any()
    } else {
        v.into_pyarray(py).into_any()
    }
}

/// Reads a 1-D or 2-D action array of float32 or float64 into `out`.
fn read_actions(a: &Bound<'_, PyAny>, shape: &[usize], out: &mut Vec<f64>) -> PyResult<()> {
    out.clear();
    let check = |got: &[usize]| -> PyResult<()> {
        if got != shape {
            return Err(value_error(
                "action",
                format!("needs shape {shape:?} (got {got:?})"),
            ));
        }
        Ok(())
    };
    if shape.len() == 1 {
        if let Ok(x) = a.extract::<PyReadonlyArray1<'_, f64>>() {
            check(x.shape())?;
            out.extend_from_slice(x.as_slice()?);
        } else {
            let x: PyReadonlyArray1<'_, f32> = a.extract()?;
            check(x.shape())?;
            out.extend(x.as_slice()?.iter().map(|&v| v as f64));
        }
    } else if let Ok(x) = a.extract::<PyReadonlyArray2<'_, f64>>() {
        check(x.shape())?;
        out.extend_from_slice(x.as_slice()?);
    } else {
        let x: PyReadonlyArray2<'_, f32> = a.extract()?;
        check(x.shape())?;
        out.extend(x.as_slice()?.iter().map(|&v| v as f64));
    }
    Ok(())
}

/// One wall-contact environment (the core of ``muav.envs.WallContactEnv``).
#[pyclass(module = "muav")]
pub struct WallContactCore {
    env: TaskEnv,
    f32: bool,
    action: Vec<f64>,
}

#[pymethods]
impl WallContactCore {
    #[new]
    #[pyo3(signature = (scenario = None, action_mode = "setpoint", seed = 0, settings = None, dtype = "float32"))]
    fn new(
        scenario: Option<PyRef<'_, Scenario>>,
        action_mode: &str,
        seed: u64,
        settings: Option<&Bound<'_, PyDict>>,
        dtype: &str,
    ) -> PyResult<Self> {
        let f32 = single_precision(dtype)?;
        let t = task(scenario.as_deref(), action_mode, settings)?;
        Ok(Self {
            env: TaskEnv::new(t, seed).py()?,
            f32,
            action: Vec::new(),
        })
    }

    /// Starts an episode (``seed`` restarts the random streams); returns the observation.
    #[pyo3(signature = (seed = None, wall_distance = None, stiffness = None, force_desired = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        wall_distance: Option<f64>,
        stiffness: Option<f64>,
        force_desired: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.env
            .reset(seed, &overrides(wall_distance, stiffness, force_desired))
            .py()?;
        Ok(self.observation(py))
    }

    /// One control period: ``(observation, reward, terminated, truncated)``.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool)> {
        let na = self.env.task().action_dim();
        let mut a = std::mem::take(&mut self.action);
        let r = read_actions(action, &[na], &mut a);
        self.action = a;
        r?;
        let s = self.env.step(&self.action).py()?;
        Ok((self.observation(py), s.reward, s.terminated, s.truncated))
    }

    /// The current observation.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let mut o = vec![0.0; self.env.task().observation_dim()];
        self.env.observe(&mut o);
        obs_array(py, o, self.f32)
    }

    /// The episode's parameters and the current time and force (true, not as sensed).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.env.parameters();
        let d = PyDict::new(py);
        d.set_item("t", self.env.time())?;
        d.set_item("contact_force", self.env.contact_force())?;
        d.set_item("force_desired", p.force_desired)?;
        d.set_item("wall_distance", p.wall_distance)?;
        d.set_item("stiffness", p.stiffness)?;
        d.set_item("collision", self.env.collision())?;
        Ok(d)
    }

    /// The integrator's work since the environment was made: ``(accepted steps, rejected
    /// steps, right-hand-side evaluations)``.
    fn integrator_stats(&self) -> (usize, usize, usize) {
        let s = self.env.stats();
        (s.accepted, s.rejected, s.rhs_evals)
    }

    /// The full state (closed loop in setpoint mode, plant in actuator mode).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.state().to_vec().into_pyarray(py)
    }

    /// A side view of vehicle, arm and wall: ``height × width × 3`` RGB bytes.
    #[pyo3(signature = (width = 480, height = 360))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let v = self.env.side_view();
        let px = muav::output::render_side_view_rgb(&v, (width, height)).py()?;
        px.into_pyarray(py)
            .reshape([height as usize, width as usize, 3])
    }

    /// The settings (ranges, weights, limits, realism options) and the names and bounds of
    /// the entries.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, self.env.task())
    }

    /// Number of action entries.
    #[getter]
    fn action_dim(&self) -> usize {
        self.env.task().action_dim()
    }

    /// Number of observation entries.
    #[getter]
    fn observation_dim(&self) -> usize {
        self.env.task().observation_dim()
    }
}

/// N wall-contact environments stepped in parallel (the core of
/// ``muav.envs.WallContactVectorEnv``); the outputs live in arrays allocated once.
#[pyclass(module = "muav")]
pub struct WallContactBatchCore {
    batch: TaskBatch,
    f32: bool,
    obs: Vec<f64>,
    actions: Vec<f64>,
    /// The observations, ``num_envs × observation_dim`` (overwritten by each call).
    #[pyo3(get)]
    observations: Py<PyAny>,
    /// Same-step autoreset: the final observations of the episodes that ended at the last
    /// step (the rows of ``was_reset``; other rows are stale).
    #[pyo3(get)]
    final_observations: Py<PyAny>,
    /// The rewards of the last step.
    #[pyo3(get)]
    rewards: Py<PyArray1<f64>>,
    /// The terminated flags of the last step.
    #[pyo3(get)]
    terminated: Py<PyArray1<bool>>,
    /// The truncated flags of the last step.
    #[pyo3(get)]
    truncated: Py<PyArray1<bool>>,
    /// Which environments the last step reset (next-step: instead of stepping; same-step:
    /// after their episode ended).
    #[pyo3(get)]
    was_reset: Py<PyArray1<bool>>,
}

/// Copies `src` (row-major, f64) into the 2-D array `dst` of float32 or float64; with
/// `rows`, only the rows where it is true.
fn copy_rows(
    py: Python<'_>,
    dst: &Py<PyAny>,
    src: &[f64],
    f32: bool,
    rows: Option<&[bool]>,
) -> PyResult<()> {
    let n = rows.map_or(1, |r| r.len().max(1));
    let width = src.len() / n;
    let keep = |k: usize| rows.is_none_or(|r| r[k / width]);
    if f32 {
        let a = dst.bind(py).cast::<PyArray2<f32>>()?;
        let mut w = a.readwrite();
        for (k, (d, s)) in w.as_slice_mut()?.iter_mut().zip(src).enumerate() {
            if keep(k) {
                *d = *s as f32;
            }
        }
    } else {
        let a = dst.bind(py).cast::<PyArray2<f64>>()?;
        let mut w = a.readwrite();
        for (k, (d, s)) in w.as_slice_mut()?.iter_mut().zip(src).enumerate() {
            if keep(k) {
                *d = *s;
            }
        }
    }
    Ok(())
}

fn zeros2(py: Python<'_>, n: usize, m: usize, f32: bool) -> Py<PyAny> {
    if f32 {
        PyArray2::<f32>::zeros(py, [n, m], false)
            .into_any()
            .unbind()
    } else {
        PyArray2::<f64>::zeros(py, [n, m], false)
            .into_any()
            .unbind()
    }
}

#[pymethods]
impl WallContactBatchCore {
    #[new]
    #[pyo3(signature = (num_envs, scenario = None, action_mode = "setpoint", seed = 0, settings = None, autoreset_mode = "next-step", dtype = "float32"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: usize,
        scenario: Option<PyRef<'_, Scenario>>,
        action_mode: &str,
        seed: u64,
        settings: Option<&Bound<'_, PyDict>>,
        autoreset_mode: &str,
        dtype: &str,
    ) -> PyResult<Self> {
        let f32 = single_precision(dtype)?;
        let mode = AutoresetMode::parse(autoreset_mode).py()?;
        let t = task(scenario.as_deref(), action_mode, settings)?;
        let no = t.observation_dim();
        let batch = py
            .detach(|| TaskBatch::with_mode(t, num_envs, seed, mode))
            .py()?;
        Ok(Self {
            batch,
            f32,
            obs: vec![0.0; num_envs * no],
            actions: Vec::new(),
            observations: zeros2(py, num_envs, no, f32),
            final_observations: zeros2(py, num_envs, no, f32),
            rewards: PyArray1::zeros(py, num_envs, false).unbind(),
            terminated: PyArray1::from_vec(py, vec![false; num_envs]).unbind(),
            truncated: PyArray1::from_vec(py, vec![false; num_envs]).unbind(),
            was_reset: PyArray1::from_vec(py, vec![false; num_envs]).unbind(),
        })
    }

    /// Resets every environment, or those where ``mask`` is true (with ``seed``,
    /// environment i restarts stream ``seed + i``), into ``observations``.
    #[pyo3(signature = (seed = None, mask = None, wall_distance = None, stiffness = None, force_desired = None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: Option<u64>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
        wall_distance: Option<f64>,
        stiffness: Option<f64>,
        force_desired: Option<f64>,
    ) -> PyResult<()> {
        let ov = overrides(wall_distance, stiffness, force_desired);
        let mask: Option<Vec<bool>> = match &mask {
            Some(m) => Some(m.as_slice()?.to_vec()),
            None => None,
        };
        let batch = &mut self.batch;
        let obs = &mut self.obs;
        py.detach(|| batch.reset_masked(mask.as_deref(), seed, &ov, obs))
            .py()?;
        copy_rows(py, &self.observations, &self.obs, self.f32, mask.as_deref())
    }

    /// Steps every environment by its row of ``actions`` (``num_envs × action_dim``,
    /// float32 or float64) in parallel without the GIL, into ``observations``, ``rewards``,
    /// ``terminated``, ``truncated``, ``was_reset`` (and ``final_observations``).
    fn step(&mut self, py: Python<'_>, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.batch.len();
        let na = self
            .batch
            .env(0)
            .expect("a batch has an environment")
            .task()
            .action_dim();
        read_actions(actions, &[n, na], &mut self.actions)?;
        {
            let mut rew = self.rewards.bind(py).readwrite();
            let mut term = self.terminated.bind(py).readwrite();
            let mut trunc = self.truncated.bind(py).readwrite();
            let out = BatchOutput {
                observations: &mut self.obs,
                rewards: rew.as_slice_mut()?,
                terminated: term.as_slice_mut()?,
                truncated: trunc.as_slice_mut()?,
            };
            let batch = &mut self.batch;
            let a = &self.actions;
            py.detach(|| batch.step(a, out)).py()?;
        }
        copy_rows(py, &self.observations, &self.obs, self.f32, None)?;
        let reset = self.batch.was_reset();
        self.was_reset
            .bind(py)
            .readwrite()
            .as_slice_mut()?
            .copy_from_slice(reset);
        if self.batch.mode() == AutoresetMode::SameStep && reset.iter().any(|&r| r) {
            copy_rows(
                py,
                &self.final_observations,
                self.batch.final_observations(),
                self.f32,
                Some(reset),
            )?;
        }
        Ok(())
    }

    /// Per environment: ``(t, contact_force, force_desired, wall_distance, stiffness)``, as
    /// an ``num_envs × 5`` array.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<f64> = self
            .batch
            .envs()
            .flat_map(|e| {
                let p = e.parameters();
                [
                    e.time(),
                    e.contact_force(),
                    p.force_desired,
                    p.wall_distance,
                    p.stiffness,
                ]
            })
            .collect();
        v.into_pyarray(py).reshape([self.batch.len(), 5])
    }

    /// A side view of environment ``index``: ``height × width × 3`` RGB bytes.
    #[pyo3(signature = (index = 0, width = 480, height = 360))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let e = self.batch.env(index).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!("no environment {index}"))
        })?;
        let px = muav::output::render_side_view_rgb(&e.side_view(), (width, height)).py()?;
        px.into_pyarray(py)
            .reshape([height as usize, width as usize, 3])
    }

    /// The settings, the autoreset mode and the names and bounds of the entries.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = describe(
            py,
            self.batch
                .env(0)
                .expect("a batch has an environment")
                .task(),
        )?;
        d.set_item("autoreset_mode", self.batch.mode().name())?;
        Ok(d)
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }
}
