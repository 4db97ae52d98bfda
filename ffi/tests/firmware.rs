//! The firmware examples under QEMU against the host library, bit for bit.
//!
//! Builds `c_examples/firmware` (libalsm.a for thumbv7em-none-eabihf and thumbv6m-none-eabi
//! in a nested target dir, then the three images), runs each in QEMU with a timeout, and
//! compares every output line except the `bench` line with the same trace run through the
//! library on the host: the Cortex-M4F f32 image with the host f32 network, both
//! fixed-point images (M4F and M0) with the host fixed-point network. It also checks that
//! the M0 image's fixed-point step and reward reach no soft-float routine, and that its
//! fixed-point step reaches no 64-bit multiply or division routine. The real-time images
//! (`make realtime`: one step per SysTick tick) are held to the same outputs and their
//! counters to the trace; how long their steps took is bench/realtime.sh's to report. The
//! images of the size-optimised library (cargo profile `small`) are held to the same outputs.
//!
//! Without the ARM tools the test says so and passes, except under CI (`CI` set), where the
//! tools are installed and their absence is a failure.

mod common;

#[path = "../../c_examples/firmware/synthetic_trace.rs"]
#[allow(dead_code)]
mod synthetic_trace;

use alsm_ffi::*;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const QEMU_TIMEOUT: Duration = Duration::from_secs(300);

