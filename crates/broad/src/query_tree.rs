//! A read-only view of the bodies' tight boxes shaped for queries: a 4-wide tree built
//! by binned SAH, the four children's boxes in structure-of-arrays lanes (one SIMD slab
//! or overlap test for four boxes), each lane one body or one subtree.
//!
//! A broad phase's own tree serves its pair pass: fat leaves, shaped by insertion order,
//! binary. Queries want the opposite trade, so [`QueryView`] keeps this second tree
//! beside it, made when a query finds the boxes changed since the last one: refitted in
//! O(n) when only boxes moved, rebuilt when bodies came or went or the refitted tree's
//! cost drifted past [`REBUILD_GROWTH`] of the built one's. A frame that runs no query
//! pays for nothing but marking it out of date.
//!
//! The lane tests compute the same f32 values as [`FastRay::enters`](crate::FastRay) and
//! [`boxes_overlap`](crate::boxes_overlap) on a body's lane, so the traversals report
//! exactly what the scalar tests over every box would. The slab test picks each axis's
//! entry plane by the sign of the ray's direction, which equals the min/max of the two
//! plane distances only for boxes with `min <= max`: a box with a NaN or an inverted
//! axis makes the view decline ([`QueryView::tree`] answers `None`) and the caller
//! answers by its own structure.

use glam::{Vec3, Vec4};
use impact_narrow::{Aabb, Ray};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

/// A lane link's high bit marks a body; without it the link is a node index.
const LEAF: u32 = 1 << 31;
/// No parent (the root).
const NONE: u32 = u32::MAX;
/// Binned SAH bins per split.
const BINS: usize = 16;
/// Below this depth splits follow the SAH; deeper ones split at the median, so the depth
/// stays under `SAH_DEPTH + log4(n)` whatever the boxes (the SAH alone can peel one body
/// per level off a skewed set).
const SAH_DEPTH: u32 = 32;
/// Traversal stack entries kept on the call stack: a visited node leaves at most three
/// lanes pushed per level, so this holds a descent through 20 levels (a million bodies
/// take about 12); a deeper one goes on recursively.
const STACK: usize = 64;
/// A refitted tree whose cost (the summed box areas) grew past this factor of the cost
/// it was built with is rebuilt.
const REBUILD_GROWTH: f32 = 1.5;

/// Four children: boxes in lanes, links beside them.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node4 {
    /// `[min x, max x, min y, max y, min z, max z]`, four lanes each; an unused lane
    /// holds the inverted empty box, and `valid` masks it out.
    planes: [Vec4; 6],
    /// Each lane's node index, or `LEAF | body`.
    link: [u32; 4],
    /// Per direction octant (bit `a` set when the direction's component `a` is
    /// negative), the lanes from far to near, two bits per lane, the farthest lowest.
    order: [u8; 8],
    /// The lanes in use.
    valid: u32,
}

const EMPTY_NODE: Node4 = Node4 {
    planes: [
        Vec4::INFINITY,
        Vec4::NEG_INFINITY,
        Vec4::INFINITY,
        Vec4::NEG_INFINITY,
        Vec4::INFINITY,
        Vec4::NEG_INFINITY,
    ],
    link: [NONE; 4],
    order: [0b11_10_01_00; 8],
    valid: 0,
};

impl Node4 {
    fn set_lane(&mut self, lane: usize, b: &Aabb) {
        let p = &mut self.planes;
        p[0][lane] = b.min.x;
        p[1][lane] = b.max.x;
        p[2][lane] = b.min.y;
        p[3][lane] = b.max.y;
        p[4][lane] = b.min.z;
        p[5][lane] = b.max.z;
    }

    fn lane(&self, lane: usize) -> Aabb {
        let p = &self.planes;
        Aabb {
            min: Vec3::new(p[0][lane], p[2][lane], p[4][lane]),
            max: Vec3::new(p[1][lane], p[3][lane], p[5][lane]),
        }
    }

    /// The union of the lanes in use.
    fn union(&self) -> Aabb {
        let mut lanes = (0..4).filter(|&l| self.valid & (1 << l) != 0);
        let first = lanes.next().map_or(EMPTY_NODE.lane(0), |l| self.lane(l));
        lanes.fold(first, |u, l| u.merged(&self.lane(l)))
    }

