//! Turns arbitrary bytes into a sequence of C-ABI calls and checks the invariants after
//! every call. Shared by `ffi/tests/call_sequences.rs` (seeded, on every `cargo test`) and the
//! `calls` fuzz target (`fuzz/fuzz_targets/calls.rs`), which includes this file by path.
//!
//! Invariants checked:
//! - no call crashes or panics (a panic here is a finding);
//! - every return code is one the header documents for that function;
//! - a refused call leaves the bytes of both states, and every output argument, unchanged;
//! - an initialised state keeps every invariant of `Network::check_invariants` (finite and
//!   inside `config::bounds`), or of `FixedNetwork::check_invariants` for a fixed-point
//!   state, and every output, prediction and statistic read is finite;
//! - a state that was never initialised answers ALSM_ERR_NOT_INITIALISED;
//! - no call leaves a sound state failing `alsm_verify`, and a blob that `alsm_save` wrote
//!   is one that `alsm_load` accepts.
//!
//! `run_from_corrupted` starts instead from a trained state with bytes the fuzzer chose
//! written over it (a fault in RAM): then a call may also answer ALSM_ERR_CORRUPT (and
//! only then may the state fail `alsm_verify`), but every answer given with ALSM_OK is in
//! range, every saved blob loads, and a refused call still changes nothing.
//!
//! Pointers are NULL or valid (the C contract leaves nothing else defined: it is the
//! `# Safety` contract of every call below), lengths are random but never beyond the real
//! buffer, and floats come from a list of hostile values
//! (NaN, infinities, huge, subnormal, signed zero) or from raw bits. Init picks either
//! arithmetic (or now and then an unknown one), so saves and loads cover both blobs.

use alsm_ffi::*;

/// Longest buffer of inputs or outputs the driver passes.
const LANES: usize = 10;

/// Floats a careless caller or a broken sensor may pass.
const HOSTILE: [f32; 14] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::MAX,
    f32::MIN,
    1.0e30,
    -1.0e30,
    f32::MIN_POSITIVE,
    1.0e-45,
    -0.0,
    0.0,
    300.0,
    -300.0,
    1.0e7,
];

struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Bytes<'_> {
    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    /// A small integer, with the edges of i32 now and then.
    fn int(&mut self, lo: i32, hi: i32) -> i32 {
        match self.u8() {
            0 => i32::MIN,
            1 => i32::MAX,
            b => lo + (b as i32 % (hi - lo + 1)),
        }
    }
    fn len(&mut self, max: usize) -> usize {
        self.u8() as usize % (max + 1)
    }
    /// A float: hostile, in range, or raw bits.
    fn f32(&mut self) -> f32 {
        match self.u8() % 4 {
            0 => HOSTILE[self.u8() as usize % HOSTILE.len()],
            1 => f32::from_bits(self.u32()),
            _ => (self.u8() as f32 - 128.0) * 4.0,
        }
    }
    fn null(&mut self) -> bool {
        self.u8().is_multiple_of(16)
    }
    /// A buffer's length: once in `one_in` calls any length up to LANES, else the
    /// number of objects the state holds.
    fn objects(&mut self, one_in: u8, state: &alsm_t) -> usize {
        if self.u8().is_multiple_of(one_in) {
            self.len(LANES)
        } else {
            stated_objects(state)
        }
    }
}

/// What the driver knows of each state.
struct Harness {
    states: [Box<alsm_t>; 2],
    /// Whether each state may hold bytes that no call wrote (until an init or load).
    corrupt: [bool; 2],
    /// The last blob saved, to be loaded back (perhaps damaged).
    blob: Vec<u8>,
    calls: usize,
}

/// Counters of one run, for the callers' own assertions.
#[derive(Default, Debug, Clone, Copy)]
pub struct Outcome {
    pub calls: usize,
    pub ok: usize,
    pub refused: usize,
    pub saves: usize,
    pub loads_ok: usize,
    /// Of those, the saves and successful loads of fixed-point states.
    pub fixed_saves: usize,
    pub fixed_loads_ok: usize,
}

