use super::{symmetric, Overlaps};
use crate::{Aabb, Sphere};

impl Overlaps<Aabb> for Sphere {
    #[inline]
    fn overlaps(&self, other: &Aabb) -> bool {
        let closest = self.center.clamp(other.min, other.max);
        (closest - self.center).length_squared() <= self.radius * self.radius
    }
}
symmetric!(Sphere, Aabb);
