//! The C ABI called from Rust: each entry point's checks, refusals and round trips.

extern crate std;
use crate::state::state_bytes_used;
use crate::*;
use alsm::persist;
use alsm::rule;
use core::mem::MaybeUninit;

/// The entry points as these tests call them: with pointers that are NULL or point to live
/// values of the sizes the calls document (states of ALSM_STATE_SIZE bytes, buffers of the
/// lengths passed), which is each entry point's `# Safety` contract. Each wrapper has the
/// entry point's name and signature, so the tests read as C calls.
mod c {
    use crate::*;

    pub fn alsm_config_default(cfg: *mut alsm_config_t) -> alsm_status_t {
        // SAFETY: the tests' pointers are NULL or valid (see the module docs).
        unsafe { crate::alsm_config_default(cfg) }
    }
    pub fn alsm_init(net: *mut alsm_t, cfg: *const alsm_config_t) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_init(net, cfg) }
    }
    pub fn alsm_set_target(net: *mut alsm_t, object: i32) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_set_target(net, object) }
    }
    pub fn alsm_step(net: *mut alsm_t, sto: *const f32, n: usize) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_step(net, sto, n) }
    }
    pub fn alsm_reward(net: *mut alsm_t, kind: i32, object: i32) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_reward(net, kind, object) }
    }
    pub fn alsm_outputs(net: *const alsm_t, out: *mut f32, n: usize) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_outputs(net, out, n) }
    }
    pub fn alsm_predict(
        net: *const alsm_t,
        object: *mut i32,
        ambiguity: *mut f32,
    ) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_predict(net, object, ambiguity) }
    }
    pub fn alsm_stats(net: *const alsm_t, stats: *mut alsm_stats_t) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_stats(net, stats) }
    }
    pub fn alsm_checksum(net: *const alsm_t, checksum: *mut u32) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_checksum(net, checksum) }
    }
    pub fn alsm_save(
        net: *const alsm_t,
        buf: *mut u8,
        len: usize,
        written: *mut usize,
    ) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_save(net, buf, len, written) }
    }
    pub fn alsm_load(net: *mut alsm_t, buf: *const u8, len: usize) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_load(net, buf, len) }
    }
    pub fn alsm_verify(net: *const alsm_t) -> alsm_status_t {
        // SAFETY: as above.
        unsafe { crate::alsm_verify(net) }
    }
}
use c::{
    alsm_checksum, alsm_config_default, alsm_init, alsm_load, alsm_outputs, alsm_predict,
    alsm_reward, alsm_save, alsm_set_target, alsm_stats, alsm_step, alsm_verify,
};

/// A zeroed state, as `static alsm_t net;` gives in C.
struct Fresh(MaybeUninit<alsm_t>);
impl Fresh {
    fn ptr(&mut self) -> *mut alsm_t {
        self.0.as_mut_ptr()
    }
}
fn fresh() -> Fresh {
    Fresh(MaybeUninit::zeroed())
}

fn cfg(n: u32) -> alsm_config_t {
    let mut c = MaybeUninit::<alsm_config_t>::zeroed();
    assert_eq!(alsm_config_default(c.as_mut_ptr()), ALSM_OK);
    // SAFETY: (test) alsm_config_default returned OK, so it wrote the whole struct.
    let mut c = unsafe { c.assume_init() };
    c.n_objects = n;
    c
}

#[test]
fn state_fits_with_little_waste() {
    let used = state_bytes_used();
    std::println!("State uses {used} of ALSM_STATE_SIZE = {ALSM_STATE_SIZE} bytes");
    assert!(used <= ALSM_STATE_SIZE && ALSM_STATE_SIZE - used < 1024);
}

#[test]
fn uninitialised_state_is_refused() {
    let mut s = fresh();
    assert_eq!(
        alsm_step(s.ptr(), [0.0f32; 2].as_ptr(), 2),
        ALSM_ERR_NOT_INITIALISED
    );
    assert_eq!(alsm_set_target(s.ptr(), 0), ALSM_ERR_NOT_INITIALISED);
    assert_eq!(
        alsm_step(core::ptr::null_mut(), [0.0f32; 2].as_ptr(), 2),
        ALSM_ERR_NULL
    );
}