fn check_network(s: &alsm_t, corrupt: bool) {
    // SAFETY: a live state.
    let verified = unsafe { alsm_verify(s) };
    if s.is_initialised() && !corrupt {
        assert_eq!(
            verified, ALSM_OK,
            "a call left the state failing alsm_verify"
        );
    }
    if verified != ALSM_OK {
        return;
    }
    if let Some(net) = s.network() {
        if let Err(v) = net.check_invariants() {
            panic!("invariant broken: {v:?}");
        }
    }
    if let Some(net) = s.fixed_network() {
        if let Err(v) = net.check_invariants() {
            panic!("fixed-point invariant broken: {v:?}");
        }
    }
}

/// Runs the calls that `data` describes; panics on any broken invariant.
pub fn run(data: &[u8]) -> Outcome {
    let h = Harness {
        states: [Box::new(alsm_t::zeroed()), Box::new(alsm_t::zeroed())],
        corrupt: [false; 2],
        blob: Vec::new(),
        calls: 0,
    };
    drive(h, Bytes { data, pos: 0 })
}

/// A trained state of each arithmetic and object count (1 to 8; the rule options vary with
/// the count): 200 steps toward a target that changes every 50, each reach rewarded. Built
/// once, so that a run starts from a copy.
fn trained_states() -> &'static [Box<alsm_t>] {
    static STATES: std::sync::OnceLock<Vec<Box<alsm_t>>> = std::sync::OnceLock::new();
    STATES.get_or_init(|| {
        let mut all = Vec::new();
        for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
            for n in 1..=8usize {
                let mut state = Box::new(alsm_t::zeroed());
                let mut c = alsm_config_t::from(&alsm::Config::default());
                c.seed = alsm_reservoir_seed();
                (c.n_objects, c.arithmetic) = (n as u32, arithmetic);
                c.rule = (n as u32 * 37) & alsm::rule::bits::ALL;
                // SAFETY: a live state and a local config.
                assert_eq!(unsafe { alsm_init(&mut *state, &c) }, ALSM_OK);
                for k in 0..200 {
                    let sto: Vec<f32> = (0..n)
                        .map(|i| if i == k / 50 % n { 300.0 } else { -60.0 })
                        .collect();
                    // SAFETY: a live state and n floats.
                    assert_eq!(unsafe { alsm_step(&mut *state, sto.as_ptr(), n) }, ALSM_OK);
                    if k % 50 == 49 {
                        let object = (k / 50 % n) as i32;
                        // SAFETY: a live state.
                        let code = unsafe { alsm_reward(&mut *state, ALSM_REWARD_AUTO, object) };
                        assert_eq!(code, ALSM_OK);
                    }
                }
                all.push(state);
            }
        }
        all
    })
}

/// State 0 is a copy of one of `trained_states` (as `data` says), then up to 64 of its bytes
/// are overwritten with bytes of `data`; then the calls the rest of `data` describes run on
/// it, as in `run`.
pub fn run_from_corrupted(data: &[u8]) -> Outcome {
    let mut b = Bytes { data, pos: 0 };
    let states = trained_states();
    let mut state = Box::new(alsm_t::zeroed());
    // SAFETY: two distinct live states.
    unsafe {
        core::ptr::copy_nonoverlapping(&*states[b.u8() as usize % states.len()], &mut *state, 1)
    };
    let patches = b.u8() % 65;
    let raw = (&mut *state as *mut alsm_t).cast::<u8>();
    for _ in 0..patches {
        let at = (b.u8() as usize | (b.u8() as usize) << 8) % ALSM_STATE_SIZE;
        // SAFETY: `at` is inside the state, which is plain bytes.
        unsafe { *raw.add(at) = b.u8() };
    }
    let h = Harness {
        states: [state, Box::new(alsm_t::zeroed())],
        corrupt: [true, false],
        blob: Vec::new(),
        calls: 0,
    };
    drive(h, b)
}

