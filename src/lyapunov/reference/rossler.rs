//! The Rössler system `x' = −y − z`, `y' = x + a y`, `z' = b + z (x − c)`; with
//! a = b = 0.2, c = 5.7 its largest exponent is about 0.0714 (literature value).

use crate::lyapunov::system::GenericRhs;
use crate::scalar::Scalar;

/// The Rössler system with settable parameters (defaults a = b = 0.2, c = 5.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rossler {
    /// Parameter a.
    pub a: f64,
    /// Parameter b.
    pub b: f64,
    /// Parameter c.
    pub c: f64,
}

impl Default for Rossler {
    fn default() -> Self {
        Rossler {
            a: 0.2,
            b: 0.2,
            c: 5.7,
        }
    }
}

impl Rossler {
    /// The Rössler system with the given parameters.
    pub fn new(a: f64, b: f64, c: f64) -> Self {
        Rossler { a, b, c }
    }
    /// A start point near the attractor, `(1, 1, 0)`.
    pub fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 1.0, 0.0]
    }
}

impl GenericRhs for Rossler {
    type Workspace<T: Scalar> = ();
    fn workspace<T: Scalar>(&self) {}
    fn dim(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        ["x", "y", "z"].map(String::from).to_vec()
    }
    fn eval<T: Scalar>(&self, _t: f64, s: &[T], ds: &mut [T], _ws: &mut ()) -> Result<(), String> {
        let (x, y, z) = (s[0], s[1], s[2]);
        ds[0] = -y - z;
        ds[1] = x + y * self.a;
        ds[2] = z * (x - self.c) + self.b;
        Ok(())
    }
}
