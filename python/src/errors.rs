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
     None) and `state` (a dict of state name to value, as far as the message gives them) say \
     where it stopped."
);

/// The time and state named in a divergence message (`… at t = 1.23 s …; state: phi=… …`).
fn divergence_details(msg: &str) -> (Option<f64>, Vec<(String, f64)>) {
    let time = msg.find("t = ").and_then(|k| {
        msg[k + 4..]
            .split(|c: char| c.is_whitespace() || c == ',' || c == ')' || c == ';')
            .next()
            .and_then(|v| v.parse::<f64>().ok())
    });
    let state = msg
        .rfind("state: ")
        .map(|k| {
            msg[k + 7..]
                .split_whitespace()
                .filter_map(|kv| {
                    let (n, v) = kv.split_once('=')?;
                    Some((n.to_string(), v.parse::<f64>().ok()?))
                })
                .collect()
        })
        .unwrap_or_default();
    (time, state)
}

/// The Python exception of a library error: `ValueError` for bad input (the CLI's one-line
/// message), `OSError` for a file, `DivergedError` with `time` and `state`,
/// `KeyboardInterrupt` for a cancelled run.
pub fn to_py(e: Error) -> PyErr {
    match e {
        Error::Input(_) => PyValueError::new_err(e.to_string()),
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
        Error::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
        Error::Diverged(_) => {
            let msg = e.to_string();
            let err = DivergedError::new_err(msg.clone());
            Python::attach(|py| {
                let (time, state) = divergence_details(&msg);
                let value = err.value(py);
                let d = PyDict::new(py);
                for (n, v) in state {
                    let _ = d.set_item(n, v);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn details_of_a_divergence_message() {
        let (t, s) = divergence_details(
            "simulation diverged at t = 1.250000 s (tilt beyond 1.45 rad); state: phi=1.0e-1 theta=-2.5e0",
        );
        assert_eq!(t, Some(1.25));
        assert_eq!(s, vec![("phi".into(), 0.1), ("theta".into(), -2.5)]);
    }
}
