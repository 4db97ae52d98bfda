//! The C ABI's f32 network, with the fixed reservoir tables in flash.
//!
//! [`Network`](crate::Network) keeps its reservoir tables (16 synapses x 150 neurons of u16
//! target + u16 weight, plus the input synapses: about 10.6 KiB) inside the network. On a
//! microcontroller those tables never change after init, so the C ABI keeps them in a
//! `static` (flash, `.rodata`) instead, generated at build time by `build.rs` with the very
//! code and random stream `Network` uses, for the seed [`SEED`]. Only the neuron state, the
//! charges and the learned readout sit in RAM.
//!
//! [`FlashNetwork`] is the same model, step for step and bit for bit, as
//! `Network<150, 8>` built with seed [`SEED`] (the tests check it): the same currents,
//! the same Izhikevich population, charge, readout and schedule code. The one difference is
//! that the seed is fixed at build time: a config with another seed is refused
//! (`Error::Config`). Change `SEED` in `build.rs` and `ffi::ALSM_RESERVOIR_SEED` together
//! to build another reservoir.

use crate::ambiguity::{self, OMEGA_MAX};
use crate::config::{bounds, Config, EXCITATORY, INHIBITORY};
use crate::network::{Prediction, Stats};
use crate::neuron::Population;
use crate::readout::{correction, Readout, Reward};
use crate::reservoir::WEIGHT_LEVELS;
use crate::schedule::{ClSetting, LrSetting};
use crate::Error;
use nalgebra::{SMatrix, SVector};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro128PlusPlus;

#[allow(clippy::unreadable_literal)]
mod generated {
    include!(concat!(env!("OUT_DIR"), "/flash_reservoir.rs"));
}

pub use generated::{
    DEFAULT_N_EXC, EXP_BITS, F, FI, INPUT_TARGETS, INPUT_WEIGHTS, M, N, SEED, TARGETS, WEIGHTS,
};

const _: () = assert!(SEED == crate::ffi::ALSM_RESERVOIR_SEED);
const _: () = assert!(N == crate::ffi::ALSM_NEURONS as usize);
const _: () = assert!(M == crate::ffi::ALSM_MAX_OBJECTS as usize);
const _: () = assert!(F == crate::config::FAN_OUT && FI == crate::config::INPUT_FAN_OUT);

/// The generator as `Network::init` holds it after drawing the reservoir: the initial
/// readout continues this stream.
pub fn rng_after_reservoir() -> Xoshiro128PlusPlus {
    Xoshiro128PlusPlus::from_seed(generated::RNG_AFTER)
}

/// Neurons 0..n_exc are excitatory under `config` (as `Network::init` computes it).
pub fn excitatory_count(config: &Config) -> usize {
    N - config.inhibitory_count(N)
}

/// The unscaled spectral radius of the flash tables with `n_exc` excitatory neurons. The
/// default count's value was computed at build time (power iteration is slow in soft float);
/// any other count runs the same power iteration as `Reservoir::estimate_spectral_radius`.
pub fn raw_spectral_radius(n_exc: usize) -> f32 {
    if n_exc == DEFAULT_N_EXC {
        return f32::from_bits(generated::DEFAULT_RAW_RADIUS_BITS);
    }
    estimate_spectral_radius(n_exc)
}

/// `Reservoir::estimate_spectral_radius` over the flash tables (same operations, same order).
pub fn estimate_spectral_radius(n_exc: usize) -> f32 {
    const POWER_BURN_IN: usize = 64;
    const POWER_ITERATIONS: usize = 512;
    let mut x = [0.0f32; N];
    let mut y = [0.0f32; N];
    for (i, xi) in x.iter_mut().enumerate() {
        *xi = 1.0 + (i % 7) as f32 / 7.0;
    }
    normalise(&mut x);
    let mut log_growth = 0.0f32;
    for it in 0..POWER_BURN_IN + POWER_ITERATIONS {
        y.fill(0.0);
        for (j, &xj) in x.iter().enumerate() {
            for (&t, &q) in TARGETS[j].iter().zip(&WEIGHTS[j]) {
                let w = q as f32 / WEIGHT_LEVELS;
                let w = if j < n_exc { w } else { -w };
                if let Some(yt) = y.get_mut(t as usize) {
                    *yt += w * xj;
                }
            }
        }
        let norm = normalise(&mut y);
        if norm <= 0.0 || !norm.is_finite() {
            return 0.0;
        }
        if it >= POWER_BURN_IN {
            log_growth += libm::logf(norm);
        }
        core::mem::swap(&mut x, &mut y);
    }
    libm::expf(log_growth / POWER_ITERATIONS as f32)
}

