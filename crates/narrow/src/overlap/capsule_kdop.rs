//! Capsule against k-DOP: exact distance from the core segment to the k-DOP's polytope.
//!
//! Fast exact paths first: the capsule's projection misses some slab (rejection), or the
//! core segment clipped by every slab is non-empty (acceptance: the segment itself
//! enters the polytope). Otherwise the polytope is built and the segment's distance to
//! it is the minimum over the two end points against the polytope and the segment against
//! every edge and vertex ([`ConvexPolytope::distance_squared_to_segment`]), which is exact
//! because the closest pair of two convex polytopes is a vertex–feature or edge–edge pair.
//!
//! [`ConvexPolytope::distance_squared_to_segment`]: crate::polytope::ConvexPolytope::distance_squared_to_segment

use super::{symmetric, Overlaps};
use crate::polytope::feasible::SlabSystem;
use crate::{Capsule, Kdop};

impl<const K: usize> Overlaps<Kdop<K>> for Capsule {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let tol = SlabSystem::of(kdop).tolerance() as f32;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let axis = Kdop::<K>::axis(i);
            let reach = (self.radius + tol) * axis.length();
            let pa = axis.dot(self.a);
            let pb = axis.dot(self.b);
            if pa.min(pb) - reach > kdop.max(i) || pa.max(pb) + reach < kdop.min(i) {
                return false;
            }
            // Clip the core segment to the slab (for the acceptance test).
            let slack = tol * axis.length();
            let (lo, hi) = (kdop.min(i) - slack, kdop.max(i) + slack);
            let dp = pb - pa;
            if dp == 0.0 {
                if pa < lo || pa > hi {
                    t1 = -1.0;
                }
            } else {
                let (s0, s1) = ((lo - pa) / dp, (hi - pa) / dp);
                t0 = t0.max(s0.min(s1));
                t1 = t1.min(s0.max(s1));
            }
        }
        if t0 <= t1 {
            return true;
        }
        let poly = kdop.polytope();
        let r = self.radius + poly.tolerance();
        poly.distance_squared_to_segment(self.a, self.b) <= r * r
    }
}
symmetric!(const K: Capsule, Kdop<K>);
