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
//! | \|v + 62.5\| and 0.2 of it, in the quadratic of the neuron update | u32 Q.9, Q.11 | 512, 102.4 (one 32-bit product below 128 and 25.6) | 2.0e-3, 4.9e-4 |
//! | the step's coefficients: a, b, 0.2, the recurrent and input scales, 0.001 CL | 16-bit mantissa and shift ([`Coef`]), from the f32 | any | 16 significant bits (relative 7.6e-6) |
//! | STO summed since the last reward (`REACH_AMBIGUITY`) | i32 Q23.8, all halved when one leaves +-2^30 | ratios | 30 bits |
//!
//! # Products in 32 bits
//!
//! The step is written for cores whose only multiply is 32 x 32 -> 32 bits (Cortex-M0's
//! `MULS`; an i64 product there is a call to a 37-instruction routine). Every product of the
//! step is therefore one of a 32-bit value by a 16-bit factor, formed from two 16 x 16-bit
//! products that each fit 32 bits ([`mul16`]): a state value keeps its 32 bits and a
//! coefficient keeps 16 significant bits, about what the f32 model resolves of its own
//! coefficients' effect (f32 keeps 24, but the 16-bit error of, say, a = 0.02 changes u's
//! step by 1.5e-7 mV at rest, far below v's 1.5e-5 mV resolution). The quadratic of the
//! neuron update is the exception: it is formed in 16-bit precision (`neuron::quadratic`:
//! |v + 62.5| in Q.9 and 0.2 of it in Q.11, so that 0.2 |v + 62.5| and its square are one
//! 16 x 16-bit product each, not five); its error, about 2^-10 of 0.2 |v + 62.5| mV/ms, is
//! what the fixed-point network gives up against f32 for the speed. The few wide products
//! (OUT under `LEAKY_OUTPUT`, 64-bit) are built from 16 x 16-bit products as well
//! ([`mul_q32_u64`]); the reward's eq. 4 keeps 64-bit weights (it is not the step), with its
//! products of a charge by a rate from 16-bit parts where the core has no long multiply
//! ([`mul_wide`]). Each kernel's doc states its operands' ranges and why each product fits,
//! and const assertions check the bounds the headroom rests on.
//!
//! Products are shifted back rounding to nearest (ties up, or away from zero where said);
//! the constants of the model are its f32 values (`crate::config`) in these formats. The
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
/// `config::STO_MAX` in Q23.8: the step saturates STO here (below 2^22).
pub(crate) const STO_MAX_Q: i32 = (crate::config::STO_MAX as i32) << STO_FRAC;
const _: () = assert!(STO_MAX_Q <= INPUT_Q && STO_MAX_Q < 1 << 22);
pub(crate) const CHARGE_Q: u32 = (bounds::CHARGE as u32) << CHARGE_FRAC;
pub(crate) const READOUT_Q: i64 = (bounds::READOUT as i64) << W_FRAC;
/// `invariant::LEAK_MAX` in Q24.8.
pub(crate) const LEAK_MAX_Q: u32 = (crate::invariant::LEAK_MAX as u32) << CHARGE_FRAC;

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
        if s > 39 {
            // |m| < 2^24: m << s fits i64 up to s = 39.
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

/// [`to_fixed`] in 32-bit operations only, for a limit below 2^31 (the step's STO): the
/// same value for every input.
#[inline]
pub(crate) fn to_fixed32(x: f32, frac: u32, limit: i32) -> Option<i32> {
    let (m, e) = decompose(x)?;
    let (negative, m) = (m < 0, m.unsigned_abs() as u32); // |m| < 2^24
    let s = e + frac as i32;
    let v = if m == 0 {
        0
    } else if s >= 0 {
        // m << s, saturated: m < 2^24, so a shift of 7 or less fits.
        if s > 7 || m > limit as u32 >> s {
            limit as u32
        } else {
            m << s
        }
    } else if s < -24 {
        0 // below half a unit: |m| / 2^25 < 0.5
    } else {
        let k = (-s) as u32;
        (m + (1 << (k - 1))) >> k // ties away from zero, as `shr_round`
    };
    let v = v.min(limit as u32) as i32;
    Some(if negative { -v } else { v })
}

/// A scale factor of the reward (eta), value = m * 2^-shift, m signed with |m| < 2^31.
/// `shift` is a u64 so that the struct has no padding: every byte of a state that holds one
/// is initialised, and `alsm_t::as_bytes` may read them all.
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

/// x * m as floor(x * m / 2^16) and the 16 bits below it, for any x and m < 2^16: one long
/// multiply where the core has one ([`LONG_MULTIPLY`]), [`mul16_parts`] elsewhere. Both are
/// exact (x m = p 2^16 + r), so the two give the same bits.
#[inline(always)]
pub(crate) fn mul16(x: i32, m: u32) -> (i32, u32) {
    debug_assert!(m < 1 << 16);
    if LONG_MULTIPLY {
        let p = x as i64 * m as i64;
        ((p >> 16) as i32, p as u32 & 0xffff)
    } else {
        mul16_parts(x, m)
    }
}

/// [`mul16`] from two 16 x 16-bit products: with x = xh 2^16 + xl (xh = x >> 16 in
/// [-2^15, 2^15), xl < 2^16), |xh m| < 2^31 and xl m < 2^32, and their sum xh m + (xl m >> 16)
/// lies within i32 (|x m / 2^16| < 2^31).
#[inline(always)]
fn mul16_parts(x: i32, m: u32) -> (i32, u32) {
    let hi = (x >> 16) * m as i32;
    let lo = (x as u32 & 0xffff) * m;
    (hi + (lo >> 16) as i32, lo & 0xffff)
}

/// round(x m / 2^16) (ties up) for any x and m < 2^16: [`mul16`]'s floor plus the top bit
/// of its remainder. From the 16-bit parts it rounds the low product itself, as
/// floor((floor(xl m / 2^15) + 1) / 2): three operations on it where the bit's extraction
/// takes four (the same value: halving n + 1 and halving n + f + 1, 0 <= f < 1, floor alike).
#[inline(always)]
pub(crate) fn mul16_round(x: i32, m: u32) -> i32 {
    debug_assert!(m < 1 << 16);
    if LONG_MULTIPLY {
        let (p, r) = mul16(x, m);
        p + (r >> 15) as i32
    } else {
        mul16_round_parts(x, m)
    }
}

/// [`mul16_round`] from two 16 x 16-bit products (see [`mul16_parts`]).
#[inline(always)]
fn mul16_round_parts(x: i32, m: u32) -> i32 {
    let hi = (x >> 16) * m as i32;
    let lo = (x as u32 & 0xffff) * m;
    hi + (((lo >> 15) + 1) >> 1) as i32
}

/// [`mul16`] for an unsigned x: floor(x m / 2^16) (< 2^32) and the 16 bits below it.
#[inline(always)]
pub(crate) fn mul16_u(x: u32, m: u32) -> (u32, u32) {
    debug_assert!(m < 1 << 16);
    let hi = (x >> 16) * m;
    let lo = (x & 0xffff) * m;
    (hi + (lo >> 16), lo & 0xffff)
}

/// round(p / 2^k) (ties up) for 1 <= k <= 31, without the overflow of p + 2^(k-1): the
/// bit below the cut decides.
#[inline(always)]
pub(crate) fn round_shr(p: i32, k: u32) -> i32 {
    (p >> k) + ((p >> (k - 1)) & 1)
}

/// [`round_shr`] for an unsigned value.
#[inline(always)]
pub(crate) fn round_shr_u(p: u32, k: u32) -> u32 {
    (p >> k) + ((p >> (k - 1)) & 1)
}

/// round(x m / 2^s) (ties up) for a factor m 2^-s with m < 2^16 and 17 <= s <= 47: exact,
/// as from the 48-bit product (see [`mul16`]). For the model's constant coefficients.
/// For s <= 32 the half is added before the shift, one operation less than [`round_shr`]
/// and the same value (floor((p + 2^(k-1)) / 2^k) = floor(p / 2^k) + bit k-1 of p): it
/// cannot overflow, since p = floor(x m / 2^16) <= (2^31 - 1)(1 - 2^-16) < 2^31 - 2^15.
#[inline(always)]
pub(crate) fn mul_shr(x: i32, m: u32, s: u32) -> i32 {
    let p = mul16(x, m).0;
    let k = s - 16;
    if k <= 16 {
        (p + (1 << (k - 1))) >> k
    } else {
        round_shr(p, k)
    }
}

/// round(x k / 2^32) (ties up) for any x < 2^64 and k < 2^32, from eight 16 x 16-bit
/// products (no 64-bit multiply): the 96-bit product's columns are summed in u64, each
/// below 2^64 since the result is below x.
pub(crate) fn mul_q32_u64(x: u64, k: u32) -> u64 {
    let limb = |i: u32| (x >> (16 * i)) as u32 & 0xffff;
    let (k0, k1) = (k & 0xffff, k >> 16);
    let (x0, x1, x2, x3) = (limb(0), limb(1), limb(2), limb(3));
    let p = |a: u32, b: u32| (a * b) as u64;
    let low = p(x0, k0) + ((p(x0, k1) + p(x1, k0)) << 16);
    let high = p(x1, k1) + p(x2, k0) + ((p(x2, k1) + p(x3, k0)) << 16) + (p(x3, k1) << 32);
    high + (low >> 32) + ((low >> 31) & 1)
}

/// Whether the target multiplies 32 x 32 -> 64 bits in one instruction. Not the Arm cores
/// without compare-and-swap, ARMv6-M (Cortex-M0, M0+, M1) and older Thumb cores, where a u64
/// product is a call to a 64 x 64-bit routine of some 40 instructions: the lack of the
/// atomics is the only property of theirs that stable Rust can test. A core misjudged either
/// way (ARMv8-M Baseline has the atomics and not the multiply) is slower, never different.
pub(crate) const LONG_MULTIPLY: bool =
    !cfg!(all(target_arch = "arm", not(target_has_atomic = "32")));

/// x m for x <= 2^32 and m < 2^31 (the product is below 2^63), exact: one multiply where the
/// core has a long one ([`LONG_MULTIPLY`]), [`mul_wide_16`] elsewhere. For eq. 4's products
/// of a charge by a rate.
#[inline(always)]
pub(crate) fn mul_wide(x: u64, m: u32) -> u64 {
    if LONG_MULTIPLY {
        x * m as u64
    } else {
        mul_wide_16(x, m)
    }
}

/// [`mul_wide`] from four 16 x 16-bit products: with x = x1 2^16 + x0 (x1 <= 2^16) and
/// m = m1 2^16 + m0 (m1 < 2^15), every partial product is below 2^32. Exact.
#[inline(always)]
fn mul_wide_16(x: u64, m: u32) -> u64 {
    debug_assert!(x <= 1 << 32 && m < 1 << 31);
    let (x1, x0) = ((x >> 16) as u32, x as u32 & 0xffff);
    let (m1, m0) = (m >> 16, m & 0xffff);
    let mid = (x1 * m0) as u64 + (x0 * m1) as u64;
    (((x1 * m1) as u64) << 32) + (mid << 16) + (x0 * m0) as u64
}

/// x >> s for s < 64, from 32-bit shifts: a shift by an amount known only at run time is
/// otherwise a call to a 64-bit shift routine on a 32-bit core without one.
#[inline(always)]
pub(crate) fn shr_u64(x: u64, s: u32) -> u64 {
    debug_assert!(s < 64);
    let (hi, lo) = ((x >> 32) as u32, x as u32);
    if s >= 32 {
        (hi >> (s - 32)) as u64
    } else if s == 0 {
        x
    } else {
        ((hi >> s) as u64) << 32 | (lo >> s | hi << (32 - s)) as u64
    }
}

/// round(a b / 2^32) (ties up) for a, b < 2^32, from four 16 x 16-bit products: exact.
pub(crate) fn mul_hi(a: u32, b: u32) -> u32 {
    let (a1, a0, b1, b0) = (a >> 16, a & 0xffff, b >> 16, b & 0xffff);
    let mid = (a1 * b0) as u64 + (a0 * b1) as u64 + ((a0 * b0) >> 16) as u64;
    a1 * b1 + ((mid + (1 << 15)) >> 16) as u32
}

/// A factor of the step with 16 significant bits: value = (-1 if `negative`) m 2^-shift,
/// m < 2^16. Applied to a 32-bit value with two 16 x 16-bit products ([`mul16`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Coef {
    pub(crate) m: u32,
    pub(crate) shift: u32,
    pub(crate) negative: bool,
}

