//! The learning-rate (LR) and charge-leak (CL) settings of Table I.
//!
//! `t` is the number of learning steps taken so far and `tf` the final learning step, both
//! counted in simulation steps. Table I is implemented as printed:
//! R3/L3 = exp(-0.0001 (tf - t)) rises to 1 at t = tf, and R4/L4 = 1 - exp(-0.0001 (tf - t))
//! falls to 0 (Sec. IV.C's prose says R3 "started high"; docs/paper-notes.md takes the
//! table). Past tf, `tf - t` is held at 0 so that LR stays in [0, 1] as Sec. III.C requires.
//!
//! The ambiguity-driven settings follow the reading of Sec. III.C in docs/paper-notes.md (the
//! prose, not the swapped printed labels):
//! R5: LR = 1 - 0.01 Omega(IN), R6: LR = 0.01 Omega(OUT),
//! L5: CL = 0.03 Omega(IN),     L6: CL = 3 - 0.03 Omega(OUT).
//!
//! The integer twins ([`lr_q32`], [`cl_q8`]) give LR in Q0.32 and CL in Q24.8 from Omega in
//! Q16.16; their exponentials come from a table of exp(-0.0001 * 2^i) ([`EXP_BITS`]).

use crate::ambiguity::OMEGA_MAX_Q;
use crate::q::{coef, mul16_u, mul_hi, q32, round_shr_u, CHARGE_FRAC, OMEGA_FRAC, ONE_Q32};

/// Rate of the exponential schedules of R3, R4, L3 and L4 (Table I).
const SCHEDULE_RATE: f32 = 0.0001;

/// A Table I setting: the enum of its seven columns and the calls both kinds share (all
/// seven in order, from and to the column index, and which columns read the ambiguity).
macro_rules! table_setting {
    ($(#[$doc:meta])* $name:ident, [$($col:ident),+], adaptive: $a:ident | $b:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name {
            $($col),+
        }

        impl $name {
            const ALL: [$name; 7] = [$($name::$col),+];

            /// All seven, in Table I order.
            pub fn all() -> [$name; 7] {
                Self::ALL
            }

            /// The setting from its index 0..6 in Table I.
            pub fn from_index(i: u32) -> Option<Self> {
                Self::ALL.get(i as usize).copied()
            }

            pub fn index(self) -> u32 {
                self as u32
            }

            /// True for the settings that read the ambiguity.
            pub fn is_adaptive(self) -> bool {
                matches!(self, $name::$a | $name::$b)
            }
        }
    };
}

table_setting!(
    /// LR settings R0-R6 of Table I.
    LrSetting,
    [R0, R1, R2, R3, R4, R5, R6],
    adaptive: R5 | R6
);

table_setting!(
    /// CL settings L0-L6 of Table I.
    ClSetting,
    [L0, L1, L2, L3, L4, L5, L6],
    adaptive: L5 | L6
);

impl LrSetting {
    /// The variable learning rate LR at learning step `t`.
    pub fn value(self, t: u32, tf: u32, omega_in: f32, omega_out: f32) -> f32 {
        match self {
            LrSetting::R0 => 1.0,
            LrSetting::R1 => 0.02,
            LrSetting::R2 => 0.001,
            LrSetting::R3 => rising(t, tf),
            LrSetting::R4 => 1.0 - rising(t, tf),
            LrSetting::R5 => 1.0 - 0.01 * omega_in,
            LrSetting::R6 => 0.01 * omega_out,
        }
    }
}

impl ClSetting {
    /// The charge leak CL at learning step `t`.
    pub fn value(self, t: u32, tf: u32, omega_in: f32, omega_out: f32) -> f32 {
        match self {
            ClSetting::L0 => 0.0,
            ClSetting::L1 => 1.0,
            ClSetting::L2 => 3.0,
            ClSetting::L3 => rising(t, tf),
            ClSetting::L4 => 1.0 - rising(t, tf),
            ClSetting::L5 => 0.03 * omega_in,
            ClSetting::L6 => 3.0 - 0.03 * omega_out,
        }
    }
}

/// exp(-0.0001 (tf - t)), with tf - t held at 0 past the final step.
fn rising(t: u32, tf: u32) -> f32 {
    let remaining = tf.saturating_sub(t) as f32;
    libm::expf(-SCHEDULE_RATE * remaining)
}

