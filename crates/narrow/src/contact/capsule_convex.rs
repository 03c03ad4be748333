//! Capsule–convex polytope: exact closest points when the segment misses the polytope
//! (an end point against the polytope, or the segment against an edge), the separating
//! axis test (face normals, segment × edge directions) when it enters it; two points
//! when the capsule lies along a face or an edge.

use super::convex::closest_point;
use super::feature::{capsule_at, edge, face, pair, vertex};
use super::sat::EDGE_AXIS_MIN_SIN;
use super::{Manifold, PARALLEL_SIN};
use crate::distance::closest_points_segments;
use crate::polytope::ConvexPolytope;
use crate::Capsule;
use glam::Vec3;
use smallvec::SmallVec;

/// Capsule `a` and polytope `b` in world space.
pub(super) fn capsule_convex(a: &Capsule, b: &ConvexPolytope, margin: f32) -> Option<Manifold> {
    let verts = b.vertices();
    if verts.is_empty() {
        return None;
    }
    let (p, q, r) = (a.a, a.b, a.radius);
    let d = q - p;
    // `n` points out of the polytope towards the capsule.
    let (n, distance, s, poly_feature) = if !b.segment_meets(p, q) {
        let mut best = (f32::INFINITY, Vec3::X, 0.0f32, 0u16);
        for (s, end) in [(0.0, p), (1.0, q)] {
            if let Some((c, f)) = closest_point(b, end) {
                let d2 = (end - c).length_squared();
                if d2 < best.0 {
                    best = (d2, (end - c), s, f);
                }
            }
        }
        // Heights of the two ends over each face. An edge can hold the closest point
        // only if the segment rises above one of its faces (the offset lies in the
        // edge's normal cone), and no closer than the larger of the two faces' lowest
        // heights along the segment.
        let heights: SmallVec<[(f32, f32); 32]> = b
            .faces()
            .map(|f| {
                let (hp, hq) = (f.normal.dot(p) - f.offset, f.normal.dot(q) - f.offset);
                (hp.max(hq), hp.min(hq))
            })
            .collect();
        let over = |f: u8| {
            heights
                .get(f as usize)
                .copied()
                .unwrap_or((f32::INFINITY, f32::NEG_INFINITY))
        };
        for (k, (&[i, j], &[f, g])) in b.edges().iter().zip(b.edge_faces()).enumerate() {
            let ((top_f, low_f), (top_g, low_g)) = (over(f), over(g));
            let bound = low_f.max(low_g);
            if (top_f <= 0.0 && top_g <= 0.0) || (bound > 0.0 && bound * bound >= best.0) {
                continue;
            }
            let (s, _, x, y) = closest_points_segments(p, q, verts[i as usize], verts[j as usize]);
            let d2 = (x - y).length_squared();
            if d2 < best.0 {
                best = (d2, x - y, s, edge(k as u16));
            }
        }
        let len = best.0.sqrt();
        let n = best.1 / len;
        if !n.is_finite() {
            return None;
        }
        (n, len - r, best.2, best.3)
    } else {
        let mut best = (Vec3::X, f32::INFINITY, 0u16);
        let consider = |best: &mut (Vec3, f32, u16), u: Vec3, feature: u16| {
            let (lo, hi) = b.extent(u);
            let (sp, sq) = (p.dot(u), q.dot(u));
            // Pushing the capsule out along +u or -u.
            let up = hi - sp.min(sq);
            let down = sp.max(sq) - lo;
            let (n, depth) = if up <= down { (u, up) } else { (-u, down) };
            if depth < best.1 {
                *best = (n, depth, feature);
            }
        };
        for (i, f) in b.faces().enumerate() {
            consider(&mut best, f.normal, face(i as u16));
        }
        let len = d.length();
        for &e in b.edge_directions() {
            let c = d.cross(e);
            let cl = c.length();
            if cl > EDGE_AXIS_MIN_SIN * len {
                consider(&mut best, c / cl, edge(0));
            }
        }
        if !best.1.is_finite() {
            // No face and no edge (a point or a sliver: a k-DOP of zero size) gave an
            // axis; push out across the segment instead of leaving an infinite depth.
            let (u, v) = if len > 0.0 {
                (d / len).any_orthonormal_pair()
            } else {
                (Vec3::X, Vec3::Y)
            };
            consider(&mut best, u, vertex(0));
            consider(&mut best, v, vertex(0));
        }
        let (n, depth, feature) = best;
        let s = if d.dot(n) >= 0.0 { 0.0 } else { 1.0 };
        (n, -(depth + r), s, feature)
    };
    if !(distance <= margin) {
        return None;
    }
    let normal = -n;
    let mut m = Manifold::with_normal(normal);
    let point = |x: Vec3, dist: f32| x - n * (r + 0.5 * dist);
    m.push(
        point(p + d * s, distance),
        distance,
        pair(capsule_at(s), poly_feature),
    );

    // Lying along a face or an edge: the part of the segment over it, depths along n.
    let len = d.length();
    // Not only when parallel: a capsule tilted a few degrees with both ends in the face
    // needs both to stand on, or it pivots on the deeper end and the other sinks in.
    if !(len > 0.0) {
        return Some(m);
    }
    let support = b.extent(n).1;
    let mut span: Option<(f32, f32, u16, Support)> = None;
    for (i, f) in b.faces().enumerate() {
        if f.normal.dot(n) < 1.0 - 0.5 * PARALLEL_SIN * PARALLEL_SIN {
            continue;
        }
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        let ids = f.vertices;
        for k in 0..ids.len() {
            let (a0, a1) = (
                verts[ids[k] as usize],
                verts[ids[(k + 1) % ids.len()] as usize],
            );
            let side = (a1 - a0).cross(f.normal);
            let (num, den) = (side.dot(a0) - side.dot(p), side.dot(d));
            if den > 0.0 {
                hi = hi.min(num / den);
            } else if den < 0.0 {
                lo = lo.max(num / den);
            } else if num < 0.0 {
                hi = -1.0;
            }
        }
        span = Some((lo, hi, face(i as u16), Support::Face(f.normal, f.offset)));
        break;
    }
    if span.is_none() {
        for (k, &[i, j]) in b.edges().iter().enumerate() {
            let (e0, e1) = (verts[i as usize], verts[j as usize]);
            let e = e1 - e0;
            let on_top = (n.dot(e0) - support).abs() <= 1e-5 * (len + e.length())
                && (n.dot(e1) - support).abs() <= 1e-5 * (len + e.length());
            if on_top && e.cross(d).length() <= PARALLEL_SIN * e.length() * len {
                let (t0, t1) = ((e0 - p).dot(d) / (len * len), (e1 - p).dot(d) / (len * len));
                span = Some((
                    t0.min(t1).max(0.0),
                    t0.max(t1).min(1.0),
                    edge(k as u16),
                    Support::Edge(e0, e),
                ));
                break;
            }
        }
    }
    let Some((lo, hi, feature, under)) = span else {
        return Some(m);
    };
    if !(hi - lo > PARALLEL_SIN) {
        return Some(m);
    }
    let mut two = Manifold::with_normal(normal);
    for (end, t) in [lo, hi].into_iter().enumerate() {
        let x = p + d * t;
        // The exact distance to the feature the span lies over, not the height along
        // `n`: `n` may lean by up to PARALLEL_SIN from the face normal, and over a long
        // span that lean alone would put a point deeper than the capsule really is.
        let dist = match under {
            Support::Face(normal, offset) => normal.dot(x) - offset,
            Support::Edge(e0, e) => (x - e0).cross(e).length() / e.length(),
        } - r;
        // A span end inside the segment is cut by the feature's boundary: edge 0 or 1
        // of the capsule names the first or second cut.
        let capsule_part = if t > 0.0 && t < 1.0 {
            edge(end as u16)
        } else {
            capsule_at(t)
        };
        if dist <= margin {
            two.push(point(x, dist), dist, pair(capsule_part, feature));
        }
    }
    let tolerance = 1e-5 * (len + r + b.aabb().half_extents().max_element());
    if two.points.len() == 2 && two.deepest().unwrap_or(f32::INFINITY) <= distance + tolerance {
        m = two;
    }
    Some(m)
}

/// What a two-point span lies over: a face plane `(normal, offset)` or an edge line
/// (a point on it and its direction).
#[derive(Clone, Copy)]
enum Support {
    Face(Vec3, f32),
    Edge(Vec3, Vec3),
}
