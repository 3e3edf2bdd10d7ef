//! The episodes' random numbers: PCG-64 streams, uniform doubles from their top 53 bits
//! (the same numbers on every platform and every version of this crate).

use rand_pcg::Pcg64;
use rand_pcg::rand_core::{Rng, SeedableRng};

/// A seeded generator of uniform numbers in [0, 1).
#[derive(Clone, Debug)]
pub struct Uniform(Pcg64);

impl Uniform {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Uniform(Pcg64::seed_from_u64(seed))
    }

    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}
