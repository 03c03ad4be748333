//! Sweep-and-prune over columns (multi-SAP): sorted endpoints on one axis, space cut
//! into columns across the other two.

use crate::cells::{cells_of, overflow_pairs, radix_sort, refresh_entries, Bodies, Entry};
use crate::pair_sort::PairWriter;
use crate::{centre_variance, BroadPhase, Pair, PairSorter};
use glam::{Vec3, Vec3Swizzles, Vec4, Vec4Swizzles};
use impact_narrow::Aabb;

/// Columns per cross axis; a column index fits in 16 bits and a column pair in 32.
const COLUMN_RANGE: i32 = u16::MAX as i32;

/// A body crossing more columns than this goes to the overflow list, tested against every
/// body (O(n) each, so only for bodies spanning a good part of the world).
const MAX_COLUMNS_PER_BODY: i64 = 256;

/// Column side in units of the mean largest side of the bodies. Wider columns hold more
/// bodies per sweep, narrower ones put a body in more columns; 2.5 was a few percent
/// faster than 2 and 3 on the benchmark scenes (1.5 and below put too many entries).
const COLUMN_FACTOR: f32 = 2.5;

/// Above this fraction of entries changing column in one frame, a full radix sort beats
/// removing and merging them one by one.
const BULK_FRACTION: usize = 8;

/// One entry of the column being swept, with the bounds gathered from its body: the inner
/// loop reads `lo` to decide when to stop and one 16-byte vector for the cross-axis test,
/// two entries per cache line.
#[derive(Clone, Copy, Debug)]
struct Swept {
    /// `[u_min, v_min, -u_max, -v_max]`: `a` and `b` overlap across the column iff
    /// `b.cross <= -a.cross.zwxy()` on every lane (NaN lanes compare false).
    cross: Vec4,
    /// `ordered(min)` and `ordered(max)` on the sweep axis.
    lo: u32,
    hi: u32,
    id: u32,
    first: u32,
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
/// square columns (2.5 times the mean body size wide), and each body has one entry per
/// column it crosses. Entries are kept sorted by `(column, min on the sweep axis)`; each
/// frame one pass refreshes the keys, drops the entries of bodies that changed column
/// and merges their new ones, placing each by insertion, which is near-linear because
/// bodies move little between frames. When more than an eighth change (or the body count
/// doubles or halves), the sweep axis is re-chosen (largest variance of the box centres,
/// ties broken toward memory order, see `choose_sweep_axis`) and all entries are rebuilt
/// with a radix sort. Each column's bounds are gathered into a small array before it is
/// swept, so the inner loop reads little and tests the cross axes as one 4-lane compare.
/// A pair sharing several columns is reported only by the column holding the low corner
/// of its overlap, and bodies crossing more than 256 columns are kept in an overflow list
/// tested against all.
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
    /// `ordered(min on the sweep axis)` of each body, written by `update`: the key
    /// refresh reads this 4-byte array, not the boxes.
    low: Vec<u32>,
    is_big: Vec<bool>,
    big: Vec<u32>,
    /// Bodies whose entries are stale (column change, insertion, removal).
    respan: Vec<u32>,
    in_respan: Vec<bool>,
    entries: Vec<Entry>,
    fresh: Vec<Entry>,
    scratch: Vec<Entry>,
    column: Vec<Swept>,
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

    #[inline(always)]
    fn to_axes(&self, p: Vec3) -> Vec3 {
        to_axes(self.axes[0], p)
    }

    fn low_of(&self, b: &Aabb) -> u32 {
        ordered(self.to_axes(b.min).x)
    }

    fn span_of(&self, b: &Aabb) -> Span {
        self.track(b).1
    }

