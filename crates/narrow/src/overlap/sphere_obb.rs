use super::{symmetric, Overlaps};
use crate::{Obb, Sphere};

impl Overlaps<Obb> for Sphere {
    #[inline]
    fn overlaps(&self, other: &Obb) -> bool {
        // In the box frame the test is the AABB one: the excess over the half extents.
        let local = other.to_local(self.center);
        let excess = (local.abs() - other.half_extents).max(glam::Vec3::ZERO);
        excess.length_squared() <= self.radius * self.radius
    }
}
symmetric!(Sphere, Obb);
