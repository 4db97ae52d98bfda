//! # alsm-ffi: the C ABI of alsm
//!
//! The functions, types and constants of `include/alsm.h` (generated from this crate by
//! cbindgen; do not edit the header), over the `alsm` core: the network on reservoir tables
//! kept in flash ([`flash`]), in f32 or in fixed point. `capi/` links this crate into the C
//! static library `libalsm.a`; Rust code (tests, fuzzers) may call it directly.
//!
//! Conventions (from rustls-ffi, CMSIS-DSP and littlefs):
//! - the caller owns the state: `static alsm_t net;` of `ALSM_STATE_SIZE` bytes;
//! - every function is `alsm_<verb>`, takes the state first and returns an `alsm_status_t`
//!   (`int32_t`): `ALSM_OK` (0) or a negative `ALSM_ERR_*` code, which `alsm_strerror` names;
//! - every pointer is checked for NULL and alignment, every length against the
//!   configuration, and an argument that points into the state is refused
//!   (`ALSM_ERR_INVALID_ARG`), in one order (the header's preamble);
//! - every call checks the state's stored values that index memory or bound a loop
//!   (`ALSM_ERR_CORRUPT`), and `alsm_verify` checks all of it;
//! - integers from C are never trusted as Rust enums: settings and kinds are mapped;
//! - on any error the state is unchanged and no output argument is written.
//!
//! This crate holds the project's only `unsafe` code. The functions that take pointers are
//! `unsafe extern "C"`: Rust can call them only in an `unsafe` block, under the contract of
//! their `# Safety` section (the pointers are NULL or valid), which is what C callers promise.
//! The raw pointers become references in one private module, `state`.
//!
//! The header's constants are defined here, in the header's order (cbindgen writes them in
//! the order it reads them); the functions sit in one module per topic: [`status`],
//! [`config`], [`network`] (init, step, reward and what they report) and [`persist`].
#![no_std]
#![allow(non_camel_case_types)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]

#[cfg(not(any(feature = "f32", feature = "fixed")))]
compile_error!("alsm-ffi needs at least one arithmetic: the feature `f32` or `fixed`");

pub mod config;
pub mod flash;
mod float;
pub mod network;
pub mod persist;
mod state;
pub mod status;
#[cfg(test)]
mod tests;

pub use config::{alsm_config_default, alsm_config_t};
pub use network::{
    alsm_checksum, alsm_clear_outputs, alsm_init, alsm_outputs, alsm_predict, alsm_reward,
    alsm_set_target, alsm_stats, alsm_stats_t, alsm_step, alsm_verify,
};
pub use persist::{alsm_load, alsm_save};
pub use state::{alsm_t, state_bytes_used};
pub use status::{
    alsm_status_t, alsm_strerror, ALSM_LOAD_CODES, ALSM_STATE_CODES, ALSM_STATUS_CODES,
};

use alsm::rule;

/// Library version: major.
pub const ALSM_VERSION_MAJOR: u32 = 0;
/// Library version: minor.
pub const ALSM_VERSION_MINOR: u32 = 1;
/// Library version: patch.
pub const ALSM_VERSION_PATCH: u32 = 0;
/// The packed library version, as `alsm_version()` returns it: major << 16 | minor << 8 | patch.
pub const ALSM_VERSION: u32 =
    (ALSM_VERSION_MAJOR << 16) | (ALSM_VERSION_MINOR << 8) | ALSM_VERSION_PATCH;

/// Reservoir neurons in this build.
pub const ALSM_NEURONS: u32 = 150;
/// Most objects (inputs = outputs) a network of this build can be configured with.
pub const ALSM_MAX_OBJECTS: u32 = 8;
/// Size in bytes of `alsm_t` (12 KiB). The reservoir's fixed synapses are not in it: they are
/// a const table in the library (flash), built for the seed `alsm_reservoir_seed()`.
pub const ALSM_STATE_SIZE: usize = 12288;
/// `ALSM_STATE_SIZE` in 8-byte words.
pub const ALSM_STATE_WORDS: usize = ALSM_STATE_SIZE / 8;

