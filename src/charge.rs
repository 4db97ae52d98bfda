//! Activation charge, eq. 1: ACh(t+1) = ACh(t) + Cu * spike - CL, floored at 0.
//!
//! The floor is Fig. 3's: the charge decays to zero and no lower. The leak is subtractive,
//! so a neuron that fires faster than 1000 * CL / Cu Hz gains charge without bound; the
//! charge therefore saturates at `bounds::CHARGE`, far above what a 3-minute run reaches.
//!
//! The integer twin ([`update_q`]) takes the charge, Cu and CL in Q24.8 (see `crate::q`):
//! CL has a resolution of 1/256 there, so CL values below 1/512 (L3 for most of learning,
//! where exp(-0.0001 (tf - t)) is ~1e-8) become 0. The f32 charge cannot resolve such a leak
//! either once it is above ~0.1.

use crate::config::bounds;
use crate::q::{CHARGE_Q, LEAK_MAX_Q};

// The bound must sit far above the ~1e5 seen in 3-minute paper-faithful runs.
const _: () = assert!(bounds::CHARGE >= 100.0 * 1e5);
// `update_q` saturates at u32 before it takes the leak away.
const _: () = assert!(LEAK_MAX_Q < u32::MAX - CHARGE_Q);

/// One neuron's charge update (eq. 1). `spiked` is 0 or 1. (The reference: the step runs
/// [`Update::apply`].)
#[cfg(test)]
pub(crate) fn update(charge: f32, spiked: f32, charge_unit: f32, leak: f32) -> f32 {
    (charge + charge_unit * spiked - leak).clamp(0.0, bounds::CHARGE)
}

/// The charge update of a step, under either rule: eq. 1's subtractive leak ([`update`]) or
/// the multiplicative decay of `rule::bits::DECAY_LEAK` (`rule::decay_update`), as one
/// formula, (ACh keep + Cu spike - lose) floored at 0 and saturated, with (keep, lose) =
/// (1, CL) or (1 - DECAY_PER_UNIT_LEAK CL, 0). So the neuron pass is one loop for both.
/// Each gives its rule's value bit for bit: ACh * 1 is ACh, and x - (+0) is x (-0 included).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Update {
    keep: f32,
    lose: f32,
    charge_unit: f32,
}

impl Update {
    /// The update with charge unit Cu and leak CL, multiplicative when `decay`.
    pub(crate) fn new(charge_unit: f32, leak: f32, decay: bool) -> Self {
        let (keep, lose) = if decay {
            (1.0 - crate::rule::DECAY_PER_UNIT_LEAK * leak, 0.0)
        } else {
            (1.0, leak)
        };
        Update {
            keep,
            lose,
            charge_unit,
        }
    }

    /// One neuron's new charge; `spiked` is 0 or 1. It is `x.clamp(0, CHARGE)`, written as
    /// that clamp's two steps so that the scalar neuron pass can skip the second.
    #[inline(always)]
    pub(crate) fn apply(self, charge: f32, spiked: f32) -> f32 {
        saturate(self.floored(charge, spiked))
    }

    /// [`Self::apply`] before the saturation: the new charge floored at 0 only.
    #[inline(always)]
    pub(crate) fn floored(self, charge: f32, spiked: f32) -> f32 {
        let x = charge * self.keep + self.charge_unit * spiked - self.lose;
        if x < 0.0 {
            0.0
        } else {
            x
        }
    }
}

/// The upper half of a charge's clamp: `x` saturated at `bounds::CHARGE`.
#[inline(always)]
pub(crate) fn saturate(x: f32) -> f32 {
    if x > bounds::CHARGE {
        bounds::CHARGE
    } else {
        x
    }
}

