//! Every constant and default of the model, each with its source.
//!
//! "Paper" means a value fixed by Baraglia, Nagai and Asada; "chosen" means the
//! paper leaves it open and this crate picks it (see docs/paper-notes.md for the
//! readings of the paper's contradictions). A chosen value lives here once and
//! nowhere else, so it can be found, changed and cited.

use crate::rule::Rule;
use crate::schedule::{ClSetting, LrSetting};

/// Paper, eq. 2-4: the fixed learning rate eta.
pub const ETA: f32 = 0.01;
/// Paper, eq. 1: the charge unit Cu added to a neuron's activation charge when it spikes (30 mV).
pub const CHARGE_UNIT: f32 = 30.0;
/// Paper, Sec. III.B: "the inhibitory/excitatory ratio is 60%". Read literally as
/// inhibitory : excitatory = 0.6, so 56 of 150 neurons are inhibitory. The other reading
/// (60 % of the neurons inhibitory) is `inhibitory_ratio = 1.5`.
pub const INHIBITORY_RATIO: f32 = 0.6;
/// Paper, Sec. IV: learning lasts about 3 minutes. At one step per millisecond that is
/// 180,000 steps, used as `tf` in the R3/R4/L3/L4 schedules.
pub const FINAL_LEARNING_STEP: u32 = 180_000;

/// Chosen: the spectral radius the recurrent weight matrix is scaled to (Sec. II.A says the
/// matrix is scaled by its eigenvalue, not to what). 1.0 is the edge-of-stability value
/// reservoir-computing practice starts from.
pub const SPECTRAL_RADIUS: f32 = 1.0;
/// Chosen: current (in the Izhikevich model's units) injected per unit of the
/// spectrally-scaled recurrent weight. The scaled weights are of order 0.2, far too small
/// to move an Izhikevich neuron; with 20 a single excitatory spike gives about 4 units,
/// close to the 6 of Izhikevich's own spnet network, so the reservoir has recurrent
/// dynamics without running away.
pub const RECURRENT_GAIN: f32 = 20.0;
/// Chosen: current per unit of input weight per unit of STO. The simulator feeds STO as a
/// closing speed in pixels per second; hand speeds peak at a few hundred px/s, so with
/// weights of 0.5 on average a reach drives its connected neurons with roughly 5-15
/// units, above the ~4 an RS neuron needs to fire.
pub const INPUT_GAIN: f32 = 0.05;
/// Chosen: the valid range of STO, +-STO_MAX px/s; the step saturates every STO value to it
/// (NaN and the infinities are refused). The simulated hand's reach peaks at a few hundred
/// px/s and never covers more than 2 px in a 1 ms step (2,000 px/s); the fastest human hand,
/// about 10 m/s, is some 10,000 px/s at a camera's usual 1,000 px/m, so a value past this is
/// a sensor glitch. Saturating it keeps one glitch, or a short burst, from driving the
/// reservoir into a state the learning does not recover from: one step of 1e5 px/s (finite,
/// so accepted) left a trained two-object f32 network at 10 of 20 correct even after 40 more
/// rewarded reaches, while one step at +-STO_MAX leaves it at 20 of 20
/// (ffi/tests/integrity.rs). Inside the range nothing changes: the golden and pinned runs
/// are bit for bit those of before.
pub const STO_MAX: f32 = 1.0e4;

/// Chosen: initial readout weights are uniform in [-READOUT_INIT, +READOUT_INIT].
/// Small and of both signs, so that the outputs start mixed and AllNeg has something to
/// correct (see docs/paper-notes.md).
pub const READOUT_INIT: f32 = 0.1;

/// Chosen: number of recurrent synapses each neuron sends (fixed out-degree, as in
/// Izhikevich's spnet; the mean in-degree is the same).
pub const FAN_OUT: usize = 16;
/// Chosen: number of reservoir neurons each input channel (object) connects to.
pub const INPUT_FAN_OUT: usize = 32;

/// Izhikevich 2003: spike peak; a neuron whose v reaches it fires and is reset.
pub const V_PEAK: f32 = 30.0;
/// Izhikevich 2003: resting state used at init (v = c = -65 mV, u = b * v).
pub const V_REST: f32 = -65.0;

/// Izhikevich 2003: standard deviation of the random background ("thalamic") current of an
/// excitatory neuron in his demonstration network, drawn anew every step (ms). Used only
/// under `rule::bits::BACKGROUND_CURRENT`, off by default: the paper feeds the reservoir
/// the STO channels alone (docs/paper-notes.md). An integer, so every draw is exact.
pub const BACKGROUND_SD_EXCITATORY: f32 = 5.0;
/// Izhikevich 2003: the same for an inhibitory neuron.
pub const BACKGROUND_SD_INHIBITORY: f32 = 2.0;

