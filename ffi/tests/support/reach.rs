//! The test reach the C-ABI tests drive, shared by the unit tests (ffi/src/tests.rs) and the
//! integration tests that include this file by path.

/// The closing speed toward object k when the hand reaches for `target`, at step s of a
/// 300-step reach: a bell peaking at 300 px/s toward the target, a fifth of it away from the
/// others (with a small offset of their own).
pub fn sto(target: usize, k: usize, s: usize) -> f32 {
    let x = s as f32 / 300.0;
    let bell = 300.0 * 16.0 * x * x * (1.0 - x) * (1.0 - x);
    if k == target {
        bell
    } else {
        -0.2 * bell + 10.0 * k as f32
    }
}
