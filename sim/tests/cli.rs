//! The binary end to end: a short sweep's files, determinism across seeds and thread
//! counts, option validation, trace and render.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

mod support;
use support::{bin, names};

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    support::scratch("cli", name)
}

fn sweep(out: &Path, threads: u32) -> Output {
    let o = bin()
        .args([
            "reproduce",
            "--reps",
            "1",
            "--settings",
            "A",
            "--learn-secs",
            "3",
            "--test-secs",
            "3",
        ])
        .args(["--threads", &threads.to_string(), "--seed", "5", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

const SWEEP_FILES: [&str; 8] = [
    "runs.csv",
    "summary.csv",
    "env.csv",
    "REPORT.md",
    "heatmap_A.svg",
    "heatmap_A.png",
    "fig10.svg",
    "fig10.png",
];

#[test]
fn short_sweep_files_parse_and_are_deterministic() {
    let root = scratch("sweep");
    let (one, two, again) = (root.join("t1"), root.join("t2"), root.join("t1-again"));
    let o = sweep(&one, 1);
    sweep(&two, 2);
    sweep(&again, 1);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("setting") && table.contains("75.50"),
        "{table}"
    );

    let mut expect: Vec<String> = SWEEP_FILES.iter().map(|s| s.to_string()).collect();
    expect.sort();
    assert_eq!(
        names(&one),
        expect,
        "exactly the output files, no temporary ones"
    );

    // runs.csv: one row per run, 49 for one setting and one rep.
    let mut r = csv::Reader::from_path(one.join("runs.csv")).unwrap();
    let headers = r.headers().unwrap().clone();
    for col in [
        "setting",
        "lr",
        "cl",
        "rep",
        "seed",
        "success",
        "early_fraction",
        "learn_reaches",
        "test_reaches",
    ] {
        assert!(headers.iter().any(|h| h == col), "runs.csv lacks {col}");
    }
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 49);
    let success = headers.iter().position(|h| h == "success").unwrap();
    for row in &rows {
        let s: f64 = row[success].parse().unwrap();
        assert!((0.0..=1.0).contains(&s));
    }
    let summary = csv::Reader::from_path(one.join("summary.csv"))
        .unwrap()
        .records()
        .count();
    assert_eq!(summary, 1 + 49, "one setting row and 49 cells");
    let env = csv::Reader::from_path(one.join("env.csv"))
        .unwrap()
        .records()
        .count();
    assert_eq!(env, 2, "both readings of Env");
    let md = fs::read_to_string(one.join("REPORT.md")).unwrap();
    assert!(md.contains("75.50") && md.contains("Env minus !Env"));
    for f in ["heatmap_A.png", "fig10.png"] {
        let b = fs::read(one.join(f)).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{f} is a PNG");
    }
    for f in ["heatmap_A.svg", "fig10.svg"] {
        let s = fs::read_to_string(one.join(f)).unwrap();
        assert!(
            s.contains("<svg") && s.trim_end().ends_with("</svg>"),
            "{f} is an SVG"
        );
    }

    // Same seed: identical runs.csv. Other thread count: identical files, byte for byte.
    assert_eq!(
        fs::read(one.join("runs.csv")).unwrap(),
        fs::read(again.join("runs.csv")).unwrap()
    );
    for f in SWEEP_FILES {
        assert_eq!(
            fs::read(one.join(f)).unwrap(),
            fs::read(two.join(f)).unwrap(),
            "{f} differs with 2 threads"
        );
    }
}

/// A refused command line: clap's whole message on stderr (the error, any hint, and where
/// to read more), nothing on stdout, exit status 2.
fn usage_error(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?} is a usage error");
    assert!(o.stdout.is_empty());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains("For more information, try '--help'."), "{err}");
    err
}

/// A command that failed while running: one line on stderr, exit status 1.
fn fails_in_one_line(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{args:?} should fail");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err:?}");
    assert!(o.stdout.is_empty());
    err
}