    /// Orders the lanes along each octant's diagonal, by their boxes' centres.
    fn set_orders(&mut self) {
        let used = self.valid.count_ones() as usize;
        let centres: [Vec3; 4] = std::array::from_fn(|l| {
            let b = self.lane(l);
            b.min + b.max
        });
        for octant in 0..8 {
            let s = Vec3::new(
                if octant & 1 != 0 { -1.0 } else { 1.0 },
                if octant & 2 != 0 { -1.0 } else { 1.0 },
                if octant & 4 != 0 { -1.0 } else { 1.0 },
            );
            let mut lanes = [0usize, 1, 2, 3];
            // Farthest along the direction first: it is pushed first and popped last.
            lanes[..used].sort_by(|&a, &b| {
                s.dot(centres[b])
                    .total_cmp(&s.dot(centres[a]))
                    .then(a.cmp(&b))
            });
            self.order[octant] = lanes
                .iter()
                .enumerate()
                .fold(0u8, |o, (slot, &l)| o | ((l as u8) << (2 * slot)));
        }
    }

    /// Each lane's entry parameter and the mask of lanes the ray enters within `max_t`.
    #[inline(always)]
    fn entries(&self, ray: &WideRay, max_t: f32) -> (Vec4, u32) {
        let p = &self.planes;
        let s = ray.signs;
        let (ex, ey, ez) = (s & 1, 2 + ((s >> 1) & 1), 4 + ((s >> 2) & 1));
        let (near, far) = if ray.parallel == 0 {
            // `^ 1` turns an entry plane into its axis's exit plane.
            let nx = (p[ex] - ray.origin[0]) * ray.inv[0];
            let fx = (p[ex ^ 1] - ray.origin[0]) * ray.inv[0];
            let ny = (p[ey] - ray.origin[1]) * ray.inv[1];
            let fy = (p[ey ^ 1] - ray.origin[1]) * ray.inv[1];
            let nz = (p[ez] - ray.origin[2]) * ray.inv[2];
            let fz = (p[ez ^ 1] - ray.origin[2]) * ray.inv[2];
            (nx.max(ny).max(nz), fx.min(fy).min(fz))
        } else {
            return self.entries_parallel(ray, max_t);
        };
        let near = near.max(Vec4::ZERO);
        let far = far.min(Vec4::splat(max_t));
        (near, near.cmple(far).bitmask() & self.valid)
    }

    /// [`entries`](Self::entries) for a ray with a zero direction component: on that
    /// axis the closed slab must hold the origin, and it bounds no parameter.
    #[cold]
    fn entries_parallel(&self, ray: &WideRay, max_t: f32) -> (Vec4, u32) {
        let p = &self.planes;
        let (mut near, mut far) = (Vec4::NEG_INFINITY, Vec4::splat(max_t));
        let mut inside = self.valid;
        for axis in 0..3 {
            let (lo, hi) = (p[2 * axis], p[2 * axis + 1]);
            let o = ray.origin[axis];
            if ray.parallel & (1 << axis) != 0 {
                inside &= (lo.cmple(o) & o.cmple(hi)).bitmask();
            } else {
                let (t0, t1) = ((lo - o) * ray.inv[axis], (hi - o) * ray.inv[axis]);
                let neg = ray.signs & (1 << axis) != 0;
                let (n, f) = if neg { (t1, t0) } else { (t0, t1) };
                near = near.max(n);
                far = far.min(f);
            }
        }
        // Zero second, as in `entries`: a `-0` entry comes out `+0`, as the scalar
        // test's `max(0.0)` gives it.
        let near = near.max(Vec4::ZERO);
        (near, near.cmple(far).bitmask() & inside)
    }

    /// The mask of lanes whose boxes overlap `q` (closed).
    #[inline(always)]
    fn overlaps(&self, q: &WideBox) -> u32 {
        let p = &self.planes;
        let m = p[0].cmple(q.max[0])
            & q.min[0].cmple(p[1])
            & p[2].cmple(q.max[1])
            & q.min[1].cmple(p[3])
            & p[4].cmple(q.max[2])
            & q.min[2].cmple(p[5]);
        m.bitmask() & self.valid
    }
}

