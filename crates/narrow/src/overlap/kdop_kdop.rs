// PLACEHOLDER: replaced by the k-DOP work before landing.
use super::Overlaps;
use crate::Kdop;

impl<const K1: usize, const K2: usize> Overlaps<Kdop<K2>> for Kdop<K1> {
    fn overlaps(&self, _other: &Kdop<K2>) -> bool {
        unimplemented!("k-DOP overlap")
    }
}
