//! Sweep-and-prune over columns (multi-SAP): sorted endpoints on one axis, space cut
//! into columns across the other two.

use crate::cells::{cell_of, overflow_pairs, owns, Bodies};
use crate::pair_sort::{insertion_sort_by_key, merge_sorted, PairWriter};
use crate::{centre_variance, BroadPhase, Pair, PairSorter};
use impact_narrow::Aabb;

/// Columns per cross axis; a column index fits in 16 bits and a column pair in 32.
const COLUMN_RANGE: i32 = u16::MAX as i32;

/// A body crossing more columns than this goes to the overflow list, tested against every
/// body (O(n) each, so only for bodies spanning a good part of the world).
const MAX_COLUMNS_PER_BODY: i64 = 256;

/// Column side in units of the mean largest side of the bodies. Wider columns hold more
/// bodies per sweep, narrower ones put a body in more columns; 1.5 to 3 measured alike on
/// the mixed-size benchmark scene.
const COLUMN_FACTOR: f32 = 2.0;

/// Above this fraction of entries changing column in one frame, a full radix sort beats
/// removing and merging them one by one.
const BULK_FRACTION: usize = 8;

/// A body in one column. Carries the bounds the sweep needs, refreshed with the key in
/// one pass over the bodies, so the sweep reads only this array, in order.
#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    /// `column << 32 | ordered(min on the sweep axis)`: one integer order for the
    /// column runs and the sweep within each.
    key: u64,
    /// `ordered(max on the sweep axis)`, comparable with the key's low half.
    hi: u32,
    id: u32,
    /// First column `(u0 << 16) | v0` of the body, for the owner rule.
    first: u32,
    /// `[u_min, v_min, u_max, v_max]`.
    cross: [f32; 4],
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Span {
    u0: i32,
    v0: i32,
    u1: i32,
    v1: i32,
}

impl Span {
    fn columns(&self) -> i64 {
        (self.u1 - self.u0 + 1) as i64 * (self.v1 - self.v0 + 1) as i64
    }
}

/// Sweep-and-prune with a second-axis prune by columns.
///
/// A single sorted axis degrades to O(n²·size/world) as the world grows: every body in
/// the same slab along the sweep axis is a candidate. So the two cross axes are cut into
/// square columns (twice the mean body size wide), and each body has one entry per
/// column it crosses. Entries are kept sorted by `(column, min on the sweep axis)`; each
/// frame the keys are refreshed in place and an insertion sort restores the order in
/// near-linear time because bodies move little between frames. Bodies that change
/// column are removed and re-merged; when more than an eighth change (or the body count
/// doubles or halves), the sweep axis is re-chosen as the axis of largest variance of the
/// box centres and all entries are rebuilt with a radix sort. A pair sharing several
/// columns is reported only by the column holding the low corner of its overlap, and
/// bodies crossing more than 256 columns are kept in an overflow list tested against all.
///
/// Suits scenes that move coherently, sparse or dense, and elongated worlds.
///
/// ```
/// use impact_broad::{BroadPhase, Pair, SweepAndPrune};
/// use impact_narrow::Aabb;
/// use glam::Vec3;
/// let mut sap = SweepAndPrune::new();
/// for i in 0..10u32 {
///     let x = i as f32 * 0.9; // unit boxes along x, each touching the next
///     sap.insert(i, Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)).unwrap());
/// }
/// let mut out = Vec::new();
/// sap.pairs(&mut out);
/// assert_eq!(out.len(), 9);
/// assert_eq!(out[0], Pair::new(0, 1));
/// ```
#[derive(Debug, Default, Clone)]
pub struct SweepAndPrune {
    bodies: Bodies,
    /// Sweep axis, then the two column axes.
    axes: [usize; 3],
    origin: [f32; 2],
    inv_column: f32,
    /// Live body count at the last full rebuild; 0 forces one.
    built_for: usize,
    span: Vec<Span>,
    is_big: Vec<bool>,
    big: Vec<u32>,
    /// Bodies whose entries are stale (column change, insertion, removal).
    respan: Vec<u32>,
    in_respan: Vec<bool>,
    entries: Vec<Entry>,
    fresh: Vec<Entry>,
    scratch: Vec<Entry>,
    sorter: PairSorter,
}