/// Success.
pub const ALSM_OK: i32 = 0;
/// A pointer argument is NULL.
pub const ALSM_ERR_NULL: i32 = -1;
/// An argument is not one of its allowed values (e.g. an unknown reward kind).
pub const ALSM_ERR_INVALID_ARG: i32 = -2;
/// The state was never initialised with `alsm_init` (its magic word is wrong).
pub const ALSM_ERR_NOT_INITIALISED: i32 = -3;
/// An input value is NaN or infinite.
pub const ALSM_ERR_NON_FINITE: i32 = -4;
/// A buffer length differs from the configured number of objects.
pub const ALSM_ERR_LENGTH: i32 = -5;
/// An object index is out of range.
pub const ALSM_ERR_OBJECT_RANGE: i32 = -6;
/// A configuration value is out of range.
pub const ALSM_ERR_CONFIG: i32 = -7;
/// `alsm_save`: the buffer is smaller than the blob. `alsm_load`: the length is below
/// ALSM_SAVE_PREFIX_SIZE, too short to be read at all.
pub const ALSM_ERR_BUFFER_TOO_SMALL: i32 = -8;
/// `alsm_load`: the buffer is shorter than the length the blob declares.
pub const ALSM_ERR_TRUNCATED: i32 = -9;
/// `alsm_load`: the magic number is wrong; this is not a saved state.
pub const ALSM_ERR_BAD_MAGIC: i32 = -10;
/// `alsm_load`: the blob's format version is not ALSM_SAVE_FORMAT_VERSION.
pub const ALSM_ERR_FORMAT_VERSION: i32 = -11;
/// `alsm_load`: the CRC-32 does not match (a torn or corrupted write).
pub const ALSM_ERR_CRC: i32 = -12;
/// `alsm_load`: the blob was made with a configuration this build cannot take (another
/// neuron count, more objects than ALSM_MAX_OBJECTS, an unknown setting, other model
/// constants, or a seed other than the library's reservoir seed, `alsm_reservoir_seed()`).
pub const ALSM_ERR_INCOMPATIBLE: i32 = -13;
/// `alsm_load`: the CRC matches, but the contents are inconsistent or a value is out of its
/// documented bounds (a crafted blob). Any call on a state: the state itself is corrupted
/// (a fault in RAM: a stored value out of range, a value out of its bound, or a changed
/// slow-changing part; see `alsm_verify`); nothing was written.
pub const ALSM_ERR_CORRUPT: i32 = -14;
// -15 was ALSM_ERR_UNSUPPORTED (`alsm_save` of a fixed-point state, before format version
// 2); it is retired and not reused.
/// A pointer is not aligned for its type: `alsm_t` needs 8 bytes (ALSM_STATE_ALIGN), float,
/// int32_t and uint32_t buffers 4, `alsm_config_t` and `alsm_stats_t` 8, `size_t` its size.
pub const ALSM_ERR_ALIGN: i32 = -16;
/// The library was built without what the call needs (see ALSM_FEATURES): `alsm_init` or
/// `alsm_load` of an arithmetic, of rule options, or of an inhibitory ratio whose excitatory
/// count is not the default's, that the build left out; `alsm_save` and `alsm_load` in a
/// build without persistence. Nothing was written.
pub const ALSM_ERR_NOT_BUILT: i32 = -17;

/// The alignment `alsm_t` needs (it is an array of uint64_t).
pub const ALSM_STATE_ALIGN: usize = 8;

/// Reward kind: the prediction was right (Cr(i) = 0.1, Cr(j) = -0.1).
pub const ALSM_REWARD_POS_KNOWN: i32 = 0;
/// Reward kind: the prediction was wrong (Cr(i) = 0.05, Cr(j) = -0.1).
pub const ALSM_REWARD_NEG_KNOWN: i32 = 1;
/// Reward kind: all outputs are negative (Cr = 0.1 everywhere); the object may be -1.
pub const ALSM_REWARD_ALL_NEG: i32 = 2;
/// Reward kind: the automatic end-of-reach reward: ALL_NEG if every output is negative,
/// else POS_KNOWN if argmax(OUT) is the object, else NEG_KNOWN.
pub const ALSM_REWARD_AUTO: i32 = 3;

/// The seed of the reservoir table compiled into a default build of this library.
/// `alsm_init` checks `alsm_config_t.seed` against the seed the library was really built
/// with (ALSM_ERR_CONFIG otherwise): this value, unless the library was built with the
/// environment variable ALSM_RESERVOIR_SEED set to another (`ALSM_RESERVOIR_SEED=5 cargo
/// build ...`). `alsm_reservoir_seed()` returns the library's seed, and `alsm_config_default`
/// fills it in.
pub const ALSM_RESERVOIR_SEED: u64 = 1;

