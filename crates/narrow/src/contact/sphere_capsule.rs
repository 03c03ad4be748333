//! Sphere–capsule: the sphere against the closest point of the capsule's segment.

use super::feature::{capsule_at, pair, WHOLE};
use super::sphere_sphere::balls;
use super::Manifold;
use crate::distance::clamp01;
use crate::{Capsule, Sphere};

/// Sphere `a` and capsule `b` in world space. A centre on the segment takes a normal
/// perpendicular to the segment (the shortest way out), depth `r_a + r_b`.
#[inline]
pub(super) fn sphere_capsule(a: &Sphere, b: &Capsule, margin: f32) -> Option<Manifold> {
    let d = b.b - b.a;
    let dd = d.length_squared();
    let s = if dd > 0.0 {
        clamp01((a.center - b.a).dot(d) / dd)
    } else {
        0.0
    };
    let on_segment = b.a + d * s;
    // Normal from the sphere to the capsule; the fallback only matters when the centre
    // lies on the segment, where any perpendicular is a shortest way out.
    let fallback = if dd > 0.0 {
        d.any_orthonormal_vector()
    } else {
        glam::Vec3::X
    };
    balls(
        a.center,
        a.radius,
        on_segment,
        b.radius,
        margin,
        fallback,
        pair(WHOLE, capsule_at(s)),
    )
}
