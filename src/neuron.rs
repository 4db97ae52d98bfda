//! The Izhikevich (2003) neuron population, as a structure of arrays.
//!
//! Integration scheme (identical on every target): one step is 1 ms.
//! 1. v += 0.5 (0.04 v^2 + 5 v + 140 - u + I), twice (two 0.5 ms half-steps, as in
//!    Izhikevich's own code, for numerical stability);
//! 2. u += a (b v - u), with the v of step 1;
//! 3. if v >= 30 mV the neuron fires: v = c, u += d.
//!
//! Izhikevich's MATLAB code detects and resets at the start of the next step; doing it at the
//! end of the same step gives the same trajectory with the spike reported one step sooner,
//! so that a spike reaches the charge and the output in the step whose input caused it.
//!
//! Neurons `0..n_exc` are excitatory (RS) and `n_exc..N` inhibitory (FS), so each block runs
//! with constant parameters and nothing per neuron is stored but v and u.
//!
//! Saturation (see `config::bounds`): I is clamped, v is floored after integration and u is
//! clamped, so that any finite input leaves a finite state. Normal dynamics never reach them.
//!
//! The integer twin ([`izhikevich_q`], [`advance_q`]) runs the same scheme in Q16.16 (see
//! `crate::q`) for cores without an FPU, with 32-bit products only: the quadratic as the
//! square (0.2 (v + 62.5))^2 - 16.25 in 16-bit precision ([`quadratic`]: within about
//! 2^-10 of 0.2 |v + 62.5| mV/ms), and a, b, 0.2 with 16 significant bits. Beyond that
//! precision it gives up against f32 only what lies far outside normal dynamics (-80..+40
//! mV): v saturates at +-32768 mV inside the step, and the quadratic uses v clamped to
//! [-574.5, 449.5] mV ([`Y_MAX`]), where f32 can reach ~1e6 under absurd currents before the
//! spike reset; the u update then differs.

use crate::charge::{greater, saturate, Update};
use crate::config::{bounds, NeuronParams, EXCITATORY, INHIBITORY, V_PEAK, V_REST};
use crate::q::{
    coef, mul16_u, mul_shr, round_shr, to_fixed, CURRENT_Q, U_Q, V_FLOOR_Q, V_FRAC, V_PEAK_Q,
};

/// v and u of N neurons.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Population<const N: usize> {
    pub v: [f32; N],
    pub u: [f32; N],
}

impl<const N: usize> Population<N> {
    /// Every neuron at rest: v = -65, u = b v.
    pub(crate) fn at_rest(exc: &NeuronParams, inh: &NeuronParams, n_exc: usize) -> Self {
        let mut p = Population {
            v: [V_REST; N],
            u: [0.0; N],
        };
        for (i, u) in p.u.iter_mut().enumerate() {
            let b = if i < n_exc { exc.b } else { inh.b };
            *u = b * V_REST;
        }
        p
    }

    /// Advances every neuron by one step with the input currents in `buf`, updates each
    /// neuron's activation charge by `charge` (`Update::apply`), calls
    /// `on_spike(i)` for each neuron i that fired, in index order, and returns the highest
    /// charge (as [`crate::charge::peak`]). `buf` is scratch: it ends holding the spike
    /// flags (host) or the currents (scalar), so the step needs no array of its own for them.
    ///
    /// Each neuron does exactly the scalar arithmetic of [`izhikevich`] and `charge`, in the
    /// same order (IEEE-754 add, multiply, compare and select are exact per lane), so the
    /// results are bit-identical between the two ways the pass runs, chosen by `SCALAR`
    /// ([`SCALAR`] for the target):
    /// - vector (`false`, hosts): plain loops over the arrays, which the compiler vectorises
    ///   for whatever width the target has: [`integrate`] for every neuron, in place; then
    ///   [`settle`] and the charge for the excitatory range 0..n_exc with `exc` and the
    ///   inhibitory range with `inh`, the spike flags into `buf`; then the spike scan
    ///   ([`for_each_spike`]) and the peak. Integration runs on its own because it is a long
    ///   chain of dependent operations: in a short loop the processor keeps many neurons'
    ///   chains in flight at once, where a loop that also settles fills its scheduler with
    ///   instructions waiting for the chain's end (measured: the fused pass was slower).
    /// - scalar (`true`, cores without a vector unit): one pass, neuron by neuron, that
    ///   integrates, settles, updates the charge and the peak, and calls `on_spike` at once:
    ///   no spike flags to store and scan, no second load of v. The rare cases (a spike, a
    ///   bound, a new peak) are taken by a branch to code out of line ([`rare_neuron`],
    ///   [`raise_peak`]) instead of the selects that every neuron pays for in the vector pass.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn advance<const SCALAR: bool>(
        &mut self,
        buf: &mut [f32; N],
        n_exc: usize,
        exc: &NeuronParams,
        inh: &NeuronParams,
        charges: &mut [f32; N],
        charge: Update,
        mut on_spike: impl FnMut(usize),
    ) -> f32 {
        let n_exc = n_exc.min(N);
        if !SCALAR {
            for ((v, &u), &i) in self.v.iter_mut().zip(&self.u).zip(buf.iter()) {
                *v = integrate(*v, u, i);
            }
        }
        let (v_exc, v_inh) = self.v.split_at_mut(n_exc);
        let (u_exc, u_inh) = self.u.split_at_mut(n_exc);
        let (b_exc, b_inh) = buf.split_at_mut(n_exc);
        let (c_exc, c_inh) = charges.split_at_mut(n_exc);
        if SCALAR {
            let mut peak = 0.0;
            let mut exc = Range {
                v: v_exc,
                u: u_exc,
                current: b_exc,
                charges: c_exc,
                p: exc,
            };
            exc.step_scalar(0, &mut peak, charge, &mut on_spike);
            let mut inh = Range {
                v: v_inh,
                u: u_inh,
                current: b_inh,
                charges: c_inh,
                p: inh,
            };
            inh.step_scalar(n_exc, &mut peak, charge, &mut on_spike);
            peak
        } else {
            settle_all(v_exc, u_exc, b_exc, c_exc, exc, charge);
            settle_all(v_inh, u_inh, b_inh, c_inh, inh, charge);
            for_each_spike(buf, on_spike);
            crate::charge::peak(charges)
        }
    }
}

