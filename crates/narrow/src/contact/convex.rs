//! Shared machinery of the convex-polytope pairs (a k-DOP's [`ConvexPolytope`], or a box
//! turned into one): the closest point to a point, and the polytope–polytope manifold.
//!
//! Method: SAT over the face normals of both polytopes and the cross products of their
//! edge directions (deduplicated: a k-DOP's edges run along few directions; see
//! [`super::sat`]), then the incident face clipped against the reference face's side
//! planes ([`super::clip`]), as for boxes. Chosen over GJK/EPA because SAT's depth and
//! normal are exact (EPA's stop at a tolerance, and parry's miss by up to 1e-3 rad on
//! boxes), it shares the box–box axis rule and feature ids, and k-DOP polytopes are
//! small (at most 26 faces).
//!
//! Cost: the polytope stores its distinct edge directions and its vertices as four-wide
//! columns at construction, so each candidate axis costs two projections of four
//! vertices per step and nothing is derived per query. Gauss-map pruning of edge pairs
//! (Gregorius, GDC 2013) was tried and measured slower here: with about 10–14 direction
//! classes of 3–4 edges each, the arc tests per class pair cost as much as the two
//! column projections they avoid, and add unpredictable branches.

use super::clip::clip_polytope_faces;
use super::feature::{edge, face, pair, vertex};
use super::sat::{edge_beats_face, face_reaches_overlap, polytope_axes, PolytopeFace};
use super::Manifold;
use crate::distance::{closest_point_on_segment, closest_points_segments};
use crate::polytope::{ConvexPolytope, NO_FACE};
use glam::Vec3;
use smallvec::SmallVec;

/// The point of `poly` closest to `p` outside it, with the feature it lies on; `None`
/// when `p` is inside (or the polytope is empty).
///
/// A visible face whose plane projection of `p` lands inside it holds the closest point
/// (the polytope lies below that plane). Otherwise it is on an edge or a vertex, and
/// only edges with a visible face count: the offset from an edge's closest point lies
/// in the edge's normal cone, so it has a positive height over one of its two faces.
pub(super) fn closest_point(poly: &ConvexPolytope, p: Vec3) -> Option<(Vec3, u16)> {
    let verts = poly.vertices();
    if verts.is_empty() || poly.planes().iter().all(|&(n, d)| n.dot(p) - d <= 0.0) {
        return None;
    }
    let mut visible: SmallVec<[bool; 32]> = SmallVec::new();
    for (fi, f) in poly.faces().enumerate() {
        let h = f.normal.dot(p) - f.offset;
        visible.push(h > 0.0);
        if h <= 0.0 {
            continue;
        }
        let q = p - f.normal * h;
        let ids = f.vertices;
        let inside = (0..ids.len()).all(|k| {
            let a = verts[ids[k] as usize];
            let b = verts[ids[(k + 1) % ids.len()] as usize];
            (b - a).cross(f.normal).dot(q - a) <= 0.0
        });
        if inside {
            return Some((q, face(fi as u16)));
        }
    }
    let seen = |f: u8| visible.get(f as usize).copied().unwrap_or(f == NO_FACE);
    let mut best = (f32::INFINITY, verts[0], vertex(0));
    for (ei, (&[i, j], &[f, g])) in poly.edges().iter().zip(poly.edge_faces()).enumerate() {
        if !seen(f) && !seen(g) {
            continue;
        }
        let q = closest_point_on_segment(p, verts[i as usize], verts[j as usize]);
        let d2 = (p - q).length_squared();
        if d2 < best.0 {
            best = (d2, q, edge(ei as u16));
        }
    }
    for (vi, &v) in verts.iter().enumerate() {
        let d2 = (p - v).length_squared();
        if d2 < best.0 {
            best = (d2, v, vertex(vi as u16));
        }
    }
    Some((best.1, best.2))
}

/// Polytope `a` against polytope `b`, both in world space; the raw clipped manifold is
/// reduced to at most 4 points (MuJoCo's convex colliders give up to 4).
pub(super) fn polytope_polytope(
    a: &ConvexPolytope,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<Manifold> {
    if a.vertices().is_empty() || b.vertices().is_empty() {
        return None;
    }
    let sat = polytope_axes(a, b, margin)?;
    let size = (a.aabb().half_extents().max_element()).max(b.aabb().half_extents().max_element());
    let m = if edge_beats_face(sat.face_sep, sat.edge_sep, size) {
        edge_manifold(a, b, sat.edge_normal, sat.edge_sep)
    } else {
        // A face kept by the preference may clip to nothing, or short of its overlap:
        // then the edge pair it beat is the contact.
        let m = face_manifold(a, b, sat.face, margin, size);
        if !face_reaches_overlap(&m, sat.face_sep, size) && sat.edge_sep > f32::NEG_INFINITY {
            edge_manifold(a, b, sat.edge_normal, sat.edge_sep)
        } else {
            m
        }
    };
    let mut m = m.non_empty()?;
    m.reduce_in_place();
    Some(m)
}

/// The clipped manifold of a face axis.
fn face_manifold(
    a: &ConvexPolytope,
    b: &ConvexPolytope,
    axis: PolytopeFace,
    margin: f32,
    size: f32,
) -> Manifold {
    let mut m = Manifold::default();
    match axis {
        PolytopeFace::A(i) => {
            m.normal = a.faces().nth(i).map_or(Vec3::X, |f| f.normal);
            clip_polytope_faces(a, i, b, margin, size, |p, d, fr, fi| {
                m.push(p, d, pair(fr, fi))
            });
        }
        PolytopeFace::B(j) => {
            m.normal = b.faces().nth(j).map_or(Vec3::X, |f| -f.normal);
            clip_polytope_faces(b, j, a, margin, size, |p, d, fr, fi| {
                m.push(p, d, pair(fi, fr))
            });
        }
    }
    m
}

/// The one-point manifold of an edge pair with a→b normal `n`.
fn edge_manifold(a: &ConvexPolytope, b: &ConvexPolytope, n: Vec3, sep: f32) -> Manifold {
    let (ea, ia) = support_edge(a, n);
    let (eb, ib) = support_edge(b, -n);
    let (_, _, ca, cb) = closest_points_segments(ea[0], ea[1], eb[0], eb[1]);
    let mut m = Manifold::with_normal(n);
    m.push(0.5 * (ca + cb), sep, pair(edge(ia), edge(ib)));
    m
}

/// The edge of `poly` furthest along `n` (by its midpoint), and its index.
fn support_edge(poly: &ConvexPolytope, n: Vec3) -> ([Vec3; 2], u16) {
    let verts = poly.vertices();
    let mut best = ([verts[0], verts[0]], 0u16, f32::NEG_INFINITY);
    for (k, &[i, j]) in poly.edges().iter().enumerate() {
        let (p, q) = (verts[i as usize], verts[j as usize]);
        // Midpoint, with a nudge towards edges perpendicular to n so that of two edges
        // sharing the support vertex the one lying across n wins.
        let along = (q - p).normalize_or_zero().dot(n).abs();
        let score = n.dot(p + q) * 0.5 - 1e-6 * along;
        if score > best.2 {
            best = ([p, q], k as u16, score);
        }
    }
    (best.0, best.1)
}
