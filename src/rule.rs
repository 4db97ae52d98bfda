//! Options beyond the paper, as bits of one `Rule`: the learning-rule options, and the
//! background current of Izhikevich's demonstration network. Each is one documented switch;
//! with none set (the default) the network is the paper-faithful model, bit for bit.
//!
//! Why the learning-rule options exist (see docs/paper-notes.md on the rule taken
//! literally): the subtractive leak lets the charge of fast-firing neurons grow without
//! bound, so the charge stops telling one reach from the next; a constant LR only rescales
//! W_o; and with more than two objects the PosKnown/NegKnown tables push every row but one
//! down, so the outputs drift negative. Each option attacks one of these, and every one
//! stays online, reward-driven (no per-step target signal), allocation-free and bit-exact
//! across targets. The background current (`bits::BACKGROUND_CURRENT`) is not a learning
//! rule: it keeps the reservoir active at rest, as Izhikevich's network is, so that the
//! simulator can measure what that changes.
//!
//! Each option's kernel is written twice, side by side: in f32 and in the integer formats of
//! `crate::q` (suffix `_q`), where the options are the same rules in integer arithmetic:
//! `DECAY_LEAK` takes round(ACh * 0.001 CL) (a Q0.24 factor of 16 bits) instead of CL;
//! `RESET_CHARGE` zeroes the charges after a reward; `NORMALISED_UPDATE` uses ACh / max(ACh)
//! in Q0.32 (one 64-bit division per charged neuron and reward); `CENTRED_READOUT` subtracts
//! from Cr (Q0.32) its mean, rounded to 2^-32; `REACH_AMBIGUITY` sums the Q23.8 STO, halving
//! every sum rather than saturating one (Omega depends only on their ratios); `LEAKY_OUTPUT`
//! takes round(OUT * 0.005) from OUT each step (a 96-bit product of 16 x 16-bit parts).
//! `BACKGROUND_CURRENT` is one integer draw for both arithmetics ([`background`]), exact in
//! f32 and in Q16.16, from 32-bit multiplies, shifts and adds only.

use crate::q::{
    mul16_u, mul_q32_u64, q32, round_shr_u, sat_i32, shr_round, CHARGE_Q, INPUT_Q, LEAK_MAX_Q,
};
use crate::readout::CorrectionQ32;