/// Whether the neuron pass runs neuron by neuron with branches for the rare cases (see
/// [`Population::advance`]): on the bare-metal 32-bit cores, which have a single-precision
/// FPU at most and no vector unit, so that a select costs four instructions and a branch not
/// taken one.
pub(crate) const SCALAR: bool = cfg!(any(
    all(target_arch = "arm", target_os = "none"),
    target_arch = "riscv32"
));

/// The neurons of one type (parameters `p`) with their currents and charges, for the scalar pass.
struct Range<'a> {
    v: &'a mut [f32],
    u: &'a mut [f32],
    current: &'a mut [f32],
    charges: &'a mut [f32],
    p: &'a NeuronParams,
}

impl Range<'_> {
    /// The scalar pass of [`Population::advance`] over this range, whose first neuron has the
    /// index `base`: the running maximum of the charges is kept in `peak`.
    #[inline(always)]
    fn step_scalar(
        &mut self,
        base: usize,
        peak: &mut f32,
        charge: Update,
        on_spike: &mut impl FnMut(usize),
    ) {
        for (k, (((v, u), &i), c)) in self
            .v
            .iter_mut()
            .zip(self.u.iter_mut())
            .zip(self.current.iter())
            .zip(self.charges.iter_mut())
            .enumerate()
        {
            // A neuron whose current needs no clamp and that neither fires nor meets a bound,
            // almost every neuron of almost every step, gets from `izhikevich` the v of its
            // half-steps and the new u; the tests say so (a NaN fails them), and every other
            // neuron takes the whole step out of line.
            let v1 = half_steps(*v, *u, i);
            let u1 = recover(v1, *u, self.p);
            let quiet = abs_within(i, bounds::CURRENT)
                && within_floor_and_peak(v1)
                && abs_within(u1, bounds::U);
            if quiet {
                *v = v1;
                *u = u1;
                let x = charge.floored(*c, 0.0);
                // The running peak is a saturated charge, at most CHARGE: a charge that does
                // not exceed it needs no saturation and leaves it.
                *c = if x > *peak {
                    let (x, raised) = raise_peak(x, *peak);
                    *peak = raised;
                    x
                } else {
                    x
                };
            } else {
                [*v, *u, *c, *peak] =
                    rare_neuron([*v, *u, i, *c], self.p, charge, *peak, base + k, on_spike);
            }
        }
    }
}

/// `x.abs() <= bound` for a positive finite `bound`, on the bits: without the sign bit the
/// bits of floats order as their magnitudes, a NaN's above every finite one's. On a core
/// whose FPU compares through its status register (FPv4: compare, move to the flags,
/// branch), one integer compare with a shifted operand instead.
#[inline(always)]
fn abs_within(x: f32, bound: f32) -> bool {
    x.to_bits() << 1 <= bound.to_bits() << 1
}

/// `(bounds::V_FLOOR..V_PEAK).contains(&v)` on the bits, two integer compares: a v with the
/// sign bit clear (+0, positive, a positive NaN) has bits below V_PEAK's as an i32 only if it
/// is below V_PEAK, and meets the second compare (its bits as a u32 are below 2^31); a v with
/// the sign bit set (-0, negative, a negative NaN) meets the first (a negative i32) and has
/// bits as a u32 at most V_FLOOR's only if it is -0 or at least V_FLOOR.
#[inline(always)]
fn within_floor_and_peak(v: f32) -> bool {
    const { assert!(bounds::V_FLOOR < 0.0 && V_PEAK > 0.0) };
    let b = v.to_bits();
    (b as i32) < V_PEAK.to_bits() as i32 && b <= bounds::V_FLOOR.to_bits()
}

/// One neuron's whole step in the scalar pass, out of line: from its v, u, current and
/// charge, [`izhikevich`], the charge and the spike of neuron `index`; returns the new v, u,
/// charge and running peak.
#[cold]
#[inline(never)]
fn rare_neuron(
    [v, u, i, c]: [f32; 4],
    p: &NeuronParams,
    charge: Update,
    peak: f32,
    index: usize,
    on_spike: &mut impl FnMut(usize),
) -> [f32; 4] {
    let (fired, v, u) = settle(integrate(v, u, i), u, p);
    let c = charge.apply(c, if fired { 1.0 } else { 0.0 });
    if fired {
        on_spike(index);
    }
    [v, u, c, greater(c, peak)]
}