/// [`update`] in Q24.8: the charge, Cu and CL as integers, the same floor and saturation.
/// In u32 (no 64-bit arithmetic on a 32-bit core): a sum past u32 saturates there and
/// then at CHARGE_Q, as it would have (CL <= 3 << 8 keeps u32::MAX - CL above CHARGE_Q).
#[inline(always)]
pub(crate) fn update_q(charge: u32, spiked: bool, charge_unit: u32, leak: u32) -> u32 {
    let gain = if spiked { charge_unit } else { 0 };
    charge
        .saturating_add(gain)
        .saturating_sub(leak)
        .min(CHARGE_Q)
}

/// Calls `each(run, spiked)` over `charges` in index order, in runs: each run of neurons
/// between two spikes of `fired` (ascending indices) with `spiked` false, each neuron of
/// `fired` as a run of one with `spiked` true. A step's charges are thus updated after its
/// neuron pass, by tight loops over the quiet runs, and the neuron loop does not hold them.
#[inline(always)]
pub(crate) fn for_each_run<T>(
    charges: &mut [T],
    fired: &[u16],
    mut each: impl FnMut(&mut [T], bool),
) {
    let mut start = 0;
    for &j in fired {
        let j = usize::from(j);
        if let Some(run) = charges.get_mut(start..j) {
            each(run, false);
        }
        if let Some(one) = charges.get_mut(j..=j) {
            each(one, true);
        }
        start = j + 1;
    }
    if let Some(run) = charges.get_mut(start..) {
        each(run, false);
    }
}

/// The highest of `charges` (+0.0 if none is higher).
///
/// The peak is kept in `LANES` running maxima, one per lane, combined at the end, so that
/// the compiler can vectorise the loop (one serial chain of maxima prevents it). Each
/// running maximum starts at +0.0 and takes a charge only when the charge is strictly
/// greater, so a NaN is never taken and a -0.0 never replaces +0.0: the result is the
/// largest charge (or +0.0) whatever the grouping, bit for bit the value of the serial
/// `peak = peak.max(c)` loop, on every target.
pub(crate) fn peak(charges: &[f32]) -> f32 {
    const LANES: usize = 8;
    let (blocks, rest) = charges.as_chunks::<LANES>();
    let mut lanes = [0.0f32; LANES];
    for c in blocks {
        for l in 0..LANES {
            lanes[l] = greater(c[l], lanes[l]);
        }
    }
    let peak = rest.iter().fold(0.0, |p, &c| greater(c, p));
    lanes.iter().fold(peak, |p, &x| greater(x, p))
}

