//! Shared machinery of the convex-polytope pairs (a k-DOP's [`ConvexPolytope`], or a box
//! turned into one): closest points to a point or a segment, and the separating axis
//! test between two polytopes with face clipping.
//!
//! Method: SAT over the face normals of both polytopes and the cross products of their
//! edge directions (deduplicated: a k-DOP's edges run along few directions), then the
//! incident face clipped against the reference face's side planes, as for boxes. Chosen
//! over GJK/EPA because SAT's depth and normal are exact (EPA's stop at a tolerance, and
//! parry's miss by up to 1e-3 rad on boxes), it reuses the box–box clipping and feature
//! ids, and k-DOP polytopes are small (at most 26 faces).
//!
//! Cost: the polytope stores its distinct edge directions and its vertices as four-wide
//! columns at construction, so each candidate axis costs two projections of four
//! vertices per step and nothing is derived per query. Gauss-map pruning of edge pairs
//! (Gregorius, GDC 2013) was tried and measured slower here: with about 10–14 direction
//! classes of 3–4 edges each, the arc tests per class pair cost as much as the two
//! column projections they avoid, and add unpredictable branches.

use super::box_box::{EDGE_AXIS_MIN_SIN, FACE_PREFERENCE};
use super::feature::{edge, face, pair, vertex};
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

/// The SAT winner between polytopes `a` and `b`.
enum Axis {
    FaceA(usize),
    FaceB(usize),
    Edges(Vec3),
}

