//! The native cores of the Gymnasium environments (`muav/envs.py` wraps them):
//! `WallContactCore`, one environment, and `WallContactBatchCore`, N environments stepped in
//! parallel in Rust without the GIL, writing into preallocated numpy arrays.

use crate::errors::IntoPyResult;
use crate::scenario::Scenario;
use muav::task::{
    ActionMode, BatchOutput, Overrides, Range, RewardWeights, TaskBatch, TaskConfig, TaskEnv,
    WallContactTask,
};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The settings of the task over the scenario's defaults: a dict with every key (None: the
/// default), as `muav/envs.py` passes it.
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
pub struct Settings {
    control_period: Option<f64>,
    time_limit: Option<f64>,
    wall_distance: Option<(f64, f64)>,
    stiffness: Option<(f64, f64)>,
    force: Option<(f64, f64)>,
    reward_weights: Option<(f64, f64, f64)>,
    max_position_error: Option<f64>,
    max_joint_torque: Option<f64>,
    tip_range: Option<f64>,
    force_range: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
}

fn range((lo, hi): (f64, f64)) -> Range {
    Range { lo, hi }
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
    if let Some((force, station, action)) = s.reward_weights {
        c.reward = RewardWeights {
            force,
            station,
            action,
        };
    }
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
    d.set_item(
        "reward_weights",
        (c.reward.force, c.reward.station, c.reward.action),
    )?;
    d.set_item("max_position_error", c.max_position_error)?;
    d.set_item("max_joint_torque", c.max_joint_torque)?;
    d.set_item("tip_range", c.tip_range)?;
    d.set_item("force_range", c.force_range)?;
    d.set_item("rtol", c.rtol)?;
    d.set_item("atol", c.atol)?;
    d.set_item("action_names", t.action_names())?;
    d.set_item("observation_names", t.observation_names())?;
    Ok(d)
}

/// One wall-contact environment (the core of ``muav.envs.WallContactEnv``).
#[pyclass(module = "muav")]
pub struct WallContactCore {
    env: TaskEnv,
}

#[pymethods]
impl WallContactCore {
    #[new]
    #[pyo3(signature = (scenario = None, action_mode = "setpoint", seed = 0, settings = None))]
    fn new(
        scenario: Option<PyRef<'_, Scenario>>,
        action_mode: &str,
        seed: u64,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let t = task(scenario.as_deref(), action_mode, settings)?;
        Ok(Self {
            env: TaskEnv::new(t, seed).py()?,
        })
    }

    /// Starts an episode (``seed`` restarts the random stream); returns the observation.
    #[pyo3(signature = (seed = None, wall_distance = None, stiffness = None, force_desired = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        wall_distance: Option<f64>,
        stiffness: Option<f64>,
        force_desired: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.env
            .reset(seed, &overrides(wall_distance, stiffness, force_desired))
            .py()?;
        Ok(self.observation(py))
    }

    /// One control period: ``(observation, reward, terminated, truncated)``.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let a = action.as_slice()?;
        let s = self.env.step(a).py()?;
        Ok((self.observation(py), s.reward, s.terminated, s.truncated))
    }

    /// The current observation.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut o = vec![0.0; self.env.task().observation_dim()];
        self.env.observe(&mut o);
        o.into_pyarray(py)
    }

    /// The episode's parameters and the current time and force.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.env.parameters();
        let d = PyDict::new(py);
        d.set_item("t", self.env.time())?;
        d.set_item("contact_force", self.env.contact_force())?;
        d.set_item("force_desired", p.force_desired)?;
        d.set_item("wall_distance", p.wall_distance)?;
        d.set_item("stiffness", p.stiffness)?;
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

    /// The settings (ranges, weights, limits) and the names of the entries.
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
    /// The observations, ``num_envs × observation_dim`` (overwritten by each call).
    #[pyo3(get)]
    observations: Py<PyArray2<f64>>,
    /// The rewards of the last step.
    #[pyo3(get)]
    rewards: Py<PyArray1<f64>>,
    /// The terminated flags of the last step.
    #[pyo3(get)]
    terminated: Py<PyArray1<bool>>,
    /// The truncated flags of the last step.
    #[pyo3(get)]
    truncated: Py<PyArray1<bool>>,
}

#[pymethods]
impl WallContactBatchCore {
    #[new]
    #[pyo3(signature = (num_envs, scenario = None, action_mode = "setpoint", seed = 0, settings = None))]
    fn new(
        py: Python<'_>,
        num_envs: usize,
        scenario: Option<PyRef<'_, Scenario>>,
        action_mode: &str,
        seed: u64,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let t = task(scenario.as_deref(), action_mode, settings)?;
        let no = t.observation_dim();
        let batch = py.detach(|| TaskBatch::new(t, num_envs, seed)).py()?;
        Ok(Self {
            batch,
            observations: PyArray2::zeros(py, [num_envs, no], false).unbind(),
            rewards: PyArray1::zeros(py, num_envs, false).unbind(),
            terminated: PyArray1::from_vec(py, vec![false; num_envs]).unbind(),
            truncated: PyArray1::from_vec(py, vec![false; num_envs]).unbind(),
        })
    }

    /// Resets every environment (with ``seed``, environment i restarts stream ``seed + i``)
    /// into ``observations``.
    #[pyo3(signature = (seed = None, wall_distance = None, stiffness = None, force_desired = None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: Option<u64>,
        wall_distance: Option<f64>,
        stiffness: Option<f64>,
        force_desired: Option<f64>,
    ) -> PyResult<()> {
        let mut obs = self.observations.bind(py).readwrite();
        let o = obs.as_slice_mut()?;
        let ov = overrides(wall_distance, stiffness, force_desired);
        let batch = &mut self.batch;
        py.detach(|| batch.reset(seed, &ov, o)).py()
    }

    /// Steps every environment by its row of ``actions`` (``num_envs × action_dim``,
    /// float64) in parallel without the GIL, into ``observations``, ``rewards``,
    /// ``terminated``, ``truncated`` (next-step autoreset).
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let n = self.batch.len();
        let na = self
            .batch
            .env(0)
            .expect("a batch has an environment")
            .task()
            .action_dim();
        let shape = actions.shape();
        if shape != [n, na] {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "action: needs shape ({n}, {na}) (got {shape:?})"
            )));
        }
        let a = actions.as_slice()?;
        let mut obs = self.observations.bind(py).readwrite();
        let mut rew = self.rewards.bind(py).readwrite();
        let mut term = self.terminated.bind(py).readwrite();
        let mut trunc = self.truncated.bind(py).readwrite();
        let out = BatchOutput {
            observations: obs.as_slice_mut()?,
            rewards: rew.as_slice_mut()?,
            terminated: term.as_slice_mut()?,
            truncated: trunc.as_slice_mut()?,
        };
        let batch = &mut self.batch;
        py.detach(|| batch.step(a, out)).py()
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

    /// The settings and the names of the entries.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(
            py,
            self.batch
                .env(0)
                .expect("a batch has an environment")
                .task(),
        )
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }
}
