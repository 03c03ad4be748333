//! Sphere–convex polytope: the polytope's closest point when the centre is outside, the
//! face of least penetration when inside.

use super::convex::closest_point;
use super::feature::{face, pair, WHOLE};
use super::sphere_sphere::balls;
use super::Manifold;
use crate::polytope::ConvexPolytope;
use crate::Sphere;

/// Sphere `a` and polytope `b` in world space.
pub(super) fn sphere_convex(a: &Sphere, b: &ConvexPolytope, margin: f32) -> Option<Manifold> {
    if b.is_empty() {
        return None;
    }
    if let Some((q, feature)) = closest_point(b, a.center) {
        // The polytope as a ball of radius 0 at its closest point.
        return balls(
            a.center,
            a.radius,
            q,
            0.0,
            margin,
            glam::Vec3::X,
            pair(WHOLE, feature),
        );
    }
    // Inside: the face the centre is nearest to (ties to the first).
    let (mut best, mut best_face) = (f32::INFINITY, None);
    for (i, f) in b.faces().enumerate() {
        let room = f.offset - f.normal.dot(a.center);
        if room < best {
            (best, best_face) = (room, Some((i, f.normal)));
        }
    }
    let (i, outward) = best_face?;
    let distance = -(best + a.radius);
    if !(distance <= margin) {
        return None;
    }
    let normal = -outward;
    let mut m = Manifold::with_normal(normal);
    m.push(
        a.center + normal * (a.radius + 0.5 * distance),
        distance,
        pair(WHOLE, face(i as u16)),
    );
    Some(m)
}
