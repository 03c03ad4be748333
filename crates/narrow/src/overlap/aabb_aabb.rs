use super::Overlaps;
use crate::Aabb;

impl Overlaps<Aabb> for Aabb {
    #[inline]
    fn overlaps(&self, other: &Aabb) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }
}
