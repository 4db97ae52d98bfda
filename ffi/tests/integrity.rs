//! State integrity through the C ABI: a state corrupted in RAM is caught or harmless, save
//! writes only what load accepts, a glitch of the sensor does not erase the learning, and
//! misaligned pointers get a status.
//!
//! `corruption_sweep` prints its figures (`cargo test -p alsm-ffi --test integrity -- --nocapture`).
//! A debug build sweeps every 61st byte of the state; a release build sweeps every byte
//! (`cargo test --release -p alsm-ffi --test integrity`), and `ALSM_SWEEP_STRIDE=k` picks
//! another stride.
#![cfg(not(miri))] // thousands of steps of a 150-neuron network

use alsm_ffi::*;

/// Every call below passes pointers that are NULL or valid for what the call reads or
/// writes (the `# Safety` contract of each entry point), unless a test says otherwise.
mod c {
    use alsm_ffi::*;

    pub fn init(n: u32, arithmetic: u32) -> Box<alsm_t> {
        let mut s = Box::new(alsm_t::zeroed());
        let mut c = alsm_config_t::from(&alsm::Config::default());
        (c.n_objects, c.arithmetic, c.seed) = (n, arithmetic, alsm_reservoir_seed());
        // SAFETY: a live boxed state and a local config.
        assert_eq!(unsafe { alsm_init(&mut *s, &c) }, ALSM_OK);
        s
    }

    /// A copy of the state's bytes in a new box.
    pub fn copy(s: &alsm_t) -> Box<alsm_t> {
        let mut t = Box::new(alsm_t::zeroed());
        // SAFETY: two distinct live states of ALSM_STATE_SIZE bytes each.
        unsafe { core::ptr::copy_nonoverlapping(s, &mut *t, 1) };
        t
    }

    /// The state's byte `at`, to be corrupted.
    pub fn byte(s: &mut alsm_t, at: usize) -> &mut u8 {
        assert!(at < ALSM_STATE_SIZE);
        // SAFETY: `at` is inside the state, which is plain bytes; the reference borrows it.
        unsafe { &mut *(s as *mut alsm_t).cast::<u8>().add(at) }
    }

    pub fn set_target(s: &mut alsm_t, object: i32) -> i32 {
        // SAFETY: a live state.
        unsafe { alsm_set_target(s, object) }
    }
    pub fn step(s: &mut alsm_t, sto: &[f32]) -> i32 {
        // SAFETY: a live state and `sto.len()` readable floats.
        unsafe { alsm_step(s, sto.as_ptr(), sto.len()) }
    }
    pub fn reward(s: &mut alsm_t, kind: i32, object: i32) -> i32 {
        // SAFETY: a live state.
        unsafe { alsm_reward(s, kind, object) }
    }
    pub fn clear(s: &mut alsm_t) -> i32 {
        // SAFETY: a live state.
        unsafe { alsm_clear_outputs(s) }
    }
    pub fn predict(s: &alsm_t) -> (i32, i32, f32) {
        let (mut object, mut ambiguity) = (-9, -9.0);
        // SAFETY: a live state and two locals.
        let code = unsafe { alsm_predict(s, &mut object, &mut ambiguity) };
        (code, object, ambiguity)
    }
    pub fn outputs(s: &alsm_t, out: &mut [f32]) -> i32 {
        // SAFETY: a live state and `out.len()` writable floats.
        unsafe { alsm_outputs(s, out.as_mut_ptr(), out.len()) }
    }
    pub fn stats(s: &alsm_t, st: &mut alsm_stats_t) -> i32 {
        // SAFETY: a live state and a local.
        unsafe { alsm_stats(s, st) }
    }
    pub fn checksum(s: &alsm_t) -> (i32, u32) {
        let mut sum = 0;
        // SAFETY: a live state and a local.
        let code = unsafe { alsm_checksum(s, &mut sum) };
        (code, sum)
    }
    pub fn verify(s: &alsm_t) -> i32 {
        // SAFETY: a live state.
        unsafe { alsm_verify(s) }
    }
    pub fn save(s: &alsm_t, buf: &mut [u8]) -> (i32, usize) {
        let mut written = 0;
        // SAFETY: a live state, `buf.len()` writable bytes and a local.
        let code = unsafe { alsm_save(s, buf.as_mut_ptr(), buf.len(), &mut written) };
        (code, written)
    }
    pub fn load(s: &mut alsm_t, blob: &[u8]) -> i32 {
        // SAFETY: a live state and `blob.len()` readable bytes.
        unsafe { alsm_load(s, blob.as_ptr(), blob.len()) }
    }
}