#[test]
fn bad_options_give_clap_messages_and_no_files() {
    let d = scratch("bad");
    let out = d.join("out");
    let out_s = out.to_str().unwrap();
    assert!(usage_error(&["run", "--setting", "E"]).contains("unknown setting 'E'"));
    assert!(usage_error(&["run", "--setting", "A", "--lr", "7"]).contains("--lr"));
    assert!(usage_error(&["run", "--setting", "A", "--cl", "-1"]).contains("--cl"));
    assert!(usage_error(&["reproduce", "--reps", "0", "--out", out_s]).contains("--reps"));
    assert!(
        usage_error(&["reproduce", "--settings", "A,X", "--out", out_s])
            .contains("unknown setting")
    );
    assert!(usage_error(&["reproduce", "--learn-secs", "0", "--out", out_s]).contains("seconds"));
    // The missing argument is named, not only announced.
    let e = usage_error(&["run"]);
    assert!(
        e.contains("the following required arguments were not provided:")
            && e.contains("--setting <SETTING>"),
        "{e}"
    );
    // A negative number reaches the option's parser, which names the option and the value.
    let e = usage_error(&["run", "--setting", "A", "--seed", "-5"]);
    assert!(e.contains("invalid value '-5' for '--seed <SEED>'"), "{e}");
    let e = usage_error(&["run", "--setting", "A", "--sed", "5"]);
    assert!(
        e.contains("tip: a similar argument exists: '--seed'"),
        "{e}"
    );
    assert!(!out.exists(), "a refused command creates nothing");

    // Unwritable: the parent is a file.
    let file = d.join("a-file");
    fs::write(&file, b"x").unwrap();
    let under = file.join("out");
    let e = fails_in_one_line(&["reproduce", "--reps", "1", "--out", under.to_str().unwrap()]);
    assert!(e.contains("cannot write"), "{e}");
    assert_eq!(names(&d), vec!["a-file".to_string()]);

    // Unwritable: a read-only directory (skipped as root, who may write anywhere).
    let ro = d.join("ro");
    fs::create_dir(&ro).unwrap();
    let mut perm = fs::metadata(&ro).unwrap().permissions();
    perm.set_readonly(true);
    fs::set_permissions(&ro, perm).unwrap();
    if fs::write(ro.join("probe"), b"").is_err() {
        let e = fails_in_one_line(&["trace", "--setting", "A", "--out", ro.to_str().unwrap()]);
        assert!(e.contains("cannot write"), "{e}");
        assert!(names(&ro).is_empty());
    }
}

#[test]
fn run_json_trace_and_render() {
    let d = scratch("one");
    let o = bin()
        .args([
            "run",
            "--setting",
            "B",
            "--lr",
            "6",
            "--cl",
            "5",
            "--seed",
            "1",
            "--learn-secs",
            "3",
            "--test-secs",
            "3",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["setting"], "B");
    assert_eq!(v["run"]["lr"], "R6");
    assert_eq!(v["run"]["cl"], "L5");
    assert!(v["test_reaches"].is_array());

    let t = d.join("trace");
    let args = "trace --setting A --seed 1 --learn-secs 2 --test-secs 2";
    assert_eq!(files_made(args, &t), ["trace.csv", "trace.h"]);
    let h = fs::read_to_string(t.join("trace.h")).unwrap();
    assert!(h.contains("#define TRACE_N_ROWS 4000u") && h.contains("trace_ops[TRACE_N_OPS]"));
    // Without --network-seed, the network of the C library's reservoir table (seed 1).
    assert!(h.contains("#define TRACE_SEED UINT64_C(1)\n"), "{h}");

    let args = "render --setting D --seed 1 --learn-secs 3 --test-secs 4";
    assert_eq!(
        files_made(args, &d.join("render")),
        ["outputs.png", "outputs.svg", "scene.png", "scene.svg"]
    );
}

/// Runs the binary with `args` (words apart) and `--out out`, expecting success; the names
/// of the files in `out`.
fn files_made(args: &str, out: &Path) -> Vec<String> {
    let o = bin()
        .args(args.split(' '))
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    names(out)
}

#[test]
fn no_arguments_list_the_commands() {
    let o = bin().output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("Usage: alsm-sim <COMMAND>"), "{err}");
    for cmd in "reproduce run trace render compare select baselines fixed plot".split(' ') {
        assert!(
            err.lines().any(|l| l.trim_start().starts_with(cmd)),
            "{cmd} missing from {err}"
        );
    }
}

