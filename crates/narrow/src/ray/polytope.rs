use super::{castable, Ray, RayCast, RayHit, SlabClip};
use crate::polytope::ConvexPolytope;

impl RayCast for ConvexPolytope {
    /// Clipping by each of [`planes`](ConvexPolytope::planes), `n · p <= offset`, as a
    /// slab open below (the polytope is exactly the intersection of those half-spaces), in
    /// plane order, which also breaks ties. An empty polytope is never hit.
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Aabb, Ray, RayCast};
    /// use glam::Vec3;
    /// let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::splat(-1.0), Vec3::ONE).unwrap());
    /// let hit = cube.ray_cast(&Ray::new(Vec3::new(0.0, 5.0, 0.0), -Vec3::Y), 10.0).unwrap();
    /// assert!((hit.t - 4.0).abs() < 1e-6);
    /// assert!((hit.normal - Vec3::Y).length() < 1e-6);
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) || self.is_empty() {
            return None;
        }
        let planes = self.planes();
        let mut clip = SlabClip::new(max_t);
        for (i, &(n, offset)) in planes.iter().enumerate() {
            let (o, d) = (n.dot(ray.origin), n.dot(ray.dir));
            if !clip.clip(i, o, d, f32::NEG_INFINITY, offset) {
                return None;
            }
        }
        clip.hit(|i| planes[i].0)
    }
}

/// The first hit of a ray on the solid half-space `normal · p <= offset` (`normal` of unit
/// length): `t = 0` with a zero normal from inside or on the surface, else where the ray
/// crosses the surface going down, with the outward normal.
///
/// ```
/// use impact_narrow::ray::ray_cast_half_space;
/// use impact_narrow::Ray;
/// use glam::Vec3;
/// let hit = ray_cast_half_space(Vec3::Y, 0.0, &Ray::new(Vec3::new(1.0, 2.0, 0.0), -Vec3::Y), 5.0).unwrap();
/// assert_eq!((hit.t, hit.normal), (2.0, Vec3::Y));
/// assert!(ray_cast_half_space(Vec3::Y, 0.0, &Ray::new(Vec3::Y, Vec3::X), 5.0).is_none());
/// ```
pub fn ray_cast_half_space(
    normal: glam::Vec3,
    offset: f32,
    ray: &Ray,
    max_t: f32,
) -> Option<RayHit> {
    if !castable(ray, max_t) || !normal.is_finite() || !offset.is_finite() {
        return None;
    }
    let mut clip = SlabClip::new(max_t);
    let (o, d) = (normal.dot(ray.origin), normal.dot(ray.dir));
    if !clip.clip(0, o, d, f32::NEG_INFINITY, offset) {
        return None;
    }
    clip.hit(|_| normal)
}
