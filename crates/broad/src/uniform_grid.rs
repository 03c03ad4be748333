//! A uniform grid kept as one sorted array of (cell, body) entries.

use crate::cells::{cells_of, overflow_pairs, radix_sort, refresh_entries, Bodies, Entry};
use crate::pair_sort::PairWriter;
use crate::{BroadPhase, Pair, PairSorter};
use glam::{Vec3, Vec3A};
use impact_narrow::Aabb;

/// A body covering more cells than this goes to the overflow list and is tested against
/// every body: binning it would cost more entries than the tests it saves. The overflow
/// is O(n) per body, so the limit is high enough that only bodies spanning a good part
/// of the world land there.
const MAX_CELLS_PER_BODY: i64 = 4096;

/// Bits per axis of a cell's key: cell coordinates stay within `[0, 2²¹)` (border cells
/// absorb the rest), so `z << 42 | y << 21 | x` fits a `u64`.
const CELL_BITS: u32 = 21;
const CELL_MAX: i32 = (1 << CELL_BITS) - 1;

/// Cells left below the bodies' low corner when the cells are chosen, so bodies that
/// drift down keep distinct cells instead of crowding the border ones.
const CELL_MARGIN: f32 = 1024.0;

/// Cell side, when not given, in units of the mean largest side of the bodies: bodies
/// then touch about (1 + 1/f)³ ≈ 3.4 cells and a cell holds a few bodies.
const CELL_FACTOR: f32 = 2.0;

/// Above this fraction of the entries changing cells in one frame, a full radix sort
/// beats removing and merging them one by one.
const BULK_FRACTION: usize = 8;

/// The cells a body covers, inclusive.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct CellSpan {
    lo: [i32; 3],
    hi: [i32; 3],
}

/// No real span equals this one (cells are never negative): a NaN box has no entries and
/// is re-emitted as soon as its box is a number again.
const NAN_SPAN: CellSpan = CellSpan {
    lo: [-1; 3],
    hi: [-1; 3],
};

impl CellSpan {
    fn cells(&self) -> i64 {
        // Saturating: a box covering the whole range spans 2⁶³ cells.
        (0..3).fold(1i64, |n, k| {
            n.saturating_mul((self.hi[k] - self.lo[k] + 1) as i64)
        })
    }
}

/// A body of the cell being tested, its box gathered next to it.
#[derive(Clone, Copy, Debug)]
struct Cellmate {
    min: Vec3A,
    max: Vec3A,
    id: u32,
    first: u32,
}

/// A uniform grid: every body is in every cell its box touches (up to 4096; larger
/// bodies go to an overflow list tested against all). The grid is one array of
/// `(cell, body)` entries sorted by cell, kept between frames: a body's entries change
/// only when the set of cells it touches does, so a frame drops the stale entries and
/// merges the new ones (a full radix sort when more than an eighth change), and the
/// bodies sharing a cell are then adjacent. A pair sharing several cells is reported
/// only by the cell holding the low corner of the two boxes' overlap, so no hash set of
/// reported pairs is needed.
///
/// Suits scenes of bodies of similar size; the cell side is chosen from the bodies (twice
/// their mean largest side, re-chosen when the body count doubles or halves) or given.
///
/// ```
/// use impact_broad::{BroadPhase, Pair, UniformGrid};
/// use impact_narrow::Aabb;
/// use glam::Vec3;
/// let mut grid = UniformGrid::with_cell_size(1.0);
/// grid.insert(0, Aabb::new(Vec3::splat(-3.0), Vec3::splat(3.0)).unwrap()); // many cells
/// grid.insert(1, Aabb::new(Vec3::splat(2.5), Vec3::splat(2.7)).unwrap());
/// grid.insert(2, Aabb::new(Vec3::splat(9.0), Vec3::splat(9.5)).unwrap());
/// let mut out = Vec::new();
/// grid.pairs(&mut out);
/// assert_eq!(out, vec![Pair::new(0, 1)]);
/// ```
#[derive(Debug, Default, Clone)]
pub struct UniformGrid {
    bodies: Bodies,
    given_cell_size: Option<f32>,
    cell_size: f32,
    inv_cell: f32,
    origin: Vec3,
    /// Live body count when the cells were chosen; 0 forces a choice and a rebuild.
    chosen_for: usize,
    span: Vec<CellSpan>,
    is_big: Vec<bool>,
    big: Vec<u32>,
    /// Bodies whose entries are stale (cell change, insertion, removal).
    respan: Vec<u32>,
    in_respan: Vec<bool>,
    entries: Vec<Entry>,
    fresh: Vec<Entry>,
    scratch: Vec<Entry>,
    cell: Vec<Cellmate>,
    sorter: PairSorter,
}