    /// The sweep key's low half and the column span of a box.
    #[inline(always)]
    fn track(&self, b: &Aabb) -> (u32, Span) {
        let (lo, hi) = (self.to_axes(b.min), self.to_axes(b.max));
        let cross = Vec4::new(lo.y, lo.z, hi.y, hi.z);
        if lo.x.is_nan() | hi.x.is_nan() | cross.is_nan_mask().any() {
            // Has no entries. No real span equals this one, so the body is re-emitted
            // as soon as its box is a number again, whatever column it lands in.
            let nan = Span {
                u0: -1,
                v0: -1,
                u1: -1,
                v1: -1,
            };
            return (0, nan);
        }
        let [ou, ov] = self.origin;
        let origin = Vec4::new(ou, ov, ou, ov);
        let [u0, v0, u1, v1] = cells_of(cross, origin, self.inv_column, COLUMN_RANGE).to_array();
        (ordered(lo.x), Span { u0, v0, u1, v1 })
    }

    /// Records the column span of `id`; marks it for re-emission when it changed.
    fn respan_body(&mut self, id: u32) {
        let i = id as usize;
        if self.span.len() <= i {
            self.span.resize(i + 1, Span::default());
            self.low.resize(i + 1, 0);
            self.is_big.resize(i + 1, false);
            self.in_respan.resize(i + 1, false);
        }
        if self.built_for == 0 {
            return; // a full rebuild is pending anyway
        }
        self.low[i] = self.low_of(&self.bodies.boxes[i]);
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
        let low = self.low_of(b) as u64;
        for u in s.u0..=s.u1 {
            for v in s.v0..=s.v1 {
                let column = ((u as u64) << 16) | v as u64;
                out.push(Entry {
                    key: column << 32 | low,
                    id,
                    first: (u == s.u0) as u32 | ((v == s.v0) as u32) << 1,
                });
            }
        }
    }

    /// Re-chooses the axes and columns and re-emits every entry.
    fn rebuild(&mut self) {
        let sweep = choose_sweep_axis(&self.bodies);
        self.axes = [sweep, (sweep + 1) % 3, (sweep + 2) % 3];
        self.inv_column = 1.0 / self.bodies.cell_size(COLUMN_FACTOR);
        let (lo, _) = self.bodies.bounds();
        self.origin = [lo[self.axes[1]], lo[self.axes[2]]];
        self.built_for = self.bodies.live.max(1);

        let n = self.bodies.boxes.len();
        self.span.resize(n, Span::default());
        self.low.resize(n, 0);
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
                self.low[id] = self.low_of(&self.bodies.boxes[id]);
            }
        }
        radix_sort(&mut entries, &mut self.scratch);
        self.entries = entries;
    }

    /// Refreshes keys, drops stale entries, restores order by insertion sort and merges
    /// the re-emitted bodies.
    fn refresh(&mut self) {
        let mut fresh = std::mem::take(&mut self.fresh);
        fresh.clear();
        for k in 0..self.respan.len() {
            let i = self.respan[k] as usize;
            self.is_big[i] = self.bodies.alive[i] && self.span[i].columns() > MAX_COLUMNS_PER_BODY;
            if self.bodies.alive[i] && !self.is_big[i] {
                self.emit(i as u32, &mut fresh);
                self.low[i] = self.low_of(&self.bodies.boxes[i]);
            }
        }
        fresh.sort_unstable_by_key(|e| e.key);
        let low = &self.low;
        refresh_entries(
            &self.entries,
            &fresh,
            &self.in_respan,
            |e| (e.key & !0xFFFF_FFFF) | low[e.id as usize] as u64,
            &mut self.scratch,
        );
        std::mem::swap(&mut self.entries, &mut self.scratch);
        for &id in &self.respan {
            self.in_respan[id as usize] = false;
        }
        self.respan.clear();
        self.fresh = fresh;
    }

    /// Sweeps every column run of the sorted entries.
    fn sweep(&mut self, out: &mut Vec<Pair>) {
        let mut hits = PairWriter::new(out);
        let mut start = 0;
        while start < self.entries.len() {
            start = self.gather(start);
            sweep_column(&self.column, &mut hits);
        }
        hits.finish();
    }

    /// Loads the bounds of the column run starting at entry `start` into the scratch;
    /// returns where the next run starts.
    fn gather(&mut self, start: usize) -> usize {
        let column = self.entries[start].key >> 32;
        let run = self.entries[start..]
            .iter()
            .position(|e| e.key >> 32 != column)
            .unwrap_or(self.entries.len() - start);
        let boxes = &self.bodies.boxes;
        let sweep = self.axes[0];
        self.column.clear();
        self.column
            .extend(self.entries[start..start + run].iter().map(|e| {
                let b = &boxes[e.id as usize];
                let (lo, hi) = (to_axes(sweep, b.min), to_axes(sweep, b.max));
                // A NaN sweep bound would break the stopping rule: make every lane fail.
                let cross = if hi.x.is_nan() {
                    Vec4::NAN
                } else {
                    Vec4::new(lo.y, lo.z, -hi.y, -hi.z)
                };
                Swept {
                    cross,
                    lo: e.key as u32,
                    hi: ordered(hi.x),
                    id: e.id,
                    first: e.first,
                }
            }));
        start + run
    }
}

