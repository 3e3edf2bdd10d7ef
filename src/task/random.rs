//! The episodes' random numbers: PCG-64 streams, uniform doubles from their top 53 bits
//! (the same numbers on every platform and every version of this crate).

use rand_pcg::Pcg64;
use rand_pcg::rand_core::{Rng, SeedableRng};

/// A seeded generator of uniform numbers in [0, 1), and of standard normal ones from them.
#[derive(Clone, Debug)]
pub struct Uniform {
    pcg: Pcg64,
    /// The second normal number of the last Box–Muller pair, not yet used.
    spare: Option<f64>,
}

impl Uniform {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Uniform {
            pcg: Pcg64::seed_from_u64(seed),
            spare: None,
        }
    }

    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        (self.pcg.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number: Box–Muller on two uniform numbers gives two independent
    /// ones (radius times cosine and sine), the second kept for the next call, so each
    /// pair costs one logarithm, one square root and one sine-cosine.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - self.next();
        let u2 = self.next();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}
