//! Golden behaviour: a hash of everything the network computes over a seeded reach stream.
//!
//! The hashes below were computed by the step as it stood before any performance work
//! (commit 4f4ac80). Every optimisation of the step must keep them, bit for bit: they cover
//! the outputs, charges, v and u after every step, the spike count of every step, the
//! learning state and the readout weights after every reward, over learning and testing.

#[path = "../bench/common/reach.rs"]
#[allow(dead_code)]
mod reach;

use alsm::{ClSetting, Config, LrSetting, Network};
use reach::Reaches;

/// FNV-1a over 32-bit words.
struct Fnv(u64);

impl Fnv {
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
    fn f32s(&mut self, xs: &[f32]) {
        xs.iter().for_each(|x| self.word(x.to_bits()));
    }
}

/// Runs `learn` learning steps then `test` testing steps; returns the hash and the spikes.
fn run<const N: usize, const M: usize, const F: usize, const FI: usize>(
    config: &Config,
    learn: usize,
    test: usize,
) -> (u64, u64) {
    let mut net = Network::<N, M, F, FI>::new(config).unwrap();
    let n = config.n_objects;
    let mut stream = Reaches::<M>::new(config.seed ^ 0x5eed, n);
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for k in 0..learn + test {
        let s = stream.next_sample();
        let learning = k < learn;
        net.set_target(learning.then_some(s.target)).unwrap();
        let before = net.stats().spikes;
        net.step(&s.sto[..n]).unwrap();
        h.word((net.stats().spikes - before) as u32);
        h.f32s(net.outputs());
        h.f32s(net.charges());
        h.f32s(&net.neurons().v);
        h.f32s(&net.neurons().u);
        h.word(net.leak().to_bits());
        if s.end_of_reach {
            if learning {
                let kind = net.reward_auto(s.target).unwrap();
                h.word(kind as u32);
                h.f32s(net.readout_weights().as_slice());
                h.word(net.learning_rate().to_bits());
            } else {
                h.word(net.predict().object as u32);
                net.clear_outputs();
            }
        }
    }
    h.word(net.stats().peak_charge.to_bits());
    (h.0, net.stats().spikes)
}

fn config(n_objects: usize, seed: u64, lr: LrSetting, cl: ClSetting) -> Config {
    Config {
        n_objects,
        seed,
        lr,
        cl,
        tf: 12_000,
        ..Config::default()
    }
}

#[test]
fn paper_size_four_objects_adaptive() {
    let c = config(4, 11, LrSetting::R6, ClSetting::L6);
    assert_eq!(
        run::<150, 4, 16, 32>(&c, 12_000, 3_000),
        (16502384850423285937, 15113),
        "behaviour changed"
    );
}

#[test]
fn paper_size_default_capacity_exponential_schedules() {
    let c = config(2, 3, LrSetting::R4, ClSetting::L3);
    assert_eq!(
        run::<150, 8, 16, 32>(&c, 10_000, 2_000),
        (9167596916327931366, 5550)
    );
}

#[test]
fn paper_size_input_ambiguity_and_constant_leak() {
    let c = config(3, 5, LrSetting::R5, ClSetting::L2);
    assert_eq!(
        run::<150, 4, 16, 32>(&c, 8_000, 2_000),
        (15230645239498971970, 7768)
    );
    let c = config(4, 6, LrSetting::R0, ClSetting::L5);
    assert_eq!(
        run::<150, 4, 16, 32>(&c, 8_000, 2_000),
        (6628442508021527592, 9304)
    );
}

#[test]
fn other_sizes() {
    let c = config(4, 7, LrSetting::R6, ClSetting::L1);
    assert_eq!(
        run::<50, 4, 16, 32>(&c, 6_000, 1_000),
        (4885503210868706899, 4004)
    );
    assert_eq!(
        run::<300, 4, 8, 32>(&c, 4_000, 1_000),
        (15642731490362382780, 4807)
    );
    assert_eq!(
        run::<1000, 4, 16, 64>(&c, 2_000, 500),
        (17071905079352825981, 6011)
    );
}
