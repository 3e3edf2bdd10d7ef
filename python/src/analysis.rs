//! `muav.simulate`, `muav.lyapunov`, `muav.linearize`, `muav.sweep` and their results.

use crate::errors::{IntoPyResult, interruptible};
use crate::scenario::Scenario;
use muav::analysis::sweep::{Axis, Sweep, SweepSettings};
use muav::analysis::{OptionOverrides, SpectrumReport, Target};
use muav::lyapunov::{EquationSystem, LyapunovOptions, TangentScheme};
use muav::output::{ImageFormat, Outputs};
use muav::scenario::{MemoryRun, simulate_in_memory, write_run};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;

/// A JSON value as a Python object (dicts, lists, floats, ints, strings, None).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => i.into_pyobject(py)?.into_any(),
            (_, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => PyList::new(
            py,
            a.iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<serde_json::Value> {
    serde_json::to_value(v).map_err(|e| PyValueError::new_err(e.to_string()))
}

fn positive(name: &str, v: Option<f64>) -> PyResult<Option<f64>> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(PyValueError::new_err(format!(
            "{name}: must be a positive number (got {x})"
        ))),
        v => Ok(v),
    }
}

/// A relative tolerance the integrators can meet, as the CLI's `--rtol` accepts.
fn rtol_checked(name: &str, v: Option<f64>) -> PyResult<Option<f64>> {
    let v = positive(name, v)?;
    match v.and_then(muav::ode::rtol_problem) {
        Some(problem) => Err(PyValueError::new_err(format!("{name}: {problem}"))),
        None => Ok(v),
    }
}

/// The optional outputs: figures in `figures` (`"png"`, `"svg"`, `"pdf"`; None: none) and,
/// with `report`, `report.html`.
fn outputs(figures: Option<&str>, report: bool) -> PyResult<Outputs> {
    let figures = figures
        .map(|name| {
            ImageFormat::parse(name).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "figures: must be \"png\", \"svg\", \"pdf\" or None (got {name:?})"
                ))
            })
        })
        .transpose()?;
    Ok(Outputs { figures, report })
}

pub(crate) fn matrix(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> Bound<'_, PyArray2<f64>> {
    data.into_pyarray(py)
        .reshape([rows, cols])
        .expect("rows × cols values")
}

/// The result of ``muav.simulate``: ``t`` (s), ``columns`` (the ``timeseries.csv`` header),
/// ``data`` (rows × columns), ``run["contact_force"]`` for any column, ``summary`` (the
/// ``summary.json`` keys), ``to_pandas()``, and ``save(dir)`` to write the CLI's files.
#[pyclass(module = "muav", frozen)]
pub struct Run {
    scenario: muav::scenario::Scenario,
    run: MemoryRun,
    /// The ``timeseries.csv`` columns.
    #[pyo3(get)]
    columns: Vec<String>,
    /// The samples, one row per sample time, one column per entry of ``columns``.
    #[pyo3(get)]
    data: Py<PyArray2<f64>>,
    /// The ``summary.json`` keys.
    #[pyo3(get)]
    summary: Py<PyAny>,
}

#[pymethods]
impl Run {
    /// Sample times (s).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, "t")
    }

    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, name)
    }

    fn __len__(&self) -> usize {
        self.run.samples.len()
    }

    /// The samples as a ``pandas.DataFrame`` (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        let kw = PyDict::new(py);
        kw.set_item("columns", self.columns.clone())?;
        pd.getattr("DataFrame")?
            .call((self.data.bind(py),), Some(&kw))
    }

    /// The samples of the run without coupling compensation (the ``coupling`` scenario's
    /// comparison), as a 2-D array, or None.
    #[getter]
    fn data_uncompensated<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.run.uncompensated.as_ref().map(|u| {
            let nc = u.columns.len();
            matrix(py, u.data.len() / nc, nc, u.data.clone())
        })
    }

    /// Writes ``timeseries.csv``, ``summary.json``, the figures (in ``figures``: ``"png"``,
    /// ``"svg"``, ``"pdf"``, or None for none) and with ``report`` the interactive
    /// ``report.html`` into ``dir``, as ``muav simulate --out dir``; returns the paths written.
    #[pyo3(signature = (dir, figures = Some("png"), report = true))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        figures: Option<&str>,
        report: bool,
    ) -> PyResult<Vec<PathBuf>> {
        let o = outputs(figures, report)?;
        py.detach(|| write_run(&self.scenario, &self.run, &dir, &o))
            .py()
    }

    fn __repr__(&self) -> String {
        format!(
            "Run({:?}, {} samples × {} columns)",
            self.scenario.name,
            self.run.samples.len(),
            self.columns.len()
        )
    }
}

