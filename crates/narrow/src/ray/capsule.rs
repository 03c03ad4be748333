use super::{castable, entry_root, unit_or_facing, Ray, RayCast, RayHit};
use crate::{Capsule, Sphere};
use glam::Vec3;

impl Capsule {
    /// First entry through the side of the finite cylinder `a`–`b`, for an origin outside
    /// the capsule.
    fn cast_side(&self, ray: &Ray) -> Option<RayHit> {
        let axis = self.b - self.a;
        let length = axis.length();
        // A (nearly) point-like core has no side worth casting; the caps cover it.
        let u = (axis / length).try_normalize()?;
        let oa = ray.origin - self.a;
        // Remove the axial parts: the side is a circle in the plane normal to u.
        let m = oa - u * oa.dot(u);
        let n = ray.dir - u * ray.dir.dot(u);
        let rr = self.radius * self.radius;
        if m.length_squared() <= rr {
            return None; // inside the infinite cylinder: only a cap can be entered
        }
        let t = entry_root(m, n, rr)?;
        let s = (oa + ray.dir * t).dot(u);
        (0.0..=length).contains(&s).then(|| RayHit {
            t,
            normal: unit_or_facing(m + n * t, ray.dir),
        })
    }
}

impl RayCast for Capsule {
    /// The earliest of: the cylinder side, ball `a`, ball `b` (ties in that order).
    /// The cylinder's flat ends need no test: they lie inside the balls.
    ///
    /// ```
    /// use impact_narrow::{Capsule, Ray, RayCast};
    /// use glam::Vec3;
    /// let c = Capsule::new(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.5).unwrap();
    /// let side = c.ray_cast(&Ray::new(Vec3::new(-2.0, 0.5, 0.0), Vec3::X), 10.0).unwrap();
    /// assert_eq!((side.t, side.normal), (1.5, Vec3::NEG_X));
    /// let cap = c.ray_cast(&Ray::new(Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y), 10.0).unwrap();
    /// assert_eq!((cap.t, cap.normal), (3.5, Vec3::Y));
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        if self.contains(ray.origin) {
            return Some(RayHit {
                t: 0.0,
                normal: Vec3::ZERO,
            });
        }
        let ball = |center| Sphere {
            center,
            radius: self.radius,
        };
        [
            self.cast_side(ray),
            ball(self.a).ray_cast(ray, max_t),
            ball(self.b).ray_cast(ray, max_t),
        ]
        .into_iter()
        .flatten()
        .filter(|h| h.t <= max_t)
        .reduce(|best, h| if h.t < best.t { h } else { best })
    }
}
