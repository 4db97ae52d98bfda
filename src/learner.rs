//! [`Learner`]: what a network offers whatever its arithmetic.
//!
//! [`Network`] (f32) and [`FixedNetwork`] (integer, for cores without an FPU) run the same
//! model and take the same calls; their outputs, charges and weights differ only in
//! representation. Code that drives a network (a firmware loop, a soak, a test harness) is
//! written once against this trait and runs on either. Each method is the inherent method of
//! the same name, except `reward_auto`, which the trait defines for both (and each network's
//! inherent `reward_auto` calls).

use crate::invariant::Violation;
use crate::network::{FixedNetwork, Network, Prediction};
use crate::persist::PersistError;
use crate::readout::Reward;
use crate::reservoir::Tables;
use crate::{Config, Error};

/// A network's counters and adaptive values, whatever its arithmetic, as f32: what the C
/// ABI's `alsm_stats` reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Steps taken since init.
    pub steps: u64,
    /// Spikes emitted since init.
    pub spikes: u64,
    /// The learning clock t.
    pub learning_step: u32,
    /// Rewards applied since init, by kind: PosKnown, NegKnown, AllNeg.
    pub rewards: [u32; 3],
    /// The highest activation charge any neuron reached since init.
    pub peak_charge: f32,
    /// The charge leak CL in force.
    pub leak: f32,
    /// The learning rate LR a reward would use now.
    pub learning_rate: f32,
    /// Omega(IN) and Omega(OUT) of the last learning step.
    pub omega_in: f32,
    pub omega_out: f32,
}

/// A network of either arithmetic: init, targets, steps, rewards, prediction, persistence.
pub trait Learner: Sized {
    /// The largest blob `save` writes (all objects in use).
    const SAVE_MAX_SIZE: usize;

    /// A network built from `config`.
    fn new(config: &Config) -> Result<Self, Error>;
    /// A network with every field zero: not usable until `init` or `load`.
    fn zeroed() -> Self;
    /// Rebuilds the network from `config` in place; on error nothing changes.
    fn init(&mut self, config: &Config) -> Result<(), Error>;
    /// The configuration the network was built with.
    fn config(&self) -> Config;
    /// The number of objects in use.
    fn n_objects(&self) -> usize;
    /// Sets the correct object (learning) or None (testing).
    fn set_target(&mut self, object: Option<usize>) -> Result<(), Error>;
    /// The correct object, if known.
    fn target(&self) -> Option<usize>;
    /// One 1 ms step with one STO value per object in use.
    fn step(&mut self, sto: &[f32]) -> Result<(), Error>;
    /// The kind the automatic end-of-reach reward would apply for `correct`.
    fn auto_reward(&self, correct: usize) -> Reward;
    /// Applies a reward (eq. 4) and resets OUT.
    fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error>;
    /// Sets OUT to 0 without learning.
    fn clear_outputs(&mut self);
    /// The predicted object and how ambiguous the outputs are.
    fn predict(&self) -> Prediction;
    /// OUT as f32 into `out`, one value per object in use (fixed point: rounded).
    fn outputs_f32(&self, out: &mut [f32]);
    /// The counters and adaptive values, as f32.
    fn diagnostics(&self) -> Diagnostics;
    /// The learning clock t.
    fn learning_step(&self) -> u32;
    /// A checksum of the whole learned state.
    fn checksum(&self) -> u32;
    /// The size of the blob `save` writes now.
    fn save_size(&self) -> usize;
    /// Writes the learned state into `buf`; returns its length.
    fn save(&self, buf: &mut [u8]) -> Result<usize, PersistError>;
    /// Restores a state written by `save`; on error nothing changes.
    fn load(&mut self, buf: &[u8]) -> Result<(), PersistError>;
    /// Checks a blob without loading it: Ok when `load` would accept it.
    fn verify(buf: &[u8]) -> Result<(), PersistError>;
    /// Checks every documented bound of the state.
    fn check_invariants(&self) -> Result<(), Violation>;
    /// Checks the stored configuration and the values that index memory or bound a loop.
    fn check_shape(&self) -> Result<(), Violation>;

    /// The automatic end-of-reach reward for `correct` (see `auto_reward`); returns the kind
    /// that was applied.
    fn reward_auto(&mut self, correct: usize) -> Result<Reward, Error> {
        if correct >= self.n_objects() {
            return Err(Error::ObjectRange);
        }
        let kind = self.auto_reward(correct);
        self.reward(kind, Some(correct))?;
        Ok(kind)
    }
}

