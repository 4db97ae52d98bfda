//! `alsm.Network`: the core's network, in f32 (`alsm::HostNetwork`) or in integer
//! arithmetic (`alsm::DefaultFixedNetwork`), behind one Python class.
//!
//! Every call that can be refused is checked completely before the state changes, by the
//! core itself where it can (`Config::validate`, `step`, `set_target`, `reward`, `load`
//! each leave the network untouched on error); `run` checks its whole array first, so that
//! a bad row late in the array refuses the call before the first step.

use crate::{profile, refused, table1_setting};
use alsm::persist::{stored_arithmetic, ARITHMETIC_FIXED};
use alsm::{Config, DefaultFixedNetwork, HostNetwork, Learner, Reward};
use numpy::ndarray::Array1;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// The capacity of both networks: at most this many objects.
pub const MAX_OBJECTS: usize = 8;

// Both networks hold MAX_OBJECTS objects: their largest blobs are those of that many.
const _: () = assert!(
    <HostNetwork as Learner>::SAVE_MAX_SIZE == alsm::persist::blob_size(150, MAX_OBJECTS)
        && <DefaultFixedNetwork as Learner>::SAVE_MAX_SIZE
            == alsm::persist::fixed_blob_size(150, MAX_OBJECTS)
);

/// One network of either arithmetic. Boxed: a network is about 12 KiB, and a Python
/// object is moved around by pointer anyway.
#[derive(Clone)]
enum Net {
    F32(Box<HostNetwork>),
    Fixed(Box<DefaultFixedNetwork>),
}

/// `$body` with `$n` bound to the network, whichever its arithmetic: both implement the
/// core's `Learner`, so the body is written once.
macro_rules! each {
    ($net:expr, $n:ident => $body:expr) => {
        match $net {
            Net::F32($n) => $body,
            Net::Fixed($n) => $body,
        }
    };
}

impl Net {
    fn new(config: &Config, arithmetic: &str) -> PyResult<Self> {
        let built = match arithmetic {
            "f32" => HostNetwork::new(config).map(|n| Net::F32(Box::new(n))),
            "fixed" => DefaultFixedNetwork::new(config).map(|n| Net::Fixed(Box::new(n))),
            other => {
                return Err(refused(format!(
                    "unknown arithmetic '{other}' (expected 'f32' or 'fixed')"
                )))
            }
        };
        built.map_err(refused)
    }

    /// The network a blob holds, of the arithmetic its header names; the core checks the
    /// rest (magic, version, sizes, CRC, bounds).
    fn load(blob: &[u8]) -> Result<Self, alsm::PersistError> {
        if stored_arithmetic(blob) == Some(ARITHMETIC_FIXED) {
            let mut net = Box::new(DefaultFixedNetwork::zeroed());
            net.load(blob)?;
            Ok(Net::Fixed(net))
        } else {
            let mut net = Box::new(HostNetwork::zeroed());
            net.load(blob)?;
            Ok(Net::F32(net))
        }
    }

    fn arithmetic(&self) -> &'static str {
        match self {
            Net::F32(_) => "f32",
            Net::Fixed(_) => "fixed",
        }
    }
}

/// The configuration of the profile `profile_name` ("paper": R6, L6 and the paper's rule;
/// "improved": R0, L6 and `Rule::IMPROVED`, as the simulator's profiles), for 2 objects.
fn profile_config(profile_name: &str, seed: u64) -> PyResult<Config> {
    let model = profile(profile_name)?.model();
    Ok(Config {
        seed,
        lr: model.lr,
        cl: model.cl,
        rule: model.rule,
        ..Config::default()
    })
}

/// `config` checked by the core's `Config::validate`. A refusal names the first field the
/// core refuses on its own, tried alone on the profile's valid configuration `base`.
fn validated(config: Config, base: &Config) -> PyResult<Config> {
    if config.validate(MAX_OBJECTS).is_ok() {
        return Ok(config);
    }
    macro_rules! try_alone {
        ($($field:ident),*) => {$(
            if (Config { $field: config.$field, ..*base }).validate(MAX_OBJECTS).is_err() {
                return Err(refused(format!(
                    "{} = {:?} is out of range", stringify!($field), config.$field
                )));
            }
        )*};
    }
    try_alone!(
        n_objects,
        tf,
        eta,
        charge_unit,
        inhibitory_ratio,
        spectral_radius,
        recurrent_gain,
        input_gain,
        readout_init,
        rule
    );
    Err(refused(alsm::Error::Config))
}