/// Runs the calls that `b` describes on the states of `h`.
fn drive(mut h: Harness, mut b: Bytes<'_>) -> Outcome {
    let mut out = Outcome::default();
    while !b.done() && h.calls < 400 {
        h.calls += 1;
        // Weighted: init and load rebuild the reservoir, the costly part; steps are cheap.
        let op = match b.u8() % 32 {
            0 => 0,
            1 | 2 => 10,
            3 => 1,
            4..=13 => 2,
            14..=19 => 3,
            20..=22 => 4,
            23 => 5,
            24 | 25 => 6,
            26 | 27 => 7,
            28 => 8,
            _ => 9,
        };
        let which = (b.u8() % 2) as usize;
        let null_state = b.null();
        let before = [*h.states[0].as_bytes(), *h.states[1].as_bytes()];
        let initialised = h.states[which].is_initialised();
        let ptr: *mut alsm_t = if null_state {
            core::ptr::null_mut()
        } else {
            &mut *h.states[which]
        };
        let (code, allowed): (i32, &[i32]) = match op {
            0 => {
                let mut c = alsm_config_t::from(&alsm::Config::default());
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                assert_eq!(unsafe { alsm_config_default(&mut c) }, ALSM_OK);
                c.n_objects = b.int(0, 9) as u32;
                // Mostly the library's reservoir seed (the only one init accepts), now and
                // then another, which must be refused.
                if b.u8().is_multiple_of(8) {
                    c.seed = b.u8() as u64;
                } else {
                    c.seed = alsm_reservoir_seed();
                }
                if b.u8().is_multiple_of(2) {
                    c.lr_setting = b.int(0, 7) as u32;
                    c.cl_setting = b.int(0, 7) as u32;
                }
                match b.u8() % 8 {
                    0 => c.tf = b.u32(),
                    1 => c.eta = b.f32(),
                    2 => c.charge_unit = b.f32(),
                    3 => c.input_gain = b.f32(),
                    4 => c.readout_init = b.f32(),
                    5 => c.spectral_radius = b.f32(),
                    6 => c.rule = b.int(0, 40) as u32,
                    _ => {}
                }
                c.arithmetic = match b.u8() % 16 {
                    0..=7 => ALSM_ARITHMETIC_F32,
                    8..=14 => ALSM_ARITHMETIC_FIXED,
                    _ => b.u32(), // almost always unknown: ALSM_ERR_CONFIG
                };
                let cfg: *const alsm_config_t = if b.null() { core::ptr::null() } else { &c };
                (
                    // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                    unsafe { alsm_init(ptr, cfg) },
                    &[ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_CONFIG],
                )
            }
            1 => (
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                unsafe { alsm_set_target(ptr, b.int(-2, 9)) },
                &[
                    ALSM_OK,
                    ALSM_ERR_NULL,
                    ALSM_ERR_NOT_INITIALISED,
                    ALSM_ERR_OBJECT_RANGE,
                ],
            ),
            2 | 3 => {
                let mut sto = [0.0f32; LANES];
                let hostile = b.u8().is_multiple_of(4);
                for s in sto.iter_mut() {
                    *s = if hostile {
                        b.f32()
                    } else {
                        (b.u8() as f32 - 100.0) * 3.0
                    };
                }
                let n = b.objects(8, &h.states[which]);
                let p = if b.null() {
                    core::ptr::null()
                } else {
                    sto.as_ptr()
                };
                // Several steps with the same inputs, so the dynamics get somewhere.
                let repeat = if op == 3 { 1 + b.u8() as usize } else { 1 };
                let mut code = ALSM_OK;
                for _ in 0..repeat {
                    // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                    code = unsafe { alsm_step(ptr, p, n) };
                    if code != ALSM_OK {
                        break;
                    }
                }
                (
                    code,
                    &[
                        ALSM_OK,
                        ALSM_ERR_NULL,
                        ALSM_ERR_NOT_INITIALISED,
                        ALSM_ERR_LENGTH,
                        ALSM_ERR_NON_FINITE,
                    ],
                )
            }
            4 => (
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                unsafe { alsm_reward(ptr, b.int(-1, 4), b.int(-2, 9)) },
                &[
                    ALSM_OK,
                    ALSM_ERR_NULL,
                    ALSM_ERR_NOT_INITIALISED,
                    ALSM_ERR_INVALID_ARG,
                    ALSM_ERR_OBJECT_RANGE,
                ],
            ),
            5 => (
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                unsafe { alsm_clear_outputs(ptr) },
                &[ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_NOT_INITIALISED],
            ),
            6 => {
                let mut o = [7.5f32; LANES];
                let n = b.objects(4, &h.states[which]);
                let p = if b.null() {
                    core::ptr::null_mut()
                } else {
                    o.as_mut_ptr()
                };
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                let code = unsafe { alsm_outputs(ptr, p, n) };
                if code == ALSM_OK {
                    assert!(o[..n].iter().all(|x| x.is_finite()), "outputs not finite");
                } else {
                    assert!(o.iter().all(|&x| x == 7.5), "outputs written on error");
                }
                (
                    code,
                    &[
                        ALSM_OK,
                        ALSM_ERR_NULL,
                        ALSM_ERR_NOT_INITIALISED,
                        ALSM_ERR_LENGTH,
                    ],
                )
            }
            7 => {
                let (mut obj, mut amb) = (-77i32, -7.0f32);
                let po: *mut i32 = if b.null() {
                    core::ptr::null_mut()
                } else {
                    &mut obj
                };
                let pa: *mut f32 = if b.null() {
                    core::ptr::null_mut()
                } else {
                    &mut amb
                };
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                let code = unsafe { alsm_predict(ptr, po, pa) };
                if code == ALSM_OK {
                    let n = stated_objects(&h.states[which]) as i32;
                    assert!((0..n).contains(&obj), "prediction {obj} out of 0..{n}");
                    assert!((0.0..=100.0).contains(&amb), "ambiguity {amb}");
                } else {
                    assert!(obj == -77 && amb == -7.0, "predict wrote on error");
                }
                (code, &[ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_NOT_INITIALISED])
            }
            8 => {
                let mut st = alsm_stats_t {
                    steps: 99,
                    ..Default::default()
                };
                let p: *mut alsm_stats_t = if b.null() {
                    core::ptr::null_mut()
                } else {
                    &mut st
                };
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                let code = unsafe { alsm_stats(ptr, p) };
                if code == ALSM_OK {
                    let floats = [
                        st.peak_charge,
                        st.leak,
                        st.learning_rate,
                        st.omega_in,
                        st.omega_out,
                    ];
                    assert!(
                        floats.iter().all(|x| x.is_finite()),
                        "stats not finite: {st:?}"
                    );
                    assert!(
                        (0.0..=1.0).contains(&st.learning_rate),
                        "LR {}",
                        st.learning_rate
                    );
                } else {
                    assert_eq!(st.steps, 99, "stats written on error");
                }
                (code, &[ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_NOT_INITIALISED])
            }
            9 => {
                let mut buf = vec![0xEEu8; ALSM_SAVE_MAX_SIZE + 16];
                let len = if b.u8().is_multiple_of(4) {
                    b.u32() as usize % buf.len()
                } else {
                    buf.len()
                };
                let mut written = 31337usize;
                let pw: *mut usize = if b.null() {
                    core::ptr::null_mut()
                } else {
                    &mut written
                };
                let pb = if b.null() {
                    core::ptr::null_mut()
                } else {
                    buf.as_mut_ptr()
                };
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                let code = unsafe { alsm_save(ptr, pb, len, pw) };
                if code == ALSM_OK {
                    assert!(written <= len && written <= ALSM_SAVE_MAX_SIZE);
                    assert!(
                        buf[written..].iter().all(|&x| x == 0xEE),
                        "wrote past the blob"
                    );
                    h.blob = buf[..written].to_vec();
                    // Save writes only what load accepts.
                    let mut back = Box::new(alsm_t::zeroed());
                    // SAFETY: a live state and the blob's bytes.
                    let loaded = unsafe { alsm_load(&mut *back, h.blob.as_ptr(), written) };
                    assert_eq!(loaded, ALSM_OK, "a saved blob does not load");
                    out.saves += 1;
                    out.fixed_saves += h.states[which].fixed_network().is_some() as usize;
                } else {
                    assert!(
                        written == 31337 && buf.iter().all(|&x| x == 0xEE),
                        "save wrote on error"
                    );
                }
                (
                    code,
                    &[
                        ALSM_OK,
                        ALSM_ERR_NULL,
                        ALSM_ERR_NOT_INITIALISED,
                        ALSM_ERR_BUFFER_TOO_SMALL,
                    ],
                )
            }
            _ => {
                // Load the last blob (perhaps damaged), or raw fuzz bytes.
                let mut blob = if h.blob.is_empty() || b.u8().is_multiple_of(4) {
                    let n = b.len(64);
                    (0..n).map(|_| b.u8()).collect()
                } else {
                    h.blob.clone()
                };
                match b.u8() % 4 {
                    0 if !blob.is_empty() => {
                        let at = b.u32() as usize % blob.len();
                        blob[at] ^= 1 << (b.u8() % 8);
                    }
                    1 => {
                        let keep = b.u32() as usize % (blob.len() + 1);
                        blob.truncate(keep);
                    }
                    _ => {}
                }
                let p = if b.null() {
                    core::ptr::null()
                } else {
                    blob.as_ptr()
                };
                // SAFETY: every pointer is NULL or valid for the sizes passed (see the module docs).
                let code = unsafe { alsm_load(ptr, p, blob.len()) };
                if code == ALSM_OK {
                    out.loads_ok += 1;
                    out.fixed_loads_ok += h.states[which].fixed_network().is_some() as usize;
                }
                (code, &ALSM_LOAD_CODES)
            }
        };
        // A state that holds stray bytes may be refused as corrupted by any call.
        let corrupt = h.corrupt[which] && !null_state;
        assert!(
            (allowed.contains(&code) || (corrupt && code == ALSM_ERR_CORRUPT))
                && ALSM_STATUS_CODES.contains(&code),
            "op {op}: undocumented return code {code}"
        );
        // Every function but init and load needs an initialised state.
        if !initialised && !null_state && op != 0 && op != 10 {
            assert!(
                code == ALSM_ERR_NOT_INITIALISED || (corrupt && code == ALSM_ERR_CORRUPT),
                "op {op} on a fresh state: {code}"
            );
        }
        if code == ALSM_OK && !null_state && (op == 0 || op == 10) {
            h.corrupt[which] = false;
        }
        if null_state {
            assert_eq!(code, ALSM_ERR_NULL, "op {op} with a NULL state");
        }
        if code == ALSM_OK {
            out.ok += 1;
        } else {
            out.refused += 1;
            let after = [*h.states[0].as_bytes(), *h.states[1].as_bytes()];
            assert!(before == after, "op {op}: code {code} changed a state");
        }
        check_network(&h.states[0], h.corrupt[0]);
        check_network(&h.states[1], h.corrupt[1]);
    }
    out.calls = h.calls;
    out
}

/// The number of objects the state is configured with (2 if it is not initialised).
fn stated_objects(s: &alsm_t) -> usize {
    match (s.network(), s.fixed_network()) {
        (Some(n), _) => n.n_objects(),
        (_, Some(n)) => n.n_objects(),
        _ => 2,
    }
}
