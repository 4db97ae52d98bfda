//! The network's life: init, targets, steps, rewards, and what it reports (outputs,
//! prediction, statistics, checksum).

#[cfg(feature = "fixed")]
use crate::flash::FlashFixedNetwork;
#[cfg(feature = "f32")]
use crate::flash::FlashNetwork;
use crate::flash::{self, FlashTables};
use crate::float::Entry;
use crate::state::{
    check_object_buffer, known_arithmetic, out_arg, read_in, rebuild, slice, slice_mut, state_mut,
    state_pointer, state_ref, with_net, write_out,
};
use crate::status::{alsm_status_t, code, run};
use crate::*;
use alsm::readout::Reward;
use alsm::reservoir::Tables;

/// Counters and adaptive values, for diagnostics.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct alsm_stats_t {
    /// Steps taken since init.
    pub steps: u64,
    /// Spikes emitted since init.
    pub spikes: u64,
    /// The learning clock t: steps taken with a known target.
    pub learning_step: u32,
    /// POS_KNOWN rewards applied.
    pub rewards_pos_known: u32,
    /// NEG_KNOWN rewards applied.
    pub rewards_neg_known: u32,
    /// ALL_NEG rewards applied.
    pub rewards_all_neg: u32,
    /// The highest activation charge any neuron reached, in [0, 1.6e7].
    pub peak_charge: f32,
    /// The charge leak CL in force, in [0, 3].
    pub leak: f32,
    /// The variable learning rate LR a reward would use now, in [0, 1].
    pub learning_rate: f32,
    /// Omega(IN) of the last learning step, in [0, 100].
    pub omega_in: f32,
    /// Omega(OUT) of the last learning step, in [0, 100].
    pub omega_out: f32,
    /// Always 0: makes every byte of the struct a field, so that `alsm_stats` writes them
    /// all (no padding is left as it was).
    pub reserved: u32,
}

impl From<alsm::Diagnostics> for alsm_stats_t {
    fn from(d: alsm::Diagnostics) -> Self {
        alsm_stats_t {
            steps: d.steps,
            spikes: d.spikes,
            learning_step: d.learning_step,
            rewards_pos_known: d.rewards[0],
            rewards_neg_known: d.rewards[1],
            rewards_all_neg: d.rewards[2],
            peak_charge: d.peak_charge,
            leak: d.leak,
            learning_rate: d.learning_rate,
            omega_in: d.omega_in,
            omega_out: d.omega_out,
            reserved: 0,
        }
    }
}

const _: () = assert!(core::mem::size_of::<alsm_stats_t>() == 56, "no padding");

/// Builds the network described by `cfg` in `net` (any previous contents are replaced).
///
/// @param[out] net  the state to initialise, ALSM_STATE_SIZE bytes.
/// @param[in]  cfg  the configuration.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_CONFIG (a value out of
///         range (the bounds are in alsm_config_t), an unknown
///         arithmetic or rule bit, or a seed other than the library's reservoir seed,
///         `alsm_reservoir_seed()`), or ALSM_ERR_NOT_BUILT (the arithmetic, a rule option
///         set, or an inhibitory ratio whose excitatory count is not the default's, is one
///         the library was built without: see ALSM_FEATURES; the rule bits are checked
///         before the other values, the ratio after the seed and before the arithmetic);
///         `net` unchanged on error.
///
/// # Safety
/// `net` is NULL or points to a writable `alsm_t` that no other call uses at the same time;
/// `cfg` is NULL or points to an `alsm_config_t`.
#[no_mangle]
pub unsafe extern "C" fn alsm_init(net: *mut alsm_t, cfg: *const alsm_config_t) -> alsm_status_t {
    run(|| {
        state_pointer(net)?;
        // SAFETY: `cfg` is NULL or an alsm_config_t (the contract), whose fields are plain
        // integers and floats, valid for any bit pattern. It is copied before the state is
        // written, so it may lie anywhere.
        let raw = unsafe { read_in(cfg) }?;
        // Before the validation, which in a build without the rule options refuses their
        // bits as unknown ones.
        built_rule(raw.rule)?;
        let config = raw.to_config().map_err(code)?;
        // Both arithmetics run on the flash tables, which are those of one seed: refuse
        // another before the state is touched.
        if config.seed != crate::flash::SEED {
            return Err(ALSM_ERR_CONFIG);
        }
        built_ratio(&config)?;
        if !known_arithmetic(raw.arithmetic) {
            return Err(ALSM_ERR_CONFIG);
        }
        // The config is validated, so init cannot fail; the state is built in place.
        match raw.arithmetic {
            #[cfg(feature = "f32")]
            // SAFETY: `net` is non-null and writable, no other call uses it (the contract).
            ALSM_ARITHMETIC_F32 => unsafe {
                rebuild(net, |n: &mut FlashNetwork| {
                    n.enter_init(&config).map_err(code)
                })
            },
            #[cfg(feature = "fixed")]
            // SAFETY: as for the f32 network.
            ALSM_ARITHMETIC_FIXED => unsafe {
                rebuild(net, |n: &mut FlashFixedNetwork| {
                    n.enter_init(&config).map_err(code)
                })
            },
            // A known arithmetic that this build left out.
            _ => Err(ALSM_ERR_NOT_BUILT),
        }
    })
}

