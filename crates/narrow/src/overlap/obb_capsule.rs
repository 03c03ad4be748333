use super::{symmetric, Overlaps};
use crate::distance::segment_box_distance_squared;
use crate::{Capsule, Obb};

impl Overlaps<Capsule> for Obb {
    #[inline]
    fn overlaps(&self, other: &Capsule) -> bool {
        let d2 = segment_box_distance_squared(
            self.to_local(other.a),
            self.to_local(other.b),
            self.half_extents,
        );
        d2 <= other.radius * other.radius
    }
}
symmetric!(Obb, Capsule);
