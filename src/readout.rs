//! The readout: the output OUT (eq. 8) and reward learning (eq. 2-4) with the Cr tables.
//!
//! W_o is an M x N `nalgebra` matrix, stored column-major, so the weights of one neuron to
//! every output are contiguous: adding the columns of the neurons that fired is eq. 8, and
//! eq. 4 is one rank-1 update (`ger`). Rows of objects not in use stay unused.
//!
//! The integer twins hold W_o and OUT in Q31.32 (`crate::q`), W_o as `[[i64; M]; N]`, also
//! neuron by neuron; OUT saturates at +-2^31 there (f32: +-1e30). The smallest W_o update,
//! eta LR Cr ACh, is resolved to 2.3e-10: R2 with a single spike's charge (0.01 x 0.001 x
//! 0.1 x 30 = 3e-5) keeps 17 significant bits; the f32 step loses such an update entirely
//! once |W| > 500.

use crate::config::bounds;
use crate::q::{mul_wide, q32, shr_u64, Mag, CHARGE_FRAC, READOUT_Q, W_FRAC};
use nalgebra::{SMatrix, SVector, SVectorView};

/// The three reward kinds of Sec. II.B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reward {
    /// The prediction was right: Cr(i) = 0.1, Cr(j) = -0.1 for j != i.
    PosKnown,
    /// The prediction was wrong: Cr(i) = 0.05, Cr(j) = -0.1 for j != i.
    NegKnown,
    /// All outputs are negative: Cr = 0.1 for every output.
    AllNeg,
}

/// Cr of Sec. II.B, for `n_objects` outputs in use and the correct object `correct`.
/// Entries past `n_objects` are 0, so unused rows never change.
pub(crate) fn correction<const M: usize>(
    kind: Reward,
    correct: usize,
    n_objects: usize,
) -> SVector<f32, M> {
    let mut cr = SVector::<f32, M>::zeros();
    for (k, c) in cr.iter_mut().enumerate().take(n_objects) {
        *c = match kind {
            Reward::AllNeg => 0.1,
            Reward::PosKnown if k == correct => 0.1,
            Reward::NegKnown if k == correct => 0.05,
            Reward::PosKnown | Reward::NegKnown => -0.1,
        };
    }
    cr
}

/// The reward kind the automatic end-of-reach reward applies for `correct`, from OUT in
/// either arithmetic: AllNeg if every output is negative, else PosKnown if argmax(OUT) is
/// `correct`, else NegKnown.
pub(crate) fn auto_kind<T: PartialOrd + Copy + Default>(out: &[T], correct: usize) -> Reward {
    let zero = T::default();
    if out.iter().all(|&o| o < zero) {
        Reward::AllNeg
    } else if crate::ambiguity::first_max(out) == Some(correct) {
        Reward::PosKnown
    } else {
        Reward::NegKnown
    }
}

/// An initial readout weight: uniform in [-readout_init, readout_init], from one draw of the
/// init's stream (both arithmetics draw the same weights, column by column).
pub(crate) fn initial_weight(rng: &mut impl rand_core::Rng, readout_init: f32) -> f32 {
    let unit = (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0); // [0, 1)
    (2.0 * unit - 1.0) * readout_init
}

/// Cr of Sec. II.B in Q0.32: 0.1 and 0.05 (the f32 values, 0.1f32 = 0.1 + 1.5e-9).
const TENTH_Q32: i64 = q32(0.1);
const TWENTIETH_Q32: i64 = q32(0.05);

/// [`correction`] in Q0.32, held as its two values: Sec. II.B gives the correct object one
/// value and every other object in use another (centring, `rule::centre_q32`, subtracts one
/// mean from both), so eq. 4 needs at most two products per neuron.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CorrectionQ32 {
    /// The correct object (any object in use for AllNeg, whose values are equal).
    pub(crate) correct: usize,
    /// The number of objects in use.
    pub(crate) n_objects: usize,
    /// Cr(correct).
    pub(crate) on: i64,
    /// Cr(j) for every other object j in use.
    pub(crate) off: i64,
}

