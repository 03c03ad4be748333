//! Capsule–box in the box's frame: exact closest points when the segment misses the box,
//! a separating-axis test (3 face normals, 3 segment × edge axes) when it enters it, then
//! two points when the capsule lies along a face or an edge.

use super::feature::{
    box_edge, box_feature_of_axes, box_vertex, capsule_at, edge, pair, with_side,
};
use super::sat::EDGE_AXIS_MIN_SIN;
use super::{Manifold, PARALLEL_SIN};
use crate::distance::{closest_points_segments, segment_box_closest};
use crate::{Capsule, Obb};
use glam::Vec3;

/// Capsule `a` and box `b` in world space.
///
/// MuJoCo's counts: lying on a face 2, standing 1, lying along an edge 2, lying across
/// an edge 1. The two points are the ends of the part of the segment over the face (or
/// along the edge), with depths measured along the one normal; they replace the single
/// point only if the deeper of them is as deep as it, so the manifold's depth is the
/// pair's depth.
pub(super) fn capsule_box(a: &Capsule, b: &Obb, margin: f32) -> Option<Manifold> {
    let h = b.half_extents;
    let r = a.radius;
    let p = b.to_local(a.a);
    let q = b.to_local(a.b);
    let d = q - p;
    let (s, d2) = segment_box_closest(p, q, h);
    // `n` is the box's outward normal at the contact (box → capsule).
    let (n, distance, s) = if d2 > 0.0 {
        let reach = r + margin;
        if !(d2 <= reach * reach) {
            return None;
        }
        let x = p + d * s;
        let len = d2.sqrt();
        let n = (x - x.clamp(-h, h)) / len;
        if !n.is_finite() {
            return None;
        }
        (n, len - r, s)
    } else {
        penetration(p, q, h, r)
    };
    if !(distance <= margin) {
        return None;
    }
    let to_world = |x: Vec3, dist: f32| b.center + b.axes * (x - n * (r + 0.5 * dist));
    let normal = -(b.axes * n);
    let mut m = Manifold::with_normal(normal);
    let x = p + d * s;
    m.push(
        to_world(x, distance),
        distance,
        pair(capsule_at(s), box_feature(n)),
    );

    let len = d.length();
    // Not only when parallel: a capsule tilted a few degrees with both ends in the face
    // needs both to stand on, or it pivots on the deeper end and the other sinks in.
    if !(len > 0.0) {
        return Some(m);
    }
    let Some(span) = lying_span(p, d, n, h) else {
        return Some(m);
    };
    let support = h.dot(n.abs());
    let mut two = Manifold::with_normal(normal);
    for (t, side) in span {
        let x = p + d * t;
        let dist = x.dot(n) - support - r;
        if dist <= margin {
            let capsule_feature = if side == NO_SIDE {
                capsule_at(t)
            } else {
                edge(0)
            };
            let box_part = if side == NO_SIDE {
                box_feature(n)
            } else {
                side
            };
            two.push(to_world(x, dist), dist, pair(capsule_feature, box_part));
        }
    }
    let tolerance = 1e-5 * (len + r + h.max_element());
    if two.points.len() == 2 && two.deepest().unwrap_or(f32::INFINITY) <= distance + tolerance {
        m = two;
    }
    Some(m)
}

/// Marks a span end that is a segment end rather than a cut by a box side.
const NO_SIDE: u16 = u16::MAX;

