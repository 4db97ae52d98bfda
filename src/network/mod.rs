//! The aLSM: the layers tied together into `step`, `reward` and `predict`, in f32
//! ([`Network`], `float.rs`) and in integer arithmetic ([`FixedNetwork`], `fixed.rs`), both
//! around the same arithmetic-free [`Shell`]: the stored configuration, the target, the
//! learning clock and the counters.
//!
//! Order of one step (1 ms), in both:
//! 1. If the correct object is known (learning), the learning clock t advances, Omega(IN)
//!    and Omega(OUT) are measured (eq. 5-6) and CL is recomputed from its setting. When the
//!    object is unknown (testing), t, Omega and CL stay frozen at their last learning values.
//! 2. Input currents: the recurrent drive of the previous step's spikes plus the STO inputs.
//! 3. The Izhikevich population advances; the neurons that fire are listed.
//! 4. Activation charge, eq. 1, with this step's spikes and CL.
//! 5. OUT += W_o * spikes (eq. 8).
//! 6. The spikes are pushed along their fan-out lists into the next step's recurrent drive.
//!
//! A reward applies eq. 4 with LR evaluated at that moment (Sec. IV.B notes that only the
//! last value is used) and resets OUT to 0.
//!
//! Every field of both networks is a plain integer or float, so that any bit pattern is a
//! valid value: the C ABI views caller-owned memory as these structs. Neither has padding,
//! and none of their parts with padding is ever written whole.

/// The calls both networks answer the same way, from their shell, their field list and the
/// blob code: defined once here and expanded into each network's own impl, so that they are
/// inherent methods (callable without [`Learner`](crate::Learner) in scope, which forwards
/// to them).
macro_rules! shared_calls {
    () => {
        /// Builds a network from `config`. A network of the C library's size is 7 KiB (f32)
        /// or 12 KiB (fixed point): on a small stack, `init` one in place instead.
        pub fn new(config: &$crate::Config) -> Result<Self, $crate::Error> {
            let mut net = Self::zeroed();
            net.init(config)?;
            Ok(net)
        }

        /// The configuration this network was built with.
        pub fn config(&self) -> $crate::Config {
            self.shell.config.to_config()
        }

        /// The learning-rule options in force.
        pub fn rule(&self) -> $crate::Rule {
            self.shell.rule()
        }

        /// Objects in use.
        pub fn n_objects(&self) -> usize {
            self.shell.n_objects(M)
        }

        /// Sets the correct object during learning; None means unknown (testing), which
        /// freezes t, Omega and CL.
        pub fn set_target(&mut self, object: Option<usize>) -> Result<(), $crate::Error> {
            self.shell.set_target(object, self.n_objects())
        }

        /// The correct object, if known.
        pub fn target(&self) -> Option<usize> {
            self.shell.target(self.n_objects())
        }

        /// The learning clock t.
        pub fn learning_step(&self) -> u32 {
            self.shell.t
        }

        /// The automatic end-of-reach reward for `correct` (see `auto_reward`); returns the
        /// kind that was applied.
        pub fn reward_auto(&mut self, correct: usize) -> Result<$crate::Reward, $crate::Error> {
            $crate::Learner::reward_auto(self, correct)
        }

        /// FNV-1a over every learned and dynamic value (v, u, recurrent drive, charges, W_o,
        /// OUT, t, CL, Omegas, counters, and the summed STO when `bits::REACH_AMBIGUITY` uses
        /// it), in a fixed order and by bit pattern: equal on every target exactly when the
        /// states are equal (up to hash collisions). `alsm_checksum` returns it. Both
        /// arithmetics hash the same values in the same order, each in its representation.
        pub fn checksum(&self) -> u32 {
            $crate::fields::checksum(self)
        }

        /// Checks every invariant of the learned and stepped state (the fixed reservoir is
        /// not checked: it is rebuilt from the seed). Returns the first one broken, in the
        /// order of the saved blob.
        pub fn check_invariants(&self) -> Result<(), $crate::Violation> {
            $crate::fields::check(self)
        }

        /// The checks the C ABI makes before every call that uses the state: the stored
        /// values that index memory or bound a loop (the object count, the target, the
        /// excitatory count) and the rest of the stored configuration (settings, rule bits,
        /// parameters, a seed the tables accept) are in range. A few dozen compares, cheap
        /// enough for every call; the bounds of every value are `check_invariants`.
        pub fn check_shape(&self) -> Result<(), $crate::Violation> {
            let stored = &self.shell.config;
            if !stored.is_valid(M)
                || !T::accepts_seed(stored.seed)
                || self.reservoir.n_exc as usize > N
            {
                return Err($crate::Violation::Config);
            }
            if !$crate::invariant::target_ok(self.shell.target, self.n_objects()) {
                return Err($crate::Violation::Target);
            }
            Ok(())
        }

        /// The CRC-32 of what only init, load and reward change: the configuration, the
        /// reservoir's scalars (and the fixed-point scales), the readout weights and the
        /// reward counters. The C ABI keeps it beside the state and `alsm_verify` compares.
        pub fn slow_crc(&self) -> u32 {
            $crate::fields::slow_crc(self)
        }

        /// Size of the blob this network saves now.
        pub fn save_size(&self) -> usize {
            $crate::persist::save_size(self)
        }

        /// Writes the blob (see `persist`: this arithmetic's) into the start of `buf` and
        /// returns its length. A state that `load` would refuse (`check_shape` or
        /// `check_invariants` fails) is not written: `PersistError::Corrupt`. On error `buf`
        /// is untouched.
        pub fn save(&self, buf: &mut [u8]) -> Result<usize, $crate::PersistError> {
            $crate::persist::save(self, buf)
        }

        /// Restores the network from a blob made by `save`, rebuilding the reservoir from the
        /// stored seed (which tables fixed at build time must accept). The blob is checked
        /// completely first: on error (a blob of the other arithmetic is
        /// `PersistError::Incompatible`) the network is untouched.
        pub fn load(&mut self, buf: &[u8]) -> Result<(), $crate::PersistError> {
            $crate::persist::load(self, buf)
        }

        /// Checks a blob without loading it: Ok when `load` would accept it.
        pub fn verify(buf: &[u8]) -> Result<(), $crate::PersistError> {
            $crate::persist::verify::<Self>(buf)
        }
    };
}

