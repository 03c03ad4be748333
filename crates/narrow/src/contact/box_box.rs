//! Box–box: the 15-axis separating axis test picks the reference face or the edge pair
//! (faces preferred by [`FACE_PREFERENCE`](super::FACE_PREFERENCE)); a face contact clips the incident face
//! against the reference face's side planes (Sutherland–Hodgman) and keeps every vertex
//! within the margin, up to 8 (vertices within 1e-3 of the box size of each other count
//! once); an edge pair gives one point.

use super::clip::clip_box_faces;
use super::feature::{box_edge, pair};
use super::sat::{box_axes, edge_beats_face, face_reaches_overlap, BoxAxes, BoxFace};
use super::Manifold;
use crate::distance::closest_points_segments;
use crate::Obb;
use glam::{Mat3, Vec3};

/// An edge pair whose axis lies within this angle (sine; about 1.7°) of a face normal
/// of either box is two edges lying in nearly parallel faces, as in every stacked pair
/// twisted about the stacking axis. Such a pair does not replace a face that won by the
/// preference even when the face's clipped points fall short of its depth (tilt leaves
/// the deepest vertex just outside the reference face): the clipped face is the
/// manifold MuJoCo reports, where the edge pair would give one point to rock on.
const NEAR_FACE_EDGE_SIN: f32 = 0.03;

/// Whether the edge pair's axis `a_i × b_j` lies within `sin_max` of a face normal of
/// a or b; `cols` are b's axes and `rows` their transpose, in a's frame.
fn edge_along_face(
    (i, j, _): (usize, usize, bool),
    cols: &[Vec3; 3],
    rows: &Mat3,
    sin_max: f32,
) -> bool {
    let l = Vec3::AXES[i].cross(cols[j]).normalize();
    // sin² to the nearest axis = the other two components squared: no cancellation.
    let off = |v: Vec3| {
        let v2 = v * v;
        v2.element_sum() - v2.max_element()
    };
    off(l).min(off(*rows * l)) <= sin_max * sin_max
}

/// Which axis the manifold is built on.
#[derive(Clone, Copy)]
enum Axis {
    /// The best face axis.
    Face(BoxFace),
    /// The best edge pair.
    Edges,
}

/// Boxes `a` and `b` in world space.
pub(super) fn box_box(a: &Obb, b: &Obb, margin: f32) -> Option<Manifold> {
    let sat = box_axes(a, b, margin)?;
    let (ha, hb) = (a.half_extents, b.half_extents);
    let size = ha.max_element().max(hb.max_element());
    let axis = if edge_beats_face(sat.face_sep, sat.edge_sep, size) {
        Axis::Edges
    } else {
        Axis::Face(sat.face)
    };
    let m = face_or_edge(a, b, &sat, axis, margin)?;
    if matches!(axis, Axis::Edges) || sat.edge_sep <= sat.face_sep {
        return Some(m);
    }
    let rows = sat.r.transpose();
    let cols = [sat.r.x_axis, sat.r.y_axis, sat.r.z_axis];
    if edge_along_face(sat.edge, &cols, &rows, NEAR_FACE_EDGE_SIN) {
        return Some(m);
    }
    // A face kept by the preference over a shallower edge pair is a contact face only
    // if its clipped points reach its overlap; otherwise the edge pair it beat is the
    // contact, unless that pair lies in the faces (see NEAR_FACE_EDGE_SIN).
    if face_reaches_overlap(&m, sat.face_sep, size) {
        Some(m)
    } else {
        face_or_edge(a, b, &sat, Axis::Edges, margin)
    }
}

/// The manifold of the chosen axis: clipped faces or one edge–edge point.
fn face_or_edge(a: &Obb, b: &Obb, sat: &BoxAxes, axis: Axis, margin: f32) -> Option<Manifold> {
    let (ha, hb) = (a.half_extents, b.half_extents);
    let (r, t) = (sat.r, sat.t);
    let rows = r.transpose();
    let cols = [r.x_axis, r.y_axis, r.z_axis];
    match axis {
        Axis::Face(BoxFace::A(k, positive)) => {
            let n = if positive {
                Vec3::AXES[k]
            } else {
                -Vec3::AXES[k]
            };
            let mut m = Manifold::with_normal(a.axes * n);
            clip_box_faces(ha, k, positive, t, r, hb, margin, |p, dist, fr, fi| {
                m.push(a.center + a.axes * p, dist, pair(fr, fi));
            });
            m.non_empty()
        }
        Axis::Face(BoxFace::B(k, b_ahead)) => {
            // b's reference face is the one facing a, against the a→b normal.
            let positive = !b_ahead;
            let rt = r.transpose();
            let outward = if positive {
                Vec3::AXES[k]
            } else {
                -Vec3::AXES[k]
            };
            let mut m = Manifold::with_normal(-(b.axes * outward));
            clip_box_faces(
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
        Axis::Edges => {
            let (i, j, ahead) = sat.edge;
            let l = Vec3::AXES[i].cross(cols[j]).normalize();
            let n = if ahead { l } else { -l };
            // a's edge along i that supports n; b's edge along b_j that supports -n.
            let sa = n.cmpge(Vec3::ZERO);
            let mut ea = Vec3::select(sa, ha, -ha);
            ea[i] = -ha[i];
            let mut fa = ea;
            fa[i] = ha[i];
            let nb = rows * -n;
            let sb = nb.cmpge(Vec3::ZERO);
            let mut eb = Vec3::select(sb, hb, -hb);
            eb[j] = -hb[j];
            let mut fb = eb;
            fb[j] = hb[j];
            let (_, _, ca, cb) = closest_points_segments(ea, fa, t + r * eb, t + r * fb);
            let mut m = Manifold::with_normal(a.axes * n);
            m.push(
                a.center + a.axes * (0.5 * (ca + cb)),
                sat.edge_sep,
                pair(
                    box_edge(i, sa.bitmask() as u8),
                    box_edge(j, sb.bitmask() as u8),
                ),
            );
            Some(m)
        }
    }
}
