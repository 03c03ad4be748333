use super::obb_obb::boxes_overlap_in_a_frame;
use super::{symmetric, Overlaps};
use crate::{Aabb, Obb};

impl Overlaps<Obb> for Aabb {
    #[inline]
    fn overlaps(&self, other: &Obb) -> bool {
        // The AABB's frame is the world's shifted to its centre: no rotation to apply.
        boxes_overlap_in_a_frame(
            self.half_extents(),
            other.half_extents,
            other.axes,
            other.center - self.center(),
        )
    }
}
symmetric!(Aabb, Obb);