/// A ray in lane form.
struct WideRay {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
    /// Bit `a` set when the direction's component `a` is negative: the ray enters that
    /// axis's slab through its maximum.
    signs: usize,
    /// Bit `a` set when the direction's component `a` is zero.
    parallel: u32,
}

impl WideRay {
    /// The lane form of `ray`, or `None` for one the scalar test treats in ways the
    /// lanes do not (a non-finite origin or direction component, or one so small that
    /// its reciprocal overflows).
    fn new(ray: &Ray) -> Option<WideRay> {
        let (o, d) = (ray.origin, ray.dir);
        let inv = Vec3::ONE / d;
        let parallel = d.cmpeq(Vec3::ZERO).bitmask();
        let moving_ok = (0..3).all(|a| parallel & (1 << a) != 0 || inv[a].is_finite());
        if !o.is_finite() || !d.is_finite() || !moving_ok {
            return None;
        }
        Some(WideRay {
            origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            signs: d.is_negative_bitmask() as usize & 7,
            parallel,
        })
    }
}

/// A query box in lane form.
struct WideBox {
    min: [Vec4; 3],
    max: [Vec4; 3],
}

impl WideBox {
    fn new(b: &Aabb) -> WideBox {
        WideBox {
            min: [b.min.x, b.min.y, b.min.z].map(Vec4::splat),
            max: [b.max.x, b.max.y, b.max.z].map(Vec4::splat),
        }
    }
}

/// A body to place: its id, box and doubled centre.
#[derive(Clone, Copy, Debug)]
struct Item {
    id: u32,
    aabb: Aabb,
    centre: Vec3,
}

/// A box the lane tests answer as the scalar tests do.
fn well_formed(b: &Aabb) -> bool {
    b.min.cmple(b.max).all()
}

fn union(items: &[Item]) -> Aabb {
    items
        .iter()
        .skip(1)
        .fold(items[0].aabb, |u, it| u.merged(&it.aabb))
}

/// Splits `items` in two non-empty parts, the cheaper by the binned surface area
/// heuristic along the longest axis of the centres (at depth `SAH_DEPTH` and beyond, or
/// when the centres coincide, at the median); returns the first part's length.
fn split(items: &mut [Item], depth: u32) -> usize {
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for it in items.iter() {
        lo = lo.min(it.centre);
        hi = hi.max(it.centre);
    }
    let d = hi - lo;
    let axis = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let extent = d[axis];
    if depth < SAH_DEPTH && extent > 0.0 && extent.is_finite() {
        if let Some(mid) = sah_split(items, axis, lo[axis], extent) {
            return mid;
        }
    }
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| {
        a.centre[axis]
            .total_cmp(&b.centre[axis])
            .then(a.id.cmp(&b.id))
    });
    mid
}

fn sah_split(items: &mut [Item], axis: usize, lo: f32, extent: f32) -> Option<usize> {
    let scale = BINS as f32 / extent;
    let bin = |it: &Item| (((it.centre[axis] - lo) * scale) as usize).min(BINS - 1);
    let mut count = [0u32; BINS];
    let mut boxes = [None::<Aabb>; BINS];
    for it in items.iter() {
        let b = bin(it);
        count[b] += 1;
        boxes[b] = Some(boxes[b].map_or(it.aabb, |u| u.merged(&it.aabb)));
    }
    let area = |b: Option<Aabb>| b.map_or(0.0, |b| b.half_area());
    // Right-to-left sweep: the cost of bins `i..` for every split plane.
    let mut right = [0.0f32; BINS];
    let (mut acc, mut n) = (None::<Aabb>, 0u32);
    for i in (1..BINS).rev() {
        acc = match (acc, boxes[i]) {
            (Some(a), Some(b)) => Some(a.merged(&b)),
            (a, b) => a.or(b),
        };
        n += count[i];
        right[i] = n as f32 * area(acc);
    }
    let (mut acc, mut n) = (None::<Aabb>, 0u32);
    let mut best: Option<(f32, usize)> = None;
    for i in 0..BINS - 1 {
        acc = match (acc, boxes[i]) {
            (Some(a), Some(b)) => Some(a.merged(&b)),
            (a, b) => a.or(b),
        };
        n += count[i];
        if n == 0 || n as usize == items.len() {
            continue;
        }
        let cost = n as f32 * area(acc) + right[i + 1];
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, i));
        }
    }
    let (_, last) = best?;
    // Partition: the bins up to `last` to the front.
    let mut front = 0;
    for i in 0..items.len() {
        if bin(&items[i]) <= last {
            items.swap(front, i);
            front += 1;
        }
    }
    Some(front)
}

