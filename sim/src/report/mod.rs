//! What the experiments write and print. [`csv`], [`markdown`] and [`plot`] make the
//! files and [`terminal`] the printed text; the functions here put each command's files
//! into its output directory, under temporary names until the caller commits them.

pub mod csv;
pub mod markdown;
pub mod plot;
pub mod terminal;

use crate::experiments::baselines::{Score, TuneRow};
use crate::experiments::compare::{CompareSpec, Row};
use crate::experiments::sweep::{analyse, Analysis, SweepSpec};
use crate::output::OutDir;
use crate::protocol::RunResult;
use crate::trace::{c_header, Trace};
use plot::{plot_both, CompareChart, Fig10, Heatmap};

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
    out.write("summary.csv", &csv::summary(&a)?)?;
    out.write("env.csv", &csv::env(&a)?)?;
    out.write("REPORT.md", markdown::report_md(spec, &a).as_bytes())?;
    if let Some(f) = &spec.file {
        out.write(EXPERIMENT_COPY, f.text.as_bytes())?;
    }
    for s in a.settings.iter().map(|s| s.setting) {
        let map = Heatmap {
            analysis: &a,
            setting: s,
        };
        plot_both(out, &format!("heatmap_{}", s.name()), (560, 390), &map)?;
    }
    plot_both(out, "fig10", (760, 420), &Fig10(&a))?;
    Ok(a)
}

/// `compare`'s files: compare.csv, COMPARE.md and compare.svg/png. Returns the markdown
/// tables, which the command prints.
pub fn write_compare(out: &mut OutDir, spec: &CompareSpec, rows: &[Row]) -> Result<String, String> {
    let tables = markdown::compare_tables(spec, rows);
    out.write("compare.csv", &csv::compare(rows)?)?;
    out.write("COMPARE.md", markdown::compare_md(&tables).as_bytes())?;
    plot_both(out, "compare", (760, 420), &CompareChart { spec, rows })?;
    Ok(tables)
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
