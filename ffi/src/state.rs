//! The pointer plumbing: where the C pointers become Rust references, and the state's
//! layout. Every `unsafe` operation on a caller's pointer is in this module; the entry
//! points call its `unsafe fn`s under their own `# Safety` contracts.
//!
//! The state is an `alsm_t` of the caller's: a magic word (written last, so that a state is
//! either initialised or refused), the arithmetic tag, and the network of that arithmetic.
//! Both networks are plain integers and floats (their tables are zero-sized: they are in
//! flash), valid for any bit pattern, so a state is read as a network whatever its bytes.

use crate::flash::{FlashFixedNetwork, FlashNetwork};
use crate::float::Entry;
use crate::status::alsm_status_t;
use crate::*;
use core::mem::{align_of, size_of, ManuallyDrop};

/// Marks an initialised state ("aLSM").
const MAGIC: u32 = 0x4D53_4C61;

/// The network state. Place it yourself, e.g. `static alsm_t net;`, and initialise it with
/// `alsm_init`. Its contents are private. It is an array of uint64_t, so it has 8-byte
/// alignment on every target this library supports (x86_64, AArch64, 32-bit Arm EABI).
#[repr(C)]
pub struct alsm_t {
    _opaque: [u64; ALSM_STATE_WORDS],
}

/// What `alsm_t` holds: the tag says which network the body is.
#[repr(C)]
pub(crate) struct State {
    magic: u32,
    arithmetic: u32,
    body: Body,
    /// The network's `slow_crc`, as init, load and reward left it (`State::verify`).
    crc: u32,
    /// Keeps the size a multiple of 8 (no padding); always 0.
    spare: u32,
}

/// The network of either arithmetic. Both are plain integers and floats, valid for any bit
/// pattern, so reading either field is sound whatever was written; `State::arithmetic`
/// says which one `alsm_init` built.
#[repr(C)]
pub(crate) union Body {
    float: ManuallyDrop<FlashNetwork>,
    fixed: ManuallyDrop<FlashFixedNetwork>,
}

const _: () = assert!(
    size_of::<State>() <= ALSM_STATE_SIZE,
    "ALSM_STATE_SIZE is too small"
);
const _: () = assert!(align_of::<State>() <= align_of::<alsm_t>());
const _: () = assert!(size_of::<alsm_t>() == ALSM_STATE_SIZE);

/// Bytes of `alsm_t` the state really uses (the rest is headroom for later versions).
pub const fn state_bytes_used() -> usize {
    size_of::<State>()
}

/// The network behind a state, of either arithmetic: `F` and `Q` are references (shared or
/// exclusive) to the f32 and the fixed-point network.
/// A build without one arithmetic (the `f32` or `fixed` feature) has only the other variant,
/// so that no entry point links the left-out network's code.
pub(crate) enum Net<F, Q> {
    #[cfg(feature = "f32")]
    Float(F),
    #[cfg(feature = "fixed")]
    Fixed(Q),
    /// Never made (it holds `Infallible`, so no match names it): it keeps both type
    /// parameters in use when one arithmetic is left out.
    #[cfg(not(all(feature = "f32", feature = "fixed")))]
    #[allow(dead_code)]
    Absent(core::convert::Infallible, core::marker::PhantomData<(F, Q)>),
}

/// `$body` with `$n` bound to the network of a [`Net`], whichever arithmetic it is: the one
/// place where the entry points tell the two apart (each arm is the same code, compiled for
/// its own network).
macro_rules! with_net {
    ($net:expr, $n:ident => $body:expr) => {
        match $net {
            #[cfg(feature = "f32")]
            $crate::state::Net::Float($n) => $body,
            #[cfg(feature = "fixed")]
            $crate::state::Net::Fixed($n) => $body,
        }
    };
}
pub(crate) use with_net;