/// The 4-wide query tree over every body's tight box.
#[derive(Clone, Debug, Default)]
pub(crate) struct QueryTree {
    /// Node 0 is the root; a node's children come after it.
    nodes: Vec<Node4>,
    /// Each node's `(parent << 2) | lane`, `NONE` for the root.
    parent: Vec<u32>,
    /// Each body's `(node << 2) | lane`, `NONE` when absent.
    slot: Vec<u32>,
    /// The topology epoch the tree was built at.
    epoch: u64,
    /// The summed box areas it was built with.
    built_cost: f32,
    /// Every box is well formed: the lane tests answer as the scalar ones.
    usable: bool,
    items: Vec<Item>,
    /// The build's pending subtrees: (range, parent node, lane in it, depth).
    work: Vec<(usize, usize, u32, usize, u32)>,
}

impl QueryTree {
    /// Rebuilds over the present bodies' boxes.
    fn build(&mut self, tight: &[Aabb], present: &[bool], epoch: u64) {
        self.nodes.clear();
        self.parent.clear();
        self.slot.clear();
        self.slot.resize(present.len(), NONE);
        self.epoch = epoch;
        self.items.clear();
        let ids = (0..present.len()).filter(|&i| present[i]);
        self.items.extend(ids.map(|i| Item {
            id: i as u32,
            aabb: tight[i],
            centre: tight[i].min + tight[i].max,
        }));
        self.usable =
            present.len() < LEAF as usize && self.items.iter().all(|it| well_formed(&it.aabb));
        if !self.usable || self.items.is_empty() {
            return;
        }
        let mut items = std::mem::take(&mut self.items);
        // Node indices grow down the tree: a node is made when its entry is taken.
        let mut work = std::mem::take(&mut self.work);
        work.clear();
        work.push((0, items.len(), NONE, 0usize, 0u32));
        while let Some((start, end, parent, lane, depth)) = work.pop() {
            let index = self.nodes.len() as u32;
            self.nodes.push(EMPTY_NODE);
            self.parent.push(if parent == NONE {
                NONE
            } else {
                (parent << 2) | lane as u32
            });
            let range = &mut items[start..end];
            let mut groups = [(0, 0); 4];
            let mut n = 0;
            if range.len() <= 4 {
                for (i, g) in groups.iter_mut().enumerate().take(range.len()) {
                    *g = (i, i + 1);
                }
                n = range.len();
            } else {
                let mid = split(range, depth);
                for (a, b) in [(0, mid), (mid, range.len())] {
                    if b - a > 1 {
                        let m = a + split(&mut range[a..b], depth);
                        groups[n] = (a, m);
                        groups[n + 1] = (m, b);
                        n += 2;
                    } else {
                        groups[n] = (a, b);
                        n += 1;
                    }
                }
            }
            let node = &mut self.nodes[index as usize];
            for (l, &(a, b)) in groups[..n].iter().enumerate() {
                let part = &range[a..b];
                node.set_lane(l, &union(part));
                node.valid |= 1 << l;
                if part.len() == 1 {
                    node.link[l] = LEAF | part[0].id;
                    self.slot[part[0].id as usize] = (index << 2) | l as u32;
                } else {
                    work.push((start + a, start + b, index, l, depth + 1));
                }
            }
            node.set_orders();
        }
        // Internal lanes were set when their nodes were queued; fill the links now.
        for i in 1..self.nodes.len() {
            let p = self.parent[i];
            self.nodes[(p >> 2) as usize].link[(p & 3) as usize] = i as u32;
        }
        self.items = items;
        self.work = work;
        self.built_cost = self.cost();
    }

    /// The summed areas of the subtree boxes, the SAH's measure of a tree.
    fn cost(&self) -> f32 {
        self.nodes
            .iter()
            .skip(1)
            .map(|n| n.union().half_area())
            .sum()
    }

