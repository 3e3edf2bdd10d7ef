//! The `muav` Python package's native module `muav._muav`: thin PyO3 wrappers over the
//! library (numpy arrays in and out, errors as Python exceptions, long calls without the GIL
//! and interruptible by Ctrl-C). The Python layer (`muav/__init__.py`, `muav/envs.py`) adds
//! the Gymnasium classes on top.

mod analysis;
mod env;
mod errors;
mod model;
mod optimize;
mod scenario;

use pyo3::prelude::*;

#[pymodule]
fn _muav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DivergedError", py.get_type::<errors::DivergedError>())?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Dynamics>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<analysis::Run>()?;
    m.add_class::<analysis::Spectrum>()?;
    m.add_class::<analysis::Linearization>()?;
    m.add_class::<analysis::SweepResult>()?;
    m.add_class::<env::WallContactCore>()?;
    m.add_class::<env::WallContactBatchCore>()?;
    m.add_function(wrap_pyfunction!(analysis::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::optimize, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::builtin_names, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
