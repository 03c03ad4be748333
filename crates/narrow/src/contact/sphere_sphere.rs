//! Sphere–sphere: one point on the line of centres.

use super::feature::{pair, WHOLE};
use super::Manifold;
use crate::Sphere;
use glam::Vec3;

/// Spheres `a` and `b` in world space. Coincident centres take the normal `+X`
/// (parry's choice; FCL reports zero and Jolt `+Y`), with depth `r_a + r_b`.
#[inline]
pub(super) fn sphere_sphere(a: &Sphere, b: &Sphere, margin: f32) -> Option<Manifold> {
    balls(
        a.center,
        a.radius,
        b.center,
        b.radius,
        margin,
        Vec3::X,
        pair(WHOLE, WHOLE),
    )
}

/// Two balls, the core of every pair whose closest features are points: `fallback` is
/// the normal when the centres coincide.
#[inline]
pub(super) fn balls(
    ca: Vec3,
    ra: f32,
    cb: Vec3,
    rb: f32,
    margin: f32,
    fallback: Vec3,
    feature: u32,
) -> Option<Manifold> {
    let d = cb - ca;
    let reach = ra + rb + margin;
    let len2 = d.length_squared();
    if !(len2 <= reach * reach) {
        return None;
    }
    let len = len2.sqrt();
    let normal = if len > 0.0 {
        let n = d / len;
        if n.is_finite() {
            n
        } else {
            fallback
        }
    } else {
        fallback
    };
    let distance = len - ra - rb;
    let mut m = Manifold::with_normal(normal);
    m.push(ca + normal * (ra + 0.5 * distance), distance, feature);
    Some(m)
}