    /// Refits the boxes of an unchanged set of bodies; `false` when the tree must be
    /// rebuilt instead (a box is not well formed, or the tree's cost drifted).
    fn refit(&mut self, tight: &[Aabb], present: &[bool]) -> bool {
        for (id, &s) in self.slot.iter().enumerate() {
            if s == NONE || !present[id] {
                continue;
            }
            let b = &tight[id];
            if !well_formed(b) {
                return false;
            }
            self.nodes[(s >> 2) as usize].set_lane((s & 3) as usize, b);
        }
        let mut cost = 0.0;
        for i in (1..self.nodes.len()).rev() {
            let u = self.nodes[i].union();
            cost += u.half_area();
            let p = self.parent[i];
            self.nodes[(p >> 2) as usize].set_lane((p & 3) as usize, &u);
        }
        cost <= REBUILD_GROWTH * self.built_cost
    }

    /// Brings the tree up to date with the boxes.
    fn sync(&mut self, tight: &[Aabb], present: &[bool], epoch: u64) {
        if self.epoch != epoch || !self.usable || !self.refit(tight, present) {
            self.build(tight, present, epoch);
        }
    }

    /// The ray traversal from the root, as [`BroadPhase::ray_traverse`](crate::BroadPhase)
    /// states it; `false` when the ray is one the lanes do not take (nothing visited).
    pub(crate) fn ray_traverse(
        &self,
        ray: &Ray,
        max_t: f32,
        visit: &mut dyn FnMut(u32, f32) -> f32,
    ) -> bool {
        let Some(wide) = WideRay::new(ray) else {
            return false;
        };
        if !self.nodes.is_empty() {
            // The scalar test takes a NaN limit as no limit (`f32::min` drops NaN).
            let max_t = if max_t.is_nan() { f32::INFINITY } else { max_t };
            self.ray_from(0, &wide, max_t, visit);
        }
        true
    }

    fn ray_from(
        &self,
        root: u32,
        ray: &WideRay,
        mut max_t: f32,
        visit: &mut dyn FnMut(u32, f32) -> f32,
    ) -> f32 {
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (root, 0.0);
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let (link, t) = stack[len];
            if t > max_t {
                continue;
            }
            if link & LEAF != 0 {
                max_t = visit(link & !LEAF, t).min(max_t);
                continue;
            }
            let node = &self.nodes[link as usize];
            let (near, mask) = node.entries(ray, max_t);
            if mask == 0 {
                continue;
            }
            let near = near.to_array();
            let order = node.order[ray.signs];
            for slot in 0..4 {
                let lane = ((order >> (2 * slot)) & 3) as usize;
                if mask & (1 << lane) == 0 {
                    continue;
                }
                let (link, t) = (node.link[lane], near[lane]);
                if len < STACK {
                    stack[len] = (link, t);
                    len += 1;
                } else if link & LEAF != 0 {
                    // Deeper than the build allows; kept for safety, not speed.
                    if t <= max_t {
                        max_t = visit(link & !LEAF, t).min(max_t);
                    }
                } else {
                    max_t = self.ray_from(link, ray, max_t, visit);
                }
            }
        }
        max_t
    }

    /// The box traversal, as [`BroadPhase::aabb_traverse`](crate::BroadPhase) states it.
    pub(crate) fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        if !self.nodes.is_empty() {
            self.aabb_from(0, &WideBox::new(aabb), visit);
        }
    }

    fn aabb_from(&self, root: u32, q: &WideBox, visit: &mut dyn FnMut(u32)) {
        let mut stack = [0u32; STACK];
        stack[0] = root;
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let node = &self.nodes[stack[len] as usize];
            let mut mask = node.overlaps(q);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let link = node.link[lane];
                if link & LEAF != 0 {
                    visit(link & !LEAF);
                } else if len < STACK {
                    stack[len] = link;
                    len += 1;
                } else {
                    self.aabb_from(link, q, visit);
                }
            }
        }
    }
}

