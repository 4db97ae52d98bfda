//! Saving and restoring the state: `alsm_save` and `alsm_load` over the core's blobs.

use crate::flash::{FlashFixedNetwork, FlashNetwork};
use crate::network::{built_ratio, built_rule};
use crate::state::{
    aligned, apart, built_arithmetic, by_tag, known_arithmetic, overlaps, rebuild, slice,
    slice_mut, state_pointer, state_ref, with_net, write_out, Held,
};
use crate::status::{alsm_status_t, persist_code, run};
use crate::*;
use alsm::persist::{self, PersistError};
use alsm::Config;

const _: () = assert!(
    ALSM_SAVE_MAX_SIZE == FlashFixedNetwork::SAVE_MAX_SIZE
        && ALSM_SAVE_MAX_SIZE >= FlashNetwork::SAVE_MAX_SIZE,
    "ALSM_SAVE_MAX_SIZE is the larger blob of the two arithmetics"
);
const _: () = assert!(
    persist::ARITHMETIC_F32 == ALSM_ARITHMETIC_F32
        && persist::ARITHMETIC_FIXED == ALSM_ARITHMETIC_FIXED
);
const _: () = assert!(ALSM_SAVE_PREFIX_SIZE == persist::PREFIX_SIZE);
const _: () = assert!(ALSM_SAVE_FORMAT_VERSION == persist::FORMAT_VERSION);

/// Where a blob holds its rule options (`rule::bits`), after the prefix, the arithmetic, the
/// four sizes, the seed and three settings (alsm::persist's layout table).
const RULE_OFFSET: usize = 52;
/// Where it holds its inhibitory ratio (f32), after the rule options, eta and Cu.
pub(crate) const RATIO_OFFSET: usize = 64;

/// Saves everything learning and stepping changed (not the fixed reservoir, which is rebuilt
/// from the seed) as a little-endian blob ending in a CRC-32. Store it in flash with the
/// two-slot pattern of docs/reliability.md: write the inactive slot, verify it, then switch.
///
/// @param[in]  net      the state.
/// @param[out] buf      receives the blob; written only on success.
/// @param[in]  len      the length of `buf`: ALSM_SAVE_MAX_SIZE is always enough.
/// @param[out] written  the length of the blob, on success.
/// States of both arithmetics are saved, each in its own representation (the blob records
/// which); a fixed-point blob is larger (see ALSM_SAVE_MAX_SIZE).
///
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED,
///         ALSM_ERR_INVALID_ARG (`buf` overlaps `net`), or ALSM_ERR_BUFFER_TOO_SMALL.
/// @retval ALSM_ERR_INVALID_ARG  `written` points into `net`.
/// @retval ALSM_ERR_CORRUPT  the state fails `alsm_verify`: its blob would not load (or
///         would carry a fault into flash), so nothing is written. Without
///         ALSM_FEATURE_INTEGRITY, only the part of that check that needs no CRC: a value
///         out of its bound.
/// @retval ALSM_ERR_NOT_BUILT  the library was built without persistence (ALSM_FEATURES
///         lacks ALSM_FEATURE_PERSIST); checked first, nothing is written.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time;
/// `buf` is NULL or points to `len` writable bytes; `written` is NULL or points to a
/// writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn alsm_save(
    net: *const alsm_t,
    buf: *mut u8,
    len: usize,
    written: *mut usize,
) -> alsm_status_t {
    run(|| {
        if !cfg!(feature = "persist") {
            return Err(ALSM_ERR_NOT_BUILT);
        }
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        let s = unsafe { state_ref(net) }?;
        if buf.is_null() || written.is_null() {
            return Err(ALSM_ERR_NULL);
        }
        aligned(written)?;
        let size = with_net!(s.net(), n => n.save_size());
        if len < size {
            return Err(ALSM_ERR_BUFFER_TOO_SMALL);
        }
        if overlaps(net, buf, size) {
            return Err(ALSM_ERR_INVALID_ARG);
        }
        apart(net, written, 1)?;
        #[cfg(feature = "integrity")]
        s.verify()?;
        // Without the state's CRC, the bounds still: a blob that `alsm_load` would refuse
        // is not written.
        #[cfg(not(feature = "integrity"))]
        s.check_bounds()?;
        // SAFETY: `buf` is non-null and points to `len` writable bytes by the contract; the
        // slice covers only the first `size <= len` of them, and it does not overlap the
        // state read through `s` (checked above).
        let out = unsafe { slice_mut(buf, size) };
        let n = with_net!(s.net(), n => n.save(out)).map_err(persist_code)?;
        // SAFETY: `written` is non-null, writable (the contract) and apart from the state.
        unsafe { write_out(written, n) }
    })
}

/// Checks `blob` as an `L`'s, then zeroes the state behind `net` and restores the `L` in it.
///
/// # Safety
/// `net` is non-null and points to a writable `alsm_t` that no other call uses, apart from
/// `blob`.
unsafe fn restore<L: Held>(net: *mut alsm_t, blob: &[u8]) -> Result<(), alsm_status_t> {
    if let Err(e) = L::verify(blob) {
        // A build without the rule options, or without the inhibitory ratios, finds a blob
        // with one incompatible: say why.
        if e == PersistError::Incompatible {
            let word = |at: usize| {
                let bytes = blob.get(at..).and_then(|b| b.first_chunk::<4>());
                bytes.map(|b| u32::from_le_bytes(*b))
            };
            built_rule(word(RULE_OFFSET).unwrap_or(0))?;
            // A ratio out of range is incompatible with every build, so it is not asked.
            if let Some(ratio) = word(RATIO_OFFSET).map(f32::from_bits) {
                let config = Config {
                    inhibitory_ratio: ratio,
                    ..Config::default()
                };
                if config.validate(ALSM_MAX_OBJECTS as usize).is_ok() {
                    built_ratio(&config)?;
                }
            }
        }
        return Err(persist_code(e));
    }
    // The blob was verified, so the load cannot fail.
    // SAFETY: the contract of `restore` is `rebuild`'s.
    unsafe { rebuild(net, |n: &mut L| n.load(blob).map_err(persist_code)) }
}

