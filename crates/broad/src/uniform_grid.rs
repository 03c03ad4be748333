//! A uniform grid kept as one sorted array of (cell, body) entries.

use crate::cells::{cells_of, CellStore, KeyScheme, Span, OWNER};
use crate::pair_sort::PairWriter;
use crate::{BroadPhase, Pair};
use glam::{Vec3, Vec3A};
use impact_narrow::{Aabb, Ray};

/// Cells left below the bodies' low corner when the cells are chosen, so bodies that
/// drift down keep distinct cells instead of crowding the border ones.
const CELL_MARGIN: f32 = 1024.0;

/// The cell scheme: a cell is `(x, y, z)`; entries have no order within a cell.
#[derive(Clone, Copy, Debug, Default)]
struct CellKeys {
    origin: Vec3,
    inv_cell: f32,
}

impl KeyScheme for CellKeys {
    /// Cell coordinates stay within `[0, 2²¹)`, so a cell's key fits a `u64`.
    const AXIS_BITS: u32 = 21;
    const ORDER_BITS: u32 = 0;
    /// 16 cells a side.
    const MAX_CELLS_PER_BODY: i64 = 16 * 16 * 16;
    /// Bodies then touch about (1 + 1/f)³ ≈ 3.4 cells and a cell holds a few bodies.
    const CELL_FACTOR: f32 = 2.0;

    #[inline(always)]
    fn locate(&self, b: &Aabb) -> (u32, Span) {
        if b.min.is_nan() || b.max.is_nan() {
            return (0, Span::NAN);
        }
        let cell = |p: Vec3| {
            let c = cells_of(
                p.extend(0.0),
                self.origin.extend(0.0),
                self.inv_cell,
                Self::CELL_MAX,
            );
            [c.x, c.y, c.z]
        };
        (0, Self::span(cell(b.min), cell(b.max)))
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
    cells: CellStore<CellKeys>,
    given_cell_size: Option<f32>,
    cell_size: f32,
    cell: Vec<Cellmate>,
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

    /// Re-chooses the cells from the bodies (or the given side).
    fn choose_cells(&mut self) {
        let bodies = self.cells.bodies();
        self.cell_size = self
            .given_cell_size
            .unwrap_or_else(|| bodies.cell_size(CellKeys::CELL_FACTOR));
        let (lo, _) = bodies.bounds();
        self.cells.choose_keys(CellKeys {
            origin: lo - Vec3::splat(CELL_MARGIN * self.cell_size),
            inv_cell: 1.0 / self.cell_size,
        });
    }

    /// Tests the bodies of every cell holding two or more against each other.
    fn cell_pairs(&mut self, out: &mut Vec<Pair>) {
        let (boxes, cell) = (&self.cells.bodies().boxes, &mut self.cell);
        let mut hits = PairWriter::new(out);
        for run in self.cells.cells().filter(|run| run.len() > 1) {
            cell.clear();
            cell.extend(run.iter().map(|e| {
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
                    row.write(
                        Pair::new(a.id, b.id),
                        overlap & ((a.first | b.first) == OWNER),
                    );
                }
            }
        }
        hits.finish();
    }
}

impl BroadPhase for UniformGrid {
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
        // Unlike the sweep's axes, the cells stay put through a bulk change: the side
        // depends on the body sizes, not on where the bodies are.
        let recount = self.cells.needs_keys();
        if recount {
            self.choose_cells();
        }
        if recount || self.cells.bulk() {
            self.cells.rebuild();
        } else {
            self.cells.refresh();
        }
        self.cell_pairs(out);
        self.cells.finish(out);
    }
}
