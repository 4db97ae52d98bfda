//! The fields of a network's state, listed once per network, and what that list drives:
//! the state section of a saved blob (`crate::persist`), the invariants
//! (`crate::invariant`) and the checksum.
//!
//! Each network lists its fields in blob order ([`Fields::fields`]), each with how much of it
//! a blob holds ([`Extent`]), the bound every value keeps ([`Check`]) and the part of the
//! checksum it enters ([`Sum`]). A visitor ([`Visit`]) walks the list: to write the values,
//! to read and check them, to check them in a live state, or to hash them.

use crate::invariant::Violation;
use crate::learner::Learner;
use crate::network::Fnv;
use crate::persist::{Reader, Writer};
use core::ops::{Bound, RangeBounds};

/// A value of the state: saved little-endian and hashed by its bit pattern. A plain value
/// (`bytemuck::Pod`), so that a slice of them can be read as bytes.
pub(crate) trait Scalar: Copy + PartialOrd + Default + bytemuck::Pod {
    fn write(self, w: &mut Writer<'_>);
    fn read(r: &mut Reader<'_>) -> Self;
    fn hash(self, h: &mut Fnv);
    /// Feeds the little-endian bytes to a CRC.
    fn digest(self, d: &mut Digest<'_>);
    /// Feeds the little-endian bytes of every value to a CRC, in order. On a little-endian
    /// target the values' memory is their little-endian bytes, so the CRC takes the slice in
    /// one update. Value by value, the calls and the byte copies cost more than the CRC's own
    /// table steps (a third of `alsm_reward` on the M0, which computes this CRC twice).
    fn digest_all(values: &[Self], d: &mut Digest<'_>) {
        if cfg!(target_endian = "little") {
            // Inlined: the CRC's loop then runs over a slice of known length (the readout).
            d.update(bytemuck::cast_slice(values));
        } else {
            values.iter().for_each(|&x| x.digest(d));
        }
    }
}

/// One CRC update of a single value's bytes, out of line: the CRC's table loop is then in the
/// image once, not inlined into every value's digest.
#[inline(never)]
fn update(d: &mut Digest<'_>, bytes: &[u8]) {
    d.update(bytes);
}

/// The CRC-32 of the slow-changing part of a state (`crate::persist::CRC32`).
pub(crate) type Digest<'a> = crc::Digest<'a, u32>;

macro_rules! scalar {
    ($($t:ty => $bits:ty, $hash:ident;)*) => {$(
        impl Scalar for $t {
            fn write(self, w: &mut Writer<'_>) {
                w.bytes(self.to_le_bytes());
            }
            fn read(r: &mut Reader<'_>) -> Self {
                <$t>::from_le_bytes(r.bytes())
            }
            fn hash(self, h: &mut Fnv) {
                h.$hash(self as $bits);
            }
            fn digest(self, d: &mut Digest<'_>) {
                update(d, &self.to_le_bytes());
            }
        }
    )*};
}

// Integers hash their two's-complement bits: i32 and u32 as a 32-bit word, i64 and u64 as
// two.
scalar! {
    u32 => u32, u32;
    i32 => u32, u32;
    u64 => u64, u64;
    i64 => u64, u64;
}

impl Scalar for f32 {
    fn write(self, w: &mut Writer<'_>) {
        w.bytes(self.to_bits().to_le_bytes());
    }
    fn read(r: &mut Reader<'_>) -> Self {
        f32::from_bits(u32::from_le_bytes(r.bytes()))
    }
    fn hash(self, h: &mut Fnv) {
        h.u32(self.to_bits());
    }
    fn digest(self, d: &mut Digest<'_>) {
        update(d, &self.to_bits().to_le_bytes());
    }
}

/// A field of the state seen as its values: a scalar, an array, or a matrix (W_o), neuron by
/// neuron.
pub(crate) trait Cells {
    type Item: Scalar;
    /// How many values the field has.
    const LEN: usize;
    fn cells(&self) -> &[Self::Item];
    fn cells_mut(&mut self) -> &mut [Self::Item];
}

/// One `Cells` impl: `$ty`'s values are `$view` (and `$view_mut`) of `$s`, the field.
macro_rules! cells {
    ($(#[$doc:meta])* [$($generics:tt)*] $ty:ty => $item:ty, $len:expr, |$s:ident| $view:expr, $view_mut:expr) => {
        $(#[$doc])*
        impl<$($generics)*> Cells for $ty {
            type Item = $item;
            const LEN: usize = $len;
            fn cells(&self) -> &[$item] {
                let $s = self;
                $view
            }
            fn cells_mut(&mut self) -> &mut [$item] {
                let $s = self;
                $view_mut
            }
        }
    };
}

cells!(
    /// A scalar field: one value.
    [X: Scalar] X => X, 1, |s| core::slice::from_ref(s), core::slice::from_mut(s)
);
cells!(
    /// One value per neuron (or per object).
    [X: Scalar, const K: usize] [X; K] => X, K, |s| s.as_slice(), s.as_mut_slice()
);
cells!(
    /// W_o of the fixed-point network, `[neuron][object]`.
    [X: Scalar, const M: usize, const N: usize] [[X; M]; N] => X, M * N,
    |s| s.as_flattened(), s.as_flattened_mut()
);
cells!(
    /// W_o (M x N, column-major: neuron by neuron) and OUT (M x 1) of the f32 network.
    [const R: usize, const C: usize] nalgebra::SMatrix<f32, R, C> => f32, R * C,
    |s| s.as_slice(), s.as_mut_slice()
);

/// How many of a field's values a blob holds (the invariants and the checksum take them all).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Extent {
    /// Every value: a scalar, or one per neuron.
    All,
    /// One per object in use: the first n of M.
    Objects,
    /// A matrix stored neuron by neuron, `stride` (M) values per neuron: the first n of each.
    Rows(usize),
}

impl Extent {
    /// The indices of the values a blob holds of a field of `len` values, for `n` objects.
    fn indices(self, len: usize, n: usize) -> impl Iterator<Item = usize> {
        let (rows, stride, take) = match self {
            Extent::All => (1, len, len),
            Extent::Objects => (1, len, n.min(len)),
            Extent::Rows(stride) => (len.checked_div(stride).unwrap_or(0), stride, n.min(stride)),
        };
        (0..rows).flat_map(move |j| (0..take).map(move |k| j * stride + k))
    }
}

/// The bound every value of a field keeps.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Check<X> {
    /// Any value (integers that wrap or saturate by design, counters).
    Any,
    /// A range; a NaN is outside every range.
    Within((Bound<X>, Bound<X>), Violation),
    /// A predicate of the value and the number of objects in use (the target).
    With(fn(X, usize) -> bool, Violation),
}

impl<X: Scalar> Check<X> {
    /// None when `x` keeps the bound with `n` objects in use, else what it breaks.
    fn broken(&self, x: X, n: usize) -> Option<Violation> {
        match self {
            Check::Any => None,
            Check::Within(range, v) => (!range.contains(&x)).then_some(*v),
            Check::With(ok, v) => (!ok(x, n)).then_some(*v),
        }
    }
}

/// The part of the checksum a field enters (hashed in this order, each part in list order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sum {
    /// Not hashed.
    No,
    /// First: the dynamics (v, u, recurrent drive, charges, W_o, OUT).
    Dynamics,
    /// Then the learning state and counters.
    Learning,
    /// Last, and only under `rule::bits::REACH_AMBIGUITY`: the reach sums.
    Reach,
}

/// One field of a network `Net`: where it is, and how it is saved, checked and hashed.
pub(crate) struct Field<Net, C: Cells> {
    pub(crate) get: fn(&Net) -> &C,
    pub(crate) get_mut: fn(&mut Net) -> &mut C,
    pub(crate) extent: Extent,
    pub(crate) check: Check<C::Item>,
    pub(crate) sum: Sum,
    /// Changed only by init, load and reward: covered by [`slow_crc`].
    pub(crate) slow: bool,
}

impl<Net, C: Cells> Field<Net, C> {
    /// The field at `get` (`get_mut`): all of it in a blob, any value, not hashed.
    pub(crate) fn at(get: fn(&Net) -> &C, get_mut: fn(&mut Net) -> &mut C) -> Self {
        Field {
            get,
            get_mut,
            extent: Extent::All,
            check: Check::Any,
            sum: Sum::No,
            slow: false,
        }
    }
    /// The blob holds this much of it.
    pub(crate) fn extent(self, extent: Extent) -> Self {
        Field { extent, ..self }
    }
    /// Every value lies in `range`, else the state breaks `violation`.
    pub(crate) fn within(self, range: impl RangeBounds<C::Item>, violation: Violation) -> Self {
        let range = (range.start_bound().cloned(), range.end_bound().cloned());
        Field {
            check: Check::Within(range, violation),
            ..self
        }
    }
    /// Every value satisfies `ok(value, objects in use)`, else the state breaks `violation`.
    pub(crate) fn with(self, ok: fn(C::Item, usize) -> bool, violation: Violation) -> Self {
        Field {
            check: Check::With(ok, violation),
            ..self
        }
    }
    /// The field enters this part of the checksum.
    pub(crate) fn sum(self, sum: Sum) -> Self {
        Field { sum, ..self }
    }
    /// Only init, load and reward change the field: it is covered by [`slow_crc`].
    pub(crate) fn slow(self) -> Self {
        Field { slow: true, ..self }
    }
}

/// `Field::at` for the field at this path of `Self` (inside a [`Fields::fields`] impl).
macro_rules! at {
    ($($path:ident).+) => {
        $crate::fields::Field::at(|n: &Self| &n.$($path).+, |n: &mut Self| &mut n.$($path).+)
    };
}
pub(crate) use at;

/// What walks a network's field list.
pub(crate) trait Visit<Net> {
    /// Why a walk stops early.
    type Stop;
    fn field<C: Cells>(&mut self, field: Field<Net, C>) -> Result<(), Self::Stop>;
}

/// A network's state as a list of fields, in blob order.
pub(crate) trait Fields: Learner {
    /// The number of objects in use.
    fn objects(&self) -> usize {
        self.n_objects()
    }
    /// Whether the reach sums enter the checksum: only when `rule::bits::REACH_AMBIGUITY` is
    /// in use, so that the paper rule's checksums stay those of earlier versions.
    fn sums_reach(&self) -> bool {
        self.config().rule.has(crate::rule::bits::REACH_AMBIGUITY)
    }
    /// What init sets and no blob holds (the configuration, the reservoir's scalars, the
    /// arithmetic's own scales), fed to the CRC of [`slow_crc`].
    fn digest_built(&self, d: &mut Digest<'_>);
    /// Walks every field, in blob order.
    fn fields<V: Visit<Self>>(v: &mut V) -> Result<(), V::Stop>;
}

/// Writes the blob's share of every field.
pub(crate) struct Save<'a, 'w, Net> {
    pub(crate) net: &'a Net,
    pub(crate) w: &'a mut Writer<'w>,
    pub(crate) n: usize,
}

impl<Net> Visit<Net> for Save<'_, '_, Net> {
    type Stop = core::convert::Infallible;
    fn field<C: Cells>(&mut self, f: Field<Net, C>) -> Result<(), Self::Stop> {
        let cells = (f.get)(self.net).cells();
        for i in f.extent.indices(C::LEN, self.n) {
            if let Some(&x) = cells.get(i) {
                x.write(self.w);
            }
        }
        Ok(())
    }
}

/// Reads the blob's share of every field, refusing a value out of its bound; stores the
/// values into `net` when it is given.
pub(crate) struct Load<'a, 'r, Net> {
    pub(crate) net: Option<&'a mut Net>,
    pub(crate) r: &'a mut Reader<'r>,
    pub(crate) n: usize,
}

impl<Net> Visit<Net> for Load<'_, '_, Net> {
    type Stop = crate::PersistError;
    fn field<C: Cells>(&mut self, f: Field<Net, C>) -> Result<(), Self::Stop> {
        let mut cells = self
            .net
            .as_deref_mut()
            .map(|net| (f.get_mut)(net).cells_mut());
        for i in f.extent.indices(C::LEN, self.n) {
            let x = C::Item::read(self.r);
            if f.check.broken(x, self.n).is_some() {
                return Err(crate::PersistError::Corrupt);
            }
            if let Some(c) = cells.as_deref_mut().and_then(|c| c.get_mut(i)) {
                *c = x;
            }
        }
        Ok(())
    }
}

/// Checks every value of every field of a live state against its bound.
pub(crate) struct Invariants<'a, Net> {
    pub(crate) net: &'a Net,
    pub(crate) n: usize,
}

impl<Net> Visit<Net> for Invariants<'_, Net> {
    type Stop = Violation;
    fn field<C: Cells>(&mut self, f: Field<Net, C>) -> Result<(), Violation> {
        match first_broken((f.get)(self.net).cells(), &f.check, self.n) {
            Some(v) => Err(v),
            None => Ok(()),
        }
    }
}

/// The bound the first of `cells` breaks, if any. Out of line, so that a firmware image (which
/// links `alsm_verify`) holds one loop per scalar type rather than one per field.
#[inline(never)]
fn first_broken<X: Scalar>(cells: &[X], check: &Check<X>, n: usize) -> Option<Violation> {
    cells.iter().find_map(|&x| check.broken(x, n))
}

/// Hashes every value of the fields of one part of the checksum. The values of a
/// one-per-object field past the `n` objects in use (OUT accumulates them, nothing reads
/// them, no blob holds them) are hashed as 0, so that a restored state has the checksum of
/// the state it was saved from.
struct Hash<'a, Net> {
    net: &'a Net,
    h: Fnv,
    part: Sum,
    n: usize,
}

