//! `alsm-sim`: the command line. Argument structs and dispatch only: the runs come from
//! `spec`, the experiments from `experiments` on the one `runner`, the files and printed
//! tables from `report`.

use alsm::{ClSetting, LrSetting, Rule};
use alsm_sim::choices::{parse_factors, Levels, FACTORS};
use alsm_sim::experiments::baselines::{Baselines, Tuning};
use alsm_sim::experiments::compare::{CompareSpec, Contender, CONTENDERS};
use alsm_sim::experiments::execute;
use alsm_sim::experiments::fixed::FixedSpec;
use alsm_sim::experiments::select;
use alsm_sim::experiments::sensitivity::{self, SensitivitySpec};
use alsm_sim::experiments::shard::{self, Shard, ShardInfo};
use alsm_sim::experiments::sweep::{grid, SweepSpec};
use alsm_sim::experiments::Experiment as _;
use alsm_sim::output::OutDir;
use alsm_sim::protocol::{run_any, RunResult, RunSpec, Setting, LEARN_SECS, TEST_SECS};
use alsm_sim::report::{self, markdown, terminal};
use alsm_sim::runner::Runner;
use alsm_sim::setup::ExperimentFile;
use alsm_sim::spec::{single_run, valid_secs, with_noise, Noise, Profile, Steps, MAX_SECS};
use alsm_sim::{render, table1, trace};
use clap::{Args, Parser, Subcommand};
use serde::Serialize;
use std::io::{ErrorKind, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "alsm-sim",
    version,
    about = "The aLSM arm world and the experiments of Baraglia, Nagai & Asada"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the 7 LR x 7 CL x settings x reps sweep and write the report (Fig. 9 and 10).
    Reproduce(ReproduceArgs),
    /// Run one run and print its metrics.
    Run(RunArgs),
    /// Export one run as a trace (CSV and a C header) for the C replay.
    Trace(TraceArgs),
    /// Draw one run: the scene and the outputs over a test reach.
    Render(RenderArgs),
    /// Beyond the paper: the improved profile, its ablation and the paper-faithful rule on
    /// the same reach streams and seeds.
    Compare(CompareArgs),
    /// Variants of the improved profile on the same reach streams, ranked by their success
    /// in one setting: to choose one on validation seeds, then report it on fresh ones.
    Select(SelectArgs),
    /// Ridge on the reservoir's charges, an echo-state network and chance, on the same
    /// reach streams as `run --seed S` (R6, L6, rep 0).
    Baselines(BaselinesArgs),
    /// The fixed-point step (the Cortex-M0 build's) against the f32 step on the same runs.
    Fixed(FixedArgs),
    /// Draw the pictures again from the CSVs of a `reproduce` or `compare` output directory.
    Plot(PlotArgs),
    /// Combine the outputs of `reproduce --shard I/N` or `sensitivity --shard I/N` (every
    /// part, once) into the files of the unsharded run.
    Merge(MergeArgs),
    /// The sweep under every combination of the levels of the paper's open choices, and
    /// the Env - !Env gain of each (sensitivity.csv, SENSITIVITY.md, sensitivity.svg).
    Sensitivity(SensitivityArgs),
}

#[derive(Args)]
struct SensitivityArgs {
    /// Repetitions per LR x CL cell, setting and combination.
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=1000))]
    reps: u32,
    /// Seed of every combination's sweep (the same run seeds in each).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Output directory.
    #[arg(long, default_value = "results/sensitivity")]
    out: PathBuf,
    /// The factors to vary, comma-separated, or none (the others stay at their default
    /// level).
    #[arg(long, default_value_t = all_factors(), value_parser = parse_factor_list)]
    factors: FactorList,
    /// Run only part I of N of all the combinations' runs (0 <= I < N) and write its
    /// sensitivity_runs.csv and sensitivity-shard.json into --out, for `merge`.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    #[command(flatten)]
    batch: Batch,
}

#[derive(Clone, Debug)]
struct FactorList(Vec<usize>);

impl std::fmt::Display for FactorList {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let names: Vec<&str> = self.0.iter().map(|&i| FACTORS[i].name).collect();
        if names.is_empty() {
            return f.write_str("none");
        }
        f.write_str(&names.join(","))
    }
}