/// The mantissa and shift of x > 0 with m in [2^15, 2^16), m = round(x 2^shift), at
/// compile time (for the model's constants).
pub(crate) const fn coef(x: f32) -> (u32, u32) {
    let mut s = 0;
    let mut y = x as f64;
    while y < 32768.0 {
        y *= 2.0;
        s += 1;
    }
    (((y + 0.5) as u32), s)
}

impl Coef {
    /// The factor 0.
    pub(crate) const ZERO: Coef = Coef {
        m: 0,
        shift: 0,
        negative: false,
    };

    /// x * 2^frac with 16 significant bits (rounded), read from the f32's bits with integer
    /// operations only; 0 for NaN and the infinities. A factor too large for a shift >= 0
    /// saturates (m = 2^16 - 1, shift 0): the results it scales are clamped.
    pub(crate) fn of(x: f32, frac: u32) -> Coef {
        let Some((m, e)) = decompose(x) else {
            return Coef::ZERO;
        };
        let negative = m < 0;
        let mut m = m.unsigned_abs();
        if m == 0 {
            return Coef::ZERO;
        }
        // Normalise to 24 bits (subnormals), then round to 16.
        let mut e = e;
        while m < 1 << 23 {
            m <<= 1;
            e -= 1;
        }
        let mut m16 = ((m + (1 << 7)) >> 8) as u32;
        let mut e = e + 8;
        if m16 >= 1 << 16 {
            m16 >>= 1;
            e += 1;
        }
        let shift = -(e + frac as i32);
        if shift < 0 {
            return Coef {
                m: 0xffff,
                shift: 0,
                negative,
            };
        }
        Coef {
            m: m16,
            shift: shift as u32,
            negative,
        }
    }

