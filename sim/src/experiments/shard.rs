//! A sweep cut into parts that run apart (on the nodes of a cluster) and are merged back.
//!
//! Part I of N is the I-th contiguous slice of the sweep's grid ([`Shard::range`]). Every
//! run depends on its coordinates alone, so a part's runs are exactly the rows an unsharded
//! run has at those places, and the parts put end to end are the whole sweep. Each part
//! writes its runs.csv and a [`ShardInfo`] naming the sweep by a fingerprint; the merge
//! checks that the parts are of one sweep, made by this build, and cover the grid exactly
//! once, and then writes what an unsharded run writes, from the same rows.

use super::sweep::{grid, SweepSpec};
use crate::protocol::{RunResult, RunSpec, Setting};
use crate::setup::{fnv1a64, ExperimentFile};
use crate::spec::{Steps, COMMIT, VERSION};
use alsm::Rule;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Part `index` of `count` (0-based), as `--shard I/N` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// "I/N" with 0 <= I < N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("'{s}': expected I/N with 0 <= I < N, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index < count && count <= 100_000 {
            Ok(Shard { index, count })
        } else {
            Err(bad())
        }
    }

    /// This part's slice of a grid of `total` runs. The slices of 0..N are disjoint, in
    /// order, cover the grid, and differ in length by at most one.
    pub fn range(&self, total: usize) -> Range<usize> {
        total * self.index / self.count..total * (self.index + 1) / self.count
    }
}

/// What a part records of itself (shard.json).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// FNV-1a 64 of [`description`]: the same for every part of one sweep by one build.
    pub fingerprint: String,
    pub index: usize,
    pub count: usize,
    /// The part's slice of the grid, and the grid's size.
    pub first_run: usize,
    pub runs: usize,
    pub total_runs: usize,
    pub settings: Vec<Setting>,
    pub reps: usize,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    pub learn_steps: u32,
    pub test_steps: u32,
    pub rule: u32,
    /// The experiment file's name and text, if the sweep has one.
    pub experiment_path: Option<String>,
    pub experiment_text: Option<String>,
    pub version: String,
    pub commit: String,
}

/// The text the fingerprint hashes: every option of the sweep, the experiment file's
/// contents, and the build (a merge by another build could write other bytes).
pub fn description(spec: &SweepSpec) -> String {
    let settings: Vec<&str> = spec.settings.iter().map(|s| s.name()).collect();
    format!(
        "settings={} reps={} seed={} learn_steps={} test_steps={} rule={} experiment={} version={VERSION} commit={COMMIT}",
        settings.join(","),
        spec.reps,
        spec.seed,
        spec.steps.learn,
        spec.steps.test,
        spec.rule.0,
        spec.file.as_ref().map_or("none".to_string(), |f| f.hash()),
    )
}

impl ShardInfo {
    /// The record of part `shard` of `spec`.
    pub fn new(spec: &SweepSpec, shard: Shard) -> Self {
        let fingerprint = fnv1a64(description(spec).as_bytes());
        ShardInfo::of(spec, shard, grid(spec).len(), fingerprint)
    }

    /// The record of part `shard` of a run of `total` jobs over `spec`'s sweep (the sweep
    /// itself, or a factorial of it), named by `fingerprint`.
    pub fn of(spec: &SweepSpec, shard: Shard, total: usize, fingerprint: String) -> Self {
        let range = shard.range(total);
        ShardInfo {
            fingerprint,
            index: shard.index,
            count: shard.count,
            first_run: range.start,
            runs: range.len(),
            total_runs: total,
            settings: spec.settings.clone(),
            reps: spec.reps,
            seed: spec.seed,
            learn_steps: spec.steps.learn,
            test_steps: spec.steps.test,
            rule: spec.rule.0,
            experiment_path: spec.file.as_ref().map(|f| f.path.clone()),
            experiment_text: spec.file.as_ref().map(|f| f.text.clone()),
            version: VERSION.to_string(),
            commit: COMMIT.to_string(),
        }
    }

    /// The sweep this part belongs to.
    pub fn spec(&self) -> Result<SweepSpec, String> {
        let file = match (&self.experiment_path, &self.experiment_text) {
            (Some(path), Some(text)) => Some(ExperimentFile::parse(path, text)?),
            (None, None) => None,
            _ => return Err("shard.json names an experiment file without its text".into()),
        };
        Ok(SweepSpec {
            settings: self.settings.clone(),
            reps: self.reps,
            seed: self.seed,
            steps: Steps {
                learn: self.learn_steps,
                test: self.test_steps,
            },
            rule: Rule(self.rule),
            file,
        })
    }
}

