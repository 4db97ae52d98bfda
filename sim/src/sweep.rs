//! The sweep of Sec. IV: 7 LR x 7 CL x settings x repetitions, run in parallel.
//!
//! Each run's seed comes from the sweep's seed and the run's coordinates alone
//! (`rng::run_seed`), every run owns its network and world, and results are collected in
//! the order of the grid, so the output is the same for any number of threads.

use crate::protocol::{run, NoObserver, RunResult, RunSpec, Setting};
use crate::rng::run_seed;
use alsm::{ClSetting, LrSetting, Rule};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub settings: Vec<Setting>,
    pub reps: usize,
    pub seed: u64,
    pub learn_steps: u32,
    pub test_steps: u32,
    /// The learning-rule options of every run (`Rule::PAPER` for the paper's sweep).
    pub rule: Rule,
}

/// The runs of the grid, in order: setting, LR, CL, repetition.
pub fn grid(spec: &SweepSpec) -> Vec<RunSpec> {
    let mut runs = Vec::with_capacity(spec.settings.len() * 49 * spec.reps);
    for &setting in &spec.settings {
        for lr in LrSetting::all() {
            for cl in ClSetting::all() {
                for rep in 0..spec.reps {
                    let seed = run_seed(
                        spec.seed,
                        setting.index(),
                        lr.index() as usize,
                        cl.index() as usize,
                        rep,
                    );
                    runs.push(RunSpec {
                        setting,
                        lr,
                        cl,
                        rep,
                        seed,
                        learn_steps: spec.learn_steps,
                        test_steps: spec.test_steps,
                        network_seed: None,
                        rule: spec.rule,
                    });
                }
            }
        }
    }
    runs
}

/// Runs every run of `spec` on `threads` threads (None: rayon's default, one per core),
/// showing a progress bar if `progress`.
pub fn sweep(
    spec: &SweepSpec,
    threads: Option<usize>,
    progress: bool,
) -> Result<Vec<RunResult>, String> {
    let runs = grid(spec);
    let bar = if progress {
        let b = ProgressBar::new(runs.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed_precise} elapsed, ETA {eta}",
        ) {
            b.set_style(style);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    let pool = builder
        .build()
        .map_err(|e| format!("cannot start threads: {e}"))?;
    let results: Result<Vec<RunResult>, alsm::Error> = pool.install(|| {
        runs.par_iter()
            .map(|r| {
                let out = run(r, &mut NoObserver);
                bar.inc(1);
                out
            })
            .collect()
    });
    bar.finish_and_clear();
    results.map_err(|e| format!("a run failed in the core: {e:?}"))
}
