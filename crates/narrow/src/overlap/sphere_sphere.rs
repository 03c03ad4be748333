use super::Overlaps;
use crate::Sphere;

impl Overlaps<Sphere> for Sphere {
    #[inline]
    fn overlaps(&self, other: &Sphere) -> bool {
        let r = self.radius + other.radius;
        (self.center - other.center).length_squared() <= r * r
    }
}
