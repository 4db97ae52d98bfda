//! Honest baselines on the same task, the same reach streams and the same seeds as the aLSM.
//!
//! Every baseline sees one run of [`protocol::run`](crate::protocol::run) with the
//! paper-faithful network (rule = paper, R6 / L6), recorded by the
//! [`recorder`](crate::recorder): the world, the scenes, the robot's learning reaches and
//! the experimenter's test reaches are exactly those of `alsm-sim run --seed S --setting X`
//! ([`Coords::run_default`]). The reservoir's spikes do not depend on the readout, so the
//! charge traces are the same whatever the LR and CL.
//!
//! 1. **Ridge on the reservoir's charges** (`ridge_charge`): the upper bound of what this
//!    reservoir represents. Feature of a reach: the 150 activation charges at the reach's
//!    end minus those just before its first step ([`ChargeFeature::Delta`]: reach-local, so
//!    the unbounded history of the subtractive leak cancels), or the raw charges at the end
//!    ([`ChargeFeature::End`]); which one is chosen on validation seeds.
//! 2. **Echo-state network** (`esn`, [`models::esn`](crate::models::esn)): 150 leaky tanh
//!    units, ReservoirPy-style. It is driven by the same STO stream (one input per object,
//!    divided by the RMS of STO over the run's learning reaches), stepped once per 1 ms
//!    step, through rest, reach and return alike. Features: its state at the reach's end,
//!    its mean state over the reach, or both.
//! 3. **Chance** (`chance`, 1 / objects) and the **constant answer** (`majority`: always the
//!    object reached most often in learning, scored on the test reaches).
//!
//! The ridge readouts ([`models::ridge`](crate::models::ridge)) are fitted offline on the
//! learning reaches (one-hot targets, features standardised with the learning reaches' mean
//! and deviation, intercept unpenalised) and scored on the test reaches exactly as the aLSM
//! is: a success is a strict argmax on the reached object (a tie is no prediction). "At
//! half" takes the features at step `steps / 2` of the reach, the step at which the protocol
//! judges the aLSM's `success_at_half` (for the mean features, the mean over the first
//! half).
//!
//! Hyperparameters were chosen on validation seeds only (`alsm-sim baselines --tune`, the
//! [`Tuning`] experiment); the chosen values are the `CHOSEN_*` constants and
//! `results/BASELINES.md` lists the grid.

use super::{setting_seeds, Experiment};
use crate::metrics::Estimate;
use crate::models::esn::{Esn, EsnParams};
use crate::models::ridge::Readout;
use crate::protocol::{strictly_predicts, Phase, RunSpec, Setting};
use crate::recorder::{record, Reach, Recording, UNITS};
use crate::rng::stream_seed;
use crate::spec::{Coords, Model, Steps};
use serde::Serialize;

/// The ESN's weights come from a stream of the run seed of their own, so that they are
/// fixed per run and share nothing with the world's or the network's draws.
pub const STREAM_ESN: u64 = 3;
const _: () =
    assert!(STREAM_ESN != crate::rng::STREAM_NETWORK && STREAM_ESN != crate::rng::STREAM_WORLD);

/// The feature of the reservoir's charges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ChargeFeature {
    /// Charge at the reach's end (or half-way point) minus charge just before the reach.
    Delta,
    /// Raw charge at the reach's end (or half-way point).
    End,
}

/// The feature of the ESN's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum EsnFeature {
    /// State after the reach's last (or half-way) step.
    End,
    /// Mean state over the reach (or over its first half).
    Mean,
    /// Both, concatenated (300 values).
    Both,
}

/// Chosen on validation seeds 101-106 (results/BASELINES.md).
pub const CHOSEN_CHARGE_FEATURE: ChargeFeature = ChargeFeature::Delta;
pub const CHOSEN_CHARGE_LAMBDA: f64 = 1.0;
pub const CHOSEN_ESN: EsnParams = EsnParams {
    spectral_radius: 0.99,
    leak: 0.003,
    input_scaling: 0.3,
};
pub const CHOSEN_ESN_FEATURE: EsnFeature = EsnFeature::Mean;
pub const CHOSEN_ESN_LAMBDA: f64 = 0.1;

