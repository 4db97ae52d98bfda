//! The background current (`rule::bits::BACKGROUND_CURRENT`) in both arithmetics: it makes a
//! reservoir with no input fire, its draws follow the seed and the step counter only, and a
//! saved network goes on with the same draws.

use alsm::rule::bits;
use alsm::{Config, FixedNetwork, Network, Rule};

/// Steps at rest (STO = 0) per run: half a second.
const STEPS: usize = 500;

fn config(seed: u64, rule: u32) -> Config {
    Config {
        seed,
        rule: Rule(rule),
        ..Config::default()
    }
}

/// The same tests for the f32 and for the fixed-point network.
macro_rules! background_tests {
    ($name:ident, $net:ty) => {
        mod $name {
            use super::*;

            /// Spikes of every step of `STEPS` steps at rest from `net`.
            fn at_rest(net: &mut $net) -> Vec<u64> {
                (0..STEPS)
                    .map(|_| {
                        let before = net.stats().spikes;
                        net.step(&[0.0, 0.0]).unwrap();
                        net.stats().spikes - before
                    })
                    .collect()
            }

            fn run(seed: u64, rule: u32) -> (Vec<u64>, u32) {
                let mut net = <$net>::new(&config(seed, rule)).unwrap();
                (at_rest(&mut net), net.checksum())
            }

            #[test]
            fn the_reservoir_fires_at_rest_only_with_the_background_current() {
                let (quiet, _) = run(1, 0);
                assert!(
                    quiet.iter().all(|&s| s == 0),
                    "the paper's reservoir is silent"
                );
                let (active, _) = run(1, bits::BACKGROUND_CURRENT);
                let total: u64 = active.iter().sum();
                // Between 2 and 10 Hz per neuron over the half second (seed 1 gives 3.3 Hz):
                // a few Hz, as in Izhikevich's network; none would be no effect, far more a
                // runaway.
                assert!(total > 150, "{total} spikes in {STEPS} steps");
                assert!(
                    total < 150 * STEPS as u64 / 100,
                    "{total} spikes in {STEPS} steps"
                );
            }

            #[test]
            fn the_draws_follow_the_seed() {
                let rule = bits::BACKGROUND_CURRENT;
                assert_eq!(run(1, rule), run(1, rule), "the same seed, the same run");
                assert_ne!(run(1, rule).0, run(2, rule).0, "another seed, other spikes");
            }

            #[test]
            fn a_loaded_network_goes_on_with_the_same_draws() {
                let mut original = <$net>::new(&config(3, bits::BACKGROUND_CURRENT)).unwrap();
                at_rest(&mut original);
                let mut blob = vec![0u8; <$net>::SAVE_MAX_SIZE];
                let len = original.save(&mut blob).unwrap();
                let mut restored = <$net>::new(&config(9, 0)).unwrap();
                restored.load(&blob[..len]).unwrap();
                assert_eq!(restored.checksum(), original.checksum());
                let after = at_rest(&mut original);
                assert_eq!(at_rest(&mut restored), after);
                assert_eq!(restored.checksum(), original.checksum());
                assert!(after.iter().sum::<u64>() > 0);
            }
        }
    };
}

background_tests!(float, Network<150, 8>);
background_tests!(fixed, FixedNetwork<150, 8>);
