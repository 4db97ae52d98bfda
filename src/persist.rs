//! Saving and restoring the learned state: a fixed little-endian blob with a CRC-32.
//!
//! A robot learns for minutes and is then switched off; the blob carries everything that
//! learning and stepping changed, so that a restored network continues bit for bit as the
//! original would have. The fixed reservoir is not stored: it is rebuilt from the seed.
//!
//! # Layout (format version 1; every field little-endian)
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `"aLSb"` (0x62534C61 as u32) |
//! | 4 | 4 | format version ([`FORMAT_VERSION`]; separate from the library version) |
//! | 8 | 4 | total length of the blob in bytes, CRC included |
//! | 12 | 16 | u32 neuron count N, object count n, fan-out F, input fan-out FI |
//! | 28 | 8 | u64 seed |
//! | 36 | 16 | u32 LR setting, CL setting, tf, rule options (`rule::bits`) |
//! | 52 | 28 | f32 eta, Cu, inhibitory ratio, spectral radius, recurrent gain, input gain, readout init |
//! | 80 | 72 | f32 model constants of the build ([`model_constants`]): RS and FS a, b, c, d; V_PEAK; V_REST; the seven `bounds`; `rule::DECAY_PER_UNIT_LEAK` |
//! | 152 | 20 | u32 t, i32 target (-1 unknown), f32 leak, Omega(IN), Omega(OUT) |
//! | 172 | 32 | u64 steps, u64 spikes, u32 rewards PosKnown, NegKnown, AllNeg, f32 peak charge |
//! | 204 | 16 N | f32 v[N], f32 u[N], i32 recurrent drive[N], f32 charge[N] |
//! | . | 4 n N | f32 W_o, neuron by neuron: W_o(0, j) .. W_o(n-1, j) for j = 0..N |
//! | . | 4 n | f32 OUT[n] |
//! | . | 4 n | f32 STO summed since the last reward[n] (`rule::bits::REACH_AMBIGUITY`) |
//! | . | 4 | CRC-32 (ISO-HDLC, as zlib) of every byte before it |
//!
//! The size is [`blob_size`]`(N, n)` = 208 + 16 N + 4 n (N + 2).
//!
//! # Loading
//! [`Network::load`] checks the blob completely before it changes anything: on any error
//! the network is untouched. A build refuses a blob made with other sizes, settings it does
//! not know, other model constants, or (for a network whose reservoir tables are fixed at
//! build time, such as [`crate::flash::FlashNetwork`]) another seed
//! ([`PersistError::Incompatible`]): the next steps would not be the ones the saving build would have taken. Values outside the documented bounds
//! (see [`crate::invariant`]) are refused even under a valid CRC ([`PersistError::Corrupt`]).
//! A buffer longer than the blob is accepted (a flash slot is usually larger); the bytes
//! after the blob's length are ignored.
//!
//! A change of this layout, or of how the reservoir is generated from the seed, must bump
//! [`FORMAT_VERSION`].

use crate::config::{bounds, Config, EXCITATORY, INHIBITORY, V_PEAK, V_REST};
use crate::invariant;
use crate::network::Network;
use crate::reservoir::Tables;
use crate::schedule::{ClSetting, LrSetting};
use crc::{Crc, CRC_32_ISO_HDLC};

/// The blob's magic number, the bytes `"aLSb"`.
pub const MAGIC: u32 = u32::from_le_bytes(*b"aLSb");
/// The on-disk format version, as littlefs keeps `LFS_DISK_VERSION` apart from its version.
pub const FORMAT_VERSION: u32 = 1;
/// Bytes of magic, format version and length: the least a buffer must hold to be read.
pub const PREFIX_SIZE: usize = 12;
/// Bytes of the blob that do not depend on the sizes (prefix, configuration, constants,
/// scalars, statistics, CRC).
const FIXED_SIZE: usize = 208;
/// Number of model constants recorded.
const MODEL_CONSTANTS: usize = 18;

