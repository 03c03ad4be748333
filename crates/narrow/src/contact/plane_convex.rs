//! Plane–convex polytope: the vertices within the margin, at most 4 of them (MuJoCo:
//! between 1 and `min(vertices below, 4)`).
//!
//! More than 4 below are reduced to the deepest, the one furthest from it in the plane,
//! and the furthest on either side of the line through those two: the largest
//! quadrilateral with that diagonal. When one side reaches less than [`THIN`] of the
//! other, a fourth pass takes [`super::reduce()`]'s last step instead (the point adding
//! most area outside the triangle). Each choice is one pass over the polytope's vertex
//! columns, four vertices per step, straight from the columns into the finished
//! manifold (no point is gathered: a 26-DOP sunk into the ground has up to 48 vertices
//! below, and gathering them cost more than choosing). The passes are chained, each
//! needing the last one's vertex, so what a pass costs is mostly the time from its first
//! block to its answer: each lane keeps a plain running `max` of keys that carry their
//! vertex in the low mantissa bits ([`keys`]), and the answer is one horizontal `max`,
//! not a search for the lane that holds it.

use super::feature::{face, pair, vertex};
use super::reduce::reduce_points;
use super::{ContactPoint, Manifold};
use crate::polytope::ConvexPolytope;
use crate::Pose;
use glam::{BVec4A, Mat3, Vec3, Vec4};
use smallvec::SmallVec;

/// Vertices the fixed arrays hold (a 26-DOP has at most 48).
const MAX: usize = 48;

/// The reach of the thinner side of the diagonal, as a fraction of the other's, below
/// which a fourth pass looks for a point outside the other two edges of the triangle.
const THIN: f32 = 0.25;

/// The low mantissa bits of a key that hold its vertex's code (6 bits: 48 vertices).
const CODE: u32 = 63;

/// Scores made keys for a plain `max`: the low [`CODE`] bits of each score replaced by
/// `CODE - vertex index`, so the largest key is the largest score (to 2^-17 of it;
/// nearer scores are ties) and, among ties, the lowest index, and every key carries its
/// vertex whatever its score was. Lanes not `valid` get key `+0.0`, which never beats a
/// key of a valid lane with a positive score (its code is at least `CODE - 47`); keys
/// of negative scores are negative and never beat `+0.0`.
#[inline(always)]
fn keys(score: Vec4, first: u32, valid: BVec4A) -> Vec4 {
    let s = score.to_array();
    let packed: [f32; 4] =
        std::array::from_fn(|j| f32::from_bits(s[j].to_bits() & !CODE | (CODE - first - j as u32)));
    Vec4::select(valid, Vec4::from_array(packed), Vec4::ZERO)
}

/// The vertex (below `len`) and score (to 2^-17) of the largest of `keys` (per-lane
/// maxima), `None` when every key is `+0.0` (no valid lane) or negative.
#[inline(always)]
fn top(keys: Vec4, len: usize) -> Option<(usize, f32)> {
    let top = keys.max_element();
    let bits = top.to_bits();
    let index = (CODE - (bits & CODE)) as usize;
    // By bits: a key of score 0 is a denormal, which flush-to-zero modes would call 0.
    // The index bound only matters for NaN scores, whose keys `max` may let through in
    // either order: padding lanes tie vertex 0 otherwise.
    (bits != 0 && bits >> 31 == 0 && index < len).then_some((index, top))
}

