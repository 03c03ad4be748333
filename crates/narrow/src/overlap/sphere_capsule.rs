use super::{symmetric, Overlaps};
use crate::distance::closest_point_on_segment;
use crate::{Capsule, Sphere};

impl Overlaps<Capsule> for Sphere {
    #[inline]
    fn overlaps(&self, other: &Capsule) -> bool {
        let q = closest_point_on_segment(self.center, other.a, other.b);
        let r = self.radius + other.radius;
        (q - self.center).length_squared() <= r * r
    }
}
symmetric!(Sphere, Capsule);