impl Run {
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let k = self
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| PyKeyError::new_err(format!("no column {name:?}")))?;
        let data = self.data.bind(py);
        data.call_method1("__getitem__", ((py.Ellipsis(), k),))
    }
}

/// Simulates ``scenario`` (``muav simulate``): variable-step Dormand–Prince with contact
/// events, sampled at ``rate`` Hz. ``t_end``, ``rtol``, ``atol`` and ``rate`` override the
/// scenario's; nothing is written unless ``out`` names a directory (``figures`` and
/// ``report`` add the figures and ``report.html`` there, as in ``Run.save``). Releases the GIL; Ctrl-C interrupts. Raises ``ValueError`` for bad
/// input and ``muav.DivergedError`` (with ``time`` and ``state``) for a diverging run.
#[pyfunction]
#[pyo3(signature = (scenario, *, rate = None, t_end = None, rtol = None, atol = None, out = None, figures = None, report = false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    scenario: &Scenario,
    rate: Option<f64>,
    t_end: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    out: Option<PathBuf>,
    figures: Option<&str>,
    report: bool,
) -> PyResult<Run> {
    let o = outputs(figures, report)?;
    let mut sc = scenario.inner.clone();
    if let Some(v) = positive("t_end", t_end)? {
        sc.t_end = v;
    }
    if let Some(v) = rtol_checked("rtol", rtol)? {
        sc.solver.rtol = v;
    }
    if let Some(v) = positive("atol", atol)? {
        sc.solver.atol = v;
    }
    if let Some(v) = positive("rate", rate)? {
        sc.output_rate = v;
    }
    let job_sc = sc.clone();
    let run = interruptible(py, move |cancel| simulate_in_memory(&job_sc, cancel))?;
    if let Some(dir) = &out {
        let (s, r, d) = (&sc, &run, dir.clone());
        py.detach(|| write_run(s, r, &d, &o)).py()?;
    }
    let nc = run.samples.columns.len();
    let data = matrix(py, run.samples.len(), nc, run.samples.data.clone()).unbind();
    let summary = json_to_py(py, &to_json(&run.summary)?)?.unbind();
    Ok(Run {
        columns: run.samples.columns.clone(),
        scenario: sc,
        run,
        data,
        summary,
    })
}

/// A Lyapunov spectrum (``muav lyapunov``): ``exponents`` (descending, 1/s),
/// ``history_t`` and ``history`` (the running estimates, one row per time), ``attribution``
/// (per exponent: its dominant state and the weights of its Lyapunov vector by state name),
/// ``sum``, ``trace_average`` (the time-averaged trace of the Jacobian, which the sum must
/// match), ``kaplan_yorke_dimension``, ``lost_control``; ``to_dict()`` gives
/// ``spectrum.json`` and ``save(dir)`` writes it with the figures.
#[pyclass(module = "muav", frozen)]
pub struct Spectrum {
    name: String,
    spectrum: muav::lyapunov::Spectrum,
    options: LyapunovOptions,
}

#[pymethods]
impl Spectrum {
    /// What was analysed.
    #[getter]
    fn system(&self) -> String {
        self.name.clone()
    }

