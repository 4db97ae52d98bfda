//! Honest baselines on the same task, the same reach streams and the same seeds as the aLSM
//! (issue 7, item 4).
//!
//! Every baseline sees one run of [`protocol::run`](crate::protocol::run) with the
//! paper-faithful network (rule = paper, R6 / L6), recorded by an [`Observer`]: the world,
//! the scenes, the robot's learning reaches and the experimenter's test reaches are exactly
//! those of `alsm-sim run --seed S --setting X` (see [`spec_for`]). The reservoir's spikes do
//! not depend on the readout, so the charge traces are the same whatever the LR and CL.
//!
//! 1. **Ridge on the reservoir's charges** (`ridge_charge`): the upper bound of what this
//!    reservoir represents. Feature of a reach: the 150 activation charges at the reach's
//!    end minus those just before its first step ([`ChargeFeature::Delta`]: reach-local, so
//!    the unbounded history of the subtractive leak cancels), or the raw charges at the end
//!    ([`ChargeFeature::End`]); which one is chosen on validation seeds.
//! 2. **Echo-state network** (`esn`): 150 leaky tanh units, a sparse random recurrent
//!    matrix scaled to a spectral radius below 1, dense uniform input weights, a small
//!    bias; ReservoirPy-style. It is driven by the same STO stream (one input per object,
//!    divided by the RMS of STO over the run's learning reaches), stepped once per 1 ms
//!    step, through rest, reach and return alike. Features: its state at the reach's end,
//!    its mean state over the reach, or both.
//! 3. **Chance** (`chance`, 1 / objects) and the **constant answer** (`majority`: always the
//!    object reached most often in learning, scored on the test reaches).
//!
//! The ridge readouts are fitted offline on the learning reaches (one-hot targets, features
//! standardised with the learning reaches' mean and deviation, intercept unpenalised) and
//! scored on the test reaches exactly as the aLSM is: a success is a strict argmax on the
//! reached object (a tie is no prediction). "At half" takes the features at step
//! `steps / 2` of the reach, the step at which the protocol judges the aLSM's
//! `success_at_half` (for the mean features, the mean over the first half).
//!
//! Hyperparameters were chosen on validation seeds only (`alsm-sim baselines --tune`); the
//! chosen values are the `CHOSEN_*` constants and `results/BASELINES.md` lists the grid.

use crate::metrics::Estimate;
use crate::protocol::{run, Observer, Phase, RunResult, RunSpec, Setting, Stage, TestReach};
use crate::rng::{run_seed, stream_seed, SimRng};
use alsm::{ClSetting, HostNetwork, LrSetting, Reward};
use nalgebra::DMatrix;
use serde::Serialize;

/// Neurons of the HostNetwork, and units of the ESN (the same size).
pub const UNITS: usize = 150;

/// The ESN's weights come from a stream of the run seed of their own, so that they are
/// fixed per run and share nothing with the world's or the network's draws.
pub const STREAM_ESN: u64 = 3;
const _: () =
    assert!(STREAM_ESN != crate::rng::STREAM_NETWORK && STREAM_ESN != crate::rng::STREAM_WORLD);

/// ReservoirPy's default recurrent connectivity.
pub const ESN_CONNECTIVITY: f64 = 0.1;
/// Chosen (not tuned): bias weights uniform in [-0.1, 0.1], small so that the units start
/// near the linear range of tanh.
pub const ESN_BIAS_SCALING: f64 = 0.1;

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

/// The ESN's hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsnParams {
    pub spectral_radius: f64,
    /// Leak rate per 1 ms step: x <- (1 - a) x + a tanh(W x + W_in u + b).
    pub leak: f64,
    /// Scale of the input weights (the inputs have unit RMS over the learning reaches).
    pub input_scaling: f64,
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

/// The RunSpec of `alsm-sim run --setting X --seed S` with its defaults (R6, L6, rep 0):
/// the same derivation as main.rs's `One::spec`, so the streams match the aLSM's.
pub fn spec_for(setting: Setting, seed: u64, learn_steps: u32, test_steps: u32) -> RunSpec {
    let (lr, cl, rep) = (LrSetting::R6, ClSetting::L6, 0usize);
    let seed = run_seed(
        seed,
        setting.index(),
        lr.index() as usize,
        cl.index() as usize,
        rep,
    );
    RunSpec {
        learn_steps,
        test_steps,
        ..RunSpec::paper(setting, lr, cl, rep, seed)
    }
}