fn all_factors() -> FactorList {
    FactorList((0..FACTORS.len()).collect())
}

fn parse_factor_list(s: &str) -> Result<FactorList, String> {
    parse_factors(s).map(FactorList)
}

#[derive(Args)]
struct MergeArgs {
    /// Output directory for the merged sweep.
    #[arg(long)]
    out: PathBuf,
    /// The shards' output directories, in any order.
    #[arg(required = true, value_name = "SHARD_DIR")]
    shards: Vec<PathBuf>,
    #[command(flatten)]
    print: Print,
}

#[derive(Args)]
struct PlotArgs {
    /// Directory holding runs.csv and/or compare.csv.
    from: PathBuf,
    /// Output directory for the pictures (default: the one read).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    print: Print,
}

#[derive(Args, Clone, Copy)]
struct Durations {
    /// Simulated seconds of learning (paper: about 180).
    #[arg(long, allow_negative_numbers = true, default_value_t = LEARN_SECS, value_parser = parse_secs)]
    learn_secs: f64,
    /// Simulated seconds of testing (paper: 30).
    #[arg(long, allow_negative_numbers = true, default_value_t = TEST_SECS, value_parser = parse_secs)]
    test_secs: f64,
}

impl Durations {
    fn steps(&self) -> Steps {
        Steps::from_secs(self.learn_secs, self.test_secs)
    }
}

#[derive(Args, Clone, Copy)]
struct Workers {
    /// Worker threads (default: one per core).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
}

impl Workers {
    /// The runner every experiment runs on, with a progress bar.
    fn runner(&self) -> Result<Runner, String> {
        Runner::new(self.threads.map(|t| t as usize), true)
    }
}

#[derive(Args)]
struct Settings {
    /// Settings to run, comma-separated.
    #[arg(long, default_value = "A,B,C,D", value_parser = parse_settings)]
    settings: SettingList,
}

#[derive(Args)]
struct ReproduceArgs {
    /// Repetitions per LR x CL cell and setting (paper: at least 3).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=1000))]
    reps: u32,
    /// Seed of the whole sweep; each run's seed derives from it and the run's coordinates.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Output directory.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    #[command(flatten)]
    settings: Settings,
    #[command(flatten)]
    workers: Workers,
    /// Learning rule: the paper's, or the improved profile's options in every cell.
    #[arg(long, value_enum, default_value_t = Profile::Paper)]
    profile: Profile,
    /// Background current: none (the paper's reservoir, silent between reaches) or thalamic
    /// (Izhikevich 2003: Gaussian, sd 5 excitatory / 2 inhibitory, every ms); sets or clears
    /// rule bit 0x80 (alsm::rule::bits::BACKGROUND_CURRENT) [default: the rule's own bit,
    /// none for both profiles].
    #[arg(long, value_enum)]
    noise: Option<Noise>,
    #[command(flatten)]
    durations: Durations,
    #[command(flatten)]
    experiment: Experiment,
    /// Run only part I of N of the sweep's grid (0 <= I < N) and write its runs.csv and
    /// shard.json into --out, for `merge`.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    #[command(flatten)]
    print: Print,
}

#[derive(Args)]
struct Experiment {
    /// An experiment file (TOML) with the network's size and values and the world's
    /// geometry; every key it omits keeps its default (see examples/experiment.toml).
    #[arg(long, value_name = "FILE.toml", value_parser = parse_experiment)]
    config: Option<ExperimentFile>,
}

impl Experiment {
    /// The line the text output adds about the file, if there is one.
    fn line(&self) -> String {
        self.config.as_ref().map_or(String::new(), |f| {
            format!(
                "experiment file {} (FNV-1a 64 {}): {} neurons\n",
                f.path,
                f.hash(),
                f.setup.network.neurons
            )
        })
    }

    /// `value` with the file's provenance under "config", if there is a file.
    fn record(&self, mut value: serde_json::Value) -> serde_json::Value {
        if let Some(f) = &self.config {
            value["config"] = f.provenance();
        }
        value
    }
}

fn parse_experiment(path: &str) -> Result<ExperimentFile, String> {
    ExperimentFile::read(path.as_ref())
}

