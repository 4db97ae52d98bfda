//! Activation charge, eq. 1: ACh(t+1) = ACh(t) + Cu * spike - CL, floored at 0.
//!
//! The floor is Fig. 3's: the charge decays to zero and no lower. The leak is subtractive,
//! so a neuron that fires faster than 1000 * CL / Cu Hz gains charge without bound; the
//! charge therefore saturates at `bounds::CHARGE`, far above what a 3-minute run reaches.

use crate::config::bounds;

// The bound must sit far above the ~1e5 seen in 3-minute paper-faithful runs.
const _: () = assert!(bounds::CHARGE >= 100.0 * 1e5);

/// One neuron's charge update (eq. 1). `spiked` is 0 or 1.
#[inline]
pub fn update(charge: f32, spiked: f32, charge_unit: f32, leak: f32) -> f32 {
    (charge + charge_unit * spiked - leak).clamp(0.0, bounds::CHARGE)
}

/// Applies eq. 1 to every neuron; `spiked[i]` is 1.0 for the neurons that fired this step.
/// Returns the highest charge after the update.
///
/// The peak is kept in `LANES` running maxima, one per lane, combined at the end, so that
/// the compiler can vectorise the loop (one serial chain of maxima prevents it). Each
/// running maximum starts at +0.0 and takes a charge only when the charge is strictly
/// greater, so a NaN is never taken and a -0.0 never replaces +0.0: the result is the
/// largest charge (or +0.0) whatever the grouping, bit for bit the value of the serial
/// `peak = peak.max(c)` loop, on every target.
pub fn update_all(charges: &mut [f32], spiked: &[f32], charge_unit: f32, leak: f32) -> f32 {
    const LANES: usize = 8;
    let n = charges.len().min(spiked.len());
    let (charges, spiked) = (&mut charges[..n], &spiked[..n]);
    let (c_blocks, c_rest) = charges.as_chunks_mut::<LANES>();
    let (s_blocks, s_rest) = spiked.as_chunks::<LANES>();
    let mut lanes = [0.0f32; LANES];
    for (c, s) in c_blocks.iter_mut().zip(s_blocks) {
        for l in 0..LANES {
            c[l] = update(c[l], s[l], charge_unit, leak);
            lanes[l] = greater(c[l], lanes[l]);
        }
    }
    let mut peak = 0.0f32;
    for (c, &s) in c_rest.iter_mut().zip(s_rest) {
        *c = update(*c, s, charge_unit, leak);
        peak = greater(*c, peak);
    }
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
mod tests {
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
    fn saturates_far_above_a_three_minute_run() {
        assert_eq!(update(bounds::CHARGE, 1.0, 30.0, 0.0), bounds::CHARGE);
    }

    #[test]
    fn update_all_matches_update() {
        let mut c = [0.0, 5.0, 40.0];
        update_all(&mut c, &[1.0, 0.0, 1.0], 30.0, 2.0);
        assert_eq!(c, [28.0, 3.0, 68.0]);
    }
}
