//! Contacts of complex shapes: primitives against a [`MeshShape`] (its BVH as the mid
//! phase) and a [`HeightField`] (the cells under the query's box, triangles made on the
//! fly), and [`Compound`]s against everything, through their children's hierarchy.
//!
//! Manifolds are impact-narrow's [`Manifold`]: world space, normal from the first
//! collider to the second, one per touching part (a triangle, or a pair of children),
//! tagged with the parts in a [`PartContact`]. Contacts on triangle edges and vertices
//! go through [`internal_edges`] unless [`ContactOptions::internal_edges`] is off.
//!
//! ```
//! use impact_accel::contact::{contacts, Collider, ContactOptions, MeshShape};
//! use impact_accel::generate;
//! use impact_narrow::contact::Shape;
//! use impact_narrow::Pose;
//! use glam::{Quat, Vec3};
//! // A flat 4 × 4 m floor of 0.5 m cells in the x–y plane, z up.
//! let floor = MeshShape::new(generate::terrain(8, 8, 4.0, 0.0, 1).unwrap()).unwrap();
//! let cube = Shape::cuboid(Vec3::splat(0.25)).unwrap();
//! let pose = Pose::from_translation(Vec3::new(1.1, 1.3, 0.24));
//! let mut out = Vec::new();
//! contacts(Collider::Shape(&cube), &pose, Collider::Mesh(&floor), &Pose::IDENTITY,
//!          &ContactOptions::default(), &mut out);
//! assert!(!out.is_empty());
//! assert!(out.iter().all(|c| c.manifold.normal == -Vec3::Z));
//! ```

mod compound;
mod heightfield;
pub mod internal_edges;
mod mesh;

pub use compound::compound_contacts;
pub use heightfield::shape_heightfield;
pub use internal_edges::EdgeNormals;
pub use mesh::{shape_mesh, shape_mesh_with, MeshShape};

use crate::{Compound, HeightField};
use glam::Vec3;
use impact_narrow::contact::triangle::{Judged, TriangleFeature, TriangleQuery};
use impact_narrow::contact::{contact, Manifold, Shape};
use impact_narrow::{Aabb, Pose};

/// How complex contacts are computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactOptions {
    /// Speculative margin: points within this distance are reported (negative or NaN
    /// counts as 0).
    pub margin: f32,
    /// Whether triangle edge and vertex contacts are corrected ([`internal_edges`]).
    /// Off, each triangle's contact is the exact one of the primitive with that
    /// triangle alone (what parry3d's `query::contact` computes).
    pub internal_edges: bool,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions {
            margin: 0.0,
            internal_edges: true,
        }
    }
}

impl ContactOptions {
    #[inline]
    pub(crate) fn margin(&self) -> f32 {
        if self.margin > 0.0 {
            self.margin
        } else {
            0.0
        }
    }
}

/// One manifold of a complex pair and the parts that made it: a triangle id (mesh
/// triangle index, or heightfield triangle id), a compound child index, or 0 for a
/// primitive.
#[derive(Clone, Debug, PartialEq)]
pub struct PartContact {
    /// The part of the first collider.
    pub part_a: u32,
    /// The part of the second collider.
    pub part_b: u32,
    /// The manifold, world space, normal from the first collider to the second.
    pub manifold: Manifold,
}

impl PartContact {
    /// The contact seen from the other collider.
    #[inline]
    pub fn flipped(self) -> PartContact {
        PartContact {
            part_a: self.part_b,
            part_b: self.part_a,
            manifold: self.manifold.flipped(),
        }
    }
}

