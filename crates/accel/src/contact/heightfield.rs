//! Primitive–heightfield contacts: the cells under the shape's box, two triangles each,
//! made on the fly.

use super::{inflated, moved, shape_aabb, triangle_contact, ContactOptions, PartContact};
use crate::space::{boxes_meet, triangle_box};
use crate::{triangle_normal, HeightField};
use glam::Vec3;
use impact_narrow::contact::triangle::TriangleQuery;
use impact_narrow::contact::Shape;
use impact_narrow::Pose;

/// The manifolds of `shape` at `pose` against the heightfield at `field_pose`, one per
/// touching triangle (ascending id, `part_b` = triangle id, `part_a` = `part`),
/// appended to `out`.
pub fn shape_heightfield(
    shape: &Shape,
    pose: &Pose,
    field: &HeightField,
    field_pose: &Pose,
    options: &ContactOptions,
    part: u32,
    out: &mut Vec<PartContact>,
) {
    let local = field_pose.inverse().mul_pose(pose);
    let Some(bounds) = shape_aabb(shape, &local) else {
        return;
    };
    let centre = (bounds.min + bounds.max) * 0.5;
    let query = TriangleQuery::new(shape, &local);
    let b = inflated(bounds, options.margin());
    let Some((columns, rows)) = field.cell_ranges(b.min.x, b.max.x, b.min.z, b.max.z) else {
        return;
    };
    let w = field.columns() - 1;
    for r in rows {
        for c in columns.clone() {
            // The cell's samples once for both triangles, not once per triangle id.
            let [p00, p10, p01, p11] = field.cell_corners(r, c);
            let lo = p00.y.min(p10.y).min(p01.y).min(p11.y);
            let hi = p00.y.max(p10.y).max(p01.y).max(p11.y);
            if lo > b.max.y || hi < b.min.y {
                continue;
            }
            for (half, tri) in [[p00, p10, p01], [p10, p11, p01]].into_iter().enumerate() {
                let id = (2 * (r * w + c) + half) as u32;
                if !boxes_meet(&triangle_box(&tri), &b) {
                    continue;
                }
                let front = || triangle_normal(tri[0], tri[1], tri[2]);
                let neighbour = |k: usize| {
                    field.neighbours(id)[k]
                        .and_then(|n| field.triangle(n))
                        .map(|[a, b, c]| (b - a).cross(c - a).normalize_or_zero())
                        .unwrap_or(Vec3::ZERO)
                };
                if let Some(m) = triangle_contact(&query, centre, &tri, front, neighbour, options) {
                    out.push(PartContact {
                        part_a: part,
                        part_b: id,
                        manifold: moved(m, field_pose),
                    });
                }
            }
        }
    }
}