/// The CRC-32 used by the blob (the ISO-HDLC polynomial of zlib, Ethernet and PNG).
static CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// Size in bytes of the blob of a network of `neurons` neurons and `objects` objects in use.
pub const fn blob_size(neurons: usize, objects: usize) -> usize {
    FIXED_SIZE + 16 * neurons + 4 * objects * (neurons + 2)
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
    /// The blob's configuration does not fit this build (sizes, settings, model constants, or
    /// a seed other than that of the build's flash tables).
    Incompatible,
    /// The CRC matches but the contents are inconsistent or a value is out of its bounds.
    Corrupt,
}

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
struct Writer<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

impl Writer<'_> {
    fn bytes<const K: usize>(&mut self, b: [u8; K]) {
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
    fn i32(&mut self, x: i32) {
        self.bytes(x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.bytes(x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.bytes(x.to_bits().to_le_bytes());
    }
}

/// Sequential little-endian reads from a slice; reads past its end give zeros (the length
/// is checked first, so none do).
#[derive(Clone, Copy)]
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn bytes<const K: usize>(&mut self) -> [u8; K] {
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
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.bytes())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.bytes())
    }
    fn f32(&mut self) -> f32 {
        f32::from_bits(self.u32())
    }
    /// Reads an f32 and checks it with `ok`.
    fn checked(&mut self, ok: fn(f32) -> bool) -> Result<f32, PersistError> {
        let x = self.f32();
        if ok(x) {
            Ok(x)
        } else {
            Err(PersistError::Corrupt)
        }
    }
}