/// A floored charge `x` above the running peak `peak`: `x` saturated, and the new peak. Out
/// of line (a branch, not selects): a few charges a step set a new peak.
#[cold]
#[inline(never)]
fn raise_peak(x: f32, peak: f32) -> (f32, f32) {
    let x = saturate(x);
    (x, greater(x, peak))
}

/// [`settle`] over a range of neurons of one type, and their charges: `spiked` gets 1.0 or 0.0.
#[inline(always)]
fn settle_all(
    v: &mut [f32],
    u: &mut [f32],
    spiked: &mut [f32],
    charges: &mut [f32],
    p: &NeuronParams,
    charge: Update,
) {
    for (((v, u), s), c) in v
        .iter_mut()
        .zip(u.iter_mut())
        .zip(spiked.iter_mut())
        .zip(charges.iter_mut())
    {
        let (fired, nv, nu) = settle(*v, *u, p);
        *v = nv;
        *u = nu;
        *s = if fired { 1.0 } else { 0.0 };
        *c = charge.apply(*c, *s);
    }
}

/// Calls `on_spike(i)` for each i with `spiked[i] != 0`, in index order. Spikes are rare
/// (about one a step at 150 neurons), so the scan tests 32 neurons at a time with vector
/// ORs, then the 8-neuron blocks of a group that has a spike, and visits lanes one by one
/// only in a block that has one.
#[inline(always)]
pub(crate) fn for_each_spike(spiked: &[f32], mut on_spike: impl FnMut(usize)) {
    const GROUP: usize = 32;
    let (groups, rest) = spiked.as_chunks::<GROUP>();
    for (g, group) in groups.iter().enumerate() {
        if any_set(group) {
            blocks_of_eight(group, g * GROUP, &mut on_spike);
        }
    }
    blocks_of_eight(rest, spiked.len() - rest.len(), &mut on_spike);
}

/// The 8-neuron blocks of `spiked` (its first index is `base`), then its remainder.
#[inline(always)]
fn blocks_of_eight(spiked: &[f32], base: usize, on_spike: &mut impl FnMut(usize)) {
    const BLOCK: usize = 8;
    let (blocks, rest) = spiked.as_chunks::<BLOCK>();
    for (k, b) in blocks.iter().enumerate() {
        if any_set(b) {
            for (l, &x) in b.iter().enumerate() {
                if x != 0.0 {
                    on_spike(base + k * BLOCK + l);
                }
            }
        }
    }
    let base = base + spiked.len() - rest.len();
    for (l, &x) in rest.iter().enumerate() {
        if x != 0.0 {
            on_spike(base + l);
        }
    }
}

/// Whether any of `x` has a bit set: a nonzero value (+0.0 is the only value without).
/// Written as an OR of the bit patterns, which the compiler turns into vector ORs.
#[inline(always)]
fn any_set(x: &[f32]) -> bool {
    x.iter().fold(0u32, |a, v| a | v.to_bits()) != 0
}

/// One step of one neuron: returns (fired, v, u). It is [`integrate`] then [`settle`],
/// the two passes of [`Population::advance`].
#[cfg(test)]
#[inline(always)]
pub(crate) fn izhikevich(v: f32, u: f32, current: f32, p: &NeuronParams) -> (bool, f32, f32) {
    settle(integrate(v, u, current), u, p)
}

/// The first part of [`izhikevich`]: v after the two half-steps with the clamped current.
#[inline(always)]
pub(crate) fn integrate(v: f32, u: f32, current: f32) -> f32 {
    half_steps(v, u, current.clamp(-bounds::CURRENT, bounds::CURRENT))
}

/// v after the step's two half-steps with the current `i`.
#[inline(always)]
fn half_steps(v: f32, u: f32, i: f32) -> f32 {
    let mut v = v;
    v += 0.5 * ((0.04 * v + 5.0) * v + 140.0 - u + i);
    v += 0.5 * ((0.04 * v + 5.0) * v + 140.0 - u + i);
    v
}

/// u's update of [`settle`]: u + a (b v - u).
#[inline(always)]
fn recover(v: f32, u: f32, p: &NeuronParams) -> f32 {
    u + p.a * (p.b * v - u)
}

/// The rest of [`izhikevich`] from the integrated `v` and the `u` of the step's start:
/// u's update, the spike and its reset, and the saturation bounds. Returns (fired, v, u).
#[inline(always)]
pub(crate) fn settle(v: f32, u: f32, p: &NeuronParams) -> (bool, f32, f32) {
    let mut v = v;
    let mut u = recover(v, u, p);
    let fired = v >= V_PEAK;
    if fired {
        v = p.c;
        u += p.d;
    }
    // `v >= floor ? v : floor` is `v.max(floor)` exactly (a NaN v gives the floor, and
    // v == floor gives the same value either way), written as the one-instruction select
    // that `max`'s NaN handling otherwise costs several instructions for.
    let v = if v >= bounds::V_FLOOR {
        v
    } else {
        bounds::V_FLOOR
    };
    (fired, v, u.clamp(-bounds::U, bounds::U))
}

// ---- The integer twin: Q16.16 ----

/// Izhikevich parameters in fixed point: a and b as 16-bit coefficients (`q::coef`: mantissa
/// and shift, a relative error below 7.6e-6), c and d in Q16.16.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FixedParams {
    pub(crate) a: (u32, u32),
    pub(crate) b: (u32, u32),
    pub(crate) c: i32,
    pub(crate) d: i32,
}