/// The validation grid (`--tune`).
pub const TUNE_LAMBDAS: [f64; 7] = [1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1000.0];
pub const TUNE_SPECTRAL_RADII: [f64; 3] = [0.5, 0.9, 0.99];
pub const TUNE_LEAKS: [f64; 3] = [0.003, 0.03, 0.3];
pub const TUNE_INPUT_SCALINGS: [f64; 3] = [0.3, 1.0, 3.0];

/// Success (end, half) of a readout fitted on the learning reaches' features and scored on
/// the test reaches'. `feat(reach, at_half)` gives a reach's features. A readout that cannot
/// be fitted (no learning reach) predicts nothing and scores 0.
fn fit_and_score(
    rec: &Recording,
    lambda: f64,
    feat: &dyn Fn(usize, bool) -> Vec<f64>,
) -> (f64, f64) {
    let learn = rec.indices_in(Phase::Learn);
    let test = rec.indices_in(Phase::Test);
    if test.is_empty() {
        return (0.0, 0.0);
    }
    let xs: Vec<Vec<f64>> = learn.iter().map(|&i| feat(i, false)).collect();
    let ys: Vec<usize> = learn.iter().map(|&i| rec.reaches[i].object).collect();
    let Some(model) = Readout::fit(&xs, &ys, rec.n_objects, lambda) else {
        return (0.0, 0.0);
    };
    let share = |half: bool| {
        test.iter()
            .filter(|&&i| strictly_predicts(&model.scores(&feat(i, half)), rec.reaches[i].object))
            .count() as f64
            / test.len() as f64
    };
    (share(false), share(true))
}

/// Features of the reservoir's charges for reach `r`.
pub fn charge_features(r: &Reach, f: ChargeFeature, at_half: bool) -> Vec<f64> {
    let at = if at_half {
        &r.charge_half
    } else {
        &r.charge_end
    };
    match f {
        ChargeFeature::Delta => at
            .iter()
            .zip(&r.charge_start)
            .map(|(&a, &s)| a as f64 - s as f64)
            .collect(),
        ChargeFeature::End => at.iter().map(|&a| a as f64).collect(),
    }
}

/// Ridge on the charges: (success, success at half).
pub fn ridge_charge(rec: &Recording, f: ChargeFeature, lambda: f64) -> (f64, f64) {
    fit_and_score(rec, lambda, &|i, half| {
        charge_features(&rec.reaches[i], f, half)
    })
}

/// The ESN's per-reach features: state after the last and the half-way step, and mean state
/// over the reach and over its first half.
#[derive(Clone, Debug, PartialEq)]
pub struct EsnReach {
    pub end: Vec<f64>,
    pub half: Vec<f64>,
    pub mean: Vec<f64>,
    pub mean_half: Vec<f64>,
}

impl EsnReach {
    fn features(&self, f: EsnFeature, at_half: bool) -> Vec<f64> {
        let (e, m) = if at_half {
            (&self.half, &self.mean_half)
        } else {
            (&self.end, &self.mean)
        };
        match f {
            EsnFeature::End => e.clone(),
            EsnFeature::Mean => m.clone(),
            EsnFeature::Both => e.iter().chain(m).copied().collect(),
        }
    }
}

/// The factor that gives the STO unit RMS over the learning reaches (1 if it is all zero).
pub fn sto_scale(rec: &Recording) -> f64 {
    let n = rec.n_objects;
    let (mut sum, mut count) = (0.0f64, 0usize);
    for r in rec.reaches_in(Phase::Learn) {
        for v in &rec.sto[r.start * n..(r.start + r.steps) * n] {
            sum += (*v as f64).powi(2);
            count += 1;
        }
    }
    let rms = if count > 0 {
        (sum / count as f64).sqrt()
    } else {
        0.0
    };
    if rms > 0.0 {
        1.0 / rms
    } else {
        1.0
    }
}

