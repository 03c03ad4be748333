use super::{castable, Ray, RayCast, RayHit, SlabClip};
use crate::Aabb;
use glam::Vec3;

/// Slab test on the three axes, x before y before z on ties.
pub(crate) fn cast_box(min: Vec3, max: Vec3, origin: Vec3, dir: Vec3, max_t: f32) -> SlabClip {
    let mut clip = SlabClip::new(max_t);
    for i in 0..3 {
        if !clip.clip(i, origin[i], dir[i], min[i], max[i]) {
            break;
        }
    }
    clip
}

impl RayCast for Aabb {
    /// ```
    /// use impact_narrow::{Aabb, Ray, RayCast};
    /// use glam::Vec3;
    /// let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE).unwrap();
    /// let hit = b.ray_cast(&Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X), 10.0).unwrap();
    /// assert_eq!((hit.t, hit.normal), (2.0, Vec3::NEG_X));
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        cast_box(self.min, self.max, ray.origin, ray.dir, max_t).hit(|i| Vec3::AXES[i])
    }
}
