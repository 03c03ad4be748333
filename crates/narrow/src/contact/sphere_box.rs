//! Sphere–box in the box's frame: the clamped centre when outside, the face of least
//! penetration when inside.

use super::feature::{box_face, box_feature_of_axes, pair, WHOLE};
use super::Manifold;
use crate::{Obb, Sphere};
use glam::Vec3;

/// Sphere `a` and box `b` in world space. A centre inside the box leaves through the
/// face it is nearest to, ties broken in the order x, y, z and `+` before `-` (so the
/// box centre itself leaves through `+x` of its thinnest axis); the depth is the radius
/// plus the distance to that face (FCL test_sphere_box).
#[inline]
pub(super) fn sphere_box(a: &Sphere, b: &Obb, margin: f32) -> Option<Manifold> {
    let c = b.to_local(a.center);
    let h = b.half_extents;
    let q = c.clamp(-h, h);
    let outside = c - q;
    let len2 = outside.length_squared();
    let (normal_local, distance, box_feature) = if len2 > 0.0 {
        let reach = a.radius + margin;
        if !(len2 <= reach * reach) {
            return None;
        }
        let len = len2.sqrt();
        // Which coordinates were clamped tells the box feature: 1 face, 2 edge, 3 vertex.
        let clamped = outside.cmpne(Vec3::ZERO);
        let positive = c.cmpgt(Vec3::ZERO).bitmask() as u8;
        let feature = box_feature_of_axes(clamped.bitmask(), positive);
        (outside / len, len - a.radius, feature)
    } else {
        let room = h - c.abs();
        let mut k = 0;
        for i in 1..3 {
            if room[i] < room[k] {
                k = i;
            }
        }
        let positive = c[k] >= 0.0;
        let mut n = Vec3::ZERO;
        n[k] = if positive { 1.0 } else { -1.0 };
        let distance = -room[k] - a.radius;
        (n, distance, box_face(k, positive))
    };
    if !(distance <= margin) {
        return None;
    }
    // From the sphere to the box: against the box's outward normal.
    let normal = -(b.axes * normal_local);
    let mut m = Manifold::with_normal(normal);
    m.push(
        a.center + normal * (a.radius + 0.5 * distance),
        distance,
        pair(WHOLE, box_feature),
    );
    Some(m)
}