#[derive(Args)]
struct One {
    /// Object setting: A, B, C or D.
    #[arg(long, value_parser = parse_setting)]
    setting: Setting,
    /// Learning-rate setting R0..R6 of Table I, as 0..6 or R0..R6 [default: the profile's, 6 or 0].
    #[arg(long, allow_negative_numbers = true, value_parser = table1::parse::<LrSetting>)]
    lr: Option<LrSetting>,
    /// Charge-leak setting L0..L6 of Table I, as 0..6 or L0..L6 [default: the profile's, 6].
    #[arg(long, allow_negative_numbers = true, value_parser = table1::parse::<ClSetting>)]
    cl: Option<ClSetting>,
    /// paper: R6/L6 and the paper's rule; improved: R0/L6 and the improved rule options.
    #[arg(long, value_enum, default_value_t = Profile::Paper)]
    profile: Profile,
    /// Rule options as a bit set (alsm::rule::bits), instead of the profile's.
    #[arg(long, allow_negative_numbers = true)]
    rule: Option<u32>,
    /// Background current: none (the paper's reservoir, silent between reaches) or thalamic
    /// (Izhikevich 2003: Gaussian, sd 5 excitatory / 2 inhibitory, every ms); sets or clears
    /// rule bit 0x80 (alsm::rule::bits::BACKGROUND_CURRENT) [default: the rule's own bit,
    /// none for both profiles].
    #[arg(long, value_enum)]
    noise: Option<Noise>,
    /// Sweep seed (the run is the one `reproduce --seed` would run at this cell and rep).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Repetition index within the cell.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0)]
    rep: u32,
    /// The network's seed, instead of one derived from --seed (the world still derives
    /// from --seed). `trace` defaults to the C library's reservoir seed.
    #[arg(long, allow_negative_numbers = true)]
    network_seed: Option<u64>,
    /// Open choices at another level than the default, as NAME=LEVEL, comma-separated
    /// (the factors of `sensitivity`: placement=per-reach, out_reset=reward, return=jump,
    /// all_neg=init-only, layout_a=flanking).
    #[arg(long, value_name = "NAME=LEVEL,...", default_value = "default", value_parser = Levels::parse)]
    choice: Levels,
    #[command(flatten)]
    durations: Durations,
    #[command(flatten)]
    print: Print,
}

impl One {
    /// The run at the cell of the model asked for: what `reproduce --seed` runs there.
    fn spec(&self) -> RunSpec {
        let model = with_noise(
            self.profile
                .model_with(self.lr, self.cl, self.rule.map(Rule)),
            self.noise,
        );
        let mut spec = single_run(
            self.seed,
            self.setting,
            &model,
            self.rep as usize,
            self.network_seed,
            self.durations.steps(),
        );
        self.choice.apply(&mut spec);
        spec
    }
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    one: One,
    #[command(flatten)]
    experiment: Experiment,
}

#[derive(Args, Clone, Copy)]
struct Print {
    /// Print the results as JSON instead of text.
    #[arg(long)]
    json: bool,
}

impl Print {
    /// Prints `text`, or `value` as JSON with --json.
    fn show(self, text: &str, value: impl Serialize) -> Result<(), Failure> {
        if self.json {
            let json = serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?;
            say(&format!("{json}\n"))
        } else {
            say(text)
        }
    }
}

#[derive(Args)]
struct TraceArgs {
    #[command(flatten)]
    one: One,
    /// Output directory for trace.csv and trace.h.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    one: One,
    /// Output directory for scene.svg/png and outputs.svg/png.
    #[arg(long)]
    out: PathBuf,
    /// Which test reach to draw (default: the first one predicted right).
    #[arg(long, allow_negative_numbers = true)]
    reach: Option<usize>,
}

/// What compare, baselines and fixed take beside their seeds: the settings, the workers,
/// the durations and how to print.
#[derive(Args)]
struct Batch {
    #[command(flatten)]
    settings: Settings,
    #[command(flatten)]
    workers: Workers,
    #[command(flatten)]
    durations: Durations,
    #[command(flatten)]
    print: Print,
}

