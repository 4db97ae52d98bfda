//! Learning-rule options beyond the paper. Each is one documented switch; with none set
//! (the default) the network is the paper-faithful model, bit for bit.
//!
//! Why they exist (PAPER-NOTES, "What the rule does when taken literally"): the subtractive
//! leak lets the charge of fast-firing neurons grow without bound, so the charge stops
//! telling one reach from the next; a constant LR only rescales W_o; and with more than two
//! objects the PosKnown/NegKnown tables push every row but one down, so the outputs drift
//! negative. Each option attacks one of these, and every one stays online, reward-driven
//! (no per-step target signal), allocation-free and bit-exact across targets.

/// The options, as bits of `Config::rule` (and `alsm_config_t::rule`).
pub mod bits {
    /// Multiplicative charge decay instead of the subtractive leak:
    /// ACh(t+1) = ACh(t) (1 - DECAY_PER_UNIT_LEAK * CL) + Cu * spike. The charge becomes a
    /// trace of recent firing with time constant 1 / (DECAY_PER_UNIT_LEAK * CL) steps (1 s
    /// at CL = 1, 333 ms at CL = 3), bounded by Cu / (DECAY_PER_UNIT_LEAK * CL) whatever the
    /// firing rate. At CL = 0 it does not decay, as the paper's L0.
    pub const DECAY_LEAK: u32 = 1 << 0;
    /// The charge of every neuron is set to 0 after each reward, so that the next update
    /// credits only what fired during the next reach.
    pub const RESET_CHARGE: u32 = 1 << 1;
    /// The update uses ACh / max(ACh) instead of ACh, so that its size does not depend on
    /// how large the charges have grown (eq. 4's direction, bounded step).
    pub const NORMALISED_UPDATE: u32 = 1 << 2;
    /// PosKnown and NegKnown use Cr minus its mean over the objects in use, so that every
    /// neuron's weights to the outputs keep their sum and the rows cannot all drift
    /// negative. AllNeg keeps the paper's table (centring it would make it a no-op).
    pub const CENTRED_READOUT: u32 = 1 << 3;
    /// Omega(IN) is measured on the STO summed since the last reward, not on the last
    /// step's STO: at the end of a smooth reach the hand has almost stopped and the
    /// instantaneous Omega(IN) is a ratio of two vanishing speeds (PAPER-NOTES).
    pub const REACH_AMBIGUITY: u32 = 1 << 4;
    /// Every option.
    pub const ALL: u32 =
        DECAY_LEAK | RESET_CHARGE | NORMALISED_UPDATE | CENTRED_READOUT | REACH_AMBIGUITY;
}

/// Charge lost per step per unit of CL under `bits::DECAY_LEAK`: 0.1 % per unit.
/// Chosen so that CL's range [0, 3] spans time constants from a whole 1 s reach down to
/// a third of one.
pub const DECAY_PER_UNIT_LEAK: f32 = 0.001;

/// The options of a network, as a bit set that any `u32` can hold (unknown bits are
/// refused by `Config::validate`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rule(pub u32);

impl Rule {
    /// The paper-faithful rule: no option.
    pub const PAPER: Rule = Rule(0);

    pub fn has(self, bit: u32) -> bool {
        self.0 & bit != 0
    }

    /// True when only known bits are set.
    pub fn is_valid(self) -> bool {
        self.0 & !bits::ALL == 0
    }
}

/// One neuron's charge update under `bits::DECAY_LEAK` (the multiplicative counterpart of
/// `charge::update`), with the same floor and saturation.
#[inline]
pub fn decay_update(charge: f32, spiked: f32, charge_unit: f32, leak: f32) -> f32 {
    let keep = 1.0 - DECAY_PER_UNIT_LEAK * leak;
    (charge * keep + charge_unit * spiked).clamp(0.0, crate::config::bounds::CHARGE)
}

/// Subtracts from the first `n` entries of `cr` their mean (`bits::CENTRED_READOUT`).
pub fn centre(cr: &mut [f32], n: usize) {
    let n = n.min(cr.len());
    if n == 0 {
        return;
    }
    let mean = cr[..n].iter().sum::<f32>() / n as f32;
    cr[..n].iter_mut().for_each(|c| *c -= mean);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_is_multiplicative_and_bounded() {
        // CL = 1: keep 0.999 of the charge.
        assert_eq!(decay_update(1000.0, 0.0, 30.0, 1.0), 999.0);
        assert_eq!(decay_update(0.0, 1.0, 30.0, 3.0), 30.0);
        // A neuron firing every step settles at Cu / (0.001 * CL) = 10,000 at CL = 3.
        let mut c = 0.0;
        for _ in 0..100_000 {
            c = decay_update(c, 1.0, 30.0, 3.0);
        }
        assert!((c - 10_000.0).abs() < 1.0, "{c}");
        // CL = 0 does not decay.
        assert_eq!(decay_update(5.0, 0.0, 30.0, 0.0), 5.0);
    }

    #[test]
    fn centring_keeps_the_sum_at_zero() {
        // PosKnown for 4 objects: (0.1, -0.1, -0.1, -0.1) has mean -0.05.
        let mut cr = [0.1, -0.1, -0.1, -0.1, 0.0];
        centre(&mut cr, 4);
        let want = [0.15, -0.05, -0.05, -0.05, 0.0];
        for (c, w) in cr.iter().zip(want) {
            assert!((c - w).abs() < 1e-7);
        }
    }

    #[test]
    fn unknown_bits_are_invalid() {
        assert!(Rule(bits::ALL).is_valid());
        assert!(!Rule(1 << 31).is_valid());
        assert!(Rule::PAPER.is_valid() && !Rule::PAPER.has(bits::DECAY_LEAK));
    }
}