impl<Net> Visit<Net> for Hash<'_, Net> {
    type Stop = core::convert::Infallible;
    fn field<C: Cells>(&mut self, f: Field<Net, C>) -> Result<(), Self::Stop> {
        if f.sum == self.part {
            let in_use = match f.extent {
                Extent::Objects => self.n,
                _ => C::LEN,
            };
            for (i, &x) in (f.get)(self.net).cells().iter().enumerate() {
                let x = if i < in_use { x } else { C::Item::default() };
                x.hash(&mut self.h);
            }
        }
        Ok(())
    }
}

/// Feeds every value of the slow fields to a CRC.
struct Slow<'a, 'd, Net> {
    net: &'a Net,
    d: &'a mut Digest<'d>,
}

impl<Net> Visit<Net> for Slow<'_, '_, Net> {
    type Stop = core::convert::Infallible;
    fn field<C: Cells>(&mut self, f: Field<Net, C>) -> Result<(), Self::Stop> {
        if f.slow {
            C::Item::digest_all((f.get)(self.net).cells(), self.d);
        }
        Ok(())
    }
}

/// The CRC-32 of everything that only init, load and reward change: what init built
/// ([`Fields::digest_built`]), then the slow fields of the list (the readout weights, all
/// of them, and the reward counters), in list order.
pub(crate) fn slow_crc<Net: Fields>(net: &Net) -> u32 {
    let mut d = crate::persist::CRC32.digest();
    net.digest_built(&mut d);
    let Ok(()) = Net::fields(&mut Slow { net, d: &mut d });
    d.finalize()
}

