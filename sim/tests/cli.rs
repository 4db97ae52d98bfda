//! The binary end to end: a short sweep's files, determinism across seeds and thread
//! counts, option validation, trace and render.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_alsm-sim"))
}

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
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

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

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

fn fails_in_one_line(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert!(!o.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err:?}");
    assert!(o.stdout.is_empty());
    err
}

#[test]
fn bad_options_give_one_line_and_no_files() {
    let d = scratch("bad");
    let out = d.join("out");
    let out_s = out.to_str().unwrap();
    assert!(fails_in_one_line(&["run", "--setting", "E"]).contains("unknown setting"));
    assert!(fails_in_one_line(&["run", "--setting", "A", "--lr", "7"]).contains("--lr"));
    assert!(fails_in_one_line(&["run", "--setting", "A", "--cl", "-1"]).contains("--cl"));
    assert!(fails_in_one_line(&["reproduce", "--reps", "0", "--out", out_s]).contains("--reps"));
    assert!(
        fails_in_one_line(&["reproduce", "--settings", "A,X", "--out", out_s])
            .contains("unknown setting")
    );
    assert!(
        fails_in_one_line(&["reproduce", "--learn-secs", "0", "--out", out_s]).contains("seconds")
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
    let o = bin()
        .args([
            "trace",
            "--setting",
            "A",
            "--seed",
            "1",
            "--learn-secs",
            "2",
            "--test-secs",
            "2",
            "--out",
        ])
        .arg(&t)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        names(&t),
        vec!["trace.csv".to_string(), "trace.h".to_string()]
    );
    let h = fs::read_to_string(t.join("trace.h")).unwrap();
    assert!(h.contains("#define TRACE_N_ROWS 4000u") && h.contains("trace_ops[TRACE_N_OPS]"));

    let r = d.join("render");
    let o = bin()
        .args([
            "render",
            "--setting",
            "D",
            "--seed",
            "1",
            "--learn-secs",
            "3",
            "--test-secs",
            "4",
            "--out",
        ])
        .arg(&r)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        names(&r),
        ["outputs.png", "outputs.svg", "scene.png", "scene.svg"]
            .map(String::from)
            .to_vec()
    );
}
