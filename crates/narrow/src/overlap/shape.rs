//! Overlap of two placed contact shapes: the volumes' boolean tests where both shapes
//! are volumes (ball, capsule, box), the exact distance for the rest.

use crate::contact::Shape;
use crate::distance::shape_distance;
use crate::{overlaps, Obb, Pose, Volume};
use glam::{Mat3, Vec3};

/// The shape placed at `pose` as a world-space volume, when it is one: balls, capsules
/// and boxes (`None` for k-DOP polytopes and planes). A caller testing one shape against
/// many places it once and tests the volumes with [`overlaps`].
///
/// ```
/// use impact_narrow::contact::Shape;
/// use impact_narrow::overlap::placed_volume;
/// use impact_narrow::{Pose, Volume};
/// use glam::Vec3;
/// let cube = Shape::cuboid(Vec3::ONE).unwrap();
/// let v = placed_volume(&cube, &Pose::from_translation(Vec3::X)).unwrap();
/// assert!(matches!(v, Volume::Obb(b) if b.center == Vec3::X));
/// assert!(placed_volume(&Shape::plane(Vec3::Y, 0.0).unwrap(), &Pose::IDENTITY).is_none());
/// ```
pub fn placed_volume(shape: &Shape, pose: &Pose) -> Option<Volume> {
    Some(match shape {
        Shape::Sphere(s) => Volume::Sphere(s.transformed(pose)),
        Shape::Capsule(c) => Volume::Capsule(c.transformed(pose)),
        Shape::Box { half_extents } => Volume::Obb(
            Obb {
                center: Vec3::ZERO,
                half_extents: *half_extents,
                axes: Mat3::IDENTITY,
            }
            .transformed(pose),
        ),
        Shape::Convex(_) | Shape::Plane { .. } => return None,
    })
}

/// Whether `a` at `pose_a` and `b` at `pose_b` share a point (closed: touching counts).
/// Balls, capsules and boxes go through their volumes' separating-axis and closed-form
/// tests ([`Overlaps`](crate::Overlaps)); a pair with a k-DOP polytope or a plane
/// through [`shape_distance`] (exact with a plane or a ball, within GJK's tolerance
/// otherwise). A pose that is not finite overlaps nothing.
///
/// ```
/// use impact_narrow::contact::Shape;
/// use impact_narrow::overlap::shapes_overlap;
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
/// let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
/// let touching = Pose::from_translation(Vec3::new(1.0, 0.0, 0.0));
/// assert!(shapes_overlap(&ball, &touching, &cube, &Pose::IDENTITY));
/// let apart = Pose::from_translation(Vec3::new(1.01, 0.0, 0.0));
/// assert!(!shapes_overlap(&ball, &apart, &cube, &Pose::IDENTITY));
/// ```
pub fn shapes_overlap(a: &Shape, pose_a: &Pose, b: &Shape, pose_b: &Pose) -> bool {
    let finite = |p: &Pose| p.translation.is_finite() && p.rotation.is_finite();
    if !finite(pose_a) || !finite(pose_b) {
        return false;
    }
    match (placed_volume(a, pose_a), placed_volume(b, pose_b)) {
        (Some(va), Some(vb)) => overlaps(&va, &vb),
        _ => matches!(shape_distance(a, pose_a, b, pose_b), Ok(d) if d.distance <= 0.0),
    }
}
