//! The separating axis test shared by the box and polytope pairs: the 15 axes of two
//! boxes, the face normals and edge-direction cross products of two polytopes, and the
//! rule that picks a face axis over an edge pair.
//!
//! Each search returns as soon as one axis separates the shapes by more than the margin,
//! so a pair further apart than that costs one pass over the axes and no clipping.

use super::Manifold;
use crate::polytope::ConvexPolytope;
use crate::Obb;
use glam::{Mat3, Vec3};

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

/// Whether the best edge pair (separation `edge_sep`) replaces the best face axis
/// (`face_sep`) between shapes of size `size`: for penetrations only if the face is
/// more than [`FACE_PREFERENCE`] times as deep. The absolute term keeps exact ties (and
/// touching, where both are ~0) on the face.
#[inline]
pub(super) fn edge_beats_face(face_sep: f32, edge_sep: f32, size: f32) -> bool {
    edge_sep > face_sep + (FACE_PREFERENCE - 1.0) * edge_sep.abs() + 1e-6 * size
}

/// Whether a face axis's clipped manifold reaches the face's overlap `face_sep`. Had the
/// face been the true minimum, the support feature would lie over it and reach that
/// depth; a face kept only by [`FACE_PREFERENCE`] may fall short (its deepest vertex is
/// not over it), and then the edge pair it beat is the contact.
#[inline]
pub(super) fn face_reaches_overlap(m: &Manifold, face_sep: f32, size: f32) -> bool {
    m.deepest().is_some_and(|d| d <= face_sep + 1e-5 * size)
}

/// The best face axis of a box pair.
#[derive(Clone, Copy)]
pub(super) enum BoxFace {
    /// Face `k` of box a, outward sign.
    A(usize, bool),
    /// Face `k` of box b; whether b lies ahead of a along `+b_k`.
    B(usize, bool),
}

/// The result of the 15-axis test between boxes a and b, in a's frame.
#[derive(Clone, Copy)]
pub(super) struct BoxAxes {
    /// b's axes as the columns of a rotation, in a's frame.
    pub r: Mat3,
    /// b's centre in a's frame.
    pub t: Vec3,
    /// The largest separation along a face normal of either box.
    pub face_sep: f32,
    /// The face normal with that separation.
    pub face: BoxFace,
    /// The largest separation along an edge pair's cross product (`-inf` when every
    /// pair is parallel).
    pub edge_sep: f32,
    /// That edge pair `(i, j)` of `a_i × b_j`, and whether b lies ahead along it.
    pub edge: (usize, usize, bool),
}

/// The 15-axis separating axis test between boxes `a` and `b` (world space); `None`
/// when an axis separates them by more than `margin`.
#[inline]
pub(super) fn box_axes(a: &Obb, b: &Obb, margin: f32) -> Option<BoxAxes> {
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
    let mut face = BoxFace::A(0, true);
    for i in 0..3 {
        let sep = t[i].abs() - ha[i] - hb.dot(abs[i]);
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face) = (sep, BoxFace::A(i, t[i] >= 0.0));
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
            (face_sep, face) = (sep, BoxFace::B(j, tb >= 0.0));
        }
    }
    // L = a_i × b_j has components (R_i1j, R_i2j) off axis i, so |L| comes without the
    // cancellation of sqrt(1 - R_ij²); the projections of both boxes and of t onto L
    // are sums of entries of R (RTCD 4.4.1). All nine first, then one pass of square
    // roots and divisions the compiler can vectorise: one at a time, their latency
    // chained through the comparisons was the largest cost of the whole test.
    let mut num = [0.0f32; 9];
    let mut len2 = [0.0f32; 9];
    let mut ahead = [false; 9];
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ha[i1] * abs[i2][j] + ha[i2] * abs[i1][j];
            let rb = hb[j1] * abs[i][j2] + hb[j2] * abs[i][j1];
            let tl = t[i2] * rm[i1][j] - t[i1] * rm[i2][j];
            num[3 * i + j] = tl.abs() - ra - rb;
            len2[3 * i + j] = rm[i1][j] * rm[i1][j] + rm[i2][j] * rm[i2][j];
            ahead[3 * i + j] = tl >= 0.0;
        }
    }
    let mut sep = [0.0f32; 9];
    for e in 0..9 {
        sep[e] = num[e] / len2[e].max(EDGE_AXIS_MIN_SIN * EDGE_AXIS_MIN_SIN).sqrt();
    }
    let mut edge_sep = f32::NEG_INFINITY;
    let mut edge = (0, 0, false);
    for e in 0..9 {
        if len2[e] <= EDGE_AXIS_MIN_SIN * EDGE_AXIS_MIN_SIN {
            continue;
        }
        if !(sep[e] <= margin) {
            return None;
        }
        if sep[e] > edge_sep {
            edge_sep = sep[e];
            edge = (e / 3, e % 3, ahead[e]);
        }
    }
    Some(BoxAxes {
        r,
        t,
        face_sep,
        face,
        edge_sep,
        edge,
    })
}

/// The best face axis of a polytope pair.
#[derive(Clone, Copy)]
pub(super) enum PolytopeFace {
    /// Face `i` of polytope a.
    A(usize),
    /// Face `j` of polytope b.
    B(usize),
}

/// The result of the separating axis test between polytopes a and b.
#[derive(Clone, Copy)]
pub(super) struct PolytopeAxes {
    /// The largest separation along a face normal of either polytope.
    pub face_sep: f32,
    /// The face with that separation.
    pub face: PolytopeFace,
    /// The largest separation along an edge-direction cross product (`-inf` when every
    /// pair is parallel).
    pub edge_sep: f32,
    /// Its unit axis, oriented from a to b.
    pub edge_normal: Vec3,
}

/// The separating axis test between polytopes `a` and `b` (same frame, both non-empty):
/// face normals of both, then the cross products of their distinct edge directions;
/// `None` when an axis separates them by more than `margin`.
pub(super) fn polytope_axes(
    a: &ConvexPolytope,
    b: &ConvexPolytope,
    margin: f32,
) -> Option<PolytopeAxes> {
    let mut face_sep = f32::NEG_INFINITY;
    let mut face = PolytopeFace::A(0);
    for (i, f) in a.faces().enumerate() {
        let sep = b.min_projection(f.normal) - f.offset;
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face) = (sep, PolytopeFace::A(i));
        }
    }
    for (j, f) in b.faces().enumerate() {
        let sep = a.min_projection(f.normal) - f.offset;
        if !(sep <= margin) {
            return None;
        }
        if sep > face_sep {
            (face_sep, face) = (sep, PolytopeFace::B(j));
        }
    }
    let mut edge_sep = f32::NEG_INFINITY;
    let mut edge_normal = Vec3::ZERO;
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
                (edge_sep, edge_normal) = (sep, if up >= down { n } else { -n });
            }
        }
    }
    Some(PolytopeAxes {
        face_sep,
        face,
        edge_sep,
        edge_normal,
    })
}
