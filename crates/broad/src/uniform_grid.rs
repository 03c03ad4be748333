//! A hashed uniform grid rebuilt every frame by a counting sort.

use crate::cells::{cell_of, overflow_pairs, owns, Bodies};
use crate::pair_sort::{overlap_branchless, PairWriter};
use crate::{BroadPhase, Pair, PairSorter};
use glam::Vec3;
use impact_narrow::Aabb;

/// A body covering more cells than this goes to the overflow list and is tested against
/// every body: binning it would cost more entries than the tests it saves. The overflow
/// is O(n) per body, so the limit is high enough that only bodies spanning a good part
/// of the world land there.
const MAX_CELLS_PER_BODY: u64 = 4096;

/// Cell coordinates stay within `[0, CELL_RANGE]` per axis (border cells absorb the rest).
const CELL_RANGE: i32 = 1 << 20;

/// Cell side, when not given, in units of the mean largest side of the bodies: bodies
/// then touch about (1 + 1/f)³ ≈ 3.4 cells and a cell holds a few bodies.
const CELL_FACTOR: f32 = 2.0;

/// A body in one cell; carries the box so the per-bucket loop reads only the entries.
#[derive(Clone, Copy, Debug)]
struct Entry {
    aabb: Aabb,
    cell: [i32; 3],
    /// The body's first (lowest) cell, for the owner rule.
    first: [i32; 3],
    id: u32,
    bucket: u32,
}

impl Default for Entry {
    fn default() -> Self {
        let zero = glam::Vec3::ZERO;
        Entry {
            aabb: Aabb {
                min: zero,
                max: zero,
            },
            cell: [0; 3],
            first: [0; 3],
            id: 0,
            bucket: 0,
        }
    }
}

