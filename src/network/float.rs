//! [`Network`]: the aLSM in f32, bit-identical on every target (see the parent module for the
//! order of one step).

use super::{Prediction, Shell, Stats};
use crate::ambiguity::{self, OMEGA_MAX};
use crate::charge::Update;
use crate::config::{bounds, Config, EXCITATORY, FAN_OUT, INHIBITORY, INPUT_FAN_OUT, STO_MAX};
use crate::fields::{at, Digest, Extent, Fields, Sum, Visit};
use crate::invariant::{target_ok, Violation, LEAK_MAX};
use crate::neuron::Population;
use crate::readout::{correction, initial_weight, Readout, Reward};
use crate::reservoir::{OwnedTables, Reservoir, Tables};
use crate::rule::{self, bits};
use crate::Error;
use nalgebra::{ArrayStorage, SMatrix, SVector};

/// An aLSM of N reservoir neurons and up to M objects, with F recurrent synapses per neuron
/// and FI reservoir synapses per input channel, its reservoir tables stored as `T`: in the
/// network itself by default ([`OwnedTables`], any seed), or in flash (the C ABI's
/// `FlashNetwork`, for the seed of its build). The model, step for
/// step, does not depend on `T`: the same seed gives the same network bit for bit.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Network<
    const N: usize,
    const M: usize,
    const F: usize = FAN_OUT,
    const FI: usize = INPUT_FAN_OUT,
    T = OwnedTables<N, M, F, FI>,
