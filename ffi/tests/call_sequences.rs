//! The fuzz target's call-sequence invariant (ffi/tests/support/calls.rs), run on seeded random
//! byte strings on every `cargo test`. `cargo fuzz run calls` explores the same driver
//! with coverage guidance.

#[path = "support/calls.rs"]
mod calls;

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro128PlusPlus;

/// Sequences and bytes per sequence; miri interprets every instruction, so it runs few.
const SEQUENCES: u64 = if cfg!(miri) { 2 } else { 64 };
const BYTES: usize = if cfg!(miri) { 120 } else { 1200 };

#[test]
fn random_call_sequences_keep_every_invariant() {
    let mut total = calls::Outcome::default();
    for seed in 0..SEQUENCES {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(seed);
        let mut data = vec![0u8; BYTES];
        rng.fill_bytes(&mut data);
        // Start most sequences with an init of state 0 with a valid config, so the rest of
        // the calls reach an initialised network: in f32 (arithmetic byte 1) for even
        // seeds, in fixed point (9) for odd ones.
        if !seed.is_multiple_of(4) {
            let arithmetic = if seed % 2 == 0 { 1 } else { 9 };
            data[..9].copy_from_slice(&[0, 0, 1, 3, 5, 1, 7, arithmetic, 1]);
        }
        let o = calls::run(&data);
        total.calls += o.calls;
        total.ok += o.ok;
        total.refused += o.refused;
        total.saves += o.saves;
        total.loads_ok += o.loads_ok;
        total.fixed_saves += o.fixed_saves;
        total.fixed_loads_ok += o.fixed_loads_ok;
    }
    println!("{total:?}");
    // The driver must reach both outcomes and the persistence paths, or it tests little.
    assert!(total.ok > total.calls / 10, "{total:?}");
    assert!(total.refused > total.calls / 10, "{total:?}");
    if !cfg!(miri) {
        assert!(total.saves > 0 && total.loads_ok > 0, "{total:?}");
        // Both arithmetics: fixed-point states are saved and restored too.
        assert!(
            total.saves > total.fixed_saves && total.fixed_saves > 0,
            "{total:?}"
        );
        assert!(total.fixed_loads_ok > 0, "{total:?}");
    }
}

/// The same driver from trained states with stray bytes written over them
/// (`calls::run_from_corrupted`): the answers with ALSM_OK stay in range, saved blobs load,
/// refusals change nothing.
#[test]
fn random_calls_on_corrupted_states_keep_every_promise() {
    let mut total = calls::Outcome::default();
    for seed in 0..SEQUENCES / 4 {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(1000 + seed);
        let mut data = vec![0u8; BYTES];
        rng.fill_bytes(&mut data);
        // One of the trained states, with 1 to 16 stray bytes.
        data[1] = 1 + (data[1] % 16);
        let o = calls::run_from_corrupted(&data);
        total.calls += o.calls;
        total.ok += o.ok;
        total.refused += o.refused;
    }
    println!("{total:?}");
    assert!(total.ok > 0 && total.refused > 0, "{total:?}");
}

/// A sequence the `state` fuzz target found: stray bytes made a trained f32 state's
/// Omega(OUT) 100.0007, and `alsm_stats` answered ALSM_OK with a learning rate of 1.000007
/// (R6's 0.01 Omega(OUT)). A stats answer outside its documented range is now refused.
#[test]
fn stats_refuses_a_learning_rate_above_one_from_a_corrupted_ambiguity() {
    let data = [
        39, 2, 192, 220, 92, 220, 220, 35, 220, 92, 220, 220, 35, 130, 255, 225, 225, 225, 225,
        225, 93, 220, 220, 92, 220, 220, 130, 186, 186, 186, 186, 186,
    ];
    let o = calls::run_from_corrupted(&data);
    assert!(o.refused > 0, "{o:?}");
}
