//! Primitive–mesh contacts: the mesh's BVH finds the triangles under the shape's box.

use super::{inflated, moved, shape_aabb, triangle_contact, ContactOptions, PartContact};
use crate::contact::internal_edges::EdgeNormals;
use crate::error::MeshError;
use crate::{BuildOptions, Bvh, TriMesh};
use impact_narrow::contact::triangle::TriangleQuery;
use impact_narrow::contact::Shape;
use impact_narrow::{Aabb, Pose};

/// A static mesh ready for contacts: the mesh, its AABB hierarchy and its edge
/// adjacency, all built once.
#[derive(Clone, Debug)]
pub struct MeshShape {
    mesh: TriMesh,
    bvh: Bvh<Aabb>,
    edges: EdgeNormals,
}

impl MeshShape {
    /// Builds the hierarchy (binned SAH) and the adjacency of `mesh`.
    pub fn new(mesh: TriMesh) -> Result<MeshShape, MeshError> {
        let bvh = Bvh::build(&mesh, BuildOptions::default())?;
        let edges = EdgeNormals::new(&mesh);
        Ok(MeshShape { mesh, bvh, edges })
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// Its hierarchy.
    pub fn bvh(&self) -> &Bvh<Aabb> {
        &self.bvh
    }

    /// Its edge adjacency.
    pub fn edges(&self) -> &EdgeNormals {
        &self.edges
    }
}

/// The manifolds of `shape` at `pose` against the mesh at `mesh_pose`, one per touching
/// triangle (ascending index, `part_b` = triangle, `part_a` = `part`), appended to
/// `out`. Zero-area triangles are skipped: their neighbours cover the surface.
pub fn shape_mesh(
    shape: &Shape,
    pose: &Pose,
    mesh: &MeshShape,
    mesh_pose: &Pose,
    options: &ContactOptions,
    part: u32,
    out: &mut Vec<PartContact>,
) {
    shape_mesh_with(
        shape,
        pose,
        mesh,
        mesh_pose,
        options,
        part,
        &mut Vec::new(),
        out,
    );
}

/// [`shape_mesh`] with the buffer for the triangles under the shape's box given
/// (cleared first), so that a caller that keeps it allocates nothing once it has grown.
#[allow(clippy::too_many_arguments)]
pub fn shape_mesh_with(
    shape: &Shape,
    pose: &Pose,
    mesh: &MeshShape,
    mesh_pose: &Pose,
    options: &ContactOptions,
    part: u32,
    candidates: &mut Vec<u32>,
    out: &mut Vec<PartContact>,
) {
    let local = mesh_pose.inverse().mul_pose(pose);
    let Some(bounds) = shape_aabb(shape, &local) else {
        return;
    };
    let centre = (bounds.min + bounds.max) * 0.5;
    let query = TriangleQuery::new(shape, &local);
    mesh.bvh
        .candidates(&inflated(bounds, options.margin()), candidates);
    for &i in candidates.iter() {
        let i = i as usize;
        let tri = mesh.mesh.corners(i);
        if crate::is_degenerate(tri[0], tri[1], tri[2]) {
            continue;
        }
        if let Some(m) = triangle_contact(&query, centre, &tri, || mesh.edges.of(i), options) {
            out.push(PartContact {
                part_a: part,
                part_b: i as u32,
                manifold: moved(m, mesh_pose),
            });
        }
    }
}
