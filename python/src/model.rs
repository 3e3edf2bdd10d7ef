//! `muav.Model` and `muav.Dynamics`.

use crate::errors::IntoPyResult;
use muav::dynamics::{DynamicsInput, DynamicsReport, dynamics_report};
use muav::vehicle::RotorSet;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A multibody model of the vehicle and its arm, with its rotors (paper eq. 5).
///
/// ``Model.paper()`` is the paper's vehicle with its one-joint arm (Table 1);
/// ``Model.load(path)`` reads a model file (TOML, an arm from URDF through it).
#[pyclass(module = "muav", frozen)]
#[derive(Clone)]
pub struct Model {
    pub model: muav::model::Model,
    pub rotors: RotorSet,
    warnings: Vec<String>,
}

fn rows(py: Python<'_>, v: Vec<Vec<f64>>) -> Bound<'_, PyArray2<f64>> {
    PyArray2::from_vec2(py, &v).expect("rectangular rows")
}

impl Model {
    /// The paper's model as parts.
    pub fn paper_parts() -> Self {
        Self {
            model: muav::model::Model::paper(),
            rotors: RotorSet::paper_default(),
            warnings: Vec::new(),
        }
    }
}

#[pymethods]
impl Model {
    /// The paper's model: vehicle (Table 1), one revolute joint, quad-plus rotors.
    #[staticmethod]
    fn paper() -> Self {
        Self::paper_parts()
    }

    /// Reads a model file (TOML; ``[arm] urdf = "arm.urdf"`` loads an arm from URDF).
    /// Raises ``ValueError`` with the CLI's message for a bad file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            crate::errors::to_py(muav::error::Error::Io {
                path: path.display().to_string(),
                source: e,
            })
        })?;
        let (model, rotors, warnings) = muav::scenario::load_model_file(&text, &path).py()?;
        Ok(Self {
            model,
            rotors,
            warnings: warnings.iter().map(|w| w.to_string()).collect(),
        })
    }

    /// Number of configuration coordinates (Euler angles, position, joints).
    #[getter]
    fn nq(&self) -> usize {
        self.model.nv()
    }

    /// Number of generalized velocities (body rates, body velocity, joint rates).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Names of the state entries, in the order of paper eq. (8).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.model.state_names()
    }

    /// Names of the joints, from the vehicle outwards.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .links
            .iter()
            .map(|l| l.joint.name.clone())
            .collect()
    }

    /// Mass of the vehicle and arm (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Number of rotors.
    #[getter]
    fn n_rotors(&self) -> usize {
        self.rotors.len()
    }

    /// Warnings of the model file (e.g. a physically impossible inertia).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The dynamics at ``state`` (length ``2 nv``) under generalized force ``tau``
    /// (length ``nv``): the numbers of ``muav dynamics``.
    fn dynamics(
        &self,
        py: Python<'_>,
        state: PyReadonlyArray1<'_, f64>,
        tau: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Dynamics> {
        let r = self.report(state, tau, false)?;
        Ok(Dynamics::new(py, r))
    }

    /// The exact Jacobian ``d(state_derivative)/d(state)`` at ``state`` under ``tau``, by
    /// automatic differentiation (``muav dynamics --jacobian``).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        state: PyReadonlyArray1<'_, f64>,
        tau: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.report(state, tau, true)?;
        Ok(rows(py, r.state_jacobian.unwrap_or_default()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(joints={:?}, total_mass={} kg, rotors={})",
            self.joint_names(),
            self.model.total_mass(),
            self.rotors.len()
        )
    }
}

impl Model {
    fn report(
        &self,
        state: PyReadonlyArray1<'_, f64>,
        tau: PyReadonlyArray1<'_, f64>,
        jacobian: bool,
    ) -> PyResult<DynamicsReport> {
        let input = DynamicsInput {
            state: state.as_array().to_vec(),
            tau: tau.as_array().to_vec(),
        }
        .checked("", &self.model)
        .py()?;
        dynamics_report(&self.model, &input, jacobian).py()
    }
}

/// The dynamics at one state: ``mass_matrix`` M(q), ``bias`` h(q, nu), ``nudot``
/// = M^-1 (tau - h), ``state_derivative`` (paper eq. 9), and the wrench the arm exerts on the
/// vehicle at that acceleration, ``coupling_force`` and ``coupling_torque`` (body axes).
#[pyclass(module = "muav", frozen)]
pub struct Dynamics {
    /// M(q), nv × nv.
    #[pyo3(get)]
    mass_matrix: Py<PyArray2<f64>>,
    /// h(q, nu): Coriolis, centrifugal and gravity terms.
    #[pyo3(get)]
    bias: Py<PyArray1<f64>>,
    /// M^-1 (tau - h).
    #[pyo3(get)]
    nudot: Py<PyArray1<f64>>,
    /// The state derivative (paper eq. 9).
    #[pyo3(get)]
    state_derivative: Py<PyArray1<f64>>,
    /// Force the arm exerts on the vehicle (body axes, N).
    #[pyo3(get)]
    coupling_force: Py<PyArray1<f64>>,
    /// Torque the arm exerts on the vehicle (body axes, N m).
    #[pyo3(get)]
    coupling_torque: Py<PyArray1<f64>>,
}

impl Dynamics {
    fn new(py: Python<'_>, r: DynamicsReport) -> Self {
        Self {
            mass_matrix: rows(py, r.mass_matrix).unbind(),
            bias: r.bias.into_pyarray(py).unbind(),
            nudot: r.nudot.into_pyarray(py).unbind(),
            state_derivative: r.state_derivative.into_pyarray(py).unbind(),
            coupling_force: r.coupling_force.to_vec().into_pyarray(py).unbind(),
            coupling_torque: r.coupling_torque.to_vec().into_pyarray(py).unbind(),
        }
    }
}

#[pymethods]
impl Dynamics {
    fn __repr__(&self) -> String {
        "Dynamics(mass_matrix, bias, nudot, state_derivative, coupling_force, coupling_torque)"
            .into()
    }
}
