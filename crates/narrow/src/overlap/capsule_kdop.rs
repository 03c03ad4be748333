//! Capsule against k-DOP: exact distance from the core segment to the k-DOP's polytope.
//!
//! With the slab planes in a frame at the segment's midpoint (f64, unit normals), two
//! exact fast paths come first: both end points beyond one plane by more than the radius
//! (rejection), or the segment clipped by every plane non-empty (acceptance: the core
//! itself enters the polytope). Otherwise the squared distance from the segment's points
//! to the slabs' intersection, a convex function of the segment parameter, is minimised
//! by a bracketed secant search whose every evaluation is an exact closest-point problem
//! on the slabs (Goldfarb–Idnani, warm-started from the previous active set; see
//! `polytope/closest.rs`); the verdict is certified by a point within the radius or by a
//! convexity lower bound above it. No polytope is built. (Building it and taking the
//! minimum over end points and segment–edge pairs,
//! [`ConvexPolytope::distance_squared_to_segment`], is also exact but ~100x slower.)
//!
//! [`ConvexPolytope::distance_squared_to_segment`]: crate::polytope::ConvexPolytope::distance_squared_to_segment

use super::{symmetric, Overlaps};
use crate::polytope::closest::{segment_within, KdopPlanes};
use crate::polytope::kdop_tolerance;
use crate::{Capsule, Kdop};

impl<const K: usize> Overlaps<Kdop<K>> for Capsule {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let tol = kdop_tolerance(kdop);
        let reach = self.radius as f64 + tol;
        let (a, b) = (self.a.as_dvec3(), self.b.as_dvec3());
        let dir = b - a;
        let planes = KdopPlanes::around(kdop, (a + b) * 0.5);
        let planes = planes.as_slice();
        // The segment is m + (s - 1/2) dir, s in [0, 1]; plane value n·x - d along it.
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for p in planes {
            let slope = p.n.dot(dir);
            if -0.5 * slope.abs() - p.d > reach {
                return false;
            }
            // n·(s - 1/2) dir <= d + tol.
            let room = p.d + tol + 0.5 * slope;
            if slope > 0.0 {
                t1 = t1.min(room / slope);
            } else if slope < 0.0 {
                t0 = t0.max(room / slope);
            } else if room < 0.0 {
                t1 = -1.0;
            }
        }
        if t0 <= t1 {
            return true;
        }
        segment_within(planes, dir, reach, tol)
    }
}
symmetric!(const K: Capsule, Kdop<K>);