/// A [`QueryTree`] kept beside a broad phase and brought up to date by the first query
/// after the boxes changed.
///
/// The owner calls [`boxes_changed`](Self::boxes_changed) or
/// [`bodies_changed`](Self::bodies_changed) from its `&mut` methods; a query under `&self`
/// then refits or rebuilds the tree once, behind a [`OnceLock`], so concurrent queries
/// share one update and later ones read the tree without a lock (a visit may even query
/// again).
///
/// A refit costs about as much as 1/32 of the bodies' worth of queries saves, a rebuild
/// as much as half of them: until that many queries asked since the last change, they
/// are left to the owner's own structure (`tree` answers `None`), so a step that makes a
/// few queries among many moving bodies does not pay for a tree it hardly uses.
#[derive(Debug, Default)]
pub(crate) struct QueryView {
    tree: OnceLock<QueryTree>,
    /// The last tree, kept for its buffers and, when only boxes moved, its shape.
    spare: Mutex<Option<QueryTree>>,
    /// Bumped when bodies come or go: the tree's shape no longer fits.
    epoch: u64,
    /// The spare tree can be refitted (no body came or went since it was built).
    refit_ready: bool,
    /// Queries asked since the last change.
    asked: AtomicUsize,
}

impl Clone for QueryView {
    fn clone(&self) -> Self {
        // A clone makes its own tree when first queried.
        QueryView {
            epoch: self.epoch,
            ..QueryView::default()
        }
    }
}

impl QueryView {
    /// Some body's box changed.
    #[inline]
    pub(crate) fn boxes_changed(&mut self) {
        *self.asked.get_mut() = 0;
        if let Some(tree) = self.tree.take() {
            self.refit_ready = tree.usable && tree.epoch == self.epoch;
            *self.spare.get_mut().unwrap_or_else(PoisonError::into_inner) = Some(tree);
        }
    }

    /// A body was inserted or removed.
    #[inline]
    pub(crate) fn bodies_changed(&mut self) {
        self.epoch = self.epoch.wrapping_add(1);
        self.boxes_changed();
        self.refit_ready = false;
    }