impl CorrectionQ32 {
    pub(crate) fn new(kind: Reward, correct: usize, n_objects: usize) -> CorrectionQ32 {
        let (on, off) = match kind {
            Reward::AllNeg => (TENTH_Q32, TENTH_Q32),
            Reward::PosKnown => (TENTH_Q32, -TENTH_Q32),
            Reward::NegKnown => (TWENTIETH_Q32, -TENTH_Q32),
        };
        CorrectionQ32 {
            correct,
            n_objects,
            on,
            off,
        }
    }

    /// Cr(object): 0 for objects not in use. (The tests' view of Cr as one value per object.)
    #[cfg(test)]
    pub(crate) fn get(&self, object: usize) -> i64 {
        if object >= self.n_objects {
            0
        } else if object == self.correct {
            self.on
        } else {
            self.off
        }
    }
}

/// The learned readout weights and the accumulated output.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Readout<const N: usize, const M: usize> {
    /// W_o: weights[(k, j)] from neuron j to output k.
    pub(crate) weights: SMatrix<f32, M, N>,
    /// OUT (eq. 8), since the last reward.
    pub(crate) out: SVector<f32, M>,
}

impl<const N: usize, const M: usize> Readout<N, M> {
    /// Eq. 8 for one step: OUT += W_o * spikes, over the neurons that fired (index order).
    /// (The tests' reference: the step adds each spike's column as it finds it.)
    #[cfg(test)]
    pub(crate) fn accumulate(&mut self, fired: &[u16]) {
        for &j in fired {
            self.add(j as usize);
        }
        self.saturate();
    }

    /// OUT += W_o column j (ignored when j >= N): one spike of eq. 8.
    #[inline]
    pub(crate) fn add(&mut self, j: usize) {
        if j < N {
            self.out += self.weights.column(j);
        }
    }

    /// Clamps OUT to +-`bounds::OUTPUT`, as `accumulate` does after its spikes.
    #[inline]
    pub(crate) fn saturate(&mut self) {
        self.out
            .iter_mut()
            .for_each(|o| *o = o.clamp(-bounds::OUTPUT, bounds::OUTPUT));
    }

    /// Scales OUT by `keep` (`rule::bits::LEAKY_OUTPUT`).
    pub(crate) fn decay(&mut self, keep: f32) {
        self.out.iter_mut().for_each(|o| *o *= keep);
    }

    /// Eq. 4: W_o += rate * Cr * ACh^T, where rate = eta * LR; then OUT is reset to 0
    /// (Sec. III.B: "OUT is initialized at 0 when the reward function is activated").
    pub(crate) fn learn(&mut self, cr: &SVector<f32, M>, rate: f32, charges: &[f32; N]) {
        let ach = SVectorView::<f32, N>::from_slice(charges);
        self.weights.ger(rate, cr, &ach, 1.0);
        self.weights
            .iter_mut()
            .for_each(|w| *w = w.clamp(-bounds::READOUT, bounds::READOUT));
        self.out.fill(0.0);
    }
}

/// Eq. 4's update of [`Readout::learn`] in Q31.32, for W_o as `[[i64; M]; N]`: W_o += rate *
/// Cr * ACh^T over the objects in use, with ACh in Q24.8, or, when `normalised`
/// (`rule::bits::NORMALISED_UPDATE`), ACh / max(ACh) in Q0.32 (at most 1); each weight
/// saturates at +-`bounds::READOUT`. Integer only. (The caller resets OUT.) A weight already
/// beyond the bound, which the state's invariants reject, also ends within it, though not
/// always at the end an unbounded sum would pick.
pub(crate) fn learn_q<const N: usize, const M: usize>(
    weights: &mut [[i64; M]; N],
    cr: &CorrectionQ32,
    rate: Mag,
    charges: &[u32; N],
    normalised: bool,
) {
    let peak = if normalised {
        charges.iter().copied().max().unwrap_or(0) as u64
    } else {
        0
    };
    let frac = if normalised { 32 } else { CHARGE_FRAC as i32 };
    let on = Factor::new(rate, cr.on, frac);
    let off = Factor::new(rate, cr.off, frac);
    let one_value = cr.on == cr.off;
    for (column, &ach) in weights.iter_mut().zip(charges) {
        if ach == 0 {
            continue;
        }
        // ACh <= peak: the unit charge is at most 2^32.
        let value = if normalised {
            ((ach as u64) << 32).checked_div(peak).unwrap_or(0)
        } else {
            ach as u64
        };
        let inc_on = on.apply(value);
        let inc_off = if one_value { inc_on } else { off.apply(value) };
        for (object, w) in column.iter_mut().enumerate().take(cr.n_objects) {
            let inc = if object == cr.correct {
                inc_on
            } else {
                inc_off
            };
            *w = add_increment(*w, inc);
        }
    }
}

