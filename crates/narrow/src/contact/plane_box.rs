//! Plane–box: the corners within the margin, at most the 4 deepest (MuJoCo keeps
//! `min(corners below, 4)`: flat 4, tilted 2, on an edge 2, on a corner 1).

use super::feature::{box_vertex, face, pair};
use super::Manifold;
use crate::Obb;
use glam::Vec3;

/// The half-space `normal · p <= offset` and box `b` in world space.
#[inline]
pub(super) fn plane_box(normal: Vec3, offset: f32, b: &Obb, margin: f32) -> Option<Manifold> {
    // Corner distances are the centre's distance plus or minus each axis' reach along
    // the normal: 3 dot products instead of 8.
    let centre = normal.dot(b.center) - offset;
    let reach = [
        b.half_extents.x * normal.dot(b.axes.x_axis),
        b.half_extents.y * normal.dot(b.axes.y_axis),
        b.half_extents.z * normal.dot(b.axes.z_axis),
    ];
    if !(centre - reach[0].abs() - reach[1].abs() - reach[2].abs() <= margin) {
        return None;
    }
    let mut below: [(f32, usize); 8] = [(0.0, 0); 8];
    let mut n = 0;
    for v in 0..8 {
        let sign = |k: usize| if v & (1 << k) != 0 { 1.0 } else { -1.0 };
        let distance = centre + sign(0) * reach[0] + sign(1) * reach[1] + sign(2) * reach[2];
        if distance <= margin {
            below[n] = (distance, v);
            n += 1;
        }
    }
    let below = &mut below[..n];
    // Deepest first, ties by corner index so the choice is stable.
    below.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let h = b.half_extents;
    let mut m = Manifold::with_normal(normal);
    for &(distance, v) in below.iter().take(4) {
        let local = Vec3::select(glam::BVec3::new(v & 1 != 0, v & 2 != 0, v & 4 != 0), h, -h);
        let corner = b.center + b.axes * local;
        m.push(
            corner - normal * (0.5 * distance),
            distance,
            pair(face(0), box_vertex(v as u8)),
        );
    }
    Some(m)
}
