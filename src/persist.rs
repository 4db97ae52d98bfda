//! Saving and restoring the learned state: a fixed little-endian blob with a CRC-32.
//!
//! A robot learns for minutes and is then switched off; the blob carries everything that
//! learning and stepping changed, so that a restored network continues bit for bit as the
//! original would have. The fixed reservoir is not stored: it is rebuilt from the seed.
//! Both arithmetics are saved: the f32 [`Network`] and the fixed-point [`FixedNetwork`] (on
//! any tables, the C ABI's flash tables included), each in its own representation; the arithmetic word at
//! offset 12 says which a blob holds.
//!
//! # Layout (format version 2; every field little-endian)
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `"aLSb"` (0x62534C61 as u32) |
//! | 4 | 4 | format version ([`FORMAT_VERSION`]; separate from the library version) |
//! | 8 | 4 | total length of the blob in bytes, CRC included |
//! | 12 | 4 | u32 arithmetic: [`ARITHMETIC_F32`] (0) or [`ARITHMETIC_FIXED`] (1), the values of `ALSM_ARITHMETIC_*` |
//! | 16 | 16 | u32 neuron count N, object count n, fan-out F, input fan-out FI |
//! | 32 | 8 | u64 seed |
//! | 40 | 16 | u32 LR setting, CL setting, tf, rule options (`rule::bits`) |
//! | 56 | 28 | f32 eta, Cu, inhibitory ratio, spectral radius, recurrent gain, input gain, readout init |
//! | 84 | 72 | f32 model constants of the build ([`model_constants`]): RS and FS a, b, c, d; V_PEAK; V_REST; the seven `bounds`; `rule::DECAY_PER_UNIT_LEAK` |
//! | 156 | 20 | u32 t, i32 target (-1 unknown), then leak, Omega(IN), Omega(OUT) (f32; fixed: u32 Q24.8, Q16.16, Q16.16) |
//! | 176 | 32 | u64 steps, u64 spikes, u32 rewards PosKnown, NegKnown, AllNeg, peak charge (f32; fixed: u32 Q24.8) |
//! | 208 | 16 N | v[N], u[N] (f32; fixed: i32 Q16.16), i32 recurrent drive[N], charge[N] (f32; fixed: u32 Q24.8) |
//! | . | 4 n N (fixed: 8 n N) | W_o, neuron by neuron: W_o(0, j) .. W_o(n-1, j) for j = 0..N (f32; fixed: i64 Q31.32) |
//! | . | 4 n (fixed: 8 n) | OUT[n] (f32; fixed: i64 Q31.32) |
//! | . | 4 n | STO summed since the last reward[n] (`rule::bits::REACH_AMBIGUITY`; f32; fixed: i32 Q23.8) |
//! | . | 4 | CRC-32 (ISO-HDLC, as zlib) of every byte before it |
//!
//! The size is [`blob_size`]`(N, n)` = 212 + 16 N + 4 n (N + 2) for f32, and
//! [`fixed_blob_size`]`(N, n)` = 212 + 16 N + 4 n (2 N + 3) for fixed point (its W_o and OUT are
//! 64-bit). Neither network has a random generator after init (the generator is used only to
//! draw the reservoir and the initial readout), so there is none to store.
//!
//! # Loading
//! [`Network::load`] and [`FixedNetwork::load`] check the blob completely before they change
//! anything: on any error the network is untouched. A network refuses a blob of the other
//! arithmetic, of other sizes, of settings it does not know, of other model constants, or
//! (for a network whose reservoir tables are fixed at build time, such as the C ABI's
//! networks on flash) of another seed or of an excitatory count that the tables do not take
//! ([`PersistError::Incompatible`]): the next steps would not be the ones the saving build
//! would have taken. Values outside the documented bounds (see [`crate::invariant`]) are
//! refused even under a valid CRC ([`PersistError::Corrupt`]).
//! A buffer longer than the blob is accepted (a flash slot is usually larger); the bytes
//! after the blob's length are ignored. The C ABI's `alsm_load` reads the arithmetic word
//! ([`stored_arithmetic`]) and restores whichever arithmetic the blob holds.
//!
//! A change of this layout, of the fixed-point formats, or of how the reservoir is generated
//! from the seed, must bump [`FORMAT_VERSION`]. The rounding of the fixed-point step is not
//! part of the format: the step's move to 32-bit products kept every stored format, so a
//! blob saved before it reads as the same state and continues under the new rounding. Version 1 (f32 only, without the arithmetic
//! word) is no longer read: its blobs are refused with [`PersistError::FormatVersion`].

use crate::config::{bounds, Config, EXCITATORY, INHIBITORY, V_PEAK, V_REST};
use crate::fields::{Fields, Load, Save};
use crate::q::{CHARGE_FRAC, OMEGA_FRAC, STO_FRAC, V_FRAC, W_FRAC};
use crate::reservoir::Tables;
use crate::schedule::{ClSetting, LrSetting};
use crate::{FixedNetwork, Learner, Network};
use crc::{Crc, CRC_32_ISO_HDLC};