#[path = "support/reach.rs"]
mod reach;
use reach::sto;

/// One reach of 300 steps toward `target`, learning (and rewarded) or testing; at step 150
/// the STO of every object is `glitch` for `burst` steps, with alternating signs. Whether
/// the prediction at its end was `target`.
fn reach(
    s: &mut alsm_t,
    n: usize,
    target: usize,
    learn: bool,
    glitch: Option<(f32, usize)>,
) -> bool {
    let object = if learn {
        target as i32
    } else {
        ALSM_TARGET_UNKNOWN
    };
    assert_eq!(c::set_target(s, object), ALSM_OK);
    if !learn {
        assert_eq!(c::clear(s), ALSM_OK);
    }
    for k in 0..300 {
        let mut x: Vec<f32> = (0..n).map(|i| sto(target, i, k)).collect();
        if let Some((g, burst)) = glitch {
            if (150..150 + burst).contains(&k) {
                x.iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = if i % 2 == 0 { g } else { -g });
            }
        }
        assert_eq!(c::step(s, &x), ALSM_OK);
    }
    let (code, predicted, _) = c::predict(s);
    assert_eq!(code, ALSM_OK);
    if learn {
        assert_eq!(c::reward(s, ALSM_REWARD_AUTO, target as i32), ALSM_OK);
    }
    predicted == target as i32
}

/// A state that learned `reaches` alternating reaches over `n` objects.
fn trained(n: usize, arithmetic: u32, reaches: usize) -> Box<alsm_t> {
    let mut s = c::init(n as u32, arithmetic);
    for r in 0..reaches {
        reach(&mut s, n, r % n, true, None);
    }
    s
}

/// Correct predictions of 20 test reaches, on a copy.
fn accuracy(s: &alsm_t, n: usize) -> usize {
    let mut t = c::copy(s);
    (0..20)
        .filter(|&r| reach(&mut t, n, r % n, false, None))
        .count()
}

#[test]
fn a_glitch_past_the_valid_sto_range_does_not_erase_the_learning() {
    let sto_max = alsm::config::STO_MAX;
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        let base = trained(2, arithmetic, 40);
        let before = accuracy(&base, 2);
        assert!(
            before >= 18,
            "arithmetic {arithmetic}: the task is learned ({before}/20)"
        );
        for (glitch, burst) in [
            (1.0e5, 1),
            (-1.0e5, 1),
            (f32::MAX, 1),
            (-f32::MAX, 1),
            (sto_max, 1),
            (1.0e5, 5),
        ] {
            // The glitch falls into a learning reach, which is rewarded as usual.
            let mut s = c::copy(&base);
            reach(&mut s, 2, 0, true, Some((glitch, burst)));
            let after = accuracy(&s, 2);
            println!(
                "arithmetic {arithmetic}: {burst} step(s) of STO {glitch:e}: {before}/20 before, {after}/20 after"
            );
            assert_eq!(
                after, before,
                "arithmetic {arithmetic}, STO {glitch:e} x {burst}"
            );
            assert_eq!(c::verify(&s), ALSM_OK);
        }
    }
}

