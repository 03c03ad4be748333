//! Sphere against k-DOP: exact distance from the centre to the k-DOP's polytope.
//!
//! The centre's signed distance to each slab plane (f64, unit normals) gives two exact
//! fast paths: beyond some plane by more than the radius (rejection: that plane
//! separates), or inside every plane (acceptance). Otherwise the closest point of the
//! slabs' intersection to the centre is found exactly by the dual active-set method of
//! Goldfarb and Idnani (see `polytope/closest.rs`), straight from the slabs: no polytope
//! is built, nothing is allocated, and the search stops as soon as the distance exceeds
//! the radius (the dual method's distance only grows). A polytope-based closest-feature
//! test ([`ConvexPolytope::distance_squared_to_point`]) is exact too but ~100x slower,
//! the cost being the polytope's construction.
//!
//! [`ConvexPolytope::distance_squared_to_point`]: crate::polytope::ConvexPolytope::distance_squared_to_point

use super::{symmetric, Overlaps};
use crate::polytope::closest::{ClosestSolver, KdopPlanes};
use crate::polytope::kdop_tolerance;
use crate::{Kdop, Sphere};

impl<const K: usize> Overlaps<Kdop<K>> for Sphere {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let tol = kdop_tolerance(kdop);
        let reach = self.radius as f64 + tol;
        let planes = KdopPlanes::around(kdop, self.center.as_dvec3());
        let planes = planes.as_slice();
        let mut worst = (0usize, 0.0f64);
        for (i, p) in planes.iter().enumerate() {
            if p.d < -reach {
                return false;
            }
            if p.d < worst.1 {
                worst = (i, p.d);
            }
        }
        if worst.1 >= 0.0 {
            return true; // the centre is inside every slab
        }
        ClosestSolver::default()
            .solve_from(planes, tol, reach * reach, Some(worst.0))
            .is_some()
    }
}
symmetric!(const K: Sphere, Kdop<K>);
