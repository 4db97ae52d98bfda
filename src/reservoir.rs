//! The fixed reservoir: seeded connectivity, spectral-radius scaling and spike propagation.
//!
//! Every draw comes from one `Xoshiro128PlusPlus` stream seeded with the caller's seed, in a
//! fixed order (recurrent synapses neuron by neuron, then the input synapses channel by
//! channel, then the initial readout), using only integer operations. The same seed
//! therefore gives the same network, bit for bit, on every target.
//!
//! Weights are drawn as one of the 65,536 levels q of [0, 1] (w = q / 65535): a resolution of
//! 1.5e-5, far finer than anything the model is sensitive to. Holding them as 16-bit levels
//! halves their memory, and it lets spike propagation add integers, whose sum does not depend
//! on the order of the additions; the scale to current is applied once per neuron.
//! Weights leaving an inhibitory neuron are negative (Dale's law).

use crate::q::{mul16, mul16_round, Coef, CURRENT_Q, STO_FRAC, V_FRAC};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro128PlusPlus;

/// Largest weight level: q / WEIGHT_LEVELS is the weight in [0, 1].
pub const WEIGHT_LEVELS: f32 = 65535.0;
/// Power iterations discarded before the spectral radius is measured.
/// Under Miri, which interprets every instruction, a few iterations stand in for the 576:
/// Miri checks memory safety, not the estimate (which tests/spectral.rs checks natively).
const POWER_BURN_IN: usize = if cfg!(miri) { 2 } else { 64 };
/// Power iterations over which the growth rate is averaged.
const POWER_ITERATIONS: usize = if cfg!(miri) { 4 } else { 512 };

/// How a table stores a synapse's target neuron: `u16` for any size the core builds, `u8`
/// where N <= 256 lets an index fit a byte (the C ABI's flash tables: 2.6 KiB less flash at
/// 150 neurons). The value is the same either way, so the model does not depend on it.
pub trait Target: Copy + core::fmt::Debug + PartialEq {
    /// The neuron index.
    fn index(self) -> usize;
}

impl Target for u8 {
    #[inline(always)]
    fn index(self) -> usize {
        usize::from(self)
    }
}

impl Target for u16 {
    #[inline(always)]
    fn index(self) -> usize {
        usize::from(self)
    }
}

/// The four fixed tables of N neurons (F recurrent synapses each) and M input channels (FI
/// synapses each), wherever they are stored: in the value ([`OwnedTables`], the default) or
/// in a `static` that the type stands for (the C ABI's `FlashTables`, zero-sized: the state holds
/// no pointer to the tables).
pub trait Tables<const N: usize, const M: usize, const F: usize, const FI: usize>: Sized {
    /// Tables not yet drawn (every entry 0, for tables stored in the value): a constant, so
    /// that a network can be built in a `static` (`Network::zeroed` is a `const fn`).
    const ZEROED: Self;
    /// How the target tables store a neuron index ([`Target`]).
    type Target: Target;
    /// [`Self::ZEROED`].
    fn zeroed() -> Self {
        Self::ZEROED
    }
    /// `targets()[j][k]`: the neuron that synapse k of neuron j projects to.
    fn targets(&self) -> &[[Self::Target; F]; N];
    /// `weights()[j][k]`: its weight level q (weight q / 65535, negative if j is inhibitory).
    fn weights(&self) -> &[[u16; F]; N];
    /// `input_targets()[i][k]`: the neuron that synapse k of input channel i projects to.
    fn input_targets(&self) -> &[[Self::Target; FI]; M];
    /// `input_weights()[i][k]`: its weight level.
    fn input_weights(&self) -> &[[u16; FI]; M];
    /// Makes these the tables of `seed`: the draws of `Xoshiro128PlusPlus::seed_from_u64(seed)`
    /// in the order of the module docs. Returns the generator as it stands after those draws
    /// (the initial readout continues the stream), or None, with nothing changed, when these
    /// tables cannot be the ones of `seed` (impossible sizes, or tables fixed at build time
    /// for another seed).
    fn draw(&mut self, seed: u64) -> Option<Xoshiro128PlusPlus>;
    /// The unscaled spectral radius with neurons 0..n_exc excitatory, when it is known without
    /// power iteration (tables computed at build time); None otherwise.
    fn known_spectral_radius(&self, _n_exc: usize) -> Option<f32> {
        None
    }
    /// Whether `draw(seed)` can succeed, asked before anything is changed (e.g. by
    /// `Network::verify` on a saved blob). True for any seed unless the tables are fixed.
    fn accepts_seed(_seed: u64) -> bool {
        true
    }
    /// Whether a network on these tables may have neurons 0..n_exc excitatory, asked before
    /// anything is changed (by init, and by `Network::verify` on a saved blob). True for any
    /// count unless the tables know the spectral radius of some counts only and must not run
    /// the power iteration for the others (the C library built without its feature
    /// `inhibitory-ratios`, so that its firmware does not carry the iteration).
    fn accepts_excitatory_count(_n_exc: usize) -> bool {
        true
    }
    /// The input synapses as one dense row of weight levels per channel over the neurons
    /// (0.0 where the channel has no synapse), if these tables keep them (see
    /// `crate::dense`). The step then adds a channel's currents in one vector pass.
    fn dense_inputs(&self) -> Option<&[[f32; N]; M]> {
        None
    }
}