mod fixed;
mod float;

pub use fixed::FixedNetwork;
pub use float::Network;

use crate::config::Config;
use crate::readout::Reward;
use crate::rule::Rule;
use crate::schedule::{ClSetting, LrSetting};
use crate::Error;

/// `target` value meaning "the correct object is unknown".
pub(crate) const NO_TARGET: i32 = -1;

/// The prediction and how clear it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// argmax(OUT): the object the network predicts (the first on ties).
    pub object: usize,
    /// Omega(OUT) with respect to `object`, in [0, 100]: 0 when every other output is at or
    /// below zero, 100 when another output is as high or all outputs are <= 0. Act only when
    /// it is low.
    pub ambiguity: f32,
}

/// Counters that explain a run. `C` is the charge's representation: f32, or u32 in Q24.8
/// for the fixed-point network ([`FixedStats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Stats<C = f32> {
    /// Steps taken since init.
    pub steps: u64,
    /// Spikes emitted since init.
    pub spikes: u64,
    /// Rewards applied since init, by kind: PosKnown, NegKnown, AllNeg.
    pub rewards: [u32; 3],
    /// The highest activation charge any neuron reached since init.
    pub peak_charge: C,
}

/// Counters of a fixed-point network: [`Stats`] with the peak charge in Q24.8.
pub type FixedStats = Stats<u32>;

/// The configuration as stored in the state: plain integers and floats only.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Stored {
    pub(crate) seed: u64,
    pub(crate) n_objects: u32,
    pub(crate) lr: u32,
    pub(crate) cl: u32,
    pub(crate) tf: u32,
    pub(crate) eta: f32,
    pub(crate) charge_unit: f32,
    pub(crate) inhibitory_ratio: f32,
    pub(crate) spectral_radius: f32,
    pub(crate) recurrent_gain: f32,
    pub(crate) input_gain: f32,
    pub(crate) readout_init: f32,
    pub(crate) rule: u32,
}

impl Stored {
    /// Every field zero.
    pub(crate) const ZERO: Stored = Stored {
        seed: 0,
        n_objects: 0,
        lr: 0,
        cl: 0,
        tf: 0,
        eta: 0.0,
        charge_unit: 0.0,
        inhibitory_ratio: 0.0,
        spectral_radius: 0.0,
        recurrent_gain: 0.0,
        input_gain: 0.0,
        readout_init: 0.0,
        rule: 0,
    };

    pub(crate) fn from_config(c: &Config) -> Self {
        Stored {
            seed: c.seed,
            n_objects: c.n_objects as u32,
            lr: c.lr.index(),
            cl: c.cl.index(),
            tf: c.tf,
            eta: c.eta,
            charge_unit: c.charge_unit,
            inhibitory_ratio: c.inhibitory_ratio,
            spectral_radius: c.spectral_radius,
            recurrent_gain: c.recurrent_gain,
            input_gain: c.input_gain,
            readout_init: c.readout_init,
            rule: c.rule.0,
        }
    }

