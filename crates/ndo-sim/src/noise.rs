//! Deterministic Gaussian noise for simulated sensors.

use ndo_core::Scalar;

/// A seeded Gaussian noise source: SplitMix64 for the bits, Box–Muller for
/// the shape. The same seed gives the same sequence on every platform that
/// has the same libm, with no allocation and no global state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianNoise {
    state: u64,
    spare: Option<f64>,
}

impl GaussianNoise {
    /// A source seeded with `seed`.
    pub const fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1]: the top 53 bits, shifted off zero.
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal sample.
    pub fn standard_normal<T: Scalar>(&mut self) -> T {
        if let Some(z) = self.spare.take() {
            return T::of(z);
        }
        let u1 = T::of(self.uniform());
        let u2 = T::of(self.uniform());
        let r = (-T::of(2.0) * u1.ln()).sqrt();
        let (s, c) = (T::two_pi() * u2).sin_cos();
        self.spare = Some((r * s).to_f64());
        r * c
    }
}