#[derive(Args)]
struct CompareArgs {
    /// Sweep seeds to run, comma-separated (validation: 101-106; fresh: 201-206).
    #[arg(long, default_value = "201,202,203,204,205,206", value_parser = parse_seeds)]
    seeds: SeedList,
    /// Output directory.
    #[arg(long, default_value = "results/improved")]
    out: PathBuf,
    #[command(flatten)]
    batch: Batch,
}

#[derive(Args)]
struct SelectArgs {
    /// Sweep seeds, comma-separated or a range a-b (validation: 101-120; fresh: 401-430).
    #[arg(long, default_value = "101-120", value_parser = parse_seeds)]
    seeds: SeedList,
    /// Candidates to run, by name, comma-separated, or all (the table in
    /// sim/src/experiments/select.rs; an unknown name lists them).
    #[arg(long, default_value = "all", value_parser = |s: &str| select::parse_candidates(s).map(CandidateList))]
    candidates: CandidateList,
    /// The setting whose mean success ranks the candidates.
    #[arg(long, default_value = "D", value_parser = parse_setting)]
    rank_by: Setting,
    /// Also run ridge on the reservoir's charges and the ESN on the same streams (as
    /// `alsm-sim baselines`), into the table and baselines.csv.
    #[arg(long)]
    baselines: bool,
    /// The seeds are fresh (the report of a chosen candidate), not validation seeds: only
    /// the title of SELECT.md says so.
    #[arg(long)]
    fresh: bool,
    /// Output directory.
    #[arg(long, default_value = "results/improved/validation")]
    out: PathBuf,
    #[command(flatten)]
    batch: Batch,
}

#[derive(Clone, Debug)]
struct CandidateList(Vec<Contender>);

#[derive(Args)]
struct BaselinesArgs {
    /// The `run --seed` values, comma-separated (a range a-b is accepted too).
    #[arg(long, default_value = "201,202,203", value_parser = parse_seeds)]
    seeds: SeedList,
    /// Output directory for baselines.csv (or tuning.csv with --tune).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Score the whole validation grid instead of the chosen hyperparameters.
    #[arg(long)]
    tune: bool,
    #[command(flatten)]
    batch: Batch,
}

#[derive(Args)]
struct FixedArgs {
    /// Sweep seeds, comma-separated or a range a-b.
    #[arg(long, default_value = "201-206", value_parser = parse_seeds)]
    seeds: SeedList,
    /// paper: R6/L6 and the paper's rule; improved: R0/L6 and the improved rule options.
    #[arg(long, value_enum, default_value_t = Profile::Paper)]
    profile: Profile,
    /// Background current: none (the paper's reservoir, silent between reaches) or thalamic
    /// (Izhikevich 2003: Gaussian, sd 5 excitatory / 2 inhibitory, every ms); sets or clears
    /// rule bit 0x80 (alsm::rule::bits::BACKGROUND_CURRENT) [default: the rule's own bit,
    /// none for both profiles].
    #[arg(long, value_enum)]
    noise: Option<Noise>,
    #[command(flatten)]
    batch: Batch,
}

#[derive(Clone, Debug)]
struct SeedList(Vec<u64>);

fn parse_seeds(s: &str) -> Result<SeedList, String> {
    let num = |x: &str| {
        x.trim()
            .parse::<u64>()
            .map_err(|_| format!("'{x}' is not a seed"))
    };
    let mut v = Vec::new();
    for part in s.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (num(a)?, num(b)?);
                if b < a || b - a > 10_000 {
                    return Err(format!("bad seed range '{part}'"));
                }
                v.extend(a..=b);
            }
            None => v.push(num(part)?),
        }
    }
    v.dedup();
    Ok(SeedList(v))
}

#[derive(Clone, Debug)]
struct SettingList(Vec<Setting>);

fn parse_setting(s: &str) -> Result<Setting, String> {
    Setting::parse(s).ok_or_else(|| format!("unknown setting '{s}' (expected A, B, C or D)"))
}

fn parse_settings(s: &str) -> Result<SettingList, String> {
    let mut v = Vec::new();
    for part in s.split(',') {
        let p = parse_setting(part)?;
        if !v.contains(&p) {
            v.push(p);
        }
    }
    v.sort();
    Ok(SettingList(v))
}