    pub(crate) fn to_config(self) -> Config {
        Config {
            n_objects: self.n_objects as usize,
            seed: self.seed,
            lr: self.lr_setting(),
            cl: self.cl_setting(),
            tf: self.tf,
            eta: self.eta,
            charge_unit: self.charge_unit,
            inhibitory_ratio: self.inhibitory_ratio,
            spectral_radius: self.spectral_radius,
            recurrent_gain: self.recurrent_gain,
            input_gain: self.input_gain,
            readout_init: self.readout_init,
            rule: Rule(self.rule),
        }
    }

    pub(crate) fn lr_setting(&self) -> LrSetting {
        LrSetting::from_index(self.lr).unwrap_or(LrSetting::R0)
    }

    /// Feeds every field to the CRC of the slow-changing state (`fields::slow_crc`).
    pub(crate) fn digest(&self, d: &mut crate::fields::Digest<'_>) {
        use crate::fields::Scalar;
        self.seed.digest(d);
        for x in [self.n_objects, self.lr, self.cl, self.tf, self.rule] {
            x.digest(d);
        }
        for x in [
            self.eta,
            self.charge_unit,
            self.inhibitory_ratio,
            self.spectral_radius,
            self.recurrent_gain,
            self.input_gain,
            self.readout_init,
        ] {
            x.digest(d);
        }
    }

    /// Whether this is a configuration `init` accepts for a network of `m` objects (the
    /// settings are stored as indices: an unknown one is refused here, not mapped).
    pub(crate) fn is_valid(&self, m: usize) -> bool {
        LrSetting::from_index(self.lr).is_some()
            && ClSetting::from_index(self.cl).is_some()
            && self.to_config().validate(m).is_ok()
    }

    pub(crate) fn cl_setting(&self) -> ClSetting {
        ClSetting::from_index(self.cl).unwrap_or(ClSetting::L0)
    }
}

/// What both networks hold beside their arithmetic, and the calls on it that do no
/// arithmetic: the stored configuration, the counters, the learning clock and the target.
/// `C` is the charge's representation in the counters. No padding (96 bytes).
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Shell<C> {
    pub(crate) config: Stored,
    pub(crate) stats: Stats<C>,
    /// The learning clock t: learning steps taken.
    pub(crate) t: u32,
    /// The correct object, or NO_TARGET.
    pub(crate) target: i32,
}

/// A charge representation's zero, for the constant zero states.
pub(crate) trait Zero {
    const ZERO: Self;
}

impl Zero for f32 {
    const ZERO: Self = 0.0;
}

impl Zero for u32 {
    const ZERO: Self = 0;
}

impl<C: Zero> Shell<C> {
    /// Every field zero, the target unknown.
    pub(crate) const ZERO: Self = Shell {
        config: Stored::ZERO,
        stats: Stats {
            steps: 0,
            spikes: 0,
            rewards: [0; 3],
            peak_charge: C::ZERO,
        },
        t: 0,
        target: NO_TARGET,
    };
}

impl<C: Copy + Default> Shell<C> {
    /// The shell of a network just built from `config`.
    pub(crate) fn reset(&mut self, config: &Config) {
        self.config = Stored::from_config(config);
        self.stats = Stats::default();
        self.t = 0;
        self.target = NO_TARGET;
    }

    /// Objects in use, of at most `m`.
    pub(crate) fn n_objects(&self, m: usize) -> usize {
        (self.config.n_objects as usize).min(m)
    }

    pub(crate) fn rule(&self) -> Rule {
        // The mask is a constant: without the `rules` feature every option test is false at
        // compile time and the options' code is left out (validate refuses their bits).
        Rule(self.config.rule & crate::rule::bits::BUILT)
    }

    /// The key of this step's background draws (`rule::background_key`), or None without
    /// `bits::BACKGROUND_CURRENT`. Read before the step is counted.
    pub(crate) fn background_key(&self) -> Option<u32> {
        self.rule()
            .has(crate::rule::bits::BACKGROUND_CURRENT)
            .then(|| crate::rule::background_key(self.config.seed, self.stats.steps))
    }

    /// Sets the correct object, one of the `n` in use, or None.
    pub(crate) fn set_target(&mut self, object: Option<usize>, n: usize) -> Result<(), Error> {
        self.target = match object {
            None => NO_TARGET,
            Some(i) if i < n => i as i32,
            Some(_) => return Err(Error::ObjectRange),
        };
        Ok(())
    }

    /// The correct object, if known, of the `n` in use.
    pub(crate) fn target(&self, n: usize) -> Option<usize> {
        usize::try_from(self.target).ok().filter(|&i| i < n)
    }

    /// The start of a step of `len` inputs with `n` objects in use: refused unless
    /// `len == n`. When the correct object is known the learning clock advances, and the
    /// object is returned for the arithmetic's learning step (Omega, CL).
    pub(crate) fn begin_step(&mut self, len: usize, n: usize) -> Result<Option<usize>, Error> {
        if len != n {
            return Err(Error::Length);
        }
        Ok(self.target(n))
    }

