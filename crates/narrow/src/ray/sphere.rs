use super::{castable, entry_root, unit_or_facing, Ray, RayCast, RayHit};
use crate::Sphere;
use glam::Vec3;

impl RayCast for Sphere {
    /// ```
    /// use impact_narrow::{Ray, RayCast, Sphere};
    /// use glam::Vec3;
    /// let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    /// let hit = s.ray_cast(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::new(0.0, 0.0, 2.0)), 10.0).unwrap();
    /// assert_eq!((hit.t, hit.normal), (2.0, Vec3::NEG_Z));
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        let m = ray.origin - self.center;
        let rr = self.radius * self.radius;
        if m.length_squared() <= rr {
            return Some(RayHit {
                t: 0.0,
                normal: Vec3::ZERO,
            });
        }
        let t = entry_root(m, ray.dir, rr).filter(|&t| t <= max_t)?;
        Some(RayHit {
            t,
            normal: unit_or_facing(m + ray.dir * t, ray.dir),
        })
    }
}