// ---------------------------------------------------------------- recording

/// One reach, as the baselines see it.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    pub phase: Phase,
    pub object: usize,
    /// Index in the STO stream of the reach's first step.
    pub start: usize,
    pub steps: usize,
    /// Charges just before the reach's first step, after its step `steps / 2`, and after
    /// its last step.
    pub charge_start: Vec<f32>,
    pub charge_half: Vec<f32>,
    pub charge_end: Vec<f32>,
}

impl Reach {
    /// Step (0-based, within the reach) at which "half" is judged: the protocol's
    /// `k == steps / 2` with k counted from 1.
    pub fn half_index(&self) -> usize {
        (self.steps / 2).max(1) - 1
    }
}

/// One run, recorded.
#[derive(Clone, Debug)]
pub struct Recording {
    pub setting: Setting,
    pub n_objects: usize,
    /// The STO fed to the network, step-major, `n_objects` values per 1 ms step.
    pub sto: Vec<f32>,
    pub reaches: Vec<Reach>,
    /// What the paper-faithful aLSM scored on this run.
    pub alsm: RunResult,
}

impl Recording {
    pub fn steps(&self) -> usize {
        self.sto.len() / self.n_objects.max(1)
    }
}

struct Open {
    start: usize,
    charge_start: Vec<f32>,
    /// Charges after each step of the reach, step-major.
    trace: Vec<f32>,
}

struct Recorder {
    n: usize,
    sto: Vec<f32>,
    steps: usize,
    last_charge: Vec<f32>,
    open: Option<Open>,
    reaches: Vec<Reach>,
}

impl Recorder {
    fn close(&mut self, phase: Phase, object: usize) {
        let Some(o) = self.open.take() else {
            return;
        };
        let steps = o.trace.len() / UNITS;
        if steps == 0 {
            return;
        }
        let at = |k: usize| o.trace[k * UNITS..(k + 1) * UNITS].to_vec();
        let mut r = Reach {
            phase,
            object,
            start: o.start,
            steps,
            charge_start: o.charge_start,
            charge_half: Vec::new(),
            charge_end: at(steps - 1),
        };
        r.charge_half = at(r.half_index());
        self.reaches.push(r);
    }
}

impl Observer for Recorder {
    fn step(
        &mut self,
        _phase: Phase,
        stage: Stage,
        _hand: crate::world::Point,
        sto: &[f32],
        net: &HostNetwork,
    ) {
        self.sto.extend_from_slice(&sto[..self.n]);
        let charges = net.charges();
        if stage == Stage::Reach {
            let open = self.open.get_or_insert_with(|| Open {
                start: self.steps,
                charge_start: self.last_charge.clone(),
                trace: Vec::with_capacity(1200 * UNITS),
            });
            open.trace.extend_from_slice(charges);
        } else {
            // Every reach is closed by its reward (learning) or its judgement (testing)
            // before the next step; a reach still open here was cut short.
            self.open = None;
        }
        self.last_charge.copy_from_slice(charges);
        self.steps += 1;
    }

    fn reward(&mut self, _kind: Reward, object: Option<usize>, auto: bool, _net: &HostNetwork) {
        if let (true, Some(o)) = (auto, object) {
            self.close(Phase::Learn, o);
        }
    }

    fn test_reach(&mut self, reach: &TestReach, _net: &HostNetwork) {
        self.close(Phase::Test, reach.object);
    }
}

/// Runs the paper-faithful aLSM on `spec` and records what the baselines need.
pub fn record(spec: &RunSpec) -> Result<Recording, alsm::Error> {
    let n = spec.setting.n_objects();
    let mut rec = Recorder {
        n,
        sto: Vec::with_capacity((spec.learn_steps + spec.test_steps) as usize * n),
        steps: 0,
        last_charge: vec![0.0; UNITS],
        open: None,
        reaches: Vec::new(),
    };
    let alsm = run(spec, &mut rec)?;
    Ok(Recording {
        setting: spec.setting,
        n_objects: n,
        sto: rec.sto,
        reaches: rec.reaches,
        alsm,
    })
}

