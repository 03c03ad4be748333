use super::{castable, ray_cast_half_space, Ray, RayCast, RayHit};
use crate::contact::Shape;
use crate::{Aabb, Pose};

impl Shape {
    /// The first hit of a world-space ray on this shape placed at `pose`, the normal in
    /// the world. The ray is taken into the shape's frame (a rigid map keeps `t`) and cast
    /// against the exact solid: ball, capsule, box, polytope (k-DOP) or, for a plane, its
    /// half-space in the world (the pose is ignored, as everywhere for planes). An origin
    /// inside hits at `t = 0` with a zero normal.
    ///
    /// ```
    /// use impact_narrow::contact::Shape;
    /// use impact_narrow::{Pose, Ray};
    /// use glam::{Quat, Vec3};
    /// let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    /// let pose = Pose::new(Vec3::new(3.0, 0.0, 0.0), Quat::from_rotation_y(0.3)).unwrap();
    /// let hit = cube.ray_cast(&pose, &Ray::new(Vec3::ZERO, Vec3::X), 10.0).unwrap();
    /// assert!(hit.t > 2.4 && hit.t < 2.5);
    /// assert!(hit.normal.x < -0.9);
    /// ```
    pub fn ray_cast(&self, pose: &Pose, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        let local = || {
            Ray::new(
                pose.inverse_transform_point(ray.origin),
                pose.rotation.inverse() * ray.dir,
            )
        };
        let hit = match self {
            Shape::Plane { normal, offset } => {
                return ray_cast_half_space(*normal, *offset, ray, max_t)
            }
            Shape::Sphere(s) => s.ray_cast(&local(), max_t),
            Shape::Capsule(c) => c.ray_cast(&local(), max_t),
            Shape::Box { half_extents } => Aabb {
                min: -*half_extents,
                max: *half_extents,
            }
            .ray_cast(&local(), max_t),
            Shape::Convex(p) => p.ray_cast(&local(), max_t),
        }?;
        Some(RayHit {
            t: hit.t,
            normal: pose.rotation * hit.normal,
        })
    }
}
