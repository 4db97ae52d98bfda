//! The configuration: `alsm_config_t`, its defaults, and its conversion to the core's.

use crate::state::write_out;
use crate::status::{alsm_status_t, run};
use crate::*;
use alsm::schedule::{ClSetting, LrSetting};
use alsm::{Config, Error, Rule};

/// The configuration. Fill it with `alsm_config_default`, then change what you need.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct alsm_config_t {
    /// Objects in the scene, 1..=ALSM_MAX_OBJECTS: the number of inputs and outputs.
    pub n_objects: u32,
    /// Learning-rate setting of the paper's Table I: 0..6 for R0..R6.
    pub lr_setting: u32,
    /// Charge-leak setting of the paper's Table I: 0..6 for L0..L6.
    pub cl_setting: u32,
    /// tf of Table I: the final learning step (>= 1). Default 180000 (3 minutes of 1 ms steps).
    pub tf: u32,
    /// Seed of every random draw at init. The same seed gives the same network on every target.
    /// Must be the library's reservoir seed, `alsm_reservoir_seed()` (ALSM_RESERVOIR_SEED in
    /// a default build); `alsm_config_default` sets it.
    pub seed: u64,
    /// eta of eq. 4 (paper: 0.01). Valid: finite, 0 to 1000.
    pub eta: f32,
    /// Cu of eq. 1 (paper: 30). Valid: finite, 0 to 10000.
    pub charge_unit: f32,
    /// Inhibitory : excitatory neuron ratio (paper: 0.6). Valid: finite, 0 to 1000. A build
    /// without ALSM_FEATURE_INHIBITORY_RATIOS takes only ratios that give the default's
    /// excitatory count (ALSM_ERR_NOT_BUILT otherwise).
    pub inhibitory_ratio: f32,
    /// Spectral radius the recurrent matrix is scaled to (chosen: 1.0). Valid: finite, 0 to
    /// 1000.
    pub spectral_radius: f32,
    /// Current per unit of scaled recurrent weight (chosen: 20). Valid: finite, 0 to 10000.
    pub recurrent_gain: f32,
    /// Current per unit of input weight and of STO (chosen: 0.05, for STO in pixels/s).
    /// Valid: finite, -10000 to 10000.
    pub input_gain: f32,
    /// Initial readout weights are uniform in [-readout_init, readout_init] (chosen: 0.1).
    /// Valid: finite, 0 to 1000.
    pub readout_init: f32,
    /// ALSM_ARITHMETIC_F32 (0, the default) or ALSM_ARITHMETIC_FIXED (1).
    pub arithmetic: u32,
    /// Options beyond the paper, a bitwise OR of ALSM_RULE_*: the learning-rule options and
    /// ALSM_RULE_BACKGROUND_CURRENT (default 0: the paper's rule, no background current), in
    /// both arithmetics. With ALSM_ARITHMETIC_F32 they are bit-identical to the Rust
    /// `alsm::Network`'s; with ALSM_ARITHMETIC_FIXED they are the same in integer arithmetic.
    /// Unknown bits are refused with ALSM_ERR_CONFIG; in a build without the `rules` feature
    /// (ALSM_FEATURE_RULES) any bit is, with ALSM_ERR_NOT_BUILT for a known one.
    pub rule: u32,
    /// Ignored; `alsm_config_default` sets it to 0. It makes every byte of the struct a
    /// field, so that `alsm_config_default` writes them all (no padding is left as it was).
    pub reserved: u32,
}

const _: () = assert!(core::mem::size_of::<alsm_config_t>() == 64, "no padding");

impl From<&Config> for alsm_config_t {
    fn from(c: &Config) -> Self {
        alsm_config_t {
            n_objects: c.n_objects as u32,
            lr_setting: c.lr.index(),
            cl_setting: c.cl.index(),
            tf: c.tf,
            seed: c.seed,
            eta: c.eta,
            charge_unit: c.charge_unit,
            inhibitory_ratio: c.inhibitory_ratio,
            spectral_radius: c.spectral_radius,
            recurrent_gain: c.recurrent_gain,
            input_gain: c.input_gain,
            readout_init: c.readout_init,
            arithmetic: ALSM_ARITHMETIC_F32,
            rule: c.rule.0,
            reserved: 0,
        }
    }
}

impl alsm_config_t {
    /// The Rust configuration, or `Error::Config` for a value out of range.
    pub fn to_config(&self) -> Result<Config, Error> {
        let config = Config {
            n_objects: self.n_objects as usize,
            seed: self.seed,
            lr: LrSetting::from_index(self.lr_setting).ok_or(Error::Config)?,
            cl: ClSetting::from_index(self.cl_setting).ok_or(Error::Config)?,
            tf: self.tf,
            eta: self.eta,
            charge_unit: self.charge_unit,
            inhibitory_ratio: self.inhibitory_ratio,
            spectral_radius: self.spectral_radius,
            recurrent_gain: self.recurrent_gain,
            input_gain: self.input_gain,
            readout_init: self.readout_init,
            rule: Rule(self.rule),
        };
        config.validate(ALSM_MAX_OBJECTS as usize)?;
        Ok(config)
    }
}

/// Fills `cfg` with the defaults: the paper's constants, 2 objects, R6/L6, the paper's rule,
/// f32 arithmetic, and the library's reservoir seed (`alsm_reservoir_seed()`: 1 in a default
/// build).
///
/// @param[out] cfg  the configuration to fill.
/// @return ALSM_OK, or ALSM_ERR_NULL.
///
/// # Safety
/// `cfg` is NULL or points to a writable `alsm_config_t`.
#[no_mangle]
pub unsafe extern "C" fn alsm_config_default(cfg: *mut alsm_config_t) -> alsm_status_t {
    let mut value = alsm_config_t::from(&Config::default());
    value.seed = crate::flash::SEED;
    // SAFETY: `cfg` is NULL or writable (this function's contract).
    run(|| unsafe { write_out(cfg, value) })
}
