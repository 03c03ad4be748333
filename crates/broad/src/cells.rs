//! The sorted entry store under [`SweepAndPrune`](crate::SweepAndPrune) and
//! [`UniformGrid`](crate::UniformGrid): space cut into cells (the sweep's columns are
//! the cells of a grid across two axes), one entry per (cell, body) kept sorted by key
//! between frames, the owner-cell rule that reports a pair once, and the overflow list
//! for bodies too large to bin. The two phases differ only in their [`KeyScheme`], in
//! when they re-choose it, and in how they test the bodies of one cell.

use crate::pair_sort::PairSorter;
use crate::{boxes_overlap, FastRay, Pair};
use glam::{IVec4, Vec4};
use impact_narrow::{Aabb, Ray};

/// Above this fraction of the entries going stale in one frame, re-emitting all of them
/// and radix-sorting beats dropping and merging them one by one.
const BULK_FRACTION: usize = 8;

/// How a phase maps a box to cells and entry keys.
///
/// A cell is three coordinates `c0, c1, c2` in `[0, CELL_MAX]`, keyed
/// `c2 << 2B | c1 << B | c0` with `B = AXIS_BITS`; a scheme binning two axes leaves
/// `c2 = 0`. An entry's key is the cell key shifted left by `ORDER_BITS`, over the
/// body's order within the cell (what the sweep sorts a column by).
pub(crate) trait KeyScheme: Copy + Default + std::fmt::Debug {
    /// Bits of one cell coordinate in a key.
    const AXIS_BITS: u32;
    /// Bits below the cell in an entry's key, for the order within a cell (0: none).
    const ORDER_BITS: u32;
    /// A body covering more cells than this goes to the overflow list and is tested
    /// against every body: binning it would cost more entries than the tests it saves.
    /// The overflow is O(n) per body, so the limit is high enough that only bodies
    /// spanning a good part of the world land there.
    const MAX_CELLS_PER_BODY: i64;
    /// Cell side, when chosen from the bodies, in units of their mean largest side.
    const CELL_FACTOR: f32;
    /// Highest cell coordinate: border cells absorb everything beyond.
    const CELL_MAX: i32 = (1 << Self::AXIS_BITS) - 1;

    /// The body's order key within its cells (0 when `ORDER_BITS` is 0) and the cells
    /// its box covers ([`Span::NAN`] for a box with a NaN coordinate).
    fn locate(&self, b: &Aabb) -> (u32, Span);

    /// The key of cell `c`.
    #[inline(always)]
    fn cell_key(c: [i32; 3]) -> u64 {
        (c[2] as u64) << (2 * Self::AXIS_BITS) | (c[1] as u64) << Self::AXIS_BITS | c[0] as u64
    }

    /// The coordinates of the cell keyed `key`.
    #[inline(always)]
    fn cell_coords(key: u64) -> [i32; 3] {
        let mask = (1u64 << Self::AXIS_BITS) - 1;
        [0, 1, 2].map(|k| ((key >> (k * Self::AXIS_BITS)) & mask) as i32)
    }

    /// The span from the cell holding the low corner to the one holding the high corner.
    #[inline(always)]
    fn span(lo: [i32; 3], hi: [i32; 3]) -> Span {
        Span {
            lo: Self::cell_key(lo),
            hi: Self::cell_key(hi),
        }
    }
}

/// The cells a body covers, inclusive: the keys of the first and the last. Two keys
/// compare as fast as the corners would and take half the room of six coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Span {
    lo: u64,
    hi: u64,
}

impl Span {
    /// The span of a box with a NaN coordinate: no entries. No real span equals it (cell
    /// keys leave the top bit clear), so the body is re-emitted as soon as its box is a
    /// number again, whatever cell it lands in.
    pub const NAN: Span = Span {
        lo: u64::MAX,
        hi: u64::MAX,
    };

    fn cells<K: KeyScheme>(&self) -> i64 {
        let (lo, hi) = (K::cell_coords(self.lo), K::cell_coords(self.hi));
        // Saturating: a box covering the whole range of a 3-D grid spans 2⁶³ cells.
        (0..3).fold(1i64, |n, k| n.saturating_mul((hi[k] - lo[k] + 1) as i64))
    }
}

