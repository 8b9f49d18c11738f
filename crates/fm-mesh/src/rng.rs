//! The workspace's one seeded random generator, for generated data: damaged
//! meshes ([`crate::damage`]), sampled dataset pairs, and test inputs
//! (`fm-test-support` re-exports it).
//!
//! splitmix64 (Steele, Lea & Flood 2014): small, fast, statistically good
//! for this use, and the same numbers on every platform for a seed. Not for
//! cryptography. (The eigensolver keeps its own xorshift start vectors, so
//! that the bases stay what they were.)

use ndarray::Array2;

/// splitmix64 with the draws the workspace needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The generator of `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 random bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-1, 1)`.
    pub fn symmetric(&mut self) -> f64 {
        self.uniform() * 2.0 - 1.0
    }

    /// Uniform in `0..n` (`n > 0`), by the multiply-shift reduction of 64
    /// random bits (no modulo bias worth speaking of).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Standard normal (Box-Muller).
    pub fn gaussian(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A uniformly distributed unit 3-vector (a normalized Gaussian vector).
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let p = [self.gaussian(), self.gaussian(), self.gaussian()];
            let l = crate::vec3::norm(p);
            if l > 1e-6 {
                return p.map(|x| x / l);
            }
        }
    }

    /// `count` distinct values of `0..n` in random order (partial
    /// Fisher-Yates; all of them when `count >= n`).
    pub fn distinct(&mut self, n: usize, count: usize) -> Vec<usize> {
        let mut all: Vec<usize> = (0..n).collect();
        let count = count.min(n);
        for i in 0..count {
            let j = i + self.below(n - i);
            all.swap(i, j);
        }
        all.truncate(count);
        all
    }

    /// A random permutation of `0..n`.
    pub fn permutation(&mut self, n: usize) -> Vec<usize> {
        self.distinct(n, n)
    }

    /// `len` values uniform in `0..n` (a random map into an n-vertex shape).
    pub fn map(&mut self, len: usize, n: usize) -> Vec<usize> {
        (0..len).map(|_| self.below(n)).collect()
    }

    /// A `rows x cols` matrix of entries uniform in `[-1, 1)`, row by row.
    pub fn matrix(&mut self, rows: usize, cols: usize) -> Array2<f64> {
        Array2::from_shape_fn((rows, cols), |_| self.symmetric())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_gives_one_sequence_and_seeds_differ() {
        let draw = |seed| {
            let mut r = SplitMix64::new(seed);
            (0..4).map(|_| r.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(draw(7), draw(7));
        assert_ne!(draw(7), draw(8));
        // The published first output of splitmix64 for seed 0.
        assert_eq!(draw(0)[0], 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn draws_stay_in_their_ranges_and_fill_them() {
        let mut r = SplitMix64::new(3);
        let u: Vec<f64> = (0..4000).map(|_| r.uniform()).collect();
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = u.iter().sum::<f64>() / u.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
        assert!((0..1000).all(|_| (-1.0..1.0).contains(&r.symmetric())));
        let mut seen = [0usize; 7];
        for _ in 0..7000 {
            seen[r.below(7)] += 1;
        }
        assert!(seen.iter().all(|&c| (800..1200).contains(&c)), "{seen:?}");
        let g: Vec<f64> = (0..4000).map(|_| r.gaussian()).collect();
        let var = g.iter().map(|x| x * x).sum::<f64>() / g.len() as f64;
        assert!((var - 1.0).abs() < 0.1, "{var}");
        let v = r.unit_vector();
        assert!((crate::vec3::norm(v) - 1.0).abs() < 1e-15);
        assert!(r.map(50, 9).iter().all(|&j| j < 9));
        let m = r.matrix(3, 4);
        assert!(m.dim() == (3, 4) && m.iter().all(|x| (-1.0..1.0).contains(x)));
    }

    #[test]
    fn permutations_and_distinct_draws_have_no_repeats() {
        let mut r = SplitMix64::new(11);
        let mut p = r.permutation(100);
        assert_ne!(p, (0..100).collect::<Vec<_>>());
        p.sort_unstable();
        assert_eq!(p, (0..100).collect::<Vec<_>>());
        let mut d = r.distinct(50, 20);
        assert_eq!(d.len(), 20);
        d.sort_unstable();
        d.dedup();
        assert_eq!(d.len(), 20);
        assert_eq!(r.distinct(5, 9).len(), 5);
    }
}
