//! Seeded randomness for the world: one generator per run, and the seed derivation that
//! makes a sweep deterministic whatever the thread count.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64's finaliser: a bijective mix of 64 bits, so that nearby inputs (run indices,
/// rep numbers) give unrelated seeds.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of one run, from the sweep's seed and the run's coordinates. It depends on
/// nothing else (not on the run's position in a thread's queue), so every thread count
/// gives the same runs.
pub fn run_seed(seed: u64, setting: usize, lr: usize, cl: usize, rep: usize) -> u64 {
    let coords = ((setting as u64) << 48) | ((lr as u64) << 40) | ((cl as u64) << 32) | rep as u64;
    mix64(mix64(seed) ^ coords)
}

/// Streams derived from a run seed: the network's init and the world's draws must not
/// share a stream, or changing one would shift the other.
pub const STREAM_NETWORK: u64 = 1;
pub const STREAM_WORLD: u64 = 2;

/// The seed of one stream of a run.
pub fn stream_seed(run_seed: u64, stream: u64) -> u64 {
    mix64(run_seed ^ mix64(stream))
}

/// The world's random generator.
pub struct SimRng(Xoshiro256PlusPlus);

impl SimRng {
    pub fn new(seed: u64) -> Self {
        SimRng(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in 0..n (n >= 1), by rejection so that it is unbiased.
    pub fn below(&mut self, n: usize) -> usize {
        let n = n.max(1) as u64;
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let x = self.0.next_u64();
            if x < zone {
                return (x % n) as usize;
            }
        }
    }

    /// Standard normal, Box-Muller (one of the pair is discarded: simplicity over speed,
    /// this is drawn a few times per reach, not per step).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]: ln is finite
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Fisher-Yates shuffle.
    pub fn shuffle<T>(&mut self, xs: &mut [T]) {
        for i in (1..xs.len()).rev() {
            let j = self.below(i + 1);
            xs.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_seeds_differ_across_coordinates() {
        let mut seen = std::collections::HashSet::new();
        for s in 0..4 {
            for lr in 0..7 {
                for cl in 0..7 {
                    for rep in 0..3 {
                        assert!(seen.insert(run_seed(1, s, lr, cl, rep)));
                    }
                }
            }
        }
        assert_ne!(run_seed(1, 0, 0, 0, 0), run_seed(2, 0, 0, 0, 0));
    }

    #[test]
    fn uniform_and_normal_are_sane() {
        let mut r = SimRng::new(7);
        let n = 20_000;
        let (mut m, mut m2) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            let z = r.normal();
            m += z;
            m2 += z * z;
        }
        let mean = m / n as f64;
        let var = m2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.05, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "var {var}");
    }
}