// ---------------------------------------------------------------- ridge

/// Ridge regression with an unpenalised intercept: minimises
/// |Y - X W - 1 b^T|^2 + lambda |W|^2 by centring X and Y and solving
/// (Xc^T Xc + lambda I) W = Xc^T Yc; then b = mean(Y) - W^T mean(X).
/// Returns (W, b), or None if the system cannot be solved.
pub fn ridge_fit(
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    lambda: f64,
) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let (n, d) = x.shape();
    if n == 0 || y.nrows() != n {
        return None;
    }
    let mx: Vec<f64> = (0..d).map(|j| x.column(j).mean()).collect();
    let my: Vec<f64> = (0..y.ncols()).map(|k| y.column(k).mean()).collect();
    let xc = DMatrix::from_fn(n, d, |i, j| x[(i, j)] - mx[j]);
    let yc = DMatrix::from_fn(n, y.ncols(), |i, k| y[(i, k)] - my[k]);
    let a = xc.transpose() * &xc + DMatrix::identity(d, d) * lambda;
    let rhs = xc.transpose() * &yc;
    let w = match a.clone().cholesky() {
        Some(c) => c.solve(&rhs),
        None => a.lu().solve(&rhs)?,
    };
    let b = (0..y.ncols())
        .map(|k| my[k] - (0..d).map(|j| w[(j, k)] * mx[j]).sum::<f64>())
        .collect();
    Some((w, b))
}

/// A linear classifier: standardise, then ridge on one-hot targets.
#[derive(Clone, Debug)]
pub struct Readout {
    mean: Vec<f64>,
    /// 1 / deviation, or 0 for a feature constant over the learning reaches.
    inv_std: Vec<f64>,
    w: DMatrix<f64>,
    b: Vec<f64>,
}

