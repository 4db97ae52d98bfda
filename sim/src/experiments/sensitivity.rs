//! `alsm-sim sensitivity`: the paper's sweep under every combination of the levels of some
//! open choices ([`crate::choices::FACTORS`]), to see how far each moves the Env − !Env gain.
//!
//! Every combination runs the whole sweep grid on the same coordinates, hence the same run
//! seeds: the combinations differ only in their choices (common random numbers), and the
//! combination with every factor at its default is the ordinary sweep, run for run.

use super::shard::{self, Shard, ShardInfo};
use super::sweep::{analyse, grid, Analysis, SweepSpec};
use super::Experiment;
use crate::choices::{Levels, FACTORS};
use crate::metrics::{Difference, EnvReading};
use crate::protocol::{run_any, RunResult, RunSpec, Setting};
use crate::setup::fnv1a64;
use serde::{Deserialize, Serialize};

/// What to run: the sweep every combination runs, and the factors varied (indices into
/// `FACTORS`, in table order); the others stay at their default.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivitySpec {
    pub sweep: SweepSpec,
    pub factors: Vec<usize>,
}

impl SensitivitySpec {
    /// Every combination of the varied factors' levels, the first factor changing
    /// slowest; the first combination is the default.
    pub fn combinations(&self) -> Vec<Levels> {
        let k = self.factors.len();
        (0..1u32 << k)
            .map(|c| {
                let bits = self
                    .factors
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| c >> (k - 1 - j) & 1 == 1)
                    .fold(0, |acc, (_, &i)| acc | 1 << i);
                Levels(bits)
            })
            .collect()
    }

    /// The factors' names, as `--factors` takes them.
    pub fn factor_names(&self) -> Vec<String> {
        self.factors
            .iter()
            .map(|&i| FACTORS[i].name.to_string())
            .collect()
    }

    /// The text the shards' fingerprint hashes: the sweep's and the factors.
    pub fn description(&self) -> String {
        format!(
            "{} factors={}",
            super::shard::description(&self.sweep),
            self.factor_names().join(",")
        )
    }

    /// The record of part `shard` of this factorial.
    pub fn shard_info(&self, shard: Shard) -> SensitivityShard {
        SensitivityShard {
            factors: self.factor_names(),
            shard: ShardInfo::of(
                &self.sweep,
                shard,
                self.jobs().len(),
                fnv1a64(self.description().as_bytes()),
            ),
        }
    }
}

/// A part of the factorial's record: the sweep part's record, fingerprinted over the
/// factors too, and the factors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensitivityShard {
    pub factors: Vec<String>,
    #[serde(flatten)]
    pub shard: ShardInfo,
}

impl SensitivityShard {
    /// The factorial this part belongs to.
    pub fn spec(&self) -> Result<SensitivitySpec, String> {
        let names = if self.factors.is_empty() {
            "none".to_string()
        } else {
            self.factors.join(",")
        };
        let factors = crate::choices::parse_factors(&names)?;
        Ok(SensitivitySpec {
            sweep: self.shard.spec()?,
            factors,
        })
    }
}

/// A row of sensitivity_runs.csv: the combination's number, its levels and the run.
pub type LabelledRun = (usize, Levels, RunResult);

/// One job: a run of the grid at a combination (its index in `combinations`).
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub combination: usize,
    pub levels: Levels,
    pub run: RunSpec,
}

impl Experiment for SensitivitySpec {
    type Job = Job;
    type Row = RunResult;

    /// Combination by combination, each the sweep's grid in its order.
    fn jobs(&self) -> Vec<Job> {
        let runs = grid(&self.sweep);
        self.combinations()
            .into_iter()
            .enumerate()
            .flat_map(|(combination, levels)| {
                runs.iter().map(move |r| {
                    let mut run = *r;
                    levels.apply(&mut run);
                    Job {
                        combination,
                        levels,
                        run,
                    }
                })
            })
            .collect()
    }

    fn run(&self, job: &Job) -> Result<RunResult, alsm::Error> {
        run_any(&job.run)
    }
}

