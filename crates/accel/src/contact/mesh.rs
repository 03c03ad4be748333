//! Primitive–mesh contacts: the mesh's BVH finds the triangles under the shape's box.

use super::{inflated, moved, shape_aabb, triangle_contact, ContactOptions, PartContact};
use crate::contact::internal_edges::EdgeNormals;
use crate::error::MeshError;
use crate::{BuildOptions, Bvh, TriMesh};
use glam::Vec3;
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
    /// Per triangle, whether it has zero area (exactly, in f64): worked out once.
    degenerate: Vec<bool>,
    /// Per triangle, its front normal ([`TriMesh::normal`]): what judging every edge
    /// or vertex contact starts from, worked out once.
    normals: Vec<Vec3>,
}

impl MeshShape {
    /// Builds the hierarchy (binned SAH) and the adjacency of `mesh`.
    pub fn new(mesh: TriMesh) -> Result<MeshShape, MeshError> {
        let bvh = Bvh::build(&mesh, BuildOptions::default())?;
        let edges = EdgeNormals::new(&mesh);
        let degenerate = (0..mesh.triangles().len())
            .map(|i| {
                let [a, b, c] = mesh.corners(i);
                crate::is_degenerate(a, b, c)
            })
            .collect();
        let normals = (0..mesh.triangles().len())
            .map(|i| mesh.normal(i))
            .collect();
        Ok(MeshShape {
            mesh,
            bvh,
            edges,
            degenerate,
            normals,
        })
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
    let Some(q) = MeshQuery::new(shape, pose, mesh_pose, options) else {
        return;
    };
    // Built here rather than in `MeshQuery`: a polytope's lanes make it large, and
    // each move would copy them.
    let query = TriangleQuery::new(shape, &q.local);
    // A shape touches a few dozen triangles at most: a stack buffer spares the
    // allocation per query; a larger set takes the growable path.
    let mut stack = [0u32; STACK_CANDIDATES];
    let (mut len, mut lo, mut hi) = (0, u32::MAX, 0);
    mesh.bvh.for_each_candidate(&q.bounds, |i| {
        if let Some(slot) = stack.get_mut(len) {
            *slot = i;
        }
        len += 1;
        lo = lo.min(i);
        hi = hi.max(i);
    });
    if len > STACK_CANDIDATES {
        let mut candidates = Vec::new();
        mesh.bvh.candidates(&q.bounds, &mut candidates);
        q.triangles(&query, mesh, &candidates, options, part, out);
        return;
    }
    let candidates = &mut stack[..len];
    ascending(candidates, lo, hi);
    q.triangles(&query, mesh, candidates, options, part, out);
}

/// Sorts the distinct `candidates`, all within `lo..=hi`. They are a few dozen
/// triangles of one neighbourhood, so their indices mostly span a short range: marked
/// in a bit set over it and read back in order, a few steps per candidate instead of a
/// sort.
fn ascending(candidates: &mut [u32], lo: u32, hi: u32) {
    if candidates.is_empty() || hi - lo >= 256 {
        candidates.sort_unstable();
        return;
    }
    let mut bits = [0u64; 4];
    for &i in candidates.iter() {
        let d = i - lo;
        bits[(d >> 6) as usize & 3] |= 1 << (d & 63);
    }
    // As many bits as slots, the candidates being distinct.
    let mut slots = candidates.iter_mut();
    for (w, mut word) in (0u32..).zip(bits) {
        while word != 0 {
            let Some(slot) = slots.next() else {
                return;
            };
            *slot = lo + 64 * w + word.trailing_zeros();
            word &= word - 1;
        }
    }
}

/// The most candidate triangles [`shape_mesh`] keeps on the stack.
const STACK_CANDIDATES: usize = 64;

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
    candidates.clear();
    let Some(q) = MeshQuery::new(shape, pose, mesh_pose, options) else {
        return;
    };
    let query = TriangleQuery::new(shape, &q.local);
    mesh.bvh.candidates(&q.bounds, candidates);
    q.triangles(&query, mesh, candidates, options, part, out);
}

/// A shape's pose in a mesh's frame, with the box that finds its candidate triangles.
struct MeshQuery {
    local: Pose,
    bounds: Aabb,
    centre: Vec3,
    mesh_pose: Pose,
}

impl MeshQuery {
    fn new(
        shape: &Shape,
        pose: &Pose,
        mesh_pose: &Pose,
        options: &ContactOptions,
    ) -> Option<MeshQuery> {
        let local = mesh_pose.inverse().mul_pose(pose);
        let bounds = shape_aabb(shape, &local)?;
        Some(MeshQuery {
            local,
            bounds: inflated(bounds, options.margin()),
            centre: (bounds.min + bounds.max) * 0.5,
            mesh_pose: *mesh_pose,
        })
    }

    /// The contacts of the candidate triangles with the shape placed as `query`, in
    /// the order given.
    fn triangles(
        &self,
        query: &TriangleQuery,
        mesh: &MeshShape,
        candidates: &[u32],
        options: &ContactOptions,
        part: u32,
        out: &mut Vec<PartContact>,
    ) {
        for &i in candidates {
            self.triangle(query, mesh, i, options, part, out);
        }
    }

    /// The contact of triangle `i`, if any, appended to `out`.
    #[inline]
    fn triangle(
        &self,
        query: &TriangleQuery,
        mesh: &MeshShape,
        i: u32,
        options: &ContactOptions,
        part: u32,
        out: &mut Vec<PartContact>,
    ) {
        let i = i as usize;
        if mesh.degenerate[i] {
            return;
        }
        let tri = mesh.mesh.corners(i);
        let front = || mesh.normals[i];
        let neighbour = |k: usize| mesh.edges.of(i)[k];
        let c = triangle_contact(query, self.centre, &tri, front, neighbour, options);
        if let Some(m) = c {
            out.push(PartContact {
                part_a: part,
                part_b: i as u32,
                manifold: moved(m, &self.mesh_pose),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ascending;

    #[test]
    fn candidates_come_out_ascending_by_bit_set_or_sort() {
        // Spans under 256 take the bit set (its word edges included), wider ones the sort.
        let sets: [&[u32]; 6] = [
            &[70, 3, 255, 64, 63, 4, 128],
            &[1000, 3, 77, 2],
            &[259, 4, 3],
            &[42],
            &[],
            &[u32::MAX, 0, u32::MAX - 1],
        ];
        for set in sets {
            let mut got = set.to_vec();
            let (lo, hi) = (
                set.iter().copied().min().unwrap_or(u32::MAX),
                set.iter().copied().max().unwrap_or(0),
            );
            ascending(&mut got, lo, hi);
            let mut want = set.to_vec();
            want.sort_unstable();
            assert_eq!(got, want, "{set:?}");
        }
    }
}