    /// The tree over `tight[id]` for every `present[id]` (`live` of them), brought up to
    /// date; `None` while too few queries asked since the last change to pay for that,
    /// or when some box is one the lane tests do not answer as the scalar ones.
    pub(crate) fn tree(&self, tight: &[Aabb], present: &[bool], live: usize) -> Option<&QueryTree> {
        if self.tree.get().is_none() {
            let worth = if self.refit_ready {
                live / 32
            } else {
                live / 2
            };
            if self.asked.fetch_add(1, Ordering::Relaxed) < worth {
                return None;
            }
        }
        let tree = self.tree.get_or_init(|| {
            let spare = self
                .spare
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .take();
            let mut tree = spare.unwrap_or_default();
            tree.sync(tight, present, self.epoch);
            tree
        });
        tree.usable.then_some(tree)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{boxes_overlap, FastRay};

    fn boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = impact_rng::SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 20.0;
                let h = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) + 0.05;
                Aabb {
                    min: c - h,
                    max: c + h,
                }
            })
            .collect()
    }

    #[test]
    fn lanes_answer_as_the_scalar_tests_on_axis_parallel_rays() {
        let tight = boxes(2000, 3);
        let present = vec![true; tight.len()];
        let mut tree = QueryTree::default();
        tree.build(&tight, &present, 0);
        assert!(tree.usable);
        let dirs = [
            Vec3::X,
            -Vec3::Y,
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.3, -0.5, 0.8),
        ];
        for (k, dir) in dirs.into_iter().enumerate() {
            let ray = Ray::new(Vec3::splat(10.0 + 0.3 * k as f32) - 15.0 * dir, dir);
            let fast = FastRay::new(&ray);
            let mut want: Vec<(u32, f32)> = (0..tight.len() as u32)
                .filter_map(|i| fast.enters(&tight[i as usize], 40.0).map(|t| (i, t)))
                .collect();
            let mut got = Vec::new();
            assert!(tree.ray_traverse(&ray, 40.0, &mut |id, t| {
                got.push((id, t));
                40.0
            }));
            want.sort_by_key(|p| p.0);
            got.sort_by_key(|p| p.0);
            assert_eq!(got, want, "{dir}");
            assert!(!want.is_empty(), "{dir} misses");
        }
        let q = Aabb {
            min: Vec3::splat(5.0),
            max: Vec3::splat(9.0),
        };
        let mut got = Vec::new();
        tree.aabb_traverse(&q, &mut |id| got.push(id));
        got.sort_unstable();
        let want: Vec<u32> = (0..tight.len() as u32)
            .filter(|&i| boxes_overlap(&tight[i as usize], &q))
            .collect();
        assert_eq!(got, want);
    }

    /// Enough queries per frame that the view is built (and refitted, and rebuilt as
    /// bodies come and go), each checked against brute force.
    #[test]
    fn the_dynamic_bvh_view_agrees_with_brute_force_over_frames() {
        use crate::{BroadPhase, BroadQuery, BruteForce, DynamicBvh};
        let mut rng = impact_rng::SplitMix64::new(17);
        let mut tight = boxes(300, 9);
        let (mut bvh, mut oracle) = (DynamicBvh::new(0.1), BruteForce::new());
        for (i, b) in tight.iter().enumerate() {
            bvh.insert(i as u32, *b);
            oracle.insert(i as u32, *b);
        }
        let (mut got, mut want) = (Vec::new(), Vec::new());
        let (mut got_ids, mut want_ids) = (Vec::new(), Vec::new());
        for frame in 0..6u32 {
            for (i, b) in tight.iter_mut().enumerate() {
                if rng.below(3) == 0 {
                    let d = (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 0.8;
                    b.min += d;
                    b.max += d;
                    bvh.update(i as u32, *b);
                    oracle.update(i as u32, *b);
                }
            }
            if frame % 2 == 1 {
                let id = rng.below(300) as u32;
                bvh.remove(id);
                oracle.remove(id);
                bvh.insert(id, tight[id as usize]);
                oracle.insert(id, tight[id as usize]);
            }
            bvh.pairs(&mut Vec::new());
            for q in 0..400 {
                let origin = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 5.0;
                let dir = if q % 5 == 0 {
                    Vec3::AXES[rng.below(3) as usize] * if q % 2 == 0 { 1.0 } else { -1.0 }
                } else {
                    (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5).normalize()
                };
                let max_t = if q % 3 == 0 { f32::INFINITY } else { 25.0 };
                let ray = Ray::new(origin, dir);
                bvh.ray_cast(&ray, max_t, &mut got);
                oracle.ray_cast(&ray, max_t, &mut want);
                assert_eq!(got, want, "frame {frame} ray {ray:?}");
                let q = Aabb {
                    min: origin,
                    max: origin + Vec3::splat(2.0),
                };
                bvh.query_aabb(&q, &mut got_ids);
                oracle.query_aabb(&q, &mut want_ids);
                assert_eq!(got_ids, want_ids, "frame {frame} box {q:?}");
            }
            assert!(
                bvh.view.tree.get().is_some(),
                "frame {frame}: the view was used"
            );
        }
    }

    #[test]
    fn an_inverted_box_makes_the_view_decline() {
        let mut tight = boxes(10, 5);
        tight[4] = Aabb {
            min: Vec3::ONE,
            max: Vec3::ZERO,
        };
        let view = QueryView::default();
        assert!(view.tree(&tight, &[true; 10], 0).is_none());
    }

    #[test]
    fn a_refit_follows_moved_boxes_and_a_drifted_tree_is_rebuilt() {
        let mut tight = boxes(200, 7);
        let present = vec![true; tight.len()];
        let mut view = QueryView::default();
        let built = view.tree(&tight, &present, 0).unwrap().built_cost;
        for b in tight.iter_mut().take(20) {
            b.min += Vec3::splat(0.5);
            b.max += Vec3::splat(0.5);
        }
        view.boxes_changed();
        let tree = view.tree(&tight, &present, 0).unwrap();
        assert_eq!(tree.built_cost, built, "a small move refits");
        let mut got = Vec::new();
        tree.aabb_traverse(&tight[3], &mut |id| got.push(id));
        assert!(got.contains(&3));
        // Scatter every box far apart: the refitted cost balloons and the tree is rebuilt.
        for (i, b) in tight.iter_mut().enumerate() {
            let shift = Vec3::new((i % 7) as f32, (i % 11) as f32, (i % 13) as f32) * 100.0;
            b.min += shift;
            b.max += shift;
        }
        view.boxes_changed();
        let tree = view.tree(&tight, &present, 0).unwrap();
        assert_ne!(tree.built_cost, built);
        assert!(tree.cost() <= REBUILD_GROWTH * tree.built_cost);
    }
}
