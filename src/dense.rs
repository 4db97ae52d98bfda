//! Reservoir tables that also hold the input synapses as dense rows: the host's network.
//!
//! Each step adds every active input channel's synaptic currents to the neurons it reaches.
//! With the sparse tables that is a scatter, synapse by synapse (32 per channel, each a load,
//! a bounds check and a read-modify-write of one neuron's current), which no vector unit
//! helps with. [`DenseTables`] keeps, beside the [`OwnedTables`], one row per channel over all
//! N neurons holding each synapse's weight level where the channel has a synapse and 0.0
//! elsewhere, so that a channel's currents are one plain multiply-add pass over the neurons,
//! which the compiler vectorises.
//!
//! The results are the same bit for bit (`Reservoir::take_currents` argues it and the tests
//! below and `tests/golden.rs` check it). The cost is memory: N x M floats more, 4.7 KiB for
//! [`HostNetwork`], and on a processor without a vector unit the dense pass (N products per
//! channel) is slower than the scatter (32), so the C ABI and the microcontroller builds keep
//! the sparse tables.

use crate::network::Network;
use crate::reservoir::{OwnedTables, Tables};
use rand_xoshiro::Xoshiro128PlusPlus;

/// [`OwnedTables`] and their input synapses as dense rows; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseTables<const N: usize, const M: usize, const F: usize, const FI: usize> {
    sparse: OwnedTables<N, M, F, FI>,
    /// `rows[i][j]`: the weight level of input channel i's synapse onto neuron j (0.0 if it
    /// has none). Set by `draw` once the rows hold the drawn tables, whose channels never
    /// reach a neuron twice (a dense row could not keep two synapses' products apart).
    rows: Option<[[f32; N]; M]>,
}

/// `Network<150, 8>` (the [`crate::DefaultNetwork`]) on [`DenseTables`]: the same model and
/// results, with a faster step on hosts with vector units.
pub type HostNetwork = Network<
    150,
    8,
    { crate::config::FAN_OUT },
    { crate::config::INPUT_FAN_OUT },
    DenseTables<150, 8, { crate::config::FAN_OUT }, { crate::config::INPUT_FAN_OUT }>,
>;

