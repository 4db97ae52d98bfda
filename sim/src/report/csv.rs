//! Every CSV file the simulator writes. Two ways to make one: rows of a `Serialize` type
//! (the columns are its fields, in order), or a header and rows of text (for columns that
//! are formatted, such as `num`'s four decimals or an empty cell for "none").

use super::plot::Success;
use crate::choices::{Levels, FACTORS};
use crate::experiments::baselines::{Score, TuneRow};
use crate::experiments::compare::Row;
use crate::experiments::sensitivity::{Combination, Effect, Job, LabelledRun, SensitivitySpec};
use crate::experiments::sweep::{Analysis, SweepSpec};
use crate::metrics::{Difference, EnvReading};
use crate::protocol::{RunResult, Setting};
use crate::spec::{profile_name, COMMIT, VERSION};
use crate::table1;
use crate::trace::{Trace, OP_CLEAR, OP_REWARD, OP_STEPS, OP_TARGET};
use serde::Serialize;

/// `file`: one line per row, the columns being the fields of `T`.
fn serialized<T: Serialize>(file: &str, rows: &[T]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| format!("{file}: {e}"))?;
    }
    w.into_inner().map_err(|e| format!("{file}: {e}"))
}

/// `file`: `header`, then one line per row of text.
fn table<R, C>(file: &str, header: &[&str], rows: R) -> Result<Vec<u8>, String>
where
    R: IntoIterator<Item = C>,
    C: IntoIterator,
    C::Item: AsRef<[u8]>,
{
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| format!("{file}: {e}");
    w.write_record(header).map_err(err)?;
    for r in rows {
        w.write_record(r).map_err(err)?;
    }
    w.into_inner().map_err(|e| format!("{file}: {e}"))
}

/// A float for the sweep's summaries: four decimals, empty for NaN.
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        String::new()
    }
}

/// runs.csv: one row per run of the sweep, with every diagnostic.
pub fn runs(results: &[RunResult]) -> Result<Vec<u8>, String> {
    serialized("runs.csv", results)
}

/// Reads runs.csv back: the same results (the floats are written in full, so they read
/// back to the same bits).
pub fn read_runs(bytes: &[u8]) -> Result<Vec<RunResult>, String> {
    let mut r = csv::Reader::from_reader(bytes);
    r.deserialize()
        .enumerate()
        .map(|(i, row)| row.map_err(|e| format!("runs.csv, row {}: {e}", i + 1)))
        .collect()
}

/// Reads the contender, setting and success columns of compare.csv back.
pub fn read_compare(bytes: &[u8]) -> Result<Vec<Success>, String> {
    #[derive(serde::Deserialize)]
    struct Line {
        contender: String,
        setting: Setting,
        success: f64,
        test_reaches: u32,
    }
    let mut r = csv::Reader::from_reader(bytes);
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            let l: Line = row.map_err(|e| format!("compare.csv, row {}: {e}", i + 1))?;
            Ok(Success {
                contender: l.contender,
                setting: l.setting,
                success: l.success,
                test_reaches: l.test_reaches,
            })
        })
        .collect()
}

/// The columns every row of summary.csv and env.csv ends with: what produced the sweep.
const SWEEP_COLUMNS: [&str; 10] = [
    "profile",
    "rule",
    "learn_steps",
    "test_steps",
    "reps",
    "sweep_seed",
    "neurons",
    "experiment_fnv1a64",
    "version",
    "commit",
];

/// The values of [`SWEEP_COLUMNS`] for `spec`.
fn sweep_values(spec: &SweepSpec) -> Vec<String> {
    vec![
        profile_name(spec.rule).to_string(),
        spec.rule.0.to_string(),
        spec.steps.learn.to_string(),
        spec.steps.test.to_string(),
        spec.reps.to_string(),
        spec.seed.to_string(),
        spec.setup().network.neurons.to_string(),
        spec.file.as_ref().map_or(String::new(), |f| f.hash()),
        VERSION.to_string(),
        COMMIT.to_string(),
    ]
}

/// `header` followed by [`SWEEP_COLUMNS`], and each row followed by `spec`'s values.
fn with_sweep<R, C>(
    spec: &SweepSpec,
    file: &str,
    header: &[&str],
    rows: R,
) -> Result<Vec<u8>, String>
where
    R: IntoIterator<Item = C>,
    C: IntoIterator<Item = String>,
{
    let mut h = header.to_vec();
    h.extend(SWEEP_COLUMNS);
    let tail = sweep_values(spec);
    let rows = rows.into_iter().map(|r| {
        r.into_iter()
            .chain(tail.iter().cloned())
            .collect::<Vec<_>>()
    });
    table(file, &h, rows)
}