/// Polytope `a` against polytope `b`, both in world space; the raw clipped manifold is
/// reduced to at most 4 points (MuJoCo's convex colliders give up to 4).
pub(super) fn polytope_polytope(
    a: &ConvexPolytope,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<Manifold> {
    let (va, vb) = (a.vertices(), b.vertices());
    if va.is_empty() || vb.is_empty() {
        return None;
    }
    let mut face_sep = f32::NEG_INFINITY;
    let mut face_axis = Axis::FaceA(0);
    for (i, f) in a.faces().enumerate() {
        let sep = b.min_projection(f.normal) - f.offset;
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face_axis) = (sep, Axis::FaceA(i));
        }
    }
    for (j, f) in b.faces().enumerate() {
        let sep = a.min_projection(f.normal) - f.offset;
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face_axis) = (sep, Axis::FaceB(j));
        }
    }
    let mut edge_sep = f32::NEG_INFINITY;
    let mut edge_n = Vec3::ZERO;
    for &da in a.edge_directions() {
        for &db in b.edge_directions() {
            let l = da.cross(db);
            let len = l.length();
            if len <= EDGE_AXIS_MIN_SIN {
                continue;
            }
            // The separation along the line, in whichever direction is shallower: a
            // centroid orients the axis reliably only for symmetric shapes. Projected
            // on the unnormalised cross product and scaled after, so the projections
            // need not wait for the square root and division.
            let ((la, ha), (lb, hb)) = (a.extent(l), b.extent(l));
            let inv = len.recip();
            let (up, down) = ((lb - ha) * inv, (la - hb) * inv);
            // Orientation only matters for a new best: no branch on it per axis.
            let sep = up.max(down);
            if !(sep <= margin) {
                return None;
            }
            if sep > edge_sep {
                let n = l * inv;
                (edge_sep, edge_n) = (sep, if up >= down { n } else { -n });
            }
        }
    }
    let size = (a.aabb().half_extents().max_element()).max(b.aabb().half_extents().max_element());
    let edge_wins = edge_sep > face_sep + (FACE_PREFERENCE - 1.0) * edge_sep.abs() + 1e-6 * size;
    let axis = if edge_wins {
        Axis::Edges(edge_n)
    } else {
        face_axis
    };
    let m = match axis {
        Axis::Edges(n) => edge_manifold(a, b, n, edge_sep),
        _ => {
            // A face kept by the preference may clip to nothing (the deepest vertex is
            // not over it): then the edge pair it beat is the contact.
            // Likewise when its deepest clipped point is shallower than the face's
            // overlap: had the face been the true minimum, the support feature would
            // lie over it and reach that depth.
            let m = face_manifold(a, b, &axis, margin, size);
            let reached = m.deepest().is_some_and(|d| d <= face_sep + 1e-5 * size);
            if !reached && edge_sep > f32::NEG_INFINITY {
                edge_manifold(a, b, edge_n, edge_sep)
            } else {
                m
            }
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
    axis: &Axis,
    margin: f32,
    size: f32,
) -> Manifold {
    let mut m = Manifold::default();
    match *axis {
        Axis::FaceA(i) => {
            m.normal = a.faces().nth(i).map_or(Vec3::X, |f| f.normal);
            clip_polytope_faces(a, i, b, margin, size, |p, d, fr, fi| {
                m.push(p, d, pair(fr, fi))
            });
        }
        Axis::FaceB(j) => {
            m.normal = b.faces().nth(j).map_or(Vec3::X, |f| -f.normal);
            clip_polytope_faces(b, j, a, margin, size, |p, d, fr, fi| {
                m.push(p, d, pair(fi, fr))
            });
        }
        Axis::Edges(_) => {}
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

/// Clips the face of `inc` most opposed to face `fi` of `reference` against that face's
/// side planes and reports the clipped vertices within `margin` of it as (point midway,
/// distance, reference feature, incident feature).
fn clip_polytope_faces(
    reference: &ConvexPolytope,
    fi: usize,
    inc: &ConvexPolytope,
    margin: f32,
    size: f32,
    mut emit: impl FnMut(Vec3, f32, u16, u16),
) {
    let Some(rf) = reference.faces().nth(fi) else {
        return;
    };
    let n = rf.normal;
    let (rv, iv) = (reference.vertices(), inc.vertices());
    // The incident face: the most opposed face among those holding the incident
    // polytope's deepest vertex. (The most opposed face overall need not hold it: a
    // vertex's normal cone can be long and thin, unlike a box's.)
    let deepest = (0..iv.len())
        .min_by(|&x, &y| iv[x].dot(n).total_cmp(&iv[y].dot(n)))
        .unwrap_or(0) as u8;
    let (mut best, mut inc_face) = (f32::INFINITY, None);
    for f in inc.faces().filter(|f| f.vertices.contains(&deepest)) {
        let d = f.normal.dot(n);
        if d < best {
            (best, inc_face) = (d, Some(f));
        }
    }
    // Points with (position, reference feature, incident feature, incident edge out).
    let mut poly: SmallVec<[(Vec3, u16, u16, u16); 16]> = match inc_face {
        Some(f) => f
            .vertices
            .iter()
            .map(|&v| {
                (
                    iv[v as usize],
                    face(fi as u16),
                    vertex(v as u16),
                    edge(v as u16),
                )
            })
            .collect(),
        None => {
            // A flat incident polytope without faces (a segment or a point).
            iv.iter()
                .enumerate()
                .map(|(v, &p)| (p, face(fi as u16), vertex(v as u16), edge(v as u16)))
                .collect()
        }
    };
    let slack = 1e-3 * size;
    let ids = rf.vertices;
    for k in 0..ids.len() {
        let (p0, p1) = (rv[ids[k] as usize], rv[ids[(k + 1) % ids.len()] as usize]);
        let side = (p1 - p0).cross(n).normalize_or_zero();
        let limit = side.dot(p0) + slack;
        if poly.iter().all(|v| side.dot(v.0) <= limit) {
            continue;
        }
        let mut next: SmallVec<[(Vec3, u16, u16, u16); 16]> = SmallVec::new();
        let count = poly.len();
        for c in 0..count {
            let cur = poly[c];
            let nxt = poly[(c + 1) % count];
            let (dc, dn) = (side.dot(cur.0) - limit, side.dot(nxt.0) - limit);
            if dc <= 0.0 {
                next.push(cur);
            }
            if (dc <= 0.0) != (dn <= 0.0) && count > 1 {
                let p = cur.0 + (nxt.0 - cur.0) * (dc / (dc - dn));
                next.push((p, edge(ids[k] as u16), cur.3, cur.3));
            }
        }
        poly = next;
        if poly.is_empty() {
            return;
        }
    }
    for v in &poly {
        let dist = n.dot(v.0) - rf.offset;
        if dist <= margin {
            emit(v.0 - n * (0.5 * dist), dist, v.1, v.2);
        }
    }
}
