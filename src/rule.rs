//! Learning-rule options beyond the paper. Each is one documented switch; with none set
//! (the default) the network is the paper-faithful model, bit for bit.
//!
//! Why they exist (see docs/paper-notes.md on the rule taken literally): the subtractive
//! leak lets the charge of fast-firing neurons grow without bound, so the charge stops
//! telling one reach from the next; a constant LR only rescales W_o; and with more than two
//! objects the PosKnown/NegKnown tables push every row but one down, so the outputs drift
//! negative. Each option attacks one of these, and every one stays online, reward-driven
//! (no per-step target signal), allocation-free and bit-exact across targets.
//!
//! Each option's kernel is written twice, side by side: in f32 and in the integer formats of
//! `crate::q` (suffix `_q`), where the options are the same rules in integer arithmetic:
//! `DECAY_LEAK` takes round(ACh * 0.001 CL) (a Q0.24 factor of 16 bits) instead of CL;
//! `RESET_CHARGE` zeroes the charges after a reward; `NORMALISED_UPDATE` uses ACh / max(ACh) in Q0.32 (one
//! 64-bit division per charged neuron and reward); `CENTRED_READOUT` subtracts from Cr
//! (Q0.32) its mean, rounded to 2^-32; `REACH_AMBIGUITY` sums the Q23.8 STO, halving every
//! sum rather than saturating one (Omega depends only on their ratios); `LEAKY_OUTPUT` takes
//! round(OUT * 0.005) from OUT each step (a 96-bit product of 16 x 16-bit parts).

use crate::q::{
    mul16_u, mul_q32_u64, q32, round_shr_u, sat_i32, shr_round, CHARGE_Q, INPUT_Q, LEAK_MAX_Q,
};

/// The options, as bits of `Config::rule` (and `alsm_config_t::rule`).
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
    /// Every option.
    pub const ALL: u32 = LEAKY_OUTPUT
        | DECAY_LEAK
        | RESET_CHARGE
        | NORMALISED_UPDATE
        | CENTRED_READOUT
        | REACH_AMBIGUITY;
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

    /// True when only known bits are set.
    pub fn is_valid(self) -> bool {
        self.0 & !bits::ALL == 0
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

/// [`centre`] in Q0.32: subtracts from the first `n` entries of `cr` their mean, rounded to
/// nearest (half away from zero), so the centred entries sum to within n / 2 of 2^-32 of
/// zero.
pub(crate) fn centre_q32(cr: &mut [i64], n: usize) {
    let n = n.min(cr.len()) as i64;
    if n > 0 {
        let sum: i64 = cr.iter().sum();
        // Round half away from zero; |sum| < 2^32, n <= 8.
        let mean = if sum >= 0 {
            (sum + n / 2) / n
        } else {
            -((n / 2 - sum) / n)
        };
        cr.iter_mut().take(n as usize).for_each(|c| *c -= mean);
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
    fn unknown_bits_are_invalid() {
        assert!(Rule(bits::ALL).is_valid());
        assert!(!Rule(1 << 31).is_valid());
        assert!(Rule::PAPER.is_valid() && !Rule::PAPER.has(bits::DECAY_LEAK));
    }

    #[test]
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