#[test]
fn a_restored_state_has_the_checksum_of_the_state_it_was_saved_from() {
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        // Mid-reach, two of eight objects: the unused rows of OUT have accumulated.
        let mut s = trained(2, arithmetic, 4);
        assert_eq!(c::set_target(&mut s, 1), ALSM_OK);
        for k in 0..120 {
            assert_eq!(c::step(&mut s, &[sto(1, 0, k), sto(1, 1, k)]), ALSM_OK);
        }
        let mut blob = vec![0u8; ALSM_SAVE_MAX_SIZE];
        let (code, len) = c::save(&s, &mut blob);
        assert_eq!(code, ALSM_OK);
        let mut back = Box::new(alsm_t::zeroed());
        assert_eq!(c::load(&mut back, &blob[..len]), ALSM_OK);
        assert_eq!(
            c::checksum(&back),
            c::checksum(&s),
            "arithmetic {arithmetic}"
        );
        assert_eq!(c::verify(&back), ALSM_OK);
        // The unused rows of OUT are the only difference (they are not saved).
        assert!(s.as_bytes() != back.as_bytes());
    }
}

#[test]
fn config_default_and_stats_write_every_byte() {
    let s = trained(2, ALSM_ARITHMETIC_F32, 1);
    for fill in [0x00u8, 0xA5, 0xFF] {
        let mut cfg = core::mem::MaybeUninit::<alsm_config_t>::uninit();
        let mut st = core::mem::MaybeUninit::<alsm_stats_t>::uninit();
        // SAFETY: both are local and as large as the types; they are filled before the calls
        // and read as bytes after them.
        let (cfg_bytes, st_bytes) = unsafe {
            core::ptr::write_bytes(cfg.as_mut_ptr(), fill, 1);
            core::ptr::write_bytes(st.as_mut_ptr(), fill, 1);
            assert_eq!(alsm_config_default(cfg.as_mut_ptr()), ALSM_OK);
            assert_eq!(alsm_stats(&*s, st.as_mut_ptr()), ALSM_OK);
            (
                *cfg.as_ptr().cast::<[u8; 64]>(),
                *st.as_ptr().cast::<[u8; 56]>(),
            )
        };
        let expected_cfg = alsm_config_t {
            seed: alsm_reservoir_seed(),
            ..alsm_config_t::from(&alsm::Config::default())
        };
        // SAFETY: alsm_config_t is 64 bytes of fields, no padding (a compile-time assert).
        let want_cfg = unsafe { *(&expected_cfg as *const alsm_config_t).cast::<[u8; 64]>() };
        assert_eq!(cfg_bytes, want_cfg, "fill {fill:#x}");
        let mut st2 = alsm_stats_t::default();
        assert_eq!(c::stats(&s, &mut st2), ALSM_OK);
        // SAFETY: alsm_stats_t is 56 bytes of fields, no padding (a compile-time assert).
        let want_st = unsafe { *(&st2 as *const alsm_stats_t).cast::<[u8; 56]>() };
        assert_eq!(st_bytes, want_st, "fill {fill:#x}");
    }
}

#[test]
fn reward_checks_the_kind_before_the_object() {
    let mut s = trained(2, ALSM_ARITHMETIC_FIXED, 1);
    let before = *s.as_bytes();
    assert_eq!(c::reward(&mut s, -1, 7), ALSM_ERR_INVALID_ARG);
    assert_eq!(c::reward(&mut s, 9, -5), ALSM_ERR_INVALID_ARG);
    assert_eq!(
        c::reward(&mut s, ALSM_REWARD_POS_KNOWN, 7),
        ALSM_ERR_OBJECT_RANGE
    );
    assert!(*s.as_bytes() == before);
}

/// The offsets of the bytes in which two states differ.
fn differing(a: &alsm_t, b: &alsm_t) -> Vec<usize> {
    (0..ALSM_STATE_SIZE)
        .filter(|&i| a.as_bytes()[i] != b.as_bytes()[i])
        .collect()
}

