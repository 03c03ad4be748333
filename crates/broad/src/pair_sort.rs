//! Sorting pairs into `(lo, hi)` order in linear time.

use crate::Pair;

/// Sorts pair lists by `(lo, hi)` with a counting sort on `lo` (ids are dense, so the
/// histogram is as long as the id range) followed by a sort of each `lo` run on `hi`
/// (runs are a body's few neighbours). Keeps its buffers between calls, so a warmed-up
/// sorter allocates nothing.
///
/// ```
/// use impact_broad::{Pair, PairSorter};
/// let mut pairs = vec![Pair::new(3, 1), Pair::new(0, 2), Pair::new(1, 2), Pair::new(0, 1)];
/// PairSorter::default().sort(&mut pairs);
/// assert_eq!(pairs, vec![Pair::new(0, 1), Pair::new(0, 2), Pair::new(1, 2), Pair::new(1, 3)]);
/// ```
#[derive(Debug, Default, Clone)]
pub struct PairSorter {
    starts: Vec<u32>,
    scratch: Vec<Pair>,
}

impl PairSorter {
    /// Sorts `pairs` by `(lo, hi)`.
    pub fn sort(&mut self, pairs: &mut Vec<Pair>) {
        if pairs.len() < 64 {
            pairs.sort_unstable();
            return;
        }
        let max_lo = pairs.iter().map(|p| p.lo).max().unwrap_or(0) as usize;
        self.starts.clear();
        self.starts.resize(max_lo + 2, 0);
        for p in pairs.iter() {
            self.starts[p.lo as usize + 1] += 1;
        }
        for i in 1..self.starts.len() {
            self.starts[i] += self.starts[i - 1];
        }
        self.scratch.clear();
        self.scratch.resize(pairs.len(), Pair { lo: 0, hi: 0 });
        // After the prefix sum `starts[lo]` is where run `lo` begins; it serves as the
        // run's write cursor, so after the scatter it holds where the run ends.
        for p in pairs.iter() {
            let slot = &mut self.starts[p.lo as usize];
            self.scratch[*slot as usize] = *p;
            *slot += 1;
        }
        // Run `lo` begins where run `lo - 1` ends.
        let mut begin = 0usize;
        for &end in &self.starts[..=max_lo] {
            let run = &mut self.scratch[begin..end as usize];
            if run.len() > 1 {
                insertion_sort_by_hi(run);
            }
            begin = end as usize;
        }
        std::mem::swap(pairs, &mut self.scratch);
    }
}

fn insertion_sort_by_hi(run: &mut [Pair]) {
    if run.len() > 24 {
        run.sort_unstable_by_key(|p| p.hi);
    } else {
        insertion_sort_by_key(run, |p| p.hi);
    }
}

/// Stable insertion sort: linear on nearly sorted input, which is what frame-to-frame
/// coherence gives.
pub(crate) fn insertion_sort_by_key<T: Copy, K: Ord>(v: &mut [T], key: impl Fn(&T) -> K) {
    for i in 1..v.len() {
        let e = v[i];
        let k = key(&e);
        if key(&v[i - 1]) <= k {
            continue;
        }
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > k {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = e;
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

    /// Drops the unused tail.
    pub fn finish(self) {
        self.out.truncate(self.len);
    }
}
