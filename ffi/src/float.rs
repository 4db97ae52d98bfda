//! The calls of the entry points that build or change a network ([`Entry`]), and the f32
//! network's, out of line.
//!
//! The f32 network's init, step, reward and invariant check (of `alsm_verify`, which
//! `alsm_reward` runs) are never inlined into the C entry points: the
//! f32 code then stays out of the entry points' own code, so that their fixed-point paths
//! call no soft-float routine on a core without an FPU (tests/firmware.rs checks the call
//! graph of the Cortex-M0 image, which enters the f32 network only through this module's
//! functions), and do not carry the f32 code's stack frames (`alsm_init` would otherwise
//! hold the f32 init's 1.2 KiB of temporaries while it runs the fixed-point init).

use crate::flash::{FlashFixedNetwork, FlashNetwork};
use alsm::readout::Reward;
use alsm::{Config, Error, Learner, Violation};

/// What the entry points call to build or change a network, on either arithmetic: the
/// [`Learner`] calls, with the f32 network's costly ones out of line (see the module docs).
pub(crate) trait Entry: Learner {
    fn enter_init(&mut self, config: &Config) -> Result<(), Error>;
    fn enter_step(&mut self, sto: &[f32]) -> Result<(), Error>;
    fn enter_auto_reward(&self, correct: usize) -> Reward;
    fn enter_reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error>;
    fn enter_check_invariants(&self) -> Result<(), Violation>;
}

impl Entry for FlashNetwork {
    fn enter_init(&mut self, config: &Config) -> Result<(), Error> {
        init(self, config)
    }
    fn enter_step(&mut self, sto: &[f32]) -> Result<(), Error> {
        step(self, sto)
    }
    fn enter_auto_reward(&self, correct: usize) -> Reward {
        auto_reward(self, correct)
    }
    fn enter_reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        reward(self, kind, correct)
    }
    fn enter_check_invariants(&self) -> Result<(), Violation> {
        check_invariants(self)
    }
}

/// The fixed-point network's calls are its own (its step and reward are out of line
/// themselves, and integer only).
impl Entry for FlashFixedNetwork {
    fn enter_init(&mut self, config: &Config) -> Result<(), Error> {
        self.init(config)
    }
    fn enter_step(&mut self, sto: &[f32]) -> Result<(), Error> {
        self.step(sto)
    }
    fn enter_auto_reward(&self, correct: usize) -> Reward {
        self.auto_reward(correct)
    }
    fn enter_reward(&mut self, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
        self.reward(kind, correct)
    }
    fn enter_check_invariants(&self) -> Result<(), Violation> {
        self.check_invariants()
    }
}

#[inline(never)]
fn init(net: &mut FlashNetwork, config: &Config) -> Result<(), Error> {
    net.init(config)
}

#[inline(never)]
fn step(net: &mut FlashNetwork, sto: &[f32]) -> Result<(), Error> {
    net.step(sto)
}

#[inline(never)]
fn auto_reward(net: &FlashNetwork, correct: usize) -> Reward {
    net.auto_reward(correct)
}

#[inline(never)]
fn reward(net: &mut FlashNetwork, kind: Reward, correct: Option<usize>) -> Result<(), Error> {
    net.reward(kind, correct)
}

#[inline(never)]
fn check_invariants(net: &FlashNetwork) -> Result<(), Violation> {
    net.check_invariants()
}
