//! What the experiments write and print. [`csv`], [`markdown`] and [`plot`] make the
//! files and [`terminal`] the printed text; the functions here put each command's files
//! into its output directory, under temporary names until the caller commits them.

pub mod csv;
pub mod markdown;
pub mod plot;
pub mod terminal;
pub mod typeset;

use crate::experiments::baselines::{Score, TuneRow};
use crate::experiments::compare::{CompareSpec, Row};
use crate::experiments::sensitivity::{
    analyse_all, effects, Combination, Job, LabelledRun, SensitivityShard, SensitivitySpec,
};
use crate::experiments::shard::ShardInfo;
use crate::experiments::sweep::{analyse, Analysis, SweepSpec};
use crate::output::OutDir;
use crate::protocol::RunResult;
use crate::protocol::Setting;
use crate::trace::{c_header, Trace};
use plot::{
    plot_both, CompareChart, Fig10, Heatmap, SensitivityChart, Success, FIG10_SIZE, HEATMAP_SIZE,
    SENSITIVITY_SIZE,
};
use std::fs;
use std::path::Path;

/// Where a sweep run from an experiment file keeps the file's copy.
pub const EXPERIMENT_COPY: &str = "experiment.toml";

/// The sweep's files: runs.csv, summary.csv, env.csv, REPORT.md, a heat map per setting
/// and Fig. 10 (SVG and PNG), and the experiment file's copy if there is one. Returns the
/// analysis they were made from.
pub fn write_sweep(
    out: &mut OutDir,
    spec: &SweepSpec,
    results: &[RunResult],
) -> Result<Analysis, String> {
    let a = analyse(results);
    out.write("runs.csv", &csv::runs(results)?)?;
    out.write("summary.csv", &csv::summary(spec, &a)?)?;
    out.write("env.csv", &csv::env(spec, &a)?)?;
    let effects = sensitivity_effects_beside(out.dir(), spec)?;
    out.write(
        "REPORT.md",
        markdown::report_md(spec, &a, effects.as_deref()).as_bytes(),
    )?;
    if let Some(f) = &spec.file {
        out.write(EXPERIMENT_COPY, f.text.as_bytes())?;
    }
    plot_sweep(out, &a)?;
    Ok(a)
}

/// Where REPORT.md looks for the open choices' effects: the files of
/// `sensitivity --out DIR/sensitivity`, beside the sweep's in DIR.
pub const SENSITIVITY_BESIDE: &str = "sensitivity";

/// The effects of a sensitivity run in `dir`'s `sensitivity/` around this very sweep, for
/// REPORT.md; None when there is none, or when it was run around another sweep (other
/// durations, repetitions, seed or rule), whose effects would not be this sweep's.
fn sensitivity_effects_beside(
    dir: &Path,
    spec: &SweepSpec,
) -> Result<Option<Vec<csv::EffectRecord>>, String> {
    let path = dir.join(SENSITIVITY_BESIDE).join("sensitivity_effects.csv");
    if !path.exists() {
        return Ok(None);
    }
    let rows = csv::read_sensitivity_effects(&read_file(&path)?)?;
    Ok((!rows.is_empty() && rows.iter().all(|r| r.is_of(spec))).then_some(rows))
}

/// The sweep's pictures: a heat map per setting and Fig. 10.
fn plot_sweep(out: &mut OutDir, a: &Analysis) -> Result<(), String> {
    for s in a.settings.iter().map(|s| s.setting) {
        let map = Heatmap {
            analysis: a,
            setting: s,
        };
        plot_both(out, &format!("heatmap_{}", s.name()), HEATMAP_SIZE, &map)?;
    }
    plot_both(out, "fig10", FIG10_SIZE, &Fig10(a))
}

/// `compare`'s picture.
fn plot_compare(out: &mut OutDir, settings: &[Setting], scores: &[Success]) -> Result<(), String> {
    let chart = CompareChart { settings, scores };
    plot_both(out, "compare", FIG10_SIZE, &chart)
}

/// Where a part of a sharded sweep records itself.
pub const SHARD_RECORD: &str = "shard.json";

/// A part of a sharded sweep: its runs.csv (the rows of its slice of the grid) and its
/// record.
pub fn write_shard(
    out: &mut OutDir,
    info: &ShardInfo,
    results: &[RunResult],
) -> Result<(), String> {
    let record = serde_json::to_string_pretty(info).map_err(|e| e.to_string())? + "\n";
    out.write("runs.csv", &csv::runs(results)?)?;
    out.write(SHARD_RECORD, record.as_bytes())
}

/// Reads a part's record and runs back from `dir`.
pub fn read_shard(dir: &Path) -> Result<(ShardInfo, Vec<RunResult>), String> {
    let record = read_file(&dir.join(SHARD_RECORD))?;
    let info = serde_json::from_slice(&record)
        .map_err(|e| format!("{}: {e}", dir.join(SHARD_RECORD).display()))?;
    Ok((info, csv::read_runs(&read_file(&dir.join("runs.csv"))?)?))
}