const fn fixed_params(p: &NeuronParams) -> FixedParams {
    FixedParams {
        a: coef(p.a),
        b: coef(p.b),
        c: (p.c * 65536.0) as i32,
        d: (p.d * 65536.0) as i32,
    }
}

/// RS and FS neurons of `config`, in fixed point.
pub(crate) const EXCITATORY_Q: FixedParams = fixed_params(&EXCITATORY);
pub(crate) const INHIBITORY_Q: FixedParams = fixed_params(&INHIBITORY);

/// The quadratic of the Izhikevich equation, completed to a square:
/// 0.04 v^2 + 5 v + 140 = (0.2 y)^2 - 16.25 with y = v + 62.5, so that a half-step has one
/// square and one product by 0.2 (no 5 v): y + 62.5 mV in Q16.16 (exact).
const Y_OFFSET: i32 = 4_096_000;
const _: () = assert!(Y_OFFSET == (62.5 * 65536.0) as i32);
/// 16.25 mV/ms in Q16.16 (exact).
const C1625: i32 = 1_064_960;
const _: () = assert!(C1625 == (16.25 * 65536.0) as i32);
/// 0.2 with 16 significant bits (52429 / 2^18, 3.8e-6 high).
const K02: (u32, u32) = coef(0.2);
/// Fraction bits of |y| in the quadratic: 9, so that |y| < 128 mV, every y of a quiet
/// neuron's first half-step and nearly every one of its second, fits 16 bits.
const Y_FRAC: u32 = 9;
/// Fraction bits of z = 0.2 |y|: 11, which makes z = round(|y| K02 / 2^Z_SHIFT).
const Z_FRAC: u32 = 11;
/// The shift of |y| K02 down to z: 16, the split of `mul16_u` in [`quadratic_wide`].
const Z_SHIFT: u32 = K02.1 + Y_FRAC - Z_FRAC;
/// The shift of z^2 down to Q16.16: 6.
const SQUARE_SHIFT: u32 = 2 * Z_FRAC - V_FRAC;
const _: () = assert!(K02.0 == 52_429 && Z_SHIFT == 16 && SQUARE_SHIFT == 6);
/// |y| in Q.9 below which z and z^2 are one 16 x 16-bit product each.
const NARROW_Y: u32 = 1 << 16;
/// |y| at which the square saturates (mV): y is clamped to +-Y_MAX, v to [-574.5, 449.5] mV,
/// far past the 30 mV peak and the -80 mV of normal dynamics. It bounds the half-step's sum
/// in i32: (0.2 Y_MAX)^2 < 10,486 mV/ms, and with |u|, |I| <= 1e4 and 16.25 the sum is below
/// 30,503 mV/ms, 2.0e9 in Q16.16, within i32 with 7 % to spare (asserted below).
pub(crate) const Y_MAX: i32 = 512 << V_FRAC;
const _: () = assert!(
    (0.2 * 512.0) * (0.2 * 512.0) + 2.0 * 1.0e4 + 16.25 < 32768.0 * 0.95
        && bounds::U == 1.0e4
        && bounds::CURRENT == 1.0e4,
    "a half-step's sum fits i32 Q16.16"
);

/// (0.2 y)^2 in Q16.16 for y in Q16.16 with |y| <= Y_MAX, in 16-bit precision: |y| rounded
/// to Q.9 (a), z = 0.2 |y| rounded to Q.11, the square rounded to Q16.16 (ties up). Each
/// rounding is within half a unit, so the result is within 2^-10 z + 8e-6 z^2 mV/ms of
/// (0.2 y)^2, the second term from 0.2's 16 bits (4.4e-4 at rest, z = 0.5; 4e-3 at -40 mV),
/// against the 2^-16 of v's format.
/// For a < 2^16 (|y| < 128 mV) each of z and z^2 is one 32-bit product (a K02 < 2^32, z <
/// 2^16); `NARROW` says the caller knows it (a quiet neuron's first half-step). Otherwise
/// a branch takes [`quadratic_wide`], the same values from 16 x 16-bit parts.
#[inline(always)]
fn quadratic<const NARROW: bool>(y: i32) -> i32 {
    let a = (y.unsigned_abs() + (1 << (V_FRAC - Y_FRAC - 1))) >> (V_FRAC - Y_FRAC);
    if NARROW || a < NARROW_Y {
        debug_assert!(a < NARROW_Y);
        let z = (a * K02.0 + (1 << (Z_SHIFT - 1))) >> Z_SHIFT;
        ((z * z + (1 << (SQUARE_SHIFT - 1))) >> SQUARE_SHIFT) as i32
    } else {
        quadratic_wide(a)
    }
}

/// [`quadratic`] for 2^16 <= a <= 2^18 (128 to 512 mV): z = round(a K02 / 2^16) < 2^18 from
/// [`mul16_u`], and round(z^2 / 2^6) from z = zh 2^16 + zl: zh^2 2^26 + zh zl 2^11 +
/// round(zl^2 / 2^6), each term within u32 and the sum below 2^30. Exact, as the narrow form.
#[cold]
#[inline(never)]
fn quadratic_wide(a: u32) -> i32 {
    debug_assert!(a <= (Y_MAX as u32) >> (V_FRAC - Y_FRAC));
    let (p, r) = mul16_u(a, K02.0);
    let z = p + (r >> (Z_SHIFT - 1));
    let (zh, zl) = (z >> 16, z & 0xffff);
    let low = (zl * zl + (1 << (SQUARE_SHIFT - 1))) >> SQUARE_SHIFT;
    (((zh * zh) << (32 - SQUARE_SHIFT)) + ((zh * zl) << (17 - SQUARE_SHIFT)) + low) as i32
}