// ---- The integer twins ----

/// `EXP_BITS[i]` = round(exp(-0.0001 * 2^i) * 2^32), saturated to u32::MAX: the factors of
/// [`exp_q32`], computed at compile time (see [`exp_neg`]).
pub(crate) const EXP_BITS: [u32; 32] = {
    let mut table = [0u32; 32];
    let mut i = 0;
    while i < 32 {
        let x = exp_neg(-0.0001 * (1u64 << i) as f64) * 4_294_967_296.0;
        // Round half away from zero (x >= 0), saturated: as `f64::round` and `min` would.
        table[i] = if x + 0.5 >= 4_294_967_295.0 {
            u32::MAX
        } else {
            (x + 0.5) as u32
        };
        i += 1;
    }
    table
};

/// exp(x) for x <= 0 in f64, as a `const fn` (the library's `exp` is not one): x = k ln 2 + r
/// with |r| <= ln 2 / 2 (ln 2 split in two parts, fdlibm's, so that k ln 2 is formed without
/// rounding), exp(r) from its Taylor series to the 27th power (the terms left out are below
/// 2^-100), then the exact scaling by 2^k. The result is within a few units in the last place of exp(x), far
/// finer than the 2^-32 of the table built from it (a test compares the table with the one
/// the earlier build script computed with the platform's `exp`).
const fn exp_neg(x: f64) -> f64 {
    const LN2_HI: f64 = 0.693_147_180_369_123_8; // ln 2, its last 21 mantissa bits zero
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10; // ln 2 - LN2_HI
    if x < -745.2 {
        return 0.0; // below the smallest subnormal
    }
    let k = (x / core::f64::consts::LN_2 - 0.5) as i64; // round to nearest (x <= 0)
    let r = (x - k as f64 * LN2_HI) - k as f64 * LN2_LO;
    // exp(r) = 1 + r (1 + r/2 (1 + r/3 (...))), by Horner from the last term.
    let mut sum = 1.0;
    let mut n = 27;
    while n > 0 {
        sum = 1.0 + sum * r / n as f64;
        n -= 1;
    }
    // * 2^k, k <= 0: halving is exact down to the subnormals (whose rounding is far below the
    // table's resolution).
    let mut k = k;
    while k < 0 {
        sum *= 0.5;
        k += 1;
    }
    sum
}

/// exp(-0.0001 k) in Q0.32 (the R3/L3 schedule), from the table of exp(-0.0001 * 2^i): one
/// product per set bit of k.
/// r in Q1.31 (at most 1: fits u32) takes each factor as round(r e / 2^32), formed from
/// 16 x 16-bit products (`q::mul_hi`, exact): the step computes it for L3 and L4.
/// Out of line: inlined into both schedules it adds about 340 bytes to a firmware image (the
/// M0's, optimised for size) for a call's few instructions a step.
#[inline(never)]
pub(crate) fn exp_q32(k: u32) -> u64 {
    let mut r: u32 = 1 << 31;
    for (i, &e) in EXP_BITS.iter().enumerate() {
        if k & (1 << i) != 0 {
            r = mul_hi(r, e);
        }
    }
    (r as u64) << 1
}

/// 0.03 / 2^8 with 16 significant bits: 0.03 Omega (Q16.16) in Q24.8, at most 3 << 8
/// for Omega <= 100.
const THREE_PERCENT: (u32, u32) = coef(0.03 / 256.0);

/// 0.01 * Omega in Q0.32: floor(Omega 2^16 / 100) = floor(Omega 2^14 / 25) for Omega in
/// Q16.16, as 2^14 a + floor(2^14 b / 25) with Omega = 25 a + b (b < 25). Each quotient by 25
/// is one 32 x 32-bit product ([`div25`]), where a 64-bit `/` would link the general 64-bit
/// division routine (about 1.3 KB with its 32-bit helper on a core without a divide
/// instruction) for one quotient a reward.
fn omega_percent_q32(omega: u32) -> u64 {
    const _: () = assert!(32 - OMEGA_FRAC == 16);
    let a = div25(omega);
    let b = omega - 25 * a;
    ((a as u64) << 14) + div25(b << 14) as u64
}

