//! Exact-in-f64 geometry of a triangle against points, segments, volumes and other
//! triangles: the primitive tests behind the overlap, pair and distance queries.
//!
//! Corners arrive as f32 and are widened to f64, so every test is exact up to f64 rounding
//! (about 1e-16 relative), far below the f32 inputs' own spacing: a tie in f32 geometry is
//! decided the same way by the BVH and by brute force, and touching counts as overlapping.

use crate::space::{boxes_meet, triangle_box};
use glam::{DVec3, Vec3};
use impact_narrow::polytope::halfspaces_meet;
use impact_narrow::{Aabb, Capsule, Kdop, Obb, Sphere, Volume};

/// A flat convex set (triangle, or the segment or point a zero-area triangle is) as
/// half-spaces `n · x <= d` and its box, for the linear-programming overlap test.
#[derive(Clone, Copy, Debug)]
pub struct Flat {
    planes: [(DVec3, f64); 6],
    len: usize,
    lo: DVec3,
    hi: DVec3,
}

impl Flat {
    /// The triangle `(a, b, c)`.
    pub fn triangle(a: Vec3, b: Vec3, c: Vec3) -> Flat {
        let [a, b, c] = [a, b, c].map(|v| v.as_dvec3());
        let lo = a.min(b).min(c);
        let hi = a.max(b).max(c);
        let n = (b - a).cross(c - a);
        let mut planes = [(DVec3::ZERO, 0.0); 6];
        if n != DVec3::ZERO {
            let n = n.normalize();
            let edge = |p: DVec3, q: DVec3| {
                let m = (q - p).cross(n).normalize();
                (m, m.dot(p))
            };
            planes[..5].copy_from_slice(&[
                (n, n.dot(a)),
                (-n, -n.dot(a)),
                edge(a, b),
                edge(b, c),
                edge(c, a),
            ]);
            return Flat {
                planes,
                len: 5,
                lo,
                hi,
            };
        }
        // Collinear: the segment between the two corners farthest apart.
        let (p, q) = [(a, b), (b, c), (c, a)]
            .into_iter()
            .max_by(|x, y| {
                x.0.distance_squared(x.1)
                    .total_cmp(&y.0.distance_squared(y.1))
            })
            .unwrap_or((a, b));
        if p == q {
            return Flat {
                planes,
                len: 0,
                lo,
                hi,
            };
        }
        let d = (q - p).normalize();
        let u = d.any_orthonormal_vector();
        let w = d.cross(u);
        planes = [
            (u, u.dot(p)),
            (-u, -u.dot(p)),
            (w, w.dot(p)),
            (-w, -w.dot(p)),
            (d, d.dot(q)),
            (-d, -d.dot(p)),
        ];
        Flat {
            planes,
            len: 6,
            lo,
            hi,
        }
    }

    /// The half-spaces.
    pub fn planes(&self) -> &[(DVec3, f64)] {
        &self.planes[..self.len]
    }

    /// Whether this set meets the convex polytope `extra` (half-spaces) within the box
    /// `[lo, hi]` (the polytope's box).
    fn meets_polytope(&self, lo: DVec3, hi: DVec3, extra: &[(DVec3, f64)]) -> bool {
        let (lo, hi) = (self.lo.max(lo), self.hi.min(hi));
        if lo.cmpgt(hi).any() {
            return false;
        }
        let mut planes = [(DVec3::ZERO, 0.0); 6 + 26];
        let n = self.len + extra.len();
        planes[..self.len].copy_from_slice(self.planes());
        planes[self.len..n].copy_from_slice(extra);
        halfspaces_meet(lo, hi, &planes[..n])
    }

    /// Whether two flat sets share a point.
    pub fn meets(&self, other: &Flat) -> bool {
        self.meets_polytope(other.lo, other.hi, other.planes())
    }
}

/// The point of segment `p`–`q` closest to `x`.
fn closest_on_segment(x: DVec3, p: DVec3, q: DVec3) -> DVec3 {
    let d = q - p;
    let dd = d.length_squared();
    if dd == 0.0 {
        return p;
    }
    p + d * ((x - p).dot(d) / dd).clamp(0.0, 1.0)
}

/// Squared distance between segments `p1`–`q1` and `p2`–`q2` (Ericson, RTCD 5.1.9).
pub fn segment_segment_distance_squared(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let (s, t) = if a == 0.0 && e == 0.0 {
        (0.0, 0.0)
    } else if a == 0.0 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e == 0.0 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s).distance_squared(p2 + d2 * t)
}

/// The point of triangle `(a, b, c)` closest to `p` (Ericson, RTCD 5.1.5, by Voronoi
/// regions); for a zero-area triangle, the closest point of its edges.
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    if (b - a).cross(c - a) == DVec3::ZERO {
        return [
            closest_on_segment(p, a, b),
            closest_on_segment(p, b, c),
            closest_on_segment(p, c, a),
        ]
        .into_iter()
        .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
        .unwrap_or(a);
    }
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Squared distance from `p` to the triangle, in f64.
pub fn point_triangle_distance_squared(p: Vec3, tri: [Vec3; 3]) -> f64 {
    let [a, b, c] = tri.map(|v| v.as_dvec3());
    let p = p.as_dvec3();
    closest_point_on_triangle(p, a, b, c).distance_squared(p)
}

