//! Reservoir tables in flash: the C ABI's network.
//!
//! [`Network`] keeps its reservoir tables (16 synapses x 150 neurons of u16 target + u16
//! weight, plus the input synapses: about 10.6 KiB) inside the network by default. On a
//! microcontroller those tables never change after init, so the C ABI keeps them in a
//! `static` (flash, `.rodata`) instead, generated at build time by `build.rs` with the very
//! code and random stream [`Network::init`] uses, for the seed [`SEED`], and with each target
//! neuron in a byte (150 < 256): 7,968 bytes of flash instead of 10,624. Only the
//! neuron state, the charges and the learned readout sit in RAM.
//!
//! [`FlashTables`] is the zero-sized [`Tables`] type that stands for those statics (the state
//! holds no pointer to them), and [`FlashNetwork`] is `Network<150, 8>` on it: the same code,
//! step for step and bit for bit, as `Network<150, 8>` built with seed [`SEED`] (the tests
//! check it), every rule option included; [`FlashFixedNetwork`] is the fixed-point
//! `FixedNetwork<150, 8>` on it, likewise. The one difference is that the seed is fixed at
//! build time: a config with another seed is refused (`Error::Config`), and so, in a build
//! without the feature `inhibitory-ratios`, is one whose excitatory count is not
//! [`DEFAULT_N_EXC`] (the paper's ratio, 0.6), which keeps the power iteration out of it.
//!
//! [`SEED`] is 1 unless the environment variable `ALSM_RESERVOIR_SEED` was set when the crate
//! was built (`ALSM_RESERVOIR_SEED=5 cargo build ...`); the C header's `ALSM_RESERVOIR_SEED` is
//! the default build's value, and `alsm_reservoir_seed()` returns the library's.

use alsm::reservoir::Tables;
use alsm::{FixedNetwork, Network};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro128PlusPlus;

#[allow(clippy::unreadable_literal)]
mod generated {
    include!(concat!(env!("OUT_DIR"), "/flash_reservoir.rs"));
}

pub use generated::{
    DEFAULT_N_EXC, F, FI, INPUT_TARGETS, INPUT_WEIGHTS, M, N, SEED, TARGETS, WEIGHTS,
};

// The C header describes the default build: its seed is the one build.rs uses without
// ALSM_RESERVOIR_SEED (`alsm_init` checks against `SEED`, this build's).
const _: () = assert!(generated::DEFAULT_SEED == crate::ALSM_RESERVOIR_SEED);
const _: () = assert!(N == crate::ALSM_NEURONS as usize);
const _: () = assert!(M == crate::ALSM_MAX_OBJECTS as usize);
const _: () = assert!(F == alsm::config::FAN_OUT && FI == alsm::config::INPUT_FAN_OUT);

/// The reservoir tables of seed [`SEED`], generated at build time into `static`s (flash on a
/// microcontroller). Zero-sized: its methods return the statics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FlashTables;

impl FlashTables {
    /// The unscaled spectral radius of these tables with the default excitatory count
    /// ([`DEFAULT_N_EXC`]), as `Reservoir::estimate_spectral_radius` gives it, computed at
    /// build time: power iteration is slow in soft float. Other counts run the power
    /// iteration at init, in a build with the feature `inhibitory-ratios`; a build without it
    /// refuses them.
    pub const DEFAULT_RAW_SPECTRAL_RADIUS: f32 = f32::from_bits(generated::DEFAULT_RAW_RADIUS_BITS);
}

// The target tables hold neuron indices in a byte.
const _: () = assert!(N <= 256);

impl Tables<N, M, F, FI> for FlashTables {
    const ZEROED: Self = FlashTables;
    type Target = u8;
    fn targets(&self) -> &[[u8; F]; N] {
        &TARGETS
    }
    fn weights(&self) -> &[[u16; F]; N] {
        &WEIGHTS
    }
    fn input_targets(&self) -> &[[u8; FI]; M] {
        &INPUT_TARGETS
    }
    fn input_weights(&self) -> &[[u16; FI]; M] {
        &INPUT_WEIGHTS
    }
    /// The tables are those of [`SEED`] only. The generator continues from the state that
    /// `build.rs` recorded after drawing them, as `OwnedTables::draw` leaves it.
    fn draw(&mut self, seed: u64) -> Option<Xoshiro128PlusPlus> {
        (seed == SEED).then(|| Xoshiro128PlusPlus::from_seed(generated::RNG_AFTER))
    }
    /// Without the feature `inhibitory-ratios` the answer is the default count's for every
    /// count: no other count reaches it, since init and load refuse them
    /// (`accepts_excitatory_count`), and with no None left the power iteration is not linked.
    fn known_spectral_radius(&self, n_exc: usize) -> Option<f32> {
        let known = n_exc == DEFAULT_N_EXC || !cfg!(feature = "inhibitory-ratios");
        // Under Miri the power iteration is shortened (reservoir.rs), so the value that the
        // full iteration gave at build time would make the flash network a different model
        // from the owned one; there the flash network runs the iteration too.
        (known && !cfg!(miri)).then_some(Self::DEFAULT_RAW_SPECTRAL_RADIUS)
    }
    fn accepts_seed(seed: u64) -> bool {
        seed == SEED
    }
    /// Any count with the feature `inhibitory-ratios`, else the default one only.
    fn accepts_excitatory_count(n_exc: usize) -> bool {
        n_exc == DEFAULT_N_EXC || cfg!(feature = "inhibitory-ratios")
    }
}