/// The options beyond the paper (the learning-rule options and the background current), as
/// bits of `Config::rule` (and `alsm_config_t::rule`).
pub mod bits {
    /// Multiplicative charge decay instead of the subtractive leak:
    /// ACh(t+1) = ACh(t) (1 - DECAY_PER_UNIT_LEAK * CL) + Cu * spike. The charge becomes a
    /// trace of recent firing with time constant 1 / (DECAY_PER_UNIT_LEAK * CL) steps (1 s
    /// at CL = 1, 333 ms at CL = 3), bounded by Cu / (DECAY_PER_UNIT_LEAK * CL) whatever the
    /// firing rate. At CL = 0 it does not decay, as the paper's L0.
    pub const DECAY_LEAK: u32 = 1 << 0;
    /// The charge of every neuron is set to 0 after each reward, so that the next update
    /// credits only what fired during the next reach.
    pub const RESET_CHARGE: u32 = 1 << 1;
    /// The update uses ACh / max(ACh) instead of ACh, so that its size does not depend on
    /// how large the charges have grown (eq. 4's direction, bounded step).
    pub const NORMALISED_UPDATE: u32 = 1 << 2;
    /// PosKnown and NegKnown use Cr minus its mean over the objects in use, so that every
    /// neuron's weights to the outputs keep their sum and the rows cannot all drift
    /// negative. AllNeg keeps the paper's table (centring it would make it a no-op).
    pub const CENTRED_READOUT: u32 = 1 << 3;
    /// Omega(IN) is measured on the STO summed since the last reward, not on the last
    /// step's STO: at the end of a smooth reach the hand has almost stopped and the
    /// instantaneous Omega(IN) is a ratio of two vanishing speeds (docs/paper-notes.md).
    pub const REACH_AMBIGUITY: u32 = 1 << 4;
    /// OUT leaks: each step it keeps (1 - OUTPUT_DECAY) of itself before the spikes are
    /// added (eq. 8 becomes a leaky sum), so that the prediction follows the recent part of a
    /// reach. A hand that passes near another object on its way no longer leaves that
    /// object's output ahead for the rest of the reach.
    pub const LEAKY_OUTPUT: u32 = 1 << 6;
    /// Every neuron gets, each step, a random background ("thalamic") current added to its
    /// input, as in Izhikevich's (2003) demonstration network: Gaussian with standard
    /// deviation `config::BACKGROUND_SD_EXCITATORY` (5) for excitatory and
    /// `config::BACKGROUND_SD_INHIBITORY` (2) for inhibitory neurons. The paper does not
    /// use one (docs/paper-notes.md); with it the reservoir fires at rest. The draw is
    /// [`super::background`]: a hash of the seed, the step counter and the neuron, so it
    /// needs no state and is the same in both arithmetics. (Bit 5 is unused.)
    pub const BACKGROUND_CURRENT: u32 = 1 << 7;
    /// Every bit a `Rule` may hold: the learning-rule options and the background current.
    pub const KNOWN: u32 = ALL | BACKGROUND_CURRENT;
    /// Every learning-rule option (the background current, which changes the neurons'
    /// input and not the rule, is not one: `KNOWN` is every bit). Its value is the one the
    /// pinned runs were recorded with.
    pub const ALL: u32 = LEAKY_OUTPUT
        | DECAY_LEAK
        | RESET_CHARGE
        | NORMALISED_UPDATE
        | CENTRED_READOUT
        | REACH_AMBIGUITY;
    /// The options this build holds: every option, or none without the crate's `rules`
    /// feature (on by default), which a firmware build leaves out so that the step and the
    /// reward carry no option's code. `Config::validate` refuses the others.
    pub const BUILT: u32 = if cfg!(feature = "rules") { KNOWN } else { 0 };
}

/// Charge lost per step per unit of CL under `bits::DECAY_LEAK`: 0.1 % per unit.
/// Chosen so that CL's range [0, 3] spans time constants from a whole 1 s reach down to
/// a third of one.
pub const DECAY_PER_UNIT_LEAK: f32 = 0.001;

/// Share of OUT lost per step under `bits::LEAKY_OUTPUT`: a 200 ms time constant, a fifth
/// of a 1 s reach.
pub const OUTPUT_DECAY: f32 = 0.005;

/// The options of a network, as a bit set that any `u32` can hold (unknown bits are
/// refused by `Config::validate`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rule(pub u32);

impl Rule {
    /// The paper-faithful rule: no option.
    pub const PAPER: Rule = Rule(0);
    /// The options of the `improved` profile (`Config::improved`): multiplicative decay,
    /// charge reset, centred readout and leaky output. Chosen on the simulator's validation
    /// seeds 101-106 over all four settings (results/IMPROVED.md); reported on fresh seeds.
    pub const IMPROVED: Rule =
        Rule(bits::DECAY_LEAK | bits::RESET_CHARGE | bits::CENTRED_READOUT | bits::LEAKY_OUTPUT);

    pub fn has(self, bit: u32) -> bool {
        self.0 & bit != 0
    }

    /// True when only bits of options this build holds are set (`bits::BUILT`: every known
    /// bit, unless the `rules` feature is off).
    pub fn is_valid(self) -> bool {
        self.0 & !bits::BUILT == 0
    }
}

/// One neuron's charge update under `bits::DECAY_LEAK` (the multiplicative counterpart of
/// `charge::update`), with the same floor and saturation. (The reference: the step runs
/// `charge::Update::apply`.)
#[cfg(test)]
pub(crate) fn decay_update(charge: f32, spiked: f32, charge_unit: f32, leak: f32) -> f32 {
    let keep = 1.0 - DECAY_PER_UNIT_LEAK * leak;
    (charge * keep + charge_unit * spiked).clamp(0.0, crate::config::bounds::CHARGE)
}