/// `alsm_config_t.arithmetic`: IEEE f32, bit-identical to the Rust `alsm::Network` (default).
pub const ALSM_ARITHMETIC_F32: u32 = 0;
/// `alsm_config_t.arithmetic`: integer fixed point (Q16.16 neurons, Q24.8 charge, Q31.32
/// readout), for cores without an FPU: `alsm_step` and `alsm_reward` then use integer
/// instructions only (no soft-float calls on Cortex-M0). Not bit-identical to the f32 step;
/// identical on every target. The float arguments of the API are converted exactly.
pub const ALSM_ARITHMETIC_FIXED: u32 = 1;
/// Largest blob `alsm_save` writes (all ALSM_MAX_OBJECTS objects in use, in either
/// arithmetic); a flash slot of this size holds any saved state of this build. The blob of
/// n objects is 212 + 16 * ALSM_NEURONS + 4 * n * (ALSM_NEURONS + 2) bytes for
/// ALSM_ARITHMETIC_F32 (at most 7476) and 212 + 16 * ALSM_NEURONS + 4 * n * (2 * ALSM_NEURONS
/// + 3) bytes for ALSM_ARITHMETIC_FIXED (its readout is 64-bit; at most 12308).
pub const ALSM_SAVE_MAX_SIZE: usize = 12308;
/// The least `alsm_load` must be given to read a blob's magic, version and length.
pub const ALSM_SAVE_PREFIX_SIZE: usize = 12;
/// Version of the saved-state format, separate from the library version (as littlefs keeps
/// LFS_DISK_VERSION). `alsm_load` reads this version only. Version 2 records the arithmetic
/// and saves fixed-point states; version 1 blobs (f32 only) are refused with
/// ALSM_ERR_FORMAT_VERSION.
pub const ALSM_SAVE_FORMAT_VERSION: u32 = 2;

/// Rule option: multiplicative charge decay, ACh = ACh * (1 - 0.001 CL) + Cu * spike,
/// instead of the paper's subtractive leak.
pub const ALSM_RULE_DECAY_LEAK: u32 = 1 << 0;
/// Rule option: every charge is set to 0 after each reward.
pub const ALSM_RULE_RESET_CHARGE: u32 = 1 << 1;
/// Rule option: the update uses ACh / max(ACh).
pub const ALSM_RULE_NORMALISED_UPDATE: u32 = 1 << 2;
/// Rule option: PosKnown/NegKnown corrections are centred on their mean over the objects.
pub const ALSM_RULE_CENTRED_READOUT: u32 = 1 << 3;
/// Rule option: Omega(IN) is measured on the STO summed since the last reward.
pub const ALSM_RULE_REACH_AMBIGUITY: u32 = 1 << 4;
/// Rule option: OUT leaks 0.5 % per step (a 200 ms time constant) instead of summing forever.
pub const ALSM_RULE_LEAKY_OUTPUT: u32 = 1 << 6;
/// Background current (not a learning rule): every neuron gets each step a random current
/// drawn from a hash of the seed, the step counter and the neuron, Gaussian (Irwin-Hall of
/// 12) with sd 5 (excitatory) or 2 (inhibitory), as in Izhikevich's 2003 network. The same
/// draws in both arithmetics; off in the paper's model.
pub const ALSM_RULE_BACKGROUND_CURRENT: u32 = 1 << 7;

// The C names are literals so that cbindgen can print them; they must be the core's bits.
const _: () = assert!(
    ALSM_RULE_DECAY_LEAK == rule::bits::DECAY_LEAK
        && ALSM_RULE_RESET_CHARGE == rule::bits::RESET_CHARGE
        && ALSM_RULE_NORMALISED_UPDATE == rule::bits::NORMALISED_UPDATE
        && ALSM_RULE_CENTRED_READOUT == rule::bits::CENTRED_READOUT
        && ALSM_RULE_REACH_AMBIGUITY == rule::bits::REACH_AMBIGUITY
        && ALSM_RULE_LEAKY_OUTPUT == rule::bits::LEAKY_OUTPUT
        && ALSM_RULE_BACKGROUND_CURRENT == rule::bits::BACKGROUND_CURRENT
);

/// The valid range of STO, -ALSM_STO_MAX to ALSM_STO_MAX px/s: `alsm_step` saturates a
/// finite value past it to the bound.
pub const ALSM_STO_MAX: f32 = 10000.0;
const _: () = assert!(ALSM_STO_MAX == alsm::config::STO_MAX);

