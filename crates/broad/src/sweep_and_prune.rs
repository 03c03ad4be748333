//! Sweep-and-prune over columns (multi-SAP): sorted endpoints on one axis, space cut
//! into columns across the other two.

use crate::cells::{cells_of, Bodies, CellStore, Entry, KeyScheme, Span, OWNER};
use crate::pair_sort::PairWriter;
use crate::{centre_variance, BroadPhase, Pair};
use glam::{Vec3, Vec3Swizzles, Vec4, Vec4Swizzles};
use impact_narrow::{Aabb, Ray};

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
    cells: CellStore<ColumnKeys>,
    column: Vec<Swept>,
}

/// The column scheme: the sweep axis, then the two column axes; a column is the cell
/// `(v, u)` of the grid across the column axes, and an entry's order within it is
/// `ordered(min)` on the sweep axis.
#[derive(Clone, Copy, Debug, Default)]
struct ColumnKeys {
    axes: [usize; 3],
    origin: [f32; 2],
    inv_column: f32,
}

impl KeyScheme for ColumnKeys {
    /// A column coordinate fits in 16 bits, a column in 32.
    const AXIS_BITS: u32 = 16;
    const ORDER_BITS: u32 = 32;
    /// 16 columns a side, as the grid's limit is 16 cells a side.
    const MAX_CELLS_PER_BODY: i64 = 16 * 16;
    /// Wider columns hold more bodies per sweep, narrower ones put a body in more
    /// columns; 2.5 was a few percent faster than 2 and 3 on the benchmark scenes (1.5
    /// and below put too many entries).
    const CELL_FACTOR: f32 = 2.5;

    #[inline(always)]
    fn locate(&self, b: &Aabb) -> (u32, Span) {
        let (lo, hi) = (to_axes(self.axes[0], b.min), to_axes(self.axes[0], b.max));
        let cross = Vec4::new(lo.y, lo.z, hi.y, hi.z);
        if lo.x.is_nan() | hi.x.is_nan() | cross.is_nan_mask().any() {
            return (0, Span::NAN);
        }
        let [ou, ov] = self.origin;
        let origin = Vec4::new(ou, ov, ou, ov);
        let [u0, v0, u1, v1] = cells_of(cross, origin, self.inv_column, Self::CELL_MAX).to_array();
        (ordered(lo.x), Self::span([v0, u0, 0], [v1, u1, 0]))
    }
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
        self.cells.keys().axes[0]
    }

    /// Re-chooses the axes and columns and re-emits every entry.
    fn rebuild(&mut self) {
        let bodies = self.cells.bodies();
        let sweep = choose_sweep_axis(bodies);
        let axes = [sweep, (sweep + 1) % 3, (sweep + 2) % 3];
        let (lo, _) = bodies.bounds();
        self.cells.choose_keys(ColumnKeys {
            axes,
            origin: [lo[axes[1]], lo[axes[2]]],
            inv_column: 1.0 / bodies.cell_size(ColumnKeys::CELL_FACTOR),
        });
        self.cells.rebuild();
    }

    /// Sweeps every column of the sorted entries.
    fn sweep(&mut self, out: &mut Vec<Pair>) {
        let mut hits = PairWriter::new(out);
        let boxes = &self.cells.bodies().boxes;
        let sweep = self.cells.keys().axes[0];
        for run in self.cells.cells() {
            gather(run, boxes, sweep, &mut self.column);
            sweep_column(&self.column, &mut hits);
        }
        hits.finish();
    }
}

/// Loads the bounds of one column's entries into `column`.
fn gather(run: &[Entry], boxes: &[Aabb], sweep: usize, column: &mut Vec<Swept>) {
    column.clear();
    column.extend(run.iter().map(|e| {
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
            let hit = b.cross.cmple(reach).all() & ((a.first | b.first) == OWNER);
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
        self.cells.insert(id, aabb);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        self.cells.update(id, aabb);
    }

    fn remove(&mut self, id: u32) {
        self.cells.remove(id);
    }

    fn ray_traverse(&self, ray: &Ray, max_t: f32, visit: &mut dyn FnMut(u32, f32) -> f32) {
        self.cells.bodies().ray_traverse(ray, max_t, visit);
    }

    fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        self.cells.bodies().aabb_traverse(aabb, visit);
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        if self.cells.needs_keys() || self.cells.bulk() {
            self.rebuild();
        } else {
            self.cells.refresh();
        }
        self.sweep(out);
        self.cells.finish(out);
    }
}
