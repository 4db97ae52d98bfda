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

use crate::config::{bounds, NeuronParams, V_PEAK, V_REST};

/// v and u of N neurons.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Population<const N: usize> {
    pub v: [f32; N],
    pub u: [f32; N],
}

impl<const N: usize> Population<N> {
    /// Every neuron at rest: v = -65, u = b v.
    pub fn at_rest(exc: &NeuronParams, inh: &NeuronParams, n_exc: usize) -> Self {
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

    /// Advances every neuron by one step with input currents `current`. Writes 1.0 into
    /// `spiked[i]` for each neuron that fired (0.0 otherwise) and calls `on_spike(i)` for
    /// each, in index order.
    ///
    /// The neurons are processed in blocks of `LANES` (see [`advance_block`]): each lane of a
    /// block does exactly the scalar arithmetic of [`izhikevich`], in the same order, so the
    /// compiler turns a block into vector instructions of whatever width the target has.
    /// IEEE-754 add, multiply, compare and select are exact per lane, so the results are
    /// bit-identical to the scalar loop on every target. `Network::step` runs the same
    /// blocks, fused with the charge update.
    pub fn step(
        &mut self,
        current: &[f32; N],
        n_exc: usize,
        exc: &NeuronParams,
        inh: &NeuronParams,
        spiked: &mut [f32; N],
        mut on_spike: impl FnMut(usize),
    ) {
        self.integrate(current);
        let (v_blocks, v_rest) = self.v.as_chunks_mut::<LANES>();
        let (u_blocks, u_rest) = self.u.as_chunks_mut::<LANES>();
        let (s_blocks, s_rest) = spiked.as_chunks_mut::<LANES>();
        let blocks = v_blocks.iter_mut().zip(u_blocks).zip(s_blocks);
        for (k, ((v, u), s)) in blocks.enumerate() {
            let base = k * LANES;
            let mut mask = settle_block(v, u, s, base, n_exc, exc, inh);
            // Spikes are rare (a few per step): visit only the lanes that fired.
            while mask != 0 {
                on_spike(base + mask.trailing_zeros() as usize);
                mask &= mask - 1;
            }
        }
        if !v_rest.is_empty() {
            let base = N - v_rest.len();
            let mut s = [0.0f32; LANES];
            let mut mask = settle_partial(v_rest, u_rest, &mut s, base, n_exc, exc, inh);
            s_rest.copy_from_slice(&s[..s_rest.len()]);
            while mask != 0 {
                on_spike(base + mask.trailing_zeros() as usize);
                mask &= mask - 1;
            }
        }
    }

    /// The first pass of a step: v of every neuron integrated over the step with its input
    /// current ([`integrate`]), in place. The second pass ([`settle_block`]) finishes the
    /// step from this v.
    ///
    /// Integration is a long chain of dependent operations that does not depend on the
    /// neuron type, so it runs as a loop of its own: the loop is short, and the processor
    /// keeps many neurons' chains in flight at once. (Fused with the rest of the step, the
    /// waiting instructions of the second part filled the scheduler and the step ran at the
    /// latency of a few chains at a time.)
    #[inline(always)]
    pub(crate) fn integrate(&mut self, current: &[f32; N]) {
        for ((v, &u), &i) in self.v.iter_mut().zip(&self.u).zip(current) {
            *v = integrate(*v, u, i);
        }
    }
}

/// Neurons per block of [`Population::step`]: 8 f32 lanes fill a 256-bit vector, two
/// 128-bit ones, or a quarter of a 512-bit one; on a scalar FPU it is just an unrolled loop.
pub(crate) const LANES: usize = 8;

/// Finishes the step of the neurons `base..base + LANES` (excitatory below `n_exc`), whose
/// v has been integrated ([`Population::integrate`]); writes 1.0 or 0.0 into `s` and
/// returns the lanes that fired as a bit mask. A block is all excitatory, all inhibitory,
/// or (once) the boundary between them: the first two run with their parameters
/// broadcast, the last selects per lane.
#[inline(always)]
pub(crate) fn settle_block(
    v: &mut [f32; LANES],
    u: &mut [f32; LANES],
    s: &mut [f32; LANES],
    base: usize,
    n_exc: usize,
    exc: &NeuronParams,
    inh: &NeuronParams,
) -> u32 {
    if base + LANES <= n_exc {
        block(v, u, s, |_| *exc)
    } else if base >= n_exc {
        block(v, u, s, |_| *inh)
    } else {
        block(v, u, s, |l| params(base + l < n_exc, exc, inh))
    }
}

/// [`settle_block`] for the last, short block of `v.len() < LANES` neurons (`u` has the
/// same length): the neurons are copied into a full block whose other lanes hold a neuron
/// at rest, finished together, and copied back. Every lane is independent, so the padding
/// changes nothing; its spikes are masked off. `s[..v.len()]` receives the spikes.
#[inline(always)]
pub(crate) fn settle_partial(
    v: &mut [f32],
    u: &mut [f32],
    s: &mut [f32; LANES],
    base: usize,
    n_exc: usize,
    exc: &NeuronParams,
    inh: &NeuronParams,
) -> u32 {
    let len = v.len().min(u.len()).min(LANES);
    let mut vb = [V_REST; LANES];
    let mut ub = [0.0f32; LANES];
    vb[..len].copy_from_slice(&v[..len]);
    ub[..len].copy_from_slice(&u[..len]);
    let mask = settle_block(&mut vb, &mut ub, s, base, n_exc, exc, inh);
    v[..len].copy_from_slice(&vb[..len]);
    u[..len].copy_from_slice(&ub[..len]);
    mask & ((1u32 << len) - 1)
}

/// One block of [`settle_block`], lane by lane; `param(l)` gives lane l's parameters.
#[inline(always)]
fn block(
    v: &mut [f32; LANES],
    u: &mut [f32; LANES],
    s: &mut [f32; LANES],
    param: impl Fn(usize) -> NeuronParams,
) -> u32 {
    let mut mask = 0u32;
    for l in 0..LANES {
        let (fired, nv, nu) = settle(v[l], u[l], &param(l));
        v[l] = nv;
        u[l] = nu;
        s[l] = if fired { 1.0 } else { 0.0 };
        mask |= (fired as u32) << l;
    }
    mask
}

/// The parameters of a lane, selected field by field (a blend, not a branch).
#[inline(always)]
fn params(excitatory: bool, exc: &NeuronParams, inh: &NeuronParams) -> NeuronParams {
    NeuronParams {
        a: if excitatory { exc.a } else { inh.a },
        b: if excitatory { exc.b } else { inh.b },
        c: if excitatory { exc.c } else { inh.c },
        d: if excitatory { exc.d } else { inh.d },
    }
}

/// One step of one neuron: returns (fired, v, u). It is [`integrate`] then [`settle`],
/// the two passes of [`Population::step`].
#[inline(always)]
pub fn izhikevich(v: f32, u: f32, current: f32, p: &NeuronParams) -> (bool, f32, f32) {
    settle(integrate(v, u, current), u, p)
}

/// The first part of [`izhikevich`]: v after the two half-steps with the clamped current.
#[inline(always)]
pub fn integrate(v: f32, u: f32, current: f32) -> f32 {
    let i = current.clamp(-bounds::CURRENT, bounds::CURRENT);
    let mut v = v;
    v += 0.5 * ((0.04 * v + 5.0) * v + 140.0 - u + i);
    v += 0.5 * ((0.04 * v + 5.0) * v + 140.0 - u + i);
    v
}

/// The rest of [`izhikevich`] from the integrated `v` and the `u` of the step's start:
/// u's update, the spike and its reset, and the saturation bounds. Returns (fired, v, u).
#[inline(always)]
pub fn settle(v: f32, u: f32, p: &NeuronParams) -> (bool, f32, f32) {
    let mut v = v;
    let mut u = u + p.a * (p.b * v - u);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{EXCITATORY, INHIBITORY};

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

    #[test]
    fn rest_is_a_fixed_point_without_input() {
        // An RS neuron at rest with no input stays below threshold for a second.
        let mut p = Population::<2>::at_rest(&EXCITATORY, &INHIBITORY, 1);
        let mut spiked = [0.0; 2];
        let mut count = 0;
        for _ in 0..1000 {
            p.step(&[0.0; 2], 1, &EXCITATORY, &INHIBITORY, &mut spiked, |_| {
                count += 1
            });
        }
        assert_eq!(count, 0);
    }

    #[test]
    fn tonic_current_gives_regular_spiking() {
        // Izhikevich's RS neuron under I = 10 fires tonically, at a few tens of Hz.
        let mut p = Population::<1>::at_rest(&EXCITATORY, &INHIBITORY, 1);
        let mut spiked = [0.0; 1];
        let mut count = 0;
        for _ in 0..1000 {
            p.step(&[10.0], 1, &EXCITATORY, &INHIBITORY, &mut spiked, |_| {
                count += 1
            });
        }
        assert!((5..=60).contains(&count), "{count} spikes in 1 s");
    }

    #[test]
    fn extreme_currents_leave_a_finite_state() {
        let mut p = Population::<2>::at_rest(&EXCITATORY, &INHIBITORY, 1);
        let mut spiked = [0.0; 2];
        for k in 0..2000 {
            let i = if k % 3 == 0 { f32::MAX } else { -f32::MAX };
            p.step(&[i, -i], 1, &EXCITATORY, &INHIBITORY, &mut spiked, |_| {});
            assert!(p.v.iter().chain(&p.u).all(|x| x.is_finite()));
        }
    }
}