/// Both implementations forward to the inherent methods, which keep working without the
/// trait in scope (as `net.step(..)` in code that names one network). The methods the two
/// networks share are written once (`network::shared_calls!` and the shell); what stays
/// here is the one list of the trait's methods, forwarded for each type.
macro_rules! forward {
    ($ty:ty) => {
        const SAVE_MAX_SIZE: usize = <$ty>::SAVE_MAX_SIZE;
        fn new(config: &Config) -> Result<Self, Error> {
            <$ty>::new(config)
        }
        fn zeroed() -> Self {
            <$ty>::zeroed()
        }
        fn init(&mut self, config: &Config) -> Result<(), Error> {
            <$ty>::init(self, config)
        }
        fn config(&self) -> Config {
            <$ty>::config(self)
        }
        fn n_objects(&self) -> usize {
            <$ty>::n_objects(self)
        }
        fn set_target(&mut self, object: Option<usize>) -> Result<(), Error> {
            <$ty>::set_target(self, object)
        }
        fn target(&self) -> Option<usize> {
            <$ty>::target(self)
        }
        fn step(&mut self, sto: &[f32]) -> Result<(), Error> {
            <$ty>::step(self, sto)
        }
        fn auto_reward(&self, correct: usize) -> Reward {
            <$ty>::auto_reward(self, correct)
        }
        fn reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
            <$ty>::reward(self, kind, correct)
        }
        fn clear_outputs(&mut self) {
            <$ty>::clear_outputs(self)
        }
        fn predict(&self) -> Prediction {
            <$ty>::predict(self)
        }
        fn outputs_f32(&self, out: &mut [f32]) {
            <$ty>::outputs_f32(self, out)
        }
        fn diagnostics(&self) -> Diagnostics {
            <$ty>::diagnostics(self)
        }
        fn learning_step(&self) -> u32 {
            <$ty>::learning_step(self)
        }
        fn checksum(&self) -> u32 {
            <$ty>::checksum(self)
        }
        fn save_size(&self) -> usize {
            <$ty>::save_size(self)
        }
        fn save(&self, buf: &mut [u8]) -> Result<usize, PersistError> {
            <$ty>::save(self, buf)
        }
        fn load(&mut self, buf: &[u8]) -> Result<(), PersistError> {
            <$ty>::load(self, buf)
        }
        fn verify(buf: &[u8]) -> Result<(), PersistError> {
            <$ty>::verify(buf)
        }
        fn check_invariants(&self) -> Result<(), Violation> {
            <$ty>::check_invariants(self)
        }
        fn check_shape(&self) -> Result<(), Violation> {
            <$ty>::check_shape(self)
        }
    };
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Learner for Network<N, M, F, FI, T>
{
    forward!(Network<N, M, F, FI, T>);
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Learner for FixedNetwork<N, M, F, FI, T>
{
    forward!(FixedNetwork<N, M, F, FI, T>);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DefaultNetwork;

    /// A short learning run written once, on either arithmetic.
    fn learn_two_objects<L: Learner>() -> L {
        let mut net = L::new(&Config::default()).unwrap();
        for reach in 0..6 {
            let target = reach % 2;
            net.set_target(Some(target)).unwrap();
            for _ in 0..150 {
                let mut sto = [-60.0f32; 2];
                sto[target] = 300.0;
                net.step(&sto).unwrap();
            }
            net.reward_auto(target).unwrap();
        }
        net
    }

    #[test]
    #[cfg_attr(miri, ignore)] // 900 steps of two networks: too long interpreted
    fn both_arithmetics_run_the_same_calls() {
        let f: DefaultNetwork = learn_two_objects();
        let q: FixedNetwork<150, 8> = learn_two_objects();
        assert_eq!(Learner::learning_step(&f), 900);
        assert_eq!(Learner::learning_step(&q), 900);
        assert!(f.check_invariants().is_ok() && Learner::check_invariants(&q).is_ok());
        // The trait's reward_auto is the f32 network's own: the same checks, the same kind.
        let mut a = f.clone();
        let mut b = f;
        assert_eq!(
            Learner::reward_auto(&mut a, 1),
            DefaultNetwork::reward_auto(&mut b, 1)
        );
        assert_eq!(a.checksum(), b.checksum());
        assert_eq!(Learner::reward_auto(&mut a, 2), Err(Error::ObjectRange));
        let mut q = q;
        assert_eq!(Learner::reward_auto(&mut q, 2), Err(Error::ObjectRange));
    }
}
