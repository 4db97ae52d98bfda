//! The Q formats of the integer arithmetic, and their helpers: conversion from f32 (exact
//! from the bits, integer operations only), rounding shifts, saturation, scale factors.
//!
//! Every quantity of the fixed-point network ([`crate::FixedNetwork`]) has a scaled integer
//! format of its own, as SpiNNaker's Izhikevich implementations do (they use s16.15):
//!
//! | quantity | format | range | resolution |
//! |---|---|---|---|
//! | v, u (mV), input current I | i32 Q16.16 | +-32768 | 1.5e-5 |
//! | STO input (px/s) | i32 Q23.8 | +-`config::STO_MAX` (1e4; `bounds::INPUT` 1e6 in the blob) | 3.9e-3 |
//! | activation charge, Cu, CL | u32 Q24.8 | 0..`bounds::CHARGE` (1.6e7) | 3.9e-3 |
//! | W_o, OUT | i64 Q31.32 | W: +-`bounds::READOUT` (1e6); OUT: +-2^31 | 2.3e-10 |
//! | Omega | u32 Q16.16 | 0..100 | 1.5e-5 |
//! | LR | u64 Q0.32 | 0..1 | 2.3e-10 |
//! | eta * LR * Cr | mantissa (< 2^31) and binary exponent ([`Mag`]) | any | 31 significant bits |
//! | recurrent / input scale | mantissa (< 2^30) and binary exponent ([`Scale`]), exact from the f32 | | 24 bits |
//! | STO summed since the last reward (`REACH_AMBIGUITY`) | i32 Q23.8, all halved when one leaves +-2^30 | ratios | 30 bits |
//!
//! Products are formed in i64 and shifted back, rounding to nearest (ties up); the
//! constants of the model are its f32 values (`crate::config`) in these formats. The
//! integer kernels sit beside their f32 twins in the layer files, with the suffix `_q`.

use crate::config::{bounds, V_PEAK};

/// Fraction bits of v, u and the current.
pub const V_FRAC: u32 = 16;
/// Fraction bits of the STO input.
pub const STO_FRAC: u32 = 8;
/// Fraction bits of the activation charge, Cu and CL.
pub const CHARGE_FRAC: u32 = 8;
/// Fraction bits of W_o and OUT.
pub const W_FRAC: u32 = 32;
/// Fraction bits of Omega.
pub const OMEGA_FRAC: u32 = 16;

/// 1 in Q0.32.
pub(crate) const ONE_Q32: u64 = 1 << 32;

// The bounds of `config::bounds` in their formats (exact: the bounds are integers).
pub(crate) const V_PEAK_Q: i32 = (V_PEAK as i32) << V_FRAC;
pub(crate) const V_FLOOR_Q: i32 = (bounds::V_FLOOR as i32) << V_FRAC;
pub(crate) const U_Q: i32 = (bounds::U as i32) << V_FRAC;
pub(crate) const CURRENT_Q: i32 = (bounds::CURRENT as i32) << V_FRAC;
pub(crate) const INPUT_Q: i32 = (bounds::INPUT as i32) << STO_FRAC;
/// `config::STO_MAX` in Q23.8: the step saturates STO here.
pub(crate) const STO_MAX_Q: i64 = (crate::config::STO_MAX as i64) << STO_FRAC;
const _: () = assert!(STO_MAX_Q <= INPUT_Q as i64);
pub(crate) const CHARGE_Q: u32 = (bounds::CHARGE as u32) << CHARGE_FRAC;
pub(crate) const READOUT_Q: i64 = (bounds::READOUT as i64) << W_FRAC;

const _: () = assert!(
    bounds::CHARGE * 256.0 < 4.294_967e9,
    "charge must fit u32 Q24.8"
);
const _: () = assert!(
    bounds::CURRENT * 65536.0 < 2.147e9,
    "current must fit i32 Q16.16"
);
const _: () = assert!(bounds::INPUT * 256.0 < 2.147e9, "STO must fit i32 Q23.8");
const _: () = assert!(
    (CHARGE_Q as u128) * (ONE_Q32 as u128) + (1 << 31) < u64::MAX as u128,
    "charge times a decay factor of at most 1 fits u64"
);

/// round(x * 2^32), at compile time.
pub(crate) const fn q32(x: f32) -> i64 {
    let y = x as f64 * 4_294_967_296.0;
    if y >= 0.0 {
        (y + 0.5) as i64
    } else {
        (y - 0.5) as i64
    }
}

/// Shifts a signed value right by `s`, rounding to nearest (ties away from zero); any `s`
/// and any `x`: the rounding term saturates at the ends of i64 (reached only from a
/// saturated product, e.g. of a state corrupted in RAM), where the exact sum would overflow.
#[inline]
pub(crate) fn shr_round(x: i64, s: u32) -> i64 {
    if s == 0 {
        return x;
    }
    if s >= 63 {
        return 0;
    }
    let half = 1i64 << (s - 1);
    if x >= 0 {
        x.saturating_add(half) >> s
    } else {
        -(half.saturating_sub(x) >> s)
    }
}