/// One half-step (0.5 ms) of v: v + 0.5 ((0.2 y)^2 - 16.25 - u + I), in Q16.16, with u and I
/// within their bounds and the square from [`quadratic`] (`NARROW` as there).
/// `QUIET`: v, u and I are in the quiet region ([`is_quiet`]), where neither the clamp of y
/// nor the saturation of v can act, and dv + 1 cannot overflow; both are left out and the
/// result is the same.
#[inline(always)]
fn half_step<const QUIET: bool, const NARROW: bool>(v: i32, u: i32, i: i32) -> i32 {
    let y = if QUIET {
        v
    } else {
        v.clamp(-Y_MAX - Y_OFFSET, Y_MAX - Y_OFFSET)
    } + Y_OFFSET;
    let dv = quadratic::<NARROW>(y) - C1625 - u + i;
    if QUIET {
        // round(dv / 2), ties up, as `round_shr(dv, 1)` (see `mul_shr`).
        v + ((dv + 1) >> 1)
    } else {
        v.saturating_add(round_shr(dv, 1))
    }
}

/// The quiet region: v in [-150, 30) mV, u and I in [-256, 256) (mV, mV/ms), where every
/// neuron update of the pinned runs and of an arm-world run fell. Inside it none of the clamps and
/// saturations of [`izhikevich_q`] can act, so [`izhikevich_q`] leaves them out (bounds in
/// mV, the products' rounding of a few 2^-16 aside, which the margins cover):
/// - half-step 1: y = v + 62.5 in [-87.5, 92.5] (the clamp is +-512); (0.2 y)^2 <= 342.3,
///   so dv = (0.2 y)^2 - 16.25 - u + I in [-528.3, 838.1] and v1 = v + dv / 2 in
///   [-414.2, 449.1];
/// - half-step 2: v1 is inside the clamp's [-574.5, 449.5]; (0.2 (v1 + 62.5))^2 <= 10,465,
///   so dv <= 10,961 and v2 in [-678.4, 5,930]: no i32 saturation, and above V_FLOOR
///   (-1,000), so the floor does not act either;
/// - u: |b v2| <= 1,186, so |a (b v2 - u)| <= 0.1 * 1,442 and |u'| <= 256 + 145 + 8, far
///   inside its bound of 1e4.
///
/// `quiet_path_is_the_full_one` compares the two paths across the region and its edges.
const QUIET_V_MIN: i32 = -150 << V_FRAC;
/// u and I are quiet in [-2^24, 2^24): 256 mV in Q16.16, a power of two, so that one
/// unsigned compare of the OR of both (each offset by 2^24) tests the two.
const QUIET_UI: i32 = 1 << 24;
const _: () = assert!(QUIET_UI == 256 << V_FRAC);

/// Whether (v, u, I) is in the quiet region (see [`QUIET_V_MIN`]): two unsigned compares,
/// without a branch between them.
#[inline(always)]
fn is_quiet(v: i32, u: i32, i: i32) -> bool {
    let v_quiet = (v.wrapping_sub(QUIET_V_MIN) as u32) < (V_PEAK_Q - QUIET_V_MIN) as u32;
    // x + 2^24 in [0, 2^25) for both exactly when their OR is: 2^25 is a power of two.
    let offset = |x: i32| x.wrapping_add(QUIET_UI) as u32;
    let ui_quiet = (offset(u) | offset(i)) < 2 * QUIET_UI as u32;
    v_quiet & ui_quiet
}

/// One step of one neuron in fixed point: returns (fired, v, u); see `neuron::izhikevich`.
/// u's update a (b v - u) has two products by 16-bit coefficients: |b v| <= 0.2 * 32768 mV
/// and |u| <= 1e4 keep b v - u within +-16,554 mV, 1.1e9 in Q16.16.
/// A neuron in the quiet region ([`is_quiet`]) takes the same arithmetic without its clamps
/// and saturations, which cannot act there: the same result, in fewer instructions.
#[inline(always)]
pub(crate) fn izhikevich_q(v: i32, u: i32, current: i32, p: &FixedParams) -> (bool, i32, i32) {
    if is_quiet(v, u, current) {
        izhikevich_q_in::<true>(v, u, current, p)
    } else {
        izhikevich_q_bounded(v, u, current, p)
    }
}

/// [`izhikevich_q`] outside the quiet region, with every clamp and saturation: rare, so one
/// out-of-line copy for both neuron types.
#[cold]
#[inline(never)]
fn izhikevich_q_bounded(v: i32, u: i32, current: i32, p: &FixedParams) -> (bool, i32, i32) {
    izhikevich_q_in::<false>(v, u, current, p)
}

