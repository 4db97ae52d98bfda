//! [`FixedNetwork`]: the aLSM in integer arithmetic, for microcontrollers without an FPU.
//!
//! Selected at init through the C ABI (`alsm_config_t.arithmetic = ALSM_ARITHMETIC_FIXED`),
//! or used from Rust at any size and seed. It runs the step order of the f32 [`Network`]
//! (see the parent module) on the same reservoir (any [`Tables`]), with every quantity in a
//! scaled integer format of its own (`crate::q`). Each integer kernel sits beside its f32
//! twin in its layer file (suffix `_q`), which also says what that layer's format gives up
//! against f32; this file holds the network's state and the step and reward that tie the
//! kernels together. Besides what the layers say, STO below 1/512 px/s reads as 0, and the
//! trajectories are not those of the f32 step: a spiking network is chaotic, so any rounding
//! difference ends in different spike trains. The two agree at the task level
//! (docs/firmware.md reports the success rates).
//!
//! The step and the reward use integer operations only: on Cortex-M0 they call no
//! soft-float routine, and the step no multiply or division wider than 32 bits (every product
//! is a 32-bit value by a 16-bit factor, see `crate::q`); ffi/tests/firmware.rs checks both in
//! the linked firmware's call graph. The reward's eq. 4 keeps its 64-bit products. Init
//! converts the f32 configuration and may use soft float.
//!
//! [`Network`]: crate::Network

use super::{FixedStats, Prediction, Shell};
use crate::ambiguity::{first_max, omega_q16, OMEGA_MAX_Q};
use crate::charge::{for_each_run, update_q};
use crate::config::{Config, FAN_OUT, INPUT_FAN_OUT};
use crate::fields::{at, Digest, Extent, Fields, Scalar, Sum, Visit};
use crate::invariant::{target_ok, Violation};
use crate::neuron::{advance_q, rest_q};
use crate::q::{
    to_fixed, to_fixed32, Mag, Scale, CHARGE_FRAC, CHARGE_Q, LEAK_MAX_Q, READOUT_Q, STO_FRAC,
    STO_MAX_Q, U_Q, V_FLOOR_Q, V_PEAK_Q, W_FRAC,
};
use crate::readout::{add_q, initial_weight, learn_q, CorrectionQ32, Reward};
use crate::reservoir::{OwnedTables, Reservoir, Tables};
use crate::rule::{
    accumulate_input, background, background_q, bits, centre_q32, decay_q24, decay_update_q,
    leak_output, SUM_LIMIT,
};
use crate::schedule::{cl_q8, lr_q32};
use crate::Error;

/// The fixed-point aLSM of N reservoir neurons and up to M objects, with F recurrent synapses
/// per neuron and FI per input channel, its reservoir tables stored as `T`, as
/// [`Network`](crate::Network)'s are: in the network by default (any seed), or in flash (the
/// C library's, for the seed of its build). Every field is a plain integer (the tables type
/// of the C library is zero-sized), valid for any bit pattern.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct FixedNetwork<
    const N: usize,
    const M: usize,
    const F: usize = FAN_OUT,
    const FI: usize = INPUT_FAN_OUT,
    T = OwnedTables<N, M, F, FI>,
