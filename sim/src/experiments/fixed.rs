//! The fixed-point step against the f32 step on the arm-world task.
//!
//! A `FixedNetwork` (the integer model `alsm::FixedNetwork`, what the Cortex-M0 build runs)
//! shadows the f32 network of a run: an Observer feeds it every STO vector, target change,
//! reward and output reset of the run, in order, and judges its prediction at the end of
//! each test reach exactly as the protocol judges the f32 network's (strict argmax).
//! Both networks are built from the same configuration; the C library's reservoir is a
//! flash table for one seed, so the network seed is `alsm_ffi::ALSM_RESERVOIR_SEED`.
//!
//! One coupling: the AllNeg rewards of the first pause are applied when the f32 network's
//! outputs are all negative, so the shadow receives those the f32 network asked for. The
//! automatic end-of-reach rewards are resolved by each network from its own outputs.

use super::{setting_seeds, Experiment};
use crate::protocol::{
    run, strictly_predicts, Observer, Phase, RunSpec, Setting, Stage, TestReach,
};
use crate::spec::{Model, Steps};
use crate::world::Point;
use alsm::DefaultFixedNetwork as FixedNetwork;
use alsm::{HostNetwork, Reward};
use serde::Serialize;
/// Mirrors a run into a fixed-point network and scores its test reaches.
pub struct Shadow {
    pub net: FixedNetwork,
    pub reaches: u32,
    pub successes: u32,
    pub error: Option<alsm::Error>,
}

impl Shadow {
    fn note(&mut self, r: Result<(), alsm::Error>) {
        if let Err(e) = r {
            self.error.get_or_insert(e);
        }
    }
}

impl Observer for Shadow {
    fn step(&mut self, _: Phase, _: Stage, _: Point, sto: &[f32], _: &HostNetwork) {
        let r = self.net.step(sto);
        self.note(r);
    }

    fn target(&mut self, target: Option<usize>) {
        let r = self.net.set_target(target);
        self.note(r);
    }

    fn reward(&mut self, kind: Reward, object: Option<usize>, auto: bool, _: &HostNetwork) {
        let kind = match (auto, object) {
            (true, Some(i)) => self.net.auto_reward(i),
            _ => kind,
        };
        let r = self.net.reward(kind, object);
        self.note(r);
    }

    fn clear(&mut self, _: &HostNetwork) {
        self.net.clear_outputs();
    }

    fn test_reach(&mut self, reach: &TestReach, _: &HostNetwork) {
        let strict = strictly_predicts(self.net.outputs(), reach.object);
        self.reaches += 1;
        self.successes += u32::from(strict);
    }
}

/// Success of the f32 network and of its fixed-point shadow on one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pair {
    pub setting: Setting,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    pub f32_success: f64,
    pub fixed_success: f64,
    /// Test reaches the shadow judged, and the f32 run's count of them.
    pub fixed_reaches: u32,
    pub f32_reaches: u32,
}

/// Runs `spec` (with the C library's network seed) and its fixed-point shadow.
pub fn compare_one(spec: &RunSpec) -> Result<Pair, alsm::Error> {
    let spec = RunSpec {
        network_seed: Some(alsm_ffi::ALSM_RESERVOIR_SEED),
        ..*spec
    };
    let mut shadow = Shadow {
        net: FixedNetwork::new(&spec.config())?,
        reaches: 0,
        successes: 0,
        error: None,
    };
    let r = run(&spec, &mut shadow)?;
    if let Some(e) = shadow.error {
        return Err(e);
    }
    Ok(Pair {
        setting: spec.setting,
        seed: spec.seed,
        f32_success: r.success,
        fixed_success: f64::from(shadow.successes) / f64::from(shadow.reaches.max(1)),
        fixed_reaches: shadow.reaches,
        f32_reaches: r.test_reaches,
    })
}

/// `alsm-sim fixed`: one model, f32 and fixed point, on the streams of `alsm-sim run --seed
/// S` for every setting, then every seed.
pub struct FixedSpec {
    pub settings: Vec<Setting>,
    pub seeds: Vec<u64>,
    pub model: Model,
    pub steps: Steps,
}

impl Experiment for FixedSpec {
    type Job = RunSpec;
    type Row = Pair;

    fn jobs(&self) -> Vec<RunSpec> {
        setting_seeds(&self.settings, &self.seeds)
            .iter()
            .map(|at| at.spec(&self.model, self.steps))
            .collect()
    }

    fn run(&self, spec: &RunSpec) -> Result<Pair, alsm::Error> {
        compare_one(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shadow_sees_every_test_reach() {
        let p = compare_one(&RunSpec::short(Setting::A, 3, 20_000, 6_000)).unwrap();
        assert!(p.f32_reaches >= 2, "{p:?}");
        assert_eq!(p.fixed_reaches, p.f32_reaches);
        assert!((0.0..=1.0).contains(&p.fixed_success));
    }
}