/// The largest change of one weight in one reward: from any weight within +-READOUT_Q it
/// reaches the other bound, so capping an increment here changes no clamped result, and
/// the sum of a weight and an increment cannot overflow.
const INCREMENT_MAX: i64 = 2 * READOUT_Q;

/// w + inc within +-READOUT_Q, for an increment from [`Factor::apply`]: with |w| <=
/// READOUT_Q and |inc| <= `INCREMENT_MAX` the sum fits, and clamps as the unbounded sum
/// would. (A weight beyond the bound also ends within it; the sum may wrap on the way.)
#[inline(always)]
fn add_increment(w: i64, inc: i64) -> i64 {
    w.wrapping_add(inc).clamp(-READOUT_Q, READOUT_Q)
}

/// One value of eta LR Cr in eq. 4, as a sign, a mantissa and the shift that takes its
/// product with a charge to Q31.32.
#[derive(Clone, Copy)]
struct Factor {
    /// Below 2^31.
    m: u32,
    /// The product's right shift to Q31.32 (negative: a left shift).
    s: i32,
    /// The rounding half of a right shift (0 when there is none).
    half: u64,
    negative: bool,
}

impl Factor {
    /// `rate` times `cr` (Q0.32), for charges with `frac` fraction bits.
    fn new(rate: Mag, cr: i64, frac: i32) -> Factor {
        let mag = rate.mul(Mag::norm(cr.unsigned_abs(), 32));
        // value (2^-frac) * m * 2^-e -> Q31.32: shift by e + frac - 32.
        let s = mag.e + frac - W_FRAC as i32;
        let half = if (1..63).contains(&s) {
            1u64 << (s - 1)
        } else {
            0
        };
        Factor {
            m: mag.m as u32,
            s,
            half,
            negative: cr < 0,
        }
    }

    /// value times the factor in Q31.32, rounded, for a charge `value` of at most 2^32; its
    /// magnitude saturates at `INCREMENT_MAX`.
    #[inline(always)]
    fn apply(self, value: u64) -> i64 {
        let p = mul_wide(value, self.m); // < 2^63: value <= 2^32, m < 2^31
        let inc = if self.s >= 0 {
            if self.s >= 63 {
                0
            } else {
                // p + half < 2^63 + 2^61 fits u64, and its shift (s >= 1, or s = 0 with
                // half 0) fits i64.
                shr_u64(p + self.half, self.s as u32) as i64
            }
        } else {
            let l = (-self.s) as u32;
            if l >= 63 || p.leading_zeros() <= l + 1 {
                INCREMENT_MAX
            } else {
                (p << l) as i64
            }
        };
        let inc = inc.min(INCREMENT_MAX);
        if self.negative {
            -inc
        } else {
            inc
        }
    }
}

