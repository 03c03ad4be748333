//! Convex polytopes built from half-spaces (the polytope of a k-DOP).

/// A convex polytope with vertices, faces and edges, built without heap allocation for
/// up to 26 planes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ConvexPolytope {}
