//! Convex polytopes built from half-spaces (the polytope of a k-DOP).
