//! Face clipping (Sutherland–Hodgman) for the face contacts of the separating axis
//! test: the incident face is cut by the side planes of the reference face, and each
//! surviving vertex within the margin becomes a contact point, with the reference and
//! incident features that made it.
//!
//! Boxes have their own clipper: a quadrilateral against 4 axis-aligned planes in the
//! reference box's frame, with feature ids that follow each cut, and no allocation.
//! Polytopes clip any convex face against any convex face.

use super::feature::{box_edge, box_face, box_vertex, edge, face, vertex, with_side};
use crate::polytope::ConvexPolytope;
use glam::{Mat3, Vec3};
use smallvec::SmallVec;

/// A vertex of the polygon being clipped, with the features that made it.
#[derive(Clone, Copy)]
struct ClipVertex {
    p: Vec3,
    reference: u16,
    incident: u16,
    /// The edge from this vertex to the next: an incident-box edge code, or
    /// `SIDE | side` when it runs along a reference side plane already clipped.
    out: u16,
}

const SIDE: u16 = 0x8000;

/// At most 8 vertices: a quadrilateral clipped by 4 planes gains at most one per plane.
/// A plain array, as the clipping loop is the hot part of box–box.
struct Polygon {
    v: [ClipVertex; 8],
    len: usize,
}

impl Polygon {
    fn new() -> Polygon {
        let empty = ClipVertex {
            p: Vec3::ZERO,
            reference: 0,
            incident: 0,
            out: 0,
        };
        Polygon {
            v: [empty; 8],
            len: 0,
        }
    }