/// A non-negative Python integer as the core's index type, or the ValueError of `what`.
fn index<T: TryFrom<i64>>(value: i64, what: impl std::fmt::Display) -> PyResult<T> {
    T::try_from(value).map_err(|_| refused(what))
}

/// The reward kinds by the names the package uses (the C ABI's `ALSM_REWARD_*`, lower case).
fn reward_name(kind: Reward) -> &'static str {
    match kind {
        Reward::PosKnown => "pos_known",
        Reward::NegKnown => "neg_known",
        Reward::AllNeg => "all_neg",
    }
}

/// The STO values of `sto` as rows of `n`, checked whole before any step: `ndim` 1 for one
/// step, 2 for `(T, n)`; every value finite. Copied in logical order, so any memory layout
/// (a transposed or sliced array) gives the same rows. The arrays come in with any number
/// of dimensions, so that a wrong shape is a ValueError like any other bad input.
fn sto_rows(sto: numpy::ndarray::ArrayViewD<'_, f32>, n: usize, ndim: usize) -> PyResult<Vec<f32>> {
    if sto.ndim() != ndim || sto.shape().last() != Some(&n) {
        let wanted = if ndim == 1 {
            format!("({n},)")
        } else {
            format!("(T, {n})")
        };
        return Err(refused(format!(
            "expected STO of shape {wanted}, one value per object, got shape {:?}",
            sto.shape()
        )));
    }
    if sto.iter().any(|x| !x.is_finite()) {
        return Err(refused(alsm::Error::NonFinite));
    }
    Ok(sto.iter().copied().collect())
}

/// Steps `net` through `rows` (n values each) and writes OUT after each step into `outputs`.
/// The rows were checked whole, so the core refuses none of them.
fn step_rows<L: Learner>(
    net: &mut L,
    rows: &[f32],
    outputs: &mut [f32],
) -> Result<(), alsm::Error> {
    let n = net.n_objects();
    for (row, out) in rows.chunks_exact(n).zip(outputs.chunks_exact_mut(n)) {
        net.step(row)?;
        net.outputs_f32(out);
    }
    Ok(())
}

/// An adaptive Liquid State Machine: a reservoir of Izhikevich neurons whose readout
/// learns from reward, with one input (STO, the hand's closing speed) and one output per
/// object.
///
/// Network(n_objects=2, seed=1, profile="paper", arithmetic="f32", **config)
///
/// profile: "paper" (LR R6, CL L6, the paper's rule) or "improved" (R0, L6 and the
/// improved rule options), as `alsm-sim --profile`. arithmetic: "f32", or "fixed" for the
/// integer model that cores without an FPU run. config: any field of the core's `Config`
/// (lr, cl, tf, eta, charge_unit, inhibitory_ratio, spectral_radius, recurrent_gain,
/// input_gain, readout_init, rule), checked by the core; lr and cl as 0..6 or "R3"/"L3".
///
/// Every call that is refused raises ValueError and leaves the network as it was.
#[pyclass(module = "alsm")]
#[derive(Clone)]
pub struct Network {
    net: Net,
}