/// Subtracts from the first `n` entries of `cr` their mean (`bits::CENTRED_READOUT`).
pub(crate) fn centre(cr: &mut [f32], n: usize) {
    let n = n.min(cr.len());
    if n == 0 {
        return;
    }
    let mean = cr[..n].iter().sum::<f32>() / n as f32;
    cr[..n].iter_mut().for_each(|c| *c -= mean);
}

// ---- The integer twins ----

/// `DECAY_PER_UNIT_LEAK` in Q0.32 (`bits::DECAY_LEAK`).
const DECAY_PER_UNIT_LEAK_Q32: u32 = q32(DECAY_PER_UNIT_LEAK) as u32;
/// `OUTPUT_DECAY` in Q0.32 (`bits::LEAKY_OUTPUT`).
const OUTPUT_DECAY_Q32: u32 = q32(OUTPUT_DECAY) as u32;
/// The reach sums of `bits::REACH_AMBIGUITY` stay within +-SUM_LIMIT (Q23.8).
pub(crate) const SUM_LIMIT: u64 = 1 << 30;

const _: () = assert!(
    (INPUT_Q as u64) < SUM_LIMIT && SUM_LIMIT <= i32::MAX as u64,
    "one halving brings a reach sum back within SUM_LIMIT, and it fits i32"
);
const _: () = assert!(
    (LEAK_MAX_Q as u64) * (DECAY_PER_UNIT_LEAK_Q32 as u64) < 1 << 32
        && ((LEAK_MAX_Q as u64 * DECAY_PER_UNIT_LEAK_Q32 as u64) >> 16) < 1 << 16,
    "CL times the decay rate fits u32, and the decay factor 16 bits"
);

/// CL * DECAY_PER_UNIT_LEAK in Q0.24 (`bits::DECAY_LEAK`), from CL in Q24.8 (at most
/// `LEAK_MAX` = 3): at most 0.003, 50,332, so the factor has 16 bits, and its resolution,
/// 6e-8, is that of f32's 1 - 0.001 CL (the f32 step's factor). CL * rate < 2^32.
#[inline]
pub(crate) fn decay_q24(leak_q8: u32) -> u32 {
    (leak_q8.min(LEAK_MAX_Q) * DECAY_PER_UNIT_LEAK_Q32 + (1 << 15)) >> 16
}

/// The charge a step of `bits::DECAY_LEAK` takes away: charge * decay, rounded (<= charge):
/// a u32 charge by the 16-bit factor of [`decay_q24`], two 16 x 16-bit products (`q::mul16_u`).
#[inline]
pub(crate) fn decay_loss(charge: u32, decay_q24: u32) -> u32 {
    round_shr_u(mul16_u(charge, decay_q24).0, 8)
}

/// [`decay_update`] in Q24.8, with the decay factor of [`decay_q24`]: the charge keeps
/// (1 - DECAY_PER_UNIT_LEAK * CL) of itself, then gains Cu on a spike; the same floor and
/// saturation.
#[inline(always)]
pub(crate) fn decay_update_q(charge: u32, spiked: bool, charge_unit: u32, decay_q24: u32) -> u32 {
    // The loss is at most charge / 2^8: no underflow; in u32 as `charge::update_q`.
    let gain = if spiked { charge_unit } else { 0 };
    (charge - decay_loss(charge, decay_q24))
        .saturating_add(gain)
        .min(CHARGE_Q)
}

/// [`centre`] in Q0.32: subtracts from Cr's values their mean over the objects in use,
/// rounded to nearest (half away from zero), so the centred Cr sums to within n / 2 of
/// 2^-32 of zero.
pub(crate) fn centre_q32(cr: &mut CorrectionQ32) {
    let n = cr.n_objects as i64;
    if n > 0 {
        let sum = cr.on + (n - 1) * cr.off;
        // Round half away from zero. |Cr| <= 0.1 and n <= 8 keep |sum| + n / 2 below 2^32:
        // a 32-bit quotient of magnitudes, which needs no 64-bit division routine.
        let magnitude = sum.unsigned_abs() + n as u64 / 2;
        debug_assert!(magnitude < 1 << 32);
        let mean = (magnitude as u32 / n as u32) as i64;
        let mean = if sum >= 0 { mean } else { -mean };
        cr.on -= mean;
        cr.off -= mean;
    }
}

