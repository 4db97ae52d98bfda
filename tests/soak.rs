//! Long runs: every LR/CL setting, random in-range inputs, rewards of every kind at random
//! moments, save/load round trips; every charge, weight and potential stays finite and
//! inside `config::bounds` (`Network::check_invariants`). And the saturation itself: charge
//! and W_o reach their bounds and stay there.
//!
//! The 10^7-step soak is `#[ignore]`d in the debug suite; run it in release:
//!   cargo test --release --test soak -- --ignored soak
//! `bench/soak.sh` runs 10^8 steps.
#![cfg(not(miri))] // far too long for an interpreter; miri covers the same code in unit tests

#[path = "support/soak.rs"]
mod soak;

use alsm::config::bounds;
use alsm::{ClSetting, Config, DefaultNetwork, LrSetting};
use soak::{Drive, Subject};

#[test]
fn every_setting_short_soak() {
    let r = soak::every_setting::<DefaultNetwork>(3_000, 1, Drive::Extreme);
    println!("{r:?}");
    assert_eq!(r.steps, 49 * 3_000);
    assert!(r.rewards > 49 && r.round_trips >= 49 * 2, "{r:?}");
}

/// 10^7 steps: half reach-like, half with bursts at the input clamp.
#[test]
#[ignore = "10^7 steps: run in release, cargo test --release --test soak -- --ignored soak"]
fn soak_ten_million_steps() {
    let steps_each = 10_000_000u64.div_ceil(2 * 49);
    let mut total = soak::every_setting::<DefaultNetwork>(steps_each, 7, Drive::Reach);
    total.add(&soak::every_setting::<DefaultNetwork>(
        steps_each,
        8,
        Drive::Extreme,
    ));
    println!("{total:?}");
    assert!(total.steps >= 10_000_000, "{total:?}");
    assert!(total.max_charge <= bounds::CHARGE && total.max_weight <= bounds::READOUT);
}

/// The 10^8 steps of bench/soak.sh, with the step count from ALSM_SOAK_STEPS.
#[test]
#[ignore = "bench/soak.sh runs this in release"]
fn soak_from_env() {
    let steps: u64 = std::env::var("ALSM_SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000_000);
    let steps_each = steps.div_ceil(2 * 49);
    let mut total = soak::every_setting::<DefaultNetwork>(steps_each, 17, Drive::Reach);
    total.add(&soak::every_setting::<DefaultNetwork>(
        steps_each,
        18,
        Drive::Extreme,
    ));
    println!("soak: {total:?}");
    assert!(total.steps >= steps);
}

/// The saturation itself: with the largest charge unit and no leak (L0) the charge of the
/// fast-firing neurons reaches bounds::CHARGE and stays exactly there, and with the largest
/// eta the rewards drive W_o to +-bounds::READOUT, where it stays; all of it finite.
#[test]
fn charge_and_readout_saturate_at_their_bounds_and_stay_there() {
    let config = Config {
        n_objects: 3,
        lr: LrSetting::R0,
        cl: ClSetting::L0,
        charge_unit: 1.0e4,
        eta: 1.0e3,
        ..Config::default()
    };
    let mut net = DefaultNetwork::new(&config).unwrap();
    let first = soak::run(&mut net, 40_000, 3, Drive::Extreme, 0);
    assert_eq!(first.max_charge, bounds::CHARGE, "{first:?}");
    assert_eq!(first.max_weight, bounds::READOUT, "{first:?}");
    // Keep going, far past saturation: the bounds hold, with round trips on the way.
    let long = soak::run(&mut net, 200_000, 4, Drive::Extreme, 50_000);
    assert_eq!(long.max_charge, bounds::CHARGE);
    assert_eq!(long.max_weight, bounds::READOUT);
    let saturated = net
        .charges()
        .iter()
        .filter(|&&c| c == bounds::CHARGE)
        .count();
    // One more PosKnown: row 0 moves up, rows 1 and 2 down, by eta * 0.1 * CHARGE = 1.6e9
    // at the saturated neurons, far past the bound on both sides.
    net.reward(alsm::Reward::PosKnown, Some(0)).unwrap();
    let w = net.readout_weights();
    let (top, bottom) = (
        w.iter().filter(|&&x| x == bounds::READOUT).count(),
        w.iter().filter(|&&x| x == -bounds::READOUT).count(),
    );
    println!("saturated charges {saturated}, weights at +{top} / -{bottom}");
    assert!(saturated > 0 && top > 0 && bottom > 0);
    assert!(net.check().is_ok());
}

/// A paper-faithful 3-minute run (180,000 steps of 1 ms, the default Cu and eta) stays far
/// below the bounds even with no leak (L0) and the largest fixed LR (R0): the bounds only
/// catch runaway, they do not shape normal learning.
#[test]
fn a_paper_faithful_three_minute_run_stays_far_below_the_bounds() {
    for (lr, cl) in [
        (LrSetting::R0, ClSetting::L0),
        (LrSetting::R6, ClSetting::L6),
    ] {
        let config = Config {
            n_objects: 4,
            lr,
            cl,
            ..Config::default()
        };
        let mut net = DefaultNetwork::new(&config).unwrap();
        let r = soak::run(&mut net, 180_000, 5, Drive::Reach, 0);
        println!("{lr:?}/{cl:?}: {r:?}");
        assert!(r.max_charge < bounds::CHARGE / 10.0, "{r:?}");
        assert!(r.max_weight < bounds::READOUT / 10.0, "{r:?}");
    }
}
