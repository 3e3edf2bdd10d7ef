//! The scalar type the dynamics and the closed loop are generic over.
//!
//! Every algorithm is written once for any `T: Scalar`; with `T = f64` it is the plain
//! numeric code, with a dual number from `num-dual` the same code returns exact derivatives
//! (forward-mode automatic differentiation).

use num_dual::DualNum;

/// A real scalar: `f64` or a forward-mode dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy + nalgebra::Scalar {
    /// A constant (derivative part zero).
    #[inline(always)]
    fn c(x: f64) -> Self {
        Self::from(x)
    }
    /// The real (value) part.
    #[inline(always)]
    fn val(&self) -> f64 {
        self.re()
    }
}

impl<T> Scalar for T where T: DualNum<Primitive = f64> + Copy + nalgebra::Scalar {}