/// The bits of [`Entry::first`] all set: the owner cell of a pair.
pub(crate) const OWNER: u32 = 0b111;

/// Boxes by caller id, with liveness.
#[derive(Debug, Default, Clone)]
pub(crate) struct Bodies {
    pub boxes: Vec<Aabb>,
    pub alive: Vec<bool>,
    pub live: usize,
}

const EMPTY: Aabb = Aabb {
    min: glam::Vec3::ZERO,
    max: glam::Vec3::ZERO,
};

impl Bodies {
    /// Stores `aabb` for `id`; true when the id was not present.
    pub fn insert(&mut self, id: u32, aabb: Aabb) -> bool {
        let i = id as usize;
        if i >= self.boxes.len() {
            self.boxes.resize(i + 1, EMPTY);
            self.alive.resize(i + 1, false);
        }
        self.boxes[i] = aabb;
        let new = !self.alive[i];
        self.alive[i] = true;
        self.live += new as usize;
        new
    }

    /// Replaces the box of a present id; false when absent.
    pub fn update(&mut self, id: u32, aabb: Aabb) -> bool {
        let i = id as usize;
        if self.alive.get(i) == Some(&true) {
            self.boxes[i] = aabb;
            true
        } else {
            false
        }
    }

    /// Marks `id` absent; false when it already was.
    pub fn remove(&mut self, id: u32) -> bool {
        let i = id as usize;
        if self.alive.get(i) == Some(&true) {
            self.alive[i] = false;
            self.live -= 1;
            true
        } else {
            false
        }
    }

    /// The live boxes.
    pub fn live_boxes(&self) -> impl Iterator<Item = &Aabb> {
        self.boxes
            .iter()
            .zip(&self.alive)
            .filter(|(_, a)| **a)
            .map(|(b, _)| b)
    }

    /// Visits the live bodies whose box the ray meets, in id order (see
    /// [`BroadPhase::ray_traverse`](crate::BroadPhase::ray_traverse)). A scan: the cell
    /// entries are current only after a pair pass, the boxes always, and a query must
    /// see the boxes as last set.
    pub fn ray_traverse(&self, ray: &Ray, mut max_t: f32, visit: &mut dyn FnMut(u32, f32) -> f32) {
        let fast = FastRay::new(ray);
        for (id, (b, alive)) in self.boxes.iter().zip(&self.alive).enumerate() {
            if *alive {
                if let Some(t) = fast.enters(b, max_t) {
                    max_t = visit(id as u32, t).min(max_t);
                }
            }
        }
    }

    /// Visits the live bodies whose box overlaps `aabb`, in id order (a scan, as for rays).
    pub fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        for (id, (b, alive)) in self.boxes.iter().zip(&self.alive).enumerate() {
            if *alive && boxes_overlap(b, aabb) {
                visit(id as u32);
            }
        }
    }

    /// The lowest and highest corners over the live boxes' finite corners (zero when
    /// there are none).
    pub fn bounds(&self) -> (glam::Vec3, glam::Vec3) {
        use glam::Vec3;
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for b in self.live_boxes() {
            if b.min.is_finite() {
                lo = lo.min(b.min);
            }
            if b.max.is_finite() {
                hi = hi.max(b.max);
            }
        }
        let or_zero = |v: Vec3| if v.is_finite() { v } else { Vec3::ZERO };
        (or_zero(lo), or_zero(hi))
    }

    /// `factor` times the mean largest side of the live boxes (1 when there are none).
    pub fn cell_size(&self, factor: f32) -> f32 {
        let (mut n, mut sum) = (0.0f64, 0.0f64);
        for b in self.live_boxes() {
            let side = (b.max - b.min).max_element();
            if side.is_finite() {
                n += 1.0;
                sum += side as f64;
            }
        }
        let size = if n > 0.0 {
            (sum / n) as f32 * factor
        } else {
            1.0
        };
        if size.is_finite() && size > 0.0 {
            size
        } else {
            1.0
        }
    }
}

