use super::Overlaps;
use crate::distance::segment_segment_distance_squared;
use crate::Capsule;

impl Overlaps<Capsule> for Capsule {
    #[inline]
    fn overlaps(&self, other: &Capsule) -> bool {
        let r = self.radius + other.radius;
        segment_segment_distance_squared(self.a, self.b, other.a, other.b) <= r * r
    }
}
