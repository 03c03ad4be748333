use super::{symmetric, Overlaps};
use crate::distance::segment_box_distance_squared;
use crate::{Aabb, Capsule};

impl Overlaps<Capsule> for Aabb {
    #[inline]
    fn overlaps(&self, other: &Capsule) -> bool {
        let c = self.center();
        let d2 = segment_box_distance_squared(other.a - c, other.b - c, self.half_extents());
        d2 <= other.radius * other.radius
    }
}
symmetric!(Aabb, Capsule);