> {
    pub(crate) reservoir: Reservoir<N, M, F, FI, T>,
    pub(crate) neurons: Population<N>,
    /// Integer recurrent drive for the next step (see `Reservoir::push_spikes`).
    pub(crate) recurrent: [i32; N],
    pub(crate) charges: [f32; N],
    pub(crate) readout: Readout<N, M>,
    pub(crate) shell: Shell<f32>,
    /// The charge leak in force.
    pub(crate) leak: f32,
    pub(crate) omega_in: f32,
    pub(crate) omega_out: f32,
    /// STO summed since the last reward (used by `bits::REACH_AMBIGUITY`).
    pub(crate) input_sum: [f32; M],
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Network<N, M, F, FI, T>
{
    shared_calls!();

    /// A network with every field zero; not usable until `init` (or `load`). A `const fn`,
    /// so that firmware can place a network in a `static` and initialise it in place.
    pub const fn zeroed() -> Self {
        Network {
            reservoir: Reservoir::zeroed(),
            neurons: Population {
                v: [0.0; N],
                u: [0.0; N],
            },
            recurrent: [0; N],
            charges: [0.0; N],
            readout: Readout {
                weights: SMatrix::from_array_storage(ArrayStorage([[0.0; M]; N])),
                out: SVector::from_array_storage(ArrayStorage([[0.0; M]; 1])),
            },
            shell: Shell::ZERO,
            leak: 0.0,
            omega_in: 0.0,
            omega_out: 0.0,
            input_sum: [0.0; M],
        }
    }

    /// (Re)builds this network in place from `config`, overwriting every field. On error
    /// nothing is changed.
    pub fn init(&mut self, config: &Config) -> Result<(), Error> {
        // Refused (nothing changed) for a configuration out of range, impossible sizes, or
        // tables of another seed.
        let (mut rng, n_exc) = self.reservoir.build_for(config)?;
        self.neurons = Population::at_rest(&EXCITATORY, &INHIBITORY, n_exc);
        self.recurrent = [0; N];
        self.charges = [0.0; N];
        // Initial readout: uniform in [-readout_init, readout_init], column by column.
        for w in self.readout.weights.iter_mut() {
            *w = initial_weight(&mut rng, config.readout_init);
        }
        self.readout.out = SVector::zeros();
        self.shell.reset(config);
        self.input_sum = [0.0; M];
        // Before any learning step nothing is known: Omega is at its maximum.
        self.omega_in = OMEGA_MAX;
        self.omega_out = OMEGA_MAX;
        self.leak = self
            .shell
            .cl_setting()
            .value(0, config.tf, OMEGA_MAX, OMEGA_MAX);
        Ok(())
    }

    /// One step with one STO value per object in use. On error nothing changes.
    pub fn step(&mut self, sto: &[f32]) -> Result<(), Error> {
        let n = self.n_objects();
        let target = self.shell.begin_step(sto.len(), n)?;
        if sto.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite);
        }
        let mut input = [0.0f32; M];
        for (i, &s) in input.iter_mut().zip(sto) {
            *i = s.clamp(-STO_MAX, STO_MAX);
        }
        let input = &input[..n];

        let reach_ambiguity = self.rule().has(bits::REACH_AMBIGUITY);
        if reach_ambiguity {
            for (sum, &x) in self.input_sum.iter_mut().zip(input) {
                *sum = (*sum + x).clamp(-bounds::OUTPUT, bounds::OUTPUT);
            }
        }
        if let Some(target) = target {
            self.shell.tick();
            self.omega_in = if reach_ambiguity {
                ambiguity::omega(&self.input_sum[..n], target)
            } else {
                ambiguity::omega(input, target)
            };
            self.omega_out = ambiguity::omega(self.outputs(), target);
            let (t, tf) = (self.shell.t, self.shell.config.tf);
            self.leak = self
                .shell
                .cl_setting()
                .value(t, tf, self.omega_in, self.omega_out);
        }

        // Input currents; the integer drive is cleared for this step's spikes.
        let mut current = self.reservoir.take_currents(&mut self.recurrent, input);
        // bits::BACKGROUND_CURRENT: each neuron's background draw joins its input.
        if let Some(key) = self.shell.background_key() {
            let n_exc = self.reservoir.n_exc as usize;
            for (j, c) in current.iter_mut().enumerate() {
                *c += rule::background_f32(rule::background(key, j, n_exc));
            }
        }

        // OUT's leak comes before this step's spikes are added (it does not depend on them).
        if self.rule().has(bits::LEAKY_OUTPUT) {
            self.readout.decay(1.0 - rule::OUTPUT_DECAY);
        }
        let charge = Update::new(
            self.shell.config.charge_unit,
            self.leak,
            self.rule().has(bits::DECAY_LEAK),
        );
        // Eq. 8 and the push, spike by spike in index order (as `Readout::accumulate` and
        // `Reservoir::push_spikes` would over the list of the neurons that fired).
        let mut spikes = 0u64;
        let (readout, reservoir, recurrent) =
            (&mut self.readout, &self.reservoir, &mut self.recurrent);
        let peak = self.neurons.advance::<{ crate::neuron::SCALAR }>(
            &mut current,
            reservoir.n_exc as usize,
            &EXCITATORY,
            &INHIBITORY,
            &mut self.charges,
            charge,
            |j| {
                readout.add(j);
                reservoir.push(j, recurrent);
                spikes += 1;
            },
        );
        self.readout.saturate();

        self.shell.count_step(spikes);
        self.shell.stats.peak_charge = self.shell.stats.peak_charge.max(peak);
        Ok(())
    }

    /// The reward kind the automatic end-of-reach reward would apply for `correct`: AllNeg if
    /// every output is negative, else PosKnown if argmax(OUT) is `correct`, else NegKnown.
    pub fn auto_reward(&self, correct: usize) -> Reward {
        crate::readout::auto_kind(self.outputs(), correct)
    }

    /// Applies a reward (eq. 4) and resets OUT. `correct` is the correct object; AllNeg does
    /// not use it and accepts None.
    pub fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        let n = self.n_objects();
        let correct = Shell::<f32>::reward_object(kind, correct, n)?;
        let lr = self.learning_rate();
        let options = self.rule();
        let mut cr = correction::<M>(kind, correct, n);
        if options.has(bits::CENTRED_READOUT) && kind != Reward::AllNeg {
            rule::centre(cr.as_mut_slice(), n);
        }
        let rate = self.shell.config.eta * lr;
        if options.has(bits::NORMALISED_UPDATE) {
            let peak = self.charges.iter().fold(0.0f32, |m, &c| m.max(c));
            let mut unit_charges = [0.0f32; N];
            if peak > 0.0 {
                for (u, &c) in unit_charges.iter_mut().zip(&self.charges) {
                    *u = c / peak;
                }
            }
            self.readout.learn(&cr, rate, &unit_charges);
        } else {
            self.readout.learn(&cr, rate, &self.charges);
        }
        if options.has(bits::RESET_CHARGE) {
            self.charges = [0.0; N];
        }
        self.input_sum = [0.0; M];
        self.shell.count_reward(kind);
        Ok(())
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

    /// OUT into `out`, one value per object in use (as many as both hold).
    pub fn outputs_f32(&self, out: &mut [f32]) {
        // Element by element: `copy_from_slice` would bring in its length-mismatch panic.
        out.iter_mut()
            .zip(self.outputs())
            .for_each(|(o, &x)| *o = x);
    }

    /// The counters and adaptive values.
    pub fn diagnostics(&self) -> crate::learner::Diagnostics {
        let peak = self.shell.stats.peak_charge;
        self.shell
            .diagnostics(peak, self.leak, self.learning_rate(), self.ambiguities())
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
    pub fn reservoir(&self) -> &Reservoir<N, M, F, FI, T> {
        &self.reservoir
    }

    /// v and u of every neuron.
    pub fn neurons(&self) -> &Population<N> {
        &self.neurons
    }

    pub fn stats(&self) -> &Stats {
        &self.shell.stats
    }

    /// The charge leak in force.
    pub fn leak(&self) -> f32 {
        self.leak
    }

    /// The variable learning rate a reward would use now.
    pub fn learning_rate(&self) -> f32 {
        let (t, tf) = (self.shell.t, self.shell.config.tf);
        self.shell
            .lr_setting()
            .value(t, tf, self.omega_in, self.omega_out)
    }

    /// The last learning step's Omega(IN) and Omega(OUT).
    pub fn ambiguities(&self) -> (f32, f32) {
        (self.omega_in, self.omega_out)
    }
}