> {
    /// v and u in Q16.16.
    pub(crate) v: [i32; N],
    pub(crate) u: [i32; N],
    /// Integer recurrent drive for the next step (see `Reservoir::push_spikes`).
    pub(crate) recurrent: [i32; N],
    /// Activation charges in Q24.8.
    pub(crate) charges: [u32; N],
    /// W_o in Q31.32, neuron by neuron as `Readout`'s: weights[j][k] from neuron j to output k.
    pub(crate) weights: [[i64; M]; N],
    /// OUT in Q31.32.
    pub(crate) out: [i64; M],
    pub(crate) shell: Shell<u32>,
    /// The reservoir and its f32 scalars, built as the f32 network builds them. The step reads
    /// the scales from their bits, to 16 significant bits (`Coef::of`, integer operations).
    pub(crate) reservoir: Reservoir<N, M, F, FI, T>,
    pub(crate) eta: Scale,
    /// Cu in Q24.8.
    pub(crate) charge_unit: u32,
    /// CL in Q24.8.
    pub(crate) leak: u32,
    /// Omega(IN) and Omega(OUT) in Q16.16.
    pub(crate) omega_in: u32,
    pub(crate) omega_out: u32,
    /// STO (Q23.8) summed since the last reward, for `bits::REACH_AMBIGUITY` (see
    /// `rule::accumulate_input`).
    pub(crate) input_sum: [i32; M],
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    FixedNetwork<N, M, F, FI, T>
{
    shared_calls!();

    /// A network with every field zero; not usable until `init` (or `load`). A `const fn`,
    /// so that firmware can place a network in a `static` and initialise it in place.
    pub const fn zeroed() -> Self {
        FixedNetwork {
            v: [0; N],
            u: [0; N],
            recurrent: [0; N],
            charges: [0; N],
            weights: [[0; M]; N],
            out: [0; M],
            shell: Shell::ZERO,
            reservoir: Reservoir::zeroed(),
            eta: Scale::ZERO,
            charge_unit: 0,
            leak: 0,
            omega_in: 0,
            omega_out: 0,
            input_sum: [0; M],
        }
    }

    /// (Re)builds this network in place. The f32 configuration is converted here: the same
    /// scales as the f32 network, read exactly from their bits. On error nothing changes.
    pub fn init(&mut self, config: &Config) -> Result<(), Error> {
        // The f32 network's reservoir, scales and generator; refused (nothing changed) for a
        // configuration out of range, impossible sizes, or tables of another seed.
        let (mut rng, n_exc) = self.reservoir.build_for(config)?;
        self.eta = Scale::of(config.eta, 0);
        self.charge_unit =
            to_fixed(config.charge_unit, CHARGE_FRAC, CHARGE_Q as i64).unwrap_or(0) as u32;
        rest_q(&mut self.v, &mut self.u, n_exc);
        self.recurrent = [0; N];
        self.charges = [0; N];
        // The f32 network's initial readout, drawn from the same stream, then converted.
        for column in self.weights.iter_mut() {
            for w in column.iter_mut() {
                let x = initial_weight(&mut rng, config.readout_init);
                *w = to_fixed(x, W_FRAC, READOUT_Q).unwrap_or(0);
            }
        }
        self.out = [0; M];
        self.shell.reset(config);
        self.input_sum = [0; M];
        self.omega_in = OMEGA_MAX_Q;
        self.omega_out = OMEGA_MAX_Q;
        let cl = self.shell.cl_setting();
        self.leak = cl_q8(cl, 0, config.tf, OMEGA_MAX_Q, OMEGA_MAX_Q);
        Ok(())
    }

    /// One step with one STO value per object (px/s, as f32; read exactly from the bits and
    /// rounded to Q23.8, with integer operations only). On error nothing changes.
    #[inline(never)]
    pub fn step(&mut self, sto: &[f32]) -> Result<(), Error> {
        let n = self.n_objects();
        let target = self.shell.begin_step(sto.len(), n)?;
        let mut input = [0i32; M];
        for (i, &s) in input.iter_mut().zip(sto) {
            *i = to_fixed32(s, STO_FRAC, STO_MAX_Q).ok_or(Error::NonFinite)?;
        }
        let input = &input[..n];

        let options = self.rule();
        let reach_ambiguity = options.has(bits::REACH_AMBIGUITY);
        if reach_ambiguity {
            accumulate_input(&mut self.input_sum, input);
        }
        if let Some(target) = target {
            self.shell.tick();
            self.omega_in = if reach_ambiguity {
                omega_q16(&self.input_sum[..n], target)
            } else {
                omega_q16(input, target)
            };
            self.omega_out = omega_q16(&self.out[..n], target);
            let (t, tf) = (self.shell.t, self.shell.config.tf);
            self.leak = cl_q8(
                self.shell.cl_setting(),
                t,
                tf,
                self.omega_in,
                self.omega_out,
            );
        }

        // Currents in Q16.16: the recurrent drive, then the inputs. The drive is cleared as
        // it is read, for this step's spikes.
        let mut current = [0i32; N];
        self.reservoir
            .take_currents_q(&mut self.recurrent, input, &mut current);
        // bits::BACKGROUND_CURRENT: the same draws as the f32 network's, in Q16.16.
        let n_exc = self.reservoir.n_exc as usize;
        if let Some(key) = self.shell.background_key() {
            for (j, c) in current.iter_mut().enumerate() {
                *c = c.saturating_add(background_q(background(key, j, n_exc)));
            }
        }

        // bits::LEAKY_OUTPUT: OUT keeps (1 - OUTPUT_DECAY) of itself before this step's spikes.
        if options.has(bits::LEAKY_OUTPUT) {
            self.out.iter_mut().for_each(|o| *o = leak_output(*o));
        }
        // bits::DECAY_LEAK: the charge keeps (1 - DECAY_PER_UNIT_LEAK * CL) of itself.
        let decay = options.has(bits::DECAY_LEAK).then(|| decay_q24(self.leak));

        // Neurons, then the charges (eq. 1) and OUT (eq. 8) in passes of their own, so that
        // the neuron loop holds only the neurons' state in registers.
        let mut fired = heapless::Vec::<u16, N>::new();
        advance_q(&mut self.v, &mut self.u, &current, n_exc, |i, spike| {
            if spike {
                // Capacity is N, one slot per neuron: the push cannot fail.
                let _ = fired.push(i as u16);
            }
        });
        let (unit, leak) = (self.charge_unit, self.leak);
        let peak = match decay {
            Some(d) => charge_pass(&mut self.charges, &fired, |c, s| {
                decay_update_q(c, s, unit, d)
            }),
            None => charge_pass(&mut self.charges, &fired, |c, s| update_q(c, s, unit, leak)),
        };
        // In index order, as the spikes came: saturating sums depend on their order.
        for &j in &fired {
            if let Some(column) = self.weights.get(usize::from(j)) {
                add_q(&mut self.out, column);
            }
        }
        self.reservoir.push_spikes(&fired, &mut self.recurrent);

        self.shell.count_step(fired.len() as u64);
        self.shell.stats.peak_charge = self.shell.stats.peak_charge.max(peak);
        Ok(())
    }

    /// The reward kind the automatic end-of-reach reward would apply for `correct` (see
    /// `Network::auto_reward`).
    pub fn auto_reward(&self, correct: usize) -> Reward {
        crate::readout::auto_kind(self.outputs(), correct)
    }

    /// Eq. 4 in fixed point: W_o += eta * LR * Cr * ACh^T, then OUT = 0. Integer only.
    #[inline(never)]
    pub fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        let n = self.n_objects();
        let correct = Shell::<u32>::reward_object(kind, correct, n)?;
        let options = self.rule();
        let lr = self.learning_rate_q32();
        // rate = eta * LR as a magnitude; eta >= 0 is validated.
        let eta = Mag::norm(self.eta.m.unsigned_abs(), self.eta.shift as i32);
        let rate = eta.mul(Mag::norm(lr, 32));
        let centred = options.has(bits::CENTRED_READOUT) && kind != Reward::AllNeg;
        let cr = correction_q32(kind, correct, n, centred);
        let normalised = options.has(bits::NORMALISED_UPDATE);
        learn_q(&mut self.weights, &cr, rate, &self.charges, normalised);
        if options.has(bits::RESET_CHARGE) {
            self.charges = [0; N];
        }
        self.input_sum = [0; M];
        self.out = [0; M];
        self.shell.count_reward(kind);
        Ok(())
    }

    /// Sets OUT to 0 without learning.
    pub fn clear_outputs(&mut self) {
        self.out = [0; M];
    }

    /// argmax(OUT) and Omega(OUT) for it, in Q16.16.
    pub fn predict_q(&self) -> (usize, u32) {
        let out = self.outputs();
        let object = first_max(out).unwrap_or(0);
        (object, omega_q16(out, object))
    }

    /// `predict_q` with the ambiguity as f32.
    pub fn predict(&self) -> Prediction {
        let (object, omega) = self.predict_q();
        Prediction {
            object,
            ambiguity: omega as f32 / 65536.0,
        }
    }

    /// OUT in Q31.32, one value per object in use.
    pub fn outputs(&self) -> &[i64] {
        &self.out[..self.n_objects()]
    }

    /// OUT as f32 (rounded from Q31.32).
    pub fn outputs_f32(&self, out: &mut [f32]) {
        for (o, &x) in out.iter_mut().zip(self.outputs()) {
            *o = x as f32 / 4_294_967_296.0;
        }
    }

    /// The counters and adaptive values, converted to f32.
    pub fn diagnostics(&self) -> crate::learner::Diagnostics {
        let peak = self.shell.stats.peak_charge as f32 / 256.0;
        let leak = self.leak_q8() as f32 / 256.0;
        let learning_rate = self.learning_rate_q32() as f32 / 4_294_967_296.0;
        let (omega_in, omega_out) = self.ambiguities_q16();
        let omegas = (omega_in as f32 / 65536.0, omega_out as f32 / 65536.0);
        self.shell.diagnostics(peak, leak, learning_rate, omegas)
    }

    /// Activation charges in Q24.8.
    pub fn charges(&self) -> &[u32; N] {
        &self.charges
    }

    /// W_o in Q31.32, column-major: `[neuron][object]`.
    pub fn readout_weights(&self) -> &[[i64; M]; N] {
        &self.weights
    }

    /// The counters (the peak charge in Q24.8).
    pub fn stats(&self) -> &FixedStats {
        &self.shell.stats
    }

    /// CL in Q24.8.
    pub fn leak_q8(&self) -> u32 {
        self.leak
    }

    /// LR a reward would use now, in Q0.32.
    pub fn learning_rate_q32(&self) -> u64 {
        let (t, tf) = (self.shell.t, self.shell.config.tf);
        lr_q32(
            self.shell.lr_setting(),
            t,
            tf,
            self.omega_in,
            self.omega_out,
        )
    }

    /// Omega(IN) and Omega(OUT) of the last learning step, in Q16.16.
    pub fn ambiguities_q16(&self) -> (u32, u32) {
        (self.omega_in, self.omega_out)
    }
}

