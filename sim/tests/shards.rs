//! A sweep cut into shards and merged back is the unsharded sweep, byte for byte; merge
//! refuses shards of different sweeps and incomplete or overlapping sets; and every
//! interval the sweep and `compare` write lies inside [0, 100].

mod support;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use support::{bin, names};

fn scratch(name: &str) -> PathBuf {
    support::scratch("shards", name)
}

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok<S: AsRef<std::ffi::OsStr>>(args: &[S]) {
    let o = run(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `merge --out out dirs...`: its stderr, expecting a refusal that wrote nothing.
fn refused(out: &Path, dirs: &[&Path]) -> String {
    let mut args = vec!["merge".into(), "--out".into(), out.to_path_buf()];
    args.extend(dirs.iter().map(|d| d.to_path_buf()));
    let o = run(&args);
    assert!(!o.status.success());
    assert!(!out.join("runs.csv").exists() && !out.join("REPORT.md").exists());
    String::from_utf8(o.stderr).unwrap()
}

/// The short sweep of these tests: settings A and C, one repetition, 3 s + 3 s.
fn sweep(seed: &str, settings: &str, out: &Path, shard: Option<&str>) {
    let mut args: Vec<String> = [
        "reproduce",
        "--reps",
        "1",
        "--settings",
        settings,
        "--learn-secs",
        "3",
        "--test-secs",
        "3",
        "--seed",
        seed,
        "--threads",
        "2",
        "--out",
    ]
    .map(String::from)
    .to_vec();
    args.push(out.to_str().unwrap().into());
    if let Some(s) = shard {
        args.extend(["--shard".into(), s.into()]);
    }
    ok(&args);
}

/// Every value of the columns named `cols` in the CSV `file` (empty cells skipped).
fn columns(file: &Path, cols: &[&str]) -> Vec<f64> {
    let mut r = csv::Reader::from_path(file).unwrap();
    let h = r.headers().unwrap().clone();
    let ix: Vec<usize> = cols
        .iter()
        .map(|c| {
            h.iter()
                .position(|x| x == *c)
                .unwrap_or_else(|| panic!("{c}"))
        })
        .collect();
    let mut v = Vec::new();
    for row in r.records() {
        let row = row.unwrap();
        for &i in &ix {
            if !row[i].is_empty() {
                v.push(row[i].parse().unwrap());
            }
        }
    }
    v
}

/// The bounds of every "(low-high)" interval of a markdown file.
fn markdown_intervals(file: &Path) -> Vec<(f64, f64)> {
    intervals_in(&fs::read_to_string(file).unwrap())
}

/// The bounds of every "(low-high)" in `text`; a low bound may be negative ("(-84.7-153.5)").
fn intervals_in(text: &str) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for part in text.split('(').skip(1) {
        let inner = part.split(')').next().unwrap_or("");
        // The separator is the first '-' after the low bound's first character.
        let Some(cut) = inner.get(1..).and_then(|t| t.find('-')).map(|i| i + 1) else {
            continue;
        };
        let (a, b) = (inner[..cut].trim(), inner[cut + 1..].trim());
        if let (Ok(a), Ok(b)) = (a.parse::<f64>(), b.parse::<f64>()) {
            v.push((a, b));
        }
    }
    v
}

#[test]
fn the_interval_reader_sees_bounds_outside_0_100() {
    let text = "| B | 34.4 (-84.7-153.5) | 91.7 (70.2-113.1) | +2.0 (-7.0 to +10.7) | (p = 0.2) |";
    assert_eq!(intervals_in(text), [(-84.7, 153.5), (70.2, 113.1)]);
}

fn inside(xs: &[f64], hi: f64, what: &str) {
    assert!(!xs.is_empty(), "{what}: no interval found");
    for &x in xs {
        assert!((0.0..=hi).contains(&x), "{what}: {x} outside [0, {hi}]");
    }
}

#[test]
fn three_shards_merge_into_the_unsharded_sweep() {
    let root = scratch("merge");
    let full = root.join("full");
    sweep("7", "A,C", &full, None);
    let shards: Vec<PathBuf> = (0..3).map(|i| root.join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        sweep("7", "A,C", d, Some(&format!("{i}/3")));
        assert_eq!(names(d), ["runs.csv", "shard.json"]);
    }
    // The shards are disjoint and together hold the sweep's 98 runs.
    let rows: usize = shards
        .iter()
        .map(|d| {
            csv::Reader::from_path(d.join("runs.csv"))
                .unwrap()
                .records()
                .count()
        })
        .sum();
    assert_eq!(rows, 98);

    // In any order.
    let merged = root.join("merged");
    let mut args = vec!["merge".into(), "--out".into(), merged.clone()];
    args.extend([&shards[2], &shards[0], &shards[1]].map(|d| d.to_path_buf()));
    ok(&args);
    assert_eq!(names(&merged), names(&full));
    assert!(names(&full).len() >= 10, "{:?}", names(&full));
    for f in names(&full) {
        assert!(
            fs::read(full.join(&f)).unwrap() == fs::read(merged.join(&f)).unwrap(),
            "{f} differs between the merged and the unsharded sweep"
        );
    }

    // Every interval written lies inside [0, 100] (runs: shares, inside [0, 1]).
    inside(
        &columns(&full.join("runs.csv"), &["success_low", "success_high"]),
        1.0,
        "runs.csv",
    );
    inside(
        &columns(&full.join("summary.csv"), &["ci95_low", "ci95_high"]),
        100.0,
        "summary.csv",
    );
    let env = [
        "env_ci95_low",
        "env_ci95_high",
        "not_env_ci95_low",
        "not_env_ci95_high",
    ];
    inside(&columns(&full.join("env.csv"), &env), 100.0, "env.csv");
    let md: Vec<f64> = markdown_intervals(&full.join("REPORT.md"))
        .into_iter()
        .flat_map(|(a, b)| [a, b])
        .collect();
    inside(&md, 100.0, "REPORT.md");

    // Refusals: a missing part, a part twice, a part of another sweep.
    let no = root.join("refused");
    let e = refused(&no, &[&shards[0], &shards[2]]);
    assert!(e.contains("incomplete") && e.contains("1/3"), "{e}");
    let e = refused(&no, &[&shards[0], &shards[1], &shards[2], &shards[1]]);
    assert!(e.contains("overlap"), "{e}");
    let other = root.join("other");
    sweep("8", "A", &other, Some("1/3"));
    let e = refused(&no, &[&shards[0], &other, &shards[2]]);
    assert!(e.contains("another sweep"), "{e}");
    let e = refused(&no, &[&root.join("nowhere")]);
    assert!(e.contains("shard.json"), "{e}");
}

#[test]
fn compare_writes_intervals_inside_0_100() {
    let out = scratch("compare");
    ok(&[
        "compare",
        "--settings",
        "A,C",
        "--seeds",
        "201,202",
        "--learn-secs",
        "3",
        "--test-secs",
        "3",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    inside(
        &columns(&out.join("compare.csv"), &["success_low", "success_high"]),
        1.0,
        "compare.csv",
    );
    let iv = markdown_intervals(&out.join("COMPARE.md"));
    // Every contender in both tables and both settings, with an interval around its mean.
    assert!(iv.len() >= 2 * 2 * 7, "{iv:?}");
    for (a, b) in iv {
        assert!(0.0 <= a && a <= b && b <= 100.0, "COMPARE.md: ({a}-{b})");
    }
}
