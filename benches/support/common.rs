//! What the benches share: a small seeded generator, so that every run times
//! the same inputs, and the short criterion configuration.

use std::time::Duration;

/// Criterion kept short for the stage benches: half a second of warm-up, two
/// of measurement, 20 samples, fewer bootstrap resamples, no plots.
pub fn quick() -> criterion::Criterion {
    criterion::Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20)
        .nresamples(10_000)
        .without_plots()
}

/// xorshift64*.
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed` (zero is replaced by one: xorshift has no zero state).
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}