/// OUT after one step of `bits::LEAKY_OUTPUT`: o - o * OUTPUT_DECAY, rounded (half away
/// from zero). The i64 OUT by the Q0.32 factor is built from 16 x 16-bit products
/// (`q::mul_q32_u64`), as the step has no 64-bit multiply.
#[inline]
pub(crate) fn leak_output(o: i64) -> i64 {
    let loss = mul_q32_u64(o.unsigned_abs(), OUTPUT_DECAY_Q32) as i64;
    if o < 0 {
        o + loss
    } else {
        o - loss
    }
}

/// Adds this step's STO (Q23.8) to the reach sums of `bits::REACH_AMBIGUITY`. Omega(IN)
/// depends only on the ratios of the sums and their signs, so instead of saturating (where
/// the f32 sums would go on), every sum is halved, rounded, whenever one would leave
/// +-SUM_LIMIT: the ratios keep 30 bits, and a sum never changes sign by it.
pub(crate) fn accumulate_input<const M: usize>(sums: &mut [i32; M], input: &[i32]) {
    let mut next = [0i64; M];
    for ((x, &s), &i) in next.iter_mut().zip(sums.iter()).zip(input) {
        *x = s as i64 + i as i64;
    }
    // |s| <= SUM_LIMIT and |i| <= INPUT_Q < SUM_LIMIT: one halving is enough.
    if next.iter().any(|x| x.unsigned_abs() > SUM_LIMIT) {
        next.iter_mut().for_each(|x| *x = shr_round(*x, 1));
    }
    for (s, &x) in sums.iter_mut().zip(&next) {
        *s = sat_i32(x);
    }
}

// ---- The background current (`bits::BACKGROUND_CURRENT`) ----

/// Fraction bits of a background draw: a draw of `background` is a current in units of
/// 2^-BACKGROUND_FRAC, exact both as an f32 and in Q16.16.
pub(crate) const BACKGROUND_FRAC: u32 = 8;
/// The standard deviations of `config` as integers (checked exact below).
const SD_EXCITATORY: i32 = crate::config::BACKGROUND_SD_EXCITATORY as i32;
const SD_INHIBITORY: i32 = crate::config::BACKGROUND_SD_INHIBITORY as i32;
const _: () = assert!(
    SD_EXCITATORY as f32 == crate::config::BACKGROUND_SD_EXCITATORY
        && SD_INHIBITORY as f32 == crate::config::BACKGROUND_SD_INHIBITORY,
    "the background standard deviations are integers, so that every draw is exact"
);
/// Bytes summed per draw: 12, so that the sum has variance 12 x (2^16 - 1) / 12, that is
/// (2^8)^2 to within 2^-16 (the discrete form of "twelve uniforms minus six").
const BYTES: u32 = 12;
/// The mean of the sum of `BYTES` uniform bytes: 12 x 255 / 2.
const BYTE_SUM_MEAN: i32 = (BYTES * 255 / 2) as i32;

/// A 32-bit integer hash with full avalanche (the "lowbias32" constants of Wellons'
/// hash-prospector search): shifts, xors and two 32 x 32 -> 32-bit multiplies, which every
/// target has (ARMv6-M too), so the draw is the same everywhere.
#[inline]
fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// The key of one step's background draws: a hash of the network's seed and the step
/// counter (`Stats::steps` before the step, which is saved with the state, so a loaded
/// network goes on with the same draws).
#[inline]
pub(crate) fn background_key(seed: u64, step: u64) -> u32 {
    let words = [
        seed as u32,
        (seed >> 32) as u32,
        step as u32,
        (step >> 32) as u32,
    ];
    words.iter().fold(0x6a09_e667, |k, &w| mix(k ^ w))
}