/// The aLSM of `Network<150, 8>` with its reservoir tables in flash; see the module docs.
/// Every field is a plain integer or float (the tables type is zero-sized), valid for any
/// bit pattern.
pub type FlashNetwork = Network<N, M, F, FI, FlashTables>;

/// The fixed-point aLSM of `FixedNetwork<150, 8>` on the same flash tables: the C library's
/// network for cores without an FPU. Every field is a plain integer, valid for any bit
/// pattern.
pub type FlashFixedNetwork = FixedNetwork<N, M, F, FI, FlashTables>;

#[cfg(test)]
mod tests {
    use super::*;
    use alsm::readout::Reward;
    use alsm::rule::{bits, Rule};
    use alsm::schedule::{ClSetting, LrSetting};
    use alsm::{Config, DefaultNetwork, Error};

    fn seed_config() -> Config {
        Config {
            seed: SEED,
            ..Config::default()
        }
    }

    #[test]
    fn tables_are_the_reservoir_of_the_seed() {
        let cfg = seed_config();
        let net = DefaultNetwork::new(&cfg).unwrap();
        let r = net.reservoir();
        // The flash tables hold the targets in a byte, the same values.
        assert_eq!(r.tables.targets, TARGETS.map(|row| row.map(u16::from)));
        assert_eq!(r.tables.weights, WEIGHTS);
        assert_eq!(
            r.tables.input_targets,
            INPUT_TARGETS.map(|row| row.map(u16::from))
        );
        assert_eq!(r.tables.input_weights, INPUT_WEIGHTS);
        assert_eq!(r.n_exc as usize, DEFAULT_N_EXC);
        let flash = FlashNetwork::new(&cfg).unwrap();
        // The precomputed value is what the full power iteration over the flash tables
        // gives (Miri shortens the iteration, so it is compared only natively).
        if !cfg!(miri) {
            assert_eq!(
                r.raw_spectral_radius.to_bits(),
                FlashTables::DEFAULT_RAW_SPECTRAL_RADIUS.to_bits()
            );
            assert_eq!(
                flash.reservoir().estimate_spectral_radius().to_bits(),
                FlashTables::DEFAULT_RAW_SPECTRAL_RADIUS.to_bits()
            );
        }
        assert_eq!(flash.reservoir().recurrent_scale, r.recurrent_scale);
        assert_eq!(flash.reservoir().input_scale, r.input_scale);
    }

    #[test]
    fn the_state_holds_no_tables() {
        // The flash network is the owned one minus its four tables.
        let tables = 2 * (N * F + M * FI) * core::mem::size_of::<u16>();
        assert_eq!(
            core::mem::size_of::<FlashNetwork>() + tables,
            core::mem::size_of::<DefaultNetwork>()
        );
        assert_eq!(core::mem::size_of::<FlashTables>(), 0);
    }