/// The factorial of the parts `parts` (each its record and its rows with their
/// combination and levels, from the directory named first) and all its rows in job order,
/// or why they cannot be merged: the checks of a sweep's merge (`shard::assemble`), and
/// each row at the combination and levels of its job.
pub fn merge(
    parts: Vec<(String, SensitivityShard, Vec<LabelledRun>)>,
) -> Result<(SensitivitySpec, Vec<RunResult>), String> {
    let first = match parts.first() {
        Some((_, info, _)) => info.clone(),
        None => return Err("no shard to merge".into()),
    };
    let spec = first.spec()?;
    let mut labels = Vec::new();
    let mut plain = Vec::new();
    for (dir, info, rows) in parts {
        if info.factors != first.factors {
            return Err(format!(
                "{dir} varies the factors {}, the first part {}",
                info.factors.join(","),
                first.factors.join(",")
            ));
        }
        let (tags, runs): (Vec<_>, Vec<_>) = rows.into_iter().map(|(c, l, r)| ((c, l), r)).unzip();
        labels.push((info.shard.index, tags));
        plain.push((dir, info.shard, runs));
    }
    shard::first_part(&plain)?;
    let own = fnv1a64(spec.description().as_bytes());
    let jobs = spec.jobs();
    let runs: Vec<RunSpec> = jobs.iter().map(|j| j.run).collect();
    let results = shard::assemble(plain, &own, &runs)?;
    labels.sort_by_key(|(index, _)| *index);
    let tags = labels.into_iter().flat_map(|(_, t)| t);
    for (k, (job, (combination, levels))) in jobs.iter().zip(tags).enumerate() {
        if (job.combination, job.levels) != (combination, levels) {
            return Err(format!(
                "run {k} of the merged shards is not at the levels of the factorial's run {k}"
            ));
        }
    }
    Ok((spec, results))
}

/// One combination's runs, analysed as a sweep.
pub struct Combination {
    pub levels: Levels,
    pub analysis: Analysis,
}

/// The analysis of every combination, from the rows of `jobs` in job order.
pub fn analyse_all(spec: &SensitivitySpec, results: &[RunResult]) -> Vec<Combination> {
    let per = grid(&spec.sweep).len().max(1);
    spec.combinations()
        .into_iter()
        .zip(results.chunks(per))
        .map(|(levels, runs)| Combination {
            levels,
            analysis: analyse(runs),
        })
        .collect()
}

/// A factor's effect on a setting's Env − !Env gain: the gain with the factor at its
/// alternative level minus the gain at its default, averaged over the other factors' levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effect {
    /// The factor's index in `FACTORS`.
    pub factor: usize,
    pub setting: Setting,
    pub reading: EnvReading,
    /// In points, with its 95% bootstrap interval and permutation p-value.
    pub diff: Difference,
}

