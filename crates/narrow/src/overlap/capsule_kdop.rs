// PLACEHOLDER: replaced by the k-DOP work before landing.
use super::{symmetric, Overlaps};
use crate::{Capsule, Kdop};

impl<const K: usize> Overlaps<Kdop<K>> for Capsule {
    fn overlaps(&self, _other: &Kdop<K>) -> bool {
        unimplemented!("k-DOP overlap")
    }
}
symmetric!(const K: Capsule, Kdop<K>);