    #[inline]
    fn push(&mut self, v: ClipVertex) {
        // Cannot overflow (see above); the guard keeps a logic error from panicking.
        if self.len < 8 {
            self.v[self.len] = v;
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[ClipVertex] {
        &self.v[..self.len]
    }

    fn as_mut_slice(&mut self) -> &mut [ClipVertex] {
        &mut self.v[..self.len]
    }
}

/// Clips the incident box's face most opposed to the reference face `(k, positive)` of
/// the reference box `[-hr, hr]` and reports each clipped vertex within `margin` of the
/// reference face as `(point midway between the faces, distance, reference feature,
/// incident feature)`, in the reference frame. The incident box has centre `t`, axes
/// `ri` (columns) and half extents `hi`, all in the reference frame.
#[allow(clippy::too_many_arguments)]
pub(super) fn clip_box_faces(
    hr: Vec3,
    k: usize,
    positive: bool,
    t: Vec3,
    ri: Mat3,
    hi: Vec3,
    margin: f32,
    mut emit: impl FnMut(Vec3, f32, u16, u16),
) {
    let sigma = if positive { 1.0 } else { -1.0 };
    let cols = [ri.x_axis, ri.y_axis, ri.z_axis];
    // The incident face: the incident axis most (anti)parallel to the reference normal.
    let along = Vec3::new(cols[0][k], cols[1][k], cols[2][k]) * sigma;
    let mut j = 0;
    for c in 1..3 {
        if along[c].abs() > along[j].abs() {
            j = c;
        }
    }
    let inc_positive = along[j] < 0.0;
    let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
    let centre = t + cols[j] * if inc_positive { hi[j] } else { -hi[j] };
    let u = cols[j1] * hi[j1];
    let v = cols[j2] * hi[j2];
    let signs =
        |s1: bool, s2: bool| ((inc_positive as u8) << j) | ((s1 as u8) << j1) | ((s2 as u8) << j2);
    let ref_face = box_face(k, positive);
    let corners = [(true, true), (false, true), (false, false), (true, false)];
    let mut poly = Polygon::new();
    for (c, &(s1, s2)) in corners.iter().enumerate() {
        let (n1, _) = corners[(c + 1) % 4];
        // The edge to the next corner runs along the axis whose sign changes.
        let out = if s1 != n1 {
            box_edge(j1, signs(s1, s2))
        } else {
            box_edge(j2, signs(s1, s2))
        };
        let p = centre + if s1 { u } else { -u } + if s2 { v } else { -v };
        poly.push(ClipVertex {
            p,
            reference: ref_face,
            incident: box_vertex(signs(s1, s2)),
            out,
        });
    }
    let inc_face = box_face(j, inc_positive);
    // The side planes sit this far outside the reference face, so that an incident
    // corner a hair outside (equal faces, nearly aligned) is kept as itself rather than
    // cut into two copies whose ids change with every jitter.
    let slack = MERGE_FRACTION * hr.max_element().max(hi.max_element());
    let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
    let mut next = Polygon::new();
    for (side, (axis, plus)) in [(k1, true), (k1, false), (k2, true), (k2, false)]
        .into_iter()
        .enumerate()
    {
        let sg = if plus { 1.0 } else { -1.0 };
        let limit = hr[axis] + slack;
        let ref_signs = ((positive as u8) << k) | ((plus as u8) << axis);
        let side_edge = box_edge(3 - k - axis, ref_signs);
        let vertices = poly.as_slice();
        // Most side planes cut nothing: skip the copy.
        if vertices.iter().all(|v| sg * v.p[axis] <= limit) {
            continue;
        }
        next.len = 0;
        let mut prev = vertices[vertices.len() - 1];
        let mut dp = sg * prev.p[axis] - limit;
        for &nxt in vertices {
            // The edge prev → nxt; `cur` names its start as in the textbook loop.
            let cur = prev;
            let dc = dp;
            let dn = sg * nxt.p[axis] - limit;
            (prev, dp) = (nxt, dn);
            if dc <= 0.0 {
                next.push(cur);
            }
            if (dc <= 0.0) != (dn <= 0.0) {
                let p = cur.p + (nxt.p - cur.p) * (dc / (dc - dn));
                let (reference, incident) = if cur.out & SIDE != 0 {
                    // Two reference sides meet at a corner of the reference face.
                    let (other_axis, other_plus) = side_axis(cur.out & !SIDE, k1, k2);
                    (
                        box_vertex(with_side(ref_signs, other_axis, other_plus)),
                        inc_face,
                    )
                } else {
                    (side_edge, cur.out)
                };
                let out = if dc <= 0.0 {
                    SIDE | side as u16
                } else {
                    cur.out
                };
                next.push(ClipVertex {
                    p,
                    reference,
                    incident,
                    out,
                });
            }
        }
        std::mem::swap(&mut poly, &mut next);
        if poly.len == 0 {
            return;
        }
    }
    // Nearly aligned faces of equal size cut slivers off the incident face: a corner
    // and its clipped copy a hair apart. Keep one of each such group (the incident
    // vertex, whose id survives the jitter that creates and removes the copy).
    let merge = slack;
    let mut kept = Polygon::new();
    for v in poly.as_slice() {
        match kept
            .as_mut_slice()
            .iter_mut()
            .find(|u| (u.p - v.p).length_squared() <= merge * merge)
        {
            Some(u) if v.reference == ref_face && u.reference != ref_face => *u = *v,
            Some(_) => {}
            None => kept.push(*v),
        }
    }
    let n = Vec3::AXES[k] * sigma;
    for v in kept.as_slice() {
        let dist = sigma * v.p[k] - hr[k];
        if dist <= margin {
            emit(v.p - n * (0.5 * dist), dist, v.reference, v.incident);
        }
    }
}

/// Clipping slack, and (for boxes) the distance under which clipped vertices count as
/// one, as a fraction of the pair's size.
const MERGE_FRACTION: f32 = 1e-3;

/// The `(axis, plus)` of clipping side `side` (in the order the sides are clipped).
fn side_axis(side: u16, k1: usize, k2: usize) -> (usize, bool) {
    match side {
        0 => (k1, true),
        1 => (k1, false),
        2 => (k2, true),
        _ => (k2, false),
    }
}

/// Clips the face of `inc` most opposed to face `fi` of `reference` against that face's
/// side planes and reports the clipped vertices within `margin` of it as (point midway,
/// distance, reference feature, incident feature). The side planes sit
/// [`MERGE_FRACTION`] of `size` (the pair's largest half extent) outside the face, as
/// for boxes.
pub(super) fn clip_polytope_faces(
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
    let slack = MERGE_FRACTION * size;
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
