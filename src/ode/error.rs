//! Failures of the integrator. Each carries the time (and where meaningful the last good
//! state) at which integration could not go on; none is ever signalled by a NaN result.

use std::fmt;

/// Why an integration failed.
#[derive(Debug, Clone, PartialEq)]
pub enum OdeError {
    /// The right-hand side returned an error at time `t` (a stage time of the step).
    Rhs {
        /// Stage time at which the right-hand side failed.
        t: f64,
        /// The right-hand side's message.
        message: String,
    },
    /// The right-hand side produced a non-finite derivative, or a step produced a
    /// non-finite state, in the step starting at `t`; `y` is the (finite) state at `t`.
    NonFinite {
        /// Start of the step in which the non-finite value appeared.
        t: f64,
        /// Last finite state (at `t`).
        y: Vec<f64>,
    },
    /// The step size fell below round-off level relative to `t` (`0.1 |h| <= 2.3e-16 |t|`,
    /// as `dopri5`), typically a singularity (blow-up) or a discontinuity the error
    /// controller cannot pass.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
        /// State at `t`.
        y: Vec<f64>,
    },
    /// `max_steps` step attempts were made in one call without reaching the end.
    TooManySteps {
        /// Time reached.
        t: f64,
        /// State at `t`.
        y: Vec<f64>,
    },
    /// An event function returned a non-finite value.
    EventNonFinite {
        /// Index of the event in the slice passed to `integrate`.
        index: usize,
        /// Time at which it was evaluated.
        t: f64,
        /// State at which it was evaluated.
        y: Vec<f64>,
    },
    /// Bad arguments or options (dimension mismatch, non-finite times, bad tolerances, ...);
    /// the message names the offending item.
    InvalidInput {
        /// What is wrong.
        message: String,
    },
}

/// Formats a state vector compactly for error messages.
struct State<'a>(&'a [f64]);

impl fmt::Display for State<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[")?;
        for (i, v) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{v:e}")?;
        }
        write!(f, "]")
    }
}

impl fmt::Display for OdeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OdeError::Rhs { t, message } => {
                write!(f, "right-hand side failed at t = {t}: {message}")
            }
            OdeError::NonFinite { t, y } => write!(
                f,
                "non-finite state or derivative in the step from t = {t}; state at t: {}",
                State(y)
            ),
            OdeError::StepSizeTooSmall { t, h, y } => write!(
                f,
                "step size too small (h = {h:e}) at t = {t}; state: {}",
                State(y)
            ),
            OdeError::TooManySteps { t, y } => write!(
                f,
                "maximum number of steps reached at t = {t}; state: {}",
                State(y)
            ),
            OdeError::EventNonFinite { index, t, y } => write!(
                f,
                "event function {index} returned a non-finite value at t = {t}; state: {}",
                State(y)
            ),
            OdeError::InvalidInput { message } => write!(f, "invalid ODE input: {message}"),
        }
    }
}

impl std::error::Error for OdeError {}

impl From<OdeError> for crate::error::Error {
    /// Bad input maps to [`Error::Input`](crate::error::Error::Input), every other failure
    /// to [`Error::Diverged`](crate::error::Error::Diverged) with the time and state.
    fn from(e: OdeError) -> Self {
        match e {
            OdeError::InvalidInput { .. } => crate::error::Error::input_line(e.to_string()),
            _ => crate::error::Error::diverged(e.to_string()),
        }
    }
}

impl OdeError {
    /// The failure as the library's user-facing error, the one translation every driver
    /// uses: bad input is [`Error::Input`](crate::error::Error::Input), every other failure
    /// [`Error::Diverged`](crate::error::Error::Diverged) naming `what` failed, the time, why
    /// and the state as `describe` writes it (`fallback` when the error carries no state),
    /// with the state also as (name, value) pairs for the entries `names` names.
    pub fn into_error(
        self,
        what: &str,
        names: &[String],
        describe: impl Fn(&[f64]) -> String,
        fallback: &[f64],
    ) -> crate::error::Error {
        use crate::error::Error;
        let t = self
            .time()
            .map_or_else(|| "?".to_string(), |t| format!("{t:.6}"));
        let why = match &self {
            OdeError::InvalidInput { message } => {
                return Error::input_line(format!("{what}: {message}"));
            }
            OdeError::Rhs { message, .. } => format!("right-hand side failed: {message}"),
            OdeError::NonFinite { .. } => "non-finite state or derivative in the step".into(),
            OdeError::StepSizeTooSmall { h, .. } => format!("step size too small (h = {h:e})"),
            OdeError::TooManySteps { .. } => {
                "maximum number of steps reached (raise solver.max_steps)".into()
            }
            OdeError::EventNonFinite { index, .. } => {
                format!("event function {index} returned a non-finite value")
            }
        };
        let y = self.state().unwrap_or(fallback);
        let reason = format!("{what} failed at t = {t} s: {why}; state: {}", describe(y));
        let state = names.iter().cloned().zip(y.iter().copied()).collect();
        match self.time() {
            Some(at) => Error::diverged_at(reason, at, state),
            None => Error::Diverged {
                t: None,
                state,
                reason,
            },
        }
    }

    /// The last state the error carries, if any.
    pub fn state(&self) -> Option<&[f64]> {
        match self {
            OdeError::NonFinite { y, .. }
            | OdeError::StepSizeTooSmall { y, .. }
            | OdeError::TooManySteps { y, .. }
            | OdeError::EventNonFinite { y, .. } => Some(y),
            OdeError::Rhs { .. } | OdeError::InvalidInput { .. } => None,
        }
    }

    /// The time at which integration stopped, if the error has one.
    pub fn time(&self) -> Option<f64> {
        match self {
            OdeError::Rhs { t, .. }
            | OdeError::NonFinite { t, .. }
            | OdeError::StepSizeTooSmall { t, .. }
            | OdeError::TooManySteps { t, .. }
            | OdeError::EventNonFinite { t, .. } => Some(*t),
            OdeError::InvalidInput { .. } => None,
        }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        OdeError::InvalidInput {
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_time_and_state() {
        let e = OdeError::StepSizeTooSmall {
            t: 0.5,
            h: 1e-17,
            y: vec![1.0, 2.0],
        };
        let s = e.to_string();
        assert!(
            s.contains("t = 0.5") && s.contains("step size") && s.contains("2e0"),
            "{s}"
        );
        let e: crate::error::Error = OdeError::invalid("rtol: bad").into();
        assert!(matches!(e, crate::error::Error::Input { .. }));
    }
}