/// Drives an ESN through the whole STO stream of `rec` and collects its features per reach.
pub fn esn_reaches(rec: &Recording, p: &EsnParams, seed: u64) -> Vec<EsnReach> {
    let n = rec.n_objects;
    let scale = sto_scale(rec);
    let mut esn = Esn::new(p, UNITS, n, seed);
    let mut out = Vec::with_capacity(rec.reaches.len());
    let mut u = vec![0.0; n];
    let mut next = 0usize;
    let mut sum = vec![0.0; UNITS];
    let mut cur = EsnReach {
        end: Vec::new(),
        half: Vec::new(),
        mean: Vec::new(),
        mean_half: Vec::new(),
    };
    for t in 0..rec.steps() {
        if next >= rec.reaches.len() {
            break;
        }
        for (k, uk) in u.iter_mut().enumerate() {
            *uk = rec.sto[t * n + k] as f64 * scale;
        }
        esn.step(&u);
        let r = &rec.reaches[next];
        if t < r.start {
            continue;
        }
        let k = t - r.start;
        if k == 0 {
            sum.fill(0.0);
        }
        for (s, x) in sum.iter_mut().zip(esn.state()) {
            *s += x;
        }
        if k == r.half_index() {
            cur.half = esn.state().to_vec();
            cur.mean_half = sum.iter().map(|s| s / (k + 1) as f64).collect();
        }
        if k + 1 == r.steps {
            cur.end = esn.state().to_vec();
            cur.mean = sum.iter().map(|s| s / r.steps as f64).collect();
            out.push(std::mem::replace(
                &mut cur,
                EsnReach {
                    end: Vec::new(),
                    half: Vec::new(),
                    mean: Vec::new(),
                    mean_half: Vec::new(),
                },
            ));
            next += 1;
        }
    }
    out
}

/// The ESN's seed for a run.
pub fn esn_seed(spec: &RunSpec) -> u64 {
    stream_seed(spec.seed, STREAM_ESN)
}

/// ESN + ridge: (success, success at half), given the ESN's per-reach features.
pub fn esn_score(rec: &Recording, feats: &[EsnReach], f: EsnFeature, lambda: f64) -> (f64, f64) {
    if feats.len() != rec.reaches.len() {
        return (0.0, 0.0);
    }
    fit_and_score(rec, lambda, &|i, half| feats[i].features(f, half))
}

/// The constant answer: the object reached most often in learning (lowest index on a tie),
/// scored on the test reaches.
pub fn majority(rec: &Recording) -> f64 {
    let mut counts = vec![0usize; rec.n_objects];
    for r in rec.reaches_in(Phase::Learn) {
        counts[r.object] += 1;
    }
    let best = (0..rec.n_objects)
        .max_by_key(|&k| (counts[k], std::cmp::Reverse(k)))
        .unwrap_or(0);
    let test: Vec<&Reach> = rec.reaches_in(Phase::Test).collect();
    if test.is_empty() {
        return 0.0;
    }
    test.iter().filter(|r| r.object == best).count() as f64 / test.len() as f64
}

/// One row of baselines.csv.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    pub setting: Setting,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    pub baseline: String,
    pub success: f64,
    pub success_at_half: f64,
    /// The test reaches scored, and what made the row (as in runs.csv).
    pub test_reaches: u32,
    pub learn_steps: u32,
    pub test_steps: u32,
    pub version: &'static str,
    pub commit: &'static str,
}

/// Baseline `name`'s mean percentage of `f` (a share of the test reaches) over the seeds of
/// setting `s`, as `compare::estimate` gives the aLSM's: a bootstrap over seeds, held to the
/// pooled reaches' Wilson interval.
pub fn estimate(scores: &[Score], name: &str, s: Setting, f: impl Fn(&Score) -> f64) -> Estimate {
    Estimate::of_rates(
        scores
            .iter()
            .filter(|x| x.setting == s && x.baseline == name)
            .map(|x| (f(x), x.test_reaches)),
    )
}