/// Refuses (ALSM_ERR_NOT_BUILT) known rule bits in a build without the rule options (the
/// feature `rules`); unknown bits are left to the validation (ALSM_ERR_CONFIG).
pub(crate) fn built_rule(rule: u32) -> Result<(), alsm_status_t> {
    if rule != 0 && rule & !alsm::rule::bits::KNOWN == 0 && !cfg!(feature = "rules") {
        Err(ALSM_ERR_NOT_BUILT)
    } else {
        Ok(())
    }
}

/// Refuses (ALSM_ERR_NOT_BUILT) a validated configuration whose excitatory count the flash
/// tables do not take: another than the default's, in a build without the feature
/// `inhibitory-ratios`, which leaves out the power iteration such a count needs.
pub(crate) fn built_ratio(config: &alsm::Config) -> Result<(), alsm_status_t> {
    if FlashTables::accepts_excitatory_count(config.excitatory_count(flash::N)) {
        Ok(())
    } else {
        Err(ALSM_ERR_NOT_BUILT)
    }
}

/// Sets the correct object during learning, or ALSM_TARGET_UNKNOWN (-1) for testing, which
/// freezes the learning clock, the ambiguities and the charge leak.
///
/// @param[in,out] net     the state.
/// @param[in]     object  0..n_objects-1, or -1.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED,
///         ALSM_ERR_CORRUPT, or ALSM_ERR_OBJECT_RANGE.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call uses at the same time.
#[no_mangle]
pub unsafe extern "C" fn alsm_set_target(net: *mut alsm_t, object: i32) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state no other call uses (the contract).
        let s = unsafe { state_mut(net) }?;
        let object = match object {
            ALSM_TARGET_UNKNOWN => None,
            o => Some(usize::try_from(o).map_err(|_| ALSM_ERR_OBJECT_RANGE)?),
        };
        with_net!(s.net_mut(), n => n.set_target(object)).map_err(code)
    })
}

