//! Fuzz bytes become a trained state with stray bytes written over it, then a sequence of
//! C-ABI calls on it (`run_from_corrupted` in ffi/tests/support/calls.rs): every answer given
//! with ALSM_OK is in range, every saved blob loads, a refused call changes nothing.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
#[path = "../../ffi/tests/support/calls.rs"]
mod calls;

fuzz_target!(|data: &[u8]| {
    calls::run_from_corrupted(data);
});