#[test]
fn init_step_reward_predict() {
    let mut s = fresh();
    let c = cfg(2);
    assert_eq!(alsm_init(s.ptr(), &c), ALSM_OK);
    assert_eq!(alsm_set_target(s.ptr(), 1), ALSM_OK);
    let steps = if cfg!(miri) { 20 } else { 200 };
    for _ in 0..steps {
        assert_eq!(alsm_step(s.ptr(), [-50.0f32, 300.0].as_ptr(), 2), ALSM_OK);
    }
    assert_eq!(alsm_reward(s.ptr(), ALSM_REWARD_AUTO, 1), ALSM_OK);
    let mut out = [7.0f32; 2];
    assert_eq!(alsm_outputs(s.ptr(), out.as_mut_ptr(), 2), ALSM_OK);
    assert_eq!(out, [0.0, 0.0], "a reward resets OUT");
    let (mut o, mut a) = (-5, -5.0);
    assert_eq!(alsm_predict(s.ptr(), &mut o, &mut a), ALSM_OK);
    assert!((0..2).contains(&o) && (0.0..=100.0).contains(&a));
    let mut st = alsm_stats_t::default();
    assert_eq!(alsm_stats(s.ptr(), &mut st), ALSM_OK);
    assert_eq!(st.steps, steps);
    assert_eq!(st.learning_step, steps as u32);
    assert_eq!(
        st.rewards_pos_known + st.rewards_neg_known + st.rewards_all_neg,
        1
    );
}

const RULES: [u32; 7] = [
    ALSM_RULE_DECAY_LEAK,
    ALSM_RULE_RESET_CHARGE,
    ALSM_RULE_NORMALISED_UPDATE,
    ALSM_RULE_CENTRED_READOUT,
    ALSM_RULE_REACH_AMBIGUITY,
    ALSM_RULE_LEAKY_OUTPUT,
    ALSM_RULE_BACKGROUND_CURRENT,
];

#[path = "../tests/support/reach.rs"]
mod reach;
use reach::sto;

/// Four learning reaches of 300 steps over 3 objects (R0/L5) through the C ABI, the first
/// three rewarded; the checksum at the end (OUT included).
fn run_c(rule: u32, arithmetic: u32) -> u32 {
    let mut s = fresh();
    let mut c = cfg(3);
    (c.rule, c.arithmetic, c.lr_setting, c.cl_setting) = (rule, arithmetic, 0, 5);
    assert_eq!(alsm_init(s.ptr(), &c), ALSM_OK, "rule {rule:#x}");
    for reach in 0..4 {
        let target = reach % 3;
        assert_eq!(alsm_set_target(s.ptr(), target as i32), ALSM_OK);
        for k in 0..300 {
            let x: [f32; 3] = core::array::from_fn(|i| sto(target, i, k));
            assert_eq!(alsm_step(s.ptr(), x.as_ptr(), 3), ALSM_OK);
        }
        if reach < 3 {
            assert_eq!(
                alsm_reward(s.ptr(), ALSM_REWARD_AUTO, target as i32),
                ALSM_OK
            );
        }
    }
    let mut sum = 0;
    assert_eq!(alsm_checksum(s.ptr(), &mut sum), ALSM_OK);
    sum
}

#[test]
#[cfg_attr(miri, ignore)] // thousands of steps per rule: far too long interpreted
fn rule_options_are_accepted_and_change_the_run() {
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        let paper = run_c(0, arithmetic);
        assert_eq!(paper, run_c(0, arithmetic), "deterministic");
        for rule in RULES {
            assert_ne!(
                run_c(rule, arithmetic),
                paper,
                "rule {rule:#x}, arithmetic {arithmetic}"
            );
        }
        assert_ne!(run_c(rule::bits::ALL, arithmetic), paper);
    }
}

#[test]
#[cfg_attr(miri, ignore)] // thousands of steps per rule: far too long interpreted
fn f32_rule_options_are_the_rust_network_bit_for_bit() {
    for rule in RULES.into_iter().chain([rule::bits::ALL]) {
        let mut c = cfg(3);
        (c.rule, c.lr_setting, c.cl_setting) = (rule, 0, 5);
        let mut net = alsm::DefaultNetwork::new(&c.to_config().unwrap()).unwrap();
        for reach in 0..4 {
            let target = reach % 3;
            net.set_target(Some(target)).unwrap();
            for k in 0..300 {
                let x: [f32; 3] = core::array::from_fn(|i| sto(target, i, k));
                net.step(&x).unwrap();
            }
            if reach < 3 {
                net.reward_auto(target).unwrap();
            }
        }
        assert_eq!(
            net.checksum(),
            run_c(rule, ALSM_ARITHMETIC_F32),
            "{rule:#x}"
        );
    }
}