fn normalise(x: &mut [f32; N]) -> f32 {
    let norm = libm::sqrtf(x.iter().map(|v| v * v).sum());
    if norm > 0.0 && norm.is_finite() {
        let inv = 1.0 / norm;
        x.iter_mut().for_each(|v| *v *= inv);
    }
    norm
}

/// Current per recurrent weight level, as `Reservoir::generate` computes it.
pub fn recurrent_scale(config: &Config, raw_radius: f32) -> f32 {
    if raw_radius > 0.0 {
        config.recurrent_gain * (config.spectral_radius / raw_radius) / WEIGHT_LEVELS
    } else {
        0.0
    }
}

/// Current per input weight level and unit of STO, as `Reservoir::generate` computes it.
pub fn input_scale(config: &Config) -> f32 {
    config.input_gain / WEIGHT_LEVELS
}

/// Integer recurrent drive from the neurons in `fired` (`Reservoir::propagate`).
pub fn propagate(fired: &[u16], n_exc: usize, acc: &mut [i32; N]) {
    acc.fill(0);
    for &j in fired {
        let j = j as usize;
        let (Some(targets), Some(weights)) = (TARGETS.get(j), WEIGHTS.get(j)) else {
            continue;
        };
        let excitatory = j < n_exc;
        for (&t, &q) in targets.iter().zip(weights) {
            if let Some(a) = acc.get_mut(t as usize) {
                *a = if excitatory {
                    *a + q as i32
                } else {
                    *a - q as i32
                };
            }
        }
    }
}

/// The configuration as stored in a state: plain integers and floats only.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Stored {
    pub seed: u64,
    pub n_objects: u32,
    pub lr: u32,
    pub cl: u32,
    pub tf: u32,
    pub eta: f32,
    pub charge_unit: f32,
    pub inhibitory_ratio: f32,
    pub spectral_radius: f32,
    pub recurrent_gain: f32,
    pub input_gain: f32,
    pub readout_init: f32,
    pub rule: u32,
}

impl Stored {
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
            rule: crate::rule::Rule(self.rule),
        }
    }

    pub(crate) fn lr_setting(&self) -> LrSetting {
        LrSetting::from_index(self.lr).unwrap_or(LrSetting::R0)
    }

    pub(crate) fn cl_setting(&self) -> ClSetting {
        ClSetting::from_index(self.cl).unwrap_or(ClSetting::L0)
    }
}

/// Checks `config` for a flash network: valid, and built on the flash reservoir's seed.
pub(crate) fn check_config(config: &Config) -> Result<(), Error> {
    config.validate(M)?;
    // The learning-rule options of `rule.rs` are not implemented here yet: paper rule only.
    if config.seed != SEED || config.rule != crate::rule::Rule::PAPER {
        return Err(Error::Config);
    }
    Ok(())
}

/// `target` value meaning "the correct object is unknown".
pub(crate) const NO_TARGET: i32 = -1;

/// The aLSM of `Network<150, 8>` with its reservoir tables in flash; see the module docs.
/// Every field is a plain integer or float, valid for any bit pattern.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct FlashNetwork {
    neurons: Population<N>,
    recurrent: [i32; N],
    charges: [f32; N],
    readout: Readout<N, M>,
    stats: Stats,
    config: Stored,
    n_exc: u32,
    raw_spectral_radius: f32,
    recurrent_scale: f32,
    input_scale: f32,
    t: u32,
    target: i32,
    leak: f32,
    omega_in: f32,
    omega_out: f32,
}