/// The blob's magic number, the bytes `"aLSb"`.
pub const MAGIC: u32 = u32::from_le_bytes(*b"aLSb");
/// The on-disk format version, as littlefs keeps `LFS_DISK_VERSION` apart from its version.
/// 2: the arithmetic word and fixed-point blobs (1 was f32 only).
pub const FORMAT_VERSION: u32 = 2;
/// Bytes of magic, format version and length: the least a buffer must hold to be read.
pub const PREFIX_SIZE: usize = 12;
/// The arithmetic word of a blob of the f32 [`Network`] (`ALSM_ARITHMETIC_F32`).
pub const ARITHMETIC_F32: u32 = 0;
/// The arithmetic word of a blob of the fixed-point [`FixedNetwork`] (`ALSM_ARITHMETIC_FIXED`).
pub const ARITHMETIC_FIXED: u32 = 1;
/// Bytes of the blob that do not depend on the sizes (prefix, arithmetic, configuration,
/// constants, scalars, statistics, CRC).
const FIXED_SIZE: usize = 212;
/// Number of model constants recorded.
const MODEL_CONSTANTS: usize = 18;

// The fixed-point blob stores the values in these formats: changing one changes the format.
const _: () = assert!(
    V_FRAC == 16 && STO_FRAC == 8 && CHARGE_FRAC == 8 && W_FRAC == 32 && OMEGA_FRAC == 16,
    "a fixed-point format changed: bump FORMAT_VERSION and update the layout"
);

/// The CRC-32 used by the blob (the ISO-HDLC polynomial of zlib, Ethernet and PNG).
pub(crate) static CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// Size in bytes of the f32 blob of a network of `neurons` neurons and `objects` objects in
/// use.
pub const fn blob_size(neurons: usize, objects: usize) -> usize {
    FIXED_SIZE + 16 * neurons + 4 * objects * (neurons + 2)
}

/// Size in bytes of the fixed-point blob of a network of `neurons` neurons and `objects`
/// objects in use (W_o and OUT are 64-bit).
pub const fn fixed_blob_size(neurons: usize, objects: usize) -> usize {
    FIXED_SIZE + 16 * neurons + 4 * objects * (2 * neurons + 3)
}

/// The arithmetic word of a blob ([`ARITHMETIC_F32`] or [`ARITHMETIC_FIXED`] in a valid
/// one), read without any check: which network's `load` to give the blob to. None for a
/// buffer too short to hold it. The load itself checks everything, this word included.
pub fn stored_arithmetic(buf: &[u8]) -> Option<u32> {
    buf.get(PREFIX_SIZE..)
        .and_then(|s| s.first_chunk::<4>())
        .map(|b| u32::from_le_bytes(*b))
}

/// Why a save or a load was refused. A refused call changes nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PersistError {
    /// Save: the buffer is smaller than the blob. Load: the buffer is shorter than
    /// [`PREFIX_SIZE`], too short to be read at all.
    BufferTooSmall,
    /// The buffer is shorter than the length the blob declares.
    Truncated,
    /// The magic number is wrong: this is not a blob.
    BadMagic,
    /// The format version is not one this build reads.
    FormatVersion,
    /// The CRC-32 does not match the contents.
    Crc,
    /// The blob's configuration does not fit this build (sizes, settings, model constants, a
    /// seed other than that of the build's flash tables, or an excitatory count those tables
    /// do not take).
    Incompatible,
    /// Load: the CRC matches but the contents are inconsistent or a value is out of its
    /// bounds. Save: the state itself breaks an invariant (a fault in RAM), so that its blob
    /// would be refused.
    Corrupt,
}

impl core::fmt::Display for PersistError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PersistError::BufferTooSmall => "the buffer is too small",
            PersistError::Truncated => "the blob is shorter than its declared length",
            PersistError::BadMagic => "not a saved state (bad magic number)",
            PersistError::FormatVersion => "the blob's format version is not this build's",
            PersistError::Crc => "the blob's CRC-32 does not match",
            PersistError::Incompatible => "the blob's configuration does not fit this build",
            PersistError::Corrupt => "the blob is inconsistent or a value is out of bounds",
        })
    }
}

impl core::error::Error for PersistError {}

/// The model constants of this build, in blob order.
pub fn model_constants() -> [f32; MODEL_CONSTANTS] {
    [
        EXCITATORY.a,
        EXCITATORY.b,
        EXCITATORY.c,
        EXCITATORY.d,
        INHIBITORY.a,
        INHIBITORY.b,
        INHIBITORY.c,
        INHIBITORY.d,
        V_PEAK,
        V_REST,
        bounds::CURRENT,
        bounds::V_FLOOR,
        bounds::U,
        bounds::CHARGE,
        bounds::READOUT,
        bounds::INPUT,
        bounds::OUTPUT,
        crate::rule::DECAY_PER_UNIT_LEAK,
    ]
}

/// Sequential little-endian writes into a slice; writes past its end are dropped (the caller
/// sizes the slice exactly, so none are).
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

