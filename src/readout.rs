//! The readout: the output OUT (eq. 8) and reward learning (eq. 2-4) with the Cr tables.
//!
//! W_o is an M x N `nalgebra` matrix, stored column-major, so the weights of one neuron to
//! every output are contiguous: adding the columns of the neurons that fired is eq. 8, and
//! eq. 4 is one rank-1 update (`ger`). Rows of objects not in use stay unused.

use crate::config::bounds;
use nalgebra::{SMatrix, SVector, SVectorView};

/// The three reward kinds of Sec. II.B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reward {
    /// The prediction was right: Cr(i) = 0.1, Cr(j) = -0.1 for j != i.
    PosKnown,
    /// The prediction was wrong: Cr(i) = 0.05, Cr(j) = -0.1 for j != i.
    NegKnown,
    /// All outputs are negative: Cr = 0.1 for every output.
    AllNeg,
}

/// Cr of Sec. II.B, for `n_objects` outputs in use and the correct object `correct`.
/// Entries past `n_objects` are 0, so unused rows never change.
pub fn correction<const M: usize>(
    kind: Reward,
    correct: usize,
    n_objects: usize,
) -> SVector<f32, M> {
    let mut cr = SVector::<f32, M>::zeros();
    for (k, c) in cr.iter_mut().enumerate().take(n_objects) {
        *c = match kind {
            Reward::AllNeg => 0.1,
            Reward::PosKnown if k == correct => 0.1,
            Reward::NegKnown if k == correct => 0.05,
            Reward::PosKnown | Reward::NegKnown => -0.1,
        };
    }
    cr
}

/// The learned readout weights and the accumulated output.
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Readout<const N: usize, const M: usize> {
    /// W_o: weights[(k, j)] from neuron j to output k.
    pub weights: SMatrix<f32, M, N>,
    /// OUT (eq. 8), since the last reward.
    pub out: SVector<f32, M>,
}

impl<const N: usize, const M: usize> Readout<N, M> {
    /// Eq. 8 for one step: OUT += W_o * spikes, over the neurons that fired (index order).
    pub fn accumulate(&mut self, fired: &[u16]) {
        for &j in fired {
            self.add(j as usize);
        }
        self.saturate();
    }

    /// OUT += W_o column j (ignored when j >= N): one spike of eq. 8.
    #[inline]
    pub(crate) fn add(&mut self, j: usize) {
        if j < N {
            self.out += self.weights.column(j);
        }
    }

    /// Clamps OUT to +-`bounds::OUTPUT`, as `accumulate` does after its spikes.
    #[inline]
    pub(crate) fn saturate(&mut self) {
        self.out
            .iter_mut()
            .for_each(|o| *o = o.clamp(-bounds::OUTPUT, bounds::OUTPUT));
    }

    /// Scales OUT by `keep` (`rule::bits::LEAKY_OUTPUT`).
    pub fn decay(&mut self, keep: f32) {
        self.out.iter_mut().for_each(|o| *o *= keep);
    }

    /// Eq. 4: W_o += rate * Cr * ACh^T, where rate = eta * LR; then OUT is reset to 0
    /// (Sec. III.B: "OUT is initialized at 0 when the reward function is activated").
    pub fn learn(&mut self, cr: &SVector<f32, M>, rate: f32, charges: &[f32; N]) {
        let ach = SVectorView::<f32, N>::from_slice(charges);
        self.weights.ger(rate, cr, &ach, 1.0);
        self.weights
            .iter_mut()
            .for_each(|w| *w = w.clamp(-bounds::READOUT, bounds::READOUT));
        self.out.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cr_tables_match_the_paper() {
        let pos = correction::<4>(Reward::PosKnown, 1, 3);
        assert_eq!(pos.as_slice(), &[-0.1, 0.1, -0.1, 0.0]);
        let neg = correction::<4>(Reward::NegKnown, 2, 3);
        assert_eq!(neg.as_slice(), &[-0.1, -0.1, 0.05, 0.0]);
        let all = correction::<4>(Reward::AllNeg, 0, 3);
        assert_eq!(all.as_slice(), &[0.1, 0.1, 0.1, 0.0]);
    }

    #[test]
    fn eq4_by_hand() {
        let mut r = Readout::<3, 2> {
            weights: SMatrix::<f32, 2, 3>::zeros(),
            out: SVector::<f32, 2>::new(5.0, -1.0),
        };
        // eta * LR = 0.01 * 1, Cr = PosKnown for object 0, ACh = (30, 0, 60).
        let cr = correction::<2>(Reward::PosKnown, 0, 2);
        r.learn(&cr, 0.01, &[30.0, 0.0, 60.0]);
        // W(0, j) = 0.01 * 0.1 * ACh(j) = (0.03, 0, 0.06); W(1, j) = -(0.03, 0, 0.06).
        let expect = [[0.03f32, 0.0, 0.06], [-0.03, 0.0, -0.06]];
        for (k, row) in expect.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                assert!((r.weights[(k, j)] - e).abs() < 1e-7, "W({k},{j})");
            }
        }
        assert_eq!(r.out.as_slice(), &[0.0, 0.0], "OUT is reset by a reward");
    }

    #[test]
    fn eq8_adds_the_columns_of_the_neurons_that_fired() {
        let mut r = Readout::<3, 2> {
            weights: SMatrix::<f32, 2, 3>::new(1.0, 2.0, 3.0, 10.0, 20.0, 30.0),
            out: SVector::<f32, 2>::zeros(),
        };
        r.accumulate(&[0, 2]);
        assert_eq!(r.out.as_slice(), &[4.0, 40.0]);
        r.accumulate(&[1, 7]); // 7 is out of range and ignored
        assert_eq!(r.out.as_slice(), &[6.0, 60.0]);
    }

    #[test]
    fn weights_saturate() {
        let mut r = Readout::<1, 1> {
            weights: SMatrix::<f32, 1, 1>::new(bounds::READOUT),
            out: SVector::<f32, 1>::zeros(),
        };
        r.learn(&correction::<1>(Reward::AllNeg, 0, 1), 1.0, &[1e7]);
        assert_eq!(r.weights[(0, 0)], bounds::READOUT);
    }
}