/// The half-space `normal · p <= offset` and polytope `b`, both in `b`'s frame, which
/// `pose` places in the world; the manifold is in the world (built there directly: a
/// manifold moved after the fact is one more copy of it).
pub(super) fn plane_convex(
    normal: Vec3,
    offset: f32,
    b: &ConvexPolytope,
    margin: f32,
    pose: &Pose,
) -> Option<Manifold> {
    let verts = b.vertices();
    if verts.len() > MAX {
        return gathered(normal, offset, b, margin).map(|m| m.moved(pose));
    }
    let cols = b.columns();
    let blocks = cols.len();
    let dot = |[bx, by, bz]: &[Vec4; 3], n: Vec3| {
        *bx * Vec4::splat(n.x) + *by * Vec4::splat(n.y) + *bz * Vec4::splat(n.z)
    };
    // Heights and which lanes are within the margin; the deepest by key, and the
    // exact least height beside it (a key rounds its score).
    let mut height = [Vec4::ZERO; MAX / 4];
    let mut below = [BVec4A::FALSE; MAX / 4];
    let (mut deep, mut least) = (Vec4::ZERO, Vec4::INFINITY);
    let mut count = 0;
    for (k, c) in cols.iter().enumerate() {
        let h = dot(c, normal) - Vec4::splat(offset);
        let inside = h.cmple(Vec4::splat(margin));
        (height[k], below[k]) = (h, inside);
        count += BITS[inside.bitmask() as usize];
        deep = deep.max(keys(Vec4::splat(margin) - h, 4 * k as u32, inside));
        // Over every lane: the least height is within the margin if any is, and a NaN
        // height (the second operand) leaves it be.
        least = h.min(least);
    }
    // The last block's padding copies vertex 0: it counts as often as vertex 0 does
    // (its scores tie vertex 0's and lose to its lower index in every choice).
    let padding = 4 * blocks - verts.len();
    if below[0].bitmask() & 1 != 0 {
        count -= padding as u32;
    }
    let (height, below) = (&height[..blocks], &below[..blocks]);
    let h_at = |i: usize| lane(&height[i / 4], i);
    let (mut c0, _) = top(deep, verts.len())?;
    let least = least.min_element();
    if h_at(c0) != least {
        // A near tie the key could not split: the first vertex at the least height.
        c0 = (0..verts.len()).find(|&i| h_at(i) == least).unwrap_or(c0);
    }
    // The vertex from the columns, which are in cache: `verts` is another cache line per
    // vertex.
    let at = |i: usize| {
        let [x, y, z] = &cols[i / 4];
        Vec3::new(lane(x, i), lane(y, i), lane(z, i))
    };
    let out = |chosen: [usize; 4], n: usize| written(chosen, n, cols, height, normal, pose);
    if count <= 4 {
        let mut chosen = [c0; 4];
        let mut n = 0;
        for (k, inside) in below.iter().enumerate() {
            let mut bits = inside.bitmask() & real_lanes(k, verts.len());
            while bits != 0 {
                chosen[n] = 4 * k + bits.trailing_zeros() as usize;
                n += 1;
                bits &= bits - 1;
            }
        }
        return Some(out(chosen, n));
    }
    // Furthest from the deepest in the plane: |v - p0|² less the part along the normal,
    // which is the height difference (depth must not buy area).
    let p0 = at(c0);
    let h0 = Vec4::splat(h_at(c0));
    let mut far = Vec4::ZERO;
    for (k, [x, y, z]) in cols.iter().enumerate() {
        let (dx, dy, dz) = (*x - p0.x, *y - p0.y, *z - p0.z);
        let dh = height[k] - h0;
        let d2 = dx * dx + dy * dy + dz * dz - dh * dh;
        far = far.max(keys(d2, 4 * k as u32, below[k]));
    }
    // Either side of the line p0 p1: `side · (v - p0)` grows to the left, and is twice
    // the area of the triangle p0 p1 v.
    let picks = top(far, verts.len())
        .filter(|&(c1, _)| c1 != c0)
        .and_then(|(c1, _)| {
            let p1 = at(c1);
            let side = normal.cross(p1 - p0);
            let line = Vec4::splat(side.dot(p0));
            let (mut left, mut right) = (Vec4::ZERO, Vec4::ZERO);
            for (k, c) in cols.iter().enumerate() {
                let s = dot(c, side) - line;
                left = left.max(keys(s, 4 * k as u32, below[k]));
                right = right.max(keys(-s, 4 * k as u32, below[k]));
            }
            // Areas below 1e-6 of |p1 - p0|² in the plane are none (rounding).
            let slack = 1e-6 * side.length_squared();
            let found = |keys: Vec4| top(keys, verts.len()).filter(|&(_, area)| area > slack);
            let (l, r) = (found(left), found(right));
            // The larger side's pick is the third point; the fourth is the other side's
            // unless the point adding most area outside the other two edges of that triangle
            // adds more.
            let ((c2, a2), other, is_left) = match (l, r) {
                (Some(l), Some(r)) if r.1 > l.1 => (r, Some(l), false),
                (Some(l), r) => (l, r, true),
                (None, Some(r)) => (r, None, false),
                (None, None) => return None,
            };
            if let Some((c3, _)) = other.filter(|&(_, a3)| a3 >= THIN * a2) {
                return Some([c0, c1, c2, c3]);
            }
            let p2 = at(c2);
            // Counter-clockwise about the normal, the triangle is p0 p1 p2 with p2 on the
            // left, p0 p2 p1 on the right; outside edge a→b is right of it, by
            // `((b - a) × n) · (v - a)`.
            let [(a, b), (c, d)] = if is_left {
                [(p1, p2), (p2, p0)]
            } else {
                [(p0, p2), (p2, p1)]
            };
            let (m, n) = ((b - a).cross(normal), (d - c).cross(normal));
            let (ka, kc) = (Vec4::splat(m.dot(a)), Vec4::splat(n.dot(c)));
            let mut beyond = Vec4::ZERO;
            for (k, col) in cols.iter().enumerate() {
                let o = (dot(col, m) - ka).max(dot(col, n) - kc);
                beyond = beyond.max(keys(o, 4 * k as u32, below[k]));
            }
            let slack = 1e-6 * (b - a).length_squared().max((d - c).length_squared());
            let beyond = top(beyond, verts.len()).filter(|&(_, area)| area > slack);
            match (beyond, other) {
                (Some((c3, a3)), Some((_, a4))) if a3 > a4 => Some([c0, c1, c2, c3]),
                (_, Some((c3, _))) | (Some((c3, _)), None) => Some([c0, c1, c2, c3]),
                (None, None) => None,
            }
        });
    let chosen = picks.unwrap_or_else(|| fallback(normal, verts, height, margin));
    Some(out(chosen, 4))
}

