//! ``muav.optimize``: the scenario's ``[optimal_control]`` problem solved and flown, as
//! ``muav optimize`` does.

use crate::analysis::{json_to_py, matrix};
use crate::errors::IntoPyResult;
use crate::scenario::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// ``optimize(scenario, *, out=None)``: solves the scenario's ``[optimal_control]`` problem
/// by Box-FDDP over the plant from the hover guess and flies the plan in the continuous
/// plant (``muav optimize``). Returns a dict of the ``solution.json`` keys plus ``columns``
/// (the ``trajectory.csv`` state and control columns), ``xs`` (knots × states) and ``us``
/// (knots − 1 × controls); with ``out`` writes the CLI's files there. Releases the GIL.
/// Raises ``ValueError`` for bad input (no ``[optimal_control]`` section, a bad key).
#[pyfunction]
#[pyo3(signature = (scenario, *, out = None))]
pub fn optimize<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let sc = scenario.inner.clone();
    let (plan, plant) = py
        .detach(|| {
            let plan = muav::scenario::optimize(&sc)?;
            let plant = muav::scenario::plant_of(&sc)?;
            if let Some(dir) = &out {
                muav::scenario::write_plan(&plant, &plan, dir)?;
            }
            Ok::<_, muav::error::Error>((plan, plant))
        })
        .py()?;
    let d = json_to_py(py, &muav::scenario::solution_json(&plan))?;
    let dict = d.cast::<PyDict>()?;
    let (nx, nu) = (plant.n_state(), plant.n_controls());
    let columns = muav::scenario::trajectory_columns(&plant);
    dict.set_item("columns", &columns[1..1 + nx + nu])?;
    let xs: Vec<f64> = plan.xs.iter().flat_map(|x| x.iter().copied()).collect();
    dict.set_item("xs", matrix(py, plan.xs.len(), nx, xs))?;
    let us: Vec<f64> = plan.us.iter().flat_map(|u| u.iter().copied()).collect();
    dict.set_item("us", matrix(py, plan.us.len(), nu, us))?;
    Ok(d)
}