/// Every call that takes a state, on `s`: its status, and whether it wrote an output or
/// changed the state.
fn every_call(s: &mut alsm_t) -> Vec<(&'static str, i32, bool)> {
    let before = *s.as_bytes();
    let mut calls = Vec::new();
    let mut out = [7.5f32; 2];
    let mut st = alsm_stats_t {
        steps: 99,
        ..Default::default()
    };
    let mut blob = vec![0xEEu8; ALSM_SAVE_MAX_SIZE];
    let mut wrote = false;
    calls.push(("set_target", c::set_target(s, 0)));
    calls.push(("step", c::step(s, &[1.0, 2.0])));
    calls.push(("reward", c::reward(s, ALSM_REWARD_AUTO, 0)));
    calls.push(("clear_outputs", c::clear(s)));
    let (code, object, ambiguity) = c::predict(s);
    wrote |= object != -9 || ambiguity != -9.0;
    calls.push(("predict", code));
    calls.push(("outputs", c::outputs(s, &mut out)));
    wrote |= out != [7.5; 2];
    calls.push(("stats", c::stats(s, &mut st)));
    wrote |= st.steps != 99;
    let (code, sum) = c::checksum(s);
    wrote |= sum != 0;
    calls.push(("checksum", code));
    calls.push(("verify", c::verify(s)));
    let (code, written) = c::save(s, &mut blob);
    wrote |= written != 0 || blob.iter().any(|&b| b != 0xEE);
    calls.push(("save", code));
    let changed = *s.as_bytes() != before;
    calls
        .into_iter()
        .map(|(name, code)| (name, code, wrote || changed))
        .collect()
}

#[test]
fn a_corrupted_tag_size_or_target_is_refused_by_every_call() {
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        let base = trained(2, arithmetic, 2);
        // The object count and the target are where two states differ that differ only in
        // them.
        let three = c::init(3, arithmetic);
        let two = c::init(2, arithmetic);
        let n_at = differing(&two, &three);
        let mut t1 = c::copy(&two);
        assert_eq!(c::set_target(&mut t1, 1), ALSM_OK);
        let target_at = differing(&two, &t1);
        // The lowest byte of each (the others differ too: the CRC, the target's other bytes).
        assert!(!n_at.is_empty() && !target_at.is_empty());
        let spoils: [(&str, usize, u8); 5] = [
            ("arithmetic tag", 4, 0xFF),
            ("object count 0", n_at[0], 0),
            ("object count 255", n_at[0], 0xFF),
            ("target 5", target_at[0], 5),
            ("target 254", target_at[0], 0xFE),
        ];
        for (what, at, value) in spoils {
            let mut s = c::copy(&base);
            *c::byte(&mut s, at) = value;
            for (call, code, wrote) in every_call(&mut s) {
                assert_eq!(code, ALSM_ERR_CORRUPT, "{what}: {call}");
                assert!(!wrote, "{what}: {call} wrote");
            }
        }
        let mut s = c::copy(&base);
        assert!(every_call(&mut s)
            .iter()
            .all(|&(_, code, _)| code == ALSM_OK));
    }
}