impl FlashNetwork {
    /// Builds a network from `config`; its seed must be [`SEED`].
    pub fn new(config: &Config) -> Result<Self, Error> {
        let mut net = Self::zeroed();
        net.init(config)?;
        Ok(net)
    }

    /// A network with every field zero; not usable until `init`.
    pub fn zeroed() -> Self {
        FlashNetwork {
            neurons: Population {
                v: [0.0; N],
                u: [0.0; N],
            },
            recurrent: [0; N],
            charges: [0.0; N],
            readout: Readout {
                weights: SMatrix::zeros(),
                out: SVector::zeros(),
            },
            stats: Stats::default(),
            config: Stored::from_config(&Config::default()),
            n_exc: 0,
            raw_spectral_radius: 0.0,
            recurrent_scale: 0.0,
            input_scale: 0.0,
            t: 0,
            target: NO_TARGET,
            leak: 0.0,
            omega_in: 0.0,
            omega_out: 0.0,
        }
    }

    /// (Re)builds this network in place from `config`. On error nothing is changed.
    pub fn init(&mut self, config: &Config) -> Result<(), Error> {
        check_config(config)?;
        let n_exc = excitatory_count(config);
        self.n_exc = n_exc as u32;
        self.raw_spectral_radius = raw_spectral_radius(n_exc);
        self.recurrent_scale = recurrent_scale(config, self.raw_spectral_radius);
        self.input_scale = input_scale(config);
        self.neurons = Population::at_rest(&EXCITATORY, &INHIBITORY, n_exc);
        self.recurrent = [0; N];
        self.charges = [0.0; N];
        let mut rng = rng_after_reservoir();
        for w in self.readout.weights.iter_mut() {
            let unit = (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0);
            *w = (2.0 * unit - 1.0) * config.readout_init;
        }
        self.readout.out = SVector::zeros();
        self.stats = Stats::default();
        self.config = Stored::from_config(config);
        self.t = 0;
        self.target = NO_TARGET;
        self.omega_in = OMEGA_MAX;
        self.omega_out = OMEGA_MAX;
        self.leak = self
            .config
            .cl_setting()
            .value(0, config.tf, OMEGA_MAX, OMEGA_MAX);
        Ok(())
    }

    pub fn config(&self) -> Config {
        self.config.to_config()
    }

    pub fn n_objects(&self) -> usize {
        (self.config.n_objects as usize).min(M)
    }

    pub fn set_target(&mut self, object: Option<usize>) -> Result<(), Error> {
        self.target = match object {
            None => NO_TARGET,
            Some(i) if i < self.n_objects() => i as i32,
            Some(_) => return Err(Error::ObjectRange),
        };
        Ok(())
    }

    pub fn target(&self) -> Option<usize> {
        usize::try_from(self.target)
            .ok()
            .filter(|&i| i < self.n_objects())
    }