/// OUT += W_o column `column` in Q31.32, saturating: one spike of eq. 8 (the twin of
/// [`Readout::add`]).
#[inline(always)]
pub(crate) fn add_q<const M: usize>(out: &mut [i64; M], column: &[i64; M]) {
    for (o, &w) in out.iter_mut().zip(column) {
        *o = o.saturating_add(w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cr_tables_match_the_paper() {
        let pos = correction::<4>(Reward::PosKnown, 1, 3);
        assert_eq!(pos.as_slice(), &[-0.1, 0.1, -0.1, 0.0]);
        let neg = correction::<4>(Reward::NegKnown, 2, 3);
        assert_eq!(neg.as_slice(), &[-0.1, -0.1, 0.05, 0.0]);
        let all = correction::<4>(Reward::AllNeg, 0, 3);
        assert_eq!(all.as_slice(), &[0.1, 0.1, 0.1, 0.0]);
    }

    #[test]
    fn cr_tables_in_q32_are_the_f32_tables() {
        for kind in [Reward::PosKnown, Reward::NegKnown, Reward::AllNeg] {
            for n in 1..=4 {
                for correct in 0..n {
                    let f = correction::<4>(kind, correct, n);
                    let q = CorrectionQ32::new(kind, correct, n);
                    for (k, &x) in f.iter().enumerate() {
                        let y = q.get(k) as f64 / 4_294_967_296.0;
                        assert!((y - x as f64).abs() < 1e-9, "{kind:?} {correct}/{n}: {k}");
                    }
                }
            }
        }
    }

    #[test]
    fn capped_increments_clamp_as_the_exact_sums() {
        // Increments from 0 to far past i64::MAX, each against weights at and near the
        // bounds: the capped sum clamps to the weight the exact (i128) sum clamps to.
        let r = READOUT_Q as i128;
        let exact = |f: Factor, value: u64| -> i128 {
            let p = value as i128 * f.m as i128;
            let mag = if f.s >= 63 {
                0
            } else if f.s >= 0 {
                (p + f.half as i128) >> f.s
            } else {
                p << (-f.s).min(64) // past 2^64 any product > 0 is far beyond the cap
            };
            if f.negative {
                -mag
            } else {
                mag
            }
        };
        let mut checked = 0;
        for m in [1, 3 << 28, (1 << 31) - 1] {
            for s in -70..70 {
                for negative in [false, true] {
                    let half = if (1..63).contains(&s) {
                        1 << (s - 1)
                    } else {
                        0
                    };
                    let f = Factor {
                        m,
                        s,
                        half,
                        negative,
                    };
                    for value in [1, 255, 1 << 20, u32::MAX as u64, 1 << 32] {
                        let inc = exact(f, value);
                        for w in [-r, -r + 1, -r / 2, 0, r / 2, r - 1, r] {
                            let want = (w + inc).clamp(-r, r);
                            let got = add_increment(w as i64, f.apply(value));
                            assert_eq!(got as i128, want, "w {w} m {m} s {s} value {value}");
                            checked += (inc.abs() > r) as u32;
                        }
                    }
                }
            }
        }
        assert!(
            checked > 1000,
            "the sweep reaches increments past the bound"
        );
    }

    #[test]
    fn eq4_by_hand() {
        let mut r = Readout::<3, 2> {
            weights: SMatrix::<f32, 2, 3>::zeros(),
            out: SVector::<f32, 2>::new(5.0, -1.0),
        };
        // eta * LR = 0.01 * 1, Cr = PosKnown for object 0, ACh = (30, 0, 60).
        let cr = correction::<2>(Reward::PosKnown, 0, 2);
        r.learn(&cr, 0.01, &[30.0, 0.0, 60.0]);
        // W(0, j) = 0.01 * 0.1 * ACh(j) = (0.03, 0, 0.06); W(1, j) = -(0.03, 0, 0.06).
        let expect = [[0.03f32, 0.0, 0.06], [-0.03, 0.0, -0.06]];
        for (k, row) in expect.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                assert!((r.weights[(k, j)] - e).abs() < 1e-7, "W({k},{j})");
            }
        }
        assert_eq!(r.out.as_slice(), &[0.0, 0.0], "OUT is reset by a reward");
    }

    #[test]
    fn eq8_adds_the_columns_of_the_neurons_that_fired() {
        let mut r = Readout::<3, 2> {
            weights: SMatrix::<f32, 2, 3>::new(1.0, 2.0, 3.0, 10.0, 20.0, 30.0),
            out: SVector::<f32, 2>::zeros(),
        };
        r.accumulate(&[0, 2]);
        assert_eq!(r.out.as_slice(), &[4.0, 40.0]);
        r.accumulate(&[1, 7]); // 7 is out of range and ignored
        assert_eq!(r.out.as_slice(), &[6.0, 60.0]);
    }

    #[test]
    fn weights_saturate() {
        let mut r = Readout::<1, 1> {
            weights: SMatrix::<f32, 1, 1>::new(bounds::READOUT),
            out: SVector::<f32, 1>::zeros(),
        };
        r.learn(&correction::<1>(Reward::AllNeg, 0, 1), 1.0, &[1e7]);
        assert_eq!(r.weights[(0, 0)], bounds::READOUT);
    }
}
