//! # impact-broad
//!
//! Broad phases: find the pairs of bodies whose AABBs overlap, among many moving bodies.
//!
//! Every phase implements [`BroadPhase`] and reports exactly the pairs [`BruteForce`]
//! reports, sorted by `(lo, hi)`, each once:
//!
//! - [`BruteForce`]: the O(n²) oracle.
//! - [`SweepAndPrune`]: sorted endpoints on the axis of largest variance, kept sorted by
//!   an insertion sort between frames; space is cut into columns across the other two
//!   axes (multi-SAP) so it holds at 10⁵–10⁶ bodies.
//! - [`UniformGrid`]: a uniform grid kept as one sorted array of (cell, body) entries,
//!   bodies in every cell they touch, re-binned only when their cells change; pairs
//!   deduplicated by the cell that owns their overlap.
//! - [`DynamicBvh`]: fat AABBs, SAH insertion with rotations, refit, incremental
//!   rebalancing and a cached pair set in which only changed leaves are searched again
//!   (per-leaf queries, or a self-traversal skipping unchanged subtrees); ray and box
//!   queries through a 4-wide SAH tree over the tight boxes, refitted when queried.
//!
//! Which to choose, and measurements against parry3d: the top-level README's broad-phase
//! section (linked from `crates/broad/README.md`).
//!
//! ```
//! use impact_broad::{BroadPhase, BruteForce, DynamicBvh, Pair};
//! use impact_narrow::Aabb;
//! use glam::Vec3;
//!
//! let boxes = [
//!     Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap(),
//!     Aabb::new(Vec3::splat(0.5), Vec3::splat(2.0)).unwrap(),
//!     Aabb::new(Vec3::splat(5.0), Vec3::splat(6.0)).unwrap(),
//! ];
//! let mut bvh = DynamicBvh::new(0.1);
//! let mut oracle = BruteForce::new();
//! for (id, b) in boxes.iter().enumerate() {
//!     bvh.insert(id as u32, *b);
//!     oracle.insert(id as u32, *b);
//! }
//! let (mut a, mut b) = (Vec::new(), Vec::new());
//! bvh.pairs(&mut a);
//! oracle.pairs(&mut b);
//! assert_eq!(a, vec![Pair::new(0, 1)]);
//! assert_eq!(a, b);
//! ```
#![warn(missing_docs)]

use glam::{BVec3A, Vec3, Vec3A};
use impact_narrow::{Aabb, Ray};

mod brute_force;
mod cells;
mod dynamic_bvh;
mod pair_sort;
mod query_tree;
mod sweep_and_prune;
mod uniform_grid;

pub use brute_force::BruteForce;
pub use dynamic_bvh::{BvhStats, DynamicBvh};
pub use pair_sort::PairSorter;
pub use sweep_and_prune::SweepAndPrune;
pub use uniform_grid::UniformGrid;

/// An unordered pair of caller ids, stored with `lo < hi`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Pair {
    /// The smaller id.
    pub lo: u32,
    /// The larger id.
    pub hi: u32,
}

impl Pair {
    /// The pair of `a` and `b` in canonical order.
    #[inline]
    pub fn new(a: u32, b: u32) -> Pair {
        if a < b {
            Pair { lo: a, hi: b }
        } else {
            Pair { lo: b, hi: a }
        }
    }
}

/// What every broad phase does. Ids are the caller's dense `u32`s.
///
/// Inserting an id that is present replaces its box; updating or removing an absent id
/// does nothing. Boxes with a NaN coordinate never overlap anything (every comparison
/// with NaN is false, as in [`BruteForce`]).
pub trait BroadPhase {
    /// Adds a body.
    fn insert(&mut self, id: u32, aabb: Aabb);
    /// Moves (or resizes) a body.
    fn update(&mut self, id: u32, aabb: Aabb);
    /// Removes a body.
    fn remove(&mut self, id: u32);
    /// Clears `out` and fills it with every pair whose AABBs overlap (closed), each once,
    /// sorted by `(lo, hi)`.
    fn pairs(&mut self, out: &mut Vec<Pair>);
    /// Calls `visit(id, t)` once for each body whose box the ray meets at some
    /// `0 <= t <= max_t`, `t` the entry parameter (0 when the origin is inside the box), in
    /// an order of the phase's choosing. `visit` answers the `max_t` for the rest of the
    /// traversal: its argument's `max_t` to see every box, a smaller one to prune what
    /// lies beyond a hit already found (a closest-hit search). Sees the boxes as last
    /// inserted or updated, whether or not [`pairs`](Self::pairs) ran since.
    fn ray_traverse(&self, ray: &Ray, max_t: f32, visit: &mut dyn FnMut(u32, f32) -> f32);
    /// Calls `visit(id)` once for each body whose box overlaps `aabb` (closed), in an
    /// order of the phase's choosing. Sees the boxes as last inserted or updated.
    fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32));
    /// Brings the structure up to date with the boxes set since the last pair pass, so
    /// traversals run at full speed; the pairs are the same whether or not it ran. The
    /// default does nothing (the phases that scan their boxes have nothing to update).
    fn refresh(&mut self) {}
}

