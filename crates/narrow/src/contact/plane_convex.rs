//! Plane–convex polytope: the vertices within the margin, reduced to at most 4 (MuJoCo:
//! between 1 and `min(vertices below, 4)`).

use super::feature::{face, pair, vertex};
use super::reduce::reduce_points;
use super::{ContactPoint, Manifold};
use crate::polytope::ConvexPolytope;
use glam::Vec3;
use smallvec::SmallVec;

/// The half-space `normal · p <= offset` and polytope `b` in world space.
pub(super) fn plane_convex(
    normal: Vec3,
    offset: f32,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<Manifold> {
    // Gathered on the stack: a 26-DOP sunk into the ground has up to 48 vertices below.
    let mut below: SmallVec<[ContactPoint; 48]> = SmallVec::new();
    for (i, &v) in b.vertices().iter().enumerate() {
        let distance = normal.dot(v) - offset;
        if distance <= margin {
            below.push(ContactPoint {
                point: v - normal * (0.5 * distance),
                distance,
                feature: pair(face(0), vertex(i as u16)),
            });
        }
    }
    (!below.is_empty()).then(|| reduce_points(normal, &below))
}