/// `p` in sweep-axis order `(s, u, v)` for the sweep axis `sweep`. The axes are always
/// a rotation of `(x, y, z)`: a swizzle, not three indexed loads.
#[inline(always)]
fn to_axes(sweep: usize, p: Vec3) -> Vec3 {
    match sweep {
        0 => p,
        1 => p.yzx(),
        _ => p.zxy(),
    }
}

/// Tests every entry of a column against the ones after it that start before it ends.
fn sweep_column(column: &[Swept], hits: &mut PairWriter<'_>) {
    for (i, &a) in column.iter().enumerate() {
        let reach = -a.cross.zwxy();
        let rest = &column[i + 1..];
        let mut row = hits.row(rest.len());
        for b in rest {
            // Sorted by min: nothing further along starts before `a` ends.
            if b.lo > a.hi {
                break;
            }
            let hit = b.cross.cmple(reach).all() & ((a.first | b.first) == 3);
            row.write(Pair::new(a.id, b.id), hit);
        }
    }
}

/// The axis of largest variance of the box centres, the classic sweep axis; among the
/// axes whose variance is within a factor [`AXIS_TIE`] of it, the one along which
/// consecutive ids advance most. With columns the candidate count hardly depends on the
/// sweep axis, but the memory order does: bodies created in spatial order (a level, a
/// pile built row by row) then have consecutive ids next to each other along the sweep,
/// so a column's entries read the boxes nearly in memory order.
fn choose_sweep_axis(bodies: &Bodies) -> usize {
    let (_, var) = centre_variance(bodies.live_boxes());
    let mut step = [0.0f64; 3];
    let mut prev: Option<glam::Vec3> = None;
    for b in bodies.live_boxes() {
        let c = b.center();
        if !c.is_finite() {
            continue;
        }
        if let Some(p) = prev {
            let d = (c - p).abs();
            for k in 0..3 {
                step[k] += d[k] as f64;
            }
        }
        prev = Some(c);
    }
    let widest = var.max_element();
    (0..3)
        .filter(|&k| var[k] * AXIS_TIE >= widest)
        .max_by(|&a, &b| step[a].total_cmp(&step[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

/// Variances within this factor of the largest count as tied for the sweep axis.
const AXIS_TIE: f32 = 2.0;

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
        if !self.bodies.update(id, aabb) {
            return;
        }
        let i = id as usize;
        if self.built_for == 0 || i >= self.span.len() {
            self.respan_body(id);
            return;
        }
        // The common case, from the argument rather than the stored copy: reading back
        // the box just written stalls on store forwarding.
        let (low, s) = self.track(&aabb);
        self.low[i] = low;
        if s != self.span[i] {
            self.span[i] = s;
            self.mark(id);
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
