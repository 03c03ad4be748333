//! Plane–sphere: the sphere's lowest point against the half-space.

use super::feature::{face, pair, WHOLE};
use super::Manifold;
use crate::Sphere;
use glam::Vec3;

/// The half-space `normal · p <= offset` and sphere `b` in world space.
#[inline]
pub(super) fn plane_sphere(normal: Vec3, offset: f32, b: &Sphere, margin: f32) -> Option<Manifold> {
    let distance = normal.dot(b.center) - offset - b.radius;
    if !(distance <= margin) {
        return None;
    }
    let mut m = Manifold::with_normal(normal);
    m.push(
        b.center - normal * (b.radius + 0.5 * distance),
        distance,
        pair(face(0), WHOLE),
    );
    Some(m)
}