/// [`izhikevich_q`], with the clamps and saturations left out when `QUIET`.
#[inline(always)]
fn izhikevich_q_in<const QUIET: bool>(
    v: i32,
    u: i32,
    current: i32,
    p: &FixedParams,
) -> (bool, i32, i32) {
    let (i, u) = if QUIET {
        (current, u)
    } else {
        // u is within its bound in any valid state; the clamp keeps a corrupted one from
        // overflowing the half-step's sum.
        (current.clamp(-CURRENT_Q, CURRENT_Q), u.clamp(-U_Q, U_Q))
    };
    // A quiet v is in [-150, 30) mV, so y's first |y| is below 128 mV.
    let mut v = half_step::<QUIET, QUIET>(v, u, i);
    v = half_step::<QUIET, false>(v, u, i);
    let bv = mul_shr(v, p.b.0, p.b.1);
    let du = mul_shr(bv - u, p.a.0, p.a.1);
    let mut u = u + du;
    let fired = v >= V_PEAK_Q;
    if fired {
        (v, u) = spike_reset(u, p);
    }
    if QUIET {
        (fired, v, u)
    } else {
        (fired, v.max(V_FLOOR_Q), u.clamp(-U_Q, U_Q))
    }
}

/// The reset after a spike, v = c and u + d: rare, so out of line, which leaves the neuron
/// loop a branch around it rather than selects on every neuron.
#[cold]
#[inline(never)]
fn spike_reset(u: i32, p: &FixedParams) -> (i32, i32) {
    (p.c, u + p.d)
}

/// Every neuron at rest in Q16.16, in place (the twin of [`Population::at_rest`]): v = -65,
/// u = b v, converted from the f32 values.
pub(crate) fn rest_q<const N: usize>(v: &mut [i32; N], u: &mut [i32; N], n_exc: usize) {
    for (i, (v, u)) in v.iter_mut().zip(u.iter_mut()).enumerate() {
        let p = if i < n_exc { &EXCITATORY } else { &INHIBITORY };
        *v = (V_REST as i32) << V_FRAC;
        *u = to_fixed(p.b * V_REST, V_FRAC, U_Q as i64).unwrap_or(0) as i32;
    }
}

/// One step of every neuron in Q16.16 (the twin of [`Population::advance`]): neurons
/// `0..n_exc` excitatory, the rest inhibitory; `each(i, fired)` is called for every neuron in
/// index order, after its v and u are updated, for its charge and output.
/// One loop per neuron type, so that each loop's coefficients and shifts are constants.
#[inline(always)]
pub(crate) fn advance_q<const N: usize>(
    v: &mut [i32; N],
    u: &mut [i32; N],
    current: &[i32; N],
    n_exc: usize,
    mut each: impl FnMut(usize, bool),
) {
    let n_exc = n_exc.min(N);
    advance_type_q(v, u, current, 0..n_exc, &EXCITATORY_Q, &mut each);
    advance_type_q(v, u, current, n_exc..N, &INHIBITORY_Q, &mut each);
}