fn parse_secs(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number of seconds"))?;
    if valid_secs(x) {
        Ok(x)
    } else {
        Err(format!("{s}: expected seconds in (0, {MAX_SECS}]"))
    }
}

/// A run the core refused, for the one-run commands.
fn refused(e: alsm::Error) -> String {
    format!("the core refused a step: {e:?}")
}

/// Why a command stopped early.
enum Failure {
    /// The reader of stdout went away (`alsm-sim run | head -1`): nobody is left to tell,
    /// so the command ends quietly, as `cat` would.
    ClosedPipe,
    /// Anything else, said on stderr.
    Message(String),
}

impl From<String> for Failure {
    fn from(e: String) -> Self {
        Failure::Message(e)
    }
}

/// Writes `text` to stdout. `print!` would panic on a closed pipe; this returns it.
fn say(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(Failure::ClosedPipe),
        Err(e) => Err(Failure::Message(format!("cannot write to stdout: {e}"))),
    }
}

/// A line on stderr; a closed stderr is no reason to stop.
fn warn(text: &str) {
    let _ = writeln!(std::io::stderr(), "alsm-sim: warning: {text}");
}

/// Warns when some runs had no test reach: their success rate is 0 of 0 reaches, not a
/// measurement. `untested` of `runs` runs had none.
fn warn_untested(untested: usize, runs: usize) {
    if untested > 0 {
        warn(&format!(
            "{untested} of {runs} run(s) had no test reach, so their success rate measures \
             nothing; --test-secs must leave room for a pause and a reach (about 1.5 s)"
        ));
    }
}

/// [`warn_untested`] over run results.
fn check_tested<'a>(results: impl IntoIterator<Item = &'a RunResult>) {
    let (mut runs, mut untested) = (0, 0);
    for r in results {
        runs += 1;
        untested += usize::from(r.test_reaches == 0);
    }
    warn_untested(untested, runs);
}

/// Commits the files of a shard in `out` (made from `results`, its `part` of `total`
/// jobs, started at `start` on `runner`); returns the text to print, which says `what` was
/// run, and the JSON, with the shard's record `info`.
fn committed_shard(
    out: OutDir,
    what: &str,
    info: &impl Serialize,
    results: &[RunResult],
    part: Shard,
    total: usize,
    (start, runner): (Instant, &Runner),
) -> Result<(String, serde_json::Value), Failure> {
    let dir = out.dir().to_path_buf();
    let files = out.commit()?;
    check_tested(results);
    let range = part.range(total);
    let text = format!(
        "{what} {}/{}: runs {}..{} of {total} in {:.1} s on {} thread(s), written to {}\n",
        part.index,
        part.count,
        range.start,
        range.end,
        start.elapsed().as_secs_f64(),
        runner.threads(),
        dir.display()
    );
    let value = serde_json::json!({ "shard": info, "runs": results, "files": &files });
    Ok((text, value))
}

/// What `merge` prints of how the runs were made.
fn merged(runs: usize, shards: usize) -> String {
    format!("{runs} runs merged from {shards} shards")
}

fn reproduce(a: &ReproduceArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    let spec = SweepSpec {
        settings: a.settings.settings.0.clone(),
        reps: a.reps as usize,
        seed: a.seed,
        steps: a.durations.steps(),
        rule: with_noise(a.profile.model(), a.noise).rule,
        file: a.experiment.config.clone(),
    };
    let runner = a.workers.runner()?;
    let start = Instant::now();
    if let Some(part) = a.shard {
        let info = ShardInfo::new(&spec, part);
        let jobs = grid(&spec);
        let results = runner.map(&jobs[part.range(jobs.len())], |j| spec.run(j))?;
        report::write_shard(&mut out, &info, &results)?;
        let clock = (start, &runner);
        let (text, value) =
            committed_shard(out, "shard", &info, &results, part, jobs.len(), clock)?;
        return a.print.show(&text, value);
    }
    let results = execute(&spec, &runner)?;
    let how = format!(
        "{} runs in {:.1} s on {} thread(s)",
        results.len(),
        start.elapsed().as_secs_f64(),
        runner.threads()
    );
    let (text, value) = finish_sweep(out, &spec, &results, &how)?;
    a.print
        .show(&(a.experiment.line() + &text), a.experiment.record(value))
}