/// A body a ray reaches: its id and the ray parameter where the ray enters its box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayCandidate {
    /// The caller's id.
    pub id: u32,
    /// Entry parameter in units of the ray's `dir`, in `[0, max_t]` (0 when the origin is
    /// inside the box).
    pub t: f32,
}

/// Sorted spatial queries, for every broad phase (on top of its traversals).
pub trait BroadQuery {
    /// Clears `out` and fills it with the ids whose boxes overlap `aabb` (closed), sorted.
    fn query_aabb(&self, aabb: &Aabb, out: &mut Vec<u32>);
    /// Clears `out` and fills it with the bodies whose boxes the ray meets for
    /// `0 <= t <= max_t`, sorted by `(t, id)`.
    fn ray_cast(&self, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>);
}

impl<B: BroadPhase + ?Sized> BroadQuery for B {
    fn query_aabb(&self, aabb: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        self.aabb_traverse(aabb, &mut |id| out.push(id));
        out.sort_unstable();
    }

    fn ray_cast(&self, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>) {
        out.clear();
        self.ray_traverse(ray, max_t, &mut |id, t| {
            out.push(RayCandidate { id, t });
            max_t
        });
        out.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.id.cmp(&b.id)));
    }
}

/// A ray prepared for many box tests: the reciprocal direction computed once, which is
/// what a slab test spends most on, and the three axes tested at once. An axis the ray
/// does not move along is a containment test on that axis, so `dir = 0` never makes
/// `0 · ∞ = NaN`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastRay {
    origin: Vec3A,
    inv: Vec3A,
    parallel: BVec3A,
}

impl FastRay {
    pub(crate) fn new(ray: &Ray) -> FastRay {
        let d = Vec3A::from(ray.dir);
        let parallel = d.cmpeq(Vec3A::ZERO);
        FastRay {
            origin: Vec3A::from(ray.origin),
            // 1 on the parallel axes keeps their (unused) lanes finite.
            inv: Vec3A::select(parallel, Vec3A::ONE, Vec3A::ONE / d),
            parallel,
        }
    }

    /// The parameter where the ray enters `aabb` within `[0, max_t]`, by slabs: the
    /// largest entry and smallest exit over the moving axes, clipped to `[0, max_t]`, and
    /// on a parallel axis the origin inside the closed slab. A NaN bound or `max_t`
    /// rejects.
    #[inline(always)]
    pub(crate) fn enters(&self, aabb: &Aabb, max_t: f32) -> Option<f32> {
        let (lo, hi) = (Vec3A::from(aabb.min), Vec3A::from(aabb.max));
        let t0 = (lo - self.origin) * self.inv;
        let t1 = (hi - self.origin) * self.inv;
        let (mut near, mut far) = (t0.min(t1), t0.max(t1));
        // A NaN lane (a NaN bound) fails `t == t`.
        let mut ok = t0.cmpeq(t0) & t1.cmpeq(t1);
        if self.parallel.any() {
            near = Vec3A::select(self.parallel, Vec3A::ZERO, near);
            far = Vec3A::select(self.parallel, Vec3A::splat(max_t), far);
            // Inside a parallel slab, closed; NaN compares false, so it is outside.
            let inside = lo.cmple(self.origin) & self.origin.cmple(hi);
            ok = (inside & self.parallel) | (ok & !self.parallel);
        }
        let t_in = near.max_element().max(0.0);
        let t_out = far.min_element().min(max_t);
        (ok.all() && t_in <= t_out).then_some(t_in)
    }
}

/// Closed overlap of two boxes; false when a coordinate is NaN.
#[inline(always)]
pub(crate) fn boxes_overlap(a: &Aabb, b: &Aabb) -> bool {
    a.min.x <= b.max.x
        && b.min.x <= a.max.x
        && a.min.y <= b.max.y
        && b.min.y <= a.max.y
        && a.min.z <= b.max.z
        && b.min.z <= a.max.z
}

/// Mean and variance of the box centres on each axis, over `boxes`.
pub(crate) fn centre_variance<'a>(boxes: impl Iterator<Item = &'a Aabb>) -> (Vec3, Vec3) {
    let (mut n, mut sum, mut sum2) = (0.0f64, [0.0f64; 3], [0.0f64; 3]);
    for b in boxes {
        let c = b.center();
        if !c.is_finite() {
            continue;
        }
        n += 1.0;
        for k in 0..3 {
            sum[k] += c[k] as f64;
            sum2[k] += (c[k] as f64) * (c[k] as f64);
        }
    }
    if n == 0.0 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let mean = [sum[0] / n, sum[1] / n, sum[2] / n];
    let var = |k: usize| (sum2[k] / n - mean[k] * mean[k]).max(0.0) as f32;
    (
        Vec3::new(mean[0] as f32, mean[1] as f32, mean[2] as f32),
        Vec3::new(var(0), var(1), var(2)),
    )
}