/// Cell indices of four coordinates at once: `floor((x - origin) / size)` clamped to
/// `[0, max]`, lane by lane. Monotone in `x` (NaN maps to 0), which is all the owner rule
/// needs: clamping only crowds the border cells.
#[inline(always)]
pub(crate) fn cells_of(x: Vec4, origin: Vec4, inv_size: f32, max: i32) -> IVec4 {
    // Clamping before the conversion makes truncation a floor (nothing is negative) and
    // keeps the conversion in range; `max(t, 0)` maps NaN to 0 both on SSE (`maxps`
    // returns its second operand) and in scalar code (`f32::max` ignores NaN). `max` is
    // below 2²⁴, so it is exact in `f32`. No libm `floor` (baseline x86-64 has no
    // SSE4.1), and four lanes per instruction: this runs for every update.
    ((x - origin) * inv_size)
        .max(Vec4::ZERO)
        .min(Vec4::splat(max as f32))
        .as_ivec4()
}

/// Every body's entries, one per cell it covers, sorted by key and kept between frames.
///
/// A body's entries change only when its span does (or, with order bits, their keys
/// follow its order key), so a frame drops the stale bodies' entries, re-keys the rest
/// and merges the re-emitted ones in one pass, nearly linear because bodies move
/// little; when more than an eighth go stale, or the body count doubles or halves, all
/// entries are re-emitted and radix-sorted instead. The entries of a cell are then
/// adjacent ([`Self::cells`]).
#[derive(Debug, Default, Clone)]
pub(crate) struct CellStore<K: KeyScheme> {
    bodies: Bodies,
    keys: K,
    /// Live body count when `keys` were chosen; 0 until they are.
    keyed_for: usize,
    span: Vec<Span>,
    /// Each body's order key within its cells, when the scheme has order bits: the
    /// refresh reads this 4-byte array, not the boxes.
    order: Vec<u32>,
    is_big: Vec<bool>,
    big: Vec<u32>,
    /// Bodies whose entries are stale (span change, insertion, removal).
    stale: Vec<u32>,
    is_stale: Vec<bool>,
    entries: Vec<Entry>,
    fresh: Vec<Entry>,
    scratch: Vec<Entry>,
    sorter: PairSorter,
}

impl<K: KeyScheme> CellStore<K> {
    /// The bodies' boxes.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// The key scheme in use.
    pub fn keys(&self) -> &K {
        &self.keys
    }

    /// Whether the live body count has doubled or halved since the keys were chosen (or
    /// they never were).
    pub fn needs_keys(&self) -> bool {
        let live = self.bodies.live;
        self.keyed_for == 0 || live > 2 * self.keyed_for || 2 * live < self.keyed_for
    }

    /// Whether so many bodies are stale that a rebuild beats a refresh.
    pub fn bulk(&self) -> bool {
        self.stale.len() * BULK_FRACTION > self.entries.len().max(64)
    }

    /// Takes `keys` for the current bodies; [`Self::rebuild`] must follow.
    pub fn choose_keys(&mut self, keys: K) {
        self.keys = keys;
        self.keyed_for = self.bodies.live.max(1);
    }

    /// Sizes the per-body arrays for `id`.
    fn grow(&mut self, id: u32) {
        let n = id as usize + 1;
        if self.span.len() < n {
            self.span.resize(n, Span::NAN);
            if K::ORDER_BITS > 0 {
                self.order.resize(n, 0);
            }
            self.is_big.resize(n, false);
            self.is_stale.resize(n, false);
        }
    }

    fn mark(&mut self, id: u32) {
        if self.keyed_for != 0 && !self.is_stale[id as usize] {
            self.is_stale[id as usize] = true;
            self.stale.push(id);
        }
    }

    /// Adds a body, or replaces its box.
    pub fn insert(&mut self, id: u32, aabb: Aabb) {
        self.bodies.insert(id, aabb);
        self.grow(id);
        if self.keyed_for != 0 {
            self.locate(id, &aabb);
        }
        // New or replaced: (re-)emit whatever its previous span was.
        self.mark(id);
    }

    /// Moves a present body; only a change of span makes work, as the pair tests read
    /// the current boxes.
    #[inline]
    pub fn update(&mut self, id: u32, aabb: Aabb) {
        // From the argument rather than the stored copy: reading back the box just
        // written stalls on store forwarding.
        if self.bodies.update(id, aabb) && self.keyed_for != 0 && self.locate(id, &aabb) {
            self.mark(id);
        }
    }