/// summary.csv: one row per setting, then one per LR x CL cell.
pub fn summary(spec: &SweepSpec, a: &Analysis) -> Result<Vec<u8>, String> {
    let settings = a.settings.iter().map(|s| {
        [
            "setting".to_string(),
            s.setting.name().to_string(),
            String::new(),
            String::new(),
            s.success.n.to_string(),
            num(s.success.mean),
            num(s.success.low),
            num(s.success.high),
            num(s.setting.paper_success()),
            num(s.constant_share),
        ]
    });
    let cells = a.cells.iter().map(|c| {
        [
            "cell".to_string(),
            c.setting.name().to_string(),
            table1::name(c.lr).to_string(),
            table1::name(c.cl).to_string(),
            c.success.n.to_string(),
            num(c.success.mean),
            num(c.success.low),
            num(c.success.high),
            String::new(),
            num(c.constant_share),
        ]
    });
    with_sweep(
        spec,
        "summary.csv",
        &[
            "scope",
            "setting",
            "lr",
            "cl",
            "runs",
            "mean_success_pct",
            "ci95_low",
            "ci95_high",
            "paper_mean_success_pct",
            "constant_answer_pct",
        ],
        settings.chain(cells),
    )
}

/// env.csv: Env against !Env per setting, under both readings of Env, with the gain's
/// bootstrap interval and permutation p-value.
pub fn env(spec: &SweepSpec, a: &Analysis) -> Result<Vec<u8>, String> {
    with_sweep(
        spec,
        "env.csv",
        &[
            "setting",
            "reading",
            "env_runs",
            "env_mean_pct",
            "env_ci95_low",
            "env_ci95_high",
            "not_env_runs",
            "not_env_mean_pct",
            "not_env_ci95_low",
            "not_env_ci95_high",
            "gain_points",
            "gain_ci95_low",
            "gain_ci95_high",
            "gain_permutation_p",
            "paper_gain_points",
        ],
        a.env.iter().map(|e| {
            [
                e.setting.name().to_string(),
                e.reading.name().to_string(),
                e.env.n.to_string(),
                num(e.env.mean),
                num(e.env.low),
                num(e.env.high),
                e.not_env.n.to_string(),
                num(e.not_env.mean),
                num(e.not_env.low),
                num(e.not_env.high),
                num(e.gain()),
                num(e.diff.low),
                num(e.diff.high),
                num(e.diff.p),
                num(e.setting.paper_env_gain()),
            ]
        }),
    )
}

/// compare.csv: one row per contender's run, then what produced it. The rates are written
/// by `Display` (the shortest form, "1" for 1.0), as this file always has been.
pub fn compare(rows: &[Row]) -> Result<Vec<u8>, String> {
    table(
        "compare.csv",
        &[
            "contender",
            "setting",
            "seed",
            "success",
            "success_at_half",
            "early_fraction",
            "constant_answer",
            "test_reaches",
            "success_low",
            "success_high",
            "lr",
            "cl",
            "profile",
            "rule",
            "learn_steps",
            "test_steps",
            "neurons",
            "network_seed",
            "version",
            "commit",
        ],
        rows.iter().map(|r| {
            let x = &r.result;
            [
                r.contender.to_string(),
                r.setting.name().to_string(),
                r.seed.to_string(),
                r.result.success.to_string(),
                r.result.success_at_half.to_string(),
                r.result
                    .early_fraction
                    .map_or(String::new(), |f| f.to_string()),
                x.constant_answer.to_string(),
                x.test_reaches.to_string(),
                x.success_low.to_string(),
                x.success_high.to_string(),
                table1::name(x.lr).to_string(),
                table1::name(x.cl).to_string(),
                x.profile.clone(),
                x.rule.to_string(),
                x.learn_steps.to_string(),
                x.test_steps.to_string(),
                x.neurons.to_string(),
                x.network_seed.to_string(),
                x.version.clone(),
                x.commit.clone(),
            ]
        }),
    )
}

/// baselines.csv: one row per baseline, setting and seed.
pub fn baselines(scores: &[Score]) -> Result<Vec<u8>, String> {
    serialized("baselines.csv", scores)
}

/// tuning.csv: one row per point of the validation grid, setting and seed.
pub fn tuning(rows: &[TuneRow]) -> Result<Vec<u8>, String> {
    serialized("tuning.csv", rows)
}

/// The columns of trace.csv after `kind`.
const TRACE_COLUMNS: [&str; 7] = [
    "object",
    "reward",
    "steps",
    "spikes",
    "predicted",
    "ambiguity",
    "values",
];