/// `x` if it is strictly greater than the running maximum `m`, else `m` (one `maxps`).
#[inline(always)]
pub(crate) fn greater(x: f32, m: f32) -> f32 {
    if x > m {
        x
    } else {
        m
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn eq1_by_hand() {
        // A spike adds Cu = 30, then the leak of 1 is taken away: 10 + 30 - 1 = 39.
        assert_eq!(update(10.0, 1.0, 30.0, 1.0), 39.0);
        // No spike: 10 - 3 = 7.
        assert_eq!(update(10.0, 0.0, 30.0, 3.0), 7.0);
        // The floor at 0 (Fig. 3).
        assert_eq!(update(2.0, 0.0, 30.0, 3.0), 0.0);
        // The floor applies to the whole expression: 0 + 30 - 3 = 27, not max(0, 0 - 3) + 30.
        assert_eq!(update(0.0, 1.0, 30.0, 3.0), 27.0);
        // L0: no leak, charge only grows.
        assert_eq!(update(1e5, 1.0, 30.0, 0.0), 1e5 + 30.0);
    }

    #[test]
    fn one_update_is_either_rule_bit_for_bit() {
        let values = [
            0.0,
            -0.0,
            1e-30,
            0.5,
            1.0,
            3.0,
            29.0,
            30.0,
            999.5,
            1e5,
            3e4,
            1.6e7,
            2e7,
            f32::MAX,
        ];
        for &c in &values {
            for &leak in &[0.0, 1e-9, 0.001, 1.0, 2.5, 3.0] {
                for spiked in [0.0, 1.0] {
                    let paper = Update::new(30.0, leak, false).apply(c, spiked);
                    assert_eq!(paper.to_bits(), update(c, spiked, 30.0, leak).to_bits());
                    let decay = Update::new(30.0, leak, true).apply(c, spiked);
                    let expect = crate::rule::decay_update(c, spiked, 30.0, leak);
                    assert_eq!(decay.to_bits(), expect.to_bits(), "{c} {leak} {spiked}");
                }
            }
        }
    }

    #[test]
    fn saturates_far_above_a_three_minute_run() {
        assert_eq!(update(bounds::CHARGE, 1.0, 30.0, 0.0), bounds::CHARGE);
    }

    #[test]
    fn peak_is_the_serial_maximum() {
        assert_eq!(peak(&[]), 0.0);
        assert_eq!(peak(&[3.0, 1.0]), 3.0);
        // More than one block of lanes, the maximum in the remainder, then in a block.
        let mut c: [f32; 19] = core::array::from_fn(|i| i as f32);
        assert_eq!(peak(&c), 18.0);
        c[18] = 0.0;
        c[5] = 100.0;
        assert_eq!(peak(&c), 100.0);
        // A NaN is never taken, and -0.0 never replaces +0.0.
        assert_eq!(peak(&[f32::NAN, 2.0, f32::NAN]), 2.0);
        assert!(peak(&[-0.0; 9]).is_sign_positive());
    }

    /// The values where u32 arithmetic could part from the exact sum: 0, the floor, the
    /// bounds, the saturation of u32 itself, and each side of them.
    pub(crate) const EDGES: [u32; 18] = [
        0,
        1,
        2,
        127,
        128,
        255,
        256,
        767,
        768,
        769,
        30 << 8,
        CHARGE_Q - 1,
        CHARGE_Q,
        CHARGE_Q + 1,
        u32::MAX - CHARGE_Q,
        u32::MAX - LEAK_MAX_Q,
        u32::MAX - 1,
        u32::MAX,
    ];

    #[test]
    #[cfg_attr(miri, ignore)] // 100,000 random charges: minutes interpreted
    fn update_q_is_the_exact_sum_clamped() {
        // The formula before the step went 32-bit: charge + Cu - CL in i64, clamped.
        let exact = |c: u32, s: bool, cu: u32, cl: u32| {
            let gain = if s { cu as i64 } else { 0 };
            (c as i64 + gain - cl as i64).clamp(0, CHARGE_Q as i64) as u32
        };
        let leaks = [0, 1, 255, 256, 512, LEAK_MAX_Q - 1, LEAK_MAX_Q];
        let check = |c, s, cu, cl| {
            assert_eq!(
                update_q(c, s, cu, cl),
                exact(c, s, cu, cl),
                "{c} {s} {cu} {cl}"
            );
        };
        for c in EDGES {
            for cu in EDGES {
                for cl in leaks {
                    for s in [false, true] {
                        check(c, s, cu, cl);
                        // Each side of where the sum reaches 0 and CHARGE_Q.
                        let gain = if s { cu } else { 0 };
                        for d in [0, 1, 2] {
                            check((cl + d).saturating_sub(gain).saturating_sub(1), s, cu, cl);
                            let top = (CHARGE_Q + cl).saturating_sub(gain);
                            check((top + d).saturating_sub(1), s, cu, cl);
                        }
                    }
                }
            }
        }
        // And a spread of values within range (charge and Cu <= CHARGE_Q, CL <= LEAK_MAX_Q).
        let mut x = 0x9e37_79b9_u32;
        for _ in 0..100_000 {
            // xorshift32: any spread will do; only the inputs' range matters.
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x
            };
            let (c, cu, cl) = (next() % (CHARGE_Q + 1), next() % (CHARGE_Q + 1), next());
            check(c, cl & 1 == 1, cu, cl % (LEAK_MAX_Q + 1));
        }
    }
}