/// Advances the network by one step (1 ms) with one STO value per object.
///
/// The valid range of STO is -ALSM_STO_MAX to ALSM_STO_MAX px/s (10,000: past the fastest
/// hand). A finite value outside it is taken as that bound (saturated, not refused), so that
/// one sensor glitch, or a short burst, cannot erase what the network learned; NaN and the
/// infinities are refused.
///
/// @param[in,out] net  the state.
/// @param[in]     sto  n values: the closing speed of the hand toward each object.
/// @param[in]     n    the length of `sto`; must equal the configured number of objects.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED,
///         ALSM_ERR_CORRUPT, ALSM_ERR_LENGTH, or ALSM_ERR_NON_FINITE (a NaN or infinite
///         value; the state is unchanged).
/// @retval ALSM_ERR_INVALID_ARG  `sto` points into `net`.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call uses at the same time;
/// `sto` is NULL or points to `n` readable floats.
#[no_mangle]
pub unsafe extern "C" fn alsm_step(net: *mut alsm_t, sto: *const f32, n: usize) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state no other call uses (the contract).
        let s = unsafe { state_mut(net) }?;
        check_object_buffer(net, s, sto, n)?;
        // SAFETY: `sto` is non-null and points to `n` floats by the contract, n is at most
        // ALSM_MAX_OBJECTS (it equals the configured count), and the floats lie apart from
        // the state that `s` changes (checked above).
        let sto = unsafe { slice(sto, n) };
        with_net!(s.net_mut(), n => n.enter_step(sto)).map_err(code)
    })
}

/// Applies a reward (eq. 4 of the paper) and resets the outputs.
///
/// @param[in,out] net     the state.
/// @param[in]     kind    ALSM_REWARD_POS_KNOWN, _NEG_KNOWN, _ALL_NEG or _AUTO.
/// @param[in]     object  the correct object, 0..n_objects-1 (-1 allowed for ALL_NEG).
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED,
///         ALSM_ERR_INVALID_ARG (unknown kind; checked before the object), or
///         ALSM_ERR_OBJECT_RANGE.
/// @retval ALSM_ERR_CORRUPT  the state fails `alsm_verify`: the reward would learn onto a
///         corrupted state, so it is refused (the learning written so far stays as it is).
///
/// A reward checks and then updates the CRC that `alsm_verify` compares: besides eq. 4 it
/// costs one `alsm_verify` and one CRC over the readout (see docs/reliability.md): several
/// times a step, and on a small core longer than a 1 ms tick. Call it between reaches from
/// the main loop, not from the tick interrupt that steps the network (docs/firmware.md,
/// "Real time", gives the figures per core). A library built without ALSM_FEATURE_INTEGRITY
/// makes neither the check nor the CRC: a reward is eq. 4 alone, and never ALSM_ERR_CORRUPT.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call uses at the same time.
#[no_mangle]
pub unsafe extern "C" fn alsm_reward(net: *mut alsm_t, kind: i32, object: i32) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state no other call uses (the contract).
        let s = unsafe { state_mut(net) }?;
        let n = s.n_objects();
        // The arguments in their order: the kind, then the object.
        let known = [
            ALSM_REWARD_POS_KNOWN,
            ALSM_REWARD_NEG_KNOWN,
            ALSM_REWARD_ALL_NEG,
            ALSM_REWARD_AUTO,
        ];
        if !known.contains(&kind) {
            return Err(ALSM_ERR_INVALID_ARG);
        }
        let correct = match object {
            -1 if kind == ALSM_REWARD_ALL_NEG => None,
            o => match usize::try_from(o) {
                Ok(i) if i < n => Some(i),
                _ => return Err(ALSM_ERR_OBJECT_RANGE),
            },
        };
        #[cfg(feature = "integrity")]
        s.verify()?;
        let kind = match kind {
            ALSM_REWARD_POS_KNOWN => Reward::PosKnown,
            ALSM_REWARD_NEG_KNOWN => Reward::NegKnown,
            ALSM_REWARD_ALL_NEG => Reward::AllNeg,
            _ => {
                let i = correct.ok_or(ALSM_ERR_OBJECT_RANGE)?;
                with_net!(s.net(), n => n.enter_auto_reward(i))
            }
        };
        with_net!(s.net_mut(), n => n.enter_reward(kind, correct)).map_err(code)?;
        s.seal();
        Ok(())
    })
}

/// Sets the outputs OUT to 0 without learning. During testing nothing rewards the network;
/// call this at the start of each reach you want judged on its own.
///
/// @param[in,out] net  the state.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED, or
///         ALSM_ERR_CORRUPT.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call uses at the same time.
#[no_mangle]
pub unsafe extern "C" fn alsm_clear_outputs(net: *mut alsm_t) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state no other call uses (the contract).
        let s = unsafe { state_mut(net) }?;
        with_net!(s.net_mut(), n => n.clear_outputs());
        Ok(())
    })
}

