//! The core's allocation-free spectral-radius estimate against nalgebra's full eigenvalue
//! computation of the same matrix.

use alsm::reservoir::Reservoir;
use nalgebra::DMatrix;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro128PlusPlus;

/// Relative tolerance: the power-iteration growth rate after 512 iterations. Measured errors
/// over these seeds were at most 0.3 % when this was written (the test prints them).
const TOLERANCE: f32 = 0.01;

fn check<const N: usize, const F: usize>(seed: u64, n_exc: usize) {
    let mut rng = Xoshiro128PlusPlus::seed_from_u64(seed);
    let r = Reservoir::<N, 1, F, 1>::generate(&mut rng, n_exc, 1.0, 1.0, 1.0).unwrap();
    let mut w = DMatrix::<f64>::zeros(N, N);
    for j in 0..N {
        for k in 0..F {
            w[(r.tables.targets[j][k] as usize, j)] += r.weight(j, k) as f64;
        }
    }
    let exact = w
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0f64, f64::max) as f32;
    let est = r.raw_spectral_radius;
    let rel = (est - exact).abs() / exact;
    println!(
        "N={N} F={F} seed={seed}: estimate {est:.5}, nalgebra {exact:.5}, relative error {rel:.5}"
    );
    assert!(rel < TOLERANCE, "relative error {rel}");
}

#[test]
#[cfg_attr(miri, ignore)] // full eigenvalue decompositions: far too slow interpreted
fn power_iteration_matches_nalgebra_eigenvalues() {
    for seed in 1..=5 {
        check::<150, 16>(seed, 94);
    }
    check::<50, 8>(11, 31);
    check::<300, 16>(12, 188);
    // All excitatory: a real, positive Perron root.
    check::<150, 16>(13, 150);
}