/// The state's fields in blob order (see `crate::persist` for the layout), with their bounds
/// (`crate::invariant`) and their part of the checksum: the one list that saving, loading,
/// the invariants and the checksum follow.
impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>> Fields
    for Network<N, M, F, FI, T>
{
    fn digest_built(&self, d: &mut Digest<'_>) {
        self.shell.config.digest(d);
        self.reservoir.digest(d);
    }

    fn fields<V: Visit<Self>>(v: &mut V) -> Result<(), V::Stop> {
        use Violation::*;
        let omega = 0.0..=OMEGA_MAX;
        let charge = 0.0..=bounds::CHARGE;
        let output = -bounds::OUTPUT..=bounds::OUTPUT;
        v.field(at!(shell.t).sum(Sum::Learning))?;
        v.field(at!(shell.target).with(target_ok, Target))?;
        v.field(at!(leak).within(0.0..=LEAK_MAX, Leak).sum(Sum::Learning))?;
        v.field(
            at!(omega_in)
                .within(omega.clone(), Ambiguity)
                .sum(Sum::Learning),
        )?;
        v.field(at!(omega_out).within(omega, Ambiguity).sum(Sum::Learning))?;
        v.field(at!(shell.stats.steps).sum(Sum::Learning))?;
        v.field(at!(shell.stats.spikes).sum(Sum::Learning))?;
        v.field(at!(shell.stats.rewards).sum(Sum::Learning).slow())?;
        v.field(at!(shell.stats.peak_charge).within(charge.clone(), PeakCharge))?;
        let potential = bounds::V_FLOOR..crate::config::V_PEAK;
        v.field(
            at!(neurons.v)
                .within(potential, Potential)
                .sum(Sum::Dynamics),
        )?;
        let recovery = -bounds::U..=bounds::U;
        v.field(at!(neurons.u).within(recovery, Recovery).sum(Sum::Dynamics))?;
        v.field(at!(recurrent).sum(Sum::Dynamics))?;
        v.field(at!(charges).within(charge, Charge).sum(Sum::Dynamics))?;
        let readout = -bounds::READOUT..=bounds::READOUT;
        let weights = at!(readout.weights).extent(Extent::Rows(M));
        v.field(weights.within(readout, Readout).sum(Sum::Dynamics).slow())?;
        let out = at!(readout.out).extent(Extent::Objects);
        v.field(out.within(output.clone(), Output).sum(Sum::Dynamics))?;
        let sums = at!(input_sum).extent(Extent::Objects);
        v.field(sums.within(output, InputSum).sum(Sum::Reach))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::tests::bell;
    use crate::rule::Rule;
    use crate::schedule::{ClSetting, LrSetting};

    type Net = Network<150, 8>;

    fn net(lr: LrSetting, cl: ClSetting, n: usize) -> Net {
        Net::new(&Config {
            n_objects: n,
            seed: 11,
            lr,
            cl,
            ..Config::default()
        })
        .unwrap()
    }

    #[test]
    fn refused_steps_change_nothing() {
        let mut a = net(LrSetting::R6, ClSetting::L6, 2);
        a.set_target(Some(1)).unwrap();
        for s in 0..300 {
            a.step(&[-0.3 * bell(s), bell(s)]).unwrap();
        }
        let before = a.clone();
        assert_eq!(a.step(&[1.0]), Err(Error::Length));
        assert_eq!(a.step(&[1.0, 2.0, 3.0]), Err(Error::Length));
        assert_eq!(a.step(&[f32::NAN, 0.0]), Err(Error::NonFinite));
        assert_eq!(a.step(&[0.0, f32::NEG_INFINITY]), Err(Error::NonFinite));
        assert_eq!(a.set_target(Some(2)), Err(Error::ObjectRange));
        assert_eq!(a.reward(Reward::PosKnown, Some(2)), Err(Error::ObjectRange));
        assert_eq!(a.reward(Reward::NegKnown, None), Err(Error::ObjectRange));
        assert_eq!(a.reward_auto(5), Err(Error::ObjectRange));
        assert_eq!(a, before);
    }

    #[test]
    fn bad_config_is_refused() {
        let mut a = net(LrSetting::R0, ClSetting::L0, 2);
        let before = a.clone();
        for c in [
            Config {
                n_objects: 0,
                ..Config::default()
            },
            Config {
                n_objects: 9,
                ..Config::default()
            },
            Config {
                tf: 0,
                ..Config::default()
            },
            Config {
                eta: f32::NAN,
                ..Config::default()
            },
            Config {
                spectral_radius: -1.0,
                ..Config::default()
            },
        ] {
            assert_eq!(a.init(&c), Err(Error::Config));
        }
        assert_eq!(a, before);
    }

    #[test]
    #[cfg_attr(miri, ignore)] // thousands of steps: far too long interpreted
    fn same_seed_same_run() {
        let run = || {
            let mut a = net(LrSetting::R3, ClSetting::L5, 3);
            a.set_target(Some(2)).unwrap();
            for s in 0..2000 {
                let b = bell(s % 1000);
                a.step(&[0.1 * b, -0.2 * b, b]).unwrap();
                if s % 1000 == 999 {
                    a.reward_auto(2).unwrap();
                }
            }
            a
        };
        let (x, y) = (run(), run());
        assert_eq!(x, y);
        assert!(x.stats().spikes > 0, "the reservoir responds to a reach");
    }

    #[test]
    fn learning_clock_and_leak_freeze_without_a_target() {
        let mut a = net(LrSetting::R3, ClSetting::L4, 2);
        a.step(&[100.0, 0.0]).unwrap();
        assert_eq!(a.learning_step(), 0, "no target: t does not advance");
        a.set_target(Some(0)).unwrap();
        for _ in 0..10 {
            a.step(&[100.0, 0.0]).unwrap();
        }
        assert_eq!(a.learning_step(), 10);
        // L4 at t = 10, tf = 180,000: 1 - exp(-0.0001 * 179,990).
        let expect = 1.0 - libm::expf(-0.0001 * 179_990.0);
        assert_eq!(a.leak(), expect);
        let (leak, omegas) = (a.leak(), a.ambiguities());
        a.set_target(None).unwrap();
        for _ in 0..10 {
            a.step(&[0.0, 100.0]).unwrap();
        }
        assert_eq!(
            (a.learning_step(), a.leak(), a.ambiguities()),
            (10, leak, omegas)
        );
    }

    #[test]
    fn omega_in_drives_l5_during_learning() {
        let mut a = net(LrSetting::R5, ClSetting::L5, 2);
        a.set_target(Some(0)).unwrap();
        a.step(&[200.0, 50.0]).unwrap();
        // Omega(IN) = 100 / 200 * 50 = 25: L5 = 0.03 * 25 = 0.75, R5 = 1 - 0.25 = 0.75.
        assert_eq!(a.ambiguities().0, 25.0);
        assert!((a.leak() - 0.75).abs() < 1e-6);
        assert!((a.learning_rate() - 0.75).abs() < 1e-6);
    }

    #[test]
    fn automatic_reward_picks_the_paper_kind() {
        let mut a = net(LrSetting::R0, ClSetting::L1, 2);
        a.readout.out = SVector::from_column_slice(&[-1.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(a.auto_reward(0), Reward::AllNeg);
        a.readout.out[0] = 3.0;
        assert_eq!(a.auto_reward(0), Reward::PosKnown);
        assert_eq!(a.auto_reward(1), Reward::NegKnown);
        assert_eq!(a.reward_auto(1), Ok(Reward::NegKnown));
        assert_eq!(a.outputs(), &[0.0, 0.0], "a reward resets OUT");
        assert_eq!(a.stats().rewards, [0, 1, 0]);
    }

    #[test]
    fn reward_applies_eq4_to_the_charges() {
        let mut a = net(LrSetting::R1, ClSetting::L1, 2);
        a.charges[3] = 60.0;
        let before = *a.readout_weights();
        a.reward(Reward::PosKnown, Some(1)).unwrap();
        let after = a.readout_weights();
        // eta * LR * Cr * ACh = 0.01 * 0.02 * (+-0.1) * 60 = +-0.0012, only in column 3.
        assert!((after[(1, 3)] - before[(1, 3)] - 0.0012).abs() < 1e-7);
        assert!((after[(0, 3)] - before[(0, 3)] + 0.0012).abs() < 1e-7);
        assert_eq!(
            after[(2, 3)],
            before[(2, 3)],
            "rows past n_objects never change"
        );
        for j in (0..150).filter(|&j| j != 3 && a.charges[j] == 0.0) {
            assert_eq!(after.column(j), before.column(j));
        }
    }

    #[test]
    fn prediction_and_confidence() {
        let mut a = net(LrSetting::R0, ClSetting::L1, 3);
        a.readout.out = SVector::from_column_slice(&[1.0, 4.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let p = a.predict();
        assert_eq!(p.object, 1);
        assert_eq!(p.ambiguity, 50.0, "100 / 4 * 2");
        a.clear_outputs();
        assert_eq!(a.predict().ambiguity, 100.0, "all zero: fully ambiguous");
    }

    fn with_rule(rule: u32, n: usize) -> Net {
        Net::new(&Config {
            n_objects: n,
            seed: 5,
            lr: LrSetting::R0,
            cl: ClSetting::L1,
            rule: Rule(rule),
            ..Config::default()
        })
        .unwrap()
    }

    #[test]
    fn unknown_rule_bits_are_refused() {
        let c = Config {
            rule: Rule(1 << 20),
            ..Config::default()
        };
        assert_eq!(Net::new(&c), Err(Error::Config));
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds of steps per rule: too long interpreted
    fn reset_charge_clears_after_a_reward() {
        let mut a = with_rule(bits::RESET_CHARGE, 2);
        a.set_target(Some(0)).unwrap();
        for s in 0..500 {
            a.step(&[bell(s), 0.0]).unwrap();
        }
        assert!(a.charges().iter().any(|&c| c > 0.0));
        a.reward_auto(0).unwrap();
        assert!(a.charges().iter().all(|&c| c == 0.0));
    }

    #[test]
    fn centred_readout_keeps_column_sums() {
        let mut a = with_rule(bits::CENTRED_READOUT, 4);
        a.charges = [50.0; 150];
        let sums = |n: &Net| -> [f32; 150] {
            core::array::from_fn(|j| (0..4).map(|k| n.readout_weights()[(k, j)]).sum())
        };
        let before = sums(&a);
        a.reward(Reward::PosKnown, Some(2)).unwrap();
        a.reward(Reward::NegKnown, Some(1)).unwrap();
        for (x, y) in sums(&a).iter().zip(before) {
            assert!((x - y).abs() < 1e-5, "{x} vs {y}");
        }
        // Without the option PosKnown for 4 objects pulls every column sum down.
        let mut b = with_rule(0, 4);
        b.charges = [50.0; 150];
        let before = sums(&b);
        b.reward(Reward::PosKnown, Some(2)).unwrap();
        assert!(sums(&b).iter().zip(before).all(|(x, y)| *x < y));
    }

    #[test]
    fn normalised_update_is_bounded_by_eta_lr_cr() {
        let mut a = with_rule(bits::NORMALISED_UPDATE, 2);
        a.charges[0] = 1.0e6;
        a.charges[1] = 5.0e5;
        let before = *a.readout_weights();
        a.reward(Reward::PosKnown, Some(0)).unwrap();
        // eta * LR * Cr * ACh / max = 0.01 * 1 * 0.1 * (1, 0.5).
        assert!((a.readout_weights()[(0, 0)] - before[(0, 0)] - 0.001).abs() < 1e-6);
        assert!((a.readout_weights()[(0, 1)] - before[(0, 1)] - 0.0005).abs() < 1e-6);
    }

    #[test]
    fn reach_ambiguity_uses_the_summed_inputs() {
        let mut a = with_rule(bits::REACH_AMBIGUITY, 2);
        a.set_target(Some(0)).unwrap();
        a.step(&[100.0, 10.0]).unwrap();
        a.step(&[1.0, 10.0]).unwrap();
        // Summed: (101, 20): Omega = 100 / 101 * 20; the last step alone would give 100.
        assert!((a.ambiguities().0 - 100.0 / 101.0 * 20.0).abs() < 1e-4);
        a.reward_auto(0).unwrap();
        a.step(&[1.0, 10.0]).unwrap();
        assert_eq!(a.ambiguities().0, 100.0, "the sum restarts after a reward");
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds of steps per rule: too long interpreted
    fn leaky_output_forgets_the_start_of_a_reach() {
        // Drive object 0's inputs first, then object 1's: with the paper's sum OUT keeps
        // both phases; the leaky sum keeps mostly the recent one.
        let mut paper = with_rule(0, 2);
        let mut leaky = with_rule(bits::LEAKY_OUTPUT, 2);
        for net in [&mut paper, &mut leaky] {
            for s in 0..1000 {
                net.step(&[bell(s), 0.0]).unwrap();
            }
        }
        let (p, l) = (paper.outputs().to_vec(), leaky.outputs().to_vec());
        assert!(l.iter().zip(&p).all(|(l, p)| l.abs() <= p.abs() + 1e-6));
        assert!(
            l.iter().zip(&p).any(|(l, p)| l.abs() < 0.5 * p.abs()),
            "{l:?} vs {p:?}"
        );
    }

    #[test]
    #[cfg_attr(miri, ignore)] // 40,000 steps: far too long interpreted
    fn decay_leak_bounds_the_charge_of_a_fast_neuron() {
        let mut paper = with_rule(0, 2);
        let mut decay = with_rule(bits::DECAY_LEAK, 2);
        for _ in 0..20_000 {
            paper.step(&[2000.0, 2000.0]).unwrap();
            decay.step(&[2000.0, 2000.0]).unwrap();
        }
        // L1 subtracts 1 per step: a neuron firing above 33 Hz gains without bound; the
        // multiplicative decay caps every charge at Cu / (0.001 * CL) = 30,000.
        assert!(
            paper.stats().peak_charge > 30_000.0,
            "{}",
            paper.stats().peak_charge
        );
        assert!(decay.stats().peak_charge <= 30_000.0);
    }
}
