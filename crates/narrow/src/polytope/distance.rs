//! Exact distances from a point and from a segment to a [`ConvexPolytope`].
//!
//! The closest point of a convex polytope lies in the relative interior of a face, an
//! edge or at a vertex, so the minimum over (visible faces whose projection lands inside
//! them, all edges, all vertices) is exact with no iteration. For a segment the minimum
//! distance between two convex polytopes is reached by a vertex–feature or an
//! edge–edge pair: the segment's end points against the polytope, and the segment
//! against every edge (and vertex, which covers polytopes without edges).

use super::ConvexPolytope;
use crate::distance::{closest_point_on_segment, segment_segment_distance_squared};
use glam::Vec3;

impl ConvexPolytope {
    /// Squared distance from `p` to the polytope: 0 inside, `f32::INFINITY` when empty.
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Aabb};
    /// use glam::Vec3;
    /// let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
    /// assert_eq!(cube.distance_squared_to_point(Vec3::new(0.5, 0.5, 3.0)), 4.0);
    /// assert_eq!(cube.distance_squared_to_point(Vec3::new(2.0, 2.0, 0.5)), 2.0);
    /// ```
    pub fn distance_squared_to_point(&self, p: Vec3) -> f32 {
        if self.is_empty() {
            return f32::INFINITY;
        }
        if self.contains(p) {
            return 0.0;
        }
        let mut best = f32::INFINITY;
        for f in self.faces() {
            let h = f.normal.dot(p) - f.offset;
            if h <= 0.0 {
                continue;
            }
            let q = p - f.normal * h;
            let ids = f.vertices;
            let inside = (0..ids.len()).all(|k| {
                let a = self.vertices[ids[k] as usize];
                let b = self.vertices[ids[(k + 1) % ids.len()] as usize];
                (b - a).cross(q - a).dot(f.normal) >= 0.0
            });
            if inside {
                // The projection onto a visible face inside that face is the closest point.
                return h * h;
            }
        }
        for &[a, b] in self.edges() {
            let c =
                closest_point_on_segment(p, self.vertices[a as usize], self.vertices[b as usize]);
            best = best.min((p - c).length_squared());
        }
        for &v in self.vertices() {
            best = best.min((p - v).length_squared());
        }
        best
    }

    /// Squared distance from the segment `a–b` to the polytope: 0 when they meet,
    /// `f32::INFINITY` when the polytope is empty.
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Aabb};
    /// use glam::Vec3;
    /// let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
    /// // A segment crossing over the top edge x = 1, z = 1 at height 1 above it.
    /// let d2 = cube.distance_squared_to_segment(Vec3::new(2.0, 0.5, 1.0), Vec3::new(1.0, 0.5, 2.0));
    /// assert!((d2 - 0.5).abs() < 1e-6);
    /// ```
    pub fn distance_squared_to_segment(&self, a: Vec3, b: Vec3) -> f32 {
        if self.is_empty() {
            return f32::INFINITY;
        }
        if self.segment_meets(a, b) {
            return 0.0;
        }
        let mut best = self
            .distance_squared_to_point(a)
            .min(self.distance_squared_to_point(b));
        for &[u, w] in self.edges() {
            let d = segment_segment_distance_squared(
                a,
                b,
                self.vertices[u as usize],
                self.vertices[w as usize],
            );
            best = best.min(d);
        }
        for &v in self.vertices() {
            best = best.min((closest_point_on_segment(v, a, b) - v).length_squared());
        }
        best
    }

    /// Whether the segment `a–b` meets the polytope (parametric clipping against every
    /// supporting plane, relaxed by the polytope's tolerance).
    pub fn segment_meets(&self, a: Vec3, b: Vec3) -> bool {
        if self.is_empty() {
            return false;
        }
        let d = b - a;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for &(n, off) in &self.planes {
            let num = off + self.tolerance - n.dot(a);
            let den = n.dot(d);
            if den == 0.0 {
                if num < 0.0 {
                    return false;
                }
            } else if den > 0.0 {
                t1 = t1.min(num / den);
            } else {
                t0 = t0.max(num / den);
            }
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}
