//! `alsm.sim`: the simulator's runs from Python, through the library code that
//! `alsm-sim run` and `alsm-sim reproduce` use.
//!
//! A record is the simulator's `RunResult::record`, the `run` object that
//! `alsm-sim run --json` prints, read back by Python's `json`, so that the two cannot
//! differ in a name, a type or a digit.

use crate::{refused, table1_setting};
use alsm_sim::experiments::execute;
use alsm_sim::experiments::sweep::SweepSpec;
use alsm_sim::output::OutDir;
use alsm_sim::protocol::{run_any, RunResult, RunSpec, Setting, LEARN_SECS, TEST_SECS};
use alsm_sim::report;
use alsm_sim::runner::Runner;
use alsm_sim::setup::ExperimentFile;
use alsm_sim::spec::{single_run, valid_secs, Steps, MAX_SECS};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

/// `work` (which runs on `runner`) on a thread of its own, while this one, Python's, waits
/// without the GIL and checks for signals every 50 ms, as Python code between bytecodes
/// would. On Ctrl-C (or any signal whose handler raises) the runner is stopped, the runs in
/// flight finish, and the handler's exception (KeyboardInterrupt) is returned.
fn interruptible<T: Send>(
    py: Python<'_>,
    runner: &Runner,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(Duration::from_millis(50)));
            if let Err(signal) = py.check_signals() {
                runner.stop();
                // The runs in flight end; what the worker returns is dropped.
                let _ = worker.join();
                return Err(signal);
            }
        }
        worker
            .join()
            .map_err(|_| PyRuntimeError::new_err("the sweep's thread panicked"))
    })
}

/// Records (`RunResult::record`, the simulator's JSON form) as Python objects, read by
/// `json.loads` as a reader of `alsm-sim run --json` would.
fn to_python<'py>(py: Python<'py>, records: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(records).map_err(refused)?;
    py.import("json")?.call_method1("loads", (text,))
}

fn setting(name: &str) -> PyResult<Setting> {
    Setting::parse(name)
        .ok_or_else(|| refused(format!("unknown setting '{name}' (expected A, B, C or D)")))
}

// The defaults of `learn_secs` and `test_secs` are written as literals, so that Python's
// signatures show them; they are the simulator's.
const _: () = assert!(LEARN_SECS == 180.0 && TEST_SECS == 30.0);

/// The experiment file at `path` (`alsm-sim --config`), read and checked by the simulator;
/// an unknown key or a value out of range is a ValueError that names it.
fn experiment_file(path: Option<PathBuf>) -> PyResult<Option<ExperimentFile>> {
    path.map(|p| ExperimentFile::read(&p).map_err(refused))
        .transpose()
}

/// The durations, refused as `alsm-sim --learn-secs/--test-secs` refuse them.
fn steps(learn_secs: f64, test_secs: f64) -> PyResult<Steps> {
    for (name, secs) in [("learn_secs", learn_secs), ("test_secs", test_secs)] {
        if !valid_secs(secs) {
            return Err(refused(format!(
                "{name} = {secs}: expected seconds in (0, {MAX_SECS}]"
            )));
        }
    }
    Ok(Steps::from_secs(learn_secs, test_secs))
}

/// One run of the arm world, as `alsm-sim run` runs it; returns its record, the `run`
/// object of `alsm-sim run --json` for the same arguments.
///
/// setting: "A".."D". seed: the sweep seed (the run is the one `alsm-sim reproduce --seed`
/// runs at its cell and repetition `rep`). profile: "paper" or "improved". lr, cl: the
/// Table I settings (0..6 or "R0".."R6", "L0".."L6"), default the profile's. rule: the
/// rule options as a bit set, default the profile's. network_seed: the network's own seed
/// instead of one derived from `seed`. learn_secs, test_secs: simulated seconds. config:
/// an experiment file (TOML, as `alsm-sim run --config`) for the network and the world.
#[pyfunction]
#[pyo3(signature = (
    setting, seed = 1, profile = "paper", lr = None, cl = None, rule = None, rep = 0,
    network_seed = None, learn_secs = 180.0, test_secs = 30.0, config = None
))]
#[allow(clippy::too_many_arguments)] // the options of `alsm-sim run`, one keyword each
pub fn sim_run<'py>(
    py: Python<'py>,
    setting: &str,
    #[pyo3(from_py_with = crate::seed)] seed: u64,
    profile: &str,
    lr: Option<&Bound<'py, PyAny>>,
    cl: Option<&Bound<'py, PyAny>>,
    rule: Option<u32>,
    rep: usize,
    #[pyo3(from_py_with = crate::optional_seed)] network_seed: Option<u64>,
    learn_secs: f64,
    test_secs: f64,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let model = crate::profile(profile)?.model_with(
        lr.map(table1_setting).transpose()?,
        cl.map(table1_setting).transpose()?,
        rule.map(alsm::Rule),
    );
    let spec = single_run(
        seed,
        self::setting(setting)?,
        &model,
        rep,
        network_seed,
        steps(learn_secs, test_secs)?,
    );
    // As `alsm-sim run --config`: the file's network and world, the same coordinates.
    let spec = match experiment_file(config)? {
        Some(file) => RunSpec {
            setup: file.setup,
            ..spec
        },
        None => spec,
    };
    let result: RunResult = py
        .detach(|| run_any(&spec))
        .map_err(|e| refused(format!("the core refused a step: {e:?}")))?;
    to_python(py, &result.record())
}

