use super::aabb::cast_box;
use super::{castable, Ray, RayCast, RayHit};
use crate::Obb;

impl RayCast for Obb {
    /// The slab test in the box's frame; `t` is unchanged by a rigid map, the normal is
    /// rotated back.
    ///
    /// ```
    /// use impact_narrow::{Obb, Ray, RayCast};
    /// use glam::{Quat, Vec3};
    /// let b = Obb::new(Vec3::ZERO, Vec3::ONE, Quat::from_rotation_z(0.25 * std::f32::consts::PI)).unwrap();
    /// let hit = b.ray_cast(&Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X), 10.0).unwrap();
    /// assert!((hit.t - (3.0 - 2f32.sqrt())).abs() < 1e-5);
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        let origin = self.to_local(ray.origin);
        let dir = self.axes.transpose() * ray.dir;
        let h = self.half_extents;
        cast_box(-h, h, origin, dir, max_t).hit(|i| self.axes.col(i))
    }
}