/// x saturated to the range of i32.
#[inline]
pub(crate) fn sat_i32(x: i64) -> i32 {
    x.clamp(i32::MIN as i64, i32::MAX as i64) as i32
}

/// An f32 read exactly from its bits: value = mantissa * 2^exp2 (mantissa signed, |m| < 2^24).
/// None for NaN and infinities. Integer operations only.
#[inline]
fn decompose(x: f32) -> Option<(i64, i32)> {
    let bits = x.to_bits();
    let exp = ((bits >> 23) & 0xff) as i32;
    if exp == 0xff {
        return None;
    }
    let mut m = (bits & 0x7f_ffff) as i64;
    let e = if exp == 0 {
        -149
    } else {
        m |= 1 << 23;
        exp - 150
    };
    Some((if bits >> 31 != 0 { -m } else { m }, e))
}

/// round(x * 2^frac), saturated to +-limit; None for NaN and infinities. Integer only.
#[inline]
pub(crate) fn to_fixed(x: f32, frac: u32, limit: i64) -> Option<i64> {
    let (m, e) = decompose(x)?;
    let s = e + frac as i32;
    let v = if s >= 0 {
        if s > 40 {
            if m == 0 {
                0
            } else {
                m.signum() * limit
            }
        } else {
            m << s
        }
    } else {
        shr_round(m, (-s) as u32)
    };
    Some(v.clamp(-limit, limit))
}

/// A scale factor, value = m * 2^-shift, m signed with |m| < 2^31. `shift` is a u64 so
/// that the struct has no padding: every byte of a state that holds one is initialised,
/// and `alsm_t::as_bytes` may read them all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub(crate) struct Scale {
    pub(crate) m: i64,
    pub(crate) shift: u64,
}

const _: () = assert!(core::mem::size_of::<Scale>() == 16, "Scale has no padding");

impl Scale {
    /// The factor 0.
    pub(crate) const ZERO: Scale = Scale { m: 0, shift: 0 };

    /// x * 2^frac as m * 2^-shift, exact from the f32's bits. A factor too large for a
    /// non-negative shift saturates (m = +-2^30, shift 0): the results it scales are clamped.
    pub(crate) fn of(x: f32, frac: u32) -> Scale {
        let Some((m, e)) = decompose(x) else {
            return Scale { m: 0, shift: 0 };
        };
        // m has at most 24 bits; make it 30 bits.
        let m = m << 6;
        let s = -(e - 6 + frac as i32);
        if s < 0 {
            Scale {
                m: m.signum() << 30,
                shift: 0,
            }
        } else {
            Scale { m, shift: s as u64 }
        }
    }

    /// x * value, rounded to nearest.
    #[inline]
    pub(crate) fn apply(self, x: i64) -> i64 {
        shr_round(x.saturating_mul(self.m), self.shift as u32)
    }
}

/// A positive magnitude with a binary exponent: value = m * 2^-e, m < 2^31.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Mag {
    pub(crate) m: u64,
    pub(crate) e: i32,
}

impl Mag {
    pub(crate) fn norm(mut m: u64, mut e: i32) -> Mag {
        while m >= 1 << 31 {
            m >>= 1;
            e -= 1;
        }
        Mag { m, e }
    }
    pub(crate) fn mul(self, o: Mag) -> Mag {
        Mag::norm(self.m * o.m, self.e + o.e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shr_round_at_the_ends_of_i64_saturates_instead_of_overflowing() {
        assert_eq!(shr_round(5, 1), 3);
        assert_eq!(shr_round(-5, 1), -3);
        assert_eq!(shr_round(i64::MAX, 4), i64::MAX >> 4);
        assert_eq!(shr_round(i64::MIN, 4), -(i64::MAX >> 4));
        assert_eq!(shr_round(i64::MIN, 0), i64::MIN);
    }

    #[test]
    fn conversions_are_exact_or_rounded() {
        assert_eq!(to_fixed(1.5, 8, i64::MAX), Some(384));
        assert_eq!(to_fixed(-1.5, 8, i64::MAX), Some(-384));
        assert_eq!(to_fixed(1.0 / 1024.0, 8, i64::MAX), Some(0)); // 0.25 of an LSB
        assert_eq!(to_fixed(3.0 / 1024.0, 8, i64::MAX), Some(1)); // 0.75 of an LSB
        assert_eq!(to_fixed(1e9, 8, 1000), Some(1000));
        assert_eq!(to_fixed(f32::NAN, 8, 1000), None);
        assert_eq!(to_fixed(f32::NEG_INFINITY, 8, 1000), None);
        let s = Scale::of(0.75, 16);
        assert_eq!(s.apply(4), 3 << 16);
        let s = Scale::of(-2.0e-4, 16);
        assert_eq!(s.apply(10_000), -(2 << 16));
    }
}