/// Every charge's update (`update(charge, spiked)`), with the neurons in `fired` (ascending)
/// spiked (`charge::for_each_run`). Returns the highest new charge (0 if none is higher).
#[inline(always)]
fn charge_pass<const N: usize>(
    charges: &mut [u32; N],
    fired: &[u16],
    update: impl Fn(u32, bool) -> u32,
) -> u32 {
    let mut peak = 0u32;
    for_each_run(charges, fired, |run, spiked| {
        for c in run {
            *c = update(*c, spiked);
            peak = peak.max(*c);
        }
    });
    peak
}

/// Cr of Sec. II.B in Q0.32 (`readout::CorrectionQ32`), centred on its mean over the
/// `n_objects` outputs in use when `centred` (`bits::CENTRED_READOUT`, `rule::centre_q32`).
fn correction_q32(kind: Reward, correct: usize, n_objects: usize, centred: bool) -> CorrectionQ32 {
    let mut cr = CorrectionQ32::new(kind, correct, n_objects);
    if centred {
        centre_q32(&mut cr);
    }
    cr
}

/// The state's fields in blob order, in their formats, with their bounds and their part of
/// the checksum: the fixed-point network's one list for saving, loading, the invariants and
/// the checksum (the f32 network's list, in `float.rs`, names the same quantities in the
/// same order).
impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>> Fields
    for FixedNetwork<N, M, F, FI, T>
{
    fn digest_built(&self, d: &mut Digest<'_>) {
        self.shell.config.digest(d);
        self.reservoir.digest(d);
        for x in [self.eta.m as u64, self.eta.shift, self.charge_unit as u64] {
            x.digest(d);
        }
    }

    fn fields<V: Visit<Self>>(v: &mut V) -> Result<(), V::Stop> {
        use Violation::*;
        v.field(at!(shell.t).sum(Sum::Learning))?;
        v.field(at!(shell.target).with(target_ok, Target))?;
        v.field(at!(leak).within(0..=LEAK_MAX_Q, Leak).sum(Sum::Learning))?;
        v.field(
            at!(omega_in)
                .within(0..=OMEGA_MAX_Q, Ambiguity)
                .sum(Sum::Learning),
        )?;
        v.field(
            at!(omega_out)
                .within(0..=OMEGA_MAX_Q, Ambiguity)
                .sum(Sum::Learning),
        )?;
        v.field(at!(shell.stats.steps).sum(Sum::Learning))?;
        v.field(at!(shell.stats.spikes).sum(Sum::Learning))?;
        v.field(at!(shell.stats.rewards).sum(Sum::Learning).slow())?;
        v.field(at!(shell.stats.peak_charge).within(0..=CHARGE_Q, PeakCharge))?;
        v.field(
            at!(v)
                .within(V_FLOOR_Q..V_PEAK_Q, Potential)
                .sum(Sum::Dynamics),
        )?;
        v.field(at!(u).within(-U_Q..=U_Q, Recovery).sum(Sum::Dynamics))?;
        v.field(at!(recurrent).sum(Sum::Dynamics))?;
        v.field(at!(charges).within(0..=CHARGE_Q, Charge).sum(Sum::Dynamics))?;
        let weights = at!(weights).extent(Extent::Rows(M));
        v.field(
            weights
                .within(-READOUT_Q..=READOUT_Q, Readout)
                .sum(Sum::Dynamics)
                .slow(),
        )?;
        // OUT saturates at the ends of i64: every value is one it can hold.
        v.field(at!(out).extent(Extent::Objects).sum(Sum::Dynamics))?;
        let limit = SUM_LIMIT as i32;
        let sums = at!(input_sum).extent(Extent::Objects);
        v.field(sums.within(-limit..=limit, InputSum).sum(Sum::Reach))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::tests::bell;
    use crate::q::{ONE_Q32, W_FRAC};
    use crate::rule::decay_loss;
    use crate::rule::Rule;
    use crate::schedule::{ClSetting, LrSetting};

    /// The C library's sizes (on tables held in the network: the same model bit for bit).
    type FixedNetwork = super::FixedNetwork<150, 8>;
    type FlashNetwork = crate::DefaultNetwork;
    const N: usize = 150;
    const M: usize = 8;

    /// The default configuration (seed 1, the C library's default reservoir).
    fn seed_config() -> Config {
        Config::default()
    }

    #[test]
    fn charge_pass_is_the_update_neuron_by_neuron() {
        // The reference: each neuron in index order, spiked if it is in `fired`.
        let update = |c: u32, s: bool| update_q(c, s, 300, 7);
        let start: [u32; 12] = core::array::from_fn(|i| (i as u32 * 977) % 2000);
        let lists: [&[u16]; 6] = [&[], &[0], &[11], &[0, 1, 2], &[3, 7, 8, 11], &[5]];
        for fired in lists {
            let mut want = start;
            let mut want_peak = 0;
            for (i, c) in want.iter_mut().enumerate() {
                *c = update(*c, fired.contains(&(i as u16)));
                want_peak = want_peak.max(*c);
            }
            let mut got = start;
            let peak = charge_pass(&mut got, fired, update);
            assert_eq!((got, peak), (want, want_peak), "{fired:?}");
        }
    }

    #[test]
    fn smallest_update_does_not_vanish() {
        // R2 (LR = 0.001), eta = 0.01, one spike's charge (30), Cr = 0.1: 3e-5 per reward.
        let cfg = Config {
            lr: LrSetting::R2,
            cl: ClSetting::L0,
            ..seed_config()
        };
        let mut net = FixedNetwork::new(&cfg).unwrap();
        net.charges = [0; N];
        net.charges[7] = 30 << CHARGE_FRAC;
        let before = net.weights[7];
        net.reward(Reward::AllNeg, None).unwrap();
        let d = (net.weights[7][0] - before[0]) as f64 / ONE_Q32 as f64;
        assert!((d - 3e-5).abs() < 3e-5 * 1e-3, "update {d}");
        // The readout is saturating, not wrapping.
        net.weights[7][0] = READOUT_Q;
        net.charges[7] = CHARGE_Q;
        net.eta = Scale::of(1000.0, 0);
        net.shell.config.lr = LrSetting::R0.index();
        net.reward(Reward::AllNeg, None).unwrap();
        assert_eq!(net.weights[7][0], READOUT_Q);
    }

    #[test]
    fn initial_readout_is_the_f32_one() {
        let cfg = seed_config();
        let q = FixedNetwork::new(&cfg).unwrap();
        let f = FlashNetwork::new(&cfg).unwrap();
        for j in 0..N {
            for k in 0..M {
                let x = f.readout_weights()[(k, j)] as f64;
                let y = q.weights[j][k] as f64 / ONE_Q32 as f64;
                assert!((x - y).abs() < 1e-9);
            }
        }
    }

    fn with_rule(rule: u32, n: usize) -> FixedNetwork {
        FixedNetwork::new(&Config {
            n_objects: n,
            lr: LrSetting::R0,
            cl: ClSetting::L1,
            rule: Rule(rule),
            ..Config::default()
        })
        .unwrap()
    }

    fn q(x: i64) -> f64 {
        x as f64 / ONE_Q32 as f64
    }

    #[test]
    #[cfg_attr(miri, ignore)] // 2 x 20,000 steps: far too long interpreted
    fn decay_leak_is_multiplicative_and_bounds_a_fast_neuron() {
        // CL = 1 keeps 0.999 of the charge: 1000 loses 1; CL = 0 does not decay.
        assert_eq!(decay_loss(1000 << 8, decay_q24(1 << 8)), 1 << 8);
        assert_eq!(decay_loss(1000 << 8, decay_q24(0)), 0);
        assert_eq!(decay_loss(1000 << 8, decay_q24(3 << 8)), 3 << 8);
        let mut paper = with_rule(0, 2);
        let mut decay = with_rule(bits::DECAY_LEAK, 2);
        for _ in 0..20_000 {
            paper.step(&[2000.0, 2000.0]).unwrap();
            decay.step(&[2000.0, 2000.0]).unwrap();
        }
        // As the f32 network: L1 subtracts 1 per step and a neuron above 33 Hz gains without
        // bound; the decay caps every charge at Cu / (0.001 * CL) = 30,000 (up to rounding).
        let peak = |n: &FixedNetwork| n.stats().peak_charge as f32 / 256.0;
        assert!(peak(&paper) > 30_000.0, "{}", peak(&paper));
        assert!(peak(&decay) <= 30_001.0, "{}", peak(&decay));
        assert!(peak(&decay) > 1_000.0, "{}", peak(&decay));
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds to thousands of steps: too long interpreted
    fn reset_charge_clears_after_a_reward() {
        for (rule, cleared) in [(bits::RESET_CHARGE, true), (0, false)] {
            let mut a = with_rule(rule, 2);
            a.set_target(Some(0)).unwrap();
            for s in 0..500 {
                a.step(&[bell(s), 0.0]).unwrap();
            }
            assert!(a.charges().iter().any(|&c| c > 0));
            a.reward(a.auto_reward(0), Some(0)).unwrap();
            assert_eq!(a.charges().iter().all(|&c| c == 0), cleared);
        }
    }

    #[test]
    fn normalised_update_is_bounded_by_eta_lr_cr() {
        let mut a = with_rule(bits::NORMALISED_UPDATE, 2);
        a.charges = [0; N];
        a.charges[0] = 1_000_000 << CHARGE_FRAC;
        a.charges[1] = 500_000 << CHARGE_FRAC;
        let before = a.weights;
        a.reward(Reward::PosKnown, Some(0)).unwrap();
        // eta * LR * Cr * ACh / max = 0.01 * 1 * 0.1 * (1, 0.5); object 1 gets the opposite.
        let d = |j: usize, k: usize| q(a.weights[j][k] - before[j][k]);
        assert!((d(0, 0) - 0.001).abs() < 1e-9, "{}", d(0, 0));
        assert!((d(1, 0) - 0.0005).abs() < 1e-9, "{}", d(1, 0));
        assert!((d(1, 1) + 0.0005).abs() < 1e-9, "{}", d(1, 1));
        assert_eq!(d(2, 0), 0.0, "no charge, no update");
    }

    #[test]
    fn centred_readout_keeps_column_sums() {
        let cr = correction_q32(Reward::PosKnown, 0, 4, true);
        let cr: [i64; M] = core::array::from_fn(|k| cr.get(k));
        let want = [0.15, -0.05, -0.05, -0.05, 0.0, 0.0, 0.0, 0.0];
        // Cr is the f32 tables' 0.1 and 0.05 (0.1f32 = 0.1 + 1.5e-9) in Q0.32.
        for (c, w) in cr.iter().zip(want) {
            assert!((q(*c) - w).abs() < 1e-8, "{cr:?}");
        }
        assert!(cr.iter().sum::<i64>().abs() <= 2, "{cr:?}");
        let sums = |n: &FixedNetwork| -> [i64; N] {
            core::array::from_fn(|j| n.weights[j][..4].iter().sum())
        };
        let mut a = with_rule(bits::CENTRED_READOUT, 4);
        a.charges = [50 << CHARGE_FRAC; N];
        let before = sums(&a);
        a.reward(Reward::PosKnown, Some(2)).unwrap();
        a.reward(Reward::NegKnown, Some(1)).unwrap();
        for (x, y) in sums(&a).iter().zip(before) {
            assert!(q(x - y).abs() < 1e-8, "{} vs {}", q(*x), q(y));
        }
        // Without the option PosKnown for 4 objects pulls every column sum down.
        let mut b = with_rule(0, 4);
        b.charges = [50 << CHARGE_FRAC; N];
        let before = sums(&b);
        b.reward(Reward::PosKnown, Some(2)).unwrap();
        assert!(sums(&b).iter().zip(before).all(|(x, y)| *x < y));
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds to thousands of steps: too long interpreted
    fn reach_ambiguity_uses_the_summed_inputs() {
        let mut a = with_rule(bits::REACH_AMBIGUITY, 2);
        a.set_target(Some(0)).unwrap();
        a.step(&[100.0, 10.0]).unwrap();
        a.step(&[1.0, 10.0]).unwrap();
        // Summed: (101, 20): Omega = 100 / 101 * 20; the last step alone would give 100.
        let omega_in = a.ambiguities_q16().0 as f32 / 65536.0;
        assert!((omega_in - 100.0 / 101.0 * 20.0).abs() < 1e-3, "{omega_in}");
        a.reward(a.auto_reward(0), Some(0)).unwrap();
        a.step(&[1.0, 10.0]).unwrap();
        assert_eq!(
            a.ambiguities_q16().0,
            OMEGA_MAX_Q,
            "the sum restarts after a reward"
        );
        // Long reaches halve the sums rather than saturate them: the ratio survives.
        let mut sums = [0i32; M];
        for _ in 0..100_000 {
            accumulate_input(
                &mut sums,
                &[400 << STO_FRAC, 100 << STO_FRAC, -(7 << STO_FRAC)],
            );
        }
        assert!(sums.iter().all(|s| s.unsigned_abs() as u64 <= SUM_LIMIT));
        assert!(sums[0] > (SUM_LIMIT / 4) as i32 && sums[2] < 0, "{sums:?}");
        let ratio = sums[1] as f64 / sums[0] as f64;
        assert!((ratio - 0.25).abs() < 1e-6, "{ratio}");
        let omega = omega_q16(&sums[..3], 0) as f32 / 65536.0;
        assert!((omega - 25.0).abs() < 1e-3, "{omega}");
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds to thousands of steps: too long interpreted
    fn leaky_output_forgets_the_start_of_a_reach() {
        // 0.5 % of 1000 (0.005f32 = 0.005 - 1.1e-10).
        assert!((q(leak_output(1000 << W_FRAC)) - 995.0).abs() < 1e-6);
        assert!((q(leak_output(-(1000 << W_FRAC))) + 995.0).abs() < 1e-6);
        let mut paper = with_rule(0, 2);
        let mut leaky = with_rule(bits::LEAKY_OUTPUT, 2);
        for net in [&mut paper, &mut leaky] {
            for s in 0..1000 {
                net.step(&[bell(s), 0.0]).unwrap();
            }
        }
        let (p, l) = (paper.outputs(), leaky.outputs());
        assert!(l.iter().zip(p).all(|(l, p)| l.abs() <= p.abs() + 1));
        assert!(
            l.iter().zip(p).any(|(l, p)| l.abs() < p.abs() / 2),
            "{l:?} vs {p:?}"
        );
    }

    #[test]
    fn paper_rule_checksum_ignores_the_reach_sums() {
        // The paper rule's checksums are those of the versions before the rule options.
        let mut a = with_rule(0, 2);
        let sum = a.checksum();
        a.input_sum[0] = 5;
        assert_eq!(a.checksum(), sum);
        a.shell.config.rule = bits::REACH_AMBIGUITY;
        assert_ne!(a.checksum(), sum);
    }

    #[test]
    #[cfg_attr(miri, ignore)] // hundreds to thousands of steps: too long interpreted
    fn learns_like_the_f32_network_on_a_simple_task() {
        // Two objects, the hand closing on one of them: after learning, both arithmetics
        // predict the reached object on held-out reaches.
        let cfg = seed_config();
        let mut f = FlashNetwork::new(&cfg).unwrap();
        let mut q = FixedNetwork::new(&cfg).unwrap();
        let sto = |target: usize, k: usize| -> [f32; 2] {
            let speed = 300.0 * libm::sinf(core::f32::consts::PI * k as f32 / 300.0);
            if target == 0 {
                [speed, -0.3 * speed]
            } else {
                [-0.3 * speed, speed]
            }
        };
        for reach in 0..20 {
            let target = reach % 2;
            f.set_target(Some(target)).unwrap();
            q.set_target(Some(target)).unwrap();
            for k in 0..300 {
                f.step(&sto(target, k)).unwrap();
                q.step(&sto(target, k)).unwrap();
            }
            f.reward(f.auto_reward(target), Some(target)).unwrap();
            q.reward(q.auto_reward(target), Some(target)).unwrap();
        }
        let (mut right_f, mut right_q) = (0, 0);
        f.set_target(None).unwrap();
        q.set_target(None).unwrap();
        for reach in 0..4 {
            let target = reach % 2;
            f.clear_outputs();
            q.clear_outputs();
            for k in 0..300 {
                f.step(&sto(target, k)).unwrap();
                q.step(&sto(target, k)).unwrap();
            }
            right_f += (f.predict().object == target) as u32;
            right_q += (q.predict().object == target) as u32;
        }
        assert!(q.stats().spikes > 0 && f.stats().spikes > 0);
        assert_eq!(right_f, right_q, "f32 {right_f}/4, fixed {right_q}/4");
    }
}