/// floor(x / 25) for every u32 x: x M / 2^35 with M = ceil(2^35 / 25) = 2^35 / 25 + 7 / 25,
/// whose excess 7 x / (25 2^35) stays below the 1 / 25 that the fraction of x / 25 leaves
/// for x < 2^35 / 7, beyond every u32.
fn div25(x: u32) -> u32 {
    ((x as u64 * 0x51eb_851f) >> 35) as u32
}

/// LR of Table I in Q0.32 (see `LrSetting::value`).
pub(crate) fn lr_q32(s: LrSetting, t: u32, tf: u32, omega_in: u32, omega_out: u32) -> u64 {
    match s {
        LrSetting::R0 => ONE_Q32,
        LrSetting::R1 => q32(0.02) as u64,
        LrSetting::R2 => q32(0.001) as u64,
        LrSetting::R3 => exp_q32(tf.saturating_sub(t)),
        LrSetting::R4 => ONE_Q32 - exp_q32(tf.saturating_sub(t)),
        LrSetting::R5 => ONE_Q32.saturating_sub(omega_percent_q32(omega_in)),
        LrSetting::R6 => omega_percent_q32(omega_out).min(ONE_Q32),
    }
}

/// CL of Table I in Q24.8 (see `ClSetting::value`).
/// The step computes it: no division, and 0.03 Omega as Omega (Q16.16, < 2^23) by the
/// 16-bit coefficient of 0.03 / 2^8 (two 16 x 16-bit products, `q::mul16_u`).
pub(crate) fn cl_q8(s: ClSetting, t: u32, tf: u32, omega_in: u32, omega_out: u32) -> u32 {
    let from_q32 = |x: u64| ((x + (1 << 23)) >> 24) as u32;
    let three_percent = |o: u32| {
        let o = o.min(OMEGA_MAX_Q);
        round_shr_u(mul16_u(o, THREE_PERCENT.0).0, THREE_PERCENT.1 - 16)
    };
    match s {
        ClSetting::L0 => 0,
        ClSetting::L1 => 1 << CHARGE_FRAC,
        ClSetting::L2 => 3 << CHARGE_FRAC,
        ClSetting::L3 => from_q32(exp_q32(tf.saturating_sub(t))),
        ClSetting::L4 => from_q32(ONE_Q32 - exp_q32(tf.saturating_sub(t))),
        ClSetting::L5 => three_percent(omega_in),
        ClSetting::L6 => (3 << CHARGE_FRAC) - three_percent(omega_out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() <= 1e-6 * b.abs().max(1.0)
    }

    #[test]
    fn omega_percent_is_the_64_bit_quotient() {
        let edges = [24, 25, 26, OMEGA_MAX_Q, OMEGA_MAX_Q + 1, u32::MAX - 1];
        for omega in edges
            .into_iter()
            .chain(0..5000)
            .chain(crate::q::spread(20_000))
        {
            assert_eq!(
                omega_percent_q32(omega),
                ((omega as u64) << 16) / 100,
                "{omega}"
            );
            assert_eq!(div25(omega), omega / 25, "{omega}");
        }
    }

    #[test]
    fn constant_settings_match_table_one() {
        for (t, oi, oo) in [(0, 0.0, 0.0), (5000, 40.0, 70.0)] {
            assert_eq!(LrSetting::R0.value(t, 100, oi, oo), 1.0);
            assert_eq!(LrSetting::R1.value(t, 100, oi, oo), 0.02);
            assert_eq!(LrSetting::R2.value(t, 100, oi, oo), 0.001);
            assert_eq!(ClSetting::L0.value(t, 100, oi, oo), 0.0);
            assert_eq!(ClSetting::L1.value(t, 100, oi, oo), 1.0);
            assert_eq!(ClSetting::L2.value(t, 100, oi, oo), 3.0);
        }
    }

    #[test]
    fn exponential_settings_at_chosen_steps() {
        // tf - t = 10,000 steps: exp(-1) = 0.367879.
        let tf = 180_000;
        let t = 170_000;
        assert!(close(LrSetting::R3.value(t, tf, 0.0, 0.0), 0.367_879_4));
        assert!(close(LrSetting::R4.value(t, tf, 0.0, 0.0), 0.632_120_6));
        assert!(close(ClSetting::L3.value(t, tf, 0.0, 0.0), 0.367_879_4));
        assert!(close(ClSetting::L4.value(t, tf, 0.0, 0.0), 0.632_120_6));
        // At t = tf, R3 = 1 and R4 = 0; past tf they hold there.
        assert_eq!(LrSetting::R3.value(tf, tf, 0.0, 0.0), 1.0);
        assert_eq!(LrSetting::R4.value(tf + 10, tf, 0.0, 0.0), 0.0);
        // At t = 0 with tf = 180,000: exp(-18) = 1.523e-8.
        assert!(close(LrSetting::R3.value(0, tf, 0.0, 0.0), 1.522_997_9e-8));
    }

    #[test]
    fn ambiguity_settings_follow_the_prose_reading() {
        // Omega(IN) = 40, Omega(OUT) = 70.
        assert!(close(LrSetting::R5.value(0, 1, 40.0, 70.0), 0.6));
        assert!(close(LrSetting::R6.value(0, 1, 40.0, 70.0), 0.7));
        assert!(close(ClSetting::L5.value(0, 1, 40.0, 70.0), 1.2));
        assert!(close(ClSetting::L6.value(0, 1, 40.0, 70.0), 0.9));
        // The ranges of Sec. III.C hold at the ends of Omega's range [0, 100].
        assert_eq!(LrSetting::R5.value(0, 1, 100.0, 0.0), 0.0);
        assert_eq!(LrSetting::R6.value(0, 1, 0.0, 100.0), 1.0);
        assert_eq!(ClSetting::L5.value(0, 1, 100.0, 0.0), 3.0);
        assert_eq!(ClSetting::L6.value(0, 1, 0.0, 100.0), 0.0);
    }

    #[test]
    fn indices_round_trip_and_reject_out_of_range() {
        for i in 0..7 {
            assert_eq!(LrSetting::from_index(i).map(LrSetting::index), Some(i));
            assert_eq!(ClSetting::from_index(i).map(ClSetting::index), Some(i));
        }
        assert_eq!(LrSetting::from_index(7), None);
        assert_eq!(ClSetting::from_index(u32::MAX), None);
        assert!(LrSetting::R5.is_adaptive() && !LrSetting::R4.is_adaptive());
        assert!(ClSetting::L6.is_adaptive() && !ClSetting::L0.is_adaptive());
    }

    #[test]
    fn the_exp_table_is_the_one_the_build_script_computed() {
        // The table the build script wrote (round(exp(-0.0001 * 2^i) * 2^32) with the
        // platform's f64 exp) before the core computed it itself.
        const BUILT: [u32; 32] = [
            4294537821, 4294108388, 4293249653, 4291532696, 4288100843, 4281245367, 4267567279,
            4240342062, 4186411575, 4080599610, 3876931309, 3499583428, 2851496491, 1893153469,
            834472025, 162130120, 6120227, 8721, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        ];
        assert_eq!(EXP_BITS, BUILT);
        // And the exp behind it, against the platform's where std is at hand.
        extern crate std;
        for i in 0..40 {
            let x = -0.0001 * (1u64 << i) as f64;
            let (ours, std) = (exp_neg(x), x.exp());
            assert!(
                (ours - std).abs() <= 4.0 * f64::EPSILON * std,
                "{x}: {ours} vs {std}"
            );
        }
    }

    #[test]
    fn schedules_match_the_f32_schedules() {
        let tf = 180_000;
        for t in [0, 90_000, 170_000, 179_990, 180_000, 200_000] {
            for (oi, oo) in [(0u32, 0u32), (40, 70), (100, 100), (13, 99)] {
                let (qi, qo) = (oi << 16, oo << 16);
                for s in LrSetting::all() {
                    let f = s.value(t, tf, oi as f32, oo as f32);
                    let q = lr_q32(s, t, tf, qi, qo) as f64 / ONE_Q32 as f64;
                    assert!((f as f64 - q).abs() < 1e-6 + 1e-5 * f as f64, "{s:?} {t}");
                }
                for s in ClSetting::all() {
                    let f = s.value(t, tf, oi as f32, oo as f32);
                    let q = cl_q8(s, t, tf, qi, qo) as f32 / 256.0;
                    assert!((f - q).abs() <= 0.5 / 256.0 + 1e-6, "{s:?} {t}: {f} vs {q}");
                }
            }
        }
    }
}
