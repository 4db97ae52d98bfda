//! The state invariants: what every reachable state satisfies, whatever the inputs.
//!
//! Every value that stepping or learning changes is finite and inside its documented bound
//! (`config::bounds`, or the range the paper fixes), in f32 or in the fixed-point formats
//! (the same bounds, converted exactly; integers are finite by construction, and the checks
//! are the ranges, which a wrapped value would leave). Each network's field list
//! (`crate::fields`) states every bound once, beside the field: each network's
//! `check_invariants` and `persist`'s loads follow it. The soak test, the fuzz targets and the call-sequence test
//! check them after every call, and `persist` refuses a blob whose values break them (a blob
//! with a valid CRC can still have been crafted).

use crate::network::NO_TARGET;

/// The largest charge leak any CL setting gives (Sec. III.C: CL in [0, 3]).
pub const LEAK_MAX: f32 = 3.0;

/// Which invariant a state breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Violation {
    /// A membrane potential v is not finite, below `bounds::V_FLOOR` or at/above `V_PEAK`.
    Potential,
    /// A recovery variable u is not finite or beyond `bounds::U`.
    Recovery,
    /// An activation charge is not finite or outside [0, `bounds::CHARGE`].
    Charge,
    /// A readout weight is not finite or beyond `bounds::READOUT`.
    Readout,
    /// An output is not finite or beyond `bounds::OUTPUT`.
    Output,
    /// The charge leak is not finite or outside [0, `LEAK_MAX`].
    Leak,
    /// Omega(IN) or Omega(OUT) is not finite or outside [0, 100].
    Ambiguity,
    /// The target is neither unknown nor an object in use.
    Target,
    /// The peak charge statistic is not finite or outside [0, `bounds::CHARGE`].
    PeakCharge,
    /// An STO sum of `rule::bits::REACH_AMBIGUITY` is out of its bound: in f32 not finite or
    /// beyond `bounds::OUTPUT`; in fixed point beyond +-2^30 (Q23.8;
    /// `rule::accumulate_input` halves the sums before one leaves it).
    InputSum,
    /// The stored configuration is not one init accepts (object count, setting, rule bits,
    /// parameter or seed), or the excitatory count exceeds the neurons.
    Config,
}

impl core::fmt::Display for Violation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let what = match self {
            Violation::Potential => "a membrane potential is out of its bounds",
            Violation::Recovery => "a recovery variable is out of its bounds",
            Violation::Charge => "an activation charge is out of its bounds",
            Violation::Readout => "a readout weight is out of its bounds",
            Violation::Output => "an output is out of its bounds",
            Violation::Leak => "the charge leak is out of its bounds",
            Violation::Ambiguity => "an ambiguity is out of [0, 100]",
            Violation::Target => "the target is not an object in use",
            Violation::PeakCharge => "the peak charge is out of its bounds",
            Violation::InputSum => "a reach sum of the inputs is out of its bounds",
            Violation::Config => "the stored configuration is out of range",
        };
        f.write_str(what)
    }
}

impl core::error::Error for Violation {}

/// The stored target: unknown, or an object in use.
pub(crate) fn target_ok(target: i32, n_objects: usize) -> bool {
    target == NO_TARGET || usize::try_from(target).is_ok_and(|t| t < n_objects)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ambiguity::OMEGA_MAX_Q;
    use crate::config::bounds;
    use crate::q::{CHARGE_FRAC, CHARGE_Q, READOUT_Q, U_Q, V_FLOOR_Q, V_PEAK_Q};
    use crate::{Config, FixedNetwork, Network};

    type Small = Network<24, 2, 4, 4>;
    type Spoil = fn(&mut Small);

    #[test]
    fn a_fresh_network_holds_and_each_violation_is_seen() {
        let net = Small::new(&Config::default()).unwrap();
        assert_eq!(net.check_invariants(), Ok(()));
        let cases: [(Spoil, Violation); 9] = [
            (|n| n.neurons.v[3] = f32::NAN, Violation::Potential),
            (|n| n.neurons.u[0] = 2.0 * bounds::U, Violation::Recovery),
            (|n| n.charges[5] = -1.0, Violation::Charge),
            (
                |n| n.readout.weights[(1, 2)] = f32::INFINITY,
                Violation::Readout,
            ),
            (|n| n.readout.out[0] = f32::NAN, Violation::Output),
            (|n| n.leak = 3.5, Violation::Leak),
            (|n| n.omega_out = 101.0, Violation::Ambiguity),
            (
                |n| n.shell.stats.peak_charge = f32::NAN,
                Violation::PeakCharge,
            ),
            (|n| n.shell.target = 2, Violation::Target),
        ];
        for (spoil, expected) in cases {
            let mut n = net.clone();
            spoil(&mut n);
            assert_eq!(n.check_invariants(), Err(expected));
        }
    }

    type SpoilQ = fn(&mut FixedNetwork<150, 8>);

    #[test]
    fn a_fresh_fixed_network_holds_and_each_violation_is_seen() {
        let net = FixedNetwork::<150, 8>::new(&Config::default()).unwrap();
        assert_eq!(net.check_invariants(), Ok(()));
        let cases: [(SpoilQ, Violation); 10] = [
            (|n| n.v[3] = V_PEAK_Q, Violation::Potential),
            (|n| n.u[0] = U_Q + 1, Violation::Recovery),
            (|n| n.charges[5] = CHARGE_Q + 1, Violation::Charge),
            (|n| n.weights[2][1] = -READOUT_Q - 1, Violation::Readout),
            (|n| n.leak = (3 << CHARGE_FRAC) + 1, Violation::Leak),
            (|n| n.omega_out = OMEGA_MAX_Q + 1, Violation::Ambiguity),
            (
                |n| n.shell.stats.peak_charge = u32::MAX,
                Violation::PeakCharge,
            ),
            (|n| n.input_sum[1] = i32::MIN, Violation::InputSum),
            (|n| n.shell.target = 2, Violation::Target),
            (|n| n.v[0] = V_FLOOR_Q - 1, Violation::Potential),
        ];
        for (spoil, expected) in cases {
            let mut n = net.clone();
            spoil(&mut n);
            assert_eq!(n.check_invariants(), Err(expected));
        }
    }
}