/// `$float` or `$fixed` by the arithmetic tag `$tag`; in a build with one arithmetic, that
/// one's expression (the other is not compiled, so its network's code is not linked).
#[cfg(all(feature = "f32", feature = "fixed"))]
macro_rules! by_tag {
    ($tag:expr, $float:expr, $fixed:expr) => {
        if $tag == ALSM_ARITHMETIC_FIXED {
            $fixed
        } else {
            $float
        }
    };
}
#[cfg(not(feature = "fixed"))]
macro_rules! by_tag {
    ($tag:expr, $float:expr, $fixed:expr) => {
        $float
    };
}
#[cfg(not(feature = "f32"))]
macro_rules! by_tag {
    ($tag:expr, $float:expr, $fixed:expr) => {
        $fixed
    };
}

pub(crate) use by_tag;

/// Whether `tag` is an `ALSM_ARITHMETIC_*` value.
pub(crate) fn known_arithmetic(tag: u32) -> bool {
    tag == ALSM_ARITHMETIC_F32 || tag == ALSM_ARITHMETIC_FIXED
}

/// Whether the arithmetic `tag` is in this build (the features `f32` and `fixed`).
pub(crate) fn built_arithmetic(tag: u32) -> bool {
    (cfg!(feature = "f32") && tag == ALSM_ARITHMETIC_F32)
        || (cfg!(feature = "fixed") && tag == ALSM_ARITHMETIC_FIXED)
}

/// A network a state can hold: its arithmetic tag and its place in the body.
pub(crate) trait Held: crate::float::Entry {
    /// The `ALSM_ARITHMETIC_*` tag of a state that holds this network.
    const ARITHMETIC: u32;
    /// This network in `body`.
    fn in_body(body: &mut Body) -> &mut Self;
}

impl Held for FlashNetwork {
    const ARITHMETIC: u32 = ALSM_ARITHMETIC_F32;
    fn in_body(body: &mut Body) -> &mut Self {
        // SAFETY: every bit pattern is a valid FlashNetwork (plain integers and floats; its
        // tables type is zero-sized), and the union member is large enough and aligned.
        unsafe { &mut body.float }
    }
}

impl Held for FlashFixedNetwork {
    const ARITHMETIC: u32 = ALSM_ARITHMETIC_FIXED;
    fn in_body(body: &mut Body) -> &mut Self {
        // SAFETY: as for FlashNetwork: plain integers, any bit pattern is valid.
        unsafe { &mut body.fixed }
    }
}

impl State {
    /// The network, read-only. `check` has accepted the tag: it is one of this build's.
    pub(crate) fn net(&self) -> Net<&FlashNetwork, &FlashFixedNetwork> {
        // SAFETY: every bit pattern is a valid network of either arithmetic (plain integers
        // and floats; the tables type is zero-sized), and the body is large enough and
        // aligned for both (they are union members).
        unsafe {
            by_tag!(
                self.arithmetic,
                Net::Float(&self.body.float),
                Net::Fixed(&self.body.fixed)
            )
        }
    }

    /// The network, mutable.
    pub(crate) fn net_mut(&mut self) -> Net<&mut FlashNetwork, &mut FlashFixedNetwork> {
        // SAFETY: as in `net`; the exclusive borrow of self makes this one exclusive.
        unsafe {
            by_tag!(
                self.arithmetic,
                Net::Float(&mut self.body.float),
                Net::Fixed(&mut self.body.fixed)
            )
        }
    }

    /// Objects in use.
    pub(crate) fn n_objects(&self) -> usize {
        with_net!(self.net(), n => n.n_objects())
    }

    /// The checks of every call before it uses the state: an arithmetic tag of this build
    /// (init and load build no other, so another is a fault) and the network's `check_shape`
    /// (object count, target, configuration). A few dozen compares.
    fn check(&self) -> Result<(), alsm_status_t> {
        if !built_arithmetic(self.arithmetic) {
            return Err(ALSM_ERR_CORRUPT);
        }
        with_net!(self.net(), n => n.check_shape()).map_err(|_| ALSM_ERR_CORRUPT)
    }