/// Anything that can touch: a primitive, a static mesh, a heightfield, a compound.
#[derive(Clone, Copy, Debug)]
pub enum Collider<'a> {
    /// A primitive (sphere, capsule, box, convex, plane).
    Shape(&'a Shape),
    /// A triangle mesh with its hierarchy and edge adjacency.
    Mesh(&'a MeshShape),
    /// A heightfield.
    HeightField(&'a HeightField),
    /// A body of several primitives.
    Compound(&'a Compound),
}

/// Every manifold between collider `a` at `pose_a` and `b` at `pose_b`, appended to
/// `out` in ascending order of `(part_a, part_b)`. Two static colliders (mesh and
/// heightfield in any combination) and a plane against a mesh or heightfield have none.
pub fn contacts(
    a: Collider,
    pose_a: &Pose,
    b: Collider,
    pose_b: &Pose,
    options: &ContactOptions,
    out: &mut Vec<PartContact>,
) {
    use Collider as C;
    match (a, b) {
        (C::Shape(sa), C::Shape(sb)) => {
            if let Some(manifold) = contact(sa, pose_a, sb, pose_b, options.margin()) {
                out.push(PartContact {
                    part_a: 0,
                    part_b: 0,
                    manifold,
                });
            }
        }
        (C::Shape(s), C::Mesh(m)) => shape_mesh(s, pose_a, m, pose_b, options, 0, out),
        (C::Shape(s), C::HeightField(h)) => {
            shape_heightfield(s, pose_a, h, pose_b, options, 0, out)
        }
        (C::Mesh(_) | C::HeightField(_), C::Shape(_)) => {
            let start = out.len();
            contacts(b, pose_b, a, pose_a, options, out);
            flip_tail(out, start);
        }
        (C::Compound(c), _) => compound_contacts(c, pose_a, b, pose_b, options, out),
        (_, C::Compound(c)) => {
            let start = out.len();
            compound_contacts(c, pose_b, a, pose_a, options, out);
            flip_tail(out, start);
        }
        _ => {}
    }
}

/// Flips the manifolds from `start` on and restores the `(part_a, part_b)` order.
fn flip_tail(out: &mut Vec<PartContact>, start: usize) {
    let tail: Vec<PartContact> = out.drain(start..).map(PartContact::flipped).collect();
    out.extend(tail);
    out[start..].sort_by_key(|c| (c.part_a, c.part_b));
}

/// The world box of a primitive at `pose`; `None` for a plane (unbounded).
pub fn shape_aabb(shape: &Shape, pose: &Pose) -> Option<Aabb> {
    Some(match shape {
        Shape::Sphere(s) => s.transformed(pose).aabb(),
        Shape::Capsule(c) => c.transformed(pose).aabb(),
        Shape::Box { half_extents } => {
            let m = pose.rotation_matrix();
            let e = m.x_axis.abs() * half_extents.x
                + m.y_axis.abs() * half_extents.y
                + m.z_axis.abs() * half_extents.z;
            Aabb {
                min: pose.translation - e,
                max: pose.translation + e,
            }
        }
        Shape::Convex(p) => {
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for &v in p.vertices() {
                let w = pose.transform_point(v);
                lo = lo.min(w);
                hi = hi.max(w);
            }
            if lo.cmpgt(hi).any() {
                return None;
            }
            Aabb { min: lo, max: hi }
        }
        Shape::Plane { .. } => return None,
    })
}

/// The box grown by `pad` on every side.
#[inline]
pub(crate) fn inflated(b: Aabb, pad: f32) -> Aabb {
    Aabb {
        min: b.min - Vec3::splat(pad),
        max: b.max + Vec3::splat(pad),
    }
}

/// The manifold carried by `pose` (from a collider's frame to the world).
#[inline]
pub(crate) fn moved(mut m: Manifold, pose: &Pose) -> Manifold {
    // Static level geometry mostly sits at the origin: nothing to carry.
    if *pose == Pose::IDENTITY {
        return m;
    }
    m.normal = pose.transform_vector(m.normal);
    for p in &mut m.points {
        p.point = pose.transform_point(p.point);
    }
    m
}

/// One triangle's contact with the internal-edge rule applied when asked: the work
/// shared by meshes and heightfields, in the surface's frame. `front()` is the
/// triangle's front normal ([`triangle_normal`](crate::mesh::triangle_normal)), asked
/// only for an edge or vertex contact.
#[inline]
pub(crate) fn triangle_contact(
    query: &TriangleQuery,
    centre: Vec3,
    tri: &[Vec3; 3],
    front: impl FnOnce() -> Vec3,
    neighbour: impl Fn(usize) -> Vec3,
    options: &ContactOptions,
) -> Option<Manifold> {
    let margin = options.margin();
    if !options.internal_edges {
        return query.contact(tri, margin).map(|c| c.manifold);
    }
    // Judged before the points are made: an edge contact that the face contact
    // replaces, or that is dropped, costs no clipping.
    query.contact_judged(tri, margin, |normal, feature| {
        if feature == TriangleFeature::Face {
            return Judged::Keep;
        }
        internal_edges::judge(centre, tri, front(), &neighbour, normal, feature).judged()
    })
}