/// The settings, as "A,C" or ["A", "C"]; sorted, each once (as `--settings`).
fn settings(value: &Bound<'_, PyAny>) -> PyResult<Vec<Setting>> {
    let names: Vec<String> = match value.extract::<String>() {
        Ok(list) => list.split(',').map(str::to_owned).collect(),
        Err(_) => value.extract()?,
    };
    let mut list = names
        .iter()
        .map(|n| setting(n))
        .collect::<PyResult<Vec<_>>>()?;
    list.sort();
    list.dedup();
    Ok(list)
}

/// The sweep of `alsm-sim reproduce`: every LR x CL cell of Table I, `reps` repetitions,
/// in each setting, on the simulator's parallel runner. Returns the records in grid order
/// (setting, LR, CL, repetition), each as `run` returns it; with `out`, also writes the
/// report files of `alsm-sim reproduce --out` there (runs.csv, summary.csv, the figures).
///
/// profile: "paper" or "improved" (the rule options of every cell). threads: worker
/// threads (default one per core). progress: a progress bar on stderr (drawn on a
/// terminal only). config: an experiment file, as `alsm-sim reproduce --config`.
///
/// Ctrl-C stops the sweep: the runs in flight finish, none other starts, no report is
/// written, and KeyboardInterrupt is raised.
#[pyfunction]
#[pyo3(signature = (
    settings = None, reps = 3, seed = 1, profile = "paper", learn_secs = 180.0,
    test_secs = 30.0, threads = None, out = None, progress = true, config = None
))]
#[allow(clippy::too_many_arguments)] // the options of `alsm-sim reproduce`, one keyword each
pub fn sim_reproduce<'py>(
    py: Python<'py>,
    settings: Option<&Bound<'py, PyAny>>,
    reps: usize,
    #[pyo3(from_py_with = crate::seed)] seed: u64,
    profile: &str,
    learn_secs: f64,
    test_secs: f64,
    threads: Option<usize>,
    out: Option<PathBuf>,
    progress: bool,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    // The bounds of `alsm-sim reproduce --reps` and `--threads`.
    if !(1..=1000).contains(&reps) {
        return Err(refused(format!("reps = {reps}: expected 1..=1000")));
    }
    if threads.is_some_and(|t| !(1..=1024).contains(&t)) {
        return Err(refused(format!("threads = {threads:?}: expected 1..=1024")));
    }
    let spec = SweepSpec {
        settings: match settings {
            Some(s) => self::settings(s)?,
            None => Setting::ALL.to_vec(),
        },
        reps,
        seed,
        steps: steps(learn_secs, test_secs)?,
        rule: crate::profile(profile)?.model().rule,
        file: experiment_file(config)?,
    };
    // Checked before the sweep starts, as the command does, so that an unwritable
    // directory does not cost a sweep.
    let mut out_dir = out
        .as_deref()
        .map(OutDir::prepare)
        .transpose()
        .map_err(refused)?;
    let runner = Runner::new(threads, progress).map_err(refused)?;
    let results = interruptible(py, &runner, || execute(&spec, &runner))?.map_err(refused)?;
    if let Some(dir) = out_dir.as_mut() {
        report::write_sweep(dir, &spec, &results).map_err(refused)?;
    }
    if let Some(dir) = out_dir {
        dir.commit().map_err(refused)?;
    }
    let records = results.iter().map(RunResult::record).collect();
    to_python(py, &serde_json::Value::Array(records))
}