    /// The CRC of the network's slow-changing part, computed now.
    #[cfg(feature = "integrity")]
    fn slow_crc(&self) -> u32 {
        with_net!(self.net(), n => n.slow_crc())
    }

    /// What `check` does, and every value inside its bound (`check_invariants`, what
    /// `alsm_load` checks in a blob).
    pub(crate) fn check_bounds(&self) -> Result<(), alsm_status_t> {
        self.check()?;
        with_net!(self.net(), n => n.enter_check_invariants()).map_err(|_| ALSM_ERR_CORRUPT)
    }

    /// The full check (`alsm_verify`): `check_bounds`, and the slow-changing part unchanged
    /// since the last init, load or reward (its CRC).
    #[cfg(feature = "integrity")]
    pub(crate) fn verify(&self) -> Result<(), alsm_status_t> {
        self.check_bounds()?;
        if self.slow_crc() != self.crc {
            return Err(ALSM_ERR_CORRUPT);
        }
        Ok(())
    }

    /// Records the CRC of the slow-changing part: after a change that `verify` accepts
    /// (init, load, reward). Without the `integrity` feature nothing reads it, so nothing
    /// is recorded (the word stays 0).
    pub(crate) fn seal(&mut self) {
        #[cfg(feature = "integrity")]
        {
            self.crc = self.slow_crc();
        }
    }

    /// Tags a zeroed state as holding an `L` and gives that network (all zero) to be built in
    /// place by `fill` (an init or a load: 12 KiB, never copied through the stack). The
    /// magic word is written only when `fill` succeeds.
    pub(crate) fn build<L: Held>(
        &mut self,
        fill: impl FnOnce(&mut L) -> Result<(), alsm_status_t>,
    ) -> Result<(), alsm_status_t> {
        self.arithmetic = L::ARITHMETIC;
        fill(L::in_body(&mut self.body))?;
        self.seal();
        self.magic = MAGIC;
        Ok(())
    }
}

/// The initialised state behind `net`, read-only.
///
/// # Safety
/// `net` is NULL or points to a live `alsm_t` that nothing writes while the reference lives.
pub(crate) unsafe fn state_ref<'a>(net: *const alsm_t) -> Result<&'a State, alsm_status_t> {
    state_pointer(net)?;
    // SAFETY: `net` is non-null, 8-byte aligned (checked) and, by the contract, points to a
    // live alsm_t of ALSM_STATE_SIZE bytes. The magic word is read on its own before any
    // reference to the whole state is made, so an uninitialised state is never read as a
    // network.
    let magic = unsafe { core::ptr::read(net.cast::<u32>()) };
    if magic != MAGIC {
        return Err(ALSM_ERR_NOT_INITIALISED);
    }
    // SAFETY: the magic word shows alsm_init wrote a complete State here; State fits in
    // alsm_t and needs no more alignment (compile-time asserts above), and every field of it
    // is a plain integer or float, valid for any bit pattern.
    let s = unsafe { &*net.cast::<State>() };
    s.check()?;
    Ok(s)
}

/// The first checks of every call: `net` is not NULL and is aligned as `alsm_t` (8 bytes).
pub(crate) fn state_pointer(net: *const alsm_t) -> Result<(), alsm_status_t> {
    if net.is_null() {
        return Err(ALSM_ERR_NULL);
    }
    aligned(net)
}

/// Refuses (ALSM_ERR_ALIGN) a pointer that is not aligned for `T`: one mask. A misaligned
/// reference is undefined behaviour in Rust, and a debug build would stop at it.
pub(crate) fn aligned<T>(p: *const T) -> Result<(), alsm_status_t> {
    if (p as usize) & (align_of::<T>() - 1) != 0 {
        Err(ALSM_ERR_ALIGN)
    } else {
        Ok(())
    }
}

/// The checks of an output argument for one `T`, in the documented order: NULL, alignment,
/// apart from the state.
pub(crate) fn out_arg<T>(net: *const alsm_t, p: *mut T) -> Result<(), alsm_status_t> {
    if p.is_null() {
        return Err(ALSM_ERR_NULL);
    }
    aligned(p)?;
    apart(net, p.cast_const(), 1)
}

