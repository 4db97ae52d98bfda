//! Builds `libalsm.a`, the C static library, from the C ABI crate `alsm-ffi`.
//!
//! This crate exists so that the panic handler belongs to the staticlib alone: the `alsm`
//! and `alsm-ffi` rlibs that Rust users link have none (a second one would clash with
//! theirs). The core's entry points are panic-free by construction; the handler is a last
//! resort that never returns, so no panic can unwind into C, and it stops in a way a
//! developer sees instead of spinning silently.
#![no_std]

// Link the C ABI: its #[no_mangle] extern "C" functions are the library's symbols.
pub use alsm_ffi::*;

// The C library's abort(), present wherever there is an operating system.
#[cfg(not(target_os = "none"))]
extern "C" {
    fn abort() -> !;
}

/// On a hosted target (Linux, macOS, ...) the C program links the C library anyway, so the
/// handler ends the process with `abort()`: SIGABRT, a core dump or a debugger stop, never a
/// hang.
#[cfg(not(target_os = "none"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: abort() takes nothing, touches no Rust state and does not return.
    unsafe { abort() }
}

/// On a bare-metal target (Cortex-M) the handler executes `bkpt`: with a debugger attached
/// the core halts right here; without one the breakpoint escalates to HardFault, so the
/// firmware's own HardFault handler (log, reset, watchdog) takes over. Should execution
/// ever continue past it, the loop keeps the handler from returning into C.
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        // SAFETY: `bkpt` only raises a debug event (or HardFault); it reads and writes no
        // memory or register that Rust relies on.
        unsafe { core::arch::asm!("bkpt #0", options(nomem, nostack)) };
    }
}

/// Makes a plain host link (`cc prog.c libalsm.a -lm`) work without `--gc-sections`.
///
/// The precompiled `core` for a hosted target is built to unwind, so its objects carry
/// unwind tables whose personality entry names `rust_eh_personality`; with no linker
/// garbage collection that reference stays and nothing in a no_std library defines it.
/// This library is built with panic = "abort" and never starts an unwind, so the routine
/// can never be called; if an unwinder ever did call it, aborting is the only safe answer.
/// Bare-metal targets build `core` with panic = "abort" and have no such reference, so
/// Cortex-M images are unchanged.
#[cfg(not(target_os = "none"))]
#[no_mangle]
extern "C" fn rust_eh_personality() -> ! {
    // SAFETY: as in the panic handler.
    unsafe { abort() }
}