/// The baselines in table order.
pub const BASELINES: [&str; 5] = ["alsm_paper", "ridge_charge", "esn", "majority", "chance"];

/// The run every baseline of (setting, seed) sees: the paper-faithful aLSM on the streams
/// of `alsm-sim run --seed seed --setting setting`, recorded.
pub fn recorded(c: &Coords, steps: Steps) -> Result<(RunSpec, Recording), alsm::Error> {
    let spec = c.spec(&Model::PAPER, steps);
    let rec = record(&spec)?;
    Ok((spec, rec))
}

/// Every baseline, with the chosen hyperparameters, on the run of `c` (see [`recorded`]);
/// `alsm_paper` is the paper-faithful aLSM itself (R6 / L6).
pub fn evaluate(c: &Coords, steps: Steps) -> Result<Vec<Score>, alsm::Error> {
    let (spec, rec) = recorded(c, steps)?;
    let row = |baseline: &str, (success, success_at_half): (f64, f64)| Score {
        setting: c.setting,
        seed: c.seed,
        baseline: baseline.to_string(),
        success,
        success_at_half,
        test_reaches: rec.alsm.test_reaches,
        learn_steps: spec.learn_steps,
        test_steps: spec.test_steps,
        version: crate::spec::VERSION,
        commit: crate::spec::COMMIT,
    };
    let feats = esn_reaches(&rec, &CHOSEN_ESN, esn_seed(&spec));
    let chance = 1.0 / rec.n_objects as f64;
    let maj = majority(&rec);
    Ok(vec![
        row("alsm_paper", (rec.alsm.success, rec.alsm.success_at_half)),
        row(
            "ridge_charge",
            ridge_charge(&rec, CHOSEN_CHARGE_FEATURE, CHOSEN_CHARGE_LAMBDA),
        ),
        row(
            "esn",
            esn_score(&rec, &feats, CHOSEN_ESN_FEATURE, CHOSEN_ESN_LAMBDA),
        ),
        row("majority", (maj, maj)),
        // Chance is 1 / objects, not measured on the reaches: no trial, no interval.
        Score {
            test_reaches: 0,
            ..row("chance", (chance, chance))
        },
    ])
}

/// One point of the validation grid on one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuneRow {
    pub setting: Setting,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    pub baseline: String,
    pub params: String,
    pub success: f64,
    pub success_at_half: f64,
}

/// Every point of the validation grid on one run.
pub fn tune_one(c: &Coords, steps: Steps) -> Result<Vec<TuneRow>, alsm::Error> {
    let (spec, rec) = recorded(c, steps)?;
    let mut rows = Vec::new();
    let mut push = |baseline: &str, params: String, (s, h): (f64, f64)| {
        rows.push(TuneRow {
            setting: c.setting,
            seed: c.seed,
            baseline: baseline.to_string(),
            params,
            success: s,
            success_at_half: h,
        })
    };
    for f in [ChargeFeature::Delta, ChargeFeature::End] {
        for &l in &TUNE_LAMBDAS {
            push(
                "ridge_charge",
                format!("feature={f:?} lambda={l}"),
                ridge_charge(&rec, f, l),
            );
        }
    }
    for &sr in &TUNE_SPECTRAL_RADII {
        for &leak in &TUNE_LEAKS {
            for &is in &TUNE_INPUT_SCALINGS {
                let p = EsnParams {
                    spectral_radius: sr,
                    leak,
                    input_scaling: is,
                };
                let feats = esn_reaches(&rec, &p, esn_seed(&spec));
                for f in [EsnFeature::End, EsnFeature::Mean, EsnFeature::Both] {
                    for &l in &TUNE_LAMBDAS {
                        push(
                            "esn",
                            format!("sr={sr} leak={leak} input={is} feature={f:?} lambda={l}"),
                            esn_score(&rec, &feats, f, l),
                        );
                    }
                }
            }
        }
    }
    Ok(rows)
}