#[test]
fn misaligned_pointers_get_a_status_from_every_entry_point() {
    let base = trained(2, ALSM_ARITHMETIC_F32, 1);
    // A state 4 bytes past an 8-byte boundary, holding a copy of the trained state.
    let mut words = vec![0u64; ALSM_STATE_WORDS + 1];
    let raw = words.as_mut_ptr().cast::<u8>();
    // SAFETY: the vector holds ALSM_STATE_SIZE + 8 bytes, so the state's bytes at offset 4
    // are inside it; the state is only ever read and written as bytes by this test, and as
    // an `alsm_t` pointer by the calls, which refuse it before any access.
    let odd = unsafe {
        core::ptr::copy_nonoverlapping(base.as_bytes().as_ptr(), raw.add(4), ALSM_STATE_SIZE);
        raw.add(4).cast::<alsm_t>()
    };
    let before = words.clone();
    let mut cfg = alsm_config_t::from(&alsm::Config::default());
    cfg.seed = alsm_reservoir_seed();
    let (mut object, mut ambiguity, mut sum, mut written) = (0i32, 0f32, 0u32, 0usize);
    let mut st = alsm_stats_t::default();
    let sto = [1.0f32; 2];
    let mut out = [0f32; 2];
    let mut blob = vec![0u8; ALSM_SAVE_MAX_SIZE];
    let (len, good) = {
        let (code, len) = c::save(&base, &mut blob);
        assert_eq!(code, ALSM_OK);
        (len, blob.clone())
    };
    // SAFETY: every pointer is valid for what the call would access; `odd` is misaligned,
    // which the calls refuse before they access it.
    let codes = unsafe {
        [
            alsm_init(odd, &cfg),
            alsm_set_target(odd, 0),
            alsm_step(odd, sto.as_ptr(), 2),
            alsm_reward(odd, ALSM_REWARD_AUTO, 0),
            alsm_clear_outputs(odd),
            alsm_outputs(odd, out.as_mut_ptr(), 2),
            alsm_predict(odd, &mut object, &mut ambiguity),
            alsm_stats(odd, &mut st),
            alsm_checksum(odd, &mut sum),
            alsm_verify(odd),
            alsm_save(odd, blob.as_mut_ptr(), blob.len(), &mut written),
            alsm_load(odd, good.as_ptr(), len),
        ]
    };
    assert_eq!(codes, [ALSM_ERR_ALIGN; 12]);
    assert!(words == before, "a refused call wrote into the state");

    // Misaligned buffers of an aligned state: 1 byte past a float, an int, a word.
    let mut s = c::copy(&base);
    let net: *mut alsm_t = &mut *s;
    let mut bytes = vec![0u64; 16];
    let p = bytes.as_mut_ptr().cast::<u8>();
    // SAFETY: `p + 1` is inside the 128-byte buffer, which is large enough for every
    // argument below; the calls refuse the misaligned pointers before any access.
    let codes = unsafe {
        let q = p.add(1);
        [
            alsm_step(net, q.cast(), 2),
            alsm_outputs(net, q.cast(), 2),
            alsm_predict(net, q.cast(), &mut ambiguity),
            alsm_predict(net, &mut object, q.cast()),
            alsm_stats(net, q.cast()),
            alsm_stats(net, p.add(4).cast()),
            alsm_checksum(net, q.cast()),
            alsm_save(net, blob.as_mut_ptr(), blob.len(), q.cast()),
            alsm_init(net, q.cast()),
            alsm_config_default(q.cast()),
        ]
    };
    assert_eq!(codes, [ALSM_ERR_ALIGN; 10]);
    assert!(
        bytes.iter().all(|&w| w == 0),
        "a refused call wrote a buffer"
    );
    assert!(
        s.as_bytes() == base.as_bytes(),
        "a refused call changed the state"
    );
    assert_eq!(written, 0);
}

/// What a state does in a short run: the statuses, predictions, outputs, saved blob and
/// checksum of every call, in order.
#[derive(PartialEq, Default)]
struct Trace {
    codes: Vec<i32>,
    values: Vec<u64>,
}

/// What the sweep counts.
#[derive(Default, Debug, Clone, Copy)]
struct Figures {
    corruptions: usize,
    /// Changed what the state does: the results of a run of the core's network on it,
    /// which checks nothing (or made it unreadable as a network).
    changed: usize,
    /// Of those, reported by alsm_verify or by another call's status.
    changed_reported: usize,
    /// Reported although the state would do the same (the CRC's own bytes, rows of the
    /// readout no object uses).
    reported_unchanged: usize,
    /// An object out of range, an ambiguity outside [0, 100] or a non-finite output with OK.
    bad_answers: usize,
    /// alsm_save answered OK and alsm_load refused the blob.
    saved_not_loaded: usize,
    /// The slow-changing part changed and alsm_verify said OK.
    slow_missed: usize,
}

