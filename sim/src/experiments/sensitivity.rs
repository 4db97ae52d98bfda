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
use crate::protocol::{run_any, RunResult, RunSpec};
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
}
