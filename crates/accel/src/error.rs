//! Typed errors of mesh construction and loading.

use thiserror::Error;

/// Why a mesh could not be built or loaded.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshError {
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a coordinate that is not finite")]
    NonFiniteVertex {
        /// Index of the vertex.
        vertex: usize,
    },
    /// A triangle names a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {vertex}, but the mesh has {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The offending vertex index.
        vertex: u32,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// Zero-area triangles under [`Degenerate::Reject`](crate::Degenerate::Reject).
    #[error("{} zero-area triangle(s), the first is triangle {}", triangles.len(), triangles.first().copied().unwrap_or(0))]
    DegenerateTriangles {
        /// Indices of every zero-area triangle, ascending.
        triangles: Vec<u32>,
    },
    /// No triangle is left (none given, or all dropped as degenerate).
    #[error("the mesh has no triangles")]
    Empty,
    /// More vertices or triangles than 32-bit indices (with the BVH's leaf encoding) allow.
    #[error("{what} count {count} exceeds the limit {limit}")]
    TooLarge {
        /// `"vertex"` or `"triangle"`.
        what: &'static str,
        /// The count given.
        count: usize,
        /// The largest count supported.
        limit: usize,
    },
    /// The OBJ file could not be read or parsed.
    #[error("{path}: {message}")]
    Obj {
        /// The file.
        path: String,
        /// What went wrong, with the line where it is known.
        message: String,
    },
    /// A bounding volume could not be fitted (only non-finite input can cause it).
    #[error("fitting a bounding volume failed: {0}")]
    Fit(impact_narrow::ShapeError),
    /// A generator was given parameters that describe no mesh.
    #[error("invalid generator parameter: {0}")]
    InvalidParameter(&'static str),
}