    /// Removes a present body.
    pub fn remove(&mut self, id: u32) {
        if self.bodies.remove(id) {
            self.mark(id);
        }
    }

    /// Records the order key and span of `id` for the box `b`; true when the span
    /// changed.
    #[inline(always)]
    fn locate(&mut self, id: u32, b: &Aabb) -> bool {
        let i = id as usize;
        let (order, span) = self.keys.locate(b);
        if K::ORDER_BITS > 0 {
            self.order[i] = order;
        }
        // Written only when it changed: most frames leave the array clean in the cache.
        let changed = span != self.span[i];
        if changed {
            self.span[i] = span;
        }
        changed
    }

    /// Appends the entries of `id`, whose span and order are current and which is not
    /// in the overflow list.
    fn emit(&self, id: u32, out: &mut Vec<Entry>) {
        let s = self.span[id as usize];
        if s == Span::NAN {
            return; // overlaps nothing; keeping NaN out lets the pair tests compare plainly
        }
        let order = if K::ORDER_BITS > 0 {
            self.order[id as usize] as u64
        } else {
            0
        };
        let (lo, hi) = (K::cell_coords(s.lo), K::cell_coords(s.hi));
        for c2 in lo[2]..=hi[2] {
            for c1 in lo[1]..=hi[1] {
                for c0 in lo[0]..=hi[0] {
                    out.push(Entry {
                        key: K::cell_key([c0, c1, c2]) << K::ORDER_BITS | order,
                        id,
                        first: (c0 == lo[0]) as u32
                            | ((c1 == lo[1]) as u32) << 1
                            | ((c2 == lo[2]) as u32) << 2,
                    });
                }
            }
        }
    }

    /// Locates every body with the current keys and re-emits every entry.
    pub fn rebuild(&mut self) {
        let n = self.bodies.boxes.len();
        self.span.resize(n, Span::NAN);
        if K::ORDER_BITS > 0 {
            self.order.resize(n, 0);
        }
        self.is_big.resize(n, false);
        self.is_stale.clear();
        self.is_stale.resize(n, false);
        self.stale.clear();
        let mut entries = std::mem::take(&mut self.entries);
        entries.clear();
        for id in 0..n {
            self.is_big[id] = false;
            if !self.bodies.alive[id] {
                continue;
            }
            let b = self.bodies.boxes[id];
            self.locate(id as u32, &b);
            self.is_big[id] = self.span[id].cells::<K>() > K::MAX_CELLS_PER_BODY;
            if !self.is_big[id] {
                self.emit(id as u32, &mut entries);
            }
        }
        radix_sort(&mut entries, &mut self.scratch);
        // Room for the most a refresh can take before `bulk` rebuilds instead (a body
        // counted once, its span grown by a cell each way), so that the first body to
        // cross a cell, which may come long after the scene has settled, allocates
        // nothing.
        let per_body = entries.len().div_ceil(self.bodies.live.max(1)).max(1);
        let most = (entries.len().max(64) / BULK_FRACTION + 1) * per_body * 8;
        self.stale.reserve(n);
        self.fresh.reserve(most);
        // The refresh swaps the two arrays: both need the room.
        self.scratch.reserve(entries.len() + most);
        entries.reserve(most);
        self.entries = entries;
    }

    /// Drops the stale bodies' entries, re-keys the others by their order and merges
    /// the stale bodies' new entries.
    pub fn refresh(&mut self) {
        let mut fresh = std::mem::take(&mut self.fresh);
        fresh.clear();
        for k in 0..self.stale.len() {
            let i = self.stale[k] as usize;
            let alive = self.bodies.alive[i];
            self.is_big[i] = alive && self.span[i].cells::<K>() > K::MAX_CELLS_PER_BODY;
            if alive && !self.is_big[i] {
                self.emit(i as u32, &mut fresh);
            }
        }
        fresh.sort_unstable_by_key(|e| e.key);
        if K::ORDER_BITS == 0 {
            // Unchanged bodies keep their keys: the pass only drops and merges.
            refresh_entries(
                &self.entries,
                &fresh,
                &self.is_stale,
                |e| e.key,
                &mut self.scratch,
            );
        } else {
            let (order, cell) = (&self.order, !0u64 << K::ORDER_BITS);
            refresh_entries(
                &self.entries,
                &fresh,
                &self.is_stale,
                |e| (e.key & cell) | order[e.id as usize] as u64,
                &mut self.scratch,
            );
        }
        std::mem::swap(&mut self.entries, &mut self.scratch);
        for &id in &self.stale {
            self.is_stale[id as usize] = false;
        }
        self.stale.clear();
        self.fresh = fresh;
    }