/// The initialised state behind `net`, mutable.
///
/// # Safety
/// `net` is NULL or points to a live `alsm_t` that nothing else reads or writes while the
/// reference lives.
pub(crate) unsafe fn state_mut<'a>(net: *mut alsm_t) -> Result<&'a mut State, alsm_status_t> {
    // SAFETY: the contract of `state_mut` includes that of `state_ref`.
    unsafe { state_ref(net) }?;
    // SAFETY: as in state_ref; the caller passed a mutable pointer, and the contract is that
    // no other call uses the same state at the same time.
    Ok(unsafe { &mut *net.cast::<State>() })
}

/// The state behind `net` with every byte zero: a valid `State` (plain integers and floats)
/// that is not initialised (its magic word is 0), for `State::build`.
///
/// # Safety
/// `net` is non-null and points to a writable `alsm_t` that nothing else reads or writes
/// while the reference lives.
pub(crate) unsafe fn zeroed_state<'a>(net: *mut alsm_t) -> &'a mut State {
    // SAFETY: `net` points to ALSM_STATE_SIZE writable bytes (the contract). Zeroing them
    // makes every byte initialised, and an all-zero State is a valid value, so the reference
    // refers to a valid State, aligned as alsm_t is.
    unsafe {
        core::ptr::write_bytes(net, 0, 1);
        &mut *net.cast::<State>()
    }
}

/// Zeroes the state behind `net` and builds an `L` in it, in place, with `fill` (an init or
/// a load; see `State::build`).
///
/// # Safety
/// `net` is non-null and points to a writable `alsm_t` that nothing else reads or writes
/// while the call runs.
pub(crate) unsafe fn rebuild<L: Held>(
    net: *mut alsm_t,
    fill: impl FnOnce(&mut L) -> Result<(), alsm_status_t>,
) -> Result<(), alsm_status_t> {
    // SAFETY: the contract of `rebuild` is `zeroed_state`'s.
    unsafe { zeroed_state(net) }.build(fill)
}

/// Writes `value` to `out` if it is not NULL.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `T`.
pub(crate) unsafe fn write_out<T>(out: *mut T, value: T) -> Result<(), alsm_status_t> {
    if out.is_null() {
        return Err(ALSM_ERR_NULL);
    }
    aligned(out)?;
    // SAFETY: `out` is non-null, aligned (checked) and, by the contract, points to writable
    // memory for one T.
    unsafe { out.write(value) };
    Ok(())
}

/// Reads the `T` at `p`, if it is not NULL.
///
/// # Safety
/// `p` is NULL or points to a readable `T`, every bit pattern of which is a valid `T`.
pub(crate) unsafe fn read_in<T: Copy>(p: *const T) -> Result<T, alsm_status_t> {
    if p.is_null() {
        return Err(ALSM_ERR_NULL);
    }
    aligned(p)?;
    // SAFETY: `p` is non-null, aligned (checked) and points to a readable T (the contract).
    Ok(unsafe { p.read() })
}

/// The `n` values at `p`, read-only.
///
/// # Safety
/// `p` is non-null, points to `n` readable `T`s that nothing writes while the slice lives,
/// and `n * size_of::<T>()` is at most `isize::MAX`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    // SAFETY: the contract is `from_raw_parts`'s.
    unsafe { core::slice::from_raw_parts(p, n) }
}

/// The `n` values at `p`, writable.
///
/// # Safety
/// `p` is non-null, points to `n` writable `T`s that nothing else reads or writes while the
/// slice lives, and `n * size_of::<T>()` is at most `isize::MAX`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    // SAFETY: the contract is `from_raw_parts_mut`'s.
    unsafe { core::slice::from_raw_parts_mut(p, n) }
}