/// The manifold of vertices `chosen` (1 to 4), each point midway between its vertex and
/// the plane, in the world; built in one piece, not pushed point by point (each push
/// re-reads and re-checks the vector's length).
#[inline(always)]
fn written(
    chosen: [usize; 4],
    n: usize,
    cols: &[[Vec4; 3]],
    height: &[Vec4],
    normal: Vec3,
    pose: &Pose,
) -> Manifold {
    let r = Mat3::from_quat(pose.rotation);
    let none = ContactPoint {
        point: Vec3::ZERO,
        distance: 0.0,
        feature: 0,
    };
    let mut points = [none; 8];
    // All four, whatever `n`: a loop of fixed length unrolls, and the spares are
    // copies of the first.
    for (slot, i) in points.iter_mut().zip(chosen) {
        let [x, y, z] = &cols[i / 4];
        let distance = lane(&height[i / 4], i);
        let v = Vec3::new(lane(x, i), lane(y, i), lane(z, i));
        *slot = ContactPoint {
            point: r * (v - normal * (0.5 * distance)) + pose.translation,
            distance,
            feature: pair(face(0), vertex(i as u16)),
        };
    }
    Manifold {
        normal: pose.transform_vector(normal),
        points: SmallVec::from_buf_and_len(points, n),
    }
}

/// Lane `i % 4` of `v`, by address: glam's `Index` on a `Vec4` is a `match`, which
/// compiles to a jump table.
#[inline(always)]
fn lane(v: &Vec4, i: usize) -> f32 {
    let lanes: &[f32; 4] = v.as_ref();
    lanes[i % 4]
}