fn read_file(path: &Path) -> Result<Vec<u8>, String> {
    fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// `plot`: draws again the pictures of the CSVs in `from` (runs.csv: the sweep's; compare.csv:
/// `compare`'s) into `out`, from the numbers alone, without running anything. Returns the
/// CSVs read.
pub fn replot(from: &Path, out: &mut OutDir) -> Result<Vec<&'static str>, String> {
    let read = |name: &str| {
        let path = from.join(name);
        path.exists().then(|| read_file(&path)).transpose()
    };
    let mut done = Vec::new();
    if let Some(bytes) = read("runs.csv")? {
        plot_sweep(out, &analyse(&csv::read_runs(&bytes)?))?;
        done.push("runs.csv");
    }
    if let Some(bytes) = read("compare.csv")? {
        let scores = csv::read_compare(&bytes)?;
        let mut settings: Vec<Setting> = scores.iter().map(|s| s.setting).collect();
        settings.sort();
        settings.dedup();
        plot_compare(out, &settings, &scores)?;
        done.push("compare.csv");
    }
    if done.is_empty() {
        return Err(format!(
            "{} has neither runs.csv nor compare.csv",
            from.display()
        ));
    }
    Ok(done)
}

/// `compare`'s files: compare.csv, COMPARE.md and compare.svg/png. Returns the markdown
/// tables, which the command prints.
pub fn write_compare(out: &mut OutDir, spec: &CompareSpec, rows: &[Row]) -> Result<String, String> {
    let tables = markdown::compare_tables(spec, rows);
    out.write("compare.csv", &csv::compare(rows)?)?;
    out.write("COMPARE.md", markdown::compare_md(&tables).as_bytes())?;
    plot_compare(out, &spec.settings, &Success::of(rows))?;
    Ok(tables)
}

/// `select`'s files: select.csv (every run, as compare.csv), baselines.csv when the
/// baselines ran, and SELECT.md. Returns SELECT.md's text.
pub fn write_select(
    out: &mut OutDir,
    spec: &CompareSpec,
    rows: &[Row],
    scores: &[Score],
    rank_by: Setting,
    what: &str,
) -> Result<String, String> {
    let md = markdown::select_md(spec, rows, scores, rank_by, what);
    out.write("select.csv", &csv::compare(rows)?)?;
    if !scores.is_empty() {
        out.write("baselines.csv", &csv::baselines(scores)?)?;
    }
    out.write("SELECT.md", md.as_bytes())?;
    Ok(md)
}

/// `baselines`' file: baselines.csv.
pub fn write_baselines(out: &mut OutDir, scores: &[Score]) -> Result<(), String> {
    out.write("baselines.csv", &csv::baselines(scores)?)
}

/// `baselines --tune`'s file: tuning.csv.
pub fn write_tuning(out: &mut OutDir, rows: &[TuneRow]) -> Result<(), String> {
    out.write("tuning.csv", &csv::tuning(rows)?)
}

/// `trace`'s files: trace.csv and trace.h.
pub fn write_trace(out: &mut OutDir, t: &Trace) -> Result<(), String> {
    out.write("trace.csv", &csv::trace(t)?)?;
    out.write("trace.h", c_header(t).as_bytes())
}

/// `sensitivity`'s files: sensitivity.csv, sensitivity_runs.csv, SENSITIVITY.md and
/// sensitivity.svg/png, from the rows of every job in job order. Returns the combinations'
/// analyses.
pub fn write_sensitivity(
    out: &mut OutDir,
    spec: &SensitivitySpec,
    jobs: &[Job],
    results: &[RunResult],
) -> Result<Vec<Combination>, String> {
    let combos = analyse_all(spec, results);
    let effects = effects(spec, results);
    out.write("sensitivity.csv", &csv::sensitivity(spec, &combos)?)?;
    out.write(
        "sensitivity_effects.csv",
        &csv::sensitivity_effects(spec, &effects)?,
    )?;
    out.write(SENSITIVITY_RUNS, &csv::sensitivity_runs(jobs, results)?)?;
    out.write(
        "SENSITIVITY.md",
        markdown::sensitivity_md(spec, &combos, &effects).as_bytes(),
    )?;
    plot_both(
        out,
        "sensitivity",
        SENSITIVITY_SIZE,
        &SensitivityChart(&combos),
    )?;
    Ok(combos)
}

/// Where a part of a sharded sensitivity run records itself, and where it and a whole
/// run keep their runs.
pub const SENSITIVITY_RECORD: &str = "sensitivity-shard.json";
pub const SENSITIVITY_RUNS: &str = "sensitivity_runs.csv";

/// A part of a sharded sensitivity run: its slice's runs and its record.
pub fn write_sensitivity_shard(
    out: &mut OutDir,
    info: &SensitivityShard,
    jobs: &[Job],
    results: &[RunResult],
) -> Result<(), String> {
    let record = serde_json::to_string_pretty(info).map_err(|e| e.to_string())? + "\n";
    out.write(SENSITIVITY_RUNS, &csv::sensitivity_runs(jobs, results)?)?;
    out.write(SENSITIVITY_RECORD, record.as_bytes())
}

/// Whether `dir` holds a part of a sensitivity run (else, of a sweep).
pub fn is_sensitivity_shard(dir: &Path) -> bool {
    dir.join(SENSITIVITY_RECORD).exists()
}

/// Reads a sensitivity part's record and runs (each with its combination and levels)
/// back from `dir`.
pub fn read_sensitivity_shard(dir: &Path) -> Result<(SensitivityShard, Vec<LabelledRun>), String> {
    let path = dir.join(SENSITIVITY_RECORD);
    let info = serde_json::from_slice(&read_file(&path)?)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let runs = csv::read_sensitivity_runs(&read_file(&dir.join(SENSITIVITY_RUNS))?)?;
    Ok((info, runs))
}