/// Commits the files of a whole run in `out` (made from `results`); returns their names
/// and the text to print: `table`, then `how` the runs were made, and where.
fn committed(
    out: OutDir,
    results: &[RunResult],
    table: String,
    how: &str,
) -> Result<(String, Vec<PathBuf>), Failure> {
    let dir = out.dir().to_path_buf();
    let files = out.commit()?;
    check_tested(results);
    let text = format!("{table}{how}; {} files in {}\n", files.len(), dir.display());
    Ok((text, files))
}

/// A whole sweep's files, from `reproduce` or `merge`: writes and commits them; returns
/// the text to print (the per-setting table, then `how` the runs were made) and the JSON.
fn finish_sweep(
    mut out: OutDir,
    spec: &SweepSpec,
    results: &[RunResult],
    how: &str,
) -> Result<(String, serde_json::Value), Failure> {
    let analysis = report::write_sweep(&mut out, spec, results)?;
    let (text, files) = committed(out, results, terminal::sweep_table(&analysis), how)?;
    let value = serde_json::json!({ "analysis": &analysis, "runs": results, "files": &files });
    Ok((text, value))
}

fn merge(a: &MergeArgs) -> Result<(), Failure> {
    let out = OutDir::prepare(&a.out)?;
    let kinds: Vec<bool> = a
        .shards
        .iter()
        .map(|d| report::is_sensitivity_shard(d))
        .collect();
    if kinds.iter().any(|&k| k) {
        if !kinds.iter().all(|&k| k) {
            return Err("the shards mix parts of a sweep and of a sensitivity run"
                .to_string()
                .into());
        }
        return merge_sensitivity(a, out);
    }
    let (spec, results) = shard::merge(read_parts(&a.shards, report::read_shard)?)?;
    let how = merged(results.len(), a.shards.len());
    let (text, value) = finish_sweep(out, &spec, &results, &how)?;
    a.print.show(&text, value)
}

/// Every part's directory name, record and rows, read by `read`.
fn read_parts<I, R>(
    dirs: &[PathBuf],
    read: fn(&std::path::Path) -> Result<(I, R), String>,
) -> Result<Vec<(String, I, R)>, String> {
    dirs.iter()
        .map(|d| read(d).map(|(info, rows)| (d.display().to_string(), info, rows)))
        .collect()
}

fn merge_sensitivity(a: &MergeArgs, out: OutDir) -> Result<(), Failure> {
    let parts = read_parts(&a.shards, report::read_sensitivity_shard)?;
    let (spec, results) = sensitivity::merge(parts)?;
    let how = merged(results.len(), a.shards.len());
    let (text, value) = finish_sensitivity(out, &spec, &results, &how)?;
    a.print.show(&text, value)
}

fn sensitivity(a: &SensitivityArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    let spec = SensitivitySpec {
        sweep: SweepSpec {
            settings: a.batch.settings.settings.0.clone(),
            reps: a.reps as usize,
            seed: a.seed,
            steps: a.batch.durations.steps(),
            rule: Rule::PAPER,
            file: None,
        },
        factors: a.factors.0.clone(),
    };
    let runner = a.batch.workers.runner()?;
    let start = Instant::now();
    let jobs = spec.jobs();
    if let Some(part) = a.shard {
        let info = spec.shard_info(part);
        let mine = &jobs[part.range(jobs.len())];
        let results = runner.map(mine, |j| spec.run(j))?;
        report::write_sensitivity_shard(&mut out, &info, mine, &results)?;
        let what = "sensitivity shard";
        let clock = (start, &runner);
        let (text, value) = committed_shard(out, what, &info, &results, part, jobs.len(), clock)?;
        return a.batch.print.show(&text, value);
    }
    let results = runner.map(&jobs, |j| spec.run(j))?;
    let how = format!(
        "{} combinations, {} runs in {:.1} s on {} thread(s)",
        spec.combinations().len(),
        results.len(),
        start.elapsed().as_secs_f64(),
        runner.threads()
    );
    let (text, value) = finish_sensitivity(out, &spec, &results, &how)?;
    a.batch.print.show(&text, value)
}

