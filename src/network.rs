//! The aLSM: the layers tied together into `step`, `reward` and `predict`.
//!
//! Order of one step (1 ms):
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
//! Every field is a plain integer or float, so that any bit pattern is a valid value: the C
//! ABI views caller-owned memory as this struct.

use crate::ambiguity::{self, OMEGA_MAX};
use crate::config::{bounds, Config, EXCITATORY, FAN_OUT, INHIBITORY, INPUT_FAN_OUT};
use crate::neuron::Population;
use crate::readout::{correction, Readout, Reward};
use crate::reservoir::Reservoir;
use crate::schedule::{ClSetting, LrSetting};
use crate::Error;
use nalgebra::{SMatrix, SVector};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro128PlusPlus;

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

/// Counters that explain a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Stats {
    /// Steps taken since init.
    pub steps: u64,
    /// Spikes emitted since init.
    pub spikes: u64,
    /// Rewards applied since init, by kind: PosKnown, NegKnown, AllNeg.
    pub rewards: [u32; 3],
    /// The highest activation charge any neuron reached since init.
    pub peak_charge: f32,
}

/// The configuration as stored in the state: plain integers only.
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
}

/// An aLSM of N reservoir neurons and up to M objects, with F recurrent synapses per neuron
/// and FI reservoir synapses per input channel.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Network<
    const N: usize,
    const M: usize,
    const F: usize = FAN_OUT,
    const FI: usize = INPUT_FAN_OUT,
