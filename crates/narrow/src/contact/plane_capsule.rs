//! Plane–capsule: one point per segment end within the margin (MuJoCo's rule: a lying
//! capsule gives 2, a standing one 1).

use super::feature::{face, pair, vertex};
use super::Manifold;
use crate::Capsule;
use glam::Vec3;

/// The half-space `normal · p <= offset` and capsule `b` in world space.
#[inline]
pub(super) fn plane_capsule(
    normal: Vec3,
    offset: f32,
    b: &Capsule,
    margin: f32,
) -> Option<Manifold> {
    let mut m = Manifold::with_normal(normal);
    for (i, end) in [b.a, b.b].into_iter().enumerate() {
        let distance = normal.dot(end) - offset - b.radius;
        if distance <= margin {
            m.push(
                end - normal * (b.radius + 0.5 * distance),
                distance,
                pair(face(0), vertex(i as u16)),
            );
        }
    }
    m.non_empty()
}