/// A whole sensitivity run's files, from `sensitivity` or `merge`: writes and commits
/// them; returns the text to print and the JSON.
fn finish_sensitivity(
    mut out: OutDir,
    spec: &SensitivitySpec,
    results: &[RunResult],
    how: &str,
) -> Result<(String, serde_json::Value), Failure> {
    let jobs = spec.jobs();
    let combos = report::write_sensitivity(&mut out, spec, &jobs, results)?;
    let table = terminal::sensitivity_table(&combos);
    let (text, files) = committed(out, results, table, how)?;
    let value = serde_json::json!({ "files": &files, "combinations": combos.len() });
    Ok((text, value))
}

fn run_one(a: &RunArgs) -> Result<(), Failure> {
    let spec = match &a.experiment.config {
        Some(f) => RunSpec {
            setup: f.setup,
            ..a.one.spec()
        },
        None => a.one.spec(),
    };
    let r = run_any(&spec).map_err(refused)?;
    check_tested([&r]);
    let value = serde_json::json!({ "run": r.record(), "test_reaches": &r.reaches });
    let text = terminal::run_text(&r) + &a.experiment.line();
    a.one.print.show(&text, a.experiment.record(value))
}

fn trace_one(a: &TraceArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    // The C library's reservoir is a flash table of one seed, so a trace meant for it runs
    // that network unless --network-seed says otherwise.
    let mut spec = a.one.spec();
    spec.network_seed = spec.network_seed.or(Some(alsm_ffi::ALSM_RESERVOIR_SEED));
    let t = trace::record(&spec).map_err(refused)?;
    report::write_trace(&mut out, &t)?;
    let files = out.commit()?;
    let text = format!(
        "{} steps, {} operations, {} checkpoints written to {}\n",
        t.rows(),
        t.ops.len(),
        t.checks.len(),
        a.out.display()
    );
    let value = serde_json::json!({
        "steps": t.rows(),
        "operations": t.ops.len(),
        "checkpoints": t.checks.len(),
        "files": &files,
    });
    a.one.print.show(&text, value)
}

fn render_one(a: &RenderArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    let (r, chosen) = render::render(&a.one.spec(), &mut out, a.reach)?;
    let files = out.commit()?;
    let text = format!(
        "drew test reach {chosen} of {} (success {:.1}% overall) into {}\n",
        r.test_reaches,
        100.0 * r.success,
        a.out.display()
    );
    let value = serde_json::json!({ "reach": chosen, "run": &r, "files": &files });
    a.one.print.show(&text, value)
}

impl Batch {
    /// `contenders` on `seeds`, in this batch's settings and durations.
    fn compare_spec(&self, contenders: &[Contender], seeds: &SeedList) -> CompareSpec {
        CompareSpec {
            contenders: contenders.to_vec(),
            settings: self.settings.settings.0.clone(),
            seeds: seeds.0.clone(),
            steps: self.durations.steps(),
        }
    }
}

/// What `compare` and `select` print after their report: how many runs, how long, where.
fn runs_line(runs: usize, start: Instant, out: &std::path::Path) -> String {
    format!(
        "{runs} runs in {:.1} s; files in {}\n",
        start.elapsed().as_secs_f64(),
        out.display()
    )
}

fn compare(a: &CompareArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    let spec = a.batch.compare_spec(&CONTENDERS, &a.seeds);
    let start = Instant::now();
    let rows = execute(&spec, &a.batch.workers.runner()?)?;
    let tables = report::write_compare(&mut out, &spec, &rows)?;
    let files = out.commit()?;
    check_tested(rows.iter().map(|r| &r.result));
    let text = tables + &runs_line(rows.len(), start, &a.out);
    let value = serde_json::json!({ "rows": &rows, "files": &files });
    a.batch.print.show(&text, value)
}