/// What the blob's header says, once every check before the state section has passed.
struct Header<'a> {
    config: Config,
    /// The state section: from the scalars to OUT.
    state: Reader<'a>,
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Network<N, M, F, FI, T>
{
    /// The largest blob a network of these sizes saves (all M objects in use).
    pub const SAVE_MAX_SIZE: usize = blob_size(N, M);

    /// Size of the blob this network saves now.
    pub fn save_size(&self) -> usize {
        blob_size(N, self.n_objects())
    }

    /// Writes the blob (see the module docs) into the start of `buf` and returns its length.
    /// On error `buf` is untouched.
    pub fn save(&self, buf: &mut [u8]) -> Result<usize, PersistError> {
        let size = self.save_size();
        let blob = buf.get_mut(..size).ok_or(PersistError::BufferTooSmall)?;
        let (body, crc) = blob
            .split_last_chunk_mut::<4>()
            .ok_or(PersistError::BufferTooSmall)?;
        let mut w = Writer { buf: body, pos: 0 };
        let n = self.n_objects();
        let c = &self.config;
        w.u32(MAGIC);
        w.u32(FORMAT_VERSION);
        w.u32(size as u32);
        for x in [N, n, F, FI] {
            w.u32(x as u32);
        }
        w.u64(c.seed);
        for x in [c.lr, c.cl, c.tf, c.rule] {
            w.u32(x);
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
            w.f32(x);
        }
        for x in model_constants() {
            w.f32(x);
        }
        w.u32(self.t);
        w.i32(self.target);
        for x in [self.leak, self.omega_in, self.omega_out] {
            w.f32(x);
        }
        let s = &self.stats;
        w.u64(s.steps);
        w.u64(s.spikes);
        for x in s.rewards {
            w.u32(x);
        }
        w.f32(s.peak_charge);
        for &x in self.neurons.v.iter().chain(&self.neurons.u) {
            w.f32(x);
        }
        for &x in &self.recurrent {
            w.i32(x);
        }
        for &x in &self.charges {
            w.f32(x);
        }
        for column in self.readout.weights.column_iter() {
            for &x in column.iter().take(n) {
                w.f32(x);
            }
        }
        for &x in self.readout.out.iter().take(n) {
            w.f32(x);
        }
        for &x in self.input_sum.iter().take(n) {
            w.f32(x);
        }
        *crc = CRC32.checksum(body).to_le_bytes();
        Ok(size)
    }

    /// Restores the network from a blob made by `save` (of this or an older-compatible
    /// build), rebuilding the reservoir from the stored seed. The blob is checked completely
    /// first: on error the network is untouched.
    pub fn load(&mut self, buf: &[u8]) -> Result<(), PersistError> {
        let mut header = Self::check_header(buf)?;
        // Pass 1 checks every value; pass 2 (after init) stores them.
        Self::state_section(&mut header.state.clone(), header.config.n_objects, None)?;
        self.init(&header.config)
            .map_err(|_| PersistError::Incompatible)?;
        let n = header.config.n_objects;
        // Cannot fail: the same bytes passed the same checks in pass 1.
        Self::state_section(&mut header.state, n, Some(self))
    }

    /// Checks a blob without loading it: Ok when `load` would accept it.
    pub fn verify(buf: &[u8]) -> Result<(), PersistError> {
        let header = Self::check_header(buf)?;
        Self::state_section(&mut { header.state }, header.config.n_objects, None)
    }

    /// Every check up to the state section: length, magic, version, CRC, configuration.
    fn check_header(buf: &[u8]) -> Result<Header<'_>, PersistError> {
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
        let sizes = [r.u32(), r.u32(), r.u32(), r.u32()];
        let n = sizes[1] as usize;
        if sizes[0] as usize != N
            || sizes[2] as usize != F
            || sizes[3] as usize != FI
            || n == 0
            || n > M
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
        config.validate(M).map_err(|_| PersistError::Incompatible)?;
        // Tables fixed at build time (flash) are those of one seed only.
        if !T::accepts_seed(config.seed) {
            return Err(PersistError::Incompatible);
        }
        for k in model_constants() {
            if r.f32().to_bits() != k.to_bits() {
                return Err(PersistError::Incompatible);
            }
        }
        if declared != blob_size(N, n) {
            return Err(PersistError::Corrupt);
        }
        Ok(Header { config, state: r })
    }

    /// Reads the state section, checking every value against its bound; stores the values in
    /// `net` when it is given.
    fn state_section(
        r: &mut Reader<'_>,
        n: usize,
        mut net: Option<&mut Self>,
    ) -> Result<(), PersistError> {
        use invariant::*;
        let t = r.u32();
        let target = r.i32();
        if !target_ok(target, n) {
            return Err(PersistError::Corrupt);
        }
        let leak = r.checked(leak_ok)?;
        let omega_in = r.checked(omega_ok)?;
        let omega_out = r.checked(omega_ok)?;
        let steps = r.u64();
        let spikes = r.u64();
        let rewards = [r.u32(), r.u32(), r.u32()];
        let peak_charge = r.checked(charge_ok)?;
        if let Some(net) = net.as_deref_mut() {
            net.t = t;
            net.target = target;
            net.leak = leak;
            net.omega_in = omega_in;
            net.omega_out = omega_out;
            net.stats.steps = steps;
            net.stats.spikes = spikes;
            net.stats.rewards = rewards;
            net.stats.peak_charge = peak_charge;
        }
        for i in 0..N {
            let v = r.checked(potential_ok)?;
            if let Some(net) = net.as_deref_mut() {
                if let Some(x) = net.neurons.v.get_mut(i) {
                    *x = v;
                }
            }
        }
        for i in 0..N {
            let u = r.checked(recovery_ok)?;
            if let Some(net) = net.as_deref_mut() {
                if let Some(x) = net.neurons.u.get_mut(i) {
                    *x = u;
                }
            }
        }
        for i in 0..N {
            let a = r.i32();
            if let Some(net) = net.as_deref_mut() {
                if let Some(x) = net.recurrent.get_mut(i) {
                    *x = a;
                }
            }
        }
        for i in 0..N {
            let c = r.checked(charge_ok)?;
            if let Some(net) = net.as_deref_mut() {
                if let Some(x) = net.charges.get_mut(i) {
                    *x = c;
                }
            }
        }
        for j in 0..N {
            for k in 0..n {
                let w = r.checked(readout_ok)?;
                if let Some(net) = net.as_deref_mut() {
                    if let Some(x) = net.readout.weights.get_mut((k, j)) {
                        *x = w;
                    }
                }
            }
        }
        for k in 0..n {
            let o = r.checked(output_ok)?;
            if let Some(net) = net.as_deref_mut() {
                if let Some(x) = net.readout.out.get_mut(k) {
                    *x = o;
                }
            }
        }
        for k in 0..n {
            let x = r.checked(output_ok)?;
            if let Some(net) = net.as_deref_mut() {
                if let Some(s) = net.input_sum.get_mut(k) {
                    *s = x;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::readout::Reward;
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
    fn drive<const N: usize, const M: usize, const F: usize, const FI: usize>(
        net: &mut Network<N, M, F, FI>,
        steps: usize,
        rng: &mut Xoshiro128PlusPlus,
        mut each: impl FnMut(usize, &Network<N, M, F, FI>),
    ) {
        let n = net.n_objects();
        let mut sto = [0.0f32; M];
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
        let cfg = Config {
            n_objects: 3,
            ..Config::default()
        };
        let net: Small = learned(&cfg, 50, &mut rng);
        let mut buf = [0u8; Small::SAVE_MAX_SIZE + 8];
        assert_eq!(net.save(&mut buf), Ok(blob_size(24, 3)));
        assert_eq!(blob_size(24, 3), 208 + 16 * 24 + 4 * 3 * 26);
        assert!(
            buf[blob_size(24, 3)..].iter().all(|&b| b == 0),
            "wrote past the blob"
        );
        assert_eq!(&buf[..4], b"aLSb");
    }

    #[test]
    fn save_load_continues_bit_identically_for_10000_steps() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(11);
        for (objects, lr, cl) in [
            (2, LrSetting::R6, ClSetting::L6),
            (3, LrSetting::R5, ClSetting::L5),
            (1, LrSetting::R3, ClSetting::L0),
        ] {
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

    #[test]
    fn every_refusal_has_its_reason_and_changes_nothing() {
        let mut rng = Xoshiro128PlusPlus::seed_from_u64(9);
        let cfg = Config {
            n_objects: 2,
            ..Config::default()
        };
        let source: Small = learned(&cfg, if cfg!(miri) { 30 } else { 300 }, &mut rng);
        let mut good = [0u8; Small::SAVE_MAX_SIZE];
        let len = source.save(&mut good).unwrap();
        let good = &good[..len];
        let target: Small = learned(
            &Config::default(),
            if cfg!(miri) { 40 } else { 400 },
            &mut rng,
        );

        let check = |name: &str, blob: &[u8], expected: PersistError| {
            let mut t = target.clone();
            assert_eq!(t.load(blob), Err(expected), "{name}");
            assert_eq!(Small::verify(blob), Err(expected), "{name}");
            assert!(t == target, "{name}: the network changed");
        };
        let edit = |f: &dyn Fn(&mut [u8]), crc: bool| {
            let mut b = [0u8; Small::SAVE_MAX_SIZE];
            b[..len].copy_from_slice(good);
            f(&mut b[..len]);
            if crc {
                recrc(&mut b[..len]);
            }
            b
        };
        check("empty", &[], PersistError::BufferTooSmall);
        check(
            "prefix only",
            &good[..PREFIX_SIZE - 1],
            PersistError::BufferTooSmall,
        );
        check("truncated", &good[..len - 1], PersistError::Truncated);
        check("truncated half", &good[..len / 2], PersistError::Truncated);
        let b = edit(&|b| b[0] ^= 1, false);
        check("magic", &b[..len], PersistError::BadMagic);
        let b = edit(&|b| b[4] = 2, true);
        check("version", &b[..len], PersistError::FormatVersion);
        let b = edit(&|b| b[300] ^= 0x10, false);
        check("crc", &b[..len], PersistError::Crc);
        let b = edit(&|b| b[len - 1] ^= 0x80, false);
        check("crc byte", &b[..len], PersistError::Crc);
        // Configurations this build cannot take.
        let b = edit(&|b| b[12] = 25, true);
        check("neuron count", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[16] = 4, true);
        check("object count", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[24] = 5, true);
        check("input fan-out", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[36] = 7, true);
        check("LR setting", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[50] = 0x40, true);
        check("unknown rule bit", &b[..len], PersistError::Incompatible);
        let b = edit(
            &|b| b[52..56].copy_from_slice(&f32::NAN.to_le_bytes()),
            true,
        );
        check("eta", &b[..len], PersistError::Incompatible);
        let b = edit(&|b| b[80..84].copy_from_slice(&0.03f32.to_le_bytes()), true);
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
        let b = edit(&|b| b[156..160].copy_from_slice(&5i32.to_le_bytes()), true);
        check("target", &b[..len], PersistError::Corrupt);
        let b = edit(
            &|b| b[204..208].copy_from_slice(&f32::NAN.to_le_bytes()),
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
}
