//! Builds `libalsm.a`, the C static library, from the `alsm` crate's C ABI (`alsm::ffi`).
//!
//! This crate exists so that the panic handler belongs to the staticlib alone: the `alsm`
//! rlib that Rust users link has none (a second one would clash with theirs). The core's
//! entry points are panic-free by construction; the handler is a last resort that never
//! returns, so no panic can unwind into C.
#![no_std]

// Link the core: its #[no_mangle] extern "C" functions are the library's symbols.
pub use alsm_core::ffi::*;

#[cfg(not(test))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Nothing sensible can be done for the caller; halt rather than return into C with a
    // broken state.
    loop {
        core::hint::spin_loop();
    }
}
