//! The right-hand side `y' = f(t, y)` of the system.

/// A fallible right-hand side `dy = f(t, y)`. An `Err` aborts the integration with
/// [`OdeError::Rhs`](super::OdeError::Rhs) carrying the time and the message.
pub trait Rhs {
    /// Writes `f(t, y)` into `dy` (both of the system's dimension).
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String>;
}

impl<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), String>> Rhs for F {
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        self(t, y, dy)
    }
}