/// A standard normal draw for `neuron` under `key`, in units of 2^-BACKGROUND_FRAC: the sum
/// of the 12 bytes of three hashes of (key, neuron) less its mean, by the Irwin-Hall
/// approximation. Its mean is exactly 0 and its standard deviation 256 x sqrt(1 - 2^-16),
/// 1 to within 8e-6 in this unit. The approximation is in the tails: the draw lies in
/// +-1530 / 256, within 6 sd, where a Gaussian passes 6 sd once in 5e8 draws, and its excess
/// kurtosis is -0.1 (a Gaussian's is 0).
#[inline]
pub(crate) fn normal_draw(key: u32, neuron: u32) -> i32 {
    // Counter-based: three counters per neuron, spread by the golden-ratio increment.
    let base = neuron.wrapping_mul(3);
    // The bytes summed in two 16-bit lanes at once (each lane at most 6 x 255).
    let lanes = (0..3u32).fold(0u32, |acc, j| {
        let h = mix(key ^ base.wrapping_add(j).wrapping_mul(0x9e37_79b9));
        acc + (h & 0x00ff_00ff) + ((h >> 8) & 0x00ff_00ff)
    });
    ((lanes & 0xffff) + (lanes >> 16)) as i32 - BYTE_SUM_MEAN
}

/// The background current of `neuron` (excitatory if below `n_exc`) under `key`, in units of
/// 2^-BACKGROUND_FRAC: the type's standard deviation times [`normal_draw`]
/// (|value| <= 5 x 1530, so exact in f32 and in Q16.16).
#[inline]
pub(crate) fn background(key: u32, neuron: usize, n_exc: usize) -> i32 {
    let sd = if neuron < n_exc {
        SD_EXCITATORY
    } else {
        SD_INHIBITORY
    };
    sd * normal_draw(key, neuron as u32)
}

/// A background draw as the f32 network's current: exact (an integer below 2^24 times a
/// power of two).
#[inline]
pub(crate) fn background_f32(draw: i32) -> f32 {
    draw as f32 * (1.0 / (1 << BACKGROUND_FRAC) as f32)
}