impl Readout {
    /// Fits on rows `xs` with labels in 0..classes; None without samples.
    pub fn fit(xs: &[Vec<f64>], labels: &[usize], classes: usize, lambda: f64) -> Option<Self> {
        let n = xs.len();
        let d = xs.first()?.len();
        if labels.len() != n || xs.iter().any(|r| r.len() != d) {
            return None;
        }
        let mut mean = vec![0.0; d];
        for r in xs {
            for (m, v) in mean.iter_mut().zip(r) {
                *m += v / n as f64;
            }
        }
        let inv_std: Vec<f64> = (0..d)
            .map(|j| {
                let var = xs.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / n as f64;
                if var > 1e-18 {
                    1.0 / var.sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        let x = DMatrix::from_fn(n, d, |i, j| (xs[i][j] - mean[j]) * inv_std[j]);
        let y = DMatrix::from_fn(n, classes, |i, k| if labels[i] == k { 1.0 } else { 0.0 });
        let (w, b) = ridge_fit(&x, &y, lambda)?;
        Some(Readout {
            mean,
            inv_std,
            w,
            b,
        })
    }

    /// One score per class.
    pub fn scores(&self, x: &[f64]) -> Vec<f64> {
        (0..self.b.len())
            .map(|k| {
                self.b[k]
                    + x.iter()
                        .enumerate()
                        .map(|(j, v)| (v - self.mean[j]) * self.inv_std[j] * self.w[(j, k)])
                        .sum::<f64>()
            })
            .collect()
    }
}

/// Whether `object` holds the strict maximum of `scores` (a tie is no prediction), as the
/// protocol judges the aLSM.
pub fn strict_argmax_is(scores: &[f64], object: usize) -> bool {
    match scores.get(object) {
        Some(&s) => scores
            .iter()
            .enumerate()
            .all(|(k, &x)| k == object || x < s),
        None => false,
    }
}

/// Success (end, half) of a readout fitted on the learning reaches' features and scored on
/// the test reaches'. `feat(reach, at_half)` gives a reach's features. A readout that cannot
/// be fitted (no learning reach) predicts nothing and scores 0.
fn fit_and_score(
    rec: &Recording,
    lambda: f64,
    feat: &dyn Fn(usize, bool) -> Vec<f64>,
) -> (f64, f64) {
    let learn: Vec<usize> = (0..rec.reaches.len())
        .filter(|&i| rec.reaches[i].phase == Phase::Learn)
        .collect();
    let test: Vec<usize> = (0..rec.reaches.len())
        .filter(|&i| rec.reaches[i].phase == Phase::Test)
        .collect();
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
            .filter(|&&i| strict_argmax_is(&model.scores(&feat(i, half)), rec.reaches[i].object))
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

// ---------------------------------------------------------------- ESN

/// A leaky echo-state network of tanh units with a sparse recurrent matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Esn {
    /// Recurrent weights by row: (column, weight).
    rows: Vec<Vec<(usize, f64)>>,
    /// Input weights, row-major, units x inputs.
    w_in: Vec<f64>,
    bias: Vec<f64>,
    inputs: usize,
    leak: f64,
    state: Vec<f64>,
    next: Vec<f64>,
}

impl Esn {
    /// A network of `units` units and `inputs` inputs, drawn from `seed`.
    pub fn new(p: &EsnParams, units: usize, inputs: usize, seed: u64) -> Self {
        let mut rng = SimRng::new(seed);
        let mut dense = DMatrix::<f64>::zeros(units, units);
        for i in 0..units {
            for j in 0..units {
                if rng.uniform() < ESN_CONNECTIVITY {
                    dense[(i, j)] = rng.normal();
                }
            }
        }
        let radius = dense
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0f64, f64::max);
        let scale = if radius > 0.0 {
            p.spectral_radius / radius
        } else {
            0.0
        };
        let rows = (0..units)
            .map(|i| {
                (0..units)
                    .filter(|&j| dense[(i, j)] != 0.0)
                    .map(|j| (j, dense[(i, j)] * scale))
                    .collect()
            })
            .collect();
        let w_in = (0..units * inputs)
            .map(|_| p.input_scaling * rng.range(-1.0, 1.0))
            .collect();
        let bias = (0..units)
            .map(|_| ESN_BIAS_SCALING * rng.range(-1.0, 1.0))
            .collect();
        Esn {
            rows,
            w_in,
            bias,
            inputs,
            leak: p.leak,
            state: vec![0.0; units],
            next: vec![0.0; units],
        }
    }

    /// One step with input `u` (`inputs` values).
    pub fn step(&mut self, u: &[f64]) {
        for (i, row) in self.rows.iter().enumerate() {
            let mut a = self.bias[i];
            for &(j, w) in row {
                a += w * self.state[j];
            }
            for (k, &uk) in u.iter().enumerate().take(self.inputs) {
                a += self.w_in[i * self.inputs + k] * uk;
            }
            self.next[i] = (1.0 - self.leak) * self.state[i] + self.leak * a.tanh();
        }
        std::mem::swap(&mut self.state, &mut self.next);
    }

    pub fn state(&self) -> &[f64] {
        &self.state
    }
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
    for r in rec.reaches.iter().filter(|r| r.phase == Phase::Learn) {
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
    for r in rec.reaches.iter().filter(|r| r.phase == Phase::Learn) {
        counts[r.object] += 1;
    }
    let best = (0..rec.n_objects)
        .max_by_key(|&k| (counts[k], std::cmp::Reverse(k)))
        .unwrap_or(0);
    let test: Vec<&Reach> = rec
        .reaches
        .iter()
        .filter(|r| r.phase == Phase::Test)
        .collect();
    if test.is_empty() {
        return 0.0;
    }
    test.iter().filter(|r| r.object == best).count() as f64 / test.len() as f64
}

// ---------------------------------------------------------------- evaluation

/// One row of baselines.csv.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    pub setting: Setting,
    pub seed: u64,
    pub baseline: String,
    pub success: f64,
    pub success_at_half: f64,
}

/// The baselines in table order.
pub const BASELINES: [&str; 5] = ["alsm_paper", "ridge_charge", "esn", "majority", "chance"];

/// Every baseline, with the chosen hyperparameters, on `seed` (the `--seed` of
/// `alsm-sim run`) in `setting`; `alsm_paper` is the paper-faithful aLSM itself (R6 / L6).
pub fn evaluate(
    setting: Setting,
    seed: u64,
    learn_steps: u32,
    test_steps: u32,
) -> Result<Vec<Score>, alsm::Error> {
    let spec = spec_for(setting, seed, learn_steps, test_steps);
    let rec = record(&spec)?;
    let row = |baseline: &str, (success, success_at_half): (f64, f64)| Score {
        setting,
        seed,
        baseline: baseline.to_string(),
        success,
        success_at_half,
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
        row("chance", (chance, chance)),
    ])
}

/// One point of the validation grid on one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuneRow {
    pub setting: Setting,
    pub seed: u64,
    pub baseline: String,
    pub params: String,
    pub success: f64,
    pub success_at_half: f64,
}

