//! Library errors as Python exceptions, and running long computations without the GIL while
//! the main thread watches for Ctrl-C.

use muav::cancel::Cancel;
use muav::error::Error;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::mpsc;
use std::time::Duration;

pyo3::create_exception!(
    muav,
    DivergedError,
    PyRuntimeError,
    "A computation that diverged or could not go on (exit code 1 of the CLI); `time` (s, or \
     None) and `state` (a dict of state name to value, empty when unknown) say where it \
     stopped."
);

/// The Python exception of a library error: `ValueError` for bad input (the CLI's one-line
/// message, with `origin`, `field` and `message` attributes), `OSError` for a file, `DivergedError` with `time` and `state`,
/// `KeyboardInterrupt` for a cancelled run.
pub fn to_py(e: Error) -> PyErr {
    match e {
        Error::Input {
            ref origin,
            ref field,
            ref message,
        } => {
            let err = PyValueError::new_err(e.to_string());
            Python::attach(|py| {
                let value = err.value(py);
                let _ = value.setattr("origin", origin.clone());
                let _ = value.setattr("field", field.clone());
                let _ = value.setattr("message", message.clone());
            });
            err
        }
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
        Error::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
        Error::Diverged {
            t: time, ref state, ..
        } => {
            let err = DivergedError::new_err(e.to_string());
            Python::attach(|py| {
                let value = err.value(py);
                let d = PyDict::new(py);
                for (n, v) in state {
                    let _ = d.set_item(n, *v);
                }
                let _ = value.setattr("time", time);
                let _ = value.setattr("state", d);
            });
            err
        }
    }
}

/// Extension: `.py()` on library results.
pub trait IntoPyResult<T> {
    /// The result with the error as a Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for muav::error::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// Runs `job` on a worker thread without the GIL; the calling thread checks for Ctrl-C (and
/// other signals) every 50 ms, and on one raises the flag the job watches, waits for it to
/// stop and raises the signal's exception.
pub fn interruptible<T, F>(py: Python<'_>, job: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(&Cancel) -> muav::error::Result<T> + Send + 'static,
{
    let cancel = Cancel::new();
    let (tx, mut rx) = mpsc::channel();
    let flag = cancel.clone();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(job(&flag));
    });
    loop {
        // the receiver travels into the GIL-free closure and back (it is not Sync)
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(r) => {
                let _ = worker.join();
                return r.py();
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                return Err(PyRuntimeError::new_err("the computation's thread panicked"));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    // every job checks the flag (an integration step, a sweep's cell, a
                    // Lyapunov run's progress report) and stops soon after it is raised
                    cancel.cancel();
                    py.detach(move || {
                        if rx.recv_timeout(Duration::from_secs(2)).is_ok() {
                            let _ = worker.join();
                        }
                    });
                    return Err(e);
                }
            }
        }
    }
}