#[test]
fn the_default_seed_is_the_librarys_and_no_other_is_accepted() {
    let mut c = cfg(2);
    assert_eq!(c.seed, alsm_reservoir_seed());
    assert_eq!(alsm_reservoir_seed(), crate::flash::SEED);
    let mut s = fresh();
    c.seed = c.seed.wrapping_add(1);
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        c.arithmetic = arithmetic;
        assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_CONFIG);
        assert_eq!(alsm_set_target(s.ptr(), 0), ALSM_ERR_NOT_INITIALISED);
    }
}

#[test]
fn bad_config_leaves_state_untouched() {
    let mut s = fresh();
    assert_eq!(alsm_init(s.ptr(), &cfg(2)), ALSM_OK);
    // (A pointer kept across the calls below would be invalidated by their &mut: take
    // the bytes afresh each time.)
    let snapshot = bytes(&s);
    for bad in [0u32, 9] {
        assert_eq!(alsm_init(s.ptr(), &cfg(bad)), ALSM_ERR_CONFIG);
    }
    let mut c = cfg(2);
    c.lr_setting = 7;
    assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_CONFIG);
    let mut c = cfg(2);
    c.eta = f32::NAN;
    assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_CONFIG);
    assert!(snapshot == bytes(&s), "a refused init changed the state");
}

/// The bytes of a state, to compare before and after a refused call.
fn bytes(s: &Fresh) -> [u8; ALSM_STATE_SIZE] {
    // SAFETY: (test) the state is ALSM_STATE_SIZE bytes, zeroed at creation.
    unsafe { core::ptr::read(s.0.as_ptr().cast()) }
}

/// The state as its own blob is refused before anything is read, leaving the state at
/// `before`; then the good blob loads and changes it.
fn refuses_its_own_bytes_then_loads(
    target: &mut Fresh,
    before: &[u8; ALSM_STATE_SIZE],
    good: &[u8],
    len: usize,
) {
    let own = target.ptr().cast::<u8>().cast_const();
    assert_eq!(alsm_load(target.ptr(), own, 64), ALSM_ERR_INVALID_ARG);
    assert!(bytes(target) == *before);
    assert_eq!(alsm_load(target.ptr(), good.as_ptr(), len), ALSM_OK);
    assert!(bytes(target) != *before);
}

/// A state that has learned something: init, then steps with a target and rewards.
fn learned(n: u32, steps: usize) -> Fresh {
    learned_in(ALSM_ARITHMETIC_F32, n, steps)
}