    /// round(x * value) (ties up in magnitude, the sign applied after), saturated to i32.
    /// A shift below 16 (a factor of 1 or more in this format) takes the wider branch.
    #[inline]
    pub(crate) fn apply(self, x: i32) -> i32 {
        if self.widens() {
            return self.apply_widening(x);
        }
        let (p, r) = mul16(x, self.m);
        let y = match self.shift {
            17..=47 => round_shr(p, self.shift - 16),
            16 => p + (r >> 15) as i32,
            _ => 0,
        };
        self.signed(y)
    }

    /// Whether this is a factor of 1 or more (a shift below 16): [`Self::apply_widening`].
    pub(crate) fn widens(self) -> bool {
        self.shift <= 15
    }

    /// [`Self::apply`] of a factor that [`Self::widens`], without the test of its shift (for
    /// a loop that has tested it once).
    #[inline(always)]
    pub(crate) fn apply_widening(self, x: i32) -> i32 {
        debug_assert!(self.widens());
        let (p, r) = mul16(x, self.m);
        self.signed(widen(p, r, self.shift))
    }

    /// [`Self::apply`] out of line, for a kind of factor a loop does not expect.
    #[cold]
    #[inline(never)]
    pub(crate) fn apply_cold(self, x: i32) -> i32 {
        self.apply(x)
    }

