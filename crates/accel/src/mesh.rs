//! The validated indexed triangle mesh.

use crate::error::MeshError;
use glam::{DVec3, Vec3};
use impact_narrow::{Aabb, Pose};

/// What [`TriMesh::new`] does with zero-area triangles. Every choice records their
/// indices in [`TriMesh::degenerate`]; none drops them silently.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degenerate {
    /// Keep them (indices stay those of the input; rays never hit them, overlap queries
    /// treat them as the segment or point they are).
    Keep,
    /// Remove them (the remaining triangles keep their relative order).
    Drop,
    /// Fail with [`MeshError::DegenerateTriangles`].
    Reject,
}

/// The largest triangle count: leaves pack a triangle offset in 32 bits.
pub const MAX_TRIANGLES: usize = (u32::MAX >> 1) as usize;

/// Indexed triangles over `f32` vertices, validated: finite vertices, indices in range,
/// zero-area triangles found and handled by an explicit [`Degenerate`] policy.
///
/// ```
/// use impact_accel::{Degenerate, TriMesh};
/// use glam::Vec3;
/// let v = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
/// let mesh = TriMesh::new(v.clone(), vec![[0, 1, 2], [0, 1, 3]], Degenerate::Keep).unwrap();
/// assert_eq!(mesh.degenerate(), &[1]); // collinear
/// let dropped = TriMesh::new(v.clone(), vec![[0, 1, 2], [0, 1, 3]], Degenerate::Drop).unwrap();
/// assert_eq!(dropped.triangles().len(), 1);
/// assert!(TriMesh::new(v, vec![[0, 1, 9]], Degenerate::Keep).is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    degenerate: Vec<u32>,
}

/// Whether the triangle has exactly zero area. The cross product is evaluated in f64,
/// where the differences of f32 coordinates and their pairwise products are exact, so
/// only the final subtraction rounds and a zero result means collinear corners.
pub fn is_degenerate(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    (b - a).cross(c - a) == DVec3::ZERO
}

impl TriMesh {
    /// A validated mesh. Errors: [`MeshError::NonFiniteVertex`],
    /// [`MeshError::IndexOutOfRange`], [`MeshError::DegenerateTriangles`] (under
    /// [`Degenerate::Reject`]), [`MeshError::Empty`], [`MeshError::TooLarge`].
    pub fn new(
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        policy: Degenerate,
    ) -> Result<TriMesh, MeshError> {
        if vertices.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge {
                what: "vertex",
                count: vertices.len(),
                limit: u32::MAX as usize,
            });
        }
        if triangles.len() > MAX_TRIANGLES {
            return Err(MeshError::TooLarge {
                what: "triangle",
                count: triangles.len(),
                limit: MAX_TRIANGLES,
            });
        }
        if let Some(vertex) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteVertex { vertex });
        }
        let mut degenerate = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&k| k as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    triangle: i,
                    vertex,
                    vertex_count: vertices.len(),
                });
            }
            let [a, b, c] = t.map(|k| vertices[k as usize]);
            if is_degenerate(a, b, c) {
                degenerate.push(i as u32);
            }
        }
        let triangles = match policy {
            Degenerate::Reject if !degenerate.is_empty() => {
                return Err(MeshError::DegenerateTriangles {
                    triangles: degenerate,
                })
            }
            Degenerate::Drop if !degenerate.is_empty() => {
                let mut next = degenerate.iter().peekable();
                triangles
                    .into_iter()
                    .enumerate()
                    .filter(|&(i, _)| {
                        if next.peek() == Some(&&(i as u32)) {
                            next.next();
                            false
                        } else {
                            true
                        }
                    })
                    .map(|(_, t)| t)
                    .collect()
            }
            _ => triangles,
        };
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        Ok(TriMesh {
            vertices,
            triangles,
            degenerate,
        })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// The triangles, as vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The zero-area triangles found at construction, ascending: indices into
    /// [`triangles`](Self::triangles) under [`Degenerate::Keep`], indices into the input
    /// (now removed) under [`Degenerate::Drop`].
    pub fn degenerate(&self) -> &[u32] {
        &self.degenerate
    }

    /// The corners of triangle `i`.
    #[inline]
    pub fn corners(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|k| self.vertices[k as usize])
    }

    /// The unit geometric normal of triangle `i`, `(b − a) × (c − a)` normalised (zero for
    /// a zero-area triangle).
    pub fn normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.corners(i);
        triangle_normal(a, b, c)
    }

    /// The box of all vertices.
    pub fn aabb(&self) -> Aabb {
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for &v in &self.vertices {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        Aabb { min: lo, max: hi }
    }

    /// A length for tolerances: the box diagonal plus the largest coordinate magnitude,
    /// so it bounds the rounding of any f32 expression over the mesh.
    pub fn scale(&self) -> f32 {
        let b = self.aabb();
        (b.max - b.min).length() + b.min.abs().max(b.max.abs()).max_element()
    }

    /// Moves the vertices (same count, finite) for deformable meshes; triangles and the
    /// degenerate list are kept (a BVH over the mesh is then [refit](crate::Bvh::refit)).
    pub fn set_vertices(&mut self, vertices: &[Vec3]) -> Result<(), MeshError> {
        if vertices.len() != self.vertices.len() {
            return Err(MeshError::InvalidParameter(
                "set_vertices needs as many vertices as the mesh has",
            ));
        }
        if let Some(vertex) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteVertex { vertex });
        }
        self.vertices.copy_from_slice(vertices);
        Ok(())
    }

    /// A copy with every vertex mapped through `pose` and scaled by `scale` about the
    /// origin first (for tests at other scales and poses).
    pub fn transformed(&self, scale: f32, pose: &Pose) -> Result<TriMesh, MeshError> {
        let vertices = self
            .vertices
            .iter()
            .map(|&v| pose.transform_point(v * scale))
            .collect();
        TriMesh::new(vertices, self.triangles.clone(), Degenerate::Keep)
    }

    /// Appends another mesh's triangles after this one's.
    pub fn merged(&self, other: &TriMesh) -> Result<TriMesh, MeshError> {
        let base = self.vertices.len() as u32;
        let mut vertices = self.vertices.clone();
        vertices.extend_from_slice(&other.vertices);
        let mut triangles = self.triangles.clone();
        triangles.extend(other.triangles.iter().map(|t| t.map(|k| k + base)));
        TriMesh::new(vertices, triangles, Degenerate::Keep)
    }

    /// Whether the mesh is closed and consistently oriented: every edge is shared by
    /// exactly two triangles that traverse it in opposite directions (edges are vertex
    /// index pairs; coincident but distinct vertices are not welded).
    pub fn is_watertight(&self) -> bool {
        // Directed edges sorted: each must appear once, and its reverse once.
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a == b {
                    return false;
                }
                edges.push((a, b));
            }
        }
        edges.sort_unstable();
        if edges.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
        edges
            .iter()
            .all(|&(a, b)| edges.binary_search(&(b, a)).is_ok())
    }
}

/// `(b − a) × (c − a)` normalised, zero when the triangle has no area.
#[inline]
pub fn triangle_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}