/// `learned` in either arithmetic.
fn learned_in(arithmetic: u32, n: u32, steps: usize) -> Fresh {
    let mut s = fresh();
    let mut c = cfg(n);
    c.arithmetic = arithmetic;
    assert_eq!(alsm_init(s.ptr(), &c), ALSM_OK);
    assert_eq!(alsm_set_target(s.ptr(), 0), ALSM_OK);
    let sto = [250.0f32, -40.0, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 0..steps {
        assert_eq!(alsm_step(s.ptr(), sto.as_ptr(), n as usize), ALSM_OK);
        if k % 97 == 96 {
            assert_eq!(alsm_reward(s.ptr(), ALSM_REWARD_AUTO, 0), ALSM_OK);
        }
    }
    s
}

/// After `steps` steps of the same calls, `a` and `b` save the same blob and report the
/// same statistics (with spikes).
fn assert_same_saved_state(a: &mut Fresh, b: &mut Fresh, steps: usize) {
    let (ba, la) = save(a);
    let (bb, lb) = save(b);
    assert_eq!(
        ba[..la],
        bb[..lb],
        "the saved states differ after {steps} steps"
    );
    let (mut sa, mut sb) = (alsm_stats_t::default(), alsm_stats_t::default());
    assert_eq!(alsm_stats(a.ptr(), &mut sa), ALSM_OK);
    assert_eq!(alsm_stats(b.ptr(), &mut sb), ALSM_OK);
    assert_eq!(sa, sb);
    assert!(sa.spikes > 0);
}

fn save(s: &mut Fresh) -> ([u8; ALSM_SAVE_MAX_SIZE], usize) {
    let mut buf = [0u8; ALSM_SAVE_MAX_SIZE];
    let mut written = 0usize;
    assert_eq!(
        alsm_save(s.ptr(), buf.as_mut_ptr(), buf.len(), &mut written),
        ALSM_OK
    );
    (buf, written)
}

/// Step `k` of the three-object stream on `a` and `b`, then `reward` (a kind, for object 1)
/// on both when given: their outputs must agree to the bit.
fn step_both_alike(a: &mut Fresh, b: &mut Fresh, k: usize, reward: Option<i32>) {
    let x = (k % 700) as f32 - 200.0;
    let sto = [x, 300.0 - x, -x];
    assert_eq!(alsm_step(a.ptr(), sto.as_ptr(), 3), ALSM_OK);
    assert_eq!(alsm_step(b.ptr(), sto.as_ptr(), 3), ALSM_OK);
    if let Some(kind) = reward {
        assert_eq!(alsm_reward(a.ptr(), kind, 1), ALSM_OK);
        assert_eq!(alsm_reward(b.ptr(), kind, 1), ALSM_OK);
    }
    let (mut oa, mut ob) = ([0f32; 3], [0f32; 3]);
    assert_eq!(alsm_outputs(a.ptr(), oa.as_mut_ptr(), 3), ALSM_OK);
    assert_eq!(alsm_outputs(b.ptr(), ob.as_mut_ptr(), 3), ALSM_OK);
    assert_eq!(oa.map(f32::to_bits), ob.map(f32::to_bits), "step {k}");
}

#[test]
fn save_load_through_the_c_abi_continues_bit_identically() {
    let steps = if cfg!(miri) { 20 } else { 10_000 };
    let mut a = learned(3, if cfg!(miri) { 100 } else { 3000 });
    let (blob, len) = save(&mut a);
    assert_eq!(len, 212 + 16 * 150 + 4 * 3 * 152);
    let mut b = fresh(); // never initialised, as after a reset
    assert_eq!(alsm_load(b.ptr(), blob.as_ptr(), len), ALSM_OK);
    for k in 0..steps {
        let kinds = [
            ALSM_REWARD_POS_KNOWN,
            ALSM_REWARD_NEG_KNOWN,
            ALSM_REWARD_ALL_NEG,
        ];
        let reward = (k % 500 == 499).then(|| kinds[k % 3]);
        step_both_alike(&mut a, &mut b, k, reward);
    }
    assert_same_saved_state(&mut a, &mut b, steps);
}

#[test]
fn every_load_error_leaves_the_state_bytes_untouched() {
    let mut src = learned(2, if cfg!(miri) { 10 } else { 400 });
    let (good, len) = save(&mut src);
    let mut target = learned(2, if cfg!(miri) { 5 } else { 50 });
    let before = bytes(&target);
    let mut tried = 0;
    let mut expect = |blob: &[u8], n: usize, code: i32| {
        assert_eq!(alsm_load(target.ptr(), blob.as_ptr(), n), code);
        assert!(bytes(&target) == before, "code {code}: the state changed");
        tried += 1;
    };
    let edited = |at: usize, value: u8| {
        let mut b = good;
        b[at] = value;
        b
    };
    // Fix the CRC after an edit, as a crafted blob would.
    let recrc = |b| with_crc(b, len);
    expect(&good, ALSM_SAVE_PREFIX_SIZE - 1, ALSM_ERR_BUFFER_TOO_SMALL);
    expect(&good, len - 1, ALSM_ERR_TRUNCATED);
    expect(&edited(1, b'X'), len, ALSM_ERR_BAD_MAGIC);
    expect(&recrc(edited(4, 9)), len, ALSM_ERR_FORMAT_VERSION);
    expect(&edited(len / 2, good[len / 2] ^ 4), len, ALSM_ERR_CRC);
    expect(&recrc(edited(20, 9)), len, ALSM_ERR_INCOMPATIBLE); // 9 objects > 8
    expect(&recrc(edited(16, 151)), len, ALSM_ERR_INCOMPATIBLE); // 151 neurons
    expect(&recrc(edited(211, 0x7F)), len, ALSM_ERR_CORRUPT); // v[0] = NaN
    assert_eq!(tried, 8);
    let mut null_target = |blob: *const u8| {
        assert_eq!(alsm_load(target.ptr(), blob, len), ALSM_ERR_NULL);
        assert!(bytes(&target) == before);
    };
    null_target(core::ptr::null());
    assert_eq!(
        alsm_load(core::ptr::null_mut(), good.as_ptr(), len),
        ALSM_ERR_NULL
    );
    refuses_its_own_bytes_then_loads(&mut target, &before, &good, len);
}

/// `b` with the CRC of its first `len` bytes recomputed, as a crafted blob would have it.
fn with_crc(mut b: [u8; ALSM_SAVE_MAX_SIZE], len: usize) -> [u8; ALSM_SAVE_MAX_SIZE] {
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(&b[..len - 4]);
    b[len - 4..len].copy_from_slice(&crc.to_le_bytes());
    b
}

/// A fixed-point state that has learned something, as `learned`.
fn learned_fixed(n: u32, steps: usize) -> Fresh {
    learned_in(ALSM_ARITHMETIC_FIXED, n, steps)
}

fn checksum(s: &mut Fresh) -> u32 {
    let mut sum = 0;
    assert_eq!(alsm_checksum(s.ptr(), &mut sum), ALSM_OK);
    sum
}

/// The fixed-point twin of `save_load_through_the_c_abi_continues_bit_identically`: the
/// outputs agree at every step, and from the first reward on (which clears OUT, whose
/// rows past the objects in use are not saved) the whole state, byte for byte.
#[test]
fn fixed_save_load_through_the_c_abi_continues_bit_identically() {
    // Under Miri a step of the 150 neurons takes seconds: two rewards in 8 steps.
    let steps = if cfg!(miri) { 8 } else { 10_000 };
    let every = if cfg!(miri) { 4 } else { 500 };
    let mut a = learned_fixed(3, if cfg!(miri) { 8 } else { 3000 });
    let (blob, len) = save(&mut a);
    assert_eq!(len, 212 + 16 * 150 + 4 * 3 * (2 * 150 + 3));
    let mut b = fresh(); // never initialised, as after a reset
    assert_eq!(alsm_load(b.ptr(), blob.as_ptr(), len), ALSM_OK);
    // SAFETY: (test) alsm_load returned OK, so the state is initialised.
    assert!(unsafe { &*b.ptr() }.fixed_network().is_some());
    let mut same_bytes = 0;
    for k in 0..steps {
        let kinds = [
            ALSM_REWARD_POS_KNOWN,
            ALSM_REWARD_NEG_KNOWN,
            ALSM_REWARD_ALL_NEG,
            ALSM_REWARD_AUTO,
        ];
        let reward = (k % every == every - 1).then(|| kinds[(k / every) % 4]);
        step_both_alike(&mut a, &mut b, k, reward);
        if k >= every - 1 {
            assert_eq!(checksum(&mut a), checksum(&mut b), "checksum at step {k}");
            assert!(bytes(&a) == bytes(&b), "state bytes differ at step {k}");
            same_bytes += 1;
        }
    }
    assert_eq!(same_bytes, steps - every + 1);
    assert_same_saved_state(&mut a, &mut b, steps);
}

#[test]
fn every_load_error_on_a_fixed_blob_leaves_the_state_bytes_untouched() {
    let mut src = learned_fixed(2, if cfg!(miri) { 10 } else { 400 });
    let (good, len) = save(&mut src);
    assert_eq!(
        persist::stored_arithmetic(&good),
        Some(ALSM_ARITHMETIC_FIXED)
    );
    // Fix the CRC after an edit, as a crafted blob would.
    let recrc = |b| with_crc(b, len);
    let put = |at: usize, value: &[u8]| {
        let mut b = good;
        b[at..at + value.len()].copy_from_slice(value);
        recrc(b)
    };
    let mut flipped = good;
    flipped[len / 2] ^= 4;
    let w_last = 208 + 16 * 150 + 8 * (2 * 150 - 1);
    let cases: [(&str, [u8; ALSM_SAVE_MAX_SIZE], usize, i32); 12] = [
        (
            "prefix",
            good,
            ALSM_SAVE_PREFIX_SIZE - 1,
            ALSM_ERR_BUFFER_TOO_SMALL,
        ),
        ("truncated", good, len - 1, ALSM_ERR_TRUNCATED),
        ("magic", put(0, b"aLSq"), len, ALSM_ERR_BAD_MAGIC),
        ("version 1", put(4, &[1]), len, ALSM_ERR_FORMAT_VERSION),
        ("crc", flipped, len, ALSM_ERR_CRC),
        ("objects", put(20, &[9]), len, ALSM_ERR_INCOMPATIBLE),
        (
            "seed",
            put(32, &[ALSM_RESERVOIR_SEED as u8 ^ 1]),
            len,
            ALSM_ERR_INCOMPATIBLE,
        ),
        ("arithmetic", put(12, &[2]), len, ALSM_ERR_INCOMPATIBLE),
        // Read as an f32 blob, it has the f32 reader's wrong length.
        ("as f32", put(12, &[0]), len, ALSM_ERR_CORRUPT),
        (
            "v[0] at V_PEAK",
            put(208, &(30i32 << 16).to_le_bytes()),
            len,
            ALSM_ERR_CORRUPT,
        ),
        (
            "W_o",
            put(w_last, &i64::MAX.to_le_bytes()),
            len,
            ALSM_ERR_CORRUPT,
        ),
        (
            "charge",
            put(208 + 1800, &u32::MAX.to_le_bytes()),
            len,
            ALSM_ERR_CORRUPT,
        ),
    ];
    // Into a fixed state, an f32 state and a state never initialised.
    let targets = [learned_fixed(3, 5), learned(2, 5), fresh()];
    for mut target in targets {
        let before = bytes(&target);
        for (name, blob, n, code) in &cases {
            assert_eq!(alsm_load(target.ptr(), blob.as_ptr(), *n), *code, "{name}");
            assert!(bytes(&target) == before, "{name}: the state changed");
        }
        assert_eq!(
            alsm_load(target.ptr(), core::ptr::null(), len),
            ALSM_ERR_NULL
        );
        // The good blob loads, as a fixed-point state whatever the target was.
        refuses_its_own_bytes_then_loads(&mut target, &before, &good, len);
        // SAFETY: (test) alsm_load returned OK, so the state is initialised.
        assert!(unsafe { &*target.ptr() }.fixed_network().is_some());
    }
}

#[test]
fn each_arithmetic_restores_over_either() {
    // A fixed blob over an f32 state gives a fixed state, and the other way round; each
    // saves back to the bytes it was loaded from.
    let mut f32_src = learned(2, if cfg!(miri) { 5 } else { 50 });
    let mut fixed_src = learned_fixed(2, if cfg!(miri) { 5 } else { 50 });
    let (f32_blob, f32_len) = save(&mut f32_src);
    let (fixed_blob, fixed_len) = save(&mut fixed_src);
    assert_eq!(f32_len, 212 + 16 * 150 + 4 * 2 * 152);
    assert_eq!(fixed_len, 212 + 16 * 150 + 4 * 2 * 303);
    let mut s = learned(2, 5);
    assert_eq!(alsm_load(s.ptr(), fixed_blob.as_ptr(), fixed_len), ALSM_OK);
    // SAFETY: (test) alsm_load returned OK.
    assert!(unsafe { &*s.ptr() }.fixed_network().is_some());
    let (again, len) = save(&mut s);
    assert_eq!(fixed_blob[..fixed_len], again[..len]);
    assert_eq!(alsm_load(s.ptr(), f32_blob.as_ptr(), f32_len), ALSM_OK);
    // SAFETY: (test) alsm_load returned OK.
    assert!(unsafe { &*s.ptr() }.network().is_some());
    let (again, len) = save(&mut s);
    assert_eq!(f32_blob[..f32_len], again[..len]);
}

#[test]
fn a_blob_of_another_seed_is_incompatible() {
    let mut src = learned(2, 50);
    let (mut blob, len) = save(&mut src);
    // The seed is at offset 32: make it another, with a valid CRC.
    blob[32] ^= 1;
    let blob = with_crc(blob, len);
    let mut target = learned(2, 5);
    let before = bytes(&target);
    assert_eq!(
        alsm_load(target.ptr(), blob.as_ptr(), len),
        ALSM_ERR_INCOMPATIBLE
    );
    assert!(bytes(&target) == before, "a refused load changed the state");
}

/// An inhibitory ratio of another excitatory count than the default's, at init and in a blob,
/// in both arithmetics: taken by a build with the feature `inhibitory-ratios`; refused with
/// ALSM_ERR_NOT_BUILT, the state untouched, by one without it (`cargo test -p alsm-ffi
/// --no-default-features --features f32,fixed,persist,rules`).
#[test]
fn another_excitatory_count_needs_the_inhibitory_ratios() {
    let built = cfg!(feature = "inhibitory-ratios");
    // Under Miri the fixed-point arithmetic only: each init builds the reservoir.
    let arithmetics = if cfg!(miri) {
        &[ALSM_ARITHMETIC_FIXED][..]
    } else {
        &[ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED]
    };
    const RATIO: usize = crate::persist::RATIO_OFFSET;
    for &arithmetic in arithmetics {
        let mut s = learned_in(arithmetic, 2, 20);
        let (blob, len) = save(&mut s);
        // The blob's ratio made 1.5 (60 excitatory neurons), with a valid CRC.
        let mut other = blob;
        other[RATIO..RATIO + 4].copy_from_slice(&1.5f32.to_le_bytes());
        let other = with_crc(other, len);
        let mut c = cfg(2);
        c.arithmetic = arithmetic;
        c.inhibitory_ratio = 1.5;
        let before = bytes(&s);
        // An invalid ratio in a blob is incompatible in every build.
        let mut bad = blob;
        bad[RATIO..RATIO + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let bad = with_crc(bad, len);
        assert_eq!(alsm_load(s.ptr(), bad.as_ptr(), len), ALSM_ERR_INCOMPATIBLE);
        assert!(bytes(&s) == before, "a refused load changed the state");
        if built {
            assert_eq!(alsm_load(s.ptr(), other.as_ptr(), len), ALSM_OK);
            assert_eq!(alsm_init(s.ptr(), &c), ALSM_OK);
        } else {
            assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_NOT_BUILT);
            assert_eq!(alsm_load(s.ptr(), other.as_ptr(), len), ALSM_ERR_NOT_BUILT);
            // The seed is checked first; the ratio before the arithmetic.
            c.seed ^= 1;
            assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_CONFIG);
            c.seed ^= 1;
            c.arithmetic = 7;
            assert_eq!(alsm_init(s.ptr(), &c), ALSM_ERR_NOT_BUILT);
            assert!(bytes(&s) == before, "a refused call changed the state");
        }
        // A ratio of the default count is taken by every build.
        c.arithmetic = arithmetic;
        c.inhibitory_ratio = 0.602;
        assert_eq!(alsm_init(s.ptr(), &c), ALSM_OK);
        let mut near = blob;
        near[RATIO..RATIO + 4].copy_from_slice(&0.602f32.to_le_bytes());
        let near = with_crc(near, len);
        assert_eq!(alsm_load(s.ptr(), near.as_ptr(), len), ALSM_OK);
    }
}