/// The checksum of a network: FNV-1a over the dynamics, then the learning state, then the
/// reach sums when they are in use, each value by its bit pattern.
pub(crate) fn checksum<Net: Fields>(net: &Net) -> u32 {
    let mut hash = Hash {
        net,
        h: Fnv::new(),
        part: Sum::Dynamics,
        n: net.objects(),
    };
    let parts: &[Sum] = if net.sums_reach() {
        &[Sum::Dynamics, Sum::Learning, Sum::Reach]
    } else {
        &[Sum::Dynamics, Sum::Learning]
    };
    for &part in parts {
        hash.part = part;
        let Ok(()) = Net::fields(&mut hash);
    }
    hash.h.finish()
}

/// The invariants of a network: the first field value out of its bound.
pub(crate) fn check<Net: Fields>(net: &Net) -> Result<(), Violation> {
    Net::fields(&mut Invariants {
        net,
        n: net.objects(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CRC of values digested one by one.
    fn one_by_one<X: Scalar>(values: &[X]) -> u32 {
        let mut d = crate::persist::CRC32.digest();
        values.iter().for_each(|&x| x.digest(&mut d));
        d.finalize()
    }

    fn all_at_once<X: Scalar>(values: &[X]) -> u32 {
        let mut d = crate::persist::CRC32.digest();
        X::digest_all(values, &mut d);
        d.finalize()
    }

    #[test]
    fn a_slice_digests_as_its_values_one_by_one() {
        let ints: [i64; 40] = core::array::from_fn(|k| (k as i64 - 20) * 0x0123_4567_89AB_CDEF);
        let floats: [f32; 40] = core::array::from_fn(|k| k as f32 * -0.37 + 1.0e-3);
        assert_eq!(all_at_once(&ints), one_by_one(&ints));
        assert_eq!(all_at_once(&floats), one_by_one(&floats));
        // Not a CRC of anything shorter or reordered.
        assert_ne!(all_at_once(&ints[1..]), one_by_one(&ints));
    }
}