impl UniformGrid {
    /// A grid that chooses its cell side from the bodies.
    pub fn new() -> Self {
        Self::default()
    }

    /// A grid with a fixed cell side; a non-finite or non-positive side falls back to
    /// choosing it from the bodies.
    pub fn with_cell_size(cell_size: f32) -> Self {
        UniformGrid {
            given_cell_size: (cell_size.is_finite() && cell_size > 0.0).then_some(cell_size),
            ..Self::default()
        }
    }

    /// The cell side in use (chosen at the last [`BroadPhase::pairs`]).
    pub fn cell_size(&self) -> f32 {
        self.cell_size
    }

    fn cell(&self, p: Vec3) -> [i32; 3] {
        let c = cells_of(
            p.extend(0.0),
            self.origin.extend(0.0),
            self.inv_cell,
            CELL_MAX,
        );
        [c.x, c.y, c.z]
    }

    fn span_of(&self, b: &Aabb) -> CellSpan {
        if b.min.is_nan() || b.max.is_nan() {
            return NAN_SPAN;
        }
        CellSpan {
            lo: self.cell(b.min),
            hi: self.cell(b.max),
        }
    }

    /// Sizes the per-body arrays for `id`.
    fn track(&mut self, id: u32) {
        let n = id as usize + 1;
        if self.span.len() < n {
            self.span.resize(n, NAN_SPAN);
            self.is_big.resize(n, false);
            self.in_respan.resize(n, false);
        }
    }

    fn mark(&mut self, id: u32) {
        if self.chosen_for != 0 && !self.in_respan[id as usize] {
            self.in_respan[id as usize] = true;
            self.respan.push(id);
        }
    }

    /// Appends the entries of `id`, whose span is current and small enough to bin.
    fn emit(&self, id: u32, out: &mut Vec<Entry>) {
        let s = self.span[id as usize];
        if s == NAN_SPAN {
            return;
        }
        for z in s.lo[2]..=s.hi[2] {
            for y in s.lo[1]..=s.hi[1] {
                for x in s.lo[0]..=s.hi[0] {
                    out.push(Entry {
                        key: (z as u64) << (2 * CELL_BITS) | (y as u64) << CELL_BITS | x as u64,
                        id,
                        first: (x == s.lo[0]) as u32
                            | ((y == s.lo[1]) as u32) << 1
                            | ((z == s.lo[2]) as u32) << 2,
                    });
                }
            }
        }
    }

    /// Re-chooses the cells (when the body count changed enough) and re-emits every
    /// entry.
    fn rebuild(&mut self) {
        let live = self.bodies.live;
        if self.chosen_for == 0 || live > 2 * self.chosen_for || 2 * live < self.chosen_for {
            self.cell_size = self
                .given_cell_size
                .unwrap_or_else(|| self.bodies.cell_size(CELL_FACTOR));
            self.inv_cell = 1.0 / self.cell_size;
            let (lo, _) = self.bodies.bounds();
            self.origin = lo - Vec3::splat(CELL_MARGIN * self.cell_size);
            self.chosen_for = live.max(1);
        }
        let n = self.bodies.boxes.len();
        self.span.resize(n, NAN_SPAN);
        self.is_big.resize(n, false);
        self.in_respan.clear();
        self.in_respan.resize(n, false);
        self.respan.clear();
        let mut entries = std::mem::take(&mut self.entries);
        entries.clear();
        for id in 0..n {
            self.is_big[id] = false;
            if !self.bodies.alive[id] {
                continue;
            }
            self.span[id] = self.span_of(&self.bodies.boxes[id]);
            self.is_big[id] = self.span[id].cells() > MAX_CELLS_PER_BODY;
            if !self.is_big[id] {
                self.emit(id as u32, &mut entries);
            }
        }
        radix_sort(&mut entries, &mut self.scratch);
        self.entries = entries;
    }