/// Tables held in the value itself: the reservoir of any seed, drawn at init.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct OwnedTables<const N: usize, const M: usize, const F: usize, const FI: usize> {
    pub targets: [[u16; F]; N],
    pub weights: [[u16; F]; N],
    pub input_targets: [[u16; FI]; M],
    pub input_weights: [[u16; FI]; M],
}

/// For tests: tables held in the value that, like tables fixed at build time, are those of one
/// seed ([`OneSeed::SEED`]) only, and that (like the C library's without its inhibitory
/// ratios) take only the excitatory count of the default configuration.
#[cfg(test)]
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct OneSeed<const N: usize, const M: usize, const F: usize, const FI: usize>(
    OwnedTables<N, M, F, FI>,
);

#[cfg(test)]
impl<const N: usize, const M: usize, const F: usize, const FI: usize> OneSeed<N, M, F, FI> {
    /// The one seed these tables accept.
    pub(crate) const SEED: u64 = 1;
}

#[cfg(test)]
impl<const N: usize, const M: usize, const F: usize, const FI: usize> Tables<N, M, F, FI>
    for OneSeed<N, M, F, FI>
{
    const ZEROED: Self = OneSeed(OwnedTables::ZEROED);
    type Target = u16;
    fn targets(&self) -> &[[u16; F]; N] {
        &self.0.targets
    }
    fn weights(&self) -> &[[u16; F]; N] {
        &self.0.weights
    }
    fn input_targets(&self) -> &[[u16; FI]; M] {
        &self.0.input_targets
    }
    fn input_weights(&self) -> &[[u16; FI]; M] {
        &self.0.input_weights
    }
    fn draw(&mut self, seed: u64) -> Option<Xoshiro128PlusPlus> {
        if Self::accepts_seed(seed) {
            self.0.draw(seed)
        } else {
            None
        }
    }
    fn accepts_seed(seed: u64) -> bool {
        seed == Self::SEED
    }
    fn accepts_excitatory_count(n_exc: usize) -> bool {
        n_exc == crate::Config::default().excitatory_count(N)
    }
}

