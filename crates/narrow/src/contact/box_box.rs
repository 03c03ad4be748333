//! Box–box: the 15-axis separating axis test picks the reference face or the edge pair
//! (faces preferred by [`FACE_PREFERENCE`]); a face contact clips the incident face
//! against the reference face's side planes (Sutherland–Hodgman) and keeps every vertex
//! within the margin, up to 8 (vertices within 1e-3 of the box size of each other count
//! once); an edge pair gives one point.

use super::feature::{box_edge, box_face, box_vertex, pair};
use super::Manifold;
use crate::distance::closest_points_segments;
use crate::Obb;
use glam::{Mat3, Vec3};
use smallvec::SmallVec;

/// An edge axis replaces the best face axis only if the face is deeper than this
/// factor times the edge depth (ODE's and Bullet's `fudge_factor` 1.05). Near a tie
/// the two axes trade places from rounding alone, and each swap changes the manifold
/// from 4 points to 1: resting stacks jitter without it.
pub const FACE_PREFERENCE: f32 = 1.05;

/// Cross products of edge directions shorter than this (the sine of the angle between
/// the edges) are skipped. The separation along a normalised cross axis carries a
/// rounding error of about `ε L / sin θ`, while skipping the axis costs at most about
/// `L sin θ`; the two meet at `sin θ = √ε ≈ 2.4e-4`.
pub(crate) const EDGE_AXIS_MIN_SIN: f32 = 2.5e-4;

/// Which axis of the separating axis test won.
#[derive(Clone, Copy)]
enum Axis {
    /// Face `k` of box a, outward sign.
    FaceA(usize, bool),
    /// Face `k` of box b; whether b lies ahead of a along `+b_k`.
    FaceB(usize, bool),
    /// Edge directions `a_i × b_j`.
    Edges(usize, usize),
}

/// Boxes `a` and `b` in world space.
pub(super) fn box_box(a: &Obb, b: &Obb, margin: f32) -> Option<Manifold> {
    let at = a.axes.transpose();
    // Everything in a's frame: b's axes as columns of `r`, b's centre `t`.
    let r = at * b.axes;
    let t = at * (b.center - a.center);
    let (ha, hb) = (a.half_extents, b.half_extents);
    let rows = r.transpose();
    let rm = [rows.x_axis, rows.y_axis, rows.z_axis];
    let abs = [rm[0].abs(), rm[1].abs(), rm[2].abs()];
    let cols = [r.x_axis, r.y_axis, r.z_axis];

    let mut face_sep = f32::NEG_INFINITY;
    let mut face_axis = Axis::FaceA(0, true);
    for i in 0..3 {
        let sep = t[i].abs() - ha[i] - hb.dot(abs[i]);
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face_axis) = (sep, Axis::FaceA(i, t[i] >= 0.0));
        }
    }
    for j in 0..3 {
        let tb = t.dot(cols[j]);
        let ra = ha.x * abs[0][j] + ha.y * abs[1][j] + ha.z * abs[2][j];
        let sep = tb.abs() - ra - hb[j];
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face_axis) = (sep, Axis::FaceB(j, tb >= 0.0));
        }
    }
    let mut edge_sep = f32::NEG_INFINITY;
    let mut edge_axis = (0, 0, Vec3::ZERO);
    for i in 0..3 {
        for (j, bj) in cols.iter().enumerate() {
            let l = Vec3::AXES[i].cross(*bj);
            let len = l.length();
            if len <= EDGE_AXIS_MIN_SIN {
                continue;
            }
            let l = l / len;
            let ra = ha.dot(l.abs());
            let rb = hb.dot((rows * l).abs());
            let tl = t.dot(l);
            let sep = tl.abs() - ra - rb;
            if !(sep <= margin) {
                return None;
            }
            if sep > edge_sep {
                edge_sep = sep;
                edge_axis = (i, j, if tl >= 0.0 { l } else { -l });
            }
        }
    }

    // For penetrations: the edge pair wins only if the best face is more than 1.05 times
    // as deep. The absolute term keeps exact ties (and touching, where both are ~0)
    // on the face.
    let size = ha.max_element().max(hb.max_element());
    let edge_wins = edge_sep > face_sep + (FACE_PREFERENCE - 1.0) * edge_sep.abs() + 1e-6 * size;
    let axis = if edge_wins {
        Axis::Edges(edge_axis.0, edge_axis.1)
    } else {
        face_axis
    };
    match axis {
        Axis::FaceA(k, positive) => {
            let n = if positive {
                Vec3::AXES[k]
            } else {
                -Vec3::AXES[k]
            };
            let mut m = Manifold::with_normal(a.axes * n);
            clip_faces(ha, k, positive, t, r, hb, margin, |p, dist, fr, fi| {
                m.push(a.center + a.axes * p, dist, pair(fr, fi));
            });
            m.non_empty()
        }
        Axis::FaceB(k, b_ahead) => {
            // b's reference face is the one facing a, against the a→b normal.
            let positive = !b_ahead;
            let rt = r.transpose();
            let outward = if positive {
                Vec3::AXES[k]
            } else {
                -Vec3::AXES[k]
            };
            let mut m = Manifold::with_normal(-(b.axes * outward));
            clip_faces(
                hb,
                k,
                positive,
                rt * -t,
                rt,
                ha,
                margin,
                |p, dist, fr, fi| {
                    m.push(b.center + b.axes * p, dist, pair(fi, fr));
                },
            );
            m.non_empty()
        }
        Axis::Edges(i, j) => {
            let n = edge_axis.2;
            // a's edge along i that supports n; b's edge along b_j that supports -n.
            let sa = [n.x >= 0.0, n.y >= 0.0, n.z >= 0.0];
            let mut ea = Vec3::select(glam::BVec3::from(sa), ha, -ha);
            ea[i] = -ha[i];
            let mut fa = ea;
            fa[i] = ha[i];
            let nb = rows * -n;
            let sb = [nb.x >= 0.0, nb.y >= 0.0, nb.z >= 0.0];
            let mut eb = Vec3::select(glam::BVec3::from(sb), hb, -hb);
            eb[j] = -hb[j];
            let mut fb = eb;
            fb[j] = hb[j];
            let (_, _, ca, cb) = closest_points_segments(ea, fa, t + r * eb, t + r * fb);
            let mut m = Manifold::with_normal(a.axes * n);
            m.push(
                a.center + a.axes * (0.5 * (ca + cb)),
                edge_sep,
                pair(box_edge(i, sa), box_edge(j, sb)),
            );
            Some(m)
        }
    }
}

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

