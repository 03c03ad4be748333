use super::{castable, Ray, RayCast, RayHit, SlabClip};
use crate::Kdop;

impl<const K: usize> RayCast for Kdop<K> {
    /// The slab test over all `K / 2` slabs, in [`Kdop::axis_ids`] order (which also
    /// breaks ties). Exact, since the k-DOP is the intersection of its slabs; an empty
    /// (inconsistent) k-DOP is never hit.
    ///
    /// ```
    /// use impact_narrow::{Kdop14, Ray, RayCast};
    /// use glam::Vec3;
    /// // The cube [-1, 1]³ with its (-1,-1,-1) corner cut by x + y + z >= -2.
    /// let k = Kdop14::new([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -2.0, 3.0, -3.0, 3.0, -3.0, 3.0, -3.0, 3.0]).unwrap();
    /// let hit = k.ray_cast(&Ray::new(Vec3::splat(-3.0), Vec3::ONE), 10.0).unwrap();
    /// assert!((hit.t - 7.0 / 3.0).abs() < 1e-6);
    /// assert!((hit.normal - Vec3::splat(-1.0 / 3f32.sqrt())).length() < 1e-6);
    /// ```
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        let mut clip = SlabClip::new(max_t);
        for i in 0..Self::AXIS_COUNT {
            let axis = Self::axis(i);
            let (o, d) = (axis.dot(ray.origin), axis.dot(ray.dir));
            if !clip.clip(i, o, d, self.min(i), self.max(i)) {
                return None;
            }
        }
        clip.hit(|i| Self::axis(i).normalize())
    }
}