/// Deepest way out for a segment that enters the box: the axis of least overlap among
/// the face normals and the segment × edge directions, with the capsule radius added.
/// Returns the box's outward normal, the (negative) distance and the parameter of the
/// deepest segment point.
fn penetration(p: Vec3, q: Vec3, h: Vec3, r: f32) -> (Vec3, f32, f32) {
    let d = q - p;
    let len = d.length();
    let mut best = (Vec3::X, f32::INFINITY, usize::MAX);
    let mut consider = |u: Vec3, edge_axis: usize| {
        let reach = h.dot(u.abs());
        let (lo, hi) = (p.dot(u).min(q.dot(u)), p.dot(u).max(q.dot(u)));
        let (up, down) = (reach - lo, hi + reach);
        let (n, depth) = if up <= down { (u, up) } else { (-u, down) };
        if depth < best.1 {
            best = (n, depth, edge_axis);
        }
    };
    for k in 0..3 {
        consider(Vec3::AXES[k], usize::MAX);
    }
    for k in 0..3 {
        let c = d.cross(Vec3::AXES[k]);
        let cl = c.length();
        if cl > EDGE_AXIS_MIN_SIN * len {
            consider(c / cl, k);
        }
    }
    let (n, depth, edge_axis) = best;
    let s = if edge_axis == usize::MAX {
        // A face axis: the end that reaches furthest into the box.
        if d.dot(n) >= 0.0 {
            0.0
        } else {
            1.0
        }
    } else {
        // Segment × edge: every segment point projects the same; the witness is the
        // segment point nearest the box edge that supports the axis.
        let mut corner = Vec3::select(n.cmpge(Vec3::ZERO), h, -h);
        corner[edge_axis] = -h[edge_axis];
        let mut other = corner;
        other[edge_axis] = h[edge_axis];
        closest_points_segments(p, q, corner, other).0
    };
    (n, -(depth + r), s)
}

/// The box feature whose normal cone holds `n` (components under [`PARALLEL_SIN`]
/// count as zero).
fn box_feature(n: Vec3) -> u16 {
    let significant = n.abs().cmpgt(Vec3::splat(PARALLEL_SIN));
    box_feature_of_axes(significant.bitmask(), n.cmpgt(Vec3::ZERO).bitmask() as u8)
}

/// For a segment `p + t d` perpendicular to `n`: the parameters where it enters and
/// leaves the face (when `n` is a face normal) or the edge (when `n` is an edge normal
/// and the segment runs along that edge), each with the box feature that cut it
/// ([`NO_SIDE`] when the segment end itself is inside).
fn lying_span(p: Vec3, d: Vec3, n: Vec3, h: Vec3) -> Option<[(f32, u16); 2]> {
    let significant = n.abs().cmpgt(Vec3::splat(PARALLEL_SIN));
    let positive = n.cmpgt(Vec3::ZERO).bitmask() as u8;
    let mut clip_axes = [usize::MAX; 2];
    match significant.bitmask() {
        0b001 | 0b010 | 0b100 => {
            let k = significant.bitmask().trailing_zeros() as usize;
            clip_axes = [(k + 1) % 3, (k + 2) % 3];
        }
        0b110 | 0b101 | 0b011 => {
            let k = (!significant.bitmask() & 0b111).trailing_zeros() as usize;
            let along = d[k].abs();
            if along < (1.0 - PARALLEL_SIN * PARALLEL_SIN).sqrt() * d.length() {
                return None;
            }
            clip_axes[0] = k;
        }
        _ => return None,
    }
    let mut lo = (0.0f32, NO_SIDE);
    let mut hi = (1.0f32, NO_SIDE);
    for &j in clip_axes.iter().filter(|&&j| j != usize::MAX) {
        if d[j] == 0.0 {
            if p[j].abs() > h[j] {
                return None;
            }
            continue;
        }
        // The side at -h_j and the one at +h_j, each as the box feature it is.
        let side = |plus: bool| {
            let signs = with_side(positive, j, plus);
            if significant.bitmask().count_ones() == 1 {
                let k = significant.bitmask().trailing_zeros() as usize;
                box_edge(3 - j - k, signs)
            } else {
                box_vertex(signs)
            }
        };
        let t_minus = (-h[j] - p[j]) / d[j];
        let t_plus = (h[j] - p[j]) / d[j];
        let (enter, leave) = if d[j] > 0.0 {
            ((t_minus, side(false)), (t_plus, side(true)))
        } else {
            ((t_plus, side(true)), (t_minus, side(false)))
        };
        if enter.0 > lo.0 {
            lo = enter;
        }
        if leave.0 < hi.0 {
            hi = leave;
        }
    }
    (hi.0 - lo.0 > PARALLEL_SIN).then_some([lo, hi])
}