#[test]
fn save_errors_write_nothing() {
    // In both arithmetics: every refused save writes neither the buffer nor `written`, and
    // the good one writes exactly the blob's bytes.
    for (mut s, per_object) in [(learned(2, 5), 152), (learned_fixed(2, 5), 303)] {
        let mut buf = [0x5Au8; ALSM_SAVE_MAX_SIZE];
        let mut written = 12345usize;
        let needed = 212 + 16 * 150 + 4 * 2 * per_object;
        assert_eq!(
            alsm_save(s.ptr(), buf.as_mut_ptr(), needed - 1, &mut written),
            ALSM_ERR_BUFFER_TOO_SMALL
        );
        assert_eq!(
            alsm_save(s.ptr(), core::ptr::null_mut(), buf.len(), &mut written),
            ALSM_ERR_NULL
        );
        assert_eq!(
            alsm_save(s.ptr(), buf.as_mut_ptr(), buf.len(), core::ptr::null_mut()),
            ALSM_ERR_NULL
        );
        assert_eq!(
            alsm_save(core::ptr::null(), buf.as_mut_ptr(), buf.len(), &mut written),
            ALSM_ERR_NULL
        );
        assert!(buf.iter().all(|&b| b == 0x5A) && written == 12345);
        assert_eq!(
            alsm_save(s.ptr(), buf.as_mut_ptr(), needed, &mut written),
            ALSM_OK
        );
        assert_eq!(written, needed);
        assert!(buf[needed..].iter().all(|&b| b == 0x5A));
    }
    let mut u = fresh();
    let mut buf = [0x5Au8; ALSM_SAVE_MAX_SIZE];
    let mut written = 12345usize;
    assert_eq!(
        alsm_save(u.ptr(), buf.as_mut_ptr(), buf.len(), &mut written),
        ALSM_ERR_NOT_INITIALISED
    );
    assert!(buf.iter().all(|&b| b == 0x5A) && written == 12345);
    // The largest blob is a fixed-point one of ALSM_MAX_OBJECTS objects.
    let mut full = learned_fixed(ALSM_MAX_OBJECTS, 2);
    let (_, len) = save(&mut full);
    assert_eq!(len, ALSM_SAVE_MAX_SIZE);
}

