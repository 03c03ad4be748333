// PLACEHOLDER: replaced by the k-DOP work before landing.
use super::{symmetric, Overlaps};
use crate::{Kdop, Obb};

impl<const K: usize> Overlaps<Kdop<K>> for Obb {
    fn overlaps(&self, _other: &Kdop<K>) -> bool {
        unimplemented!("k-DOP overlap")
    }
}
symmetric!(const K: Obb, Kdop<K>);