/// Writes a blob of `size` bytes into the start of `buf`: the body that `body` writes, then
/// the CRC-32 of it. On error (`buf` too short) `buf` is untouched.
fn write_blob(
    buf: &mut [u8],
    size: usize,
    body: impl FnOnce(&mut Writer<'_>),
) -> Result<usize, PersistError> {
    let blob = buf.get_mut(..size).ok_or(PersistError::BufferTooSmall)?;
    let (bytes, crc) = blob
        .split_last_chunk_mut::<4>()
        .ok_or(PersistError::BufferTooSmall)?;
    body(&mut Writer { buf: bytes, pos: 0 });
    *crc = CRC32.checksum(bytes).to_le_bytes();
    Ok(size)
}

impl Writer<'_> {
    pub(crate) fn bytes<const K: usize>(&mut self, b: [u8; K]) {
        if let Some(dst) = self
            .buf
            .get_mut(self.pos..)
            .and_then(|s| s.first_chunk_mut::<K>())
        {
            *dst = b;
        }
        self.pos = self.pos.saturating_add(K);
    }
    fn u32(&mut self, x: u32) {
        self.bytes(x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.bytes(x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.bytes(x.to_bits().to_le_bytes());
    }

    /// Everything before the state section: prefix, arithmetic, configuration, constants.
    fn header(&mut self, arithmetic: u32, size: usize, sizes: [usize; 4], c: &Config) {
        self.u32(MAGIC);
        self.u32(FORMAT_VERSION);
        self.u32(size as u32);
        self.u32(arithmetic);
        for x in sizes {
            self.u32(x as u32);
        }
        self.u64(c.seed);
        for x in [c.lr.index(), c.cl.index(), c.tf, c.rule.0] {
            self.u32(x);
        }
        for x in [
            c.eta,
            c.charge_unit,
            c.inhibitory_ratio,
            c.spectral_radius,
            c.recurrent_gain,
            c.input_gain,
            c.readout_init,
        ] {
            self.f32(x);
        }
        for x in model_constants() {
            self.f32(x);
        }
    }
}

/// Sequential little-endian reads from a slice; reads past its end give zeros (the length
/// is checked first, so none do).
#[derive(Clone, Copy)]
pub(crate) struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    pub(crate) fn bytes<const K: usize>(&mut self) -> [u8; K] {
        let b = self
            .buf
            .get(self.pos..)
            .and_then(|s| s.first_chunk::<K>())
            .copied()
            .unwrap_or([0; K]);
        self.pos = self.pos.saturating_add(K);
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.bytes())
    }
    fn f32(&mut self) -> f32 {
        f32::from_bits(self.u32())
    }
}

/// What the blob's header says, once every check before the state section has passed.
struct Header<'a> {
    config: Config,
    /// The state section: from the scalars to OUT.
    state: Reader<'a>,
}

/// The network type a blob is checked against.
pub(crate) struct Kind {
    arithmetic: u32,
    /// N, M (the most objects), F, FI.
    sizes: [usize; 4],
    /// The blob's size for N neurons and n objects.
    size: fn(usize, usize) -> usize,
    /// Whether the network's reservoir tables can be those of this seed.
    accepts_seed: fn(u64) -> bool,
    /// Whether they take this excitatory count (`Tables::accepts_excitatory_count`).
    accepts_excitatory_count: fn(usize) -> bool,
}

/// Every check up to the state section: length, magic, version, CRC, arithmetic,
/// configuration.
fn check_header<'a>(buf: &'a [u8], kind: &Kind) -> Result<Header<'a>, PersistError> {
    let mut r = Reader { buf, pos: 0 };
    if buf.len() < PREFIX_SIZE {
        return Err(PersistError::BufferTooSmall);
    }
    if r.u32() != MAGIC {
        return Err(PersistError::BadMagic);
    }
    if r.u32() != FORMAT_VERSION {
        return Err(PersistError::FormatVersion);
    }
    let declared = r.u32() as usize;
    if declared > buf.len() {
        return Err(PersistError::Truncated);
    }
    let blob = buf.get(..declared).ok_or(PersistError::Truncated)?;
    let (body, crc) = blob
        .split_last_chunk::<4>()
        .filter(|(body, _)| body.len() >= PREFIX_SIZE)
        .ok_or(PersistError::Corrupt)?;
    if CRC32.checksum(body) != u32::from_le_bytes(*crc) {
        return Err(PersistError::Crc);
    }
    let mut r = Reader {
        buf: body,
        pos: PREFIX_SIZE,
    };
    if r.u32() != kind.arithmetic {
        return Err(PersistError::Incompatible);
    }
    let [n_max, m_max, f_max, fi_max] = kind.sizes;
    let sizes = [r.u32(), r.u32(), r.u32(), r.u32()];
    let n = sizes[1] as usize;
    if sizes[0] as usize != n_max
        || sizes[2] as usize != f_max
        || sizes[3] as usize != fi_max
        || n == 0
        || n > m_max
    {
        return Err(PersistError::Incompatible);
    }
    let seed = r.u64();
    let lr = LrSetting::from_index(r.u32());
    let cl = ClSetting::from_index(r.u32());
    let tf = r.u32();
    let rule = crate::rule::Rule(r.u32());
    let (Some(lr), Some(cl)) = (lr, cl) else {
        return Err(PersistError::Incompatible);
    };
    let config = Config {
        n_objects: n,
        seed,
        lr,
        cl,
        tf,
        eta: r.f32(),
        charge_unit: r.f32(),
        inhibitory_ratio: r.f32(),
        spectral_radius: r.f32(),
        recurrent_gain: r.f32(),
        input_gain: r.f32(),
        readout_init: r.f32(),
        rule,
    };
    config
        .validate(m_max)
        .map_err(|_| PersistError::Incompatible)?;
    // Tables fixed at build time (flash) are those of one seed only.
    if !(kind.accepts_seed)(config.seed) {
        return Err(PersistError::Incompatible);
    }
    // Init would refuse it (`Reservoir::build_for`): refused here, before the load changes
    // anything.
    if !(kind.accepts_excitatory_count)(config.excitatory_count(n_max)) {
        return Err(PersistError::Incompatible);
    }
    for k in model_constants() {
        if r.f32().to_bits() != k.to_bits() {
            return Err(PersistError::Incompatible);
        }
    }
    if declared != (kind.size)(n_max, n) {
        return Err(PersistError::Corrupt);
    }
    Ok(Header { config, state: r })
}

