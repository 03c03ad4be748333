//! k-DOP against k-DOP, any two K: exact.
//!
//! Every k-DOP's axes are drawn from the same 13 directions, so two k-DOPs intersect
//! exactly when the slab system with, on each direction, the intersection of their
//! intervals has a point. Disjoint intervals on a shared axis reject at once (the test
//! a k-DOP tree uses, but only as a rejection: two k-DOPs can be separated along an
//! edge × edge direction that is no axis). Otherwise a small exact linear program
//! (Seidel's incremental method in f64, [`SlabSystem::feasible`]) decides; it needs no
//! vertices, so no polytope is built. SAT over face normals and edge crosses would need
//! both polytopes' vertices and ~70 × 70 edge-direction pairs.

use super::Overlaps;
use crate::polytope::feasible::SlabSystem;
use crate::Kdop;

impl<const K1: usize, const K2: usize> Overlaps<Kdop<K2>> for Kdop<K1> {
    fn overlaps(&self, other: &Kdop<K2>) -> bool {
        let mut system = SlabSystem::of(self);
        system.add(other);
        system.feasible(&[])
    }
}