/// Every varied factor's effect on every setting's gain under both readings, from the rows
/// of `jobs` in job order.
///
/// Every combination runs the same grid on the same seeds, so position i of one
/// combination's grid and position i of another's differ only in the choices. Each
/// position's success is averaged over the combinations at each of the factor's levels and
/// the default's average taken from the alternative's; the effect is the Env − !Env
/// difference of these per-position contrasts. Its interval and test are then those of a
/// gain (`Difference::of`), over the positions, i.e. over seeds: they describe the seed
/// noise of the effect, with the other factors averaged out rather than held fixed.
pub fn effects(spec: &SensitivitySpec, results: &[RunResult]) -> Vec<Effect> {
    let per = grid(&spec.sweep).len().max(1);
    let combos: Vec<(Levels, &[RunResult])> = spec
        .combinations()
        .into_iter()
        .zip(results.chunks(per))
        .collect();
    let Some((_, first)) = combos.first() else {
        return Vec::new();
    };
    let contrast = |factor: usize, i: usize| {
        let mean_at = |alt: bool| {
            let (sum, n) = combos
                .iter()
                .filter(|(levels, _)| levels.alternative(factor) == alt)
                .fold((0.0, 0usize), |(s, n), (_, runs)| {
                    (s + 100.0 * runs[i].success, n + 1)
                });
            sum / n as f64
        };
        mean_at(true) - mean_at(false)
    };
    let mut out = Vec::new();
    for &factor in &spec.factors {
        for setting in Setting::ALL {
            if !first.iter().any(|r| r.setting == setting) {
                continue;
            }
            for reading in EnvReading::ALL {
                let (mut env, mut not_env) = (Vec::new(), Vec::new());
                for (i, r) in first.iter().enumerate() {
                    if r.setting != setting {
                        continue;
                    }
                    match reading.group(r.lr, r.cl) {
                        Some(true) => env.push(contrast(factor, i)),
                        Some(false) => not_env.push(contrast(factor, i)),
                        None => {}
                    }
                }
                out.push(Effect {
                    factor,
                    setting,
                    reading,
                    diff: Difference::of(&env, &not_env),
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Setting;
    use crate::spec::Steps;
    use alsm::Rule;

    fn spec(factors: Vec<usize>) -> SensitivitySpec {
        SensitivitySpec {
            sweep: SweepSpec {
                settings: vec![Setting::B],
                reps: 1,
                seed: 3,
                steps: Steps {
                    learn: 10,
                    test: 10,
                },
                rule: Rule::PAPER,
                file: None,
            },
            factors,
        }
    }

    #[test]
    fn combinations_cover_every_level_once_default_first() {
        let s = spec(vec![0, 2, 4]);
        let c = s.combinations();
        assert_eq!(c.len(), 8);
        assert_eq!(c[0], Levels(0));
        assert_eq!(c[1], Levels(1 << 4), "the last factor changes fastest");
        assert_eq!(c[4], Levels(1));
        let mut bits: Vec<u32> = c.iter().map(|l| l.0).collect();
        bits.sort_unstable();
        bits.dedup();
        assert_eq!(bits.len(), 8);
        assert!(bits.iter().all(|b| b & !(1 | 4 | 16) == 0));
        assert_eq!(spec(vec![]).combinations(), vec![Levels(0)]);
    }

    #[test]
    fn the_default_combination_is_the_sweep() {
        let s = spec(vec![1, 3]);
        let jobs = s.jobs();
        let grid = grid(&s.sweep);
        assert_eq!(jobs.len(), 4 * grid.len());
        for (j, r) in jobs.iter().zip(&grid) {
            assert_eq!(&j.run, r);
        }
        // Other combinations keep the coordinates and seeds, and change the run.
        let last = &jobs[3 * grid.len()];
        assert_eq!(last.run.seed, grid[0].seed);
        assert_ne!(last.run, grid[0]);
    }

    #[test]
    fn an_effect_is_the_change_of_the_gain_with_its_factor() {
        let s = spec(vec![1, 3]);
        let jobs = s.jobs();
        // One real run's record, copied to every job's coordinates (the analysis reads
        // only these and the success), with success made up so that FACTORS[1] at its alternative adds 20 points to the Env
        // runs under "either" only (so +20 to that gain), and FACTORS[3] adds 10 points
        // to every run (so nothing to any gain).
        let template = s.run(&jobs[0]).unwrap();
        let mut results = vec![template; jobs.len()];
        for (job, r) in jobs.iter().zip(&mut results) {
            (r.setting, r.lr, r.cl, r.rep, r.seed) = (
                job.run.setting,
                job.run.lr,
                job.run.cl,
                job.run.rep,
                job.run.seed,
            );
            let env = EnvReading::Either.group(r.lr, r.cl) == Some(true);
            let mut success = 0.3 + 0.01 * (r.seed % 7) as f64;
            if job.levels.alternative(1) && env {
                success += 0.2;
            }
            if job.levels.alternative(3) {
                success += 0.1;
            }
            r.success = success;
        }
        let fx = effects(&s, &results);
        assert_eq!(fx.len(), 2 * 2, "two factors, one setting, two readings");
        let of = |factor, reading| {
            fx.iter()
                .find(|e| e.factor == factor && e.reading == reading)
                .unwrap()
                .diff
        };
        let big = of(1, EnvReading::Either);
        assert!((big.mean - 20.0).abs() < 1e-9, "{big:?}");
        assert!(big.low <= 20.0 + 1e-9 && big.high >= 20.0 - 1e-9 && big.significant());
        // Under "both", Env is R5/R6 with L5/L6: those cells are Env under "either" too.
        assert!((of(1, EnvReading::Both).mean - 20.0).abs() < 1e-9);
        for reading in EnvReading::ALL {
            let none = of(3, reading);
            assert!(none.mean.abs() < 1e-9 && !none.significant(), "{none:?}");
        }
    }
}