    /// Drops the stale entries and merges the re-emitted bodies'.
    fn refresh(&mut self) {
        let mut fresh = std::mem::take(&mut self.fresh);
        fresh.clear();
        for k in 0..self.respan.len() {
            let i = self.respan[k] as usize;
            self.is_big[i] = self.bodies.alive[i] && self.span[i].cells() > MAX_CELLS_PER_BODY;
            if self.bodies.alive[i] && !self.is_big[i] {
                self.emit(i as u32, &mut fresh);
            }
        }
        fresh.sort_unstable_by_key(|e| e.key);
        // Cells of unchanged bodies keep their keys: the pass only drops and merges.
        refresh_entries(
            &self.entries,
            &fresh,
            &self.in_respan,
            |e| e.key,
            &mut self.scratch,
        );
        std::mem::swap(&mut self.entries, &mut self.scratch);
        for &id in &self.respan {
            self.in_respan[id as usize] = false;
        }
        self.respan.clear();
        self.fresh = fresh;
    }

    /// Tests the bodies of every cell holding two or more against each other.
    fn cell_pairs(&mut self, out: &mut Vec<Pair>) {
        let (entries, boxes, cell) = (&self.entries, &self.bodies.boxes, &mut self.cell);
        let mut hits = PairWriter::new(out);
        let mut start = 0;
        while start < entries.len() {
            let key = entries[start].key;
            let mut end = start + 1;
            while end < entries.len() && entries[end].key == key {
                end += 1;
            }
            if end - start > 1 {
                cell.clear();
                cell.extend(entries[start..end].iter().map(|e| {
                    let b = &boxes[e.id as usize];
                    Cellmate {
                        min: b.min.into(),
                        max: b.max.into(),
                        id: e.id,
                        first: e.first,
                    }
                }));
                for (i, &a) in cell.iter().enumerate() {
                    let rest = &cell[i + 1..];
                    let mut row = hits.row(rest.len());
                    for b in rest {
                        // NaN compares false, so a NaN box overlaps nothing.
                        let overlap = (a.min.cmple(b.max) & b.min.cmple(a.max)).all();
                        row.write(Pair::new(a.id, b.id), overlap & ((a.first | b.first) == 7));
                    }
                }
            }
            start = end;
        }
        hits.finish();
    }
}

impl BroadPhase for UniformGrid {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        self.bodies.insert(id, aabb);
        self.track(id);
        if self.chosen_for != 0 {
            self.span[id as usize] = self.span_of(&aabb);
        }
        // New or replaced: (re-)emit whatever its previous span was.
        self.mark(id);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        if !self.bodies.update(id, aabb) || self.chosen_for == 0 {
            return;
        }
        let i = id as usize;
        // The pair test reads the current boxes, so only a change of cells needs work.
        let s = self.span_of(&aabb);
        if s != self.span[i] {
            self.span[i] = s;
            self.mark(id);
        }
    }

    fn remove(&mut self, id: u32) {
        if self.bodies.remove(id) {
            self.mark(id);
        }
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        let live = self.bodies.live;
        let stale =
            self.chosen_for == 0 || live > 2 * self.chosen_for || 2 * live < self.chosen_for;
        let bulk = self.respan.len() * BULK_FRACTION > self.entries.len().max(64);
        if stale || bulk {
            self.rebuild();
        } else {
            self.refresh();
        }
        self.cell_pairs(out);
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
