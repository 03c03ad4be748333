//! Box–convex polytope: the box as the polytope of its 6 faces, then polytope–polytope.

use super::convex::polytope_polytope;
use super::Manifold;
use crate::polytope::ConvexPolytope;
use crate::Obb;

/// Box `a` and polytope `b` in world space.
pub(super) fn box_convex(a: &Obb, b: &ConvexPolytope, margin: f32) -> Option<Manifold> {
    polytope_polytope(&ConvexPolytope::from_obb(a), b, margin)
}
