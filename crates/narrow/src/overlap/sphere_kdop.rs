//! Sphere against k-DOP: exact distance from the centre to the k-DOP's polytope.
//!
//! Two exact fast paths decide almost every pose without building anything: the ball's
//! projection misses some slab (rejection: the slab is a separating plane), or the centre
//! is inside every slab (acceptance). Only centres outside the polytope but within the
//! radius-widened slabs, i.e. near an edge or a vertex, build the polytope and take the
//! exact closest feature ([`ConvexPolytope::distance_squared_to_point`]).
//!
//! [`ConvexPolytope::distance_squared_to_point`]: crate::polytope::ConvexPolytope::distance_squared_to_point

use super::{symmetric, Overlaps};
use crate::polytope::feasible::SlabSystem;
use crate::{Kdop, Sphere};

impl<const K: usize> Overlaps<Kdop<K>> for Sphere {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let tol = SlabSystem::of(kdop).tolerance() as f32;
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let axis = Kdop::<K>::axis(i);
            let reach = (self.radius + tol) * axis.length();
            let c = axis.dot(self.center);
            if c - reach > kdop.max(i) || c + reach < kdop.min(i) {
                return false;
            }
        }
        if kdop.contains(self.center) {
            return true;
        }
        let poly = kdop.polytope();
        let r = self.radius + poly.tolerance();
        poly.distance_squared_to_point(self.center) <= r * r
    }
}
symmetric!(const K: Sphere, Kdop<K>);