/// Vertices within the margin per 4-lane mask, for counting.
const BITS: [u32; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// The lanes of block `k` that hold vertices of `len` (the last block's padding does not).
#[inline]
fn real_lanes(k: usize, len: usize) -> u32 {
    let n = (len - 4 * k).min(4);
    (1 << n) - 1
}

/// The choice when one side of the diagonal is empty or the diagonal is degenerate:
/// [`reduce_points`]' rule (deepest, furthest, largest triangle, most added area) on the
/// gathered vertices, then any vertices within the margin not yet chosen while there are
/// fewer than 4 distinct (coincident projections).
#[cold]
fn fallback(normal: Vec3, verts: &[Vec3], height: &[Vec4], margin: f32) -> [usize; 4] {
    let h_at = |i: usize| lane(&height[i / 4], i);
    let below: SmallVec<[usize; MAX]> = (0..verts.len()).filter(|&i| h_at(i) <= margin).collect();
    let points: SmallVec<[ContactPoint; MAX]> = below
        .iter()
        .map(|&i| ContactPoint {
            point: verts[i],
            distance: h_at(i),
            feature: i as u32,
        })
        .collect();
    let reduced = reduce_points(normal, &points);
    let mut chosen: SmallVec<[usize; 4]> =
        reduced.points.iter().map(|p| p.feature as usize).collect();
    for &i in &below {
        if chosen.len() == 4 {
            break;
        }
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    [chosen[0], chosen[1], chosen[2], chosen[3]]
}

/// The general route for polytopes with more vertices than the arrays hold (only
/// [`ConvexPolytope::from_planes`] makes them): gather, then [`reduce_points`].
fn gathered(normal: Vec3, offset: f32, b: &ConvexPolytope, margin: f32) -> Option<Manifold> {
    let mut below: SmallVec<[ContactPoint; 48]> = SmallVec::new();
    for (i, &v) in b.vertices().iter().enumerate() {
        let distance = normal.dot(v) - offset;
        if distance <= margin {
            below.push(ContactPoint {
                point: v - normal * (0.5 * distance),
                distance,
                feature: pair(face(0), vertex(i as u16)),
            });
        }
    }
    (!below.is_empty()).then(|| reduce_points(normal, &below))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Kdop;
    use glam::{Quat, Vec2};

    /// The area of the convex hull of `points` projected on the plane of `n` (at most 4
    /// points: the largest of their triangles and of their three quadrilaterals).
    fn hull_area(n: Vec3, points: &[Vec3]) -> f32 {
        let (u, w) = n.any_orthonormal_pair();
        let p: Vec<Vec2> = points
            .iter()
            .map(|&v| Vec2::new(u.dot(v), w.dot(v)))
            .collect();
        let tri = |a: Vec2, b: Vec2, c: Vec2| 0.5 * (b - a).perp_dot(c - a).abs();
        match p.len() {
            0..=2 => 0.0,
            3 => tri(p[0], p[1], p[2]),
            _ => {
                let quad =
                    |a: Vec2, b: Vec2, c: Vec2, d: Vec2| 0.5 * ((c - a).perp_dot(d - b)).abs();
                [
                    tri(p[0], p[1], p[2]),
                    tri(p[0], p[1], p[3]),
                    tri(p[0], p[2], p[3]),
                    tri(p[1], p[2], p[3]),
                    quad(p[0], p[1], p[2], p[3]),
                    quad(p[0], p[1], p[3], p[2]),
                    quad(p[0], p[2], p[1], p[3]),
                ]
                .into_iter()
                .fold(0.0, f32::max)
            }
        }
    }

    /// Against gathering every vertex within the margin and [`reduce_points`], on random
    /// 14-, 18- and 26-DOPs sunk to random depths: the same count (`min(below, 4)`, all
    /// distinct), the same deepest point, and the quadrilateral's area at least 60% of
    /// reduce_points' on every case and 98% on average (measured: 62.9% and 98.4% over
    /// 5,283 cases; larger than reduce_points' in 163 of them).
    #[test]
    fn reduction_keeps_deepest_count_and_area() {
        let mut seed = 5u32;
        let mut r = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        let (mut cases, mut sum, mut worst) = (0, 0.0f64, f32::INFINITY);
        let mut better = 0;
        for case in 0..6000 {
            let points: Vec<Vec3> = (0..8).map(|_| Vec3::new(r(), r(), r())).collect();
            let poly = match case % 3 {
                0 => ConvexPolytope::from_kdop(&Kdop::<14>::from_points(points).unwrap()),
                1 => ConvexPolytope::from_kdop(&Kdop::<18>::from_points(points).unwrap()),
                _ => ConvexPolytope::from_kdop(&Kdop::<26>::from_points(points).unwrap()),
            };
            let normal = Quat::from_xyzw(r(), r(), r(), r()).normalize() * Vec3::Z;
            let offset = 0.8 * r();
            let fast = plane_convex(normal, offset, &poly, 0.0, &Pose::IDENTITY);
            let slow = gathered(normal, offset, &poly, 0.0);
            assert_eq!(fast.is_some(), slow.is_some());
            let (Some(fast), Some(slow)) = (fast, slow) else {
                continue;
            };
            let below = poly
                .vertices()
                .iter()
                .filter(|&&v| normal.dot(v) - offset <= 0.0)
                .count();
            assert_eq!(fast.points.len(), below.min(4));
            let mut ids: Vec<u32> = fast.points.iter().map(|p| p.feature).collect();
            ids.sort_unstable();
            ids.dedup();
            assert_eq!(ids.len(), fast.points.len());
            assert_eq!(fast.deepest(), slow.deepest());
            assert_eq!(fast.points[0].distance, slow.points[0].distance);
            let area = |m: &Manifold| {
                let p: Vec<Vec3> = m.points.iter().map(|p| p.point).collect();
                hull_area(normal, &p)
            };
            let (a_fast, a_slow) = (area(&fast), area(&slow));
            if below <= 4 || a_slow < 1e-4 {
                continue;
            }
            let ratio = a_fast / a_slow;
            cases += 1;
            sum += ratio as f64;
            worst = worst.min(ratio);
            better += (ratio > 1.0 + 1e-4) as usize;
        }
        let mean = sum / cases as f64;
        println!("{cases} cases: area ratio mean {mean:.4}, worst {worst:.4}, larger in {better}");
        assert!(cases > 2000, "{cases}");
        assert!(worst >= 0.6, "{worst}");
        assert!(mean >= 0.98, "{mean}");
    }
}
