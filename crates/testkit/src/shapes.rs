//! Random contact shapes of every kind, and the pair types the contact tests cover.

use crate::Rng;
use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Capsule, Kdop, Sphere};
use std::sync::Arc;

/// The kinds the generators draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// [`Shape::Plane`].
    Plane,
    /// [`Shape::Sphere`].
    Sphere,
    /// [`Shape::Capsule`].
    Capsule,
    /// [`Shape::Box`].
    Box,
    /// [`Shape::Convex`]: the polytope of a random k-DOP.
    Convex,
}

impl Kind {
    /// The kind's name in tables and messages.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Plane => "plane",
            Kind::Sphere => "sphere",
            Kind::Capsule => "capsule",
            Kind::Box => "box",
            Kind::Convex => "convex",
        }
    }
}

/// The pair types the random-pose tests and the benchmark cover.
pub const PAIRS: [(Kind, Kind); 14] = [
    (Kind::Sphere, Kind::Sphere),
    (Kind::Sphere, Kind::Capsule),
    (Kind::Sphere, Kind::Box),
    (Kind::Capsule, Kind::Capsule),
    (Kind::Capsule, Kind::Box),
    (Kind::Box, Kind::Box),
    (Kind::Plane, Kind::Sphere),
    (Kind::Plane, Kind::Capsule),
    (Kind::Plane, Kind::Box),
    (Kind::Plane, Kind::Convex),
    (Kind::Sphere, Kind::Convex),
    (Kind::Capsule, Kind::Convex),
    (Kind::Box, Kind::Convex),
    (Kind::Convex, Kind::Convex),
];

/// A random shape of `kind` with sizes in 0.1..1.5 and its bounding radius.
pub fn random_shape(rng: &mut Rng, kind: Kind) -> (Shape, f32) {
    match kind {
        Kind::Plane => {
            let n = rng.direction();
            (Shape::plane(n, rng.range(-1.0, 1.0)).unwrap(), 0.0)
        }
        Kind::Sphere => {
            let r = rng.range(0.2, 1.5);
            (Shape::Sphere(Sphere::new(Vec3::ZERO, r).unwrap()), r)
        }
        Kind::Capsule => {
            let hl = rng.range(0.1, 1.5);
            let r = rng.range(0.1, 1.0);
            let c = Capsule::new(Vec3::new(0.0, 0.0, -hl), Vec3::new(0.0, 0.0, hl), r).unwrap();
            (Shape::Capsule(c), hl + r)
        }
        Kind::Box => {
            let h = rng.vec(0.1, 1.5);
            (Shape::cuboid(h).unwrap(), h.length())
        }
        Kind::Convex => {
            // The k-DOP (K = 14, 18 or 26) of 8 random points in a random box.
            let h = rng.vec(0.2, 1.5);
            let points: Vec<Vec3> = (0..8).map(|_| rng.vec_in(1.0) * h).collect();
            let poly = match rng.below(3) {
                0 => ConvexPolytope::from_kdop(&Kdop::<14>::from_points(points).unwrap()),
                1 => ConvexPolytope::from_kdop(&Kdop::<18>::from_points(points).unwrap()),
                _ => ConvexPolytope::from_kdop(&Kdop::<26>::from_points(points).unwrap()),
            };
            let radius = poly
                .vertices()
                .iter()
                .map(|v| v.length())
                .fold(0.0, f32::max);
            (Shape::Convex(Arc::new(poly)), radius)
        }
    }
}
