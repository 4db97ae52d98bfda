//! The state invariants: what every reachable state satisfies, whatever the inputs.
//!
//! Every value that stepping or learning changes is finite and inside its documented bound
//! (`config::bounds`, or the range the paper fixes). The soak test, the fuzz targets and the
//! call-sequence test check them after every call, and `persist` refuses a blob whose values
//! break them (a blob with a valid CRC can still have been crafted).

use crate::ambiguity::OMEGA_MAX;
use crate::config::{bounds, V_PEAK};
use crate::network::{Network, NO_TARGET};
use crate::reservoir::Tables;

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
}

/// v: finite, in [V_FLOOR, V_PEAK) (a neuron reaching V_PEAK is reset in the same step).
pub fn potential_ok(v: f32) -> bool {
    (bounds::V_FLOOR..V_PEAK).contains(&v)
}

/// u: finite, in [-U, U].
pub fn recovery_ok(u: f32) -> bool {
    (-bounds::U..=bounds::U).contains(&u)
}

/// Activation charge (and its peak): finite, in [0, CHARGE].
pub fn charge_ok(c: f32) -> bool {
    (0.0..=bounds::CHARGE).contains(&c)
}

/// A readout weight: finite, in [-READOUT, READOUT].
pub fn readout_ok(w: f32) -> bool {
    (-bounds::READOUT..=bounds::READOUT).contains(&w)
}

/// An output: finite, in [-OUTPUT, OUTPUT].
pub fn output_ok(o: f32) -> bool {
    (-bounds::OUTPUT..=bounds::OUTPUT).contains(&o)
}

/// The charge leak: finite, in [0, LEAK_MAX].
pub fn leak_ok(l: f32) -> bool {
    (0.0..=LEAK_MAX).contains(&l)
}

/// Omega: finite, in [0, 100].
pub fn omega_ok(w: f32) -> bool {
    (0.0..=OMEGA_MAX).contains(&w)
}

/// The stored target: unknown, or an object in use.
pub fn target_ok(target: i32, n_objects: usize) -> bool {
    target == NO_TARGET || usize::try_from(target).is_ok_and(|t| t < n_objects)
}

/// Checks a whole list with one predicate.
fn all(values: &[f32], ok: fn(f32) -> bool, violation: Violation) -> Result<(), Violation> {
    if values.iter().all(|&x| ok(x)) {
        Ok(())
    } else {
        Err(violation)
    }
}

impl<const N: usize, const M: usize, const F: usize, const FI: usize, T: Tables<N, M, F, FI>>
    Network<N, M, F, FI, T>
{
    /// Checks every invariant of the learned and stepped state (the fixed reservoir is not
    /// checked: it is rebuilt from the seed). Returns the first one broken.
    pub fn check_invariants(&self) -> Result<(), Violation> {
        all(&self.neurons.v, potential_ok, Violation::Potential)?;
        all(&self.neurons.u, recovery_ok, Violation::Recovery)?;
        all(&self.charges, charge_ok, Violation::Charge)?;
        all(
            self.readout.weights.as_slice(),
            readout_ok,
            Violation::Readout,
        )?;
        all(self.readout.out.as_slice(), output_ok, Violation::Output)?;
        all(&[self.leak], leak_ok, Violation::Leak)?;
        all(
            &[self.omega_in, self.omega_out],
            omega_ok,
            Violation::Ambiguity,
        )?;
        all(&[self.stats.peak_charge], charge_ok, Violation::PeakCharge)?;
        if !target_ok(self.target, self.n_objects()) {
            return Err(Violation::Target);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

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
            (|n| n.stats.peak_charge = f32::NAN, Violation::PeakCharge),
            (|n| n.target = 2, Violation::Target),
        ];
        for (spoil, expected) in cases {
            let mut n = net.clone();
            spoil(&mut n);
            assert_eq!(n.check_invariants(), Err(expected));
        }
    }
}