/// [`advance_q`] for the neurons `range`, all of one type. The neuron's index is the loop's
/// one induction variable (the three arrays are indexed by it, within N), which leaves the
/// M0's eight registers to the arithmetic rather than to three pointers and a counter.
#[inline(always)]
fn advance_type_q<const N: usize>(
    v: &mut [i32; N],
    u: &mut [i32; N],
    current: &[i32; N],
    range: core::ops::Range<usize>,
    p: &FixedParams,
    each: &mut impl FnMut(usize, bool),
) {
    for j in range {
        if let (Some(v), Some(u), Some(&c)) = (v.get_mut(j), u.get_mut(j), current.get(j)) {
            let (spike, nv, nu) = izhikevich_q(*v, *u, c, p);
            *v = nv;
            *u = nu;
            each(j, spike);
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn one_step_by_hand() {
        // RS neuron at v = -65, u = -13, I = 10.
        // half-step 1: 0.04*4225 - 325 + 140 + 13 + 10 = 169 - 162 = 7 -> v = -65 + 3.5 = -61.5
        // half-step 2: 0.04*3782.25 = 151.29; 151.29 - 307.5 + 140 + 13 + 10 = 6.79 -> v = -58.105
        // u: -13 + 0.02 * (0.2 * -58.105 + 13) = -13 + 0.02 * 1.379 = -12.97242
        let (fired, v, u) = izhikevich(-65.0, -13.0, 10.0, &EXCITATORY);
        assert!(!fired);
        assert!((v - -58.105).abs() < 1e-4, "v = {v}");
        assert!((u - -12.97242).abs() < 1e-5, "u = {u}");
    }

    #[test]
    fn the_quiet_tests_on_bits_are_the_float_compares() {
        // Every bound and its neighbours on both sides in both signs, the zeros, the
        // infinities, NaNs of both signs, and random bit patterns (every exponent alike).
        let mut edges = std::vec::Vec::new();
        for x in [
            bounds::CURRENT,
            bounds::U,
            bounds::V_FLOOR,
            V_PEAK,
            0.0,
            f32::INFINITY,
        ] {
            for b in [x.to_bits(), (-x).to_bits()] {
                edges.extend([b.wrapping_sub(1), b, b.wrapping_add(1)]);
            }
        }
        edges.extend([
            f32::NAN.to_bits(),
            (-f32::NAN).to_bits(),
            0x7f80_0001,
            0xff80_0001,
        ]);
        let n = if cfg!(miri) { 1 << 10 } else { 1 << 22 };
        let random = crate::q::xorshift(0x2545_f491).take(n);
        for bits in edges.into_iter().chain(random) {
            let x = f32::from_bits(bits);
            for bound in [bounds::CURRENT, bounds::U] {
                assert_eq!(abs_within(x, bound), x.abs() <= bound, "{bits:#x}");
            }
            let contains = (bounds::V_FLOOR..V_PEAK).contains(&x);
            assert_eq!(within_floor_and_peak(x), contains, "{bits:#x}");
        }
    }

    #[test]
    fn quadratic_is_its_16_bit_rounding_on_both_paths() {
        // Every |y| in Q.9 up to the clamp (a sample under Miri): the narrow form, the wide
        // one and u64 arithmetic give the same value, within the stated error of (0.2 y)^2.
        let top = (Y_MAX as u32) >> (V_FRAC - Y_FRAC);
        let stride = if cfg!(miri) { 997 } else { 1 };
        for a in (0..=top)
            .step_by(stride)
            .chain([NARROW_Y - 1, NARROW_Y, top])
        {
            let z = (a as u64 * K02.0 as u64 + (1 << (Z_SHIFT - 1))) >> Z_SHIFT;
            let want = ((z * z + (1 << (SQUARE_SHIFT - 1))) >> SQUARE_SHIFT) as i32;
            let y = (a << (V_FRAC - Y_FRAC)) as i32;
            let got = if a < NARROW_Y {
                quadratic::<true>(y)
            } else {
                quadratic_wide(a)
            };
            assert_eq!(got, want, "a = {a}");
            assert_eq!(quadratic::<false>(y), want, "a = {a}");
            assert_eq!(quadratic::<false>(-y), want, "a = {a}");
            let z = 0.2 * a as f64 / 512.0;
            let bound = z / 1024.0 + 8e-6 * z * z + 1e-4;
            let exact = z * z;
            assert!((want as f64 / 65536.0 - exact).abs() <= bound, "a = {a}");
        }
    }

    #[test]
    fn spike_resets_v_and_bumps_u() {
        // From v = 25 the quadratic term carries v past 30 within the step.
        let (fired, v, u) = izhikevich(25.0, -10.0, 0.0, &EXCITATORY);
        assert!(fired);
        assert_eq!(v, EXCITATORY.c);
        // u was updated with the pre-reset v, then bumped by d = 8.
        assert!(u > -10.0 + 8.0);
        let (fired, v, _) = izhikevich(25.0, -10.0, 0.0, &INHIBITORY);
        assert!(fired && v == INHIBITORY.c);
    }

    /// Spikes of a population of N neurons (neuron 0 excitatory) that starts at rest and
    /// gets the constant `current` for 1000 steps of 1 ms.
    fn spikes_in_a_second<const N: usize>(current: &[f32; N]) -> usize {
        let mut p = Population::<N>::at_rest(&EXCITATORY, &INHIBITORY, 1);
        let mut charges = [0.0; N];
        (0..1000)
            .map(|_| step_counting(&mut p, current, &mut charges))
            .sum()
    }

    /// The bits of `x`, every NaN as one: Rust leaves the payload of a NaN that arithmetic
    /// makes unspecified (Miri draws it at random), so only "a NaN" can be compared.
    fn same_bits(x: f32) -> u32 {
        if x.is_nan() {
            f32::NAN.to_bits()
        } else {
            x.to_bits()
        }
    }

    /// One step of `p` (neuron 0 excitatory, the rest inhibitory) with charges `charges`,
    /// by both ways of `advance`, which must agree bit for bit (v, u, charges, the spikes
    /// in order, the peak): how many neurons fired.
    fn step_counting<const N: usize>(
        p: &mut Population<N>,
        current: &[f32; N],
        charges: &mut [f32; N],
    ) -> usize {
        let charge = Update::new(30.0, 1.0, true);
        let run = |p: &mut Population<N>, charges: &mut [f32; N], scalar: bool| {
            let (mut buf, mut fired, mut n) = (*current, [0usize; N], 0);
            let on_spike = |i| {
                fired[n] = i;
                n += 1;
            };
            let (exc, inh) = (&EXCITATORY, &INHIBITORY);
            let peak = if scalar {
                p.advance::<true>(&mut buf, 1, exc, inh, charges, charge, on_spike)
            } else {
                p.advance::<false>(&mut buf, 1, exc, inh, charges, charge, on_spike)
            };
            (same_bits(peak), fired, n)
        };
        let (mut q, mut q_charges) = (p.clone(), *charges);
        let vector = run(p, charges, false);
        let scalar = run(&mut q, &mut q_charges, true);
        let bits = |x: &[f32]| {
            x.iter()
                .map(|&v| same_bits(v))
                .collect::<std::vec::Vec<_>>()
        };
        assert_eq!(vector, scalar);
        assert_eq!(bits(&p.v), bits(&q.v));
        assert_eq!(bits(&p.u), bits(&q.u));
        assert_eq!(bits(charges), bits(&q_charges));
        vector.2
    }

    #[test]
    fn both_passes_agree_far_outside_normal_dynamics() {
        // States and currents at and across every bound, NaN and signed zeros included.
        let edges = [
            0.0,
            -0.0,
            29.999998,
            30.0,
            -1000.0,
            -1000.0001,
            9999.0,
            1e4,
            -1e4,
            10000.001,
            1e6,
            -1e9,
            f32::MAX,
            f32::NEG_INFINITY,
            f32::NAN,
            -65.0,
        ];
        const K: usize = 16;
        for (s, &x) in edges.iter().enumerate() {
            let mut p = Population::<K>::at_rest(&EXCITATORY, &INHIBITORY, 1);
            let current: [f32; K] = core::array::from_fn(|k| edges[(k + s) % K]);
            p.v = core::array::from_fn(|k| edges[(3 * k + s) % K]);
            p.u = core::array::from_fn(|k| if k % 2 == 0 { x } else { edges[(5 * k) % K] });
            let mut charges: [f32; K] = core::array::from_fn(|k| edges[(7 * k + s) % K].abs());
            for _ in 0..3 {
                step_counting(&mut p, &current, &mut charges);
            }
        }
    }

    #[test]
    fn rest_is_a_fixed_point_without_input() {
        // An RS neuron at rest with no input stays below threshold for a second.
        assert_eq!(spikes_in_a_second(&[0.0; 2]), 0);
    }

    #[test]
    fn tonic_current_gives_regular_spiking() {
        // Izhikevich's RS neuron under I = 10 fires tonically, at a few tens of Hz.
        let count = spikes_in_a_second(&[10.0]);
        assert!((5..=60).contains(&count), "{count} spikes in 1 s");
    }

    #[test]
    fn extreme_currents_leave_a_finite_state() {
        let mut p = Population::<2>::at_rest(&EXCITATORY, &INHIBITORY, 1);
        for k in 0..2000 {
            let i = if k % 3 == 0 { f32::MAX } else { -f32::MAX };
            step_counting(&mut p, &[i, -i], &mut [0.0; 2]);
            assert!(p.v.iter().chain(&p.u).all(|x| x.is_finite()));
        }
    }

    #[test]
    #[cfg_attr(miri, ignore)] // a million neuron steps: minutes interpreted
    fn quiet_path_is_the_full_one() {
        // Every corner and edge of the quiet region (and one step past each edge, to show
        // that `is_quiet` ends where the region does), then points spread over it.
        let vs = [
            QUIET_V_MIN,
            QUIET_V_MIN + 1,
            -65 << V_FRAC,
            V_PEAK_Q - 2,
            V_PEAK_Q - 1,
        ];
        let uis = [
            -QUIET_UI,
            -QUIET_UI + 1,
            -1,
            0,
            1,
            QUIET_UI - 2,
            QUIET_UI - 1,
        ];
        let mut x = 0x2545_f491u32;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        };
        let span = |r: u32, lo: i32, hi: i32| lo + (r % (hi - lo + 1) as u32) as i32;
        let mut points = std::vec::Vec::new();
        for &v in &vs {
            for &u in &uis {
                for &i in &uis {
                    points.push((v, u, i));
                }
            }
        }
        for _ in 0..500_000 {
            let v = span(next(), QUIET_V_MIN, V_PEAK_Q - 1);
            let u = span(next(), -QUIET_UI, QUIET_UI - 1);
            let i = span(next(), -QUIET_UI, QUIET_UI - 1);
            points.push((v, u, i));
        }
        for p in [&EXCITATORY_Q, &INHIBITORY_Q] {
            for &(v, u, i) in &points {
                assert!(is_quiet(v, u, i), "{v} {u} {i}");
                assert_eq!(
                    izhikevich_q_in::<true>(v, u, i, p),
                    izhikevich_q_in::<false>(v, u, i, p),
                    "v {v} u {u} I {i}"
                );
            }
        }
        for (v, u, i) in [
            (QUIET_V_MIN - 1, 0, 0),
            (V_PEAK_Q, 0, 0),
            (0, QUIET_UI, 0),
            (0, -QUIET_UI - 1, 0),
            (0, 0, QUIET_UI),
            (0, 0, -QUIET_UI - 1),
            (0, QUIET_UI, -QUIET_UI - 1),
            (i32::MIN, i32::MIN, i32::MIN),
            (i32::MAX, i32::MAX, i32::MAX),
        ] {
            assert!(!is_quiet(v, u, i), "{v} {u} {i}");
        }
    }

    #[test]
    fn neuron_tracks_the_f32_neuron() {
        // Same inputs, independent trajectories: within a small fraction of a mV for a
        // subthreshold second, and the same spike count for a tonic one.
        let (mut vf, mut uf) = (-65.0f32, -13.0f32);
        let (mut vq, mut uq) = (-65 << 16, to_fixed(-13.0, 16, i64::MAX).unwrap() as i32);
        let (mut nf, mut nq) = (0u32, 0u32);
        let (mut first_f, mut first_q) = ([0; 4], [0; 4]);
        for k in 0..1000 {
            let i = if k < 500 { 3.0 } else { 10.0 };
            let (f, v, u) = izhikevich(vf, uf, i, &EXCITATORY);
            (vf, uf) = (v, u);
            let (q, v, u) = izhikevich_q(vq, uq, (i * 65536.0) as i32, &EXCITATORY_Q);
            (vq, uq) = (v, u);
            if f && (nf as usize) < 4 {
                first_f[nf as usize] = k;
            }
            if q && (nq as usize) < 4 {
                first_q[nq as usize] = k;
            }
            nf += f as u32;
            nq += q as u32;
            if k < 500 {
                assert!((vf - vq as f32 / 65536.0).abs() < 0.01, "step {k}");
                assert!((uf - uq as f32 / 65536.0).abs() < 0.01, "step {k}");
            }
        }
        assert!(nf > 5);
        assert!(nf.abs_diff(nq) <= 1, "{nf} f32 spikes, {nq} fixed");
        assert_eq!(first_f[..4], first_q[..4], "first spike times");
    }
}