/// Restores a state saved by `alsm_save`, rebuilding the reservoir from the stored seed
/// (which must be the library's, `alsm_reservoir_seed()`). The load replaces the whole state:
/// the restored state has the arithmetic the blob records (ALSM_ARITHMETIC_F32 or
/// ALSM_ARITHMETIC_FIXED), whatever `net` held before; `alsm_stats` and the results of the
/// next steps are those of that arithmetic. `net` need not be initialised: this is how
/// firmware starts after a reset. The blob is checked completely first; on any error `net`
/// is left exactly as it was.
///
/// @param[out] net  the state to restore into, ALSM_STATE_SIZE bytes.
/// @param[in]  buf  the blob; bytes after its declared length are ignored, so a whole flash
///                  slot may be passed.
/// @param[in]  len  the length of `buf`.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN (`net`), ALSM_ERR_INVALID_ARG (`buf`
///         overlaps `net`),
///         ALSM_ERR_BUFFER_TOO_SMALL (len < ALSM_SAVE_PREFIX_SIZE), ALSM_ERR_TRUNCATED,
///         ALSM_ERR_BAD_MAGIC, ALSM_ERR_FORMAT_VERSION, ALSM_ERR_CRC, ALSM_ERR_INCOMPATIBLE
///         (including a seed other than `alsm_reservoir_seed()`), or ALSM_ERR_CORRUPT.
/// @retval ALSM_ERR_NOT_BUILT  the library was built without persistence (checked first),
///         or the blob holds an arithmetic, rule options, or an inhibitory ratio whose
///         excitatory count is not the default's, that the library was built without (see
///         ALSM_FEATURES); `net` unchanged.
///
/// # Safety
/// `net` is NULL or points to a writable `alsm_t` that no other call uses at the same time;
/// `buf` is NULL or points to `len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn alsm_load(net: *mut alsm_t, buf: *const u8, len: usize) -> alsm_status_t {
    run(|| {
        if !cfg!(feature = "persist") {
            return Err(ALSM_ERR_NOT_BUILT);
        }
        state_pointer(net)?;
        if buf.is_null() {
            return Err(ALSM_ERR_NULL);
        }
        // No real buffer is longer than isize::MAX bytes (a slice may not be).
        let len = len.min(isize::MAX as usize);
        if overlaps(net, buf, len) {
            return Err(ALSM_ERR_INVALID_ARG);
        }
        // SAFETY: `buf` is non-null and points to `len` readable bytes by the contract,
        // len <= isize::MAX, and the bytes do not overlap the state written below.
        let blob = unsafe { slice(buf, len) };
        // The arithmetic word only picks the reader; each reader checks it again. A blob (its
        // magic word) of an arithmetic this build left out is refused here; any other
        // buffer gets the answer of a reader of this build.
        let stored = persist::stored_arithmetic(blob).unwrap_or(ALSM_ARITHMETIC_F32);
        let is_blob = blob.first_chunk::<4>() == Some(&persist::MAGIC.to_le_bytes());
        if is_blob && known_arithmetic(stored) && !built_arithmetic(stored) {
            return Err(ALSM_ERR_NOT_BUILT);
        }
        by_tag!(
            stored,
            // SAFETY: `net` is non-null and writable, no other call uses it (the contract),
            // and it lies apart from the blob (checked above).
            unsafe { restore::<FlashNetwork>(net, blob) },
            // SAFETY: as for the f32 network.
            unsafe { restore::<FlashFixedNetwork>(net, blob) }
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use alsm::rule::{bits, Rule};
    use alsm::{Config, Learner};

    /// The word at `offset` of the blob of a new network of `cfg` (the library's seed).
    fn word_at<L: Learner>(cfg: Config, offset: usize) -> u32 {
        let cfg = Config {
            seed: crate::flash::SEED,
            ..cfg
        };
        let mut buf = [0u8; ALSM_SAVE_MAX_SIZE];
        L::new(&cfg).unwrap().save(&mut buf).unwrap();
        u32::from_le_bytes(*buf[offset..].first_chunk::<4>().unwrap())
    }

    /// `RULE_OFFSET` and `RATIO_OFFSET` are where blobs of both arithmetics hold their rule
    /// options and their inhibitory ratio.
    #[test]
    fn the_rule_and_ratio_words_are_at_their_offsets() {
        let rule = Config {
            rule: Rule(bits::ALL),
            ..Config::default()
        };
        // 0.602 gives the default excitatory count, which every build takes.
        let ratio = Config {
            inhibitory_ratio: 0.602,
            ..Config::default()
        };
        for (cfg, offset, want) in [
            (rule, RULE_OFFSET, bits::ALL),
            (ratio, RATIO_OFFSET, 0.602f32.to_bits()),
        ] {
            assert_eq!(word_at::<FlashNetwork>(cfg, offset), want);
            assert_eq!(word_at::<FlashFixedNetwork>(cfg, offset), want);
        }
    }
}
