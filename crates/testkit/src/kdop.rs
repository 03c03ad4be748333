//! Random k-DOPs and the brute-force construction of a k-DOP's polytope that the k-DOP
//! tests check the clipping construction against.

use crate::Rng;
use glam::Vec3;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::Kdop;

/// The k-DOP of 4–15 points of a randomly rotated, stretched box of size `scale` about
/// `center`.
pub fn random_kdop<const K: usize>(r: &mut Rng, scale: f32, center: Vec3) -> Kdop<K> {
    let q = r.rotation();
    let axes = Vec3::new(1.0, 0.2 + r.unit(), 0.2 + r.unit()) * scale;
    let n = 4 + r.below(12);
    Kdop::from_points((0..n).map(|_| center + q * (r.vec_in(1.0) * axes)))
        .expect("at least one finite point")
}

/// The half-spaces `axis · x <= max`, `-axis · x <= -min` of every slab.
pub fn kdop_planes<const K: usize>(k: &Kdop<K>) -> Vec<(Vec3, f32)> {
    (0..K / 2)
        .flat_map(|i| {
            let a = Kdop::<K>::axis(i);
            [(a, k.max(i)), (-a, -k.min(i))]
        })
        .collect()
}

/// The polytope from the brute-force construction (feasible plane triples), independent
/// of the clipping construction `Kdop::polytope` uses.
pub fn reference_polytope<const K: usize>(k: &Kdop<K>) -> ConvexPolytope {
    ConvexPolytope::from_planes(&kdop_planes(k))
}
