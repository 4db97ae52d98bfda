//! The sweep of Sec. IV: 7 LR x 7 CL x settings x repetitions, and what is read from it
//! (per setting, per cell, and Fig. 10's Env / !Env groups).
//!
//! Each run's seed comes from the sweep's seed and the run's coordinates alone
//! ([`Coords::run_seed`]), every run owns its network and world, and the runner collects the
//! results in the order of the grid, so the output is the same for any number of threads.

use super::Experiment;
use crate::metrics::{Difference, EnvReading, Estimate};
use crate::protocol::{run_any, RunResult, RunSpec, Setting};
use crate::setup::{ExperimentFile, Setup};
use crate::spec::{Coords, Model, Steps};
use alsm::{ClSetting, LrSetting, Rule};
use serde::Serialize;

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub settings: Vec<Setting>,
    pub reps: usize,
    pub seed: u64,
    pub steps: Steps,
    /// The learning-rule options of every run (`Rule::PAPER` for the paper's sweep).
    pub rule: Rule,
    /// The experiment file whose network and world every run uses; None for the defaults.
    pub file: Option<ExperimentFile>,
}

impl SweepSpec {
    /// The network and world of every run.
    pub fn setup(&self) -> Setup {
        self.file.as_ref().map_or(Setup::DEFAULT, |f| f.setup)
    }
}

/// The runs of the grid, in order: setting, LR, CL, repetition.
pub fn grid(spec: &SweepSpec) -> Vec<RunSpec> {
    let mut runs = Vec::with_capacity(spec.settings.len() * 49 * spec.reps);
    let setup = spec.setup();
    for &setting in &spec.settings {
        for lr in LrSetting::all() {
            for cl in ClSetting::all() {
                let model = Model {
                    lr,
                    cl,
                    rule: spec.rule,
                };
                for rep in 0..spec.reps {
                    let at = Coords::of_model(spec.seed, setting, &model, rep);
                    runs.push(RunSpec {
                        setup,
                        ..at.spec(&model, spec.steps)
                    });
                }
            }
        }
    }
    runs
}

impl Experiment for SweepSpec {
    type Job = RunSpec;
    type Row = RunResult;

    fn jobs(&self) -> Vec<RunSpec> {
        grid(self)
    }

    fn run(&self, job: &RunSpec) -> Result<RunResult, alsm::Error> {
        run_any(job)
    }
}

/// One setting, aggregated.
#[derive(Clone, Debug, Serialize)]
pub struct SettingSummary {
    pub setting: Setting,
    /// Success in percent, over every run of the setting.
    pub success: Estimate,
    pub success_at_half: f64,
    pub early_fraction: f64,
    pub mean_ambiguity: f64,
    pub constant_share: f64,
    pub mean_all_neg: f64,
    pub median_peak_charge: f64,
    pub mean_wo: f64,
    /// Mean success (%) per LR setting (over CL and reps) and per CL setting.
    pub by_lr: [f64; 7],
    pub by_cl: [f64; 7],
    pub rate_rest_hz: f64,
    pub rate_reach_hz: f64,
    /// Share (%) of runs whose success is below chance (1 / objects).
    pub below_chance_share: f64,
}

impl SettingSummary {
    /// Whether R2 has the lowest mean (ties count as lowest).
    pub fn r2_worst(&self) -> bool {
        lowest(&self.by_lr).contains(&2)
    }

    pub fn l0_worst(&self) -> bool {
        lowest(&self.by_cl).contains(&0)
    }
}

/// Indices holding the minimum (within 1e-9).
pub fn lowest(xs: &[f64]) -> Vec<usize> {
    let m = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    (0..xs.len()).filter(|&i| xs[i] <= m + 1e-9).collect()
}

/// One LR x CL cell of one setting.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub setting: Setting,
    #[serde(serialize_with = "crate::table1::serialize")]
    pub lr: LrSetting,
    #[serde(serialize_with = "crate::table1::serialize")]
    pub cl: ClSetting,
    pub success: Estimate,
    pub constant_share: f64,
}

/// Env vs !Env for one setting and one reading.
#[derive(Clone, Debug, Serialize)]
pub struct EnvRow {
    pub setting: Setting,
    pub reading: EnvReading,
    pub env: Estimate,
    pub not_env: Estimate,
    /// Env - !Env in points, with its interval and permutation test over runs.
    pub diff: Difference,
}

impl EnvRow {
    pub fn gain(&self) -> f64 {
        self.diff.mean
    }
}

