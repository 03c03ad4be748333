//! parry3d's twins of impact's complex shapes (meshes, heightfields, compounds) and the
//! separation judge of a contact claimed against one triangle.

use crate::shapes::to_parry;
use glam::{DVec3, Vec3};
use impact_accel::closest::{closest_point_on_triangle, triangle_meets_volume};
use impact_accel::{Compound, HeightField, TriMesh};
use impact_narrow::contact::Shape;
use impact_narrow::{Obb, Pose, Volume};
use impact_testkit::search::golden_section;
use parry3d::math::Pose as PPose;
use parry3d::shape::{
    Compound as PCompound, HeightField as PHeightField, HeightFieldFlags, SharedShape,
    TriMesh as PTriMesh, TriMeshFlags, Triangle,
};
use parry3d::utils::Array2;

/// parry3d's `TriMesh` of the same vertices and triangles: with `fix_internal_edges`
/// its `FIX_INTERNAL_EDGES` flag (pseudo-normals, the counterpart of our internal-edge
/// handling, for benchmarks), without it plain per-triangle contacts (what
/// `query::contact` answers, for the oracle).
pub fn mesh_to_parry(mesh: &TriMesh, fix_internal_edges: bool) -> PTriMesh {
    let flags = if fix_internal_edges {
        TriMeshFlags::FIX_INTERNAL_EDGES
    } else {
        TriMeshFlags::empty()
    };
    PTriMesh::with_flags(mesh.vertices().to_vec(), mesh.triangles().to_vec(), flags)
        .expect("a valid mesh")
}

/// parry3d's `HeightField` of the same samples (with `fix_internal_edges`, its
/// `FIX_INTERNAL_EDGES` flag), and the pose that puts it where ours is at `pose`
/// (parry's grid is centred on its origin; ours has its corner there).
pub fn heightfield_to_parry(
    field: &HeightField,
    pose: &Pose,
    fix_internal_edges: bool,
) -> (PHeightField, PPose) {
    let (rows, columns) = (field.rows(), field.columns());
    // Column-major (rows along z, columns along x), as parry's `Array2` stores them.
    let mut data = Vec::with_capacity(rows * columns);
    for c in 0..columns {
        for r in 0..rows {
            data.push(field.heights()[r * columns + c]);
        }
    }
    let cell = field.cell_size();
    let (width, depth) = ((columns - 1) as f32 * cell, (rows - 1) as f32 * cell);
    let flags = if fix_internal_edges {
        HeightFieldFlags::FIX_INTERNAL_EDGES
    } else {
        HeightFieldFlags::empty()
    };
    let shape = PHeightField::with_flags(
        Array2::new(rows, columns, data),
        Vec3::new(width, 1.0, depth),
        flags,
    );
    let centre = pose.transform_point(Vec3::new(0.5 * width, 0.0, 0.5 * depth));
    (shape, PPose::from_parts(centre, pose.rotation))
}

/// parry3d's `Compound` of the same children.
pub fn compound_to_parry(compound: &Compound) -> PCompound {
    let children = compound
        .children()
        .iter()
        .map(|(pose, shape)| {
            let (s, p) = to_parry(shape, pose);
            (p, SharedShape(s.into()))
        })
        .collect();
    PCompound::new(children)
}

/// The core (segment, a point for a sphere) and radius of a sphere or capsule, f64.
fn core(shape: &Shape, pose: &Pose) -> Option<(DVec3, DVec3, f64)> {
    match shape {
        Shape::Sphere(s) => {
            let c = pose.transform_point(s.center).as_dvec3();
            Some((c, c, s.radius as f64))
        }
        Shape::Capsule(k) => Some((
            pose.transform_point(k.a).as_dvec3(),
            pose.transform_point(k.b).as_dvec3(),
            k.radius as f64,
        )),
        _ => None,
    }
}

/// Closest points of a segment and a triangle in f64, by golden-section search over
/// the segment (the distance to a convex set is convex along it): (point on the
/// segment, point on the triangle).
fn core_closest(p: DVec3, q: DVec3, tri: &[Vec3; 3]) -> (DVec3, DVec3) {
    let [a, b, c] = tri.map(|v| v.as_dvec3());
    let at = |s: f64| {
        let x = p.lerp(q, s);
        (x, closest_point_on_triangle(x, a, b, c))
    };
    let s = if p == q {
        0.0
    } else {
        golden_section(|s| {
            let (x, y) = at(s);
            x.distance(y)
        })
    };
    at(s)
}

/// An f64 reference for a sphere or capsule whose core is outside every triangle
/// given: the normal (shape → surface) and depth from the closest triangle, by a method
/// that shares no code with impact or parry. `None` for other shapes or when the core
/// touches a triangle.
pub fn rounded_reference(
    shape: &Shape,
    pose: &Pose,
    tris: impl IntoIterator<Item = [Vec3; 3]>,
) -> Option<(DVec3, f64)> {
    let (p, q, r) = core(shape, pose)?;
    let (x, y) = tris
        .into_iter()
        .map(|t| core_closest(p, q, &t))
        .min_by(|a, b| a.0.distance(a.1).total_cmp(&b.0.distance(b.1)))?;
    let d = x.distance(y);
    (d > 1e-6).then(|| ((y - x) / d, r - d))
}

/// Whether `shape` at `pose`, moved by `shift`, meets the triangle: exactly (f64) for a
/// sphere, a capsule and a box, by parry3d's boolean test on its `Triangle` for a
/// polytope.
pub fn meets_triangle(shape: &Shape, pose: &Pose, shift: Vec3, tri: &[Vec3; 3]) -> bool {
    let moved = Pose {
        translation: pose.translation + shift,
        rotation: pose.rotation,
    };
    if let Some((p, q, r)) = core(shape, &moved) {
        let (x, y) = core_closest(p, q, tri);
        return x.distance(y) <= r;
    }
    if let Shape::Box { half_extents } = shape {
        let obb = Obb {
            center: moved.translation,
            half_extents: *half_extents,
            axes: moved.rotation_matrix(),
        };
        return triangle_meets_volume(*tri, &Volume::Obb(obb));
    }
    let (s, q) = to_parry(shape, &moved);
    let t = Triangle::new(tri[0], tri[1], tri[2]);
    parry3d::query::intersection_test(&q, &*s, &PPose::IDENTITY, &t)
        .expect("parry supports primitives against a triangle")
        .intersecting
}

/// The metamorphic check of a claimed (normal shape → triangle, depth) for one
/// triangle: moving the shape back along the normal by `(1 + tau)` × depth separates
/// it from the triangle, by `(1 − tau)` × depth does not.
pub fn triangle_depth_is_minimal(
    shape: &Shape,
    pose: &Pose,
    tri: &[Vec3; 3],
    normal: Vec3,
    depth: f32,
    tau: f32,
) -> bool {
    !meets_triangle(shape, pose, -normal * ((1.0 + tau) * depth), tri)
        && meets_triangle(shape, pose, -normal * ((1.0 - tau) * depth), tri)
}
