//! Sums over a grid's cells or faces that give the same bits on any number of threads: the
//! range is cut into a fixed number of blocks (by its length alone), each block is summed in
//! order on some thread, and the block sums are added in order. A plain parallel `sum` adds
//! in an order that depends on how the work was stolen, so its last bits change from run to
//! run — and a restarted run would not repeat the one it continues.

use std::ops::Range;

use rayon::prelude::*;
use vbm::math::Real;

/// How many blocks a sum is cut into: enough for the threads of a large machine.
const BLOCKS: usize = 256;
/// Fewest terms per parallel task: blocks of a short range are summed together on one
/// thread (the same blocks, so the same bits), where a task per block would cost more in
/// scheduling than the sum.
const MIN_TERMS_PER_TASK: usize = 8192;

/// Σ over `0..n` of `term(i)`, the same on any thread count.
pub fn ordered_sum(n: usize, term: impl Fn(usize) -> Real + Sync) -> Real {
    let mut partial = [0.0; BLOCKS];
    let size = n.div_ceil(BLOCKS).max(1);
    partial
        .par_iter_mut()
        .enumerate()
        .with_min_len(MIN_TERMS_PER_TASK.div_ceil(size))
        .for_each(|(b, out)| {
            let range: Range<usize> = (b * size).min(n)..((b + 1) * size).min(n);
            *out = range.map(&term).sum();
        });
    partial.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::ordered_sum;

    #[test]
    fn the_sum_is_exact_on_integers_and_the_same_on_one_or_many_threads() {
        let n = 1_000_003;
        assert_eq!(ordered_sum(n, |i| i as f64), (n * (n - 1) / 2) as f64);
        assert_eq!(ordered_sum(0, |_| 1.0), 0.0);
        assert_eq!(ordered_sum(3, |_| 1.0), 3.0);
        let term = |i: usize| ((i as f64) * 0.37).sin() * 1e-3;
        let many = ordered_sum(n, term);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| ordered_sum(n, term));
        assert_eq!(many.to_bits(), one.to_bits());
    }
}