#[pymethods]
impl Network {
    #[new]
    #[pyo3(signature = (
        n_objects = 2, seed = 1, profile = "paper", arithmetic = "f32", *,
        lr = None, cl = None, tf = None, eta = None, charge_unit = None,
        inhibitory_ratio = None, spectral_radius = None, recurrent_gain = None,
        input_gain = None, readout_init = None, rule = None
    ))]
    #[allow(clippy::too_many_arguments)] // one keyword per `Config` field, as Python passes them
    fn new(
        n_objects: i64,
        #[pyo3(from_py_with = crate::seed)] seed: u64,
        profile: &str,
        arithmetic: &str,
        lr: Option<&Bound<'_, PyAny>>,
        cl: Option<&Bound<'_, PyAny>>,
        tf: Option<i64>,
        eta: Option<f32>,
        charge_unit: Option<f32>,
        inhibitory_ratio: Option<f32>,
        spectral_radius: Option<f32>,
        recurrent_gain: Option<f32>,
        input_gain: Option<f32>,
        readout_init: Option<f32>,
        rule: Option<u32>,
    ) -> PyResult<Self> {
        let base = profile_config(profile, seed)?;
        let config = Config {
            n_objects: index(
                n_objects,
                format!("n_objects = {n_objects} is out of range"),
            )?,
            seed,
            lr: lr.map(table1_setting).transpose()?.unwrap_or(base.lr),
            cl: cl.map(table1_setting).transpose()?.unwrap_or(base.cl),
            tf: match tf {
                Some(t) => index(t, format!("tf = {t} is out of range"))?,
                None => base.tf,
            },
            eta: eta.unwrap_or(base.eta),
            charge_unit: charge_unit.unwrap_or(base.charge_unit),
            inhibitory_ratio: inhibitory_ratio.unwrap_or(base.inhibitory_ratio),
            spectral_radius: spectral_radius.unwrap_or(base.spectral_radius),
            recurrent_gain: recurrent_gain.unwrap_or(base.recurrent_gain),
            input_gain: input_gain.unwrap_or(base.input_gain),
            readout_init: readout_init.unwrap_or(base.readout_init),
            rule: rule.map_or(base.rule, alsm::Rule),
        };
        let config = validated(config, &base)?;
        Ok(Network {
            net: Net::new(&config, arithmetic)?,
        })
    }

    /// The number of objects: inputs per step and outputs.
    #[getter]
    fn n_objects(&self) -> usize {
        each!(&self.net, n => n.n_objects())
    }

    /// "f32" or "fixed".
    #[getter]
    fn arithmetic(&self) -> &'static str {
        self.net.arithmetic()
    }

    /// The correct object while learning, or None (testing).
    #[getter]
    fn target(&self) -> Option<usize> {
        each!(&self.net, n => n.target())
    }

    /// The configuration as the keywords of `Network(...)`: `Network(**net.config(),
    /// arithmetic=net.arithmetic)` builds the same network afresh.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = each!(&self.net, n => n.config());
        let d = PyDict::new(py);
        d.set_item("n_objects", c.n_objects)?;
        d.set_item("seed", c.seed)?;
        d.set_item("lr", alsm_sim::table1::name(c.lr))?;
        d.set_item("cl", alsm_sim::table1::name(c.cl))?;
        d.set_item("tf", c.tf)?;
        d.set_item("eta", c.eta)?;
        d.set_item("charge_unit", c.charge_unit)?;
        d.set_item("inhibitory_ratio", c.inhibitory_ratio)?;
        d.set_item("spectral_radius", c.spectral_radius)?;
        d.set_item("recurrent_gain", c.recurrent_gain)?;
        d.set_item("input_gain", c.input_gain)?;
        d.set_item("readout_init", c.readout_init)?;
        d.set_item("rule", c.rule.0)?;
        Ok(d)
    }

    /// Sets the correct object while learning (0..n_objects-1), or None for testing, which
    /// freezes the learning clock, the ambiguities and the charge leak.
    #[pyo3(signature = (object))]
    fn set_target(&mut self, object: Option<i64>) -> PyResult<()> {
        let object = object
            .map(|o| index(o, alsm::Error::ObjectRange))
            .transpose()?;
        each!(&mut self.net, n => n.set_target(object)).map_err(refused)
    }

    /// One 1 ms step: `sto` holds one STO value per object (shape `(n_objects,)`).
    fn step(&mut self, sto: PyArrayLikeDyn<'_, f32, AllowTypeChange>) -> PyResult<()> {
        let n = self.n_objects();
        let row = sto_rows(sto.as_array(), n, 1)?;
        each!(&mut self.net, net => net.step(&row)).map_err(refused)
    }

    /// T steps in one call: `sto` of shape `(T, n_objects)`, one row per step; returns OUT
    /// after each step, shape `(T, n_objects)`, float32. The whole array is checked before
    /// the first step. The target in force holds for every step, and no reward is given.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        sto: PyArrayLikeDyn<'py, f32, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.n_objects();
        let rows = sto_rows(sto.as_array(), n, 2)?;
        let mut outputs = vec![0.0f32; rows.len()];
        let net = &mut self.net;
        // Long runs let other Python threads go on meanwhile.
        py.detach(|| each!(net, net => step_rows(net.as_mut(), &rows, &mut outputs)))
            .map_err(refused)?;
        let steps = rows.len() / n;
        Array1::from(outputs)
            .into_shape_with_order((steps, n))
            .map_err(refused)
            .map(|a| a.into_pyarray(py))
    }

    /// Applies a reward (eq. 4 of the paper) and resets OUT; returns the kind applied.
    ///
    /// kind: "pos_known", "neg_known", "all_neg", or "auto" (all_neg if every output is
    /// negative, else pos_known if the prediction is `object`, else neg_known). object: the
    /// correct object; only "all_neg" may omit it.
    #[pyo3(signature = (kind, object = None))]
    fn reward(&mut self, kind: &str, object: Option<i64>) -> PyResult<&'static str> {
        let n = self.n_objects();
        let correct = object
            .map(|o| index::<usize>(o, alsm::Error::ObjectRange))
            .transpose()?;
        if correct.is_some_and(|c| c >= n) {
            return Err(refused(alsm::Error::ObjectRange));
        }
        let kind = match kind {
            "pos_known" => Reward::PosKnown,
            "neg_known" => Reward::NegKnown,
            "all_neg" => Reward::AllNeg,
            "auto" => {
                let c = correct.ok_or_else(|| refused("reward 'auto' needs the correct object"))?;
                each!(&self.net, net => net.auto_reward(c))
            }
            other => {
                return Err(refused(format!(
                    "unknown reward kind '{other}' (expected 'pos_known', 'neg_known', 'all_neg' or 'auto')"
                )))
            }
        };
        each!(&mut self.net, net => net.reward(kind, correct)).map_err(refused)?;
        Ok(reward_name(kind))
    }

    /// Sets OUT to 0 without learning (at the start of each test reach judged on its own).
    fn clear_outputs(&mut self) {
        each!(&mut self.net, n => n.clear_outputs())
    }

    /// (object, ambiguity): argmax(OUT) (the first on ties) and Omega(OUT) for it, in
    /// [0, 100] (0 = clear, 100 = fully ambiguous).
    fn predict(&self) -> (usize, f32) {
        let p = each!(&self.net, n => n.predict());
        (p.object, p.ambiguity)
    }

    /// OUT (eq. 8), accumulated since the last reward: shape `(n_objects,)`, float32.
    fn outputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let mut out = vec![0.0f32; self.n_objects()];
        each!(&self.net, n => n.outputs_f32(&mut out));
        PyArray1::from_vec(py, out)
    }

    /// Counters and the adaptive values in force, as a dict (the C ABI's `alsm_stats_t`).
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = each!(&self.net, n => n.diagnostics());
        let d = PyDict::new(py);
        d.set_item("steps", s.steps)?;
        d.set_item("spikes", s.spikes)?;
        d.set_item("learning_step", s.learning_step)?;
        d.set_item("rewards_pos_known", s.rewards[0])?;
        d.set_item("rewards_neg_known", s.rewards[1])?;
        d.set_item("rewards_all_neg", s.rewards[2])?;
        d.set_item("peak_charge", s.peak_charge)?;
        d.set_item("leak", s.leak)?;
        d.set_item("learning_rate", s.learning_rate)?;
        d.set_item("omega_in", s.omega_in)?;
        d.set_item("omega_out", s.omega_out)?;
        Ok(d)
    }

    /// A 32-bit checksum of every learned and dynamic value: equal exactly when two states
    /// of one arithmetic are (up to collisions), on every target (`alsm_checksum`).
    fn checksum(&self) -> u32 {
        each!(&self.net, n => n.checksum())
    }

    /// The learned state as the core's CRC-checked blob (the C ABI's `alsm_save` format).
    fn save<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut blob = vec![0u8; each!(&self.net, n => n.save_size())];
        let len = each!(&self.net, n => n.save(&mut blob)).map_err(refused)?;
        Ok(PyBytes::new(py, &blob[..len]))
    }

    /// The network a blob from `save` holds, of its arithmetic. A blob that is damaged,
    /// of another format or of another build raises ValueError.
    #[staticmethod]
    fn load(blob: &[u8]) -> PyResult<Self> {
        Ok(Network {
            net: Net::load(blob).map_err(refused)?,
        })
    }

    /// Pickling and `copy` go through the blob.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let load = slf.get_type().getattr("load")?;
        Ok((load, (slf.borrow().save(slf.py())?,)))
    }

    fn __repr__(&self) -> String {
        let c = each!(&self.net, n => n.config());
        format!(
            "alsm.Network(n_objects={}, seed={}, arithmetic='{}', lr='{}', cl='{}', rule={}, learning_step={})",
            c.n_objects,
            c.seed,
            self.net.arithmetic(),
            alsm_sim::table1::name(c.lr),
            alsm_sim::table1::name(c.cl),
            c.rule.0,
            each!(&self.net, n => n.learning_step()),
        )
    }
}