    /// The learning clock advances (a learning step).
    pub(crate) fn tick(&mut self) {
        self.t = self.t.saturating_add(1);
    }

    /// A step's counters: one step and `spikes` spikes (wrapping, as the counters do).
    pub(crate) fn count_step(&mut self, spikes: u64) {
        self.stats.steps = self.stats.steps.wrapping_add(1);
        self.stats.spikes = self.stats.spikes.wrapping_add(spikes);
    }

    /// The reward's correct object: `correct`, one of the `n` in use; AllNeg does not use it
    /// and accepts None (its Cr is the same for every object).
    pub(crate) fn reward_object(
        kind: Reward,
        correct: Option<usize>,
        n: usize,
    ) -> Result<usize, Error> {
        match (kind, correct) {
            (_, Some(i)) if i >= n => Err(Error::ObjectRange),
            (Reward::AllNeg, c) => Ok(c.unwrap_or(0)),
            (_, Some(i)) => Ok(i),
            (_, None) => Err(Error::ObjectRange),
        }
    }

    /// Counts a reward of `kind`.
    pub(crate) fn count_reward(&mut self, kind: Reward) {
        let slot = match kind {
            Reward::PosKnown => 0,
            Reward::NegKnown => 1,
            Reward::AllNeg => 2,
        };
        self.stats.rewards[slot] = self.stats.rewards[slot].saturating_add(1);
    }

    /// The counters and the learning clock, with the arithmetic's values (as f32).
    pub(crate) fn diagnostics(
        &self,
        peak_charge: f32,
        leak: f32,
        learning_rate: f32,
        (omega_in, omega_out): (f32, f32),
    ) -> crate::learner::Diagnostics {
        crate::learner::Diagnostics {
            steps: self.stats.steps,
            spikes: self.stats.spikes,
            learning_step: self.t,
            rewards: self.stats.rewards,
            peak_charge,
            leak,
            learning_rate,
            omega_in,
            omega_out,
        }
    }

    pub(crate) fn lr_setting(&self) -> LrSetting {
        self.config.lr_setting()
    }

    pub(crate) fn cl_setting(&self) -> ClSetting {
        self.config.cl_setting()
    }
}

const _: () = assert!(
    core::mem::size_of::<Shell<f32>>() == 96,
    "Shell has no padding"
);
const _: () = assert!(
    core::mem::size_of::<Shell<u32>>() == 96,
    "Shell has no padding"
);

/// 32-bit FNV-1a, fed little-endian words.
pub(crate) struct Fnv(u32);

impl Fnv {
    pub(crate) fn new() -> Self {
        Fnv(0x811c_9dc5)
    }
    pub(crate) fn u32(&mut self, x: u32) {
        for b in x.to_le_bytes() {
            self.0 = (self.0 ^ b as u32).wrapping_mul(0x0100_0193);
        }
    }
    pub(crate) fn u64(&mut self, x: u64) {
        self.u32(x as u32);
        self.u32((x >> 32) as u32);
    }
    pub(crate) fn finish(&self) -> u32 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learner::Learner;

    /// Closing speed of a 1 s reach at step s: a bell peaking at 300 px/s (the input of
    /// both networks' tests).
    pub(super) fn bell(s: usize) -> f32 {
        let x = s as f32 / 1000.0;
        300.0 * 16.0 * x * x * (1.0 - x) * (1.0 - x)
    }

    // Both networks are constants before init, as firmware places them in a `static`.
    static F32: Network<24, 2, 4, 4> = Network::zeroed();
    static FIXED: FixedNetwork<24, 2, 4, 4> = FixedNetwork::zeroed();

    fn init_in_place<L: Learner + Clone + PartialEq + core::fmt::Debug>(zeroed: &L) {
        let config = Config {
            n_objects: 2,
            ..Config::default()
        };
        let mut net = zeroed.clone();
        net.init(&config).unwrap();
        assert_eq!(net, L::new(&config).unwrap());
        assert_eq!(net.checksum(), L::new(&config).unwrap().checksum());
    }

    #[test]
    fn a_network_is_a_constant_until_init_builds_it_in_place() {
        init_in_place(&F32);
        init_in_place(&FIXED);
        assert_eq!(F32.stats(), &Stats::default());
        assert_eq!(FIXED.target(), None);
    }

    #[test]
    fn errors_say_what_was_refused() {
        extern crate std;
        use std::string::ToString;
        let e: &dyn core::error::Error = &Error::ObjectRange;
        assert_eq!(e.to_string(), "an object index is out of range");
        assert_eq!(
            crate::PersistError::Crc.to_string(),
            "the blob's CRC-32 does not match"
        );
        assert!(crate::Violation::Target.to_string().contains("target"));
    }
}