/// A short run of `s` (a copy): a reach toward object 0 with a reward, a test reach, a save
/// and a load of the blob, the checksum. Checks every answer given with ALSM_OK.
fn run(s: &alsm_t, n: usize, f: &mut Figures) -> Trace {
    let mut s = c::copy(s);
    let mut t = Trace::default();
    let sto_n =
        |target: usize, k: usize| -> Vec<f32> { (0..n).map(|i| sto(target, i, k)).collect() };
    let answer = |s: &alsm_t, t: &mut Trace, f: &mut Figures| {
        let (code, object, ambiguity) = c::predict(s);
        t.codes.push(code);
        if code == ALSM_OK {
            if !(0..n as i32).contains(&object) || !(0.0..=100.0).contains(&ambiguity) {
                f.bad_answers += 1;
            }
            t.values.extend([object as u64, ambiguity.to_bits() as u64]);
        }
        let mut out = vec![0f32; n];
        let code = c::outputs(s, &mut out);
        t.codes.push(code);
        if code == ALSM_OK {
            f.bad_answers += out.iter().filter(|x| !x.is_finite()).count();
            t.values.extend(out.iter().map(|x| x.to_bits() as u64));
        }
    };
    t.codes.push(c::set_target(&mut s, 0));
    for k in 60..120 {
        t.codes.push(c::step(&mut s, &sto_n(0, k)));
    }
    answer(&s, &mut t, f);
    t.codes.push(c::reward(&mut s, ALSM_REWARD_AUTO, 0));
    t.codes.push(c::set_target(&mut s, ALSM_TARGET_UNKNOWN));
    for k in 60..120 {
        t.codes.push(c::step(&mut s, &sto_n(n - 1, k)));
    }
    answer(&s, &mut t, f);
    let mut blob = vec![0u8; ALSM_SAVE_MAX_SIZE];
    let (code, len) = c::save(&s, &mut blob);
    t.codes.push(code);
    if code == ALSM_OK {
        let mut back = Box::new(alsm_t::zeroed());
        let loaded = c::load(&mut back, &blob[..len]);
        if loaded != ALSM_OK {
            f.saved_not_loaded += 1;
        }
        t.codes.push(loaded);
        // FNV-1a of the blob: the learning it carries.
        let h = blob[..len].iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        t.values.push(h);
    }
    let (code, sum) = c::checksum(&s);
    t.codes.push(code);
    t.values.push(sum as u64);
    t
}

/// The same run as `run` on the core's network itself (a copy), which checks nothing
/// beyond the documented argument checks: what the corrupted state would do if no call
/// looked for corruption.
fn run_core<L: alsm::Learner + Clone>(net: &L, n: usize) -> Trace {
    let mut net = net.clone();
    let mut t = Trace::default();
    let code = |r: Result<(), alsm::Error>| if r.is_ok() { 0 } else { -1 };
    let sto_n =
        |target: usize, k: usize| -> Vec<f32> { (0..n).map(|i| sto(target, i, k)).collect() };
    let answer = |net: &L, t: &mut Trace| {
        let p = net.predict();
        t.values
            .extend([p.object as u64, p.ambiguity.to_bits() as u64]);
        let mut out = vec![0f32; n];
        net.outputs_f32(&mut out);
        t.values.extend(out.iter().map(|x| x.to_bits() as u64));
    };
    t.codes.push(code(net.set_target(Some(0))));
    for k in 60..120 {
        t.codes.push(code(net.step(&sto_n(0, k))));
    }
    answer(&net, &mut t);
    t.codes.push(code(net.reward_auto(0).map(|_| ())));
    t.codes.push(code(net.set_target(None)));
    for k in 60..120 {
        t.codes.push(code(net.step(&sto_n(n - 1, k))));
    }
    answer(&net, &mut t);
    let mut blob = vec![0u8; L::SAVE_MAX_SIZE];
    match net.save(&mut blob) {
        Ok(len) => t.values.extend(blob[..len].iter().map(|&b| b as u64)),
        Err(_) => t.codes.push(-2),
    }
    t.values.push(net.checksum() as u64);
    t
}