    #[inline(always)]
    fn signed(self, y: i32) -> i32 {
        if self.negative {
            y.saturating_neg()
        } else {
            y
        }
    }
}

/// (p 2^16 + r) / 2^s for s < 16, rounded and saturated to i32: the case of a factor of 1
/// or more (see [`Coef::apply`]; the recurrent and input scales are such factors).
#[inline(always)]
fn widen(p: i32, r: u32, s: u32) -> i32 {
    let l = 16 - s;
    if p > i32::MAX >> l || p < i32::MIN >> l {
        return if p < 0 { i32::MIN } else { i32::MAX };
    }
    let low = if s == 0 { r } else { (r + (1 << (s - 1))) >> s };
    (p << l).saturating_add(low as i32)
}

/// A few edge values and `n` more spread over the whole range of 32 bits (xorshift), for
/// the tests of integer kernels against their wide reference.
#[cfg(test)]
pub(crate) fn spread(n: usize) -> impl Iterator<Item = u32> {
    let edges = [0, 1, 0xffff, 0x1_0000, i32::MAX as u32, 1 << 31, u32::MAX];
    edges
        .into_iter()
        .chain(xorshift(0x9e37_79b9).take(n).map(|x| x >> (x % 31)))
}

/// Marsaglia's 32-bit xorshift from `seed` (not 0): uniform bit patterns for the tests.
#[cfg(test)]
pub(crate) fn xorshift(mut x: u32) -> impl Iterator<Item = u32> {
    core::iter::repeat_with(move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    })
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
        // The 32-bit conversion gives the same values.
        for x in spread(4000) {
            for f in [
                f32::from_bits(x),
                f32::from_bits(x) * 1e-30,
                (x % 20_000) as f32 - 1e4,
            ] {
                let want = to_fixed(f, 8, STO_MAX_Q as i64).map(|v| v as i32);
                assert_eq!(to_fixed32(f, 8, STO_MAX_Q), want, "{f}");
            }
        }
        assert_eq!(to_fixed32(3.0 / 1024.0, 8, 1000), Some(1));
        assert_eq!(to_fixed32(-1e9, 8, 1000), Some(-1000));
        let s = Coef::of(0.75, 16);
        assert_eq!(s.apply(4), 3 << 16);
        let s = Coef::of(-2.0e-4, 16);
        assert_eq!(s.apply(10_000), -(2 << 16));
        // A factor of 1 or more (shift below 16), and one that saturates.
        let big = Coef::of(6.5 / 65536.0, 16);
        assert_eq!(big.shift, 13);
        assert_eq!(big.apply(4), 26);
        assert_eq!(big.apply(3), 20, "19.5, ties up");
        assert_eq!(big.apply(1 << 30), i32::MAX);
        assert_eq!(big.apply(-(1 << 30)), i32::MIN);
        assert_eq!(
            Coef::of(1e30, 16).apply(-5),
            -5 * 0xffff,
            "saturated factor"
        );
        assert_eq!(Coef::of(f32::NAN, 16), Coef::ZERO);
        assert_eq!(coef(0.2), (52429, 18));
    }

    /// round(x m / 2^s), ties up, from the exact 64-bit product: the reference.
    fn reference(x: i64, m: i64, s: u32) -> i64 {
        (x * m + (1 << (s - 1))) >> s
    }

    #[test]
    #[cfg_attr(miri, ignore)] // thousands of products per format: minutes interpreted
    fn products_from_16_bit_parts_are_the_exact_ones() {
        for x in spread(4000) {
            let m = x.rotate_left(7) & 0xffff;
            // Both forms, whichever of them this core's mul16 takes.
            for (p, r) in [mul16(x as i32, m), mul16_parts(x as i32, m)] {
                assert_eq!(
                    p as i64 * 65536 + r as i64,
                    x as i32 as i64 * m as i64,
                    "{x} {m}"
                );
            }
            for rounded in [mul16_round(x as i32, m), mul16_round_parts(x as i32, m)] {
                let want = reference(x as i32 as i64, m as i64, 16);
                assert_eq!(rounded as i64, want, "{x} {m}");
            }
            let (p, r) = mul16_u(x, m);
            assert_eq!(p as u64 * 65536 + r as u64, x as u64 * m as u64, "{x} {m}");
            for s in [17, 18, 21, 29, 32, 33, 40, 47] {
                assert_eq!(
                    mul_shr(x as i32, m, s) as i64,
                    reference(x as i32 as i64, m as i64, s),
                    "{x} {m} {s}"
                );
            }
            for s in [0, 13, 16, 20] {
                let c = Coef {
                    m,
                    shift: s,
                    negative: false,
                };
                let want = if s == 0 {
                    x as i32 as i64 * m as i64
                } else {
                    reference(x as i32 as i64, m as i64, s)
                };
                let want = want.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
                assert_eq!(c.apply(x as i32), want, "{x} {m} {s}");
                assert_eq!(c.apply_cold(x as i32), want, "{x} {m} {s}");
                assert_eq!(c.widens(), s < 16);
                if c.widens() {
                    assert_eq!(c.apply_widening(x as i32), want, "{x} {m} {s}");
                }
                let negated = Coef {
                    negative: true,
                    ..c
                };
                if negated.widens() {
                    let want = negated.apply(x as i32);
                    assert_eq!(negated.apply_widening(x as i32), want, "{x} {m} {s}");
                }
            }
            let k = x.rotate_left(11);
            let want = (x as u64 * k as u64 + (1 << 31)) >> 32;
            assert_eq!(mul_hi(x, k) as u64, want, "{x} {k}");
            let wide = ((x as u64) << 32 | k as u64).rotate_left(x % 64);
            let want = (wide as u128 * k as u128 + (1 << 31)) >> 32;
            assert_eq!(mul_q32_u64(wide, k) as u128, want, "{wide} {k}");
            let (charge, rate) = ((wide >> (x % 33)).min(1 << 32), k >> 1);
            // Both forms, whichever this target takes.
            let want = charge as u128 * rate as u128;
            assert_eq!(mul_wide_16(charge, rate) as u128, want, "{charge} {rate}");
            assert_eq!(mul_wide(charge, rate) as u128, want, "{charge} {rate}");
            assert_eq!(shr_u64(wide, x % 64), wide >> (x % 64), "{wide} {x}");
        }
    }
}
