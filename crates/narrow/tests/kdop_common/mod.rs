//! Helpers shared by the k-DOP test files: a seeded generator, random k-DOPs, and the
//! k-DOP's half-spaces for the brute-force polytope construction.
#![allow(dead_code)]

use glam::{Quat, Vec3};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::Kdop;

/// xorshift64: deterministic, dependency-free.
pub struct Rng(pub u64);

impl Rng {
    pub fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    pub fn sym(&mut self) -> f32 {
        2.0 * self.f() - 1.0
    }
    pub fn v(&mut self) -> Vec3 {
        Vec3::new(self.sym(), self.sym(), self.sym())
    }
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.v();
            if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
    pub fn quat(&mut self) -> Quat {
        loop {
            let q = Quat::from_xyzw(self.sym(), self.sym(), self.sym(), self.sym());
            if q.length() > 0.1 {
                return q.normalize();
            }
        }
    }
    /// Log-uniform in [1e-2, 1e2].
    pub fn scale(&mut self) -> f32 {
        10f32.powf(-2.0 + 4.0 * self.f())
    }
}

/// The k-DOP of 4–15 points of a randomly rotated, stretched box of size `scale`.
pub fn random_kdop<const K: usize>(r: &mut Rng, scale: f32, center: Vec3) -> Kdop<K> {
    let q = r.quat();
    let axes = Vec3::new(1.0, 0.2 + r.f(), 0.2 + r.f()) * scale;
    let n = 4 + (r.f() * 12.0) as usize;
    Kdop::from_points((0..n).map(|_| center + q * (r.v() * axes))).unwrap()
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