/// `run_core` on the network a state holds, if the core can read it at all (a tag, object
/// count or target out of range makes the state another network entirely: None).
fn core_trace(s: &alsm_t, n: usize) -> Option<Trace> {
    match (s.network(), s.fixed_network()) {
        (Some(net), _) => Some(run_core(net, n)),
        (_, Some(net)) => Some(run_core(net, n)),
        _ => None,
    }
}

/// The slow CRC of a state, if its shape is intact (as the core sees it).
fn slow_crc(s: &alsm_t) -> Option<u32> {
    match (s.network(), s.fixed_network()) {
        (Some(n), _) => Some(n.slow_crc()),
        (_, Some(n)) => Some(n.slow_crc()),
        _ => None,
    }
}

#[test]
fn corruption_sweep() {
    let stride: usize = std::env::var("ALSM_SWEEP_STRIDE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(if cfg!(debug_assertions) { 61 } else { 1 });
    let mut total = Figures::default();
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        for n in [2usize, 8] {
            let base = trained(n, arithmetic, 2 * n);
            let mut f = Figures::default();
            let reference = run(&base, n, &mut f);
            assert!(reference.codes.iter().all(|&c| c == ALSM_OK));
            let core_reference = core_trace(&base, n).unwrap();
            assert_eq!(c::verify(&base), ALSM_OK);
            let crc = slow_crc(&base).unwrap();
            for at in (0..ALSM_STATE_SIZE).step_by(stride) {
                let original = base.as_bytes()[at];
                for value in [0xFF, original ^ (1 << (at % 8))] {
                    if value == original {
                        continue;
                    }
                    let mut s = c::copy(&base);
                    *c::byte(&mut s, at) = value;
                    f.corruptions += 1;
                    let verified = c::verify(&s);
                    if verified == ALSM_OK && slow_crc(&s).is_some_and(|x| x != crc) {
                        f.slow_missed += 1;
                    }
                    let trace = run(&s, n, &mut f);
                    let reported = verified != ALSM_OK || trace.codes.iter().any(|&c| c != ALSM_OK);
                    // Behaviour is what the state would do unchecked: the core's run.
                    let changed = core_trace(&s, n).is_none_or(|t| t != core_reference);
                    if changed {
                        f.changed += 1;
                        f.changed_reported += reported as usize;
                    } else if reported {
                        f.reported_unchanged += 1;
                    }
                }
            }
            println!(
                "arithmetic {arithmetic}, {n} objects, every {stride}. byte: {} corruptions, {} changed what the state does, {} of them reported ({:.1} %), {} reported without a change; {} out-of-range answers with OK, {} saved blobs refused by load, {} changes of the CRC-covered part not reported",
                f.corruptions,
                f.changed,
                f.changed_reported,
                100.0 * f.changed_reported as f64 / f.changed.max(1) as f64,
                f.reported_unchanged,
                f.bad_answers,
                f.saved_not_loaded,
                f.slow_missed
            );
            assert_eq!(f.bad_answers, 0);
            assert_eq!(f.saved_not_loaded, 0);
            assert_eq!(f.slow_missed, 0);
            assert!(f.changed > 0);
            for (t, x) in [
                (&mut total.corruptions, f.corruptions),
                (&mut total.changed, f.changed),
                (&mut total.changed_reported, f.changed_reported),
            ] {
                *t += x;
            }
        }
    }
    println!(
        "all: {} corruptions, {} changed what the state does, {} of them reported ({:.1} %)",
        total.corruptions,
        total.changed,
        total.changed_reported,
        100.0 * total.changed_reported as f64 / total.changed as f64
    );
    assert!(2 * total.changed_reported >= total.changed);
}