/// The arguments of a short run: 3 s of learning, and `test` seconds of testing.
fn short_run(test: &str) -> Vec<String> {
    [
        "run",
        "--setting",
        "A",
        "--learn-secs",
        "3",
        "--test-secs",
        test,
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    use std::process::Stdio;
    for json in [false, true] {
        let mut args = short_run("3");
        if json {
            args.push("--json".into());
        }
        let mut child = bin()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes away before the run has printed anything.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{:?}: {err}", o.status);
        assert!(err.is_empty(), "nothing on stderr: {err}");
    }
}

#[test]
fn a_run_without_test_reaches_warns() {
    // 1 s of testing cannot hold a 300 ms pause and a reach of about 1 s.
    let o = bin().args(short_run("1")).output().unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: 1 of 1 run(s) had no test reach"),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("of 0 test reaches"));
    let o = bin().args(short_run("3")).output().unwrap();
    assert!(o.status.success() && o.stderr.is_empty());
}

/// A sweep of one setting and one repetition on one thread (add the durations).
const TINY_SWEEP: [&str; 7] = [
    "reproduce",
    "--reps",
    "1",
    "--settings",
    "A",
    "--threads",
    "1",
];

/// Runs `args` with --json and parses its stdout.
fn json_of<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> serde_json::Value {
    let o = bin().args(args).arg("--json").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn every_command_that_prints_results_speaks_json() {
    let d = scratch("json");
    let short = ["--learn-secs", "3", "--test-secs", "3"];
    let path = |name: &str| d.join(name).to_str().unwrap().to_string();
    let one = |cmd: &str, out: &str| {
        let mut v = vec![cmd.to_string(), "--setting".into(), "A".into()];
        v.extend(short.map(String::from));
        v.extend(["--out".to_string(), path(out)]);
        v
    };
    let many = |cmd: &str| {
        let mut v = vec![cmd.to_string(), "--settings".into(), "A".into()];
        v.extend(["--seeds", "201", "--threads", "1"].map(String::from));
        v.extend(short.map(String::from));
        v
    };

    let mut sweep = TINY_SWEEP.to_vec();
    sweep.extend(short);
    let out = path("sweep");
    sweep.extend(["--out", &out]);
    let v = json_of(&sweep);
    assert_eq!(v["runs"].as_array().unwrap().len(), 49);
    assert_eq!(v["analysis"]["settings"][0]["setting"], "A");
    assert_eq!(v["files"].as_array().unwrap().len(), SWEEP_FILES.len());

    let v = json_of(&one("trace", "trace"));
    assert_eq!(v["steps"], 6000);
    assert_eq!(v["files"].as_array().unwrap().len(), 2);

    let v = json_of(&one("render", "render"));
    assert_eq!(v["run"]["setting"], "A");
    assert!(v["reach"].as_u64().unwrap() < v["run"]["test_reaches"].as_u64().unwrap());

    let mut cmp = many("compare");
    cmp.extend(["--out".to_string(), path("compare")]);
    let v = json_of(&cmp);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 7, "one row per contender");
    assert!(rows.iter().all(|r| r["result"]["setting"] == "A"));

    let v = json_of(&many("baselines"));
    let scores = v["scores"].as_array().unwrap();
    assert_eq!(scores.len(), 5, "one score per baseline");
    assert_eq!(scores[4]["baseline"], "chance");
    assert_eq!(scores[4]["success"], 0.5);

    let v = json_of(&many("fixed"));
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 1);
    assert_eq!(pairs[0]["fixed_reaches"], pairs[0]["f32_reaches"]);
}

/// Writes `text` into the file `name` of `dir`.
fn write_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let f = dir.join(name);
    fs::write(&f, text).unwrap();
    f
}

/// The committed example experiment file.
fn example_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/experiment.toml")
}

/// `run --json` of setting `setting` (3 s + 3 s), with `--config FILE` if given.
fn run_json(setting: &str, config: Option<&Path>) -> serde_json::Value {
    let mut args: Vec<std::ffi::OsString> = ["run", "--setting", setting, "--seed", "2"]
        .into_iter()
        .chain(["--learn-secs", "3", "--test-secs", "3"])
        .map(Into::into)
        .collect();
    if let Some(f) = config {
        args.extend(["--config".into(), f.into()]);
    }
    json_of(&args)
}

#[test]
fn an_experiment_file_sets_the_network_and_the_world() {
    let d = scratch("config");
    let config = |name: &str, text: &str| write_file(&d, name, text);

    // The example lists every default: its run is the run without a file, and the output
    // records the file.
    let example = example_file();
    let plain = run_json("A", None);
    assert!(plain.get("config").is_none(), "no file, no provenance");
    let v = run_json("A", Some(&example));
    assert_eq!(v["run"], plain["run"]);
    assert_eq!(v["test_reaches"], plain["test_reaches"]);
    let text = fs::read_to_string(&example).unwrap();
    assert_eq!(v["config"]["text"], text.as_str());
    assert_eq!(v["config"]["fnv1a64"].as_str().unwrap().len(), 16);
    assert_eq!(v["config"]["setup"]["network"]["neurons"], 150);

    // Another size and eta: they are in force and change the run.
    let small = config("small.toml", "[network]\nneurons = 50\neta = 0.05\n");
    let v = run_json("A", Some(&small));
    assert_eq!(v["config"]["setup"]["network"]["neurons"], 50);
    // f32 values, widened to f64 in the JSON.
    let eta = v["config"]["setup"]["network"]["eta"].as_f64();
    assert_eq!(eta, Some(f64::from(0.05f32)));
    assert_eq!(v["config"]["setup"]["network"]["charge_unit"], 30.0);
    assert_ne!(v["run"], plain["run"]);

    // The world: setting A's objects elsewhere change what the hand does.
    let moved = config(
        "moved.toml",
        "[world]\nlayout_a = [[180, 140], [260, 260]]\n",
    );
    let v = run_json("A", Some(&moved));
    assert_eq!(v["config"]["setup"]["world"]["layout_a"][1]["x"], 260.0);
    assert_ne!(v["run"]["rate_reach_hz"], plain["run"]["rate_reach_hz"]);

    // The text output names the file; a sweep keeps a copy and names its hash.
    let o = bin()
        .args(short_run("3"))
        .arg("--config")
        .arg(&small)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("small.toml") && out.contains("50 neurons"),
        "{out}"
    );
    let sweep_dir = d.join("sweep");
    let o = bin()
        .args(TINY_SWEEP)
        .args([
            "--learn-secs",
            "2",
            "--test-secs",
            "2",
            "--json",
            "--config",
        ])
        .arg(&small)
        .arg("--out")
        .arg(&sweep_dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let hash = v["config"]["fnv1a64"].as_str().unwrap();
    assert_eq!(
        fs::read(sweep_dir.join("experiment.toml")).unwrap(),
        fs::read(&small).unwrap()
    );
    let md = fs::read_to_string(sweep_dir.join("REPORT.md")).unwrap();
    assert!(md.contains(hash) && md.contains("50 reservoir neurons"));
}