/// Copies the outputs OUT (eq. 8), accumulated since the last reward.
///
/// @param[in]  net  the state.
/// @param[out] out  n floats.
/// @param[in]  n    the length of `out`; must equal the configured number of objects.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED, or
///         ALSM_ERR_LENGTH.
/// @retval ALSM_ERR_CORRUPT  the state is corrupted, or an output is not finite.
/// @retval ALSM_ERR_INVALID_ARG  `out` points into `net`.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time;
/// `out` is NULL or points to `n` writable floats.
#[no_mangle]
pub unsafe extern "C" fn alsm_outputs(
    net: *const alsm_t,
    out: *mut f32,
    n: usize,
) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        let s = unsafe { state_ref(net) }?;
        check_object_buffer(net, s, out.cast_const(), n)?;
        // Into a local first: a non-finite output (a corrupted state) is refused unwritten.
        let mut values = [0.0f32; ALSM_MAX_OBJECTS as usize];
        let values = values.get_mut(..n).ok_or(ALSM_ERR_LENGTH)?;
        with_net!(s.net(), net => net.outputs_f32(values));
        if !values.iter().all(|x| x.is_finite()) {
            return Err(ALSM_ERR_CORRUPT);
        }
        // SAFETY: `out` is non-null, aligned, and points to `n` writable floats by the
        // contract; n equals the number of outputs, and the floats lie apart from the state
        // (checked).
        let out = unsafe { slice_mut(out, n) };
        out.iter_mut().zip(values.iter()).for_each(|(o, &x)| *o = x);
        Ok(())
    })
}

/// The predicted object, argmax(OUT), and how ambiguous it is: Omega(OUT) with respect to
/// the prediction, in [0, 100] (0 = clear, 100 = fully ambiguous). Act only when it is low.
///
/// @param[in]  net        the state.
/// @param[out] object     the predicted object (the first on ties).
/// @param[out] ambiguity  Omega(OUT) for that object.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, or ALSM_ERR_NOT_INITIALISED.
/// @retval ALSM_ERR_CORRUPT  the state is corrupted, or the answer would be out of range.
/// @retval ALSM_ERR_INVALID_ARG  `object` or `ambiguity` points into `net`.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time;
/// `object` and `ambiguity` are NULL or point to a writable value each.
#[no_mangle]
pub unsafe extern "C" fn alsm_predict(
    net: *const alsm_t,
    object: *mut i32,
    ambiguity: *mut f32,
) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        let s = unsafe { state_ref(net) }?;
        if object.is_null() || ambiguity.is_null() {
            return Err(ALSM_ERR_NULL);
        }
        out_arg(net, object)?;
        out_arg(net, ambiguity)?;
        let p = with_net!(s.net(), n => n.predict());
        // Never an answer a caller could index out of bounds with, or act on wrongly.
        if p.object >= s.n_objects() || !(0.0..=100.0).contains(&p.ambiguity) {
            return Err(ALSM_ERR_CORRUPT);
        }
        // SAFETY: both are writable (the contract), aligned and apart from the state
        // (checked).
        unsafe {
            write_out(object, p.object as i32)?;
            write_out(ambiguity, p.ambiguity)
        }
    })
}

