//! parry3d's twins of impact's contact shapes, and the separation judge of a claimed
//! contact built on them.

use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::Pose;
use impact_testkit::contact::{convex_intersects, core_distance_f64};
use parry3d::math::Pose as PPose;
use parry3d::shape::{
    Ball, Capsule as PCapsule, ConvexPolyhedron, Cuboid, HalfSpace, Shape as PShape,
};

/// parry3d's version of a shape, and the pose parry must use for it (a plane is a
/// half-space through `normal * offset`).
pub fn to_parry(shape: &Shape, pose: &Pose) -> (Box<dyn PShape>, PPose) {
    let pp = |p: &Pose| PPose::from_parts(p.translation, p.rotation);
    match shape {
        Shape::Sphere(s) => (
            Box::new(Ball::new(s.radius)),
            pp(&pose.mul_pose(&Pose::from_translation(s.center))),
        ),
        Shape::Capsule(c) => (Box::new(PCapsule::new(c.a, c.b, c.radius)), pp(pose)),
        Shape::Box { half_extents } => (Box::new(Cuboid::new(*half_extents)), pp(pose)),
        Shape::Plane { normal, offset } => (
            Box::new(HalfSpace::new(*normal)),
            PPose::from_translation(*normal * *offset),
        ),
        Shape::Convex(c) => (
            Box::new(ConvexPolyhedron::from_convex_hull(c.vertices()).expect("a solid k-DOP")),
            pp(pose),
        ),
    }
}

/// Whether the shapes intersect with b moved by `shift`: for capsule–capsule and
/// capsule–box by the f64 reference distance, for pairs with a convex polytope by
/// [`convex_intersects`] (parry's GJK-based booleans for these have a tolerance of about
/// 1e-4 × size, too blunt for a 1% test of a shallow contact), else by parry3d's
/// `intersection_test`.
pub fn intersects(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose, shift: Vec3) -> bool {
    let moved = Pose {
        translation: pb.translation + shift,
        rotation: pb.rotation,
    };
    if let Some(distance) = core_distance_f64(a, pa, b, &moved) {
        return distance <= 0.0;
    }
    if let Some(hit) = convex_intersects(a, pa, b, &moved) {
        return hit;
    }
    let (sa, qa) = to_parry(a, pa);
    let (sb, qb) = to_parry(b, &moved);
    parry3d::query::intersection_test(&qa, &*sa, &qb, &*sb)
        .unwrap()
        .intersecting
}

/// The metamorphic check of a claimed (normal a→b, depth): moving b by `(1 + tau)` ×
/// depth along the normal separates the shapes, moving it by `(1 - tau)` × depth does
/// not. `tau = 0.01` is the 1.01 × / 0.99 × test.
pub fn depth_is_minimal(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    normal: Vec3,
    depth: f32,
    tau: f32,
) -> bool {
    !intersects(a, pa, b, pb, normal * ((1.0 + tau) * depth))
        && intersects(a, pa, b, pb, normal * ((1.0 - tau) * depth))
}