#[test]
fn arguments_inside_the_state_are_refused_and_change_nothing() {
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        let mut s = if arithmetic == ALSM_ARITHMETIC_FIXED {
            learned_fixed(2, 5)
        } else {
            learned(2, 5)
        };
        let before = bytes(&s);
        let net = s.ptr();
        // Pointers to the state's first word, to a word in its middle and to its last word.
        let base = net.cast::<u8>();
        // SAFETY: (test) offsets within the ALSM_STATE_SIZE bytes of the state.
        let inside = [0, 4096, ALSM_STATE_SIZE - 8].map(|at| unsafe { base.add(at) });
        let (mut object, mut ambiguity, mut sum) = (-3i32, -3.0f32, 3u32);
        let mut buf = [0x5Au8; ALSM_SAVE_MAX_SIZE];
        let mut written = 7usize;
        for p in inside {
            let refused = [
                alsm_step(net, p.cast(), 2),
                alsm_outputs(net, p.cast(), 2),
                alsm_predict(net, p.cast(), &mut ambiguity),
                alsm_predict(net, &mut object, p.cast()),
                alsm_stats(net, p.cast()),
                alsm_checksum(net, p.cast()),
                alsm_save(net, buf.as_mut_ptr(), buf.len(), p.cast()),
                alsm_save(net, p, ALSM_SAVE_MAX_SIZE, &mut written),
                alsm_load(net, p, 64),
            ];
            assert_eq!(
                refused, [ALSM_ERR_INVALID_ARG; 9],
                "arithmetic {arithmetic}"
            );
            assert!(bytes(&s) == before, "a refused call changed the state");
        }
        assert_eq!((object, ambiguity, sum, written), (-3, -3.0, 3, 7));
        assert!(buf.iter().all(|&b| b == 0x5A));
        // Just past the state is apart from it.
        // SAFETY: (test) one past the end of the state, never dereferenced by this test.
        let after = unsafe { base.add(ALSM_STATE_SIZE) };
        assert_eq!(alsm_checksum(net, &mut sum), ALSM_OK);
        assert_ne!(after, base);
        assert_eq!(alsm_load(net, after, 0), ALSM_ERR_BUFFER_TOO_SMALL);
    }
}