/// True when the `len` bytes at `buf` overlap the state at `net`: two compares, no access.
pub(crate) fn overlaps<T>(net: *const alsm_t, buf: *const T, len: usize) -> bool {
    let (s, b) = (net as usize, buf as usize);
    b < s.saturating_add(ALSM_STATE_SIZE) && s < b.saturating_add(len)
}

/// Refuses (ALSM_ERR_INVALID_ARG, as the header has always said) `count` values of `T` at
/// `p` that overlap the state at `net`: an argument that must be apart from the state (an
/// input read while the state changes, an output written while it is read).
pub(crate) fn apart<T>(net: *const alsm_t, p: *const T, count: usize) -> Result<(), alsm_status_t> {
    if overlaps(net, p, count.saturating_mul(size_of::<T>())) {
        Err(ALSM_ERR_INVALID_ARG)
    } else {
        Ok(())
    }
}

/// The checks of a caller's buffer of one value per object (the inputs of `alsm_step`, the
/// outputs of `alsm_outputs`), in the documented order: NULL, alignment, length, apart from
/// the state.
pub(crate) fn check_object_buffer<T>(
    net: *const alsm_t,
    s: &State,
    buf: *const T,
    n: usize,
) -> Result<(), alsm_status_t> {
    if buf.is_null() {
        return Err(ALSM_ERR_NULL);
    }
    aligned(buf)?;
    if n != s.n_objects() {
        return Err(ALSM_ERR_LENGTH);
    }
    apart(net, buf, n)
}

impl alsm_t {
    /// An all-zero state, as `static alsm_t net;` gives in C; not usable until `alsm_init`
    /// or `alsm_load`.
    pub const fn zeroed() -> Self {
        alsm_t {
            _opaque: [0; ALSM_STATE_WORDS],
        }
    }

    /// The state, if it was initialised and its stored tag, sizes, target and configuration
    /// are in range (the checks of every call).
    fn state(&self) -> Option<&State> {
        // SAFETY: a reference is a live, aligned alsm_t that nothing writes while it lives.
        unsafe { state_ref(self) }.ok()
    }

    /// The f32 network in this state, if it was initialised (by `alsm_init` or `alsm_load`)
    /// with ALSM_ARITHMETIC_F32: for Rust callers and tests, e.g. to check
    /// `Network::check_invariants`. None for an uninitialised or fixed-arithmetic state.
    pub fn network(&self) -> Option<&FlashNetwork> {
        match self.state()?.net() {
            #[cfg(feature = "f32")]
            Net::Float(n) => Some(n),
            #[cfg(feature = "fixed")]
            Net::Fixed(_) => None,
        }
    }

    /// The fixed-point network in this state, if it was initialised (by `alsm_init` or
    /// `alsm_load`) with ALSM_ARITHMETIC_FIXED: for Rust callers and tests, e.g. to check
    /// `FixedNetwork::check_invariants`. None for an uninitialised or f32 state.
    pub fn fixed_network(&self) -> Option<&FlashFixedNetwork> {
        match self.state()?.net() {
            #[cfg(feature = "fixed")]
            Net::Fixed(n) => Some(n),
            #[cfg(feature = "f32")]
            Net::Float(_) => None,
        }
    }

    /// Whether the state was initialised (by `alsm_init` or `alsm_load`), in either arithmetic,
    /// and the checks of every call accept it (a state corrupted there answers
    /// ALSM_ERR_CORRUPT, and this is false).
    pub fn is_initialised(&self) -> bool {
        self.state().is_some()
    }

    /// The raw bytes of the state, e.g. to show that a refused call changed nothing.
    pub fn as_bytes(&self) -> &[u8; ALSM_STATE_SIZE] {
        // SAFETY: alsm_t is ALSM_STATE_SIZE bytes of u64 words, with no padding; a reference
        // to it is a reference to that many initialised bytes, and u8 has alignment 1. (The
        // networks written into it have no padding of their own that a write could leave
        // uninitialised: they are written field by field into zeroed bytes.)
        unsafe { &*(self as *const alsm_t).cast::<[u8; ALSM_STATE_SIZE]>() }
    }
}
