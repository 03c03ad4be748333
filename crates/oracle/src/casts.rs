//! Seeded linear casts for the time-of-impact oracle test and benchmark: the shapes and
//! their placement (parry3d's twins come from [`crate::shapes::to_parry`]).

use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Capsule, Kdop, Pose, Sphere};
use impact_rng::SplitMix64;
pub use impact_testkit::shapes::Kind;
use std::sync::Arc;

/// The pairs cast, in the order that seeds them (`0x7013_0000 + index`).
pub const PAIRS: [(Kind, Kind); 14] = {
    use Kind::*;
    [
        (Sphere, Sphere),
        (Sphere, Capsule),
        (Sphere, Box),
        (Sphere, Convex),
        (Capsule, Capsule),
        (Capsule, Box),
        (Capsule, Convex),
        (Box, Box),
        (Box, Convex),
        (Convex, Convex),
        (Plane, Sphere),
        (Plane, Capsule),
        (Plane, Box),
        (Plane, Convex),
    ]
};

/// Uniform in `[lo, hi)`.
pub fn range(rng: &mut SplitMix64, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.next_f32()
}

/// A uniform direction.
pub fn unit(rng: &mut SplitMix64) -> Vec3 {
    rng.next_rotation() * Vec3::Z
}

/// A shape of `kind` with sizes in `scale × [0.1, 1.5]`, and its bounding radius about
/// its local origin (half the core's extent plus the radius, as the slop rule takes it).
pub fn random_shape(rng: &mut SplitMix64, kind: Kind, scale: f32) -> (Shape, f32) {
    match kind {
        Kind::Plane => (Shape::plane(unit(rng), 0.0).unwrap(), 0.0),
        Kind::Sphere => {
            let r = range(rng, 0.1, 1.5) * scale;
            (Shape::Sphere(Sphere::new(Vec3::ZERO, r).unwrap()), r)
        }
        Kind::Capsule => {
            let hl = range(rng, 0.1, 1.5) * scale;
            let r = range(rng, 0.05, 1.0) * scale;
            let c = Capsule::new(Vec3::new(0.0, 0.0, -hl), Vec3::new(0.0, 0.0, hl), r).unwrap();
            (Shape::Capsule(c), hl + r)
        }
        Kind::Box => {
            let h = Vec3::new(
                range(rng, 0.1, 1.5),
                range(rng, 0.1, 1.5),
                range(rng, 0.1, 1.5),
            ) * scale;
            (Shape::cuboid(h).unwrap(), h.length())
        }
        Kind::Convex => {
            let h = Vec3::new(
                range(rng, 0.2, 1.5),
                range(rng, 0.2, 1.5),
                range(rng, 0.2, 1.5),
            ) * scale;
            let points: Vec<Vec3> = (0..8)
                .map(|_| {
                    Vec3::new(
                        range(rng, -1.0, 1.0),
                        range(rng, -1.0, 1.0),
                        range(rng, -1.0, 1.0),
                    ) * h
                })
                .collect();
            let poly = match rng.below(3) {
                0 => ConvexPolytope::from_kdop(&Kdop::<14>::from_points(points).unwrap()),
                1 => ConvexPolytope::from_kdop(&Kdop::<18>::from_points(points).unwrap()),
                _ => ConvexPolytope::from_kdop(&Kdop::<26>::from_points(points).unwrap()),
            };
            let b = poly.aabb();
            let bound = 0.5 * (b.max - b.min).length();
            (Shape::Convex(Arc::new(poly)), bound)
        }
    }
}

/// The furthest point of a shape from its local origin (for placing shapes apart).
pub fn reach(shape: &Shape) -> f32 {
    match shape {
        Shape::Plane { .. } => 0.0,
        Shape::Sphere(s) => s.center.length() + s.radius,
        Shape::Capsule(c) => c.a.length().max(c.b.length()) + c.radius,
        Shape::Box { half_extents } => half_extents.length(),
        Shape::Convex(c) => c.vertices().iter().map(|v| v.length()).fold(0.0, f32::max),
    }
}

/// The radius around the shape's core (spheres and capsules), 0 otherwise.
pub fn radius(shape: &Shape) -> f32 {
    match shape {
        Shape::Sphere(s) => s.radius,
        Shape::Capsule(c) => c.radius,
        _ => 0.0,
    }
}

/// One cast: a still at `pose_a`, b from `pose_b` moved by `cast` over t ∈ [0, 1].
pub struct Case {
    /// The still shape.
    pub a: Shape,
    /// Its pose.
    pub pose_a: Pose,
    /// The moving shape.
    pub b: Shape,
    /// Its pose at t = 0.
    pub pose_b: Pose,
    /// Its translation over t ∈ [0, 1].
    pub cast: Vec3,
    /// The linear slop `ToiOptions` takes by default for the pair.
    pub slop: f32,
    /// The sum of both bounding radii.
    pub size: f32,
}

/// A cast of pair `(ka, kb)` at a scale from 0.1 to 100: a still at a random pose, b
/// starting clear of it (one case in 20 overlapping) and cast towards a point near a
/// (towards a plane, or sliding along it one time in 10), overshooting by up to 1.6 ×.
/// `slop` is 0.5 % of the smaller shape's bounding radius, as `ToiOptions` takes it by
/// default; `size` the sum of both bounding radii.
pub fn random_case(rng: &mut SplitMix64, (ka, kb): (Kind, Kind)) -> Case {
    let scale = 10f32.powf(range(rng, -1.0, 2.0));
    let (a, bound_a) = random_shape(rng, ka, scale);
    let (b, bound_b) = random_shape(rng, kb, scale);
    let pose_a = Pose {
        translation: Vec3::new(
            range(rng, -1.0, 1.0),
            range(rng, -1.0, 1.0),
            range(rng, -1.0, 1.0),
        ) * scale,
        rotation: rng.next_rotation(),
    };
    let (ra, rb) = (reach(&a), reach(&b));
    let overlapping = rng.below(20) == 0;
    let (start, aim) = if let Shape::Plane { normal, offset } = a {
        let height = if overlapping {
            range(rng, -0.3, 0.3) * rb
        } else {
            rb + range(rng, 0.0, 2.0) * scale
        };
        let foot = Vec3::new(range(rng, -2.0, 2.0), range(rng, -2.0, 2.0), 0.0) * scale;
        let foot = foot - normal * (normal.dot(foot) - offset);
        let start = foot + normal * height;
        // Towards the plane, or sliding along it now and then.
        let down = if rng.below(10) == 0 {
            0.0
        } else {
            range(rng, 0.0, 2.0) * (height.abs() + scale)
        };
        let side = unit(rng) * range(rng, 0.0, 2.0) * scale;
        (
            start,
            start - normal * down + (side - normal * normal.dot(side)),
        )
    } else {
        let gap = if overlapping {
            -range(rng, 0.3, 0.9) * (ra + rb)
        } else {
            range(rng, 0.0, 2.0) * scale
        };
        let start = pose_a.translation + unit(rng) * (ra + rb + gap);
        let offset = unit(rng) * range(rng, 0.0, 1.0) * (ra + rb);
        (start, pose_a.translation + offset)
    };
    let cast = (aim - start) * range(rng, 0.5, 1.6);
    let pose_b = Pose {
        translation: start,
        rotation: rng.next_rotation(),
    };
    let smaller = if ka == Kind::Plane {
        bound_b
    } else {
        bound_a.min(bound_b)
    };
    Case {
        a,
        pose_a,
        b,
        pose_b,
        cast,
        slop: 0.005 * smaller,
        size: bound_a + bound_b,
    }
}
