//! `alsm._alsm`: the Python binding of the alsm core and its simulator.
//!
//! A thin layer: every model value comes from the Rust API of the `alsm` and `alsm-sim`
//! crates, and every check is theirs. What this crate adds is the translation: Python
//! arguments to the core's types, the core's refusals to `ValueError`, and numpy arrays
//! in and out. The Python side of the package (`alsm/`) re-exports it with its docs.
//! - [`network`]: `alsm.Network`, either arithmetic of the core's network.
//! - [`sim`]: `alsm.sim.run` and `alsm.sim.reproduce`, the simulator's runs.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod network;
mod sim;

/// A refusal of the core (or of an argument before it reaches the core) as the
/// `ValueError` the package raises for every bad input.
fn refused(what: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(what.to_string())
}

/// A `seed` keyword: an int in 0..2**64. An int outside that range is a `ValueError`, as
/// every other bad value is (PyO3 alone raises `OverflowError` for it); a value that is not
/// an int stays a `TypeError`.
fn seed(value: &Bound<'_, PyAny>) -> PyResult<u64> {
    value.extract::<u64>().map_err(|e| {
        if value.is_instance_of::<pyo3::types::PyInt>() {
            refused(format!("seed must be in 0..2**64, not {value}"))
        } else {
            e
        }
    })
}

/// An optional `seed` keyword (`network_seed`): None, or as [`seed`].
fn optional_seed(value: &Bound<'_, PyAny>) -> PyResult<Option<u64>> {
    if value.is_none() {
        Ok(None)
    } else {
        seed(value).map(Some)
    }
}

/// The `profile` keyword of `alsm.Network` and `alsm.sim`: the simulator's own names
/// ("paper", "improved"), read by its own parser.
fn profile(name: &str) -> PyResult<alsm_sim::spec::Profile> {
    <alsm_sim::spec::Profile as clap::ValueEnum>::from_str(name, true).map_err(|_| {
        refused(format!(
            "unknown profile '{name}' (expected 'paper' or 'improved')"
        ))
    })
}

/// A Table I setting given as its index (`3`) or its name (`"R3"`, `"L3"`), read by the
/// simulator's parser, which `alsm-sim --lr/--cl` use too.
fn table1_setting<T: alsm_sim::table1::Table1>(value: &Bound<'_, PyAny>) -> PyResult<T> {
    let text = match value.extract::<i64>() {
        Ok(index) => index.to_string(),
        Err(_) => value.extract::<String>()?,
    };
    alsm_sim::table1::parse::<T>(&text).map_err(refused)
}

#[pymodule]
fn _alsm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<network::Network>()?;
    m.add_function(wrap_pyfunction!(sim::sim_run, m)?)?;
    m.add_function(wrap_pyfunction!(sim::sim_reproduce, m)?)?;
    m.add("MAX_OBJECTS", network::MAX_OBJECTS)?;
    m.add("RULE_PAPER", alsm::Rule::PAPER.0)?;
    m.add("RULE_IMPROVED", alsm::Rule::IMPROVED.0)?;
    m.add(
        "RULE_BACKGROUND_CURRENT",
        alsm::rule::bits::BACKGROUND_CURRENT,
    )?;
    Ok(())
}
