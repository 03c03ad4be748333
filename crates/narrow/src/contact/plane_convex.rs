//! Plane–convex polytope: the vertices within the margin, reduced to at most 4 (MuJoCo:
//! between 1 and `min(vertices below, 4)`).

use super::feature::{face, pair, vertex};
use super::{reduce, Manifold};
use crate::polytope::ConvexPolytope;
use glam::Vec3;

/// The half-space `normal · p <= offset` and polytope `b` in world space.
pub(super) fn plane_convex(
    normal: Vec3,
    offset: f32,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<Manifold> {
    let mut m = Manifold::with_normal(normal);
    for (i, &v) in b.vertices().iter().enumerate() {
        let distance = normal.dot(v) - offset;
        if distance <= margin {
            m.push(
                v - normal * (0.5 * distance),
                distance,
                pair(face(0), vertex(i as u16)),
            );
        }
    }
    Some(reduce(&m.non_empty()?))
}