/// Izhikevich 2003 parameters of one neuron type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeuronParams {
    pub a: f32,
    pub b: f32,
    pub c: f32,
    pub d: f32,
}

/// Izhikevich 2003, regular spiking (RS): the excitatory type.
pub const EXCITATORY: NeuronParams = NeuronParams {
    a: 0.02,
    b: 0.2,
    c: -65.0,
    d: 8.0,
};
/// Izhikevich 2003, fast spiking (FS): the inhibitory type.
pub const INHIBITORY: NeuronParams = NeuronParams {
    a: 0.1,
    b: 0.2,
    c: -65.0,
    d: 2.0,
};

/// Saturation bounds. None of them is reached by a paper-faithful 3-minute run; they exist
/// so that any input, however extreme, leaves a finite state (see the reliability section
/// of the README).
pub mod bounds {
    /// Total input current of a neuron is clamped to +-CURRENT (normal currents are < 50).
    pub const CURRENT: f32 = 1.0e4;
    /// v is floored here after integration; only currents far beyond normal reach it.
    pub const V_FLOOR: f32 = -1.0e3;
    /// The recovery variable u is clamped to +-U.
    pub const U: f32 = 1.0e4;
    /// Activation charge saturates here. The subtractive leak lets a fast-firing neuron's
    /// charge grow without limit; 3-minute runs were seen near 1e5.
    pub const CHARGE: f32 = 1.6e7;
    /// Readout weights saturate at +-READOUT (3-minute runs were seen near 1e3).
    pub const READOUT: f32 = 1.0e6;
    /// No STO value past +-INPUT reaches the reservoir (a bound recorded in every blob; the
    /// step saturates STO at the tighter `STO_MAX`).
    pub const INPUT: f32 = 1.0e6;
    /// Outputs saturate at +-OUTPUT, to stay finite between rewards.
    pub const OUTPUT: f32 = 1.0e30;
}

/// The configuration of one network. `Config::default()` is the paper-faithful default for
/// two objects; change `n_objects`, `seed` and the settings for your task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Objects in the scene: the number of inputs and of outputs (1..=M).
    pub n_objects: usize,
    /// Seed of every random draw at init (connectivity, weights, initial readout).
    pub seed: u64,
    /// The learning-rate setting of Table I.
    pub lr: LrSetting,
    /// The charge-leak setting of Table I.
    pub cl: ClSetting,
    /// tf of Table I: the final learning step.
    pub tf: u32,
    pub eta: f32,
    pub charge_unit: f32,
    pub inhibitory_ratio: f32,
    pub spectral_radius: f32,
    pub recurrent_gain: f32,
    pub input_gain: f32,
    pub readout_init: f32,
    /// Options beyond the paper (`rule::bits`: the learning-rule options and the background
    /// current); `Rule::PAPER` (none) is the paper-faithful default.
    pub rule: Rule,
}

/// The names of [`Config`]'s real-valued parameters (each the field's), for the tools that
/// set them one at a time by name: experiment files, language bindings.
pub const PARAMETERS: [&str; 7] = [
    "eta",
    "charge_unit",
    "inhibitory_ratio",
    "spectral_radius",
    "recurrent_gain",
    "input_gain",
    "readout_init",
];

impl Config {
    /// The real-valued parameter called `name`, one of [`PARAMETERS`]; None for any other
    /// name.
    pub fn parameter_mut(&mut self, name: &str) -> Option<&mut f32> {
        Some(match name {
            "eta" => &mut self.eta,
            "charge_unit" => &mut self.charge_unit,
            "inhibitory_ratio" => &mut self.inhibitory_ratio,
            "spectral_radius" => &mut self.spectral_radius,
            "recurrent_gain" => &mut self.recurrent_gain,
            "input_gain" => &mut self.input_gain,
            "readout_init" => &mut self.readout_init,
            _ => return None,
        })
    }

    /// The value of the parameter called `name` (see [`parameter_mut`](Self::parameter_mut)).
    pub fn parameter(&self, name: &str) -> Option<f32> {
        let mut copy = *self;
        copy.parameter_mut(name).map(|v| *v)
    }
}

