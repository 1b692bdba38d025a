//! Random configurations within the joint ranges, for the restarts: ChaCha8 from a `u64` seed, so a
//! sequence is the same on every machine.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// Draws `q_i = lo_i + u (hi_i − lo_i)`, `u` uniform in `[0, 1)` (53 random bits).
#[derive(Debug, Clone)]
pub(crate) struct Sampler {
    rng: ChaCha8Rng,
}

impl Sampler {
    pub(crate) fn new(seed: u64) -> Self {
        Sampler { rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// Restarts the sequence of `seed`.
    pub(crate) fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// One uniform number in `[0, 1)`.
    #[inline]
    pub(crate) fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A configuration uniform in the box `[lo, hi]` into `q`.
    pub(crate) fn fill(&mut self, lo: &[f64], hi: &[f64], q: &mut [f64]) {
        for i in 0..q.len() {
            q[i] = lo[i] + self.unit() * (hi[i] - lo[i]);
        }
    }
}