/// Counters and the adaptive values in force, for diagnostics.
///
/// @param[in]  net    the state.
/// @param[out] stats  filled on success.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, or ALSM_ERR_NOT_INITIALISED.
/// @retval ALSM_ERR_CORRUPT  the state is corrupted, or a value is outside the range its
///         field documents (a sign that the state is corrupted).
/// @retval ALSM_ERR_INVALID_ARG  `stats` points into `net`.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time;
/// `stats` is NULL or points to a writable `alsm_stats_t`.
#[no_mangle]
pub unsafe extern "C" fn alsm_stats(net: *const alsm_t, stats: *mut alsm_stats_t) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        let s = unsafe { state_ref(net) }?;
        out_arg(net, stats)?;
        let value = alsm_stats_t::from(with_net!(s.net(), n => n.diagnostics()));
        // Never an answer outside the range its field documents (a NaN is in none). The
        // values come from fast-changing fields that only `alsm_verify` bounds, and, for
        // example, an Omega(OUT) corrupted to just above 100 makes R6's learning rate exceed 1.
        let in_range = (0.0..=alsm::config::bounds::CHARGE).contains(&value.peak_charge)
            && (0.0..=alsm::invariant::LEAK_MAX).contains(&value.leak)
            && (0.0..=1.0).contains(&value.learning_rate)
            && (0.0..=alsm::ambiguity::OMEGA_MAX).contains(&value.omega_in)
            && (0.0..=alsm::ambiguity::OMEGA_MAX).contains(&value.omega_out);
        if !in_range {
            return Err(ALSM_ERR_CORRUPT);
        }
        // SAFETY: `stats` is writable (the contract), aligned and apart from the state.
        unsafe { write_out(stats, value) }
    })
}

/// A checksum (32-bit FNV-1a) of the network's dynamic and learned values: membrane
/// potentials, recovery variables, recurrent drive, charges, readout weights, outputs,
/// learning clock, leak, ambiguities and counters, by bit pattern in a fixed order. Two
/// states of the same arithmetic have the same checksum on every target exactly when those
/// values are equal (up to hash collisions): use it to check a port against a host run. The
/// outputs of objects past n_objects (never read, not saved) count as 0, so a state restored
/// by `alsm_load` has the checksum of the state `alsm_save` saved.
///
/// @param[in]  net       the state.
/// @param[out] checksum  the checksum.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED, or
///         ALSM_ERR_CORRUPT.
/// @retval ALSM_ERR_INVALID_ARG  `checksum` points into `net`.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time;
/// `checksum` is NULL or points to a writable `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn alsm_checksum(net: *const alsm_t, checksum: *mut u32) -> alsm_status_t {
    run(|| {
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        let s = unsafe { state_ref(net) }?;
        out_arg(net, checksum)?;
        let value = with_net!(s.net(), n => n.checksum());
        // SAFETY: `checksum` is writable (the contract), aligned and apart from the state.
        unsafe { write_out(checksum, value) }
    })
}

/// The full check of a live state, for an idle loop or a watchdog: the checks `alsm_load`
/// makes of a blob (the configuration, every value inside its documented bound), and a
/// CRC-32 over everything that only init, load and reward change (the configuration, the
/// reservoir's scalars, the readout weights, the reward counters), compared with the CRC
/// those calls recorded. Any single corrupted byte of that part, and any value out of its
/// bound elsewhere, is reported. `alsm_save` and `alsm_reward` make the same check first.
/// Its cost is in docs/reliability.md (a CRC over 5 KB of f32 or 10 KB of fixed-point
/// state).
///
/// @param[in] net  the state.
/// @return ALSM_OK, ALSM_ERR_NULL, ALSM_ERR_ALIGN, ALSM_ERR_NOT_INITIALISED, or
///         ALSM_ERR_CORRUPT (the state is damaged: `alsm_load` a saved state, or
///         `alsm_init`).
/// @retval ALSM_ERR_NOT_BUILT  the library was built without the state's check (ALSM_FEATURES
///         lacks ALSM_FEATURE_INTEGRITY); checked first.
///
/// # Safety
/// `net` is NULL or points to an `alsm_t` that no other call writes at the same time.
#[no_mangle]
pub unsafe extern "C" fn alsm_verify(net: *const alsm_t) -> alsm_status_t {
    #[cfg(feature = "integrity")]
    {
        // SAFETY: `net` is NULL or a state nothing writes (the contract).
        run(|| unsafe { state_ref(net) }.and_then(crate::state::State::verify))
    }
    #[cfg(not(feature = "integrity"))]
    {
        let _ = net;
        ALSM_ERR_NOT_BUILT
    }
}