fn select_variants(a: &SelectArgs) -> Result<(), Failure> {
    let mut out = OutDir::prepare(&a.out)?;
    let spec = a.batch.compare_spec(&a.candidates.0, &a.seeds);
    let runner = a.batch.workers.runner()?;
    let start = Instant::now();
    let rows = execute(&spec, &runner)?;
    let scores = if a.baselines {
        let b = Baselines {
            settings: spec.settings.clone(),
            seeds: spec.seeds.clone(),
            steps: spec.steps,
        };
        execute(&b, &runner)?.concat()
    } else {
        Vec::new()
    };
    let what = if a.fresh {
        "fresh seeds"
    } else {
        "validation seeds"
    };
    let md = report::write_select(&mut out, &spec, &rows, &scores, a.rank_by, what)?;
    let files = out.commit()?;
    check_tested(rows.iter().map(|r| &r.result));
    let text = md + &runs_line(rows.len(), start, &a.out);
    let value = serde_json::json!({ "rows": &rows, "scores": &scores, "files": &files });
    a.batch.print.show(&text, value)
}

fn baselines(a: &BaselinesArgs) -> Result<(), Failure> {
    let out = a.out.as_deref().map(OutDir::prepare).transpose()?;
    let spec = Baselines {
        settings: a.batch.settings.settings.0.clone(),
        seeds: a.seeds.0.clone(),
        steps: a.batch.durations.steps(),
    };
    let runner = a.batch.workers.runner()?;
    if a.tune {
        let rows: Vec<_> = execute(&Tuning(spec), &runner)?.concat();
        let mut files = Vec::new();
        if let Some(mut out) = out {
            report::write_tuning(&mut out, &rows)?;
            files = out.commit()?;
        }
        let value = serde_json::json!({ "tuning": &rows, "files": &files });
        return a.batch.print.show(&terminal::tuning_text(&rows), value);
    }
    let scores: Vec<_> = execute(&spec, &runner)?.concat();
    let mut text = terminal::baselines_table(&scores);
    let mut files = Vec::new();
    if let Some(mut out) = out {
        report::write_baselines(&mut out, &scores)?;
        files = out.commit()?;
        text += &format!("{} file(s) written\n", files.len());
    }
    let value = serde_json::json!({ "scores": &scores, "files": &files });
    a.batch.print.show(&text, value)
}

fn fixed(a: &FixedArgs) -> Result<(), Failure> {
    let spec = FixedSpec {
        settings: a.batch.settings.settings.0.clone(),
        seeds: a.seeds.0.clone(),
        model: with_noise(a.profile.model(), a.noise),
        steps: a.batch.durations.steps(),
    };
    let pairs = execute(&spec, &a.batch.workers.runner()?)?;
    let untested = pairs.iter().filter(|p| p.f32_reaches == 0).count();
    warn_untested(untested, pairs.len());
    let text = markdown::fixed_table(&spec.settings, &pairs);
    a.batch
        .print
        .show(&text, serde_json::json!({ "pairs": &pairs }))
}

fn replot(a: &PlotArgs) -> Result<(), Failure> {
    let dir = a.out.as_ref().unwrap_or(&a.from);
    let mut out = OutDir::prepare(dir)?;
    let read = report::replot(&a.from, &mut out)?;
    let files = out.commit()?;
    let text = format!(
        "{} pictures drawn from {} into {}\n",
        files.len(),
        read.join(" and "),
        dir.display()
    );
    a.print
        .show(&text, serde_json::json!({ "read": read, "files": files }))
}

fn main_inner(cli: Cli) -> Result<(), Failure> {
    match cli.cmd {
        Cmd::Reproduce(a) => reproduce(&a),
        Cmd::Run(a) => run_one(&a),
        Cmd::Trace(a) => trace_one(&a),
        Cmd::Render(a) => render_one(&a),
        Cmd::Compare(a) => compare(&a),
        Cmd::Select(a) => select_variants(&a),
        Cmd::Baselines(a) => baselines(&a),
        Cmd::Fixed(a) => fixed(&a),
        Cmd::Plot(a) => replot(&a),
        Cmd::Merge(a) => merge(&a),
        Cmd::Sensitivity(a) => sensitivity(&a),
    }
}

fn main() -> ExitCode {
    // clap's own report on bad usage: the whole message (what is wrong, its hint, the usage
    // line; the command list when no command is given) on stderr, and exit status 2.
    let cli = Cli::parse();
    match main_inner(cli) {
        Ok(()) | Err(Failure::ClosedPipe) => ExitCode::SUCCESS,
        Err(Failure::Message(e)) => {
            let _ = writeln!(std::io::stderr(), "alsm-sim: {e}");
            ExitCode::FAILURE
        }
    }
}
