use super::obb_obb::boxes_overlap_in_a_frame;
use super::{symmetric, Overlaps};
use crate::{Aabb, Obb};

impl Overlaps<Obb> for Aabb {
    #[inline]
    fn overlaps(&self, other: &Obb) -> bool {
        // The AABB's frame is the world's shifted to its centre: no rotation to apply.
        boxes_overlap_in_a_frame(
            self.half_extents().into(),
            other.half_extents.into(),
            other.axes.into(),
            (other.center - self.center()).into(),
        )
    }
}
symmetric!(Aabb, Obb);