    /// The exponents, descending (1/s).
    #[getter]
    fn exponents<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.spectrum.exponents.clone().into_pyarray(py)
    }

    /// Sum of the exponents.
    #[getter]
    fn sum(&self) -> f64 {
        self.spectrum.sum
    }

    /// Time average of the Jacobian's trace (None when no Jacobian was formed).
    #[getter]
    fn trace_average(&self) -> Option<f64> {
        self.spectrum.trace_average
    }

    /// Kaplan–Yorke dimension.
    #[getter]
    fn kaplan_yorke_dimension(&self) -> f64 {
        self.spectrum.kaplan_yorke_dimension
    }

    /// Times of the convergence history (s).
    #[getter]
    fn history_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.spectrum.history.t.clone().into_pyarray(py)
    }

    /// Running estimates of the exponents, one row per time of ``history_t``.
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let h = &self.spectrum.history.exponents;
        let k = self.spectrum.exponents.len();
        matrix(py, h.len(), k, h.iter().flatten().copied().collect())
    }

    /// Per exponent: ``{"exponent", "dominant", "weights": {state: weight}}``.
    #[getter]
    fn attribution<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .spectrum
            .attribution
            .iter()
            .map(|a| -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                d.set_item("exponent", a.exponent)?;
                d.set_item("dominant", &a.dominant)?;
                let w = PyDict::new(py);
                for sw in &a.weights {
                    w.set_item(&sw.state, sw.weight)?;
                }
                d.set_item("weights", w)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// The state names of the analysed system.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.spectrum.state_names.clone()
    }

    /// Length of the averaging window (s).
    #[getter]
    fn averaging_time(&self) -> f64 {
        self.spectrum.averaging_time
    }

    /// ``(time, reason)`` when the vehicle left the flight envelope (the exponents average
    /// up to then), else None.
    #[getter]
    fn lost_control(&self) -> Option<(f64, String)> {
        self.spectrum
            .lost_control
            .as_ref()
            .map(|l| (l.t, l.reason.clone()))
    }

    /// The ``spectrum.json`` content as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r = SpectrumReport::new(&self.name, &self.spectrum, &self.options);
        json_to_py(py, &to_json(&r)?)
    }

    /// Writes ``spectrum.json``, the figures (in ``figures``: ``"png"``, ``"svg"``, ``"pdf"``,
    /// or None for none) and with ``report`` the interactive ``report.html`` into ``dir``, as
    /// ``muav lyapunov --out dir``; returns the paths written.
    #[pyo3(signature = (dir, figures = Some("png"), report = true))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        figures: Option<&str>,
        report: bool,
    ) -> PyResult<Vec<PathBuf>> {
        let o = outputs(figures, report)?;
        py.detach(|| {
            std::fs::create_dir_all(&dir).map_err(|e| muav::error::Error::Io {
                path: dir.display().to_string(),
                source: e,
            })?;
            muav::analysis::write_spectrum(&dir, &self.name, &self.spectrum, &self.options, &o)
        })
        .py()
    }

    fn __repr__(&self) -> String {
        format!(
            "Spectrum({:?}, exponents={:?})",
            self.name, self.spectrum.exponents
        )
    }
}

/// What ``lyapunov`` and ``linearize`` analyse: a Scenario (its closed loop, or with
/// ``plant`` its open-loop plant), a reference system's name (``"lorenz"``, ``"rossler"``)
/// or the path of an equation file.
fn target(obj: &Bound<'_, PyAny>, plant: bool) -> PyResult<Target> {
    if let Ok(sc) = obj.extract::<PyRef<'_, Scenario>>() {
        let sc = Box::new(sc.inner.clone());
        return Ok(if plant {
            Target::Plant(sc)
        } else {
            Target::ClosedLoop(sc)
        });
    }
    let text: Option<String> = obj.extract::<String>().ok();
    if let Some(name) = &text
        && (name == "lorenz" || name == "rossler")
    {
        return Target::reference(name).py();
    }
    match obj.extract::<PathBuf>() {
        Ok(p) => {
            let e = EquationSystem::from_file(&p).py()?;
            Ok(Target::Equations(Box::new(e), p.display().to_string()))
        }
        Err(_) => Err(PyTypeError::new_err(
            "lyapunov/linearize take a muav.Scenario, \"lorenz\", \"rossler\" or the path of an equation file",
        )),
    }
}

fn scheme(s: Option<&str>) -> PyResult<Option<TangentScheme>> {
    match s {
        None => Ok(None),
        Some("augmented") => Ok(Some(TangentScheme::Augmented)),
        Some("magnus") => Ok(Some(TangentScheme::Magnus)),
        Some("jacobian-free") => Ok(Some(TangentScheme::JacobianFree)),
        Some(o) => Err(PyValueError::new_err(format!(
            "scheme: must be \"augmented\", \"magnus\" or \"jacobian-free\" (got \"{o}\")"
        ))),
    }
}