/// Feature bit: ALSM_ARITHMETIC_F32 is in the library.
pub const ALSM_FEATURE_F32: u32 = 1 << 0;
/// Feature bit: ALSM_ARITHMETIC_FIXED is in the library.
pub const ALSM_FEATURE_FIXED: u32 = 1 << 1;
/// Feature bit: `alsm_save` and `alsm_load` work (without it they return ALSM_ERR_NOT_BUILT).
pub const ALSM_FEATURE_PERSIST: u32 = 1 << 2;
/// Feature bit: the rule options ALSM_RULE_* are in the library (without it a configuration
/// or blob with a rule bit set is refused with ALSM_ERR_NOT_BUILT).
pub const ALSM_FEATURE_RULES: u32 = 1 << 3;
/// Feature bit: any `alsm_config_t.inhibitory_ratio` works. Without it the library leaves out
/// the spectral-radius power iteration (4 to 5 KB of flash with what only it calls) and takes
/// only ratios that give the default's excitatory count, 94 of 150 neurons (the paper's 0.6,
/// or another from about 0.588 to 0.604): a configuration or blob with another is refused
/// with ALSM_ERR_NOT_BUILT.
pub const ALSM_FEATURE_INHIBITORY_RATIOS: u32 = 1 << 4;
/// Feature bit: `alsm_verify` works, and `alsm_reward` verifies the state before it learns
/// (docs/reliability.md). Without it `alsm_verify` returns ALSM_ERR_NOT_BUILT, a reward
/// learns without that check, and `alsm_save` checks only the state's bounds: a fault in
/// RAM goes unnoticed until a load refuses the blob, if ever. For cores with ECC or parity
/// RAM, or too little flash for the checks (about 7 KB).
pub const ALSM_FEATURE_INTEGRITY: u32 = 1 << 5;
/// The features of the library this header describes, a bitwise OR of ALSM_FEATURE_*, for
/// `#if`. The header in include/ describes the default build, which has them all; a build
/// with fewer features (`cargo build --no-default-features --features ...`) writes its own
/// copy of this header, with this line changed, to `include/alsm.h` beside its libalsm.a.
/// `alsm_features()` returns what the linked library has.
pub const ALSM_FEATURES: u32 = 63;

/// `alsm_set_target` object meaning "unknown" (testing).
pub const ALSM_TARGET_UNKNOWN: i32 = -1;

/// The library version, packed as `ALSM_VERSION`.
#[no_mangle]
pub extern "C" fn alsm_version() -> u32 {
    ALSM_VERSION
}

/// cbindgen:ignore
///
/// The features this crate was built with (ALSM_FEATURE_*): ALSM_FEATURES in a default build.
pub const BUILT_FEATURES: u32 = {
    let features = [
        (cfg!(feature = "f32"), ALSM_FEATURE_F32),
        (cfg!(feature = "fixed"), ALSM_FEATURE_FIXED),
        (cfg!(feature = "persist"), ALSM_FEATURE_PERSIST),
        (cfg!(feature = "rules"), ALSM_FEATURE_RULES),
        (
            cfg!(feature = "inhibitory-ratios"),
            ALSM_FEATURE_INHIBITORY_RATIOS,
        ),
        (cfg!(feature = "integrity"), ALSM_FEATURE_INTEGRITY),
    ];
    let mut bits = 0;
    let mut i = 0;
    while i < features.len() {
        if features[i].0 {
            bits |= features[i].1;
        }
        i += 1;
    }
    bits
};

// The header's value is every feature: that of the default build.
const _: () = assert!(
    ALSM_FEATURES
        == ALSM_FEATURE_F32
            | ALSM_FEATURE_FIXED
            | ALSM_FEATURE_PERSIST
            | ALSM_FEATURE_RULES
            | ALSM_FEATURE_INHIBITORY_RATIOS
            | ALSM_FEATURE_INTEGRITY
);

/// The features the linked library was built with, a bitwise OR of ALSM_FEATURE_*. A
/// program can check at start that it links the library its header describes:
/// `alsm_features() == ALSM_FEATURES`.
///
/// @return the feature bits.
#[no_mangle]
pub extern "C" fn alsm_features() -> u32 {
    BUILT_FEATURES
}

/// The seed of the reservoir table compiled into this library: ALSM_RESERVOIR_SEED, unless
/// the library was built with the environment variable ALSM_RESERVOIR_SEED set to another.
/// `alsm_init` accepts this seed only.
///
/// @return the seed (`alsm_config_t.seed` must equal it).
#[no_mangle]
pub extern "C" fn alsm_reservoir_seed() -> u64 {
    flash::SEED
}

// The defaults in the header's comments come from `alsm::config`; keep them in step.
const _: () = assert!(alsm::config::FINAL_LEARNING_STEP == 180_000);
