//! What crosses the ranks of a parallel host: every global quantity (load sums, clamp counts,
//! coverage, bad-input flags) is packed into one flat buffer of doubles, summed in place by
//! the host's reduction, and unpacked. Each quantity says here, once, how it packs
//! ([`Reduced`]); the order is the same on every rank.

use crate::airfoil::ClampCounts;
use crate::disk::Coverage;
use crate::physics::loads::PartialSums;
use crate::util::error::{Error, Result};
use crate::util::math::{Real, Vector3};

/// Sums a buffer of doubles across the ranks of a parallel host, in place; `Err` with the
/// host's reason if its communication failed (a collective operation fails on every rank, so
/// every rank stops its call at the same point).
pub type Reducer = Box<dyn Fn(&mut [Real]) -> std::result::Result<(), String> + Send + Sync>;

/// A quantity that is summed across ranks: its values in a fixed order.
pub(crate) trait Reduced: Sized {
    /// Values it packs into.
    const LEN: usize;
    /// Writes its values into `out` (`LEN` values).
    fn pack(&self, out: &mut [Real]);
    /// Takes the (summed) values of `values` (`LEN` values).
    fn unpack(&mut self, values: &[Real]);
}

/// Sums `items` across the ranks through `reducer` (nothing without one), in place, through
/// the reused `buffer`; an error (items unchanged) if the host's reduction failed.
pub(crate) fn sum_all<T: Reduced>(
    items: &mut [T],
    reducer: Option<&Reducer>,
    buffer: &mut Vec<Real>,
) -> Result<()> {
    let Some(reduce) = reducer else {
        return Ok(());
    };
    buffer.clear();
    buffer.resize(items.len() * T::LEN, 0.0);
    for (item, out) in items.iter().zip(buffer.chunks_mut(T::LEN)) {
        item.pack(out);
    }
    reduce(buffer).map_err(|why| failed(buffer.len(), why))?;
    for (item, values) in items.iter_mut().zip(buffer.chunks(T::LEN)) {
        item.unpack(values);
    }
    Ok(())
}

/// Sums one rotor's load sums across the ranks, without allocating; an error (sums
/// unchanged) if the host's reduction failed.
pub(crate) fn sum_one(sums: &mut PartialSums, reducer: Option<&Reducer>) -> Result<()> {
    if let Some(reduce) = reducer {
        let mut values = [0.0; PartialSums::LEN];
        sums.pack(&mut values);
        reduce(&mut values).map_err(|why| failed(values.len(), why))?;
        sums.unpack(&values);
    }
    Ok(())
}

/// The error of a host reduction of `len` values that failed for `why`.
fn failed(len: usize, why: String) -> Error {
    Error::system(format!(
        "the host's reduction (the sum across ranks) of {len} values failed: {why}; nothing changed: restore the communicator and call again"
    ))
}

fn pack_vector(v: &Vector3, out: &mut [Real]) {
    out[..3].copy_from_slice(v.as_slice());
}

fn unpack_vector(values: &[Real]) -> Vector3 {
    Vector3::new(values[0], values[1], values[2])
}

/// Force (3), moment (3), torque, Σ ρΔS, Σ ΔS, cell count, flap moment (3), flap shear (3),
/// Σ ΔS(−u·n).
impl Reduced for PartialSums {
    const LEN: usize = 17;

    fn pack(&self, out: &mut [Real]) {
        pack_vector(&self.force, &mut out[0..3]);
        pack_vector(&self.moment, &mut out[3..6]);
        out[6] = self.torque;
        out[7] = self.density_area;
        out[8] = self.area;
        out[9] = self.cells;
        out[10..13].copy_from_slice(&self.flap_moment);
        out[13..16].copy_from_slice(&self.flap_shear);
        out[16] = self.inflow_area;
    }

    fn unpack(&mut self, v: &[Real]) {
        *self = PartialSums {
            force: unpack_vector(&v[0..3]),
            moment: unpack_vector(&v[3..6]),
            torque: v[6],
            density_area: v[7],
            area: v[8],
            cells: v[9],
            flap_moment: [v[10], v[11], v[12]],
            flap_shear: [v[13], v[14], v[15]],
            inflow_area: v[16],
        };
    }
}

/// Lookups, then those clamped in α, Mach and Reynolds.
impl Reduced for ClampCounts {
    const LEN: usize = 4;