/// The Lyapunov spectrum of ``target`` (``muav lyapunov``): a ``Scenario`` (closed loop;
/// ``plant=True`` for the open-loop plant), ``"lorenz"``, ``"rossler"`` or an equation
/// file's path. The keywords override the target's defaults as the CLI's flags do. Releases
/// the GIL; Ctrl-C stops the computation (it checks between QR points) and raises
/// ``KeyboardInterrupt``. A run in
/// which the vehicle loses control returns its finite-time spectrum with ``lost_control``
/// set (the CLI exits with code 1 there).
#[pyfunction]
#[pyo3(signature = (target, *, t_end = None, dt_qr = None, transient = None, k = None, rtol = None, atol = None, tangent_rtol = None, scheme = None, fd = false, clv = true, history = None, plant = false, through_lost_control = false))]
#[allow(clippy::too_many_arguments)]
pub fn lyapunov(
    py: Python<'_>,
    target: &Bound<'_, PyAny>,
    t_end: Option<f64>,
    dt_qr: Option<f64>,
    transient: Option<f64>,
    k: Option<usize>,
    rtol: Option<f64>,
    atol: Option<f64>,
    tangent_rtol: Option<f64>,
    scheme: Option<&str>,
    fd: bool,
    clv: bool,
    history: Option<usize>,
    plant: bool,
    through_lost_control: bool,
) -> PyResult<Spectrum> {
    let t = self::target(target, plant)?;
    let options = OptionOverrides {
        t_end,
        dt_qr,
        transient,
        k,
        rtol,
        atol,
        tangent_rtol,
        scheme: self::scheme(scheme)?,
        finite_difference: fd,
        no_clv: !clv,
        history,
        through_lost_control,
    }
    .apply(&t, &|f| f.to_string())
    .py()?;
    let name = t.name();
    let o = options.clone();
    let spectrum = interruptible(py, move |cancel| t.spectrum(&o, &mut |_| cancel.check()))?;
    Ok(Spectrum {
        name,
        spectrum,
        options,
    })
}

/// The linearization of a system at its initial state (``muav linearize``):
/// ``state_names``, the exact ``jacobian`` (automatic differentiation) and its
/// ``eigenvalues`` (complex, by descending real part).
#[pyclass(module = "muav", frozen)]
pub struct Linearization {
    /// The state names, in order.
    #[pyo3(get)]
    state_names: Vec<String>,
    /// The Jacobian d(dx/dt)/dx at the initial state.
    #[pyo3(get)]
    jacobian: Py<PyArray2<f64>>,
    /// Its eigenvalues (complex), by descending real part.
    #[pyo3(get)]
    eigenvalues: Py<PyAny>,
}

#[pymethods]
impl Linearization {
    fn __repr__(&self) -> String {
        format!("Linearization({} states)", self.state_names.len())
    }
}

/// The exact Jacobian at the initial state and its eigenvalues (``muav linearize``) of a
/// Scenario's closed loop, ``"lorenz"``, ``"rossler"`` or an equation file.
#[pyfunction]
pub fn linearize(py: Python<'_>, target: &Bound<'_, PyAny>) -> PyResult<Linearization> {
    let t = self::target(target, false)?;
    let lin = py.detach(|| t.linearize()).py()?;
    let n = lin.state_names.len();
    let jacobian = matrix(py, n, n, lin.jacobian.concat()).unbind();
    let np = py.import("numpy")?;
    let re: Vec<f64> = lin.eigenvalues.iter().map(|e| e[0]).collect();
    let im: Vec<f64> = lin.eigenvalues.iter().map(|e| e[1]).collect();
    let re = re.into_pyarray(py);
    let im = im.into_pyarray(py);
    let eig = re.add(im.mul(np.getattr("complex128")?.call1((0.0, 1.0))?)?)?;
    Ok(Linearization {
        state_names: lin.state_names,
        jacobian,
        eigenvalues: eig.unbind(),
    })
}

