use super::Overlaps;
use crate::distance::segment_segment_distance_squared;
use crate::Capsule;

impl Overlaps<Capsule> for Capsule {
    #[inline]
    fn overlaps(&self, other: &Capsule) -> bool {
        let (p, q) = super::canonical(self, other, |c| {
            [c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z, c.radius]
        });
        let r = p.radius + q.radius;
        segment_segment_distance_squared(p.a, p.b, q.a, q.b) <= r * r
    }
}