/// A trace.csv line: `kind`, the columns of `TRACE_COLUMNS` named in `set`, the others
/// empty.
fn trace_line(kind: &str, set: &[(&str, String)]) -> Vec<String> {
    let mut line = vec![kind.to_string()];
    line.extend(TRACE_COLUMNS.iter().map(|col| {
        set.iter()
            .find(|(c, _)| c == col)
            .map_or(String::new(), |(_, v)| v.clone())
    }));
    line
}

/// trace.csv: one line per step or event. Columns: kind (step, target, reward, clear,
/// check), object, reward (0-3 as in the C ABI), steps and spikes (checks), predicted and
/// ambiguity (checks), values (STO of a step, or OUT of a check, ';'-separated, in the
/// shortest decimal form that reads back to the same f32).
pub fn trace(t: &Trace) -> Result<Vec<u8>, String> {
    let n = t.n_objects;
    let join = |xs: &[f32]| {
        xs.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(";")
    };
    let mut lines = Vec::with_capacity(t.rows() + t.ops.len());
    let mut row = 0usize;
    for op in &t.ops {
        match op.op {
            OP_STEPS => {
                for _ in 0..op.a {
                    let sto = join(&t.sto[row * n..(row + 1) * n]);
                    lines.push(trace_line("step", &[("values", sto)]));
                    row += 1;
                }
            }
            OP_TARGET => lines.push(trace_line("target", &[("object", op.a.to_string())])),
            OP_REWARD => lines.push(trace_line(
                "reward",
                &[("object", op.b.to_string()), ("reward", op.a.to_string())],
            )),
            OP_CLEAR => lines.push(trace_line("clear", &[])),
            _ => {
                let c = &t.checks[op.a as usize];
                lines.push(trace_line(
                    "check",
                    &[
                        ("steps", c.steps.to_string()),
                        ("spikes", c.spikes.to_string()),
                        ("predicted", c.predicted.to_string()),
                        ("ambiguity", format!("{:?}", c.ambiguity)),
                        ("values", join(&c.outputs)),
                    ],
                ));
            }
        }
    }
    let mut header = vec!["kind"];
    header.extend(TRACE_COLUMNS);
    table("trace.csv", &header, lines)
}

/// The columns sensitivity_runs.csv puts before runs.csv's: the combination's number and
/// every factor's level.
fn level_header() -> Vec<&'static str> {
    std::iter::once("combination")
        .chain(FACTORS.iter().map(|f| f.name))
        .collect()
}

/// The values of [`level_header`] for combination `k` at `levels`.
fn level_values(k: usize, levels: Levels) -> Vec<String> {
    std::iter::once(k.to_string())
        .chain(levels.names().into_iter().map(String::from))
        .collect()
}

/// sensitivity_runs.csv: runs.csv's rows, each after its combination and levels (`jobs`
/// and `results` side by side, in job order).
pub fn sensitivity_runs(jobs: &[Job], results: &[RunResult]) -> Result<Vec<u8>, String> {
    const FILE: &str = "sensitivity_runs.csv";
    let plain = runs(results)?;
    let mut r = csv::Reader::from_reader(plain.as_slice());
    let mut header = level_header();
    let run_header = r.headers().map_err(|e| format!("{FILE}: {e}"))?.clone();
    header.extend(run_header.iter());
    let mut rows = Vec::with_capacity(results.len());
    for (job, rec) in jobs.iter().zip(r.records()) {
        let rec = rec.map_err(|e| format!("{FILE}: {e}"))?;
        let mut row = level_values(job.combination, job.levels);
        row.extend(rec.iter().map(String::from));
        rows.push(row);
    }
    table(FILE, &header, rows)
}

/// Reads sensitivity_runs.csv back: each row's combination, levels and run.
pub fn read_sensitivity_runs(bytes: &[u8]) -> Result<Vec<LabelledRun>, String> {
    const FILE: &str = "sensitivity_runs.csv";
    let mut r = csv::Reader::from_reader(bytes);
    let header = r.headers().map_err(|e| format!("{FILE}: {e}"))?.clone();
    let k = level_header().len();
    if header.iter().take(k).ne(level_header()) {
        return Err(format!(
            "{FILE}: its first columns are not {}",
            level_header().join(",")
        ));
    }
    let run_header: csv::StringRecord = header.iter().skip(k).collect();
    let mut out = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let bad = |e: String| format!("{FILE}, row {}: {e}", i + 1);
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let combination = rec[0].parse().map_err(|_| bad("bad combination".into()))?;
        let label: Vec<String> = FACTORS
            .iter()
            .zip(rec.iter().skip(1))
            .map(|(f, level)| format!("{}={level}", f.name))
            .collect();
        let levels = Levels::parse(&label.join(",")).map_err(bad)?;
        let rest: csv::StringRecord = rec.iter().skip(k).collect();
        let run = rest
            .deserialize(Some(&run_header))
            .map_err(|e| bad(e.to_string()))?;
        out.push((combination, levels, run));
    }
    Ok(out)
}

