//! `alsm-sim sensitivity` on a reduced factorial (2 factors, setting B, one repetition,
//! 2 s + 2 s): the files and their rows and columns, intervals in bounds,
//! shards merged into the unsharded files byte for byte, shards of another run refused, and
//! the all-default combination being the ordinary sweep.

mod support;
use std::fs;
use std::path::{Path, PathBuf};
use support::{bin, names};

fn scratch(name: &str) -> PathBuf {
    support::scratch("sensitivity", name)
}

fn ok(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

const SHORT: [&str; 10] = [
    "--settings",
    "B",
    "--reps",
    "1",
    "--learn-secs",
    "2",
    "--test-secs",
    "2",
    "--threads",
    "2",
];

/// The reduced factorial into `out`, with a seed and a shard if given.
fn factorial(out: &Path, seed: &str, shard: Option<&str>) {
    let mut args = vec![
        "sensitivity",
        "--factors",
        "return,placement",
        "--seed",
        seed,
    ];
    args.extend(SHORT);
    args.extend(["--out", out.to_str().unwrap()]);
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    ok(&args);
}

/// The header and rows of a CSV file.
fn read(file: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(file).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|x| x == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// Every value of columns `cols`, each inside [lo, hi] (none empty).
fn within(file: &Path, cols: &[&str], (lo, hi): (f64, f64)) {
    let (h, rows) = read(file);
    for c in cols {
        let i = col(&h, c);
        for r in &rows {
            let x: f64 = r[i].parse().unwrap_or_else(|_| panic!("{c}: '{}'", r[i]));
            assert!((lo..=hi).contains(&x), "{c}: {x} outside [{lo}, {hi}]");
        }
    }
}

#[test]
fn the_reduced_factorial() {
    let root = scratch("factorial");
    let full = root.join("full");
    factorial(&full, "4", None);
    assert_eq!(
        names(&full),
        [
            "SENSITIVITY.md",
            "sensitivity.csv",
            "sensitivity.png",
            "sensitivity.svg",
            "sensitivity_effects.csv",
            "sensitivity_runs.csv"
        ]
    );

    // One row per combination (2 x 2) and setting (B), each with the levels of every
    // factor, the two readings' gains and the provenance.
    let (h, rows) = read(&full.join("sensitivity.csv"));
    assert_eq!(rows.len(), 4);
    for c in [
        "combination",
        "placement",
        "out_reset",
        "return",
        "all_neg",
        "layout_a",
        "setting",
        "runs",
        "gain_either_pts",
        "gain_both_permutation_p",
        "paper_gain_pts",
        "commit",
        "version",
    ] {
        col(&h, c);
    }
    let (ret, place, out_reset) = (
        col(&h, "return"),
        col(&h, "placement"),
        col(&h, "out_reset"),
    );
    let mut seen: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r[ret].clone(), r[place].clone()))
        .collect();
    seen.dedup();
    // The factors in table order, the last changing fastest.
    let expected = [
        ("move", "per-run"),
        ("jump", "per-run"),
        ("move", "per-reach"),
        ("jump", "per-reach"),
    ];
    assert_eq!(seen, expected.map(|(a, b)| (a.to_string(), b.to_string())));
    assert!(rows
        .iter()
        .all(|r| r[out_reset] == "reach" && r[col(&h, "runs")] == "49"));
    let f = full.join("sensitivity.csv");
    within(
        &f,
        &["mean_success_pct", "ci95_low", "ci95_high"],
        (0.0, 100.0),
    );
    let gains = [
        "gain_either_pts",
        "gain_either_ci95_low",
        "gain_either_ci95_high",
        "gain_both_pts",
        "gain_both_ci95_low",
        "gain_both_ci95_high",
    ];
    within(&f, &gains, (-100.0, 100.0));
    within(
        &f,
        &["gain_either_permutation_p", "gain_both_permutation_p"],
        (0.0, 1.0),
    );
    let (rh, runs) = read(&full.join("sensitivity_runs.csv"));
    assert_eq!(runs.len(), 4 * 49);
    assert_eq!(rh[0], "combination");
    within(
        &full.join("sensitivity_runs.csv"),
        &["success_low", "success_high"],
        (0.0, 1.0),
    );
    let md = fs::read_to_string(full.join("SENSITIVITY.md")).unwrap();
    assert!(md.contains("| 3 | per-reach | jump |"), "{md}");
    // Each factor's effect on B's gain under both readings: a difference of two gains, so
    // inside [-200, 200].
    let fx = full.join("sensitivity_effects.csv");
    let (fh, effects) = read(&fx);
    assert_eq!(effects.len(), 2 * 2);
    let factors: Vec<&str> = effects
        .iter()
        .map(|r| r[col(&fh, "factor")].as_str())
        .collect();
    assert_eq!(factors, ["placement", "placement", "return", "return"]);
    within(
        &fx,
        &["effect_pts", "ci95_low", "ci95_high"],
        (-200.0, 200.0),
    );
    within(&fx, &["permutation_p"], (0.0, 1.0));

    // Combination 0 (every factor at its default) is the ordinary sweep, run for run; and
    // the sweep's REPORT.md gives the effects of a sensitivity run around it, found in its
    // directory's sensitivity/.
    let sweep = root.join("sweep");
    fs::create_dir_all(sweep.join("sensitivity")).unwrap();
    fs::copy(&fx, sweep.join("sensitivity/sensitivity_effects.csv")).unwrap();
    let mut args = vec!["reproduce", "--seed", "4", "--out", sweep.to_str().unwrap()];
    args.extend(SHORT);
    ok(&args);
    let report = fs::read_to_string(sweep.join("REPORT.md")).unwrap();
    for row in [
        "| gap | either |",
        "| return (jump) | either |",
        "| placement (per-reach) | both |",
    ] {
        assert!(report.contains(row), "{row}: {report}");
    }
    let (sh, plain) = read(&sweep.join("runs.csv"));
    let k = col(&rh, "seed") - col(&sh, "seed");
    assert_eq!(&rh[k..], &sh[..]);
    let zero: Vec<&[String]> = runs
        .iter()
        .filter(|r| r[0] == "0")
        .map(|r| &r[k..])
        .collect();
    assert_eq!(zero, plain.iter().map(|r| &r[..]).collect::<Vec<_>>());
    // ... and so are its success and gains.
    let (eh, env) = read(&sweep.join("env.csv"));
    for e in &env {
        let s = rows
            .iter()
            .find(|r| r[0] == "0" && r[col(&h, "setting")] == e[col(&eh, "setting")])
            .unwrap();
        let reading = &e[col(&eh, "reading")];
        for (ours, theirs) in [
            ("pts", "gain_points"),
            ("permutation_p", "gain_permutation_p"),
        ] {
            assert_eq!(
                s[col(&h, &format!("gain_{reading}_{ours}"))],
                e[col(&eh, theirs)]
            );
        }
    }

    // Three shards merge into the same files, byte for byte, in any order.
    let shards: Vec<PathBuf> = (0..3).map(|i| root.join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        factorial(d, "4", Some(&format!("{i}/3")));
        assert_eq!(names(d), ["sensitivity-shard.json", "sensitivity_runs.csv"]);
    }
    let merged = root.join("merged");
    let m = merged.to_str().unwrap();
    let s: Vec<&str> = shards.iter().map(|d| d.to_str().unwrap()).collect();
    ok(&["merge", "--out", m, s[1], s[2], s[0]]);
    assert_eq!(names(&merged), names(&full));
    for f in names(&full) {
        assert!(
            fs::read(full.join(&f)).unwrap() == fs::read(merged.join(&f)).unwrap(),
            "{f} differs between the merged and the unsharded factorial"
        );
    }

    // Refused: a part of a run with another seed, a part of a sweep, a missing part.
    let other = root.join("other");
    factorial(&other, "5", Some("1/8"));
    let o = other.to_str().unwrap();
    let sweep_part = root.join("sweep-part");
    let mut args = vec!["reproduce", "--seed", "4", "--shard", "1/8"];
    args.extend(SHORT);
    args.extend(["--out", sweep_part.to_str().unwrap()]);
    ok(&args);
    let no = root.join("refused");
    let n = no.to_str().unwrap();
    for (dirs, why) in [
        (vec![s[0], o, s[2]], "another sweep"),
        (vec![s[0], sweep_part.to_str().unwrap(), s[2]], "mix"),
        (vec![s[0], s[2]], "incomplete"),
    ] {
        let mut args = vec!["merge", "--out", n];
        args.extend(dirs);
        let out = bin().args(&args).output().unwrap();
        assert!(!out.status.success());
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(why), "{why}: {e}");
        assert!(!no.join("sensitivity.csv").exists());
    }
}

#[test]
fn a_factor_at_its_default_level_is_the_ordinary_run() {
    let run = |choice: &str| {
        ok(&[
            "run",
            "--setting",
            "B",
            "--learn-secs",
            "4",
            "--test-secs",
            "3",
            "--json",
            "--choice",
            choice,
        ])
    };
    let plain = run("default");
    for default in [
        "placement=per-run",
        "out_reset=reach",
        "return=move",
        "all_neg=reach-end",
        "layout_a=in-line",
    ] {
        assert_eq!(run(default), plain, "{default}");
    }
    assert_ne!(run("placement=per-reach"), plain);
    let o = bin()
        .args(["run", "--setting", "B", "--choice", "return=fly"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("move and jump"));
}
