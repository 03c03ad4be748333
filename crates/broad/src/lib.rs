//! # impact-broad
//!
//! Broad phases: find the pairs of bodies whose AABBs overlap, among many moving bodies.
#![warn(missing_docs)]

use impact_narrow::Aabb;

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
}