/// sensitivity.csv: one row per combination and setting: the levels, the success with its
/// interval, and the Env − !Env gain under both readings with its interval and
/// permutation p-value, then what produced the sweep and which factors were varied.
pub fn sensitivity(spec: &SensitivitySpec, combos: &[Combination]) -> Result<Vec<u8>, String> {
    let mut header = level_header();
    header.extend([
        "setting",
        "runs",
        "mean_success_pct",
        "ci95_low",
        "ci95_high",
        "paper_mean_success_pct",
    ]);
    let gain_columns: Vec<String> = EnvReading::ALL
        .iter()
        .flat_map(|r| {
            ["pts", "ci95_low", "ci95_high", "permutation_p"]
                .map(|c| format!("gain_{}_{c}", r.name()))
        })
        .collect();
    header.extend(gain_columns.iter().map(String::as_str));
    header.extend(["paper_gain_pts", "factors_varied"]);
    let varied = spec.factor_names().join(" ");
    let rows = combos.iter().enumerate().flat_map(|(k, c)| {
        let varied = varied.clone();
        c.analysis.settings.iter().map(move |s| {
            let mut row = level_values(k, c.levels);
            row.extend([
                s.setting.name().to_string(),
                s.success.n.to_string(),
                num(s.success.mean),
                num(s.success.low),
                num(s.success.high),
                num(s.setting.paper_success()),
            ]);
            for r in EnvReading::ALL {
                let d = c.analysis.env_of(s.setting, r).map(|e| e.diff);
                let d = d.unwrap_or(Difference::of(&[], &[]));
                row.extend([num(d.mean), num(d.low), num(d.high), num(d.p)]);
            }
            row.extend([num(s.setting.paper_env_gain()), varied.clone()]);
            row
        })
    });
    with_sweep(&spec.sweep, "sensitivity.csv", &header, rows)
}

/// sensitivity_effects.csv: one row per varied factor, setting and reading: the factor's
/// effect on the Env − !Env gain (`sensitivity::effects`) with its interval and
/// permutation p-value, then what produced the sweep.
pub fn sensitivity_effects(spec: &SensitivitySpec, effects: &[Effect]) -> Result<Vec<u8>, String> {
    let header = [
        "factor",
        "alternative",
        "setting",
        "reading",
        "effect_pts",
        "ci95_low",
        "ci95_high",
        "permutation_p",
    ];
    let rows = effects.iter().map(|e| {
        let f = &FACTORS[e.factor];
        [
            f.name.to_string(),
            f.levels[1].to_string(),
            e.setting.name().to_string(),
            e.reading.name().to_string(),
            num(e.diff.mean),
            num(e.diff.low),
            num(e.diff.high),
            num(e.diff.p),
        ]
    });
    with_sweep(&spec.sweep, "sensitivity_effects.csv", &header, rows)
}

/// A row of sensitivity_effects.csv as REPORT.md reads it back: the effect and the sweep it
/// was measured on.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct EffectRecord {
    pub factor: String,
    pub alternative: String,
    pub setting: String,
    pub reading: String,
    pub effect_pts: Option<f64>,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
    pub permutation_p: Option<f64>,
    pub rule: u32,
    pub learn_steps: u32,
    pub test_steps: u32,
    pub reps: usize,
    pub sweep_seed: String,
    pub commit: String,
}

impl EffectRecord {
    /// The effect as a [`Difference`], None where the file left it empty (no runs).
    pub fn diff(&self) -> Option<Difference> {
        Some(Difference {
            mean: self.effect_pts?,
            low: self.ci95_low?,
            high: self.ci95_high?,
            p: self.permutation_p?,
        })
    }

    /// Whether the effect was measured around the sweep `spec` (the same rule, durations,
    /// repetitions and seed, hence the same default combination).
    pub fn is_of(&self, spec: &SweepSpec) -> bool {
        self.rule == spec.rule.0
            && self.learn_steps == spec.steps.learn
            && self.test_steps == spec.steps.test
            && self.reps == spec.reps
            && self.sweep_seed == spec.seed.to_string()
    }
}

/// Reads sensitivity_effects.csv back.
pub fn read_sensitivity_effects(bytes: &[u8]) -> Result<Vec<EffectRecord>, String> {
    csv::Reader::from_reader(bytes)
        .deserialize()
        .collect::<Result<_, _>>()
        .map_err(|e| format!("sensitivity_effects.csv: {e}"))
}