/// A network type that saves and loads: its field list, the calls of [`Learner`], and its
/// blob's kind.
pub(crate) trait Persisted: Fields + Learner {
    /// What this network type writes and reads.
    const KIND: Kind;
}

impl Kind {
    /// The kind of blob of a network of arithmetic `arithmetic` and sizes N, M, F, FI on
    /// tables `T`, whose size for n objects is `size(N, n)`.
    const fn of<const N: usize, const M: usize, const F: usize, const FI: usize, T>(
        arithmetic: u32,
        size: fn(usize, usize) -> usize,
    ) -> Kind
    where
        T: Tables<N, M, F, FI>,
    {
        Kind {
            arithmetic,
            sizes: [N, M, F, FI],
            size,
            accepts_seed: T::accepts_seed,
            accepts_excitatory_count: T::accepts_excitatory_count,
        }
    }
}

/// The size of the blob `net` saves now.
pub(crate) fn save_size<S: Persisted>(net: &S) -> usize {
    (S::KIND.size)(S::KIND.sizes[0], net.objects())
}

/// Writes `net`'s blob (see the module docs) into the start of `buf` and returns its length.
/// On error `buf` is untouched.
pub(crate) fn save<S: Persisted>(net: &S, buf: &mut [u8]) -> Result<usize, PersistError> {
    // What load would refuse is not written: a fault in RAM is reported now, not at the
    // next boot, when the learning would be lost.
    net.check_shape()
        .and_then(|()| net.check_invariants())
        .map_err(|_| PersistError::Corrupt)?;
    let (n, size) = (net.objects(), save_size(net));
    let [neurons, _, f, fi] = S::KIND.sizes;
    write_blob(buf, size, |w| {
        w.header(S::KIND.arithmetic, size, [neurons, n, f, fi], &net.config());
        let Ok(()) = S::fields(&mut Save { net, w, n });
    })
}

/// The state section's values checked against their bounds, and stored into `net` when it
/// is given.
fn state_section<S: Persisted>(
    header: &Header<'_>,
    net: Option<&mut S>,
) -> Result<(), PersistError> {
    let mut r = header.state;
    let n = header.config.n_objects;
    S::fields(&mut Load { net, r: &mut r, n })
}

/// Restores `net` from a blob made by `save`, rebuilding the reservoir from the stored seed.
/// The blob is checked completely first: on error the network is untouched.
pub(crate) fn load<S: Persisted>(net: &mut S, buf: &[u8]) -> Result<(), PersistError> {
    let header = check_header(buf, &S::KIND)?;
    // Pass 1 checks every value; pass 2 (after init) stores them.
    state_section::<S>(&header, None)?;
    net.init(&header.config)
        .map_err(|_| PersistError::Incompatible)?;
    // Cannot fail: the same bytes passed the same checks in pass 1.
    state_section(&header, Some(net))
}