#[test]
fn an_experiment_file_with_a_bad_key_or_value_is_refused_by_name() {
    let d = scratch("bad-config");
    for (text, named) in [
        ("[network]\netaa = 0.02\n", "unknown field `etaa`"),
        ("[tables]\n", "unknown field `tables`"),
        (
            "[network]\neta = -0.5\n",
            "network.eta = -0.5 is out of range",
        ),
        (
            "[network]\nneurons = 64\n",
            "network.neurons = 64 is out of range",
        ),
        (
            "[world]\nlayout_c = [[170, 150], [170, 250], [270, 150], [600, 250]]\n",
            "world.layout_c[3]",
        ),
        (
            "[world.robot]\nelbow_deg = [160, 0]\n",
            "world.robot.elbow_deg",
        ),
    ] {
        let f = write_file(&d, "bad.toml", text);
        let e = usage_error(&["run", "--setting", "A", "--config", f.to_str().unwrap()]);
        assert!(e.contains("--config") && e.contains(named), "{text:?}: {e}");
    }
    let missing = d.join("absent.toml");
    let e = usage_error(&["reproduce", "--config", missing.to_str().unwrap()]);
    assert!(e.contains("cannot read"), "{e}");
}

#[test]
fn noise_thalamic_sets_the_background_bit_and_the_reservoir_fires_at_rest() {
    let rest = |noise: &str| {
        let j = json_of(&[
            "run",
            "--setting",
            "A",
            "--learn-secs",
            "5",
            "--test-secs",
            "3",
            "--noise",
            noise,
        ]);
        (
            j["run"]["rule"].as_u64(),
            j["run"]["rate_rest_hz"].as_f64().unwrap(),
        )
    };
    let bit = u64::from(alsm::rule::bits::BACKGROUND_CURRENT);
    let (rule, hz) = rest("none");
    assert_eq!(
        (rule, hz),
        (Some(0), 0.0),
        "--noise none: the paper's silent reservoir"
    );
    let (rule, hz) = rest("thalamic");
    assert_eq!(rule, Some(bit));
    assert!(hz > 0.0, "--noise thalamic: firing at rest, got {hz} Hz");
}

#[test]
fn select_ranks_the_candidates_asked_for_and_keeps_every_run() {
    let out = scratch("select");
    let o = bin()
        .args(["select", "--seeds", "101,102", "--settings", "A,D"])
        .args(["--candidates", "improved with 2x learning,improved"])
        .args([
            "--learn-secs",
            "4",
            "--test-secs",
            "3",
            "--baselines",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&out), ["SELECT.md", "baselines.csv", "select.csv"]);
    // Two candidates x two settings x two seeds, in table order (the profile first).
    let mut r = csv::Reader::from_path(out.join("select.csv")).unwrap();
    let contender = r.headers().unwrap().iter().position(|h| h == "contender");
    let learn = r.headers().unwrap().iter().position(|h| h == "learn_steps");
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 8);
    let (contender, learn) = (contender.unwrap(), learn.unwrap());
    assert_eq!(&rows[0][contender], "improved");
    assert_eq!(&rows[7][contender], "improved with 2x learning");
    assert_eq!(
        rows[7][learn].parse::<u32>().unwrap(),
        2 * rows[0][learn].parse::<u32>().unwrap()
    );
    let md = fs::read_to_string(out.join("SELECT.md")).unwrap();
    assert!(md.contains("validation seeds") && md.contains("Ranked by the mean success in D"));
    assert!(md.contains("ESN, 150 tanh units") && md.contains("Highest mean in D"));
    // An unknown candidate is refused by name, with the list, and writes nothing.
    let e = usage_error(&["select", "--candidates", "improved,bigger"]);
    assert!(e.contains("unknown candidate 'bigger'") && e.contains("improved with 4x learning"));
}