impl Default for Config {
    fn default() -> Self {
        Config {
            n_objects: 2,
            seed: 1,
            lr: LrSetting::R6,
            cl: ClSetting::L6,
            tf: FINAL_LEARNING_STEP,
            eta: ETA,
            charge_unit: CHARGE_UNIT,
            inhibitory_ratio: INHIBITORY_RATIO,
            spectral_radius: SPECTRAL_RADIUS,
            recurrent_gain: RECURRENT_GAIN,
            input_gain: INPUT_GAIN,
            readout_init: READOUT_INIT,
            rule: Rule::PAPER,
        }
    }
}

/// `x` is finite and in [lo, hi] (finite bounds), by integer compares of the bits: each f32
/// is mapped to an integer in the order of its value (-0.0 to the key of +0.0; NaN and the
/// infinities beyond every finite key), so that no soft-float routine is needed.
fn finite_in(x: f32, lo: f32, hi: f32) -> bool {
    let key = |x: f32| {
        let magnitude = (x.to_bits() & 0x7FFF_FFFF) as i32;
        if x.is_sign_negative() {
            -magnitude
        } else {
            magnitude
        }
    };
    x.is_finite() && key(lo) <= key(x) && key(x) <= key(hi)
}

impl Config {
    /// The `improved` profile for `n_objects` objects: LR = R0 (1), CL = L6 (from
    /// Omega(OUT)) and `Rule::IMPROVED`, one configuration for every setting, chosen on
    /// validation seeds (see `Rule::IMPROVED`). Everything else is the paper's default.
    pub fn improved(n_objects: usize) -> Self {
        Config {
            n_objects,
            lr: LrSetting::R0,
            cl: ClSetting::L6,
            rule: Rule::IMPROVED,
            ..Config::default()
        }
    }

    /// Checks every field; `max_objects` is the capacity of the network being built. Integer
    /// operations only (`finite_in`): the C ABI runs it on every call of a fixed-point state.
    pub fn validate(&self, max_objects: usize) -> Result<(), crate::Error> {
        let ok = self.n_objects >= 1
            && self.n_objects <= max_objects
            && self.tf >= 1
            && finite_in(self.eta, 0.0, 1.0e3)
            && finite_in(self.charge_unit, 0.0, 1.0e4)
            && finite_in(self.inhibitory_ratio, 0.0, 1.0e3)
            && finite_in(self.spectral_radius, 0.0, 1.0e3)
            && finite_in(self.recurrent_gain, 0.0, 1.0e4)
            && finite_in(self.input_gain, -1.0e4, 1.0e4)
            && finite_in(self.readout_init, 0.0, 1.0e3)
            && self.rule.is_valid();
        if ok {
            Ok(())
        } else {
            Err(crate::Error::Config)
        }
    }

    /// Number of inhibitory neurons among `n`, from the inhibitory : excitatory ratio.
    pub fn inhibitory_count(&self, n: usize) -> usize {
        let r = self.inhibitory_ratio;
        let share = r / (1.0 + r);
        let count = libm::roundf(share * n as f32);
        (count as usize).min(n)
    }

    /// Number of excitatory neurons among `n`: the rest, neurons `0..excitatory_count(n)`.
    pub fn excitatory_count(&self, n: usize) -> usize {
        n - self.inhibitory_count(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_in_by_bits_is_the_float_compare() {
        let xs = [
            0.0,
            -0.0,
            1.0e-45,
            -1.0e-45,
            0.01,
            -3.5,
            999.9,
            1.0e3,
            1000.0001,
            -1.0e4,
            -10000.001,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        for x in xs {
            for (lo, hi) in [(0.0, 1.0e3), (-1.0e4, 1.0e4), (0.5, 0.5)] {
                let float = x.is_finite() && x >= lo && x <= hi;
                assert_eq!(finite_in(x, lo, hi), float, "{x} in [{lo}, {hi}]");
            }
        }
    }

    #[test]
    fn each_parameter_name_is_its_own_field() {
        // Setting one parameter changes the configuration and no other parameter.
        for name in PARAMETERS {
            let mut c = Config::default();
            *c.parameter_mut(name).unwrap() = 123.0;
            assert_ne!(c, Config::default(), "{name}");
            for other in PARAMETERS.iter().filter(|&&o| o != name) {
                assert_eq!(c.parameter(other), Config::default().parameter(other));
            }
        }
        let mut c = Config::default();
        *c.parameter_mut("input_gain").unwrap() = 7.0;
        assert_eq!((c.input_gain, c.parameter("input_gain")), (7.0, Some(7.0)));
        assert_eq!(c.parameter("neurons"), None);
        assert!(c.parameter_mut("Eta").is_none());
    }
}