/// Clips the incident box's face most opposed to the reference face `(k, positive)` of
/// the reference box `[-hr, hr]` and reports each clipped vertex within `margin` of the
/// reference face as `(point midway between the faces, distance, reference feature,
/// incident feature)`, in the reference frame. The incident box has centre `t`, axes
/// `ri` (columns) and half extents `hi`, all in the reference frame.
#[allow(clippy::too_many_arguments)]
fn clip_faces(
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
    let signs = |s1: bool, s2: bool| {
        let mut s = [false; 3];
        s[j] = inc_positive;
        s[j1] = s1;
        s[j2] = s2;
        s
    };
    let ref_face = box_face(k, positive);
    let corners = [(true, true), (false, true), (false, false), (true, false)];
    let mut poly: SmallVec<[ClipVertex; 8]> = SmallVec::new();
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
    let mut next: SmallVec<[ClipVertex; 8]> = SmallVec::new();
    for (side, (axis, plus)) in [(k1, true), (k1, false), (k2, true), (k2, false)]
        .into_iter()
        .enumerate()
    {
        let sg = if plus { 1.0 } else { -1.0 };
        let limit = hr[axis] + slack;
        let mut ref_signs = [false; 3];
        ref_signs[k] = positive;
        ref_signs[axis] = plus;
        let side_edge = box_edge(3 - k - axis, ref_signs);
        next.clear();
        for (idx, cur) in poly.iter().enumerate() {
            let nxt = poly[(idx + 1) % poly.len()];
            let dc = sg * cur.p[axis] - limit;
            let dn = sg * nxt.p[axis] - limit;
            if dc <= 0.0 {
                next.push(*cur);
            }
            if (dc <= 0.0) != (dn <= 0.0) {
                let p = cur.p + (nxt.p - cur.p) * (dc / (dc - dn));
                let (reference, incident) = if cur.out & SIDE != 0 {
                    // Two reference sides meet at a corner of the reference face.
                    let (other_axis, other_plus) = side_axis(cur.out & !SIDE, k1, k2);
                    let mut s = ref_signs;
                    s[other_axis] = other_plus;
                    (box_vertex(s), inc_face)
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
        if poly.is_empty() {
            return;
        }
    }
    // Nearly aligned faces of equal size cut slivers off the incident face: a corner
    // and its clipped copy a hair apart. Keep one of each such group (the incident
    // vertex, whose id survives the jitter that creates and removes the copy).
    let merge = slack;
    let mut kept: SmallVec<[ClipVertex; 8]> = SmallVec::new();
    for v in &poly {
        match kept
            .iter_mut()
            .find(|u| (u.p - v.p).length_squared() <= merge * merge)
        {
            Some(u) if v.reference == ref_face && u.reference != ref_face => *u = *v,
            Some(_) => {}
            None => kept.push(*v),
        }
    }
    let n = Vec3::AXES[k] * sigma;
    for v in &kept {
        let dist = sigma * v.p[k] - hr[k];
        if dist <= margin {
            emit(v.p - n * (0.5 * dist), dist, v.reference, v.incident);
        }
    }
}

/// Clipping slack, and the distance under which clipped vertices count as one, as a
/// fraction of the boxes' size.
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