/// Checks a blob without loading it: Ok when `load` would accept it.
pub(crate) fn verify<S: Persisted>(buf: &[u8]) -> Result<(), PersistError> {
    state_section::<S>(&check_header(buf, &S::KIND)?, None)
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Persisted for Network<N, M, F, FI, T>
{
    const KIND: Kind = Kind::of::<N, M, F, FI, T>(ARITHMETIC_F32, blob_size);
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Persisted for FixedNetwork<N, M, F, FI, T>
{
    const KIND: Kind = Kind::of::<N, M, F, FI, T>(ARITHMETIC_FIXED, fixed_blob_size);
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Network<N, M, F, FI, T>
{
    /// The largest blob a network of these sizes saves (all M objects in use).
    pub const SAVE_MAX_SIZE: usize = blob_size(N, M);
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    FixedNetwork<N, M, F, FI, T>
{
    /// The largest blob a fixed-point network of these sizes saves (all M objects in use):
    /// the f32 layout, with every value in its fixed-point format.
    pub const SAVE_MAX_SIZE: usize = fixed_blob_size(N, M);
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::readout::Reward;
    use crate::Learner;
    use rand_core::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro128PlusPlus;

    type Small = Network<24, 3, 4, 4>;

    /// Fewer steps under miri, which interprets every instruction.
    const STEPS: usize = if cfg!(miri) { 100 } else { 10_000 };

    /// A learned network: random inputs, targets and rewards.
    fn learned<const N: usize, const M: usize, const F: usize, const FI: usize>(
        config: &Config,
        steps: usize,
        rng: &mut Xoshiro128PlusPlus,
    ) -> Network<N, M, F, FI> {
        let mut net = Network::<N, M, F, FI>::new(config).unwrap();
        drive(&mut net, steps, rng, |_, _| {});
        net
    }

    /// Steps `net` with random inputs, targets and rewards, calling `each` after every step.
    fn drive<L: Learner>(
        net: &mut L,
        steps: usize,
        rng: &mut Xoshiro128PlusPlus,
        mut each: impl FnMut(usize, &L),
    ) {
        let n = net.n_objects();
        let mut sto = [0.0f32; 8];
        for k in 0..steps {
            if rng.next_u32().is_multiple_of(200) {
                let t = rng.next_u32() as usize % (n + 1);
                net.set_target(if t == n { None } else { Some(t) }).unwrap();
            }
            for s in sto.iter_mut().take(n) {
                *s = (rng.next_u32() % 1000) as f32 - 300.0;
            }
            net.step(&sto[..n]).unwrap();
            if rng.next_u32().is_multiple_of(150) {
                let correct = rng.next_u32() as usize % n;
                match rng.next_u32() % 4 {
                    0 => net.reward(Reward::PosKnown, Some(correct)).unwrap(),
                    1 => net.reward(Reward::NegKnown, Some(correct)).unwrap(),
                    2 => net.reward(Reward::AllNeg, None).unwrap(),
                    _ => {
                        net.reward_auto(correct).unwrap();
                    }
                }
            }
            each(k, net);
        }
    }

    /// Equal in everything that matters: the whole struct, except the rows of OUT past the
    /// objects in use (accumulated but never read, and not stored).
    fn assert_same<const N: usize, const M: usize, const F: usize, const FI: usize>(
        a: &Network<N, M, F, FI>,
        b: &Network<N, M, F, FI>,
    ) {
        let (mut a, mut b) = (a.clone(), b.clone());
        let n = a.n_objects();
        for k in n..M {
            a.readout.out[k] = 0.0;
            b.readout.out[k] = 0.0;
        }
        assert!(a == b, "the networks differ");
    }

    #[test]
    fn size_formula_matches_what_save_writes() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(3);
        let cfg = objects(3);
        let net: Small = learned(&cfg, 50, &mut rng);
        let mut buf = [0u8; Small::SAVE_MAX_SIZE + 8];
        assert_eq!(net.save(&mut buf), Ok(blob_size(24, 3)));
        assert_eq!(blob_size(24, 3), 212 + 16 * 24 + 4 * 3 * 26);
        assert!(
            buf[blob_size(24, 3)..].iter().all(|&b| b == 0),
            "wrote past the blob"
        );
        assert_eq!(&buf[..4], b"aLSb");
    }

    #[test]
    fn save_load_continues_bit_identically_for_10000_steps() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(11);
        let cases = [
            (2, LrSetting::R6, ClSetting::L6),
            (3, LrSetting::R5, ClSetting::L5),
            (1, LrSetting::R3, ClSetting::L0),
        ];
        // Under miri one case: the network is 150 neurons and every step is interpreted.
        for &(objects, lr, cl) in &cases[..if cfg!(miri) { 1 } else { cases.len() }] {
            let cfg = Config {
                n_objects: objects,
                lr,
                cl,
                seed: 77 + objects as u64,
                ..Config::default()
            };
            let mut original: Small = learned(&cfg, if cfg!(miri) { 100 } else { 2_000 }, &mut rng);
            let mut buf = [0u8; Small::SAVE_MAX_SIZE];
            let len = original.save(&mut buf).unwrap();
            // Load into a network that holds something else entirely.
            let mut restored: Small = learned(&Config::default(), 10, &mut rng);
            restored.load(&buf[..len]).unwrap();
            assert_same(&original, &restored);
            // Both continue on the same random inputs and rewards, checked every step.
            let mut rng_a = Xoshiro128PlusPlus::seed_from_u64(5);
            let mut rng_b = Xoshiro128PlusPlus::seed_from_u64(5);
            let mut trace = [[0u32; 3]; STEPS];
            drive(&mut original, STEPS, &mut rng_a, |k, n| {
                for (t, o) in trace[k].iter_mut().zip(n.outputs()) {
                    *t = o.to_bits();
                }
            });
            drive(&mut restored, STEPS, &mut rng_b, |k, n| {
                for (t, o) in trace[k].iter().zip(n.outputs()) {
                    assert_eq!(*t, o.to_bits(), "outputs differ at step {k}");
                }
            });
            assert_same(&original, &restored);
            assert!(
                original.stats().spikes > 0 && original.stats().rewards.iter().sum::<u32>() > 0
            );
        }
    }

    #[test]
    fn default_network_round_trips() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(1);
        let steps = if cfg!(miri) { 5 } else { 500 };
        let net: crate::DefaultNetwork = learned(&Config::default(), steps, &mut rng);
        let mut buf = [0u8; crate::DefaultNetwork::SAVE_MAX_SIZE];
        let len = net.save(&mut buf).unwrap();
        let mut back = crate::DefaultNetwork::zeroed();
        back.load(&buf[..len]).unwrap();
        assert_same(&net, &back);
    }

    /// A blob with one field changed and its CRC recomputed, as a crafted blob would be.
    fn recrc(blob: &mut [u8]) {
        let n = blob.len();
        let crc = CRC32.checksum(&blob[..n - 4]);
        blob[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }

    /// The default configuration with `n` objects.
    fn objects(n: usize) -> Config {
        Config {
            n_objects: n,
            ..Config::default()
        }
    }

    /// Both `load` and `verify` refuse `blob` with `expected`, and the refused load leaves
    /// (a copy of) `target` as it was.
    fn refused<S>(target: &S, name: &str, blob: &[u8], expected: PersistError)
    where
        S: Persisted + Clone + PartialEq,
    {
        let mut t = target.clone();
        assert_eq!(load(&mut t, blob), Err(expected), "{name}");
        assert_eq!(verify::<S>(blob), Err(expected), "{name}");
        assert!(t == *target, "{name}: the network changed");
    }

    /// `good` with `f` applied, and its CRC recomputed when `crc` is set.
    fn edited(good: &[u8], f: &dyn Fn(&mut [u8]), crc: bool) -> std::vec::Vec<u8> {
        let mut b = good.to_vec();
        f(&mut b);
        if crc {
            recrc(&mut b);
        }
        b
    }

    /// The refusals of a cut-off blob, whichever network it holds: `check(name, blob,
    /// expected)` loads `blob` and expects `expected`.
    fn check_truncations(good: &[u8], check: &dyn Fn(&str, &[u8], PersistError)) {
        let len = good.len();
        check("empty", &[], PersistError::BufferTooSmall);
        check(
            "prefix only",
            &good[..PREFIX_SIZE - 1],
            PersistError::BufferTooSmall,
        );
        check("truncated", &good[..len - 1], PersistError::Truncated);
        check("truncated half", &good[..len / 2], PersistError::Truncated);
    }

    #[test]
    fn every_refusal_has_its_reason_and_changes_nothing() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(9);
        let cfg = objects(2);
        let source: Small = learned(&cfg, if cfg!(miri) { 30 } else { 300 }, &mut rng);
        let mut good = [0u8; Small::SAVE_MAX_SIZE];
        let len = source.save(&mut good).unwrap();
        let good = &good[..len];
        let target: Small = learned(
            &Config::default(),
            if cfg!(miri) { 40 } else { 400 },
            &mut rng,
        );

        let check = |name: &str, blob: &[u8], expected| refused(&target, name, blob, expected);
        let edit = |f: &dyn Fn(&mut [u8]), crc: bool| edited(good, f, crc);
        check_truncations(good, &check);
        let b = edit(&|b| b[0] ^= 1, false);
        check("magic", &b[..len], PersistError::BadMagic);
        let b = edit(&|b| b[4] = 3, true);
        check("version", &b[..len], PersistError::FormatVersion);
        let b = edit(&|b| b[12] = 1, true);
        check(
            "fixed-point arithmetic",
            &b[..len],
            PersistError::Incompatible,
        );
        let b = edit(&|b| b[12] = 2, true);
        check("unknown arithmetic", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[300] ^= 0x10, false);
        check("crc", &b[..len], PersistError::Crc);
        let b = edit(&|b| b[len - 1] ^= 0x80, false);
        check("crc byte", &b[..len], PersistError::Crc);
        // Configurations this build cannot take.
        let b = edit(&|b| b[16] = 25, true);
        check("neuron count", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[20] = 4, true);
        check("object count", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[28] = 5, true);
        check("input fan-out", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[40] = 7, true);
        check("LR setting", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[54] = 0x40, true);
        check("unknown rule bit", &b[..len], PersistError::Incompatible);
        let b = edit(
            &|b| b[56..60].copy_from_slice(&f32::NAN.to_le_bytes()),
            true,
        );
        check("eta", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[84..88].copy_from_slice(&0.03f32.to_le_bytes()), true);
        check("model constant", &b[..len], PersistError::Incompatible);
        // Valid CRC, inconsistent or out-of-bounds contents.
        let b = edit(
            &|b| b[8..12].copy_from_slice(&(len as u32 - 4).to_le_bytes()),
            false,
        );
        let mut short = b;
        recrc(&mut short[..len - 4]);
        check("length field", &short[..len - 4], PersistError::Corrupt);
        let b = edit(&|b| b[8..12].copy_from_slice(&3u32.to_le_bytes()), false);
        check("length below the prefix", &b[..len], PersistError::Corrupt);
        let b = edit(&|b| b[160..164].copy_from_slice(&5i32.to_le_bytes()), true);
        check("target", &b[..len], PersistError::Corrupt);
        let b = edit(
            &|b| b[208..212].copy_from_slice(&f32::NAN.to_le_bytes()),
            true,
        );
        check("v", &b[..len], PersistError::Corrupt);
        let last_sum = len - 4 - 4;
        let b = edit(
            &|b| b[last_sum..last_sum + 4].copy_from_slice(&f32::NAN.to_le_bytes()),
            true,
        );
        check("input sum", &b[..len], PersistError::Corrupt);
        let last_w = len - 4 - 4 * 2 - 4 * 2 - 4;
        let b = edit(
            &|b| b[last_w..last_w + 4].copy_from_slice(&f32::INFINITY.to_le_bytes()),
            true,
        );
        check("W_o", &b[..len], PersistError::Corrupt);

        // Longer buffers are fine: a flash slot holds the blob and erased bytes after it.
        let mut slot = [0xFFu8; Small::SAVE_MAX_SIZE + 64];
        slot[..len].copy_from_slice(good);
        let mut t = target.clone();
        t.load(&slot).unwrap();
        assert_same(&t, &source);
    }

    #[test]
    fn save_into_a_short_buffer_writes_nothing() {
        let net = Small::new(&Config::default()).unwrap();
        let mut buf = [0xA5u8; 64];
        assert_eq!(net.save(&mut buf), Err(PersistError::BufferTooSmall));
        assert!(buf.iter().all(|&b| b == 0xA5));
        let mut exact = [0u8; blob_size(24, 2)];
        assert_eq!(net.save(&mut exact), Ok(exact.len()));
        assert_eq!(
            net.save(&mut exact[..blob_size(24, 2) - 1]),
            Err(PersistError::BufferTooSmall)
        );
    }

    // ---- the fixed-point blob ----

    /// The C library's sizes, on tables that (as its flash tables) are those of one seed.
    type FixedNetwork =
        super::FixedNetwork<150, 8, 16, 32, crate::reservoir::OneSeed<150, 8, 16, 32>>;
    const SEED: u64 = crate::reservoir::OneSeed::<150, 8, 16, 32>::SEED;

    fn fixed_config(objects: usize, lr: LrSetting, cl: ClSetting, rule: u32) -> Config {
        Config {
            n_objects: objects,
            lr,
            cl,
            rule: crate::rule::Rule(rule),
            seed: SEED,
            ..Config::default()
        }
    }

    /// A learned fixed-point network: random inputs, targets and rewards.
    fn learned_fixed(config: &Config, steps: usize, rng: &mut Xoshiro128PlusPlus) -> FixedNetwork {
        let mut net = FixedNetwork::new(config).unwrap();
        drive(&mut net, steps, rng, |_, _| {});
        net
    }

    /// `assert_same` for the fixed-point network.
    fn assert_same_fixed(a: &FixedNetwork, b: &FixedNetwork) {
        let (mut a, mut b) = (a.clone(), b.clone());
        for k in a.n_objects()..8 {
            a.out[k] = 0;
            b.out[k] = 0;
        }
        assert!(a == b, "the networks differ");
    }

    #[test]
    fn fixed_size_formula_matches_what_save_writes() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(3);
        let cfg = fixed_config(3, LrSetting::R6, ClSetting::L6, 0);
        let net = learned_fixed(&cfg, if cfg!(miri) { 5 } else { 50 }, &mut rng);
        let mut buf = [0u8; FixedNetwork::SAVE_MAX_SIZE + 8];
        assert_eq!(net.save(&mut buf), Ok(fixed_blob_size(150, 3)));
        assert_eq!(fixed_blob_size(150, 3), 212 + 16 * 150 + 4 * 3 * 303);
        assert_eq!(FixedNetwork::SAVE_MAX_SIZE, 12_308);
        assert!(
            buf[fixed_blob_size(150, 3)..].iter().all(|&b| b == 0),
            "wrote past the blob"
        );
        assert_eq!(&buf[..4], b"aLSb");
        assert_eq!(stored_arithmetic(&buf), Some(ARITHMETIC_FIXED));
        assert_eq!(FixedNetwork::verify(&buf), Ok(()));
        // Each arithmetic refuses the other's blob, and a short buffer writes nothing.
        assert_eq!(
            crate::DefaultNetwork::verify(&buf),
            Err(PersistError::Incompatible)
        );
        let mut short = [0xA5u8; 64];
        assert_eq!(net.save(&mut short), Err(PersistError::BufferTooSmall));
        assert!(short.iter().all(|&b| b == 0xA5));
    }

    #[test]
    fn fixed_save_load_continues_bit_identically_for_10000_steps() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(12);
        use crate::rule::bits;
        let cases = [
            (2, LrSetting::R6, ClSetting::L6, 0),
            (
                3,
                LrSetting::R5,
                ClSetting::L5,
                bits::REACH_AMBIGUITY | bits::LEAKY_OUTPUT,
            ),
            (8, LrSetting::R0, ClSetting::L1, bits::ALL),
            (1, LrSetting::R3, ClSetting::L0, bits::DECAY_LEAK),
        ];
        // Under miri one case, few steps: the network is 150 neurons, and each of its steps
        // takes seconds interpreted.
        let cases = &cases[..if cfg!(miri) { 1 } else { cases.len() }];
        let steps = if cfg!(miri) { 8 } else { STEPS };
        for &(objects, lr, cl, rule) in cases {
            let cfg = fixed_config(objects, lr, cl, rule);
            let mut original = learned_fixed(&cfg, if cfg!(miri) { 8 } else { 2_000 }, &mut rng);
            let mut buf = [0u8; FixedNetwork::SAVE_MAX_SIZE];
            let len = original.save(&mut buf).unwrap();
            assert_eq!(len, fixed_blob_size(150, objects));
            // Load into a network that holds something else entirely.
            let other = fixed_config(2, LrSetting::R1, ClSetting::L2, bits::RESET_CHARGE);
            let mut restored = learned_fixed(&other, if cfg!(miri) { 2 } else { 10 }, &mut rng);
            restored.load(&buf[..len]).unwrap();
            assert_same_fixed(&original, &restored);
            // Both continue on the same random inputs and rewards, checked every step; after
            // the first reward (which clears OUT) the whole networks are equal.
            let mut rng_a = Xoshiro128PlusPlus::seed_from_u64(6);
            let mut rng_b = Xoshiro128PlusPlus::seed_from_u64(6);
            let mut trace = std::vec![([0i64; 8], 0u32); steps];
            drive(&mut original, steps, &mut rng_a, |k, n| {
                trace[k].0[..n.n_objects()].copy_from_slice(n.outputs());
                trace[k].1 = n.checksum();
            });
            let mut rewarded = false;
            drive(&mut restored, steps, &mut rng_b, |k, n| {
                let rewards: u32 = n.stats().rewards.iter().sum();
                assert_eq!(&trace[k].0[..n.n_objects()], n.outputs(), "step {k}");
                rewarded |= rewards > original_rewards(&buf[..len]);
                if rewarded {
                    assert_eq!(trace[k].1, n.checksum(), "checksum at step {k}");
                }
            });
            assert!(original == restored, "the networks differ at the end");
            assert!(rewarded || cfg!(miri), "no reward in {steps} steps");
            assert!(original.stats().spikes > 0);
            // And they save to the same bytes.
            let mut again = [0u8; FixedNetwork::SAVE_MAX_SIZE];
            let mut twice = [0u8; FixedNetwork::SAVE_MAX_SIZE];
            assert_eq!(original.save(&mut again), restored.save(&mut twice));
            assert!(again == twice);
        }
    }

    /// The rewards counted in a fixed-point blob (offset 192: after t, target, leak, the
    /// ambiguities, steps and spikes).
    fn original_rewards(blob: &[u8]) -> u32 {
        (0..3)
            .map(|i| u32::from_le_bytes(blob[192 + 4 * i..196 + 4 * i].try_into().unwrap()))
            .sum()
    }

    #[test]
    fn every_fixed_refusal_has_its_reason_and_changes_nothing() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(10);
        let cfg = fixed_config(2, LrSetting::R6, ClSetting::L6, 0);
        let source = learned_fixed(&cfg, if cfg!(miri) { 10 } else { 300 }, &mut rng);
        let mut good = std::vec![0u8; FixedNetwork::SAVE_MAX_SIZE];
        let len = source.save(&mut good).unwrap();
        let good = &good[..len];
        let other = fixed_config(3, LrSetting::R0, ClSetting::L1, 0);
        let target = learned_fixed(&other, if cfg!(miri) { 10 } else { 400 }, &mut rng);

        let check = |name: &str, blob: &[u8], expected| refused(&target, name, blob, expected);
        let edit = |f: &dyn Fn(&mut [u8]), crc: bool| edited(good, f, crc);
        let put = |at: usize, bytes: &[u8]| {
            let bytes = bytes.to_vec();
            edit(
                &move |b| b[at..at + bytes.len()].copy_from_slice(&bytes),
                true,
            )
        };
        check_truncations(good, &check);
        check(
            "magic",
            &edit(&|b| b[3] ^= 1, false),
            PersistError::BadMagic,
        );
        check("version", &put(4, &[1]), PersistError::FormatVersion);
        check("crc", &edit(&|b| b[3000] ^= 0x10, false), PersistError::Crc);
        check(
            "crc byte",
            &edit(&|b| b[len - 1] ^= 0x80, false),
            PersistError::Crc,
        );
        check("f32 arithmetic", &put(12, &[0]), PersistError::Incompatible);
        check(
            "unknown arithmetic",
            &put(12, &[7]),
            PersistError::Incompatible,
        );
        check("neuron count", &put(16, &[151]), PersistError::Incompatible);
        check("object count", &put(20, &[9]), PersistError::Incompatible);
        check(
            "seed",
            &put(32, &[SEED as u8 ^ 1]),
            PersistError::Incompatible,
        );
        check("CL setting", &put(44, &[7]), PersistError::Incompatible);
        // These tables take the default excitatory count only (as the C library's without its
        // inhibitory ratios): a ratio of another count is refused before the load changes
        // anything, one of the same count is taken.
        check(
            "inhibitory ratio",
            &put(64, &1.5f32.to_le_bytes()),
            PersistError::Incompatible,
        );
        assert_eq!(
            FixedNetwork::verify(&put(64, &0.602f32.to_le_bytes())),
            Ok(())
        );
        check(
            "model constant",
            &put(84, &0.03f32.to_le_bytes()),
            PersistError::Incompatible,
        );
        // Valid CRC, inconsistent or out-of-bounds contents.
        let mut short = edit(
            &|b| b[8..12].copy_from_slice(&(len as u32 - 8).to_le_bytes()),
            false,
        );
        short.truncate(len - 8);
        recrc(&mut short);
        check("length field", &short, PersistError::Corrupt);
        check(
            "target",
            &put(160, &5i32.to_le_bytes()),
            PersistError::Corrupt,
        );
        check(
            "leak",
            &put(164, &769u32.to_le_bytes()),
            PersistError::Corrupt,
        );
        check(
            "omega",
            &put(172, &(101u32 << 16).to_le_bytes()),
            PersistError::Corrupt,
        );
        check(
            "peak charge",
            &put(204, &u32::MAX.to_le_bytes()),
            PersistError::Corrupt,
        );
        check(
            "v",
            &put(208, &(30i32 << 16).to_le_bytes()),
            PersistError::Corrupt,
        );
        check(
            "u",
            &put(208 + 600, &i32::MIN.to_le_bytes()),
            PersistError::Corrupt,
        );
        let charge = 208 + 12 * 150;
        check(
            "charge",
            &put(charge + 4, &u32::MAX.to_le_bytes()),
            PersistError::Corrupt,
        );
        let w = 208 + 16 * 150;
        let over = crate::q::READOUT_Q + 1;
        check(
            "W_o",
            &put(w + 8 * 2 * 149 + 8, &over.to_le_bytes()),
            PersistError::Corrupt,
        );
        let sum = len - 4 - 4;
        check(
            "input sum",
            &put(sum, &i32::MAX.to_le_bytes()),
            PersistError::Corrupt,
        );

        // The good blob loads, from a longer buffer too (a flash slot).
        let mut slot = std::vec![0xFFu8; len + 64];
        slot[..len].copy_from_slice(good);
        let mut t = target.clone();
        t.load(&slot).unwrap();
        assert_same_fixed(&t, &source);
        // The edits above are the only differences: an unedited copy passes every check.
        assert_eq!(FixedNetwork::verify(&edit(&|_| {}, true)), Ok(()));
    }
}