/// The sweep of the parts `parts` (each its record and its runs, from the directory
/// named first) and all its runs in grid order, or why they cannot be merged.
pub fn merge(
    parts: Vec<(String, ShardInfo, Vec<RunResult>)>,
) -> Result<(SweepSpec, Vec<RunResult>), String> {
    let first = first_part(&parts)?;
    let spec = first.spec()?;
    let own = fnv1a64(description(&spec).as_bytes());
    let results = assemble(parts, &own, &grid(&spec))?;
    Ok((spec, results))
}

/// The first part's record, refused unless this build made it.
pub fn first_part<T>(parts: &[(String, ShardInfo, T)]) -> Result<&ShardInfo, String> {
    let (dir, first) = match parts.first() {
        Some((d, info, _)) => (d, info),
        None => return Err("no shard to merge".into()),
    };
    if first.version != VERSION || first.commit != COMMIT {
        return Err(format!(
            "{dir} was made by alsm-sim {} (commit {}), this is {VERSION} (commit {COMMIT}); merge with the build that ran the shards",
            first.version, first.commit
        ));
    }
    Ok(first)
}

/// The rows of `parts` in job order, checked: the first part's record matches `own`, the
/// fingerprint recomputed from it; every part has that fingerprint, and the parts cover
/// 0..N exactly once; each row is the run of `jobs` at its place.
pub fn assemble(
    parts: Vec<(String, ShardInfo, Vec<RunResult>)>,
    own: &str,
    jobs: &[RunSpec],
) -> Result<Vec<RunResult>, String> {
    let (first_dir, first) = match parts.first() {
        Some((d, info, _)) => (d.clone(), info.clone()),
        None => return Err("no shard to merge".into()),
    };
    if own != first.fingerprint {
        return Err(format!(
            "{first_dir}: its record does not match its own fingerprint"
        ));
    }
    let mut slots: Vec<Option<(String, Vec<RunResult>)>> = vec![None; first.count];
    for (dir, info, runs) in parts {
        if info.fingerprint != first.fingerprint || info.count != first.count {
            return Err(format!(
                "{dir} is part of another sweep (fingerprint {}, {} shards) than {first_dir} (fingerprint {}, {} shards)",
                info.fingerprint, info.count, first.fingerprint, first.count
            ));
        }
        if info.index >= info.count {
            return Err(format!(
                "{dir}: shard {} of {} does not exist",
                info.index, info.count
            ));
        }
        let expected = Shard {
            index: info.index,
            count: info.count,
        }
        .range(info.total_runs);
        if (info.first_run, info.runs) != (expected.start, expected.len())
            || runs.len() != info.runs
        {
            return Err(format!(
                "{dir}: shard {}/{} should hold runs {}..{}, it holds {} from {}",
                info.index,
                info.count,
                expected.start,
                expected.end,
                runs.len(),
                info.first_run
            ));
        }
        if let Some((other, _)) = &slots[info.index] {
            return Err(format!(
                "{dir} and {other} are both shard {}/{}: the parts overlap",
                info.index, info.count
            ));
        }
        slots[info.index] = Some((dir, runs));
    }
    let missing: Vec<String> = (0..first.count)
        .filter(|&i| slots[i].is_none())
        .map(|i| format!("{i}/{}", first.count))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "incomplete: shard(s) {} missing",
            missing.join(", ")
        ));
    }
    let results: Vec<RunResult> = slots.into_iter().flatten().flat_map(|(_, r)| r).collect();
    // Each row must be the run the grid has at its place (the files could have been edited
    // or mixed up by hand).
    if jobs.len() != results.len() {
        return Err(format!(
            "the shards hold {} runs, the sweep has {}",
            results.len(),
            jobs.len()
        ));
    }
    for (k, (job, r)) in jobs.iter().zip(&results).enumerate() {
        if (job.setting, job.lr, job.cl, job.rep, job.seed)
            != (r.setting, r.lr, r.cl, r.rep, r.seed)
        {
            return Err(format!(
                "run {k} of the merged shards is not the sweep's run {k}"
            ));
        }
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_grid_once() {
        for total in [0, 1, 5, 196, 588] {
            for count in 1..=7 {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(total);
                    assert_eq!(r.start, next);
                    assert!(r.len() <= total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn shard_names_parse() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        for bad in ["3/3", "0/0", "1", "a/2", "-1/2", "1/2/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