/// Order-preserving map from `f32` to `u32` (total order, as `total_cmp`).
#[inline(always)]
fn ordered(x: f32) -> u32 {
    // -0.0 + 0.0 = +0.0: the two zeros must compare equal, as floats do.
    let b = (x + 0.0).to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

impl SweepAndPrune {
    /// An empty sweep.
    pub fn new() -> Self {
        Self::default()
    }

    /// The current sweep axis (0 = x, 1 = y, 2 = z).
    pub fn sweep_axis(&self) -> usize {
        self.axes[0]
    }

    fn span_of(&self, b: &Aabb) -> Span {
        let [_, u, v] = self.axes;
        let c = |x: f32, k: usize| cell_of(x, self.origin[k], self.inv_column, COLUMN_RANGE);
        Span {
            u0: c(b.min[u], 0),
            v0: c(b.min[v], 1),
            u1: c(b.max[u], 0),
            v1: c(b.max[v], 1),
        }
    }

    /// Records the column span of `id`; marks it for re-emission when it changed.
    fn respan_body(&mut self, id: u32) {
        let i = id as usize;
        if self.span.len() <= i {
            self.span.resize(i + 1, Span::default());
            self.is_big.resize(i + 1, false);
            self.in_respan.resize(i + 1, false);
        }
        if self.built_for == 0 {
            return; // a full rebuild is pending anyway
        }
        let s = self.span_of(&self.bodies.boxes[i]);
        if s != self.span[i] || !self.bodies.alive[i] {
            self.span[i] = s;
            self.mark(id);
        }
    }

    fn mark(&mut self, id: u32) {
        if !self.in_respan[id as usize] {
            self.in_respan[id as usize] = true;
            self.respan.push(id);
        }
    }

    fn emit(&self, id: u32, out: &mut Vec<Entry>) {
        let b = &self.bodies.boxes[id as usize];
        if b.min.is_nan() || b.max.is_nan() {
            return; // overlaps nothing; keeping NaN out lets the sweep compare plainly
        }
        let s = self.span[id as usize];
        let mut e = Entry {
            id,
            first: ((s.u0 as u32) << 16) | s.v0 as u32,
            ..Entry::default()
        };
        self.axes_bounds(b, &mut e);
        for u in s.u0..=s.u1 {
            for v in s.v0..=s.v1 {
                let column = ((u as u64) << 16) | v as u64;
                out.push(Entry {
                    key: column << 32 | (e.key & 0xFFFF_FFFF),
                    ..e
                });
            }
        }
    }

    /// Writes `b`'s sweep-axis bounds (the key's low half and `hi`) and cross bounds.
    #[inline(always)]
    fn axes_bounds(&self, b: &Aabb, e: &mut Entry) {
        let [s, u, v] = self.axes;
        e.key = (e.key & !0xFFFF_FFFF) | ordered(b.min[s]) as u64;
        e.hi = ordered(b.max[s]);
        e.cross = [b.min[u], b.min[v], b.max[u], b.max[v]];
    }

    /// Re-chooses the axes and columns and re-emits every entry.
    fn rebuild(&mut self) {
        let (_, var) = centre_variance(self.bodies.live_boxes());
        let sweep = if var.x >= var.y && var.x >= var.z {
            0
        } else if var.y >= var.z {
            1
        } else {
            2
        };
        self.axes = [sweep, (sweep + 1) % 3, (sweep + 2) % 3];
        self.inv_column = 1.0 / self.bodies.cell_size(COLUMN_FACTOR);
        let (lo, _) = self.bodies.bounds();
        self.origin = [lo[self.axes[1]], lo[self.axes[2]]];
        self.built_for = self.bodies.live.max(1);

        let n = self.bodies.boxes.len();
        self.span.resize(n, Span::default());
        self.is_big.resize(n, false);
        self.in_respan.clear();
        self.in_respan.resize(n, false);
        self.respan.clear();
        let mut entries = std::mem::take(&mut self.entries);
        entries.clear();
        for id in 0..n {
            if !self.bodies.alive[id] {
                continue;
            }
            self.span[id] = self.span_of(&self.bodies.boxes[id]);
            self.is_big[id] = self.span[id].columns() > MAX_COLUMNS_PER_BODY;
            if !self.is_big[id] {
                self.emit(id as u32, &mut entries);
            }
        }
        radix_sort(&mut entries, &mut self.scratch);
        self.entries = entries;
    }

    /// Refreshes keys, drops stale entries, restores order by insertion sort and merges
    /// the re-emitted bodies.
    fn refresh(&mut self) {
        let mut entries = std::mem::take(&mut self.entries);
        entries.retain_mut(|e| {
            if self.in_respan[e.id as usize] {
                return false;
            }
            self.axes_bounds(&self.bodies.boxes[e.id as usize], e);
            true
        });
        self.entries = entries;
        // Linear when entries moved a few places since last frame.
        insertion_sort_by_key(&mut self.entries, |e| e.key);

        let mut fresh = std::mem::take(&mut self.fresh);
        fresh.clear();
        for k in 0..self.respan.len() {
            let id = self.respan[k];
            let i = id as usize;
            self.in_respan[i] = false;
            self.is_big[i] = self.bodies.alive[i] && self.span[i].columns() > MAX_COLUMNS_PER_BODY;
            if self.bodies.alive[i] && !self.is_big[i] {
                self.emit(id, &mut fresh);
            }
        }
        self.respan.clear();
        fresh.sort_unstable_by_key(|e| e.key);
        merge_sorted(&self.entries, &fresh, &mut self.scratch, |a, b| {
            a.key < b.key
        });
        std::mem::swap(&mut self.entries, &mut self.scratch);
        self.fresh = fresh;
    }

    fn sweep(&self, out: &mut Vec<Pair>) {
        let entries = &self.entries;
        let mut hits = PairWriter::new(out);
        let mut start = 0;
        while start < entries.len() {
            let column = (entries[start].key >> 32) as u32;
            let mut end = start + 1;
            while end < entries.len() && (entries[end].key >> 32) as u32 == column {
                end += 1;
            }
            let (cu, cv) = ((column >> 16) as i32, (column & 0xFFFF) as i32);
            for i in start..end {
                let Entry {
                    hi,
                    cross: a,
                    id: ia,
                    first: fa,
                    ..
                } = entries[i];
                // Sorted by min: nothing further along starts before `a` ends.
                let stop = entries[i + 1..end]
                    .iter()
                    .position(|e| e.key as u32 > hi)
                    .map_or(end, |k| i + 1 + k);
                hits.reserve(stop - i);
                for &Entry {
                    cross: b,
                    id: ib,
                    first: fb,
                    ..
                } in &entries[i + 1..stop]
                {
                    let hit = (a[0] <= b[2])
                        & (b[0] <= a[2])
                        & (a[1] <= b[3])
                        & (b[1] <= a[3])
                        & owns(cu, (fa >> 16) as i32, (fb >> 16) as i32)
                        & owns(cv, (fa & 0xFFFF) as i32, (fb & 0xFFFF) as i32);
                    hits.write(Pair::new(ia, ib), hit);
                }
            }
            start = end;
        }
        hits.finish();
    }
}

/// LSD radix sort on the 64-bit key, a byte per pass, skipping bytes all keys share.
fn radix_sort(v: &mut Vec<Entry>, tmp: &mut Vec<Entry>) {
    tmp.clear();
    tmp.resize(v.len(), Entry::default());
    for pass in 0..8 {
        let shift = pass * 8;
        let mut count = [0usize; 256];
        for e in v.iter() {
            count[((e.key >> shift) & 0xFF) as usize] += 1;
        }
        if count.contains(&v.len()) {
            continue;
        }
        let mut sum = 0;
        for c in count.iter_mut() {
            let n = *c;
            *c = sum;
            sum += n;
        }
        for e in v.iter() {
            let d = ((e.key >> shift) & 0xFF) as usize;
            tmp[count[d]] = *e;
            count[d] += 1;
        }
        std::mem::swap(v, tmp);
    }
}

impl BroadPhase for SweepAndPrune {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        self.bodies.insert(id, aabb);
        self.respan_body(id);
        // A new body has no entries yet: force re-emission even if its span matches a
        // stale record.
        if self.built_for != 0 {
            self.mark(id);
        }
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        if self.bodies.update(id, aabb) {
            self.respan_body(id);
        }
    }

    fn remove(&mut self, id: u32) {
        if self.bodies.remove(id) {
            self.respan_body(id);
        }
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        let live = self.bodies.live;
        let bulk = self.respan.len() * BULK_FRACTION > self.entries.len().max(64);
        if self.built_for == 0 || bulk || live > 2 * self.built_for || 2 * live < self.built_for {
            self.rebuild();
        } else {
            self.refresh();
        }
        self.sweep(out);
        self.big.clear();
        for (id, &big) in self.is_big.iter().enumerate() {
            if big && self.bodies.alive[id] {
                self.big.push(id as u32);
            }
        }
        overflow_pairs(&self.bodies, &self.big, &self.is_big, out);
        self.sorter.sort(out);
    }
}
