//! Workloads shared by the benchmarks: a network warmed up on the reach stream, and a
//! recorded stretch of that stream to drive it with.

use super::reach::{Reaches, Sample};
use alsm::reservoir::Tables;
use alsm::{Config, Network};

/// The benchmark configuration: the paper-faithful defaults with `n_objects` objects.
pub fn config(n_objects: usize) -> Config {
    Config {
        n_objects,
        seed: 1,
        ..Config::default()
    }
}

/// `steps` samples of the reach stream for `n_objects` objects.
pub fn stream<const M: usize>(seed: u64, n_objects: usize, steps: usize) -> Vec<Sample<M>> {
    let mut r = Reaches::<M>::new(seed, n_objects);
    (0..steps).map(|_| r.next_sample()).collect()
}

/// Drives `net` through `samples` as a learning run: the reached object is the target, and
/// each reach ends with the automatic reward. Returns the spikes emitted.
pub fn learn<const N: usize, const M: usize, const F: usize, const FI: usize, T>(
    net: &mut Network<N, M, F, FI, T>,
    samples: &[Sample<M>],
) -> u64
where
    T: Tables<N, M, F, FI>,
{
    let n = net.n_objects();
    let before = net.stats().spikes;
    for s in samples {
        net.set_target(Some(s.target)).unwrap();
        net.step(&s.sto[..n]).unwrap();
        if s.end_of_reach {
            net.reward_auto(s.target).unwrap();
        }
    }
    net.stats().spikes - before
}

/// A network after `warm` learning steps (so that its readout has learned something and its
/// reservoir is mid-reach), and the next `steps` samples of the stream to continue with.
/// `T` is the tables type: `OwnedTables` (the default) or `DenseTables` (the host's).
pub fn warmed<const N: usize, const M: usize, const F: usize, const FI: usize, T>(
    n_objects: usize,
    warm: usize,
    steps: usize,
) -> (Network<N, M, F, FI, T>, Vec<Sample<M>>)
where
    T: Tables<N, M, F, FI>,
{
    let mut net = Network::<N, M, F, FI, T>::new(&config(n_objects)).unwrap();
    let all = stream::<M>(7, n_objects, warm + steps);
    learn(&mut net, &all[..warm]);
    (net, all[warm..].to_vec())
}
