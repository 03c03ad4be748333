//! Sorting pairs into `(lo, hi)` order in linear time.

use crate::Pair;

/// Sorts pair lists by `(lo, hi)`: an LSD radix sort whose two digits are the whole ids
/// (they are dense, so each histogram is as long as the id range), `hi` first, then a
/// stable pass on `lo`. Both histograms come from one read, and no step branches on the
/// data: sorting each `lo` run on `hi` instead (runs are a body's few neighbours, of
/// random length) cost more in mispredicted branches than the second pass does.
/// Keeps its buffers between calls, so a warmed-up sorter allocates nothing.
///
/// ```
/// use impact_broad::{Pair, PairSorter};
/// let mut pairs = vec![Pair::new(3, 1), Pair::new(0, 2), Pair::new(1, 2), Pair::new(0, 1)];
/// PairSorter::default().sort(&mut pairs);
/// assert_eq!(pairs, vec![Pair::new(0, 1), Pair::new(0, 2), Pair::new(1, 2), Pair::new(1, 3)]);
/// ```
#[derive(Debug, Default, Clone)]
pub struct PairSorter {
    by_lo: Vec<u32>,
    by_hi: Vec<u32>,
    scratch: Vec<Pair>,
}

impl PairSorter {
    /// Sorts `pairs` by `(lo, hi)`.
    pub fn sort(&mut self, pairs: &mut [Pair]) {
        if pairs.len() < 64 {
            pairs.sort_unstable();
            return;
        }
        let (max_lo, max_hi) = pairs
            .iter()
            .fold((0, 0), |(l, h), p| (p.lo.max(l), p.hi.max(h)));
        self.by_lo.clear();
        self.by_lo.resize(max_lo as usize + 1, 0);
        self.by_hi.clear();
        self.by_hi.resize(max_hi as usize + 1, 0);
        for p in pairs.iter() {
            self.by_lo[p.lo as usize] += 1;
            self.by_hi[p.hi as usize] += 1;
        }
        exclusive_prefix_sum(&mut self.by_lo);
        exclusive_prefix_sum(&mut self.by_hi);
        self.scratch.resize(pairs.len(), Pair { lo: 0, hi: 0 });
        for p in pairs.iter() {
            let slot = &mut self.by_hi[p.hi as usize];
            self.scratch[*slot as usize] = *p;
            *slot += 1;
        }
        for p in self.scratch.iter() {
            let slot = &mut self.by_lo[p.lo as usize];
            pairs[*slot as usize] = *p;
            *slot += 1;
        }
    }
}

/// Turns counts into the index where each count's run starts.
fn exclusive_prefix_sum(counts: &mut [u32]) {
    let mut sum = 0u32;
    for c in counts.iter_mut() {
        let n = *c;
        *c = sum;
        sum += n;
    }
}

/// Merges two runs sorted by `less` into `out` (cleared first); ties take `a` first.
pub(crate) fn merge_sorted<T: Copy>(
    a: &[T],
    b: &[T],
    out: &mut Vec<T>,
    less: impl Fn(&T, &T) -> bool,
) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if less(&b[j], &a[i]) {
            out.push(b[j]);
            j += 1;
        } else {
            out.push(a[i]);
            i += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
}

/// Closed box overlap as one expression without branches: in the pair loops a hit is
/// too unpredictable for a branch to pay off.
#[inline(always)]
pub(crate) fn overlap_branchless(a: &impact_narrow::Aabb, b: &impact_narrow::Aabb) -> bool {
    (a.min.x <= b.max.x)
        & (b.min.x <= a.max.x)
        & (a.min.y <= b.max.y)
        & (b.min.y <= a.max.y)
        & (a.min.z <= b.max.z)
        & (b.min.z <= a.max.z)
}

/// Appends pairs to a vector without a branch per candidate: every candidate is written
/// past the end and the length advances only on a hit. The vector's spare length is
/// kept between calls, so the steady state allocates nothing.
pub(crate) struct PairWriter<'a> {
    out: &'a mut Vec<Pair>,
    len: usize,
}

impl<'a> PairWriter<'a> {
    pub fn new(out: &'a mut Vec<Pair>) -> Self {
        let len = out.len();
        PairWriter { out, len }
    }

    /// Makes room for `n` more candidates.
    #[inline]
    pub fn reserve(&mut self, n: usize) {
        if self.out.len() < self.len + n {
            let want = (self.len + n).max(2 * self.out.len());
            self.out.resize(want, Pair { lo: 0, hi: 0 });
        }
    }

    /// Writes `p`, keeping it only when `hit`. Needs room from [`Self::reserve`].
    #[inline(always)]
    pub fn write(&mut self, p: Pair, hit: bool) {
        self.out[self.len] = p;
        self.len += hit as usize;
    }

    /// Room for `n` candidates, written through the returned row; its hits count when
    /// it is dropped. The row holds the free slots as a plain slice, so in the inner loop
    /// the compiler keeps its pointer in a register instead of reloading the vector's
    /// after every store.
    #[inline]
    pub fn row(&mut self, n: usize) -> Row<'_> {
        self.reserve(n);
        Row {
            free: &mut self.out[self.len..self.len + n],
            hits: 0,
            len: &mut self.len,
        }
    }

    /// Drops the unused tail.
    pub fn finish(self) {
        self.out.truncate(self.len);
    }
}

/// Free slots of a [`PairWriter`] for one body's candidates.
pub(crate) struct Row<'a> {
    free: &'a mut [Pair],
    hits: usize,
    len: &'a mut usize,
}

impl Row<'_> {
    /// Writes `p`, keeping it only when `hit`; at most as many writes as slots.
    #[inline(always)]
    pub fn write(&mut self, p: Pair, hit: bool) {
        self.free[self.hits] = p;
        self.hits += hit as usize;
    }
}

impl Drop for Row<'_> {
    fn drop(&mut self) {
        *self.len += self.hits;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths (tiny lists, the radix passes) give exactly what a comparison sort
    /// gives, duplicates and all, for ids with and without spatial order.
    #[test]
    fn every_path_sorts_like_sort_unstable() {
        let mut rng = impact_rng::SplitMix64::new(7);
        let mut next = move |n: u32| rng.below(n as u64) as u32;
        let mut sorter = PairSorter::default();
        for (len, ids, near) in [
            (10, 50, true),
            (63, 1_000, false),
            (5_000, 2_000, true),
            (40_000, 20_000, true),
            (40_000, 20_000, false),
            (300_000, 1_000_000, true),
            (300_000, 1_000_000, false),
        ] {
            let mut pairs: Vec<Pair> = (0..len)
                .map(|_| {
                    let a = next(ids);
                    // Spatially ordered ids pair with near ids; others with any id.
                    let b = if near {
                        (a + 1 + next(300)).min(ids)
                    } else {
                        next(ids + 1)
                    };
                    Pair::new(a, b)
                })
                .collect();
            let mut want = pairs.clone();
            want.sort_unstable();
            sorter.sort(&mut pairs);
            assert_eq!(pairs, want, "len {len}, ids {ids}, near {near}");
        }
    }
}
