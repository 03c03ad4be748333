//! Compound contacts: each child whose box meets the other collider's box, found
//! through the compound's hierarchy, against that collider (pairs of children through
//! both hierarchies for two compounds).

use super::{contacts, shape_aabb, Collider, ContactOptions, PartContact};
use crate::Compound;
use impact_narrow::{Aabb, Pose};

/// The manifolds of the compound at `pose` against `other` at `other_pose`, appended to
/// `out` ascending by `(child, other part)`: `part_a` is the child's index, `part_b`
/// the other collider's part (its child for a compound, a triangle, or 0).
pub fn compound_contacts(
    compound: &Compound,
    pose: &Pose,
    other: Collider,
    other_pose: &Pose,
    options: &ContactOptions,
    out: &mut Vec<PartContact>,
) {
    let inverse = pose.inverse();
    // The other collider's box in the compound's frame (unbounded for a plane).
    let other_box = match other {
        Collider::Shape(s) => shape_aabb(s, &inverse.mul_pose(other_pose)),
        Collider::Mesh(m) => Some(moved_box(&m.mesh().aabb(), &inverse.mul_pose(other_pose))),
        Collider::HeightField(h) => Some(moved_box(&h.aabb(), &inverse.mul_pose(other_pose))),
        Collider::Compound(c) => Some(moved_box(&c.aabb(), &inverse.mul_pose(other_pose))),
    };
    let pad = options.margin();
    let mut children = Vec::new();
    match other_box {
        Some(b) => compound.children_overlapping(&super::inflated(b, pad), &mut children),
        None => children.extend(0..compound.children().len() as u32),
    }
    for &i in &children {
        let (child_pose, shape) = &compound.children()[i as usize];
        let world = pose.mul_pose(child_pose);
        let start = out.len();
        contacts(
            Collider::Shape(shape),
            &world,
            other,
            other_pose,
            options,
            out,
        );
        for c in &mut out[start..] {
            c.part_a = i;
        }
    }
}

/// A box bounding `b` moved by `pose`.
pub(crate) fn moved_box(b: &Aabb, pose: &Pose) -> Aabb {
    let centre = pose.transform_point((b.min + b.max) * 0.5);
    let h = (b.max - b.min) * 0.5;
    let m = pose.rotation_matrix();
    let e = m.x_axis.abs() * h.x + m.y_axis.abs() * h.y + m.z_axis.abs() * h.z;
    Aabb {
        min: centre - e,
        max: centre + e,
    }
}