/// True when the sizes can be built: F < N, FI <= N, N fits the 16-bit targets.
pub(crate) const fn sizes_ok(n: usize, m: usize, f: usize, fi: usize) -> bool {
    n >= 2 && f < n && fi <= n && n <= u16::MAX as usize + 1 && m >= 1
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize> OwnedTables<N, M, F, FI> {
    /// Draws the tables from `rng`: recurrent synapses neuron by neuron, then the input
    /// synapses channel by channel. The caller has checked `sizes_ok`.
    fn fill(&mut self, rng: &mut Xoshiro128PlusPlus) {
        for (j, (t, w)) in self
            .targets
            .iter_mut()
            .zip(self.weights.iter_mut())
            .enumerate()
        {
            distinct_indices(rng, N, Some(j), t);
            w.iter_mut().for_each(|q| *q = weight_level(rng));
        }
        for (t, w) in self
            .input_targets
            .iter_mut()
            .zip(self.input_weights.iter_mut())
        {
            distinct_indices(rng, N, None, t);
            w.iter_mut().for_each(|q| *q = weight_level(rng));
        }
    }
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize> Tables<N, M, F, FI>
    for OwnedTables<N, M, F, FI>
{
    const ZEROED: Self = OwnedTables {
        targets: [[0; F]; N],
        weights: [[0; F]; N],
        input_targets: [[0; FI]; M],
        input_weights: [[0; FI]; M],
    };
    type Target = u16;
    fn targets(&self) -> &[[u16; F]; N] {
        &self.targets
    }
    fn weights(&self) -> &[[u16; F]; N] {
        &self.weights
    }
    fn input_targets(&self) -> &[[u16; FI]; M] {
        &self.input_targets
    }
    fn input_weights(&self) -> &[[u16; FI]; M] {
        &self.input_weights
    }
    fn draw(&mut self, seed: u64) -> Option<Xoshiro128PlusPlus> {
        if !sizes_ok(N, M, F, FI) {
            return None;
        }
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(seed);
        self.fill(&mut rng);
        Some(rng)
    }
}

/// The fixed reservoir: its tables (type `T`, owned by default) and the scalars derived from
/// them and the configuration.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Reservoir<
    const N: usize,
    const M: usize,
    const F: usize,
    const FI: usize,
    T = OwnedTables<N, M, F, FI>,
> {
    pub tables: T,
    /// Neurons 0..n_exc are excitatory.
    pub n_exc: u32,
    /// Spectral radius of the unscaled recurrent matrix (weights q / 65535), as estimated.
    pub raw_spectral_radius: f32,
    /// Current per recurrent weight level: gain * (target radius / raw radius) / 65535.
    pub recurrent_scale: f32,
    /// Current per input weight level and unit of input: gain / 65535.
    pub input_scale: f32,
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T> Reservoir<N, M, F, FI, T> {
    /// Feeds the scalars init computed to the CRC of the slow-changing state
    /// (`fields::slow_crc`); the tables are the seed's, in flash or rebuilt by a load.
    pub(crate) fn digest(&self, d: &mut crate::fields::Digest<'_>) {
        use crate::fields::Scalar;
        self.n_exc.digest(d);
        for x in [
            self.raw_spectral_radius,
            self.recurrent_scale,
            self.input_scale,
        ] {
            x.digest(d);
        }
    }
}

/// A uniform index in 0..n from one 32-bit draw (multiply-shift; bias below n / 2^32).
pub(crate) fn uniform_index(rng: &mut Xoshiro128PlusPlus, n: usize) -> usize {
    ((rng.next_u32() as u64 * n as u64) >> 32) as usize
}

/// A weight level in 0..=65535 from one 32-bit draw.
pub(crate) fn weight_level(rng: &mut Xoshiro128PlusPlus) -> u16 {
    (rng.next_u32() >> 16) as u16
}

/// Fills `out` with distinct indices in 0..n, none equal to `exclude`.
/// The caller guarantees `out.len() < n` (or `<= n` with no exclusion).
fn distinct_indices(
    rng: &mut Xoshiro128PlusPlus,
    n: usize,
    exclude: Option<usize>,
    out: &mut [u16],
) {
    let mut filled = 0;
    while filled < out.len() {
        let r = uniform_index(rng, n);
        let taken = out[..filled].iter().any(|&t| t as usize == r);
        if Some(r) != exclude && !taken {
            out[filled] = r as u16;
            filled += 1;
        }
    }
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize> Reservoir<N, M, F, FI> {
    /// Draws owned tables from `rng` and scales the recurrent matrix to `spectral_radius`.
    /// Returns None when the sizes cannot be built.
    pub fn generate(
        rng: &mut Xoshiro128PlusPlus,
        n_exc: usize,
        spectral_radius: f32,
        recurrent_gain: f32,
        input_gain: f32,
    ) -> Option<Self> {
        if !Self::SIZES_OK {
            return None;
        }
        let mut r = Self::zeroed();
        r.tables.fill(rng);
        r.scale(n_exc, spectral_radius, recurrent_gain, input_gain);
        Some(r)
    }
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Reservoir<N, M, F, FI, T>
{
    /// True when the sizes can be built: F < N, FI <= N, N fits the 16-bit targets.
    pub const SIZES_OK: bool = sizes_ok(N, M, F, FI);

    /// A reservoir with zero scalars and tables not yet drawn; not usable until a network's `init` builds it.
    pub const fn zeroed() -> Self {
        Reservoir {
            tables: T::ZEROED,
            n_exc: 0,
            raw_spectral_radius: 0.0,
            recurrent_scale: 0.0,
            input_scale: 0.0,
        }
    }

    /// Makes this the reservoir of a network's configuration, checked for M objects: the
    /// tables of its seed (see `Tables::draw`), neurons `0..config.excitatory_count(N)`
    /// excitatory, the recurrent matrix scaled to its spectral radius, and its gains. Returns
    /// the generator after the table draws and that excitatory count; `Error::Config`, with
    /// nothing changed, for a configuration out of range, impossible sizes, tables that
    /// cannot be those of its seed, or an excitatory count the tables do not accept
    /// (`Tables::accepts_excitatory_count`).
    pub(crate) fn build_for(
        &mut self,
        config: &crate::Config,
    ) -> Result<(Xoshiro128PlusPlus, usize), crate::Error> {
        config.validate(M)?;
        let n_exc = config.excitatory_count(N);
        if !Self::SIZES_OK || !T::accepts_excitatory_count(n_exc) {
            return Err(crate::Error::Config);
        }
        let rng = self.tables.draw(config.seed).ok_or(crate::Error::Config)?;
        self.scale(
            n_exc,
            config.spectral_radius,
            config.recurrent_gain,
            config.input_gain,
        );
        Ok((rng, n_exc))
    }

    /// Sets the scalars for the tables in place.
    fn scale(&mut self, n_exc: usize, spectral_radius: f32, recurrent_gain: f32, input_gain: f32) {
        self.n_exc = n_exc.min(N) as u32;
        self.input_scale = input_gain / WEIGHT_LEVELS;
        self.raw_spectral_radius = match self.tables.known_spectral_radius(self.n_exc as usize) {
            Some(radius) => radius,
            None => self.estimate_spectral_radius(),
        };
        self.recurrent_scale = if self.raw_spectral_radius > 0.0 {
            recurrent_gain * (spectral_radius / self.raw_spectral_radius) / WEIGHT_LEVELS
        } else {
            0.0
        };
    }

    fn is_excitatory(&self, j: usize) -> bool {
        j < self.n_exc as usize
    }

    /// The signed weight of synapse k of neuron j, in [-1, 1].
    pub fn weight(&self, j: usize, k: usize) -> f32 {
        let q = self.tables.weights()[j][k] as f32 / WEIGHT_LEVELS;
        if self.is_excitatory(j) {
            q
        } else {
            -q
        }
    }

    /// y = W x for the unscaled recurrent matrix (W[post][pre] = weight of pre's synapse).
    fn multiply(&self, x: &[f32; N], y: &mut [f32; N]) {
        y.fill(0.0);
        for (j, &xj) in x.iter().enumerate() {
            for (k, &t) in self.tables.targets()[j].iter().enumerate() {
                if let Some(yt) = y.get_mut(t.index()) {
                    *yt += self.weight(j, k) * xj;
                }
            }
        }
    }

    /// The spectral radius of the unscaled recurrent matrix, without allocation: the mean
    /// growth rate of power iteration, exp(mean ln(|W x| / |x|)), after a burn-in. The growth
    /// rate converges to the spectral radius even when the dominant eigenvalues are a complex
    /// pair (where the iterate itself never settles). The host test compares it with
    /// nalgebra's eigenvalues. Never inlined: it runs once, at init, and its 1.2 KiB of
    /// vectors must not enlarge the stack frame of the code that calls it and usually skips
    /// it (tables with a precomputed radius).
    #[inline(never)]
    pub fn estimate_spectral_radius(&self) -> f32 {
        let mut x = [0.0f32; N];
        let mut y = [0.0f32; N];
        // A fixed, non-symmetric start vector (deterministic; not orthogonal to anything in
        // particular).
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = 1.0 + (i % 7) as f32 / 7.0;
        }
        normalise(&mut x);
        let mut log_growth = 0.0f32;
        for it in 0..POWER_BURN_IN + POWER_ITERATIONS {
            self.multiply(&x, &mut y);
            let norm = normalise(&mut y);
            if norm <= 0.0 || !norm.is_finite() {
                return 0.0; // nilpotent (or degenerate) matrix
            }
            if it >= POWER_BURN_IN {
                log_growth += libm::logf(norm);
            }
            core::mem::swap(&mut x, &mut y);
        }
        libm::expf(log_growth / POWER_ITERATIONS as f32)
    }

    /// Integer recurrent drive of the next step: adds to `acc` (cleared by the step's
    /// [`take_currents_q`](Self::take_currents_q)) +-q over the synapses of the neurons in
    /// `fired`.
    pub(crate) fn push_spikes(&self, fired: &[u16], acc: &mut [i32; N]) {
        for &j in fired {
            self.push(j as usize, acc);
        }
    }

    /// Adds neuron j's spike to the integer drive `acc`: +-q at each of its targets (an index
    /// out of range is ignored). Integer sums do not depend on the order of the spikes; they
    /// wrap (as release builds always did) rather than panic, which no size reaches.
    #[inline]
    pub(crate) fn push(&self, j: usize, acc: &mut [i32; N]) {
        let (Some(targets), Some(weights)) =
            (self.tables.targets().get(j), self.tables.weights().get(j))
        else {
            return;
        };
        let excitatory = self.is_excitatory(j);
        for (&t, &q) in targets.iter().zip(weights) {
            if let Some(a) = acc.get_mut(t.index()) {
                *a = if excitatory {
                    a.wrapping_add(q as i32)
                } else {
                    a.wrapping_sub(q as i32)
                };
            }
        }
    }

    /// Input currents of this step: the recurrent drive plus each input channel's STO value
    /// through its synapses. `sto` holds one value per object in use.
    ///
    /// Each input synapse adds `q * (sto * input_scale)` to its target, channel after
    /// channel and synapse after synapse, as a plain loop would. The products of a run of
    /// synapses are formed together first (a vector conversion and multiply); the
    /// additions, the only place where order matters, stay in that order. (The reference
    /// for the tests and the docs: the step runs `take_currents`.)
    #[cfg(test)]
    pub(crate) fn currents(&self, acc: &[i32; N], sto: &[f32], current: &mut [f32; N]) {
        for (c, &a) in current.iter_mut().zip(acc) {
            *c = a as f32 * self.recurrent_scale;
        }
        self.add_inputs(sto, current, false);
    }

    /// [`currents`](Self::currents) for the step itself: it also clears `acc` for the next
    /// step's drive, and it skips the input channels whose current per
    /// weight level is zero. Skipping them is exact for the step: every product of such a
    /// channel is a zero, and adding a zero to a current changes nothing but, possibly, the
    /// sign of a zero current (-0 + +0 = +0). The sign of a zero current is never seen:
    /// `neuron::izhikevich` only adds the current to X = ((0.04 v + 5) v + 140) - u, and X is
    /// never -0 (w + 140 is never -0, so neither is (w + 140) - u), so X + (+0) and X + (-0)
    /// are the same value, bit for bit, whatever X is. During rest and for objects out of
    /// sight STO is exactly zero, so most channels are skipped most of the time.
    ///
    /// The currents are returned as a new array, written once (no clear before).
    pub(crate) fn take_currents(&self, acc: &mut [i32; N], sto: &[f32]) -> [f32; N] {
        let scale = self.recurrent_scale;
        // Without a vector unit `acc` is cleared as it is read (a store more per neuron, not a
        // second pass); on hosts by a pass of its own, a few vector stores.
        let mut current = if crate::neuron::SCALAR {
            core::array::from_fn(|j| core::mem::take(&mut acc[j]) as f32 * scale)
        } else {
            let current = core::array::from_fn(|j| acc[j] as f32 * scale);
            acc.fill(0);
            current
        };
        self.add_inputs(sto, &mut current, true);
        current
    }

    /// Adds each input channel's synaptic currents to `current`, in channel and synapse
    /// order; with `skip_zero`, channels whose current per level is +-0 are skipped (see
    /// `take_currents`), and tables with dense rows (`Tables::dense_inputs`) add each channel
    /// in one pass over the neurons.
    ///
    /// The dense pass gives the same currents bit for bit. A neuron that the channel reaches
    /// gets the same product, `q as f32 * per_level`, added in the same channel order (a
    /// channel reaches a neuron at most once, so the order within a channel does not
    /// matter). Every other neuron gets `0.0 * per_level`, a zero (per_level is finite:
    /// checked), which changes its current at most in the sign of a zero, and that sign is
    /// never seen (see `take_currents`). So the pass is taken only with `skip_zero`, in the
    /// step.
    #[inline(always)]
    fn add_inputs(&self, sto: &[f32], current: &mut [f32; N], skip_zero: bool) {
        let dense = if skip_zero {
            self.tables.dense_inputs()
        } else {
            None
        };
        for (channel, ((&s, targets), weights)) in sto
            .iter()
            .zip(self.tables.input_targets())
            .zip(self.tables.input_weights())
            .enumerate()
        {
            let per_level = s * self.input_scale;
            if skip_zero && per_level == 0.0 {
                continue;
            }
            if let Some(row) = dense.and_then(|rows| rows.get(channel)) {
                if per_level.is_finite() {
                    for (c, &q) in current.iter_mut().zip(row) {
                        *c += q * per_level;
                    }
                    continue;
                }
            }
            if crate::neuron::SCALAR {
                // Without a vector unit, each product where it is added: the same products
                // and additions, in the same order, without the array between them.
                for (&t, &q) in targets.iter().zip(weights) {
                    if let Some(c) = current.get_mut(t.index()) {
                        *c += q as f32 * per_level;
                    }
                }
                continue;
            }
            // The products first, all together (a vector conversion and multiply), then
            // the additions, one by one in synapse order.
            let mut add = [0.0f32; FI];
            for (x, &q) in add.iter_mut().zip(weights) {
                *x = q as f32 * per_level;
            }
            for (&t, &x) in targets.iter().zip(&add) {
                if let Some(c) = current.get_mut(t.index()) {
                    *c += x;
                }
            }
        }
    }

    /// [`currents`](Self::currents) in Q16.16 (the integer twin): the recurrent drive `acc`
    /// (weight levels) times the recurrent scale, then each input channel's STO (Q23.8)
    /// through its synapses, each current saturated at +-`bounds::CURRENT`. The scales are
    /// the f32 ones with 16 significant bits (`Coef::of`, integer operations only), so every
    /// product is of a 32-bit value by a 16-bit factor (`q::mul16`, two 16 x 16-bit products):
    /// - recurrent: the drive (|acc| <= in-degree * 65535, below 2^24 for N up to 256) by
    ///   the current per level in Q16.16 (about 20 / 65535 / raw radius, a factor near 5-10
    ///   there), saturated to i32 and clamped;
    /// - input: STO (|s| <= 1e4 px/s, 2.56e6 in Q23.8) by the current per level in Q16.32
    ///   (0.05 / 65535 per px/s: |per level| <= 7.6e-3, 3.3e7, below 2^25 at the default
    ///   gain), then each synapse's level q < 2^16 by that: round(q per_level / 2^16), two
    ///   16 x 16-bit products, exact. A per-level current of 0.5 or more (an input gain some
    ///   65 times the default at full STO) does not fit Q16.32 in i32; such a channel takes
    ///   the wide branch, Q16.16 per level, whose products q * per_level saturate.
    ///
    /// As [`take_currents`](Self::take_currents), it clears `acc` as it reads it, for the
    /// next step's drive.
    pub(crate) fn take_currents_q(
        &self,
        acc: &mut [i32; N],
        input: &[i32],
        current: &mut [i32; N],
    ) {
        let recurrent = Coef::of(self.recurrent_scale, V_FRAC);
        // STO (Q23.8) * scale -> current per weight level in Q16.32 (16 extra bits).
        let input_scale = Coef::of(self.input_scale, V_FRAC + 16 - STO_FRAC);
        // Most neurons receive no spike in a step: a drive of 0 gives a current of 0
        // whatever the scale, and leaves both arrays as they are.
        current.fill(0);
        // A recurrent scale of 1 or more (the default configuration's is near 5-10) is
        // taken by `apply_widening`, without the match on its shift; a smaller one (a
        // recurrent gain or spectral radius far below the default's) by `apply_cold`, out
        // of line.
        let widens = recurrent.widens();
        for (c, a) in current.iter_mut().zip(acc.iter_mut()) {
            if *a != 0 {
                let a = core::mem::take(a);
                let y = if widens {
                    recurrent.apply_widening(a)
                } else {
                    recurrent.apply_cold(a)
                };
                *c = y.clamp(-CURRENT_Q, CURRENT_Q);
            }
        }
        for ((&s, targets), weights) in input
            .iter()
            .zip(self.tables.input_targets())
            .zip(self.tables.input_weights())
        {
            let per_level = input_scale.apply(s);
            if per_level == 0 {
                continue;
            }
            if per_level.unsigned_abs() >= i32::MAX as u32 {
                self.add_wide(s, targets, weights, current);
                continue;
            }
            let mut add = |t: &T::Target, q: u16| {
                if let Some(c) = current.get_mut(t.index()) {
                    *c = c.saturating_add(mul16_round(per_level, q as u32));
                }
            };
            // Eight synapses an iteration, written out: optimised for speed the compiler
            // unrolls the loop so itself, optimised for size (the `small` profile) it would
            // not, and the loop's counters and the registers they take would cost the M0
            // about 5 instructions a synapse. The same additions in the same order.
            let (t8, t_rest) = targets.as_chunks::<8>();
            let (w8, w_rest) = weights.as_chunks::<8>();
            for ([t0, t1, t2, t3, t4, t5, t6, t7], [q0, q1, q2, q3, q4, q5, q6, q7]) in
                t8.iter().zip(w8)
            {
                add(t0, *q0);
                add(t1, *q1);
                add(t2, *q2);
                add(t3, *q3);
                add(t4, *q4);
                add(t5, *q5);
                add(t6, *q6);
                add(t7, *q7);
            }
            for (t, &q) in t_rest.iter().zip(w_rest) {
                add(t, q);
            }
        }
    }

    /// The wide branch of [`take_currents_q`](Self::take_currents_q): one channel's synaptic
    /// currents, q * (STO * scale in Q16.16 per level), each product saturated to i32.
    #[cold]
    #[inline(never)]
    fn add_wide(
        &self,
        s: i32,
        targets: &[T::Target; FI],
        weights: &[u16; FI],
        current: &mut [i32; N],
    ) {
        let per_level = Coef::of(self.input_scale, V_FRAC - STO_FRAC).apply(s);
        for (&t, &q) in targets.iter().zip(weights) {
            if let Some(c) = current.get_mut(t.index()) {
                let (p, r) = mul16(per_level, q as u32);
                let add = if (-(1 << 15)..1 << 15).contains(&p) {
                    (p << 16) + r as i32
                } else if p < 0 {
                    i32::MIN
                } else {
                    i32::MAX
                };
                *c = c.saturating_add(add);
            }
        }
    }
}

/// Scales x to unit Euclidean norm and returns the norm it had.
fn normalise<const N: usize>(x: &mut [f32; N]) -> f32 {
    let norm = libm::sqrtf(x.iter().map(|v| v * v).sum());
    if norm > 0.0 && norm.is_finite() {
        let inv = 1.0 / norm;
        x.iter_mut().for_each(|v| *v *= inv);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    type R = Reservoir<150, 8, 16, 32>;

    fn build(seed: u64) -> R {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(seed);
        R::generate(&mut rng, 94, 1.0, 20.0, 0.05).unwrap()
    }

    #[test]
    #[cfg_attr(miri, ignore)] // builds several reservoirs: too long interpreted
    fn same_seed_same_network_other_seed_other_network() {
        assert_eq!(build(7), build(7));
        assert_ne!(build(7).tables.targets, build(8).tables.targets);
    }

    #[test]
    #[cfg_attr(miri, ignore)] // builds several reservoirs: too long interpreted
    fn synapses_are_distinct_and_never_self() {
        let r = build(3);
        for (j, t) in r.tables.targets.iter().enumerate() {
            for (a, &x) in t.iter().enumerate() {
                assert_ne!(x as usize, j);
                assert!((x as usize) < 150);
                assert!(t[..a].iter().all(|&y| y != x));
            }
        }
        for t in &r.tables.input_targets {
            for (a, &x) in t.iter().enumerate() {
                assert!(t[..a].iter().all(|&y| y != x));
            }
        }
    }

    #[test]
    fn dale_sign_and_range() {
        let r = build(5);
        assert!((0..16).all(|k| r.weight(0, k) >= 0.0));
        assert!((0..16).all(|k| r.weight(149, k) <= 0.0));
        assert!((0..150).all(|j| (0..16).all(|k| r.weight(j, k).abs() <= 1.0)));
    }

    #[test]
    fn propagation_sums_signed_levels() {
        let r = build(9);
        let mut acc = [0i32; 150];
        r.push_spikes(&[0, 149], &mut acc);
        let mut expect = [0i32; 150];
        for k in 0..16 {
            expect[r.tables.targets[0][k] as usize] += r.tables.weights[0][k] as i32;
            expect[r.tables.targets[149][k] as usize] -= r.tables.weights[149][k] as i32;
        }
        assert_eq!(acc, expect);
        // An index out of range is ignored, not a panic.
        let mut acc = [0i32; 150];
        r.push_spikes(&[u16::MAX], &mut acc);
        assert_eq!(acc, [0; 150]);
    }

    #[test]
    fn the_steps_currents_are_the_reference_ones() {
        let r = build(9);
        let mut acc = [0i32; 150];
        r.push_spikes(&[0, 3, 149], &mut acc);
        let sto = [120.0, 0.0, -35.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut reference = [0.0f32; 150];
        r.currents(&acc, &sto, &mut reference);
        let mut taken = acc;
        let step = r.take_currents(&mut taken, &sto);
        assert_eq!(taken, [0; 150], "the step clears the drive");
        // Equal as values: a skipped silent channel may leave a zero current's sign.
        assert!(reference.iter().zip(&step).all(|(x, y)| x == y));
        assert!(reference.iter().any(|&x| x != 0.0));
    }

    /// Tables that take one excitatory count only (as the C library's without its inhibitory
    /// ratios) refuse a configuration of another, before anything is changed, and decide on
    /// the count, not on the ratio.
    #[test]
    #[cfg_attr(miri, ignore)] // builds several reservoirs: too long interpreted
    fn an_excitatory_count_the_tables_refuse_changes_nothing() {
        use crate::{Config, Error, FixedNetwork};
        type OneCount = FixedNetwork<150, 8, 16, 32, OneSeed<150, 8, 16, 32>>;
        let paper = Config {
            seed: OneSeed::<150, 8, 16, 32>::SEED,
            ..Config::default()
        };
        let mut net = OneCount::new(&paper).unwrap();
        let before = net.clone();
        let other = Config {
            inhibitory_ratio: 1.5,
            ..paper
        };
        assert_ne!(other.inhibitory_count(150), paper.inhibitory_count(150));
        assert_eq!(net.init(&other), Err(Error::Config));
        assert!(net == before, "a refused init changed the network");
        // Another ratio that gives the same count is taken.
        let near = Config {
            inhibitory_ratio: 0.602,
            ..paper
        };
        assert_eq!(near.inhibitory_count(150), paper.inhibitory_count(150));
        assert_eq!(net.init(&near), Ok(()));
        // Owned tables take any count.
        assert!(FixedNetwork::<150, 8, 16, 32>::new(&other).is_ok());
    }

    #[test]
    fn impossible_sizes_are_refused() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(1);
        assert!(Reservoir::<4, 1, 4, 2>::generate(&mut rng, 2, 1.0, 1.0, 1.0).is_none());
        assert!(Reservoir::<4, 1, 2, 5>::generate(&mut rng, 2, 1.0, 1.0, 1.0).is_none());
    }
}
