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
use crate::protocol::{run, NoObserver, RunResult, Setting};
use crate::spec::{Coords, Model, Steps};
use alsm::rule::bits;
use alsm::Rule;
use serde::Serialize;

/// A named configuration of the network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contender {
    pub name: &'static str,
    pub model: Model,
}

/// The improved profile itself.
pub const IMPROVED: Contender = Contender {
    name: "improved",
    model: Model::IMPROVED,
};

const fn without(name: &'static str, bit: u32) -> Contender {
    Contender {
        name,
        model: Model {
            rule: Rule(Rule::IMPROVED.0 & !bit),
            ..Model::IMPROVED
        },
    }
}

/// Everything `compare` runs, in report order.
pub const CONTENDERS: [Contender; 7] = [
    Contender {
        name: "faithful R6/L6",
        model: Model::PAPER,
    },
    Contender {
        name: "faithful R0/L6",
        model: Model {
            rule: Rule::PAPER,
            ..Model::IMPROVED
        },
    },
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
        CONTENDERS
            .iter()
            .flat_map(|&c| on.iter().map(move |&at| (c, at)))
            .collect()
    }

    fn run(&self, (c, at): &(Contender, Coords)) -> Result<Row, alsm::Error> {
        let result = run(&at.spec(&c.model, self.steps), &mut NoObserver)?;
        Ok(Row {
            contender: c.name,
            setting: at.setting,
            seed: at.seed,
            result,
        })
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
        let spec = CompareSpec {
            settings: vec![Setting::B],
            seeds: vec![201],
            steps: Steps {
                learn: 1000,
                test: 1000,
            },
        };
        let jobs = spec.jobs();
        assert_eq!(jobs.len(), CONTENDERS.len());
        let a = jobs[0].1.spec(&jobs[0].0.model, spec.steps);
        let b = jobs[2].1.spec(&IMPROVED.model, spec.steps);
        assert_eq!(a.seed, b.seed);
        assert_ne!((a.lr, a.rule), (b.lr, b.rule));
    }
}
