//! The ambiguity Omega of eq. 5-6.
//!
//! Omega = (100 / O_i) * max over n != i of O(n), capped at 100 (eq. 6), where i is the
//! correct index. Edge cases, as PAPER-NOTES defines them or as Sec. III.C's ranges force:
//! - O_i <= 0, or any value not finite: Omega = 100 (fully ambiguous);
//! - the largest other value is negative: Omega is floored at 0, so that LR stays in [0, 1]
//!   and CL in [0, 3] as Sec. III.C requires;
//! - a single object (no other value) or an index out of range: 0 and 100 respectively.

/// Omega's upper bound (eq. 6): fully ambiguous.
pub const OMEGA_MAX: f32 = 100.0;

/// Omega of `values` with respect to the correct index `correct`, in [0, 100].
pub fn omega(values: &[f32], correct: usize) -> f32 {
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

/// Index of the largest value (the first one on ties); None for an empty slice.
pub fn argmax(values: &[f32]) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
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
}
