//! Pinned state: the checksum and the saved blob of seeded runs, in both arithmetics, as
//! the code computed them before the core was restructured (commit ecfd6ab; the C ABI's
//! pins are in ffi/tests/pinned.rs). A change that
//! moves code around must keep every value here: the blob bytes (hashed whole) are the
//! save format, and the checksum is what `alsm_checksum` reports to a port.
#![cfg(not(miri))] // thousands of steps of a 150-neuron network

use alsm::rule::bits;
use alsm::{ClSetting, Config, DefaultFixedNetwork, DefaultNetwork, Learner, LrSetting, Rule};

/// 64-bit FNV-1a over bytes.
fn fnv64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

/// Uniform noise in [-30, 30) from a 32-bit xorshift generator.
fn noise(x: &mut u32) -> f32 {
    *x ^= *x << 13;
    *x ^= *x >> 17;
    *x ^= *x << 5;
    (*x >> 20) as f32 / 4096.0 * 60.0 - 30.0
}

/// `steps` steps of reaches toward a target that changes every 300 steps, rewarded with
/// every kind in turn; returns (checksum, blob length, FNV-64 of the blob).
fn run<L: Learner>(config: &Config, steps: usize) -> (u32, usize, u64) {
    let mut net = L::new(config).unwrap();
    let n = config.n_objects;
    let mut x = 0x2545_f491u32;
    for k in 0..steps {
        let target = (k / 300) % n;
        if k % 300 == 0 {
            net.set_target((k / 300 % 4 != 3).then_some(target))
                .unwrap();
        }
        let sto: [f32; 8] = core::array::from_fn(|i| {
            let base = if i == target { 280.0 } else { -50.0 };
            base + noise(&mut x)
        });
        net.step(&sto[..n]).unwrap();
        if k % 300 == 299 {
            match (k / 300) % 4 {
                0 => net.reward(alsm::Reward::PosKnown, Some(target)).unwrap(),
                1 => net.reward(alsm::Reward::NegKnown, Some(target)).unwrap(),
                2 => net.reward(alsm::Reward::AllNeg, None).unwrap(),
                _ => {
                    net.reward_auto(target).unwrap();
                }
            }
        }
    }
    let mut blob = vec![0u8; L::SAVE_MAX_SIZE];
    let len = net.save(&mut blob).unwrap();
    (net.checksum(), len, fnv64(&blob[..len]))
}

fn configs() -> [Config; 4] {
    let base = Config {
        seed: 1,
        ..Config::default()
    };
    [
        base,
        Config {
            n_objects: 3,
            lr: LrSetting::R3,
            cl: ClSetting::L4,
            tf: 3_000,
            ..base
        },
        Config {
            n_objects: 4,
            lr: LrSetting::R5,
            cl: ClSetting::L5,
            rule: Rule(bits::REACH_AMBIGUITY | bits::LEAKY_OUTPUT | bits::NORMALISED_UPDATE),
            ..base
        },
        Config {
            n_objects: 8,
            rule: Rule(bits::ALL),
            ..Config::improved(8)
        },
    ]
}

/// (checksum, blob length, FNV-64 of the blob) of each of `configs()`, for the f32 network
/// and then for the fixed-point one. The fixed-point values were pinned again, on purpose,
/// when its step moved to 32-bit products (16-bit coefficients, `alsm::q`), and again when
/// its quadratic moved to 16-bit precision (one 16 x 16-bit product for 0.2 |v + 62.5| and
/// one for its square): the f32 values and the blob layout did not move.
const PINNED: [(u32, usize, u64); 8] = [
    (2658850205, 3828, 11122568822938463714),
    (3848820547, 4436, 13009734501951824439),
    (2306900976, 5044, 3606945519112642479),
    (842063265, 7476, 3732858900721149196),
    (2680413978, 5036, 5589199269764565388),
    (3951018640, 6248, 2241656382076681014),
    (3220431155, 7460, 2920880048211615335),
    (2341593848, 12308, 12579270068411078784),
];

fn pins<L: Learner>() -> Vec<(u32, usize, u64)> {
    configs().iter().map(|c| run::<L>(c, 3_000)).collect()
}

#[test]
fn f32_checksums_and_blobs_are_pinned() {
    assert_eq!(pins::<DefaultNetwork>(), PINNED[..4]);
}

#[test]
fn fixed_point_checksums_and_blobs_are_pinned() {
    assert_eq!(pins::<DefaultFixedNetwork>(), PINNED[4..]);
}
