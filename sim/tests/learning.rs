//! The learning protocol end to end on the simplest case the paper reports.

use alsm::{ClSetting, LrSetting};
use alsm_sim::protocol::{run, NoObserver, RunSpec, Setting};
use alsm_sim::rng::run_seed;

/// Setting A, R6/L6 (both adaptive), paper durations, the run `alsm-sim run --setting A
/// --lr 6 --cl 6 --seed 1` makes. Chance is 50% (two objects; a tie counts as wrong).
/// Observed when this test was written: 100% of 16 test reaches, with 94 learning reaches.
/// The bound is "well above chance", not the observed figure, and nothing was tuned to pass.
#[test]
fn setting_a_with_adaptive_lr_and_cl_learns_well_above_chance() {
    let spec = RunSpec::paper(
        Setting::A,
        LrSetting::R6,
        ClSetting::L6,
        0,
        run_seed(1, 0, 6, 6, 0),
    );
    let r = run(&spec, &mut NoObserver).unwrap();
    eprintln!(
        "A R6/L6 seed 1: success {:.3} over {} test reaches; early {:?}; PosKnown {} NegKnown {} AllNeg {}",
        r.success, r.test_reaches, r.early_fraction, r.pos_known, r.neg_known, r.all_neg
    );
    assert!(r.test_reaches >= 10);
    assert!(
        r.success >= 0.8,
        "success {} is not well above the 0.5 of chance",
        r.success
    );
    assert!(!r.constant_answer);
}