/// Every point of the validation grid on one run.
pub fn tune_one(
    setting: Setting,
    seed: u64,
    learn_steps: u32,
    test_steps: u32,
) -> Result<Vec<TuneRow>, alsm::Error> {
    let spec = spec_for(setting, seed, learn_steps, test_steps);
    let rec = record(&spec)?;
    let mut rows = Vec::new();
    let mut push = |baseline: &str, params: String, (s, h): (f64, f64)| {
        rows.push(TuneRow {
            setting,
            seed,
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

/// baselines.csv.
pub fn csv(scores: &[Score]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for s in scores {
        w.serialize(s).map_err(|e| format!("baselines.csv: {e}"))?;
    }
    w.into_inner().map_err(|e| format!("baselines.csv: {e}"))
}

/// tuning.csv.
pub fn tune_csv(rows: &[TuneRow]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for s in rows {
        w.serialize(s).map_err(|e| format!("tuning.csv: {e}"))?;
    }
    w.into_inner().map_err(|e| format!("tuning.csv: {e}"))
}

/// The per-setting table: mean success and 95% CI over seeds, at the end and at half.
pub fn table(scores: &[Score]) -> String {
    let mut s = String::new();
    let pct = |e: &Estimate| {
        if e.half_width.is_nan() {
            format!("{:5.1}%        ", 100.0 * e.mean)
        } else {
            format!("{:5.1}% ± {:4.1}", 100.0 * e.mean, 100.0 * e.half_width)
        }
    };
    s.push_str("setting  baseline      seeds  success (95% CI)  at half (95% CI)\n");
    for setting in Setting::ALL {
        for b in BASELINES {
            let sel: Vec<&Score> = scores
                .iter()
                .filter(|x| x.setting == setting && x.baseline == b)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let e = Estimate::of(&sel.iter().map(|x| x.success).collect::<Vec<_>>());
            let h = Estimate::of(&sel.iter().map(|x| x.success_at_half).collect::<Vec<_>>());
            s.push_str(&format!(
                "{:<8} {:<13} {:>5}  {}    {}\n",
                setting.name(),
                b,
                sel.len(),
                pct(&e),
                pct(&h)
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::secs_to_steps;

    #[test]
    fn ridge_by_hand() {
        // x = 1, 2, 3 and y = 2x. Centred: x - 2 = -1, 0, 1 (Sxx = 2), y - 4 = -2, 0, 2
        // (Sxy = 4). Slope = Sxy / (Sxx + lambda), intercept = 4 - 2 * slope.
        let x = DMatrix::from_column_slice(3, 1, &[1.0, 2.0, 3.0]);
        let y = DMatrix::from_column_slice(3, 1, &[2.0, 4.0, 6.0]);
        let (w, b) = ridge_fit(&x, &y, 0.0).unwrap();
        assert!((w[(0, 0)] - 2.0).abs() < 1e-12 && b[0].abs() < 1e-12);
        // lambda = 2: slope 4 / 4 = 1, intercept 4 - 2 = 2.
        let (w, b) = ridge_fit(&x, &y, 2.0).unwrap();
        assert!((w[(0, 0)] - 1.0).abs() < 1e-12, "{w}");
        assert!((b[0] - 2.0).abs() < 1e-12, "{b:?}");
    }

    #[test]
    fn readout_separates_two_classes() {
        let xs = vec![
            vec![0.0, 1.0],
            vec![0.1, 1.0],
            vec![1.0, 1.0],
            vec![0.9, 1.0],
        ];
        let ys = [0, 0, 1, 1];
        let m = Readout::fit(&xs, &ys, 2, 1e-3).unwrap();
        assert!(strict_argmax_is(&m.scores(&[0.05, 1.0]), 0));
        assert!(strict_argmax_is(&m.scores(&[0.95, 1.0]), 1));
        assert!(!strict_argmax_is(&[0.5, 0.5], 0), "a tie is no prediction");
    }

    #[test]
    fn esn_is_deterministic_for_a_seed() {
        let p = CHOSEN_ESN;
        let drive = |seed: u64| {
            let mut e = Esn::new(&p, UNITS, 2, seed);
            for t in 0..200 {
                e.step(&[(t as f64 * 0.05).sin(), 0.5]);
            }
            e.state().to_vec()
        };
        assert_eq!(Esn::new(&p, UNITS, 2, 7), Esn::new(&p, UNITS, 2, 7));
        assert_eq!(drive(7), drive(7));
        assert_ne!(drive(7), drive(8));
        assert!(drive(7).iter().all(|x| x.is_finite() && x.abs() < 1.0));
    }

    #[test]
    fn esn_spectral_radius_is_as_asked() {
        let e = Esn::new(&CHOSEN_ESN, 60, 1, 3);
        let m = DMatrix::from_fn(60, 60, |i, j| {
            e.rows[i]
                .iter()
                .find(|(c, _)| *c == j)
                .map_or(0.0, |(_, w)| *w)
        });
        let r = m
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0f64, f64::max);
        assert!((r - CHOSEN_ESN.spectral_radius).abs() < 1e-9, "{r}");
    }

    #[test]
    fn short_run_end_to_end() {
        // 20 s + 5 s gave ridge_charge 50% = chance (1 of 2 test reaches, from about 10
        // learning reaches for 150 features), so the check uses 40 s + 10 s, fixed before
        // it was run once.
        let (learn, test) = (secs_to_steps(40.0), secs_to_steps(10.0));
        let scores = evaluate(Setting::A, 201, learn, test).unwrap();
        for s in &scores {
            assert!((0.0..=1.0).contains(&s.success), "{s:?}");
            assert!((0.0..=1.0).contains(&s.success_at_half), "{s:?}");
        }
        let get = |b: &str| scores.iter().find(|s| s.baseline == b).unwrap().success;
        assert_eq!(get("chance"), 0.5);
        // Observed: ridge_charge 100% of 5 test reaches (80% at half), chance 50%.
        assert!(get("ridge_charge") > get("chance"), "{scores:?}");
        // The recording matches the aLSM run of the same spec.
        let spec = spec_for(Setting::A, 201, learn, test);
        let rec = record(&spec).unwrap();
        assert_eq!(rec.steps(), (learn + test) as usize);
        let tests = rec
            .reaches
            .iter()
            .filter(|r| r.phase == Phase::Test)
            .count();
        assert_eq!(tests as u32, rec.alsm.test_reaches);
        let learns = rec
            .reaches
            .iter()
            .filter(|r| r.phase == Phase::Learn)
            .count();
        assert_eq!(learns as u32, rec.alsm.learn_reaches);
        let test_objects: Vec<usize> = rec
            .reaches
            .iter()
            .filter(|r| r.phase == Phase::Test)
            .map(|r| r.object)
            .collect();
        let alsm_objects: Vec<usize> = rec.alsm.reaches.iter().map(|r| r.object).collect();
        assert_eq!(test_objects, alsm_objects);
        assert!(rec
            .reaches
            .iter()
            .filter(|r| r.phase == Phase::Test)
            .zip(&rec.alsm.reaches)
            .all(|(a, b)| a.steps as u32 == b.steps));
    }
}
