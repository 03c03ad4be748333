//! parry3d's twins of impact's bounding volumes.

use glam::Vec3;
use impact_narrow::Volume;
use impact_testkit::volumes::kdop_vertices;
use parry3d::math::Pose as PPose;
use parry3d::shape::SharedShape;

/// parry3d's twin of a volume: the shape and its pose.
pub fn to_parry(v: &Volume) -> (PPose, SharedShape) {
    try_to_parry(v).expect("parry3d could not build the k-DOP's hull")
}

/// As [`to_parry`], or `None` where parry3d cannot build a hull of the k-DOP's vertices
/// (a flat k-DOP).
pub fn try_to_parry(v: &Volume) -> Option<(PPose, SharedShape)> {
    Some(match v {
        Volume::Sphere(s) => (
            PPose::from_translation(s.center),
            SharedShape::ball(s.radius),
        ),
        Volume::Aabb(b) => {
            let h = b.half_extents();
            (
                PPose::from_translation(b.center()),
                SharedShape::cuboid(h.x, h.y, h.z),
            )
        }
        Volume::Obb(b) => {
            let h = b.half_extents;
            (
                PPose::from_parts(b.center, b.rotation()),
                SharedShape::cuboid(h.x, h.y, h.z),
            )
        }
        Volume::Capsule(c) => (PPose::IDENTITY, SharedShape::capsule(c.a, c.b, c.radius)),
        Volume::Kdop6(k) => convex(&kdop_vertices(k))?,
        Volume::Kdop14(k) => convex(&kdop_vertices(k))?,
        Volume::Kdop18(k) => convex(&kdop_vertices(k))?,
        Volume::Kdop26(k) => convex(&kdop_vertices(k))?,
    })
}

/// A convex polytope as parry's hull, expressed about its centroid so parry's internal
/// tolerances see local coordinates.
fn convex(vertices: &[Vec3]) -> Option<(PPose, SharedShape)> {
    if vertices.len() < 4 {
        return None;
    }
    let c = vertices.iter().copied().sum::<Vec3>() / vertices.len() as f32;
    let local: Vec<Vec3> = vertices.iter().map(|v| *v - c).collect();
    Some((
        PPose::from_translation(c),
        SharedShape::convex_hull(&local)?,
    ))
}
