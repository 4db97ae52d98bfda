//! The experiments, each wired the same way: it lists its jobs in report order, runs one
//! job from that job alone, and [`execute`] runs the jobs on the one [`Runner`]. Their runs
//! come from [`crate::spec`]; what they write is in [`crate::report`].
//!
//! - [`sweep`]: the paper's 7 LR x 7 CL x settings x repetitions grid (Fig. 9 and 10).
//! - [`compare`]: beyond the paper, the `improved` profile and its ablation against the
//!   paper-faithful rule.
//! - [`baselines`]: ridge on the reservoir's charges, an echo-state network and chance.
//! - [`fixed`]: the fixed-point step shadowing the f32 step.
//! - [`shard`]: a sweep cut into parts that run apart, and merged back.
//! - [`sensitivity`]: the sweep under every combination of some open choices' levels.
//!
//! The last three run on the streams of `alsm-sim run --seed S` ([`setting_seeds`]), so
//! their figures for one seed are about the same reaches.

pub mod baselines;
pub mod compare;
pub mod fixed;
pub mod select;
pub mod sensitivity;
pub mod shard;
pub mod sweep;

use crate::protocol::Setting;
use crate::runner::Runner;
use crate::spec::Coords;

/// An experiment: independent jobs whose results are its rows.
pub trait Experiment: Sync {
    type Job: Sync;
    type Row: Send;

    /// Every job, in the order of the report.
    fn jobs(&self) -> Vec<Self::Job>;

    /// One job. It must depend on `job` alone (no shared state, no draw from a common
    /// generator), which is what makes the rows the same for any thread count.
    fn run(&self, job: &Self::Job) -> Result<Self::Row, alsm::Error>;
}

/// Runs every job of `e` on `runner`; the rows in the order of the jobs.
pub fn execute<E: Experiment>(e: &E, runner: &Runner) -> Result<Vec<E::Row>, String> {
    runner.map(&e.jobs(), |job| e.run(job))
}

/// The coordinates of `alsm-sim run --seed S --setting X` for every setting, then every
/// seed.
pub fn setting_seeds(settings: &[Setting], seeds: &[u64]) -> Vec<Coords> {
    settings
        .iter()
        .flat_map(|&s| seeds.iter().map(move |&seed| Coords::run_default(seed, s)))
        .collect()
}