/// A background draw as the fixed-point network's current, Q16.16: exact.
#[inline]
pub(crate) fn background_q(draw: i32) -> i32 {
    draw << (crate::q::V_FRAC - BACKGROUND_FRAC)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_is_multiplicative_and_bounded() {
        // CL = 1: keep 0.999 of the charge.
        assert_eq!(decay_update(1000.0, 0.0, 30.0, 1.0), 999.0);
        assert_eq!(decay_update(0.0, 1.0, 30.0, 3.0), 30.0);
        // A neuron firing every step settles at Cu / (0.001 * CL) = 10,000 at CL = 3.
        let mut c = 0.0;
        for _ in 0..100_000 {
            c = decay_update(c, 1.0, 30.0, 3.0);
        }
        assert!((c - 10_000.0).abs() < 1.0, "{c}");
        // CL = 0 does not decay.
        assert_eq!(decay_update(5.0, 0.0, 30.0, 0.0), 5.0);
    }

    #[test]
    fn centring_keeps_the_sum_at_zero() {
        // PosKnown for 4 objects: (0.1, -0.1, -0.1, -0.1) has mean -0.05.
        let mut cr = [0.1, -0.1, -0.1, -0.1, 0.0];
        centre(&mut cr, 4);
        let want = [0.15, -0.05, -0.05, -0.05, 0.0];
        for (c, w) in cr.iter().zip(want) {
            assert!((c - w).abs() < 1e-7);
        }
    }

    #[test]
    #[cfg_attr(miri, ignore)] // 2^20 draws: minutes interpreted; the draw is plain integer code
    fn background_draws_are_standard_normal_within_the_irwin_hall_bounds() {
        // 2^20 draws over 4096 steps x 256 neurons: the sample mean's standard error is
        // 0.001 sd, the sample sd's 0.0007; the tolerances are five of each.
        let (mut n, mut sum, mut sq, mut quad, mut max) = (0f64, 0f64, 0f64, 0f64, 0i32);
        for step in 0..4096u64 {
            let key = background_key(1, step);
            for neuron in 0..256 {
                let d = normal_draw(key, neuron);
                max = max.max(d.abs());
                let z = d as f64 / 256.0;
                (n, sum, sq, quad) = (n + 1.0, sum + z, sq + z * z, quad + z * z * z * z);
            }
        }
        let mean = sum / n;
        let var = sq / n - mean * mean;
        assert!(mean.abs() < 0.005, "mean {mean}");
        assert!((var.sqrt() - 1.0).abs() < 0.0035, "sd {}", var.sqrt());
        // Irwin-Hall of 12: kurtosis 2.9 (a Gaussian's is 3); its standard error here ~0.005.
        let kurtosis = quad / n / (var * var);
        assert!((kurtosis - 2.9).abs() < 0.03, "kurtosis {kurtosis}");
        assert!(max <= BYTE_SUM_MEAN && max > 4 * 256, "max |draw| {max}");
    }

    #[test]
    fn background_draws_depend_on_seed_step_and_neuron_only() {
        let key = background_key(0x1234_5678_9abc_def0, 1 << 40);
        assert_eq!(key, background_key(0x1234_5678_9abc_def0, 1 << 40));
        // Each 32-bit word of seed and step changes the key.
        for (seed, step) in [
            (0x1234_5678_9abc_def1, 1 << 40),
            (0x1234_5679_9abc_def0, 1 << 40),
        ]
        .into_iter()
        .chain([
            (0x1234_5678_9abc_def0, (1 << 40) + 1),
            (0x1234_5678_9abc_def0, 1 << 41),
        ]) {
            assert_ne!(background_key(seed, step), key, "{seed:#x} {step}");
        }
        let draws: [i32; 64] = core::array::from_fn(|j| normal_draw(key, j as u32));
        assert_eq!(draws, core::array::from_fn(|j| normal_draw(key, j as u32)));
        assert!(draws.windows(2).filter(|w| w[0] == w[1]).count() < 4);
        // Excitatory neurons (below n_exc) get 5 times the draw, inhibitory ones 2 times.
        assert_eq!(background(key, 3, 4), 5 * draws[3]);
        assert_eq!(background(key, 4, 4), 2 * draws[4]);
    }

    #[test]
    fn both_arithmetics_get_the_same_background_current() {
        // Every value a draw can take, as the f32 current and as Q16.16: the same number.
        let limit = SD_EXCITATORY * BYTE_SUM_MEAN;
        for draw in -limit..=limit {
            let f = background_f32(draw);
            assert_eq!(f * 65536.0, background_q(draw) as f32, "{draw}");
            assert_eq!(f as f64, draw as f64 / 256.0, "{draw}: not exact");
        }
    }

    #[test]
    fn unknown_bits_are_invalid() {
        assert!(Rule(bits::ALL).is_valid() && Rule(bits::KNOWN).is_valid());
        assert!(!Rule(1 << 31).is_valid() && !Rule(1 << 5).is_valid());
        assert!(!Rule::IMPROVED.has(bits::BACKGROUND_CURRENT));
        assert!(Rule::PAPER.is_valid() && !Rule::PAPER.has(bits::DECAY_LEAK));
    }

    #[test]
    #[cfg_attr(miri, ignore)] // 40,000 charges by every edge: minutes interpreted
    fn decay_update_q_is_the_exact_sum_clamped() {
        // The formula before the step went 32-bit: charge - loss + Cu in i64, clamped.
        let exact = |c: u32, s: bool, cu: u32, d: u32| {
            let gain = if s { cu as i64 } else { 0 };
            (c as i64 - decay_loss(c, d) as i64 + gain).clamp(0, CHARGE_Q as i64) as u32
        };
        let edges = crate::charge::tests::EDGES;
        for cl in [0, 1, 255, 256, 512, LEAK_MAX_Q - 1, LEAK_MAX_Q] {
            let d = decay_q24(cl);
            for c in edges {
                // The loss never exceeds the charge, so the subtraction cannot wrap.
                assert!(decay_loss(c, d) <= c, "{c} {d}");
                for cu in edges {
                    for s in [false, true] {
                        let got = decay_update_q(c, s, cu, d);
                        assert_eq!(got, exact(c, s, cu, d), "{c} {s} {cu} {cl}");
                    }
                }
            }
        }
        // Each side of CHARGE_Q for a spiking neuron at the largest decay.
        let d = decay_q24(LEAK_MAX_Q);
        for c in CHARGE_Q - 40_000..=CHARGE_Q {
            let got = decay_update_q(c, true, 30 << 8, d);
            assert_eq!(got, exact(c, true, 30 << 8, d), "{c}");
        }
    }
}