/// A stability map (``muav sweep``): axis names and values ``x``, ``y``, the maximal
/// exponent ``values[j, i]`` at ``(x[i], y[j])`` (NaN where a run failed), ``lost_control``
/// (the time the vehicle lost control, NaN where it kept it), and ``exponents`` (ny × nx × k).
#[pyclass(module = "muav", frozen)]
pub struct SweepResult {
    /// The horizontal axis's parameter.
    #[pyo3(get)]
    x_name: String,
    /// The vertical axis's parameter.
    #[pyo3(get)]
    y_name: String,
    /// The horizontal axis's values.
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    /// The vertical axis's values.
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
    /// The maximal exponent, ``values[j, i]`` at ``(x[i], y[j])`` (NaN: the run failed).
    #[pyo3(get)]
    values: Py<PyArray2<f64>>,
    /// When the vehicle lost control (s), NaN where it kept control.
    #[pyo3(get)]
    lost_control: Py<PyArray2<f64>>,
    /// All exponents of each cell, ``ny × nx × k``.
    #[pyo3(get)]
    exponents: Py<PyAny>,
}

#[pymethods]
impl SweepResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "SweepResult({} × {}: {} × {})",
            self.x_name,
            self.y_name,
            PyUntypedArrayMethods::len(self.x.bind(py)),
            PyUntypedArrayMethods::len(self.y.bind(py))
        )
    }
}

fn axis(v: (String, f64, f64, usize), flag: &str) -> PyResult<Axis> {
    let (name, lo, hi, n) = v;
    Axis::parse(&format!("{name}:{lo:?}:{hi:?}:{n}"), flag).py()
}

/// The maximal Lyapunov exponent over a grid of two parameters (``muav sweep``):
/// ``x=(name, lo, hi, n)``, ``y=(…)`` (names: ``muav sweep --list``), each cell computed in
/// parallel in Rust with the CLI's settings. Releases the GIL; Ctrl-C stops after the cells
/// under way.
#[pyfunction]
#[pyo3(signature = (scenario, x, y, *, t_end = 20.0, transient = 0.0, dt_qr = 0.01, k = 1, rtol = None, tangent_rtol = None, scheme = None, through_lost_control = false))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    scenario: &Scenario,
    x: (String, f64, f64, usize),
    y: (String, f64, f64, usize),
    t_end: f64,
    transient: f64,
    dt_qr: f64,
    k: usize,
    rtol: Option<f64>,
    tangent_rtol: Option<f64>,
    scheme: Option<&str>,
    through_lost_control: bool,
) -> PyResult<SweepResult> {
    let (xa, ya) = (axis(x, "x")?, axis(y, "y")?);
    let settings = SweepSettings {
        t_end,
        transient,
        dt_qr,
        k,
        rtol,
        tangent_rtol,
        scheme: self::scheme(scheme)?,
        stop_at_lost_control: !through_lost_control,
    };
    let sw = Sweep {
        base: scenario.inner.clone(),
        x: xa.clone(),
        y: ya.clone(),
        options: settings.options(),
    };
    let cells = interruptible(py, move |cancel| sw.run_with(0, 1, &|_, _| {}, cancel))?;
    let (nx, ny) = (xa.count, ya.count);
    let mut values = vec![f64::NAN; nx * ny];
    let mut lost = vec![f64::NAN; nx * ny];
    let mut all = vec![f64::NAN; nx * ny * k];
    for c in &cells {
        let at = c.j * nx + c.i;
        if let Some(l) = c.exponents.first() {
            values[at] = *l;
        }
        for (m, e) in c.exponents.iter().take(k).enumerate() {
            all[at * k + m] = *e;
        }
        lost[at] = c.lost_control.unwrap_or(f64::NAN);
    }
    let exponents = all
        .into_pyarray(py)
        .reshape([ny, nx, k])?
        .into_any()
        .unbind();
    Ok(SweepResult {
        x_name: xa.name.clone(),
        y_name: ya.name.clone(),
        x: (0..nx)
            .map(|i| xa.value(i))
            .collect::<Vec<_>>()
            .into_pyarray(py)
            .unbind(),
        y: (0..ny)
            .map(|j| ya.value(j))
            .collect::<Vec<_>>()
            .into_pyarray(py)
            .unbind(),
        values: matrix(py, ny, nx, values).unbind(),
        lost_control: matrix(py, ny, nx, lost).unbind(),
        exponents,
    })
}
