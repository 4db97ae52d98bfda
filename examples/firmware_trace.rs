//! Writes the firmware examples' synthetic STO trace as a C header on stdout:
//! `cargo run --example firmware_trace -- SEED > trace.h`.
#[path = "../c_examples/firmware/synthetic_trace.rs"]
mod synthetic_trace;

/// The firmware trace: 4 objects, 16 learning and 8 test reaches of 300 steps.
fn main() {
    let seed = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("seed"))
        .unwrap_or(7);
    let t = synthetic_trace::generate(seed, 4, 16, 8, 300);
    print!("{}", synthetic_trace::to_c_header(&t));
}
