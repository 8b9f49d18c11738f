//! A fixed-seed pseudo-random source, so that the Lanczos start block (and
//! hence the whole eigenbasis) is the same on every run and platform.

/// xorshift64* (Vigna 2016): tiny, fast, and good enough for start vectors.
pub(crate) struct XorShift64 {
    state: u64,
}

impl XorShift64 {
    pub(crate) fn new(seed: u64) -> Self {
        // The all-zero state is a fixed point of xorshift.
        XorShift64 { state: seed.max(1) }
    }

    /// A uniform value in [-1, 1).
    pub(crate) fn next_symmetric(&mut self) -> f64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        let bits = x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        (bits as f64) * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}