> {
    pub(crate) reservoir: Reservoir<N, M, F, FI>,
    pub(crate) neurons: Population<N>,
    /// Integer recurrent drive for the next step (see `Reservoir::propagate`).
    pub(crate) recurrent: [i32; N],
    pub(crate) charges: [f32; N],
    pub(crate) readout: Readout<N, M>,
    pub(crate) stats: Stats,
    pub(crate) config: Stored,
    /// The learning clock t: learning steps taken.
    pub(crate) t: u32,
    /// The correct object, or NO_TARGET.
    pub(crate) target: i32,
    /// The charge leak in force.
    pub(crate) leak: f32,
    pub(crate) omega_in: f32,
    pub(crate) omega_out: f32,
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize> Network<N, M, F, FI> {
    /// Builds a network from `config`.
    pub fn new(config: &Config) -> Result<Self, Error> {
        let mut net = Self::zeroed();
        net.init(config)?;
        Ok(net)
    }

    /// A network with every field zero; not usable until `init`.
    pub fn zeroed() -> Self {
        Network {
            reservoir: Reservoir {
                targets: [[0; F]; N],
                weights: [[0; F]; N],
                input_targets: [[0; FI]; M],
                input_weights: [[0; FI]; M],
                n_exc: 0,
                raw_spectral_radius: 0.0,
                recurrent_scale: 0.0,
                input_scale: 0.0,
            },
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
            config: Stored {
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
            },
            t: 0,
            target: NO_TARGET,
            leak: 0.0,
            omega_in: 0.0,
            omega_out: 0.0,
        }
    }

    /// (Re)builds this network in place from `config`, overwriting every field. On error
    /// nothing is changed.
    pub fn init(&mut self, config: &Config) -> Result<(), Error> {
        config.validate(M)?;
        if !Reservoir::<N, M, F, FI>::SIZES_OK {
            return Err(Error::Config);
        }
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(config.seed);
        let n_exc = N - config.inhibitory_count(N);
        let reservoir = Reservoir::generate(
            &mut rng,
            n_exc,
            config.spectral_radius,
            config.recurrent_gain,
            config.input_gain,
        )
        .ok_or(Error::Config)?;
        self.reservoir = reservoir;
        self.neurons = Population::at_rest(&EXCITATORY, &INHIBITORY, n_exc);
        self.recurrent = [0; N];
        self.charges = [0.0; N];
        // Initial readout: uniform in [-readout_init, readout_init], column by column.
        for w in self.readout.weights.iter_mut() {
            let unit = (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0); // [0, 1)
            *w = (2.0 * unit - 1.0) * config.readout_init;
        }
        self.readout.out = SVector::zeros();
        self.stats = Stats::default();
        self.config = Stored {
            seed: config.seed,
            n_objects: config.n_objects as u32,
            lr: config.lr.index(),
            cl: config.cl.index(),
            tf: config.tf,
            eta: config.eta,
            charge_unit: config.charge_unit,
            inhibitory_ratio: config.inhibitory_ratio,
            spectral_radius: config.spectral_radius,
            recurrent_gain: config.recurrent_gain,
            input_gain: config.input_gain,
            readout_init: config.readout_init,
        };
        self.t = 0;
        self.target = NO_TARGET;
        // Before any learning step nothing is known: Omega is at its maximum.
        self.omega_in = OMEGA_MAX;
        self.omega_out = OMEGA_MAX;
        self.leak = self.cl_setting().value(0, config.tf, OMEGA_MAX, OMEGA_MAX);
        Ok(())
    }

    /// The configuration this network was built with.
    pub fn config(&self) -> Config {
        let c = &self.config;
        Config {
            n_objects: c.n_objects as usize,
            seed: c.seed,
            lr: self.lr_setting(),
            cl: self.cl_setting(),
            tf: c.tf,
            eta: c.eta,
            charge_unit: c.charge_unit,
            inhibitory_ratio: c.inhibitory_ratio,
            spectral_radius: c.spectral_radius,
            recurrent_gain: c.recurrent_gain,
            input_gain: c.input_gain,
            readout_init: c.readout_init,
        }
    }

    fn lr_setting(&self) -> LrSetting {
        LrSetting::from_index(self.config.lr).unwrap_or(LrSetting::R0)
    }

    fn cl_setting(&self) -> ClSetting {
        ClSetting::from_index(self.config.cl).unwrap_or(ClSetting::L0)
    }

    /// Objects in use.
    pub fn n_objects(&self) -> usize {
        (self.config.n_objects as usize).min(M)
    }

    /// Sets the correct object during learning; None means unknown (testing), which freezes
    /// t, Omega and CL.
    pub fn set_target(&mut self, object: Option<usize>) -> Result<(), Error> {
        self.target = match object {
            None => NO_TARGET,
            Some(i) if i < self.n_objects() => i as i32,
            Some(_) => return Err(Error::ObjectRange),
        };
        Ok(())
    }

    /// The correct object, if known.
    pub fn target(&self) -> Option<usize> {
        usize::try_from(self.target)
            .ok()
            .filter(|&i| i < self.n_objects())
    }

    /// One step with one STO value per object in use. On error nothing changes.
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
            self.leak =
                self.cl_setting()
                    .value(self.t, self.config.tf, self.omega_in, self.omega_out);
        }

        let mut current = [0.0f32; N];
        self.reservoir
            .currents(&self.recurrent, input, &mut current);

        let mut fired = heapless::Vec::<u16, N>::new();
        let mut spiked = [0.0f32; N];
        let n_exc = self.reservoir.n_exc as usize;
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
        self.reservoir.propagate(&fired, &mut self.recurrent);

        self.stats.steps = self.stats.steps.wrapping_add(1);
        self.stats.spikes = self.stats.spikes.wrapping_add(fired.len() as u64);
        self.stats.peak_charge = self.stats.peak_charge.max(peak);
        Ok(())
    }

    /// The reward kind the automatic end-of-reach reward would apply for `correct`: AllNeg if
    /// every output is negative, else PosKnown if argmax(OUT) is `correct`, else NegKnown.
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

    /// Applies a reward (eq. 4) and resets OUT. `correct` is the correct object; AllNeg does
    /// not use it and accepts None.
    pub fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        let n = self.n_objects();
        let correct = match (kind, correct) {
            (_, Some(i)) if i >= n => return Err(Error::ObjectRange),
            (Reward::AllNeg, c) => c.unwrap_or(0),
            (_, Some(i)) => i,
            (_, None) => return Err(Error::ObjectRange),
        };
        let lr = self
            .lr_setting()
            .value(self.t, self.config.tf, self.omega_in, self.omega_out);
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

    /// The automatic end-of-reach reward for `correct` (see `auto_reward`); returns the kind
    /// that was applied.
    pub fn reward_auto(&mut self, correct: usize) -> Result<Reward, Error> {
        if correct >= self.n_objects() {
            return Err(Error::ObjectRange);
        }
        let kind = self.auto_reward(correct);
        self.reward(kind, Some(correct))?;
        Ok(kind)
    }

    /// Sets OUT to 0 without learning. During testing nothing rewards the network, so a
    /// caller that judges each reach on its own clears OUT at the start of the reach, as a
    /// reward does during learning.
    pub fn clear_outputs(&mut self) {
        self.readout.out.fill(0.0);
    }

    /// argmax(OUT) and its ambiguity.
    pub fn predict(&self) -> Prediction {
        let out = self.outputs();
        let object = ambiguity::argmax(out).unwrap_or(0);
        Prediction {
            object,
            ambiguity: ambiguity::omega(out, object),
        }
    }

    /// OUT, one value per object in use.
    pub fn outputs(&self) -> &[f32] {
        let n = self.n_objects();
        &self.readout.out.as_slice()[..n]
    }

    /// The activation charge of every neuron.
    pub fn charges(&self) -> &[f32; N] {
        &self.charges
    }

    /// W_o (rows past `n_objects` are unused).
    pub fn readout_weights(&self) -> &SMatrix<f32, M, N> {
        &self.readout.weights
    }

    /// The fixed reservoir.
    pub fn reservoir(&self) -> &Reservoir<N, M, F, FI> {
        &self.reservoir
    }

    /// v and u of every neuron.
    pub fn neurons(&self) -> &Population<N> {
        &self.neurons
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The learning clock t.
    pub fn learning_step(&self) -> u32 {
        self.t
    }

    /// The charge leak in force.
    pub fn leak(&self) -> f32 {
        self.leak
    }

    /// The variable learning rate a reward would use now.
    pub fn learning_rate(&self) -> f32 {
        self.lr_setting()
            .value(self.t, self.config.tf, self.omega_in, self.omega_out)
    }

    /// The last learning step's Omega(IN) and Omega(OUT).
    pub fn ambiguities(&self) -> (f32, f32) {
        (self.omega_in, self.omega_out)
    }
}
