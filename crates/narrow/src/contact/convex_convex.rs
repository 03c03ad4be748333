//! Convex polytope–polytope (two k-DOPs): the separating axis test with face clipping of
//! [`super::convex`].

use super::convex::polytope_polytope;
use super::Manifold;
use crate::polytope::ConvexPolytope;

/// Polytopes `a` and `b` in world space.
pub(super) fn convex_convex(
    a: &ConvexPolytope,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<Manifold> {
    polytope_polytope(a, b, margin)
}
