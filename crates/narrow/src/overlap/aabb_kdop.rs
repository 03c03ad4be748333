// PLACEHOLDER: replaced by the k-DOP work before landing.
use super::{symmetric, Overlaps};
use crate::{Aabb, Kdop};

impl<const K: usize> Overlaps<Kdop<K>> for Aabb {
    fn overlaps(&self, _other: &Kdop<K>) -> bool {
        unimplemented!("k-DOP overlap")
    }
}
symmetric!(const K: Aabb, Kdop<K>);