/// A spatial hash over a uniform grid: every body is put in every cell its box touches
/// (up to 4096; larger bodies go to an overflow list tested against all), cells are hashed
/// (by linear index, wrapping) into buckets with one counting sort per frame, and a pair
/// found in several shared
/// cells is reported only by the cell holding the low corner of the two boxes' overlap,
/// so no hash set of reported pairs is needed.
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
    origin: Vec3,
    /// Cells per row and per layer of the bodies' bounds when the cells were chosen: the
    /// bucket of a cell is its linear index, so neighbouring cells share cache lines.
    row: u32,
    layer: u32,
    /// Live body count when the cell size was chosen; 0 forces a choice.
    chosen_for: usize,
    first_cell: Vec<[i32; 3]>,
    is_big: Vec<bool>,
    big: Vec<u32>,
    entries: Vec<Entry>,
    sorted: Vec<Entry>,
    bucket_end: Vec<u32>,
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

    fn choose_cells(&mut self) {
        let live = self.bodies.live;
        let stale =
            self.chosen_for == 0 || live > 2 * self.chosen_for || 2 * live < self.chosen_for;
        if !stale {
            return;
        }
        self.chosen_for = live.max(1);
        self.cell_size = self
            .given_cell_size
            .unwrap_or_else(|| self.bodies.cell_size(CELL_FACTOR));
        // The origin puts the bodies' low corner at cell 0, so negative coordinates get
        // the full cell range rather than all clamping into cell 0.
        let (lo, hi) = self.bodies.bounds();
        self.origin = lo;
        let span = hi - lo;
        let dims = |d: f32| ((d / self.cell_size) as u32).saturating_add(1).min(1 << 20);
        self.row = dims(span.x);
        self.layer = self.row.saturating_mul(dims(span.y));
    }

    fn cell(&self, p: Vec3, inv: f32) -> [i32; 3] {
        let o = self.origin;
        [
            cell_of(p.x, o.x, inv, CELL_RANGE),
            cell_of(p.y, o.y, inv, CELL_RANGE),
            cell_of(p.z, o.z, inv, CELL_RANGE),
        ]
    }

    /// Puts every live body in its cells (or the overflow list).
    fn bin(&mut self) {
        let n = self.bodies.boxes.len();
        self.entries.clear();
        self.big.clear();
        self.is_big.clear();
        self.is_big.resize(n, false);
        self.first_cell.resize(n, [0; 3]);
        let inv = 1.0 / self.cell_size;
        for id in 0..n {
            if !self.bodies.alive[id] {
                continue;
            }
            let b = self.bodies.boxes[id];
            let lo = self.cell(b.min, inv);
            let hi = self.cell(b.max, inv);
            let span: u64 = (0..3).map(|k| (hi[k] - lo[k] + 1) as u64).product();
            if span > MAX_CELLS_PER_BODY {
                self.big.push(id as u32);
                self.is_big[id] = true;
                continue;
            }
            self.first_cell[id] = lo;
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        self.entries.push(Entry {
                            aabb: b,
                            cell: [x, y, z],
                            first: lo,
                            id: id as u32,
                            bucket: 0,
                        });
                    }
                }
            }
        }
    }

    /// Counting sort of the entries by hashed cell.
    fn sort_into_buckets(&mut self) {
        let want = (self.entries.len() * 2).next_power_of_two().max(64);
        // Keep the bucket count while it stays within 4x of the need, so steady frames
        // reuse the histogram.
        let buckets = if self.bucket_end.len() < want || self.bucket_end.len() > 4 * want {
            want
        } else {
            self.bucket_end.len()
        };
        let mask = (buckets - 1) as u32;
        let (row, layer) = (self.row, self.layer);
        self.bucket_end.clear();
        self.bucket_end.resize(buckets, 0);
        for e in self.entries.iter_mut() {
            e.bucket = linear_cell(e.cell, row, layer) & mask;
            self.bucket_end[e.bucket as usize] += 1;
        }
        let mut sum = 0u32;
        for c in self.bucket_end.iter_mut() {
            sum += *c;
            *c = sum;
        }
        self.sorted.clear();
        self.sorted.resize(self.entries.len(), Entry::default());
        // Scatter back to front so each bucket's cursor ends at its start and the entries
        // of a bucket keep their emission (id) order.
        for e in self.entries.iter().rev() {
            let end = &mut self.bucket_end[e.bucket as usize];
            *end -= 1;
            self.sorted[*end as usize] = *e;
        }
    }

    fn bucket_pairs(&self, out: &mut Vec<Pair>) {
        let sorted = &self.sorted;
        let mut hits = PairWriter::new(out);
        let mut start = 0;
        while start < sorted.len() {
            let bucket = sorted[start].bucket;
            let mut end = start + 1;
            while end < sorted.len() && sorted[end].bucket == bucket {
                end += 1;
            }
            for i in start..end {
                let a = &sorted[i];
                hits.reserve(end - i);
                for b in &sorted[i + 1..end] {
                    // Same bucket may be a hash collision: compare the cells themselves.
                    let owner = (0..3).all(|k| owns(a.cell[k], a.first[k], b.first[k]));
                    let hit = (a.cell == b.cell) & owner & overlap_branchless(&a.aabb, &b.aabb);
                    hits.write(Pair::new(a.id, b.id), hit);
                }
            }
            start = end;
        }
        hits.finish();
    }
}

/// The hash of a cell: its linear index in the bounds the cells were chosen for,
/// wrapping. Inside those bounds distinct cells collide only when the table is smaller
/// than the grid; bodies emitted in space order then fill buckets almost in order,
/// which keeps the counting sort's scatter cache-friendly (a mixing hash made it the
/// most expensive step). Cells outside (bodies that moved away) still hash, just with
/// more collisions, which the per-entry cell comparison absorbs.
#[inline(always)]
fn linear_cell(c: [i32; 3], row: u32, layer: u32) -> u32 {
    (c[0] as u32)
        .wrapping_add((c[1] as u32).wrapping_mul(row))
        .wrapping_add((c[2] as u32).wrapping_mul(layer))
}

impl BroadPhase for UniformGrid {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        self.bodies.insert(id, aabb);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        self.bodies.update(id, aabb);
    }

    fn remove(&mut self, id: u32) {
        self.bodies.remove(id);
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        self.choose_cells();
        self.bin();
        self.sort_into_buckets();
        self.bucket_pairs(out);
        overflow_pairs(&self.bodies, &self.big, &self.is_big, out);
        self.sorter.sort(out);
    }
}