/// `alsm_verify` is in a build with the feature `integrity`: a learned state (rewards
/// included) verifies. A build without it answers ALSM_ERR_NOT_BUILT and leaves the state
/// as it was, and its rewards, saves and loads work without the check (`cargo test -p
/// alsm-ffi --no-default-features --features f32,fixed,persist,rules`).
#[test]
fn verify_needs_the_integrity_feature() {
    let arithmetics = if cfg!(miri) {
        &[ALSM_ARITHMETIC_FIXED][..]
    } else {
        &[ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED]
    };
    let steps = if cfg!(miri) { 20 } else { 200 };
    for &arithmetic in arithmetics {
        let mut s = learned_in(arithmetic, 2, steps);
        let before = bytes(&s);
        if cfg!(feature = "integrity") {
            assert_eq!(alsm_verify(s.ptr()), ALSM_OK);
        } else {
            assert_eq!(alsm_verify(s.ptr()), ALSM_ERR_NOT_BUILT);
            assert!(bytes(&s) == before, "a refused verify changed the state");
        }
        let (blob, len) = save(&mut s);
        let mut copy = fresh();
        assert_eq!(alsm_load(copy.ptr(), blob.as_ptr(), len), ALSM_OK);
        let (mut saved, mut loaded) = (0u32, 1u32);
        assert_eq!(alsm_checksum(s.ptr(), &mut saved), ALSM_OK);
        assert_eq!(alsm_checksum(copy.ptr(), &mut loaded), ALSM_OK);
        assert_eq!(saved, loaded, "the loaded state is not the saved one");
        assert_eq!(alsm_reward(copy.ptr(), ALSM_REWARD_AUTO, 1), ALSM_OK);
    }
}