    /// One step, as `Network::step`. On error nothing changes.
    #[inline(never)]
    pub fn step(&mut self, sto: &[f32]) -> Result<(), Error> {
        let n = self.n_objects();
        if sto.len() != n {
            return Err(Error::Length);
        }
        if sto.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite);
        }
        let mut input = [0.0f32; M];
        for (i, &s) in input.iter_mut().zip(sto) {
            *i = s.clamp(-bounds::INPUT, bounds::INPUT);
        }
        let input = &input[..n];

        if let Some(target) = self.target() {
            self.t = self.t.saturating_add(1);
            self.omega_in = ambiguity::omega(input, target);
            self.omega_out = ambiguity::omega(self.outputs(), target);
            self.leak = self.config.cl_setting().value(
                self.t,
                self.config.tf,
                self.omega_in,
                self.omega_out,
            );
        }

        // Reservoir::currents over the flash tables.
        let mut current = [0.0f32; N];
        for (c, &a) in current.iter_mut().zip(&self.recurrent) {
            *c = a as f32 * self.recurrent_scale;
        }
        for ((&s, targets), weights) in input.iter().zip(&INPUT_TARGETS).zip(&INPUT_WEIGHTS) {
            let per_level = s * self.input_scale;
            for (&t, &q) in targets.iter().zip(weights) {
                if let Some(c) = current.get_mut(t as usize) {
                    *c += q as f32 * per_level;
                }
            }
        }

        let mut fired = heapless::Vec::<u16, N>::new();
        let mut spiked = [0.0f32; N];
        let n_exc = self.n_exc as usize;
        self.neurons.step(
            &current,
            n_exc,
            &EXCITATORY,
            &INHIBITORY,
            &mut spiked,
            |i| {
                // Capacity is N, one slot per neuron: the push cannot fail.
                let _ = fired.push(i as u16);
            },
        );
        let peak = crate::charge::update_all(
            &mut self.charges,
            &spiked,
            self.config.charge_unit,
            self.leak,
        );
        self.readout.accumulate(&fired);
        propagate(&fired, n_exc, &mut self.recurrent);

        self.stats.steps = self.stats.steps.wrapping_add(1);
        self.stats.spikes = self.stats.spikes.wrapping_add(fired.len() as u64);
        self.stats.peak_charge = self.stats.peak_charge.max(peak);
        Ok(())
    }

    /// Not inlined, so that the f32 code stays out of the C entry points' own code (the
    /// firmware test checks the fixed-point path of `alsm_reward` for soft float).
    #[inline(never)]
    pub fn auto_reward(&self, correct: usize) -> Reward {
        let out = self.outputs();
        if out.iter().all(|&o| o < 0.0) {
            Reward::AllNeg
        } else if ambiguity::argmax(out) == Some(correct) {
            Reward::PosKnown
        } else {
            Reward::NegKnown
        }
    }

    /// Applies a reward, as `Network::reward`.
    #[inline(never)]
    pub fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        let n = self.n_objects();
        let correct = match (kind, correct) {
            (_, Some(i)) if i >= n => return Err(Error::ObjectRange),
            (Reward::AllNeg, c) => c.unwrap_or(0),
            (_, Some(i)) => i,
            (_, None) => return Err(Error::ObjectRange),
        };
        let lr = self.learning_rate();
        let cr = correction::<M>(kind, correct, n);
        self.readout.learn(&cr, self.config.eta * lr, &self.charges);
        let slot = match kind {
            Reward::PosKnown => 0,
            Reward::NegKnown => 1,
            Reward::AllNeg => 2,
        };
        self.stats.rewards[slot] = self.stats.rewards[slot].saturating_add(1);
        Ok(())
    }

    pub fn clear_outputs(&mut self) {
        self.readout.out.fill(0.0);
    }

    pub fn predict(&self) -> Prediction {
        let out = self.outputs();
        let object = ambiguity::argmax(out).unwrap_or(0);
        Prediction {
            object,
            ambiguity: ambiguity::omega(out, object),
        }
    }

    pub fn outputs(&self) -> &[f32] {
        let n = self.n_objects();
        &self.readout.out.as_slice()[..n]
    }

    pub fn charges(&self) -> &[f32; N] {
        &self.charges
    }

    pub fn readout_weights(&self) -> &SMatrix<f32, M, N> {
        &self.readout.weights
    }

    pub fn neurons(&self) -> &Population<N> {
        &self.neurons
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    pub fn learning_step(&self) -> u32 {
        self.t
    }

    pub fn leak(&self) -> f32 {
        self.leak
    }

    pub fn learning_rate(&self) -> f32 {
        self.config
            .lr_setting()
            .value(self.t, self.config.tf, self.omega_in, self.omega_out)
    }

    pub fn ambiguities(&self) -> (f32, f32) {
        (self.omega_in, self.omega_out)
    }

    /// FNV-1a over every learned and dynamic value (v, u, recurrent drive, charges, W_o, OUT,
    /// t, CL, Omegas, counters), in a fixed order and by bit pattern: equal on every target
    /// exactly when the states are equal.
    pub fn checksum(&self) -> u32 {
        let mut h = Fnv::new();
        self.neurons.v.iter().for_each(|x| h.u32(x.to_bits()));
        self.neurons.u.iter().for_each(|x| h.u32(x.to_bits()));
        self.recurrent.iter().for_each(|&x| h.u32(x as u32));
        self.charges.iter().for_each(|x| h.u32(x.to_bits()));
        self.readout.weights.iter().for_each(|x| h.u32(x.to_bits()));
        self.readout.out.iter().for_each(|x| h.u32(x.to_bits()));
        h.u32(self.t);
        h.u32(self.leak.to_bits());
        h.u32(self.omega_in.to_bits());
        h.u32(self.omega_out.to_bits());
        h.u64(self.stats.steps);
        h.u64(self.stats.spikes);
        self.stats.rewards.iter().for_each(|&x| h.u32(x));
        h.finish()
    }
}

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
    use crate::{DefaultNetwork, Network};

    #[test]
    fn tables_are_the_reservoir_of_the_seed() {
        let cfg = Config::default();
        let net = DefaultNetwork::new(&cfg).unwrap();
        let r = net.reservoir();
        assert_eq!(r.targets, TARGETS);
        assert_eq!(r.weights, WEIGHTS);
        assert_eq!(r.input_targets, INPUT_TARGETS);
        assert_eq!(r.input_weights, INPUT_WEIGHTS);
        assert_eq!(r.n_exc as usize, DEFAULT_N_EXC);
        assert_eq!(
            r.raw_spectral_radius.to_bits(),
            raw_spectral_radius(DEFAULT_N_EXC).to_bits()
        );
        assert_eq!(
            r.raw_spectral_radius.to_bits(),
            estimate_spectral_radius(DEFAULT_N_EXC).to_bits()
        );
    }

    fn run_both(cfg: &Config, steps: usize) {
        let mut a = Network::<150, 8>::new(cfg).unwrap();
        let mut b = FlashNetwork::new(cfg).unwrap();
        assert_eq!(a.readout_weights(), b.readout_weights());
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
                assert_eq!(a.reward_auto(target), Ok(b.auto_reward(target)));
                b.reward(b.auto_reward(target), Some(target)).unwrap();
            }
            assert_eq!(a.outputs(), b.outputs(), "step {s}");
        }
        assert_eq!(a.charges(), b.charges());
        assert_eq!(a.readout_weights(), b.readout_weights());
        assert_eq!(a.neurons(), b.neurons());
        assert_eq!(a.stats(), b.stats());
        assert_eq!(a.leak().to_bits(), b.leak().to_bits());
        assert_eq!(a.learning_rate().to_bits(), b.learning_rate().to_bits());
        assert!(a.stats().spikes > 0);
    }

    #[test]
    fn same_model_as_network_bit_for_bit() {
        let mut cfg = Config {
            n_objects: 4,
            ..Config::default()
        };
        run_both(&cfg, 1500);
        cfg.lr = LrSetting::R3;
        cfg.cl = ClSetting::L5;
        cfg.n_objects = 2;
        run_both(&cfg, 900);
    }

    #[test]
    fn other_excitatory_counts_run_the_power_iteration() {
        let cfg = Config {
            inhibitory_ratio: 1.5,
            ..Config::default()
        };
        let a = Network::<150, 8>::new(&cfg).unwrap();
        let b = FlashNetwork::new(&cfg).unwrap();
        assert_eq!(a.reservoir().raw_spectral_radius, b.raw_spectral_radius);
    }

    #[test]
    fn other_seeds_are_refused() {
        let cfg = Config {
            seed: SEED + 1,
            ..Config::default()
        };
        assert_eq!(FlashNetwork::new(&cfg).err(), Some(Error::Config));
    }
}