impl<const N: usize, const M: usize, const F: usize, const FI: usize> DenseTables<N, M, F, FI> {
    /// The dense rows of `sparse`, or None if a channel reaches a neuron twice or out of range.
    fn rows_of(sparse: &OwnedTables<N, M, F, FI>) -> Option<[[f32; N]; M]> {
        let mut rows = [[0.0f32; N]; M];
        for ((row, targets), weights) in rows
            .iter_mut()
            .zip(&sparse.input_targets)
            .zip(&sparse.input_weights)
        {
            let mut reached = [false; N];
            for (&t, &q) in targets.iter().zip(weights) {
                let t = t as usize;
                if t >= N || reached[t] {
                    return None;
                }
                reached[t] = true;
                row[t] = q as f32;
            }
        }
        Some(rows)
    }
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize> Tables<N, M, F, FI>
    for DenseTables<N, M, F, FI>
{
    const ZEROED: Self = DenseTables {
        sparse: OwnedTables::ZEROED,
        rows: None,
    };
    type Target = u16;
    fn targets(&self) -> &[[u16; F]; N] {
        self.sparse.targets()
    }
    fn weights(&self) -> &[[u16; F]; N] {
        self.sparse.weights()
    }
    fn input_targets(&self) -> &[[u16; FI]; M] {
        self.sparse.input_targets()
    }
    fn input_weights(&self) -> &[[u16; FI]; M] {
        self.sparse.input_weights()
    }
    fn draw(&mut self, seed: u64) -> Option<Xoshiro128PlusPlus> {
        let rng = self.sparse.draw(seed)?;
        self.rows = Self::rows_of(&self.sparse);
        Some(rng)
    }
    fn dense_inputs(&self) -> Option<&[[f32; N]; M]> {
        self.rows.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Config, DefaultNetwork};

    /// Steps both networks with the same inputs (some channels silent, some negative, one
    /// beyond the input bound) and rewards, and compares their whole state bit for bit.
    fn same_run(config: &Config, steps: usize) {
        let mut sparse = DefaultNetwork::new(config).unwrap();
        let mut dense = HostNetwork::new(config).unwrap();
        assert!(dense.reservoir.tables.dense_inputs().is_some());
        let n = config.n_objects;
        for k in 0..steps {
            let sto: [f32; 8] = core::array::from_fn(|i| match (k / 50 + i) % 4 {
                0 => 0.0,
                1 => (k % 97) as f32 * 3.5,
                2 => -((k % 13) as f32) * 40.0,
                _ => 1e9,
            });
            let target = (k / 400) % n;
            sparse.set_target(Some(target)).unwrap();
            dense.set_target(Some(target)).unwrap();
            sparse.step(&sto[..n]).unwrap();
            dense.step(&sto[..n]).unwrap();
            if k % 400 == 399 {
                let kind = sparse.auto_reward(target);
                sparse.reward(kind, Some(target)).unwrap();
                dense.reward(kind, Some(target)).unwrap();
            }
        }
        let bits = |x: &[f32]| {
            x.iter()
                .map(|v| v.to_bits())
                .collect::<heapless::Vec<u32, 160>>()
        };
        assert_eq!(bits(&sparse.neurons.v), bits(&dense.neurons.v));
        assert_eq!(bits(&sparse.neurons.u), bits(&dense.neurons.u));
        assert_eq!(bits(&sparse.charges), bits(&dense.charges));
        assert_eq!(bits(sparse.outputs()), bits(dense.outputs()));
        assert_eq!(sparse.stats(), dense.stats());
        assert!(sparse.stats().spikes > 0);

        // The blobs are the same, and either network takes the other's.
        let mut a = [0u8; DefaultNetwork::SAVE_MAX_SIZE];
        let mut b = [0u8; HostNetwork::SAVE_MAX_SIZE];
        let len = sparse.save(&mut a).unwrap();
        assert_eq!(dense.save(&mut b).unwrap(), len);
        assert_eq!(a[..len], b[..len]);
        let mut from_sparse = HostNetwork::new(config).unwrap();
        from_sparse.load(&a[..len]).unwrap();
        let mut from_dense = DefaultNetwork::new(config).unwrap();
        from_dense.load(&b[..len]).unwrap();
        let sto = [250.0f32; 8];
        for net in [&mut sparse, &mut from_dense] {
            net.step(&sto[..n]).unwrap();
        }
        for net in [&mut dense, &mut from_sparse] {
            net.step(&sto[..n]).unwrap();
        }
        for v in [
            &dense.neurons.v,
            &from_sparse.neurons.v,
            &from_dense.neurons.v,
        ] {
            assert_eq!(bits(&sparse.neurons.v), bits(v));
        }
    }

    #[test]
    #[cfg_attr(miri, ignore)] // thousands of steps: too long interpreted
    fn dense_rows_give_the_sparse_results_bit_for_bit() {
        for (seed, n_objects, rule) in [
            (1, 4, crate::Rule::PAPER),
            (7, 8, crate::Rule::PAPER),
            (3, 2, crate::Rule::IMPROVED),
        ] {
            let config = Config {
                seed,
                n_objects,
                rule,
                ..Config::default()
            };
            same_run(&config, 3000);
        }
    }

    #[test]
    fn rows_hold_each_synapse_level_and_zero_elsewhere() {
        let mut t = DenseTables::<20, 2, 3, 4>::zeroed();
        assert!(
            t.dense_inputs().is_none(),
            "zeroed tables have no valid rows"
        );
        t.draw(5).unwrap();
        let rows = *t.dense_inputs().unwrap();
        for (i, row) in rows.iter().enumerate() {
            let mut expect = [0.0f32; 20];
            for (&j, &q) in t.input_targets()[i].iter().zip(&t.input_weights()[i]) {
                expect[j as usize] = q as f32;
            }
            assert_eq!(row, &expect);
        }
    }

    #[test]
    fn a_channel_reaching_a_neuron_twice_has_no_rows() {
        let mut sparse = OwnedTables::<20, 2, 3, 4>::zeroed();
        sparse.draw(5).unwrap();
        assert!(DenseTables::rows_of(&sparse).is_some());
        sparse.input_targets[1][2] = sparse.input_targets[1][0];
        assert!(DenseTables::rows_of(&sparse).is_none());
        sparse.input_targets[1][2] = 20;
        assert!(DenseTables::rows_of(&sparse).is_none());
    }
}