/// Everything derived from the runs.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    pub settings: Vec<SettingSummary>,
    pub cells: Vec<Cell>,
    pub env: Vec<EnvRow>,
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in xs {
        s += x;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Mean success (%) of `runs` with its interval (bootstrap over runs, held to the pooled
/// test reaches' Wilson interval).
fn rates(runs: &[&RunResult]) -> Estimate {
    Estimate::of_rates(runs.iter().map(|r| (r.success, r.test_reaches)))
}

/// Aggregates the runs per setting, per cell and per Env group.
pub fn analyse(results: &[RunResult]) -> Analysis {
    let mut settings = Vec::new();
    let mut cells = Vec::new();
    let mut env = Vec::new();
    for s in Setting::ALL {
        let runs: Vec<&RunResult> = results.iter().filter(|r| r.setting == s).collect();
        if runs.is_empty() {
            continue;
        }
        let mut peaks: Vec<f64> = runs.iter().map(|r| r.peak_charge as f64).collect();
        peaks.sort_by(|a, b| a.total_cmp(b));
        let mut by_lr = [0.0; 7];
        let mut by_cl = [0.0; 7];
        for (k, (lr, cl)) in LrSetting::all()
            .into_iter()
            .zip(ClSetting::all())
            .enumerate()
        {
            by_lr[k] = mean(
                runs.iter()
                    .filter(|r| r.lr == lr)
                    .map(|r| 100.0 * r.success),
            );
            by_cl[k] = mean(
                runs.iter()
                    .filter(|r| r.cl == cl)
                    .map(|r| 100.0 * r.success),
            );
        }
        settings.push(SettingSummary {
            setting: s,
            success: rates(&runs),
            success_at_half: mean(runs.iter().map(|r| 100.0 * r.success_at_half)),
            early_fraction: mean(runs.iter().filter_map(|r| r.early_fraction)),
            mean_ambiguity: mean(runs.iter().map(|r| r.mean_ambiguity)),
            constant_share: mean(
                runs.iter()
                    .map(|r| if r.constant_answer { 100.0 } else { 0.0 }),
            ),
            mean_all_neg: mean(runs.iter().map(|r| r.all_neg as f64)),
            median_peak_charge: peaks[peaks.len() / 2],
            mean_wo: mean(runs.iter().map(|r| r.wo_mean)),
            by_lr,
            by_cl,
            rate_rest_hz: mean(runs.iter().map(|r| r.rate_rest_hz)),
            rate_reach_hz: mean(runs.iter().map(|r| r.rate_reach_hz)),
            below_chance_share: mean(runs.iter().map(|r| {
                if r.success < 1.0 / s.n_objects() as f64 - 1e-9 {
                    100.0
                } else {
                    0.0
                }
            })),
        });
        for lr in LrSetting::all() {
            for cl in ClSetting::all() {
                let c: Vec<&RunResult> = runs
                    .iter()
                    .filter(|r| (r.lr, r.cl) == (lr, cl))
                    .copied()
                    .collect();
                if c.is_empty() {
                    continue;
                }
                cells.push(Cell {
                    setting: s,
                    lr,
                    cl,
                    success: rates(&c),
                    constant_share: mean(
                        c.iter()
                            .map(|r| if r.constant_answer { 100.0 } else { 0.0 }),
                    ),
                });
            }
        }
        for reading in EnvReading::ALL {
            let group = |g: bool| -> Vec<&RunResult> {
                runs.iter()
                    .filter(|r| reading.group(r.lr, r.cl) == Some(g))
                    .copied()
                    .collect()
            };
            let (yes, no) = (group(true), group(false));
            let pct = |rs: &[&RunResult]| rs.iter().map(|r| 100.0 * r.success).collect::<Vec<_>>();
            env.push(EnvRow {
                setting: s,
                reading,
                env: rates(&yes),
                not_env: rates(&no),
                diff: Difference::of(&pct(&yes), &pct(&no)),
            });
        }
    }
    Analysis {
        settings,
        cells,
        env,
    }
}

impl Analysis {
    /// The cell (lr, cl) of setting `s`, if it was run.
    pub fn cell(&self, s: Setting, lr: LrSetting, cl: ClSetting) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.setting == s && c.lr == lr && c.cl == cl)
    }

    /// The Env row of setting `s` under reading `r`.
    pub fn env_of(&self, s: Setting, r: EnvReading) -> Option<&EnvRow> {
        self.env.iter().find(|e| e.setting == s && e.reading == r)
    }

    /// The Env rows of setting `s` under both readings ("either", "both").
    pub fn env_both(&self, s: Setting) -> Option<(&EnvRow, &EnvRow)> {
        Some((
            self.env_of(s, EnvReading::Either)?,
            self.env_of(s, EnvReading::Both)?,
        ))
    }
}