/// Squared distance between segment `p`–`q` and the triangle (f64).
fn segment_triangle_distance_squared(p: DVec3, q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    if n != DVec3::ZERO {
        // A segment through the triangle's interior is at distance 0; every other closest
        // pair involves an end point or an edge.
        let (dp, dq) = (n.dot(p - a), n.dot(q - a));
        let straddles = (dp <= 0.0 && dq >= 0.0) || (dp >= 0.0 && dq <= 0.0);
        if straddles && dp != dq {
            let x = p + (q - p) * (dp / (dp - dq));
            let inside = n.dot((b - a).cross(x - a)) >= 0.0
                && n.dot((c - b).cross(x - b)) >= 0.0
                && n.dot((a - c).cross(x - c)) >= 0.0;
            if inside {
                return 0.0;
            }
        }
    }
    let mut best = closest_point_on_triangle(p, a, b, c)
        .distance_squared(p)
        .min(closest_point_on_triangle(q, a, b, c).distance_squared(q));
    for (e0, e1) in [(a, b), (b, c), (c, a)] {
        best = best.min(segment_segment_distance_squared(p, q, e0, e1));
    }
    best
}

/// Squared distance between two triangles (0 when they meet), in f64.
pub fn triangle_distance_squared(s: [Vec3; 3], t: [Vec3; 3]) -> f64 {
    if Flat::triangle(s[0], s[1], s[2]).meets(&Flat::triangle(t[0], t[1], t[2])) {
        return 0.0;
    }
    let [a, b, c] = s.map(|v| v.as_dvec3());
    let [d, e, f] = t.map(|v| v.as_dvec3());
    let mut best = f64::INFINITY;
    for (p, q) in [(a, b), (b, c), (c, a)] {
        best = best.min(segment_triangle_distance_squared(p, q, d, e, f));
    }
    for (p, q) in [(d, e), (e, f), (f, d)] {
        best = best.min(segment_triangle_distance_squared(p, q, a, b, c));
    }
    best
}

/// Whether two triangles share a point (closed sets).
pub fn triangles_meet(s: [Vec3; 3], t: [Vec3; 3]) -> bool {
    // The boxes first, in f32: the half-space sets are built in f64 (normalised
    // normals), and many of the pairs two leaves hand over are apart. The comparison is the
    // one `meets` makes on the same boxes (f32 to f64 is exact), so it answers the same.
    if !boxes_meet(&triangle_box(&s), &triangle_box(&t)) {
        return false;
    }
    Flat::triangle(s[0], s[1], s[2]).meets(&Flat::triangle(t[0], t[1], t[2]))
}

/// The faces of a k-DOP as unit-normal half-spaces.
fn kdop_planes<const K: usize>(k: &Kdop<K>, out: &mut [(DVec3, f64); 26]) -> usize {
    let axes = Kdop::<K>::AXIS_COUNT;
    for i in 0..axes {
        let axis = Kdop::<K>::axis(i).as_dvec3();
        let len = axis.length();
        let n = axis / len;
        out[2 * i] = (n, k.max(i) as f64 / len);
        out[2 * i + 1] = (-n, -(k.min(i) as f64) / len);
    }
    2 * axes
}

fn aabb_box(b: &Aabb) -> (DVec3, DVec3) {
    (b.min.as_dvec3(), b.max.as_dvec3())
}

/// Whether the triangle `(a, b, c)` meets the solid volume (closed sets): linear
/// programming over the half-spaces for the boxes and k-DOPs (Seidel's algorithm in
/// narrow's polytope module, the triangle as five half-spaces), closest distance for the
/// sphere and the capsule.
pub fn triangle_meets_volume(tri: [Vec3; 3], volume: &Volume) -> bool {
    let flat = || Flat::triangle(tri[0], tri[1], tri[2]);
    let [a, b, c] = tri.map(|v| v.as_dvec3());
    let mut planes = [(DVec3::ZERO, 0.0); 26];
    match volume {
        Volume::Sphere(Sphere { center, radius }) => {
            let p = center.as_dvec3();
            let r = *radius as f64;
            closest_point_on_triangle(p, a, b, c).distance_squared(p) <= r * r
        }
        Volume::Capsule(Capsule { a: p, b: q, radius }) => {
            let r = *radius as f64;
            segment_triangle_distance_squared(p.as_dvec3(), q.as_dvec3(), a, b, c) <= r * r
        }
        Volume::Aabb(bx) => {
            let (lo, hi) = aabb_box(bx);
            flat().meets_polytope(lo, hi, &[])
        }
        Volume::Obb(o) => {
            let (lo, hi) = aabb_box(&o.aabb());
            let n = obb_planes(o, &mut planes);
            flat().meets_polytope(lo, hi, &planes[..n])
        }
        Volume::Kdop6(k) => kdop_meets(flat(), k, &mut planes),
        Volume::Kdop14(k) => kdop_meets(flat(), k, &mut planes),
        Volume::Kdop18(k) => kdop_meets(flat(), k, &mut planes),
        Volume::Kdop26(k) => kdop_meets(flat(), k, &mut planes),
    }
}

fn kdop_meets<const K: usize>(flat: Flat, k: &Kdop<K>, planes: &mut [(DVec3, f64); 26]) -> bool {
    let (lo, hi) = aabb_box(&k.aabb());
    let n = kdop_planes(k, planes);
    flat.meets_polytope(lo, hi, &planes[..n])
}

fn obb_planes(o: &Obb, out: &mut [(DVec3, f64); 26]) -> usize {
    let c = o.center.as_dvec3();
    for i in 0..3 {
        let axis = o.axes.col(i).as_dvec3().normalize();
        let h = o.half_extents[i] as f64;
        out[2 * i] = (axis, axis.dot(c) + h);
        out[2 * i + 1] = (-axis, -axis.dot(c) + h);
    }
    6
}