    /// The entries of each occupied cell in key order, each run sorted by order key.
    pub fn cells(&self) -> impl Iterator<Item = &[Entry]> {
        self.entries
            .chunk_by(|a, b| a.key >> K::ORDER_BITS == b.key >> K::ORDER_BITS)
    }

    /// Appends the overflow bodies' pairs to the cells' pairs in `out` and sorts them.
    pub fn finish(&mut self, out: &mut Vec<Pair>) {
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

/// Pairs between the overflow bodies `big` (ascending ids) and every live body: big
/// against big once, big against each binned body once.
fn overflow_pairs(bodies: &Bodies, big: &[u32], is_big: &[bool], out: &mut Vec<Pair>) {
    for (k, &a) in big.iter().enumerate() {
        let ba = &bodies.boxes[a as usize];
        for &b in &big[k + 1..] {
            if boxes_overlap(ba, &bodies.boxes[b as usize]) {
                out.push(Pair::new(a, b));
            }
        }
        for (id, bb) in bodies.boxes.iter().enumerate() {
            if bodies.alive[id] && !is_big[id] && boxes_overlap(ba, bb) {
                out.push(Pair::new(a, id as u32));
            }
        }
    }
}

/// A body in one cell, as kept sorted between frames: small, so that refreshing,
/// re-sorting and merging move little memory; the bounds a pair test needs are gathered
/// from the bodies just before a cell is tested.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Entry {
    /// The cell's key over the body's order within it (see [`KeyScheme`]).
    pub key: u64,
    pub id: u32,
    /// Bit `k`: this cell is the body's first along axis `k`. A pair is reported only by
    /// the cell that holds the low corner of its overlap, which starts at
    /// `max(min_a, min_b)`: its cell is `max(first_a, first_b)` because [`cells_of`] is
    /// monotone, and a cell both bodies cover is that one iff on every axis it is the
    /// first of one of them. So `(first_a | first_b) == OWNER` exactly in the owner
    /// cell, and no hash set of reported pairs is needed.
    pub first: u32,
}

/// One pass from last frame's `entries` to this frame's, into `out`: drops the entries of
/// bodies marked `stale`, re-keys the others with `rekey`, and merges in `fresh` (sorted).
/// Every entry goes in by insertion from the back of `out`, so the result is sorted
/// whatever the new keys, in linear time when they moved a few places (coherence). A
/// single read and write of the array, instead of separate drop, sort and merge passes:
/// at 10⁶ bodies the array is larger than the caches. Kept out of line: inlined into
/// the store's refresh, the merge ran 10 % more instructions (cachegrind, grid on
/// mixed/10000).
#[inline(never)]
fn refresh_entries(
    entries: &[Entry],
    fresh: &[Entry],
    stale: &[bool],
    rekey: impl Fn(&Entry) -> u64,
    out: &mut Vec<Entry>,
) {
    out.clear();
    out.reserve(entries.len() + fresh.len());
    let mut f = 0;
    for e in entries {
        if stale[e.id as usize] {
            continue;
        }
        let e = Entry {
            key: rekey(e),
            ..*e
        };
        while f < fresh.len() && fresh[f].key <= e.key {
            push_sorted(out, fresh[f]);
            f += 1;
        }
        push_sorted(out, e);
    }
    for &e in &fresh[f..] {
        push_sorted(out, e);
    }
}

/// Appends `e` to the sorted `out`, moving it back past larger keys; equal keys keep
/// their order.
#[inline(always)]
fn push_sorted(out: &mut Vec<Entry>, e: Entry) {
    let mut j = out.len();
    out.push(e);
    while j > 0 && out[j - 1].key > e.key {
        out[j] = out[j - 1];
        j -= 1;
    }
    out[j] = e;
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
