//! AABB against k-DOP: exact. The box is the 6-DOP of its own slabs, so this is the
//! k-DOP–k-DOP test (see `kdop_kdop.rs`): intersect the face slabs, reject on any empty
//! interval, else an exact linear program on the remaining slabs.

use super::{symmetric, Overlaps};
use crate::polytope::feasible::SlabSystem;
use crate::{Aabb, Kdop};

impl<const K: usize> Overlaps<Kdop<K>> for Aabb {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let mut system = SlabSystem::of(kdop);
        system.add_aabb(self);
        system.feasible(&[])
    }
}
symmetric!(const K: Aabb, Kdop<K>);