fn have(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn tools_present() -> bool {
    let tools = [
        "arm-none-eabi-gcc",
        "arm-none-eabi-objdump",
        "qemu-system-arm",
        "make",
    ];
    let missing: Vec<_> = tools.iter().filter(|t| !have(t)).collect();
    if missing.is_empty() {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("CI must install the ARM tools (scripts/setup.sh); missing: {missing:?}");
    }
    eprintln!("SKIPPED: firmware test needs {missing:?} (see scripts/setup.sh)");
    false
}

fn f32_hex(x: f32) -> String {
    format!(" {:08x}", x.to_bits())
}

/// The firmware's main loop (c_examples/firmware/firmware.c), on the host, through the C ABI.
fn host_run(trace: &synthetic_trace::Trace, arithmetic: u32) -> String {
    let mut text = String::new();
    // SAFETY: `net` points to a live boxed state that only these calls use, and every other
    // pointer to a local value or buffer of the size passed.
    unsafe {
        let mut state = Box::new(std::mem::MaybeUninit::<alsm_t>::zeroed());
        let net = state.as_mut_ptr();
        let mut cfg = std::mem::MaybeUninit::<alsm_config_t>::zeroed();
        assert_eq!(alsm_config_default(cfg.as_mut_ptr()), ALSM_OK);
        // alsm_config_default returned OK, so it wrote the whole struct.
        let mut cfg = cfg.assume_init();
        cfg.n_objects = trace.objects as u32;
        cfg.lr_setting = trace.lr_setting;
        cfg.cl_setting = trace.cl_setting;
        cfg.seed = ALSM_RESERVOIR_SEED;
        cfg.arithmetic = arithmetic;
        assert_eq!(alsm_init(net, &cfg), ALSM_OK);
        let checksum = |phase: &str, text: &mut String| {
            let mut sum = 0u32;
            assert_eq!(alsm_checksum(net, &mut sum), ALSM_OK);
            writeln!(text, "checksum {phase} {sum:08x}").unwrap();
        };
        checksum("init", &mut text);
        let n = trace.objects;
        for (r, reach) in trace.reaches.iter().enumerate() {
            let target = reach.target as i32;
            if reach.learning {
                assert_eq!(alsm_set_target(net, target), ALSM_OK);
            } else {
                assert_eq!(alsm_set_target(net, ALSM_TARGET_UNKNOWN), ALSM_OK);
                assert_eq!(alsm_clear_outputs(net), ALSM_OK);
            }
            for sto in &reach.sto {
                assert_eq!(alsm_step(net, sto.as_ptr(), n), ALSM_OK);
            }
            if reach.learning {
                assert_eq!(alsm_reward(net, ALSM_REWARD_AUTO, target), ALSM_OK);
            } else {
                let (mut object, mut ambiguity) = (-1, 0.0f32);
                let mut out = vec![0.0f32; n];
                assert_eq!(alsm_predict(net, &mut object, &mut ambiguity), ALSM_OK);
                assert_eq!(alsm_outputs(net, out.as_mut_ptr(), n), ALSM_OK);
                write!(
                    text,
                    "test {r} target {target} predict {object} ambiguity{} out",
                    f32_hex(ambiguity)
                )
                .unwrap();
                out.iter().for_each(|&x| text.push_str(&f32_hex(x)));
                text.push('\n');
            }
        }
        let mut st = alsm_stats_t::default();
        assert_eq!(alsm_stats(net, &mut st), ALSM_OK);
        writeln!(
            text,
            "stats steps {} spikes {} rewards {} {} {}",
            st.steps, st.spikes, st.rewards_pos_known, st.rewards_neg_known, st.rewards_all_neg
        )
        .unwrap();
        checksum("final", &mut text);
    }
    text
}

fn run_qemu(machine: &str, elf: &Path) -> String {
    let mut cmd = Command::new("qemu-system-arm");
    cmd.args(["-machine", machine]);
    if machine.starts_with("mps2") {
        cmd.args(["-cpu", "cortex-m4"]);
    }
    cmd.args([
        "-nographic",
        "-semihosting-config",
        "enable=on,target=native",
        "-icount",
        "shift=0",
        "-kernel",
    ])
    .arg(elf)
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("spawn qemu");
    let deadline = Instant::now() + QEMU_TIMEOUT;
    loop {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!(
                "{machine} {}: QEMU did not exit within {QEMU_TIMEOUT:?}",
                elf.display()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("qemu output");
    // QEMU writes semihosting output (SYS_WRITE0) to its stderr.
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "{machine} {}: exit {:?}\n{text}",
        elf.display(),
        out.status
    );
    text
}

/// The output without the `bench` line (instruction counts and sizes).
fn exact_part(s: &str) -> String {
    s.lines()
        .filter(|l| !l.starts_with("bench "))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn is_soft_float(name: &str) -> bool {
    let n = name.trim_start_matches('_');
    let aeabi = name.starts_with("__aeabi_")
        && (name.starts_with("__aeabi_f")
            || name.starts_with("__aeabi_d")
            || name.ends_with("2f")
            || name.ends_with("2d"));
    let libgcc = name.starts_with("__")
        && [
            "sf3", "df3", "sf2", "df2", "sfsi", "sisf", "sfdi", "disf", "dfsi", "sidf", "dfdi",
            "didf", "sfdf", "dfsf",
        ]
        .iter()
        .any(|s| n.contains(s));
    aeabi || libgcc
}

/// The compiler's routines for multiplies and divisions wider than 32 bits (ARM EABI names
/// and the libgcc / compiler-builtins ones they call): on Cortex-M0, whose `MULS` is
/// 32 x 32 -> 32 bits, each i64 product is a call of some 37 instructions.
fn is_wide_arithmetic(name: &str) -> bool {
    let n = name.trim_start_matches('_');
    let routines = "aeabi_lmul aeabi_ldivmod aeabi_uldivmod muldi3 mulodi4 divdi3 udivdi3 \
        moddi3 umoddi3 udivmoddi4 divmoddi4 multi3 muloti4 divti3 udivti3 modti3 umodti3 \
        udivmodti4";
    routines.split_whitespace().any(|r| n == r)
}

/// Function -> functions it branches to (bl, b, b.w: calls and tail calls), from objdump.
fn call_graph(elf: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let text = common::tool_output("arm-none-eabi-objdump", &["-d", "--no-show-raw-insn"], elf);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut current = String::new();
    for line in text.lines() {
        if let Some(name) = line
            .strip_suffix(">:")
            .and_then(|l| l.split_once(" <"))
            .map(|(_, n)| n.to_string())
        {
            current = name;
            graph.entry(current.clone()).or_default();
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() < 3 || !fields[1].trim().starts_with('b') {
            continue;
        }
        let ops = fields[2];
        if let Some((_, target)) = ops.split_once('<') {
            let target = target.trim_end_matches('>');
            if !target.contains('+') && target != current {
                graph
                    .entry(current.clone())
                    .or_default()
                    .insert(target.to_string());
            }
        }
    }
    graph
}

/// Every function reachable from `root`, not descending into functions matching `prune`.
fn reachable(
    graph: &BTreeMap<String, BTreeSet<String>>,
    root: &str,
    prune: &dyn Fn(&str) -> bool,
) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo = vec![root.to_string()];
    while let Some(f) = todo.pop() {
        if !seen.insert(f.clone()) || (f != root && prune(&f)) {
            continue;
        }
        for g in graph.get(&f).into_iter().flatten() {
            todo.push(g.clone());
        }
    }
    seen
}

/// The one function whose (mangled) name contains every one of `parts`.
fn find(graph: &BTreeMap<String, BTreeSet<String>>, parts: &[&str]) -> String {
    let hits: Vec<_> = graph
        .keys()
        .filter(|k| parts.iter().all(|p| k.contains(p)))
        .collect();
    assert_eq!(hits.len(), 1, "functions containing {parts:?}: {hits:?}");
    hits[0].clone()
}

/// The mangled path of `alsm_ffi::float`, the module through which the C entry points enter
/// the f32 network (`FlashNetwork`, the generic `Network` on the flash tables).
const F32_ENTRY: &str = "8alsm_ffi5float";

fn check_m0_call_graph(elf: &Path) {
    let graph = call_graph(elf);
    // The methods of the generic `FixedNetwork<..>` (legacy mangling: `FixedNetwork$LT$..$GT$`).
    for method in ["$GT$4step", "$GT$6reward"] {
        let root = find(&graph, &["FixedNetwork", method]);
        let bad: Vec<_> = reachable(&graph, &root, &|_| false)
            .into_iter()
            .filter(|f| is_soft_float(f))
            .collect();
        assert!(bad.is_empty(), "{root} reaches soft float: {bad:?}");
    }
    // The C entry points, up to the f32 network (entered through `alsm_ffi::float`, whose
    // functions are never inlined): alsm_step's fixed path calls no soft float.
    let f32_network = |f: &str| f.contains(F32_ENTRY);
    for root in ["alsm_step", "alsm_reward"] {
        let seen = reachable(&graph, root, &f32_network);
        assert!(
            seen.iter().any(|f| f.contains("FixedNetwork")),
            "{root} -> fixed"
        );
        let bad: Vec<_> = seen.iter().filter(|f| is_soft_float(f)).collect();
        assert!(
            bad.is_empty(),
            "{root} (fixed path) reaches soft float: {bad:?}"
        );
    }
    // The fixed-point step (not the reward, whose eq. 4 stays in 64 bits) has no product or
    // division wider than 32 bits: its formats are chosen so (`alsm::q`).
    let step = find(&graph, &["FixedNetwork", "$GT$4step"]);
    let wide: Vec<_> = reachable(&graph, &step, &|_| false)
        .into_iter()
        .filter(|f| is_wide_arithmetic(f))
        .collect();
    assert!(
        wide.is_empty(),
        "{step} reaches 64-bit arithmetic: {wide:?}"
    );
    // The check can see them: the reward in the same image does reach a 64-bit multiply.
    let reward = find(&graph, &["FixedNetwork", "$GT$6reward"]);
    assert!(
        reachable(&graph, &reward, &|_| false)
            .iter()
            .any(|f| is_wide_arithmetic(f)),
        "the fixed-point reward on Cortex-M0 should call a 64-bit multiply"
    );
    // The check can see soft float: the f32 step in the same image does reach it.
    let f32_step = find(&graph, &[&format!("{F32_ENTRY}4step")]);
    assert!(
        reachable(&graph, &f32_step, &|_| false)
            .iter()
            .any(|f| is_soft_float(f)),
        "the f32 step on Cortex-M0 should call soft-float routines"
    );
}

/// Builds the make `goal` of `c_examples/firmware`, with libalsm.a in the cargo `profile`
/// (`release` or `small`), on the default build's trace (examples/firmware_trace.rs, seed 7)
/// into a directory of its own, and returns the trace and that directory (None, and nothing
/// built, without the Cortex-M tools). The libraries' target dir is shared (cargo locks it).
fn build_firmware(goal: &str, profile: &str) -> Option<(synthetic_trace::Trace, PathBuf)> {
    if !tools_present() {
        return None;
    }
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("firmware");
    let build = tmp.join(format!("build-{goal}-{profile}"));
    std::fs::create_dir_all(&build).unwrap();
    let trace = synthetic_trace::generate(7, 4, 16, 8, 300);
    let trace_h = build.join("trace.h");
    std::fs::write(&trace_h, synthetic_trace::to_c_header(&trace)).unwrap();
    let status = Command::new("make")
        .arg("-C")
        .arg(common::root().join("c_examples/firmware"))
        .arg(format!("BUILD={}", build.display()))
        .arg(format!("TRACE={}", trace_h.display()))
        .arg(format!("CARGO_TARGET_DIR={}", tmp.join("cargo").display()))
        .arg(format!("CARGO={}", env!("CARGO")))
        .arg(format!("CAPI_PROFILE={profile}"))
        .arg(goal)
        .status()
        .expect("make");
    assert!(status.success(), "building the firmware ({goal}) failed");
    Some((trace, build))
}

#[test]
#[cfg_attr(miri, ignore)]
fn firmware_matches_host_bit_for_bit() {
    let Some((trace, build)) = build_firmware("all", "release") else {
        return;
    };
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("firmware");

    let runs = images(&trace, "");
    assert!(runs[0].2.contains("test 23 "), "{}", runs[0].2);
    check_images_match_host(&runs, &build, "release");
    compile_docs_snippet(&common::root(), &tmp);
}

/// The library of the size-optimised profile (`small`: opt-level "s", the crates optimised as
/// one module) computes the same numbers: its images print the host's outputs too, and its
/// M0 step still reaches no soft-float or 64-bit multiply routine.
#[test]
#[cfg_attr(miri, ignore)]
fn small_profile_firmware_matches_host_bit_for_bit() {
    let Some((trace, build)) = build_firmware("all", "small") else {
        return;
    };
    check_images_match_host(&images(&trace, ""), &build, "small");
}

/// Runs each image of `runs` (built in `build`, libalsm.a of the cargo `profile`) in QEMU: it
/// must print a bench line and, apart from it, the host's output; and the M0 image's step
/// must keep to its call graph ([`check_m0_call_graph`]).
fn check_images_match_host(runs: &[(&str, String, String)], build: &Path, profile: &str) {
    for (machine, image, expected) in runs {
        let got = run_qemu(machine, &build.join(image));
        println!("{image} ({profile}):\n{got}");
        assert!(got.lines().any(|l| l.starts_with("bench ")), "{got}");
        assert_eq!(
            &exact_part(&got),
            expected,
            "{image} ({profile}) differs from the host"
        );
    }
    check_m0_call_graph(&build.join("microbit-fixed.elf"));
}

/// The three firmware images `{prefix}{board}-{arithmetic}.elf`, each with its QEMU machine
/// and the host's output on `trace` that it must print.
fn images(trace: &synthetic_trace::Trace, prefix: &str) -> [(&'static str, String, String); 3] {
    let f32 = host_run(trace, ALSM_ARITHMETIC_F32);
    let fixed = host_run(trace, ALSM_ARITHMETIC_FIXED);
    [
        ("mps2-an386", format!("{prefix}mps2-an386-f32.elf"), f32),
        (
            "mps2-an386",
            format!("{prefix}mps2-an386-fixed.elf"),
            fixed.clone(),
        ),
        ("microbit", format!("{prefix}microbit-fixed.elf"), fixed),
    ]
}

/// The `key value` pairs of the output's `bench` lines.
fn bench_fields(output: &str) -> BTreeMap<String, u64> {
    let mut fields = BTreeMap::new();
    for line in output.lines().filter_map(|l| l.strip_prefix("bench ")) {
        let words: Vec<&str> = line.split_whitespace().collect();
        for pair in words.chunks(2) {
            let value = pair[1].parse().unwrap_or_else(|_| panic!("bench {line}"));
            fields.insert(pair[0].to_string(), value);
        }
    }
    fields
}

/// The real-time firmware (c_examples/firmware/realtime.c: one step per SysTick tick, the
/// rewards in the main loop) computes what the host computes, bit for bit, and its counters
/// agree with the trace and with each other. How long anything took is not checked here
/// (bench/realtime.sh reports it): the checks hold for a step of any cost.
#[test]
#[cfg_attr(miri, ignore)]
fn realtime_firmware_matches_host_and_counts_agree() {
    let Some((trace, build)) = build_firmware("realtime", "release") else {
        return;
    };
    let steps: u64 = trace.reaches.iter().map(|r| r.sto.len() as u64).sum();
    let rewards = trace.reaches.iter().filter(|r| r.learning).count() as u64;
    for (machine, image, expected) in &images(&trace, "realtime-") {
        // The stated core clock, and the board's SysTick rate as instructions per count x 2
        // (mps2-an386 25 MHz, microbit 16 MHz), from the Makefile.
        let (core_hz, per_count_x2) = match *machine {
            "microbit" => (48_000_000, 125),
            _ => (64_000_000, 80),
        };
        let got = run_qemu(machine, &build.join(image));
        println!("{image}:\n{got}");
        assert_eq!(&exact_part(&got), expected, "{image} differs from the host");
        let b = bench_fields(&got);
        let f = |key: &str| *b.get(key).unwrap_or_else(|| panic!("{image}: no {key}"));
        // Built for the stated clock: a tick is core_hz / 1000 instructions, one SysTick
        // count 1e9 / (the board's SysTick rate) instructions.
        assert_eq!(f("core_hz"), core_hz, "{image}");
        assert_eq!(f("tick_instructions") * 1000, core_hz, "{image}");
        assert_eq!(f("instructions_per_count_x2"), per_count_x2, "{image}");
        // Every step and reward of the trace ran, each step released by a tick of its own.
        assert_eq!(f("steps"), steps, "{image}");
        assert_eq!(f("rewards"), rewards, "{image}");
        assert!(f("ticks") >= steps, "{image}: {b:?}");
        // A late start is an overrun. Released steps wait (a backlog above 1) only behind a
        // step that overran, and a step starts late only behind one that is still running.
        assert!(f("late_starts") <= f("overruns"), "{image}: {b:?}");
        assert!(f("overruns") <= steps, "{image}: {b:?}");
        assert!(f("backlog_max") >= 1, "{image}: {b:?}");
        if f("backlog_max") > 1 {
            assert!(f("overruns") > 0, "{image}: {b:?}");
        }
        if f("late_starts") > 0 {
            assert!(f("backlog_max") > 1, "{image}: {b:?}");
        }
        // A worst case is at least the mean, and both were measured.
        assert!(
            0 < f("step_mean") && f("step_mean") <= f("step_max"),
            "{image}: {b:?}"
        );
        assert!(
            0 < f("reward_mean") && f("reward_mean") <= f("reward_max"),
            "{image}: {b:?}"
        );
    }
}

/// The C snippet of docs/firmware.md ("Using alsm in firmware") compiles for both cores.
fn compile_docs_snippet(root: &Path, tmp: &Path) {
    let snippet = common::first_block("docs/firmware.md", "c");
    let src = tmp.join("snippet.c");
    std::fs::write(&src, snippet).unwrap();
    for flags in [
        &[
            "-mcpu=cortex-m4",
            "-mthumb",
            "-mfloat-abi=hard",
            "-mfpu=fpv4-sp-d16",
        ][..],
        &["-mcpu=cortex-m0", "-mthumb", "-mfloat-abi=soft"][..],
    ] {
        let status = Command::new("arm-none-eabi-gcc")
            .args(flags)
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-ffreestanding",
                "-c",
            ])
            .arg("-I")
            .arg(root.join("include"))
            .arg(&src)
            .arg("-o")
            .arg(tmp.join("snippet.o"))
            .status()
            .expect("arm-none-eabi-gcc");
        assert!(
            status.success(),
            "docs/firmware.md snippet does not compile with {flags:?}"
        );
    }
}
