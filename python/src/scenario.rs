//! `muav.Scenario`: a runnable scenario, its file form and its fields by dotted key.

use crate::errors::{IntoPyResult, to_py};
use muav::error::Error;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// A complete, runnable scenario: model, rotors, wall, gains, controller options, references,
/// initial state, tolerances, duration, output rate.
///
/// ``Scenario.builtin(name)`` (see ``muav.builtin_names()``), ``Scenario.load(path)`` and
/// ``Scenario.from_toml(text)`` make one; ``to_toml()`` gives its scenario file. Any field of
/// the file can be read and set by its dotted key, ``sc["wall.stiffness"] = 500``,
/// ``sc["gains.joint.kp"]``, ``sc["initial.position.2"]``; a set value passes the same checks
/// as in a file and a bad one raises ``ValueError`` with the CLI's message.
#[pyclass(module = "muav")]
#[derive(Clone)]
pub struct Scenario {
    pub inner: muav::scenario::Scenario,
    /// The file it came from (anchors relative paths and names it in messages).
    path: Option<PathBuf>,
}

impl Scenario {
    fn source(&self) -> PathBuf {
        self.path
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("<scenario {}>", self.inner.name)))
    }
}

#[pymethods]
impl Scenario {
    /// A built-in scenario by name: ``trajectory-tracking``, ``force-tracking``,
    /// ``coupling``, ``lyapunov-hold``, ``lyapunov-sine``.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        Ok(Self {
            inner: muav::scenario::builtin(name).py()?,
            path: None,
        })
    }

    /// Reads a scenario file (TOML).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            to_py(Error::Io {
                path: path.display().to_string(),
                source: e,
            })
        })?;
        let (inner, _) = muav::scenario::load_scenario(&text, &path).py()?;
        Ok(Self {
            inner,
            path: Some(path),
        })
    }

    /// A scenario from the text of a scenario file; ``path`` (optional) anchors relative
    /// paths such as ``model_file``.
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_toml(text: &str, path: Option<PathBuf>) -> PyResult<Self> {
        let source = path.clone().unwrap_or_else(|| PathBuf::from("<toml>"));
        let (inner, _) = muav::scenario::load_scenario(text, &source).py()?;
        Ok(Self { inner, path })
    }

    /// The complete, commented scenario file (``muav config default --scenario NAME``).
    fn to_toml(&self) -> String {
        muav::scenario::scenario_file(&self.inner)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The scenario's model (multibody and rotors).
    #[getter]
    fn model(&self) -> crate::model::Model {
        crate::model::Model::from_parts(
            self.inner.system.model.clone(),
            self.inner.system.rotors.clone(),
        )
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match muav::scenario::get_field(&self.inner, key) {
            Some(v) => toml_to_py(py, &v),
            None => Err(PyKeyError::new_err(format!(
                "{key}: no such field in this scenario's file (see to_toml())"
            ))),
        }
    }

    fn __setitem__(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = py_to_toml(value, key)?;
        self.inner = muav::scenario::set_field(&self.inner, key, v, &self.source()).py()?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.name)
    }
}

impl crate::model::Model {
    /// A model from its parts.
    pub fn from_parts(model: muav::model::Model, rotors: muav::vehicle::RotorSet) -> Self {
        let mut m = Self::paper_parts();
        m.model = model;
        m.rotors = rotors;
        m
    }
}

/// The names of the built-in scenarios.
#[pyfunction]
pub fn builtin_names() -> Vec<String> {
    muav::scenario::builtin_names()
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn py_to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract::<String>()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, py_to_toml(&x, key)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        let seq = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if !seq.is_instance_of::<PyList>() && !seq.is_instance_of::<PyTuple>() {
            return py_to_toml(&seq, key);
        }
        let items = seq
            .try_iter()?
            .map(|x| py_to_toml(&x?, key))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: a scenario field takes a number, bool, string, list or dict (got {})",
        v.get_type().name()?
    )))
}