    fn run_both(cfg: &Config, steps: usize) {
        let mut a = Network::<150, 8>::new(cfg).unwrap();
        let mut b = FlashNetwork::new(cfg).unwrap();
        assert_eq!(a.readout_weights(), b.readout_weights());
        assert_eq!(a.checksum(), b.checksum());
        let n = cfg.n_objects;
        let mut x = 0x1234_5678u32;
        for s in 0..steps {
            let reach = s / 150;
            let target = reach % n;
            if s % 150 == 0 {
                let t = if reach % 5 == 4 { None } else { Some(target) };
                a.set_target(t).unwrap();
                b.set_target(t).unwrap();
            }
            let sto: heapless::Vec<f32, 8> = (0..n)
                .map(|k| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    let noise = (x >> 16) as f32 / 65536.0 * 40.0 - 20.0;
                    if k == target {
                        250.0 + noise
                    } else {
                        -60.0 + noise
                    }
                })
                .collect();
            a.step(&sto).unwrap();
            b.step(&sto).unwrap();
            if s % 150 == 149 && a.target().is_some() {
                assert_eq!(a.reward_auto(target), b.reward_auto(target));
            }
            assert_eq!(a.outputs(), b.outputs(), "step {s}");
        }
        assert_eq!(a.charges(), b.charges());
        assert_eq!(a.readout_weights(), b.readout_weights());
        assert_eq!(a.neurons(), b.neurons());
        assert_eq!(a.stats(), b.stats());
        assert_eq!(a.leak().to_bits(), b.leak().to_bits());
        assert_eq!(a.learning_rate().to_bits(), b.learning_rate().to_bits());
        assert_eq!(a.checksum(), b.checksum());
        assert!(a.stats().spikes > 0);
    }

    #[test]
    #[cfg_attr(miri, ignore)] // two networks for hundreds of steps: too long interpreted
    fn same_model_as_network_bit_for_bit() {
        let mut cfg = Config {
            n_objects: 4,
            ..seed_config()
        };
        run_both(&cfg, 1500);
        cfg.lr = LrSetting::R3;
        cfg.cl = ClSetting::L5;
        cfg.n_objects = 2;
        run_both(&cfg, 900);
    }

    #[test]
    #[cfg_attr(miri, ignore)] // two networks for hundreds of steps: too long interpreted
    fn rule_options_are_the_same_model_too() {
        for rule in [
            bits::DECAY_LEAK,
            bits::RESET_CHARGE | bits::NORMALISED_UPDATE,
            bits::CENTRED_READOUT | bits::REACH_AMBIGUITY,
            bits::LEAKY_OUTPUT,
            bits::ALL,
            bits::KNOWN,
        ] {
            let cfg = Config {
                n_objects: 3,
                lr: LrSetting::R5,
                cl: ClSetting::L5,
                rule: Rule(rule),
                ..seed_config()
            };
            run_both(&cfg, 900);
        }
    }

    /// The fixed-point network on the flash tables and on tables of its own, over a run with
    /// targets, rewards of every kind and every rule option: the same state throughout.
    #[test]
    #[cfg_attr(miri, ignore)] // two networks for hundreds of steps: too long interpreted
    fn the_fixed_point_network_is_the_same_on_flash_tables() {
        for rule in [0, bits::ALL, bits::KNOWN] {
            let cfg = Config {
                n_objects: 3,
                lr: LrSetting::R5,
                cl: ClSetting::L6,
                rule: Rule(rule),
                ..seed_config()
            };
            let mut a = alsm::DefaultFixedNetwork::new(&cfg).unwrap();
            let mut b = FlashFixedNetwork::new(&cfg).unwrap();
            for s in 0..1200 {
                let target = s / 200 % 3;
                if s % 200 == 0 {
                    a.set_target(Some(target)).unwrap();
                    b.set_target(Some(target)).unwrap();
                }
                let sto: [f32; 3] =
                    core::array::from_fn(|k| if k == target { 280.0 } else { -40.0 });
                a.step(&sto).unwrap();
                b.step(&sto).unwrap();
                if s % 200 == 199 {
                    let kind = [Reward::PosKnown, Reward::NegKnown, Reward::AllNeg][s / 200 % 3];
                    a.reward(kind, Some(target)).unwrap();
                    b.reward(kind, Some(target)).unwrap();
                }
                assert_eq!(a.checksum(), b.checksum(), "step {s}");
            }
            assert!(a.stats().spikes > 0);
            let (mut x, mut y) = ([0u8; 12_308], [0u8; 12_308]);
            assert_eq!(a.save(&mut x), b.save(&mut y));
            assert!(x == y);
        }
    }

    /// The default ratio gives the count whose radius build.rs computed; another count is
    /// taken exactly when the build has the feature `inhibitory-ratios`.
    #[test]
    fn other_excitatory_counts_are_taken_with_the_feature_only() {
        assert_eq!(Config::default().excitatory_count(N), DEFAULT_N_EXC);
        assert!(FlashTables::accepts_excitatory_count(DEFAULT_N_EXC));
        let built = cfg!(feature = "inhibitory-ratios");
        for n_exc in [0, DEFAULT_N_EXC - 1, DEFAULT_N_EXC + 1, N] {
            assert_eq!(FlashTables::accepts_excitatory_count(n_exc), built);
        }
        let cfg = Config {
            inhibitory_ratio: 1.5,
            ..seed_config()
        };
        assert_eq!(FlashNetwork::new(&cfg).is_ok(), built);
        assert_eq!(FlashFixedNetwork::new(&cfg).is_ok(), built);
    }

    #[test]
    #[cfg(feature = "inhibitory-ratios")]
    fn other_excitatory_counts_run_the_power_iteration() {
        let cfg = Config {
            inhibitory_ratio: 1.5,
            ..seed_config()
        };
        let a = Network::<150, 8>::new(&cfg).unwrap();
        let b = FlashNetwork::new(&cfg).unwrap();
        assert_ne!(b.reservoir().n_exc as usize, DEFAULT_N_EXC);
        assert_eq!(
            a.reservoir().raw_spectral_radius.to_bits(),
            b.reservoir().raw_spectral_radius.to_bits()
        );
    }

    #[test]
    fn other_seeds_are_refused_and_change_nothing() {
        let cfg = Config {
            seed: SEED.wrapping_add(1),
            ..Config::default()
        };
        assert_eq!(FlashNetwork::new(&cfg).err(), Some(Error::Config));
        let mut net = FlashNetwork::new(&seed_config()).unwrap();
        net.set_target(Some(0)).unwrap();
        for _ in 0..50 {
            net.step(&[300.0, -50.0]).unwrap();
        }
        let before = net.clone();
        assert_eq!(net.init(&cfg), Err(Error::Config));
        assert_eq!(net, before);
    }
}
