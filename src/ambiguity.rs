//! The ambiguity Omega of eq. 5-6.
//!
//! Omega = (100 / O_i) * max over n != i of O(n), capped at 100 (eq. 6), where i is the
//! correct index. Edge cases, as docs/paper-notes.md defines them or as Sec. III.C's ranges
//! force:
//! - O_i <= 0, or any value not finite: Omega = 100 (fully ambiguous);
//! - the largest other value is negative: Omega is floored at 0, so that LR stays in [0, 1]
//!   and CL in [0, 3] as Sec. III.C requires;
//! - a single object (no other value) or an index out of range: 0 and 100 respectively.
//!
//! The integer twin (`omega_q16`) takes values of any fixed-point format (they only enter
//! as ratios) and gives Omega in Q16.16.

use crate::q::OMEGA_FRAC;

/// Omega's upper bound (eq. 6): fully ambiguous.
pub const OMEGA_MAX: f32 = 100.0;
/// [`OMEGA_MAX`] in Q16.16.
pub(crate) const OMEGA_MAX_Q: u32 = (OMEGA_MAX as u32) << OMEGA_FRAC;

/// Omega of `values` with respect to the correct index `correct`, in [0, 100].
pub(crate) fn omega(values: &[f32], correct: usize) -> f32 {
    let Some(&o_i) = values.get(correct) else {
        return OMEGA_MAX;
    };
    if !o_i.is_finite() || o_i <= 0.0 {
        return OMEGA_MAX;
    }
    let mut max_other = f32::NEG_INFINITY;
    for (n, &o) in values.iter().enumerate() {
        if !o.is_finite() {
            return OMEGA_MAX;
        }
        if n != correct && o > max_other {
            max_other = o;
        }
    }
    if max_other == f32::NEG_INFINITY {
        return 0.0; // one object: nothing to confuse it with
    }
    let w = (100.0 / o_i) * max_other;
    if w.is_nan() {
        return OMEGA_MAX;
    }
    w.clamp(0.0, OMEGA_MAX)
}

/// Omega (eq. 5-6) of fixed-point values, in Q16.16, with the edge cases of
/// `ambiguity::omega` (O_i <= 0: 100; no other value: 0; others <= 0: 0; capped at 100).
/// No multiply or division wider than 32 bits (the step computes it): both values are
/// halved together until they fit 31 bits, the ratio is taken to 24 bits by shift and
/// subtract, and 100 times it (< 1.7e9) fits u32.
pub(crate) fn omega_q16<T: Copy + Into<i64>>(values: &[T], correct: usize) -> u32 {
    let Some(o_i) = values.get(correct).map(|&o| o.into()) else {
        return OMEGA_MAX_Q;
    };
    if o_i <= 0 {
        return OMEGA_MAX_Q;
    }
    let mut max_other: Option<i64> = None;
    for (n, &o) in values.iter().enumerate() {
        let o = o.into();
        if n != correct && max_other.is_none_or(|m| o > m) {
            max_other = Some(o);
        }
    }
    let Some(max_other) = max_other else {
        return 0;
    };
    if max_other <= 0 {
        return 0;
    }
    if max_other >= o_i {
        return OMEGA_MAX_Q;
    }
    // 0 < max_other < o_i: Omega = 100 * max_other / o_i < 100.
    let (mut a, mut b) = (max_other as u64, o_i as u64);
    while b >= 1 << 31 {
        a >>= 1;
        b >>= 1;
    }
    let (a, b) = (a as u32, b as u32);
    // floor(a 2^24 / b), a <= b < 2^31: the remainder stays below b, so doubling it fits.
    let (mut rem, mut ratio) = (a, 0u32);
    for _ in 0..24 {
        rem <<= 1;
        ratio <<= 1;
        if rem >= b {
            rem -= b;
            ratio |= 1;
        }
    }
    (ratio * 100 + (1 << 7)) >> 8
}

/// Index of the largest value (the first one on ties); None for an empty slice.
pub(crate) fn argmax(values: &[f32]) -> Option<usize> {
    first_max(values)
}

/// [`argmax`] of values of either arithmetic (f32, or fixed point for the integer twin).
pub(crate) fn first_max<T: PartialOrd + Copy>(values: &[T]) -> Option<usize> {
    let mut best: Option<(usize, T)> = None;
    for (i, &v) in values.iter().enumerate() {
        match best {
            Some((_, b)) if v <= b => {}
            _ => best = Some((i, v)),
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::q::to_fixed;

    #[test]
    fn eq5_by_hand() {
        // O = (2, 1, 0.5), i = 0: 100/2 * 1 = 50.
        assert_eq!(omega(&[2.0, 1.0, 0.5], 0), 50.0);
        // i = 1: 100/1 * 2 = 200, capped at 100 (eq. 6).
        assert_eq!(omega(&[2.0, 1.0, 0.5], 1), 100.0);
        // i = 2 of (1, 4, 8): 100/8 * 4 = 50.
        assert_eq!(omega(&[1.0, 4.0, 8.0], 2), 50.0);
    }

    #[test]
    fn edge_cases() {
        assert_eq!(omega(&[0.0, 1.0], 0), 100.0, "O_i = 0");
        assert_eq!(omega(&[-1.0, -2.0], 0), 100.0, "O_i < 0");
        assert_eq!(omega(&[f32::NAN, 1.0], 0), 100.0, "O_i NaN");
        assert_eq!(omega(&[1.0, f32::INFINITY], 0), 100.0, "other infinite");
        assert_eq!(omega(&[1.0, -3.0], 0), 0.0, "others negative: floored at 0");
        assert_eq!(omega(&[5.0], 0), 0.0, "one object");
        assert_eq!(omega(&[1.0, 2.0], 2), 100.0, "index out of range");
        assert_eq!(omega(&[1e-30, 1e30], 0), 100.0, "overflow to inf is capped");
    }

    #[test]
    fn argmax_takes_the_first_on_ties() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0]), Some(1));
        assert_eq!(argmax(&[0.0, 0.0]), Some(0));
        assert_eq!(argmax(&[-5.0, -1.0]), Some(1));
        assert_eq!(argmax(&[]), None);
    }

    #[test]
    fn omega_matches_the_f32_omega() {
        let cases: [&[f32]; 6] = [
            &[2.0, 1.0, 0.5],
            &[1.0, 4.0, 8.0],
            &[0.0, 1.0],
            &[-1.0, -2.0],
            &[1.0, -3.0],
            &[5.0],
        ];
        for v in cases {
            let q: heapless::Vec<i64, 4> = v
                .iter()
                .map(|&x| to_fixed(x, 32, i64::MAX).unwrap())
                .collect();
            for i in 0..v.len() {
                let f = omega(v, i);
                let x = omega_q16(&q, i) as f32 / 65536.0;
                assert!((f - x).abs() < 1e-4, "{v:?} {i}: {f} vs {x}");
            }
        }
    }
}