    fn pack(&self, out: &mut [Real]) {
        out[0] = self.lookups as Real;
        out[1] = self.alpha as Real;
        out[2] = self.mach as Real;
        out[3] = self.reynolds as Real;
    }

    fn unpack(&mut self, v: &[Real]) {
        *self = ClampCounts {
            lookups: v[0] as u64,
            alpha: v[1] as u64,
            mach: v[2] as u64,
            reynolds: v[3] as u64,
        };
    }
}

/// Host cells, disk cells, Σ ΔS and the centre reads (the annulus area is the same everywhere).
impl Reduced for Coverage {
    const LEN: usize = 4;

    fn pack(&self, out: &mut [Real]) {
        out[0] = self.host_cells as Real;
        out[1] = self.cells as Real;
        out[2] = self.area;
        out[3] = self.centre_reads as Real;
    }

    fn unpack(&mut self, v: &[Real]) {
        self.host_cells = v[0] as usize;
        self.cells = v[1] as usize;
        self.area = v[2];
        self.centre_reads = v[3] as usize;
    }
}

/// A flag raised on any rank (bad input found): > 0 after the sum.
impl Reduced for Real {
    const LEN: usize = 1;

    fn pack(&self, out: &mut [Real]) {
        out[0] = *self;
    }

    fn unpack(&mut self, v: &[Real]) {
        *self = v[0];
    }
}

/// A rotor's end-of-call totals: its load sums, then its clamp counts.
impl Reduced for (PartialSums, ClampCounts) {
    const LEN: usize = PartialSums::LEN + ClampCounts::LEN;

    fn pack(&self, out: &mut [Real]) {
        let (sums, clamps) = out.split_at_mut(PartialSums::LEN);
        self.0.pack(sums);
        self.1.pack(clamps);
    }

    fn unpack(&mut self, v: &[Real]) {
        let (sums, clamps) = v.split_at(PartialSums::LEN);
        self.0.unpack(sums);
        self.1.unpack(clamps);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Packing and unpacking is the identity, and a reducer that doubles the buffer doubles
    /// every field (so no field is left out of the buffer or read from another's slot).
    #[test]
    fn every_field_goes_through_the_reduction_in_its_own_slot() {
        let sums = PartialSums {
            force: Vector3::new(1.0, 2.0, 3.0),
            moment: Vector3::new(4.0, 5.0, 6.0),
            torque: 7.0,
            density_area: 8.0,
            area: 9.0,
            cells: 10.0,
            flap_moment: [11.0, 12.0, 13.0],
            flap_shear: [14.0, 15.0, 16.0],
            inflow_area: 17.0,
        };
        let clamps = ClampCounts {
            lookups: 18,
            alpha: 19,
            mach: 20,
            reynolds: 21,
        };
        let double: Reducer = Box::new(|b: &mut [Real]| {
            b.iter_mut().for_each(|v| *v *= 2.0);
            Ok(())
        });
        let mut items = [(sums, clamps); 2];
        let mut buffer = Vec::new();
        sum_all(&mut items, Some(&double), &mut buffer).unwrap();
        assert_eq!(
            buffer,
            (1..=21)
                .chain(1..=21)
                .map(|v| 2.0 * v as Real)
                .collect::<Vec<_>>()
        );
        let mut one = sums;
        sum_one(&mut one, Some(&double)).unwrap();
        assert_eq!(one.force, sums.force * 2.0);
        assert_eq!(one.inflow_area, 34.0);
        assert_eq!(items[1].1.reynolds, 42);
        sum_all(&mut items, None, &mut buffer).unwrap();
        assert_eq!(items[0].0.torque, 14.0, "no reducer: unchanged");
    }

    /// A failed reduction is a system error that carries the host's reason and leaves the
    /// items as they were.
    #[test]
    fn a_failed_reduction_is_an_error_and_changes_nothing() {
        let broken: Reducer = Box::new(|b: &mut [Real]| {
            b.fill(Real::NAN);
            Err("MPI_Allreduce returned 15".into())
        });
        let mut items = [1.0, 2.0];
        let e = sum_all(&mut items, Some(&broken), &mut Vec::new()).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::System);
        assert!(
            e.to_string()
                .contains("of 2 values failed: MPI_Allreduce returned 15"),
            "{e}"
        );
        assert_eq!(items, [1.0, 2.0]);
        let mut sums = PartialSums::default();
        assert!(sum_one(&mut sums, Some(&broken)).is_err());
        assert_eq!(sums.torque, 0.0);
    }
}