/// Per baseline and grid point, the mean success over all the runs given (every setting
/// and seed alike: one configuration for all settings), best first within each baseline.
pub fn tune_summary(rows: &[TuneRow]) -> Vec<(String, String, f64, f64)> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.baseline.clone(), r.params.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut out: Vec<(String, String, f64, f64)> = keys
        .into_iter()
        .map(|(b, p)| {
            let sel: Vec<&TuneRow> = rows
                .iter()
                .filter(|r| r.baseline == b && r.params == p)
                .collect();
            let m = sel.iter().map(|r| r.success).sum::<f64>() / sel.len() as f64;
            let h = sel.iter().map(|r| r.success_at_half).sum::<f64>() / sel.len() as f64;
            (b, p, m, h)
        })
        .collect();
    // Stable: among equals the grid order (smaller lambda, first listed) stays first.
    out.sort_by(|a, b| a.0.cmp(&b.0).then(b.2.total_cmp(&a.2)));
    out
}

/// `alsm-sim baselines`: every baseline on every (setting, seed), in that order.
pub struct Baselines {
    pub settings: Vec<Setting>,
    /// The `--seed` values of `alsm-sim run` whose streams the baselines see.
    pub seeds: Vec<u64>,
    pub steps: Steps,
}

impl Experiment for Baselines {
    type Job = Coords;
    type Row = Vec<Score>;

    fn jobs(&self) -> Vec<Coords> {
        setting_seeds(&self.settings, &self.seeds)
    }

    fn run(&self, c: &Coords) -> Result<Vec<Score>, alsm::Error> {
        evaluate(c, self.steps)
    }
}

/// `alsm-sim baselines --tune`: the whole validation grid on the runs of [`Baselines`].
pub struct Tuning(pub Baselines);

impl Experiment for Tuning {
    type Job = Coords;
    type Row = Vec<TuneRow>;

    fn jobs(&self) -> Vec<Coords> {
        self.0.jobs()
    }

    fn run(&self, c: &Coords) -> Result<Vec<TuneRow>, alsm::Error> {
        tune_one(c, self.0.steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::secs_to_steps;

    #[test]
    fn short_run_end_to_end() {
        // 20 s + 5 s gave ridge_charge 50% = chance (1 of 2 test reaches, from about 10
        // learning reaches for 150 features), so the check uses 40 s + 10 s, fixed before
        // it was run once.
        let (learn, test) = (secs_to_steps(40.0), secs_to_steps(10.0));
        let c = Coords::run_default(201, Setting::A);
        let steps = Steps { learn, test };
        let scores = evaluate(&c, steps).unwrap();
        for s in &scores {
            assert!((0.0..=1.0).contains(&s.success), "{s:?}");
            assert!((0.0..=1.0).contains(&s.success_at_half), "{s:?}");
        }
        let get = |b: &str| scores.iter().find(|s| s.baseline == b).unwrap().success;
        assert_eq!(get("chance"), 0.5);
        // Observed: ridge_charge 100% of 5 test reaches (80% at half), chance 50%.
        assert!(get("ridge_charge") > get("chance"), "{scores:?}");
        // The recording matches the aLSM run of the same spec.
        let (_, rec) = recorded(&c, steps).unwrap();
        assert_eq!(rec.steps(), (learn + test) as usize);
        let tests: Vec<&Reach> = rec.reaches_in(Phase::Test).collect();
        assert_eq!(tests.len() as u32, rec.alsm.test_reaches);
        let learns = rec.reaches_in(Phase::Learn).count();
        assert_eq!(learns as u32, rec.alsm.learn_reaches);
        let test_objects: Vec<usize> = tests.iter().map(|r| r.object).collect();
        let alsm_objects: Vec<usize> = rec.alsm.reaches.iter().map(|r| r.object).collect();
        assert_eq!(test_objects, alsm_objects);
        assert!(tests
            .iter()
            .zip(&rec.alsm.reaches)
            .all(|(a, b)| a.steps as u32 == b.steps));
    }
}
