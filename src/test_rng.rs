//! A tiny deterministic generator for the unit tests' random problems.

/// Xorshift64: numbers in [−1, 1) from a nonzero seed, the same on every run.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// The next number in [−1, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}
