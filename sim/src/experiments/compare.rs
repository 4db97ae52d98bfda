//! Beyond the paper: the `improved` profile against the paper-faithful rule, one option
//! removed at a time (the ablation), on the same reach streams and seeds.
//!
//! Every contender of one (setting, seed) runs on the same coordinates
//! ([`Coords::run_default`]: the cell `alsm-sim run --seed S` uses by default, R6/L6, rep 0,
//! as `alsm-sim baselines` does), so the world, the scenes, the robot's reaches and the
//! experimenter's test reaches are identical; only the network's LR, CL and rule options
//! differ.
//!
//! The profile was chosen on validation seeds 101-106 (`results/DIAGNOSIS.md`); the
//! report is meant for fresh seeds that took no part in the choice.

use super::{setting_seeds, Experiment};
use crate::metrics::Estimate;
use crate::protocol::{run_any, RunResult, RunSpec, Setting};
use crate::spec::{Coords, Model, Steps};
use alsm::rule::bits;
use alsm::Rule;
use serde::Serialize;

/// A named configuration of the network: its model, and how long and how large it learns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contender {
    pub name: &'static str,
    pub model: Model,
    /// Learning time, as a multiple of the run's (1: the protocol's).
    pub learning: u32,
    /// Reservoir neurons (150: the paper's; `setup::SIZES` are compiled in).
    pub neurons: usize,
}

impl Contender {
    /// `model` with the protocol's learning time and the paper's 150 neurons.
    pub const fn of(name: &'static str, model: Model) -> Contender {
        Contender {
            name,
            model,
            learning: 1,
            neurons: 150,
        }
    }

    /// The run of this contender at `at`: the model on the coordinates' reach streams, its
    /// learning `learning` times as long, on its reservoir size.
    pub fn spec(&self, at: &Coords, steps: Steps) -> RunSpec {
        let steps = Steps {
            learn: steps.learn.saturating_mul(self.learning),
            test: steps.test,
        };
        let mut spec = at.spec(&self.model, steps);
        spec.setup.network.neurons = self.neurons;
        spec
    }
}

/// The improved profile itself.
pub const IMPROVED: Contender = Contender::of("improved", Model::IMPROVED);

/// The improved profile with the rule options `rule` instead of its own.
pub const fn improved_with(name: &'static str, rule: u32) -> Contender {
    Contender::of(
        name,
        Model {
            rule: Rule(rule),
            ..Model::IMPROVED
        },
    )
}

const fn without(name: &'static str, bit: u32) -> Contender {
    improved_with(name, Rule::IMPROVED.0 & !bit)
}

/// Everything `compare` runs, in report order.
pub const CONTENDERS: [Contender; 7] = [
    Contender::of("faithful R6/L6", Model::PAPER),
    improved_with("faithful R0/L6", Rule::PAPER.0),
    IMPROVED,
    without("improved - decay leak", bits::DECAY_LEAK),
    without("improved - charge reset", bits::RESET_CHARGE),
    without("improved - centred readout", bits::CENTRED_READOUT),
    without("improved - leaky output", bits::LEAKY_OUTPUT),
];

/// One contender's run.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub contender: &'static str,
    pub setting: Setting,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    pub result: RunResult,
}

/// What to compare on.
pub struct CompareSpec {
    /// Who runs, in report order: [`CONTENDERS`] for `compare`, candidates for `select`.
    pub contenders: Vec<Contender>,
    pub settings: Vec<Setting>,
    /// The `--seed` values of `alsm-sim run` whose streams every contender learns on.
    pub seeds: Vec<u64>,
    pub steps: Steps,
}

impl Experiment for CompareSpec {
    type Job = (Contender, Coords);
    type Row = Row;

    /// Every contender, then every setting, then every seed.
    fn jobs(&self) -> Vec<(Contender, Coords)> {
        let on = setting_seeds(&self.settings, &self.seeds);
        self.contenders
            .iter()
            .flat_map(|&c| on.iter().map(move |&at| (c, at)))
            .collect()
    }

    fn run(&self, (c, at): &(Contender, Coords)) -> Result<Row, alsm::Error> {
        let result = run_any(&c.spec(at, self.steps))?;
        Ok(Row {
            contender: c.name,
            setting: at.setting,
            seed: at.seed,
            result,
        })
    }
}

#[cfg(test)]
impl CompareSpec {
    /// `contenders` on one setting and seed, learning 1 s and testing 1 s.
    pub(crate) fn short(contenders: &[Contender], setting: Setting, seed: u64) -> CompareSpec {
        CompareSpec {
            contenders: contenders.to_vec(),
            settings: vec![setting],
            seeds: vec![seed],
            steps: Steps {
                learn: 1000,
                test: 1000,
            },
        }
    }
}

/// Contender `name`'s mean percentage of `f` (a share of the test reaches) over the seeds
/// of setting `s`: a bootstrap over seeds, held to the pooled reaches' Wilson interval.
pub fn estimate(rows: &[Row], name: &str, s: Setting, f: impl Fn(&RunResult) -> f64) -> Estimate {
    Estimate::of_rates(
        rows.iter()
            .filter(|r| r.contender == name && r.setting == s)
            .map(|r| (f(&r.result), r.result.test_reaches)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use alsm::{ClSetting, LrSetting};

    #[test]
    fn ablations_remove_exactly_one_option() {
        let improved = Rule::IMPROVED.0;
        for c in &CONTENDERS[3..] {
            assert_eq!((improved & !c.model.rule.0).count_ones(), 1, "{}", c.name);
            assert_eq!(c.model.rule.0 & !improved, 0);
            assert_eq!((c.model.lr, c.model.cl), (LrSetting::R0, ClSetting::L6));
        }
    }

    #[test]
    fn contenders_share_the_reach_streams() {
        let spec = CompareSpec::short(&CONTENDERS, Setting::B, 201);
        let jobs = spec.jobs();
        assert_eq!(jobs.len(), CONTENDERS.len());
        let a = jobs[0].0.spec(&jobs[0].1, spec.steps);
        let b = IMPROVED.spec(&jobs[2].1, spec.steps);
        assert_eq!(a.seed, b.seed);
        assert_ne!((a.lr, a.rule), (b.lr, b.rule));
    }
}
