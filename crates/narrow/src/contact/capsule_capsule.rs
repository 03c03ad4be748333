//! Capsule–capsule: closest points of the two segments (RTCD 5.1.9, made robust in
//! [`crate::distance`]); two points when the segments lie side by side.

use super::feature::{capsule_at, pair};
use super::sphere_sphere::balls;
use super::{Manifold, PARALLEL_SIN};
use crate::distance::{clamp01, closest_points_segments};
use crate::Capsule;
use glam::Vec3;

/// Capsules `a` and `b` in world space.
///
/// Segments that touch get the normal `d_a × d_b` (depth `r_a + r_b`, flexible-collision-library/fcl#436), or any
/// perpendicular of the axis when they are also parallel (a coaxial capsule inside
/// another), oriented from a's centre towards b's.
///
/// When the segments are parallel within [`PARALLEL_SIN`] and both perpendicular to the
/// normal, the manifold has a point at each end of the span they share; both depths are
/// measured along the one normal, so the deepest equals the true depth (every pair of
/// segment points projects at least as far as the closest pair onto the normal).
#[inline]
pub(super) fn capsule_capsule(a: &Capsule, b: &Capsule, margin: f32) -> Option<Manifold> {
    let (s, t, ca, cb) = closest_points_segments(a.a, a.b, b.a, b.b);
    let da = a.b - a.a;
    let db = b.b - b.a;
    // Only touching (or exactly crossing) segments need the fallback normal.
    let fallback = || touching_normal(da, db, (b.a + b.b) - (a.a + a.b));
    let feature = pair(capsule_at(s), capsule_at(t));
    let cross = da.cross(db);
    let interior = s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0;
    let mut m = if interior
        && cross.length_squared()
            > PARALLEL_SIN * PARALLEL_SIN * da.length_squared() * db.length_squared()
    {
        // Both witnesses inside their segments: the normal is the common perpendicular,
        // exact to rounding, where the difference of two nearly equal witnesses loses
        // all its digits as the segments come close to crossing.
        let n = cross.normalize();
        let n = if n.dot(cb - ca) < 0.0 || (n.dot(cb - ca) == 0.0 && n.dot(fallback()) < 0.0) {
            -n
        } else {
            n
        };
        let distance = n.dot(cb - ca) - a.radius - b.radius;
        if !(distance <= margin) {
            return None;
        }
        let mut m = Manifold::with_normal(n);
        m.push(ca + n * (a.radius + 0.5 * distance), distance, feature);
        m
    } else {
        let fallback = if (cb - ca).length_squared() == 0.0 {
            fallback()
        } else {
            Vec3::X
        };
        balls(ca, a.radius, cb, b.radius, margin, fallback, feature)?
    };
    let n = m.normal;
    let (aa, bb) = (da.length_squared(), db.length_squared());
    let side_by_side = aa > 0.0
        && bb > 0.0
        && cross.length_squared() <= PARALLEL_SIN * PARALLEL_SIN * aa * bb
        && da.dot(n).abs() <= PARALLEL_SIN * aa.sqrt();
    if !side_by_side {
        return Some(m);
    }
    let lb = bb.sqrt();
    // The span of a covered by b's projection.
    let u0 = (b.a - a.a).dot(da) / aa;
    let u1 = (b.b - a.a).dot(da) / aa;
    let lo = u0.min(u1).max(0.0);
    let hi = u0.max(u1).min(1.0);
    if !(hi - lo > PARALLEL_SIN) {
        return Some(m);
    }
    let mut pair_m = Manifold::with_normal(n);
    for u in [lo, hi] {
        let pa = a.a + da * u;
        let tb = clamp01((pa - b.a).dot(db) / (lb * lb));
        let pb = b.a + db * tb;
        let distance = (pb - pa).dot(n) - a.radius - b.radius;
        if distance <= margin {
            // An end of the shared span is an end of a, or else an end of b.
            let fb = if u > 0.0 && u < 1.0 {
                capsule_at(if (u - u0).abs() <= (u - u1).abs() {
                    0.0
                } else {
                    1.0
                })
            } else {
                capsule_at(tb)
            };
            pair_m.push(
                pa + n * (a.radius + 0.5 * distance),
                distance,
                pair(capsule_at(u), fb),
            );
        }
    }
    if pair_m.points.len() == 2 {
        m = pair_m;
    }
    Some(m)
}

/// Normal for segments that touch: across both axes, else across the (shared) axis,
/// oriented along `towards_b` (twice the centre offset) when that decides it.
fn touching_normal(da: Vec3, db: Vec3, towards_b: Vec3) -> Vec3 {
    let cross = da.cross(db);
    let n = if cross.length_squared() > 0.0 {
        cross.normalize_or_zero()
    } else if da.length_squared() > 0.0 {
        da.any_orthonormal_vector()
    } else if db.length_squared() > 0.0 {
        db.any_orthonormal_vector()
    } else {
        Vec3::X
    };
    let n = if n == Vec3::ZERO { Vec3::X } else { n };
    if n.dot(towards_b) < 0.0 {
        -n
    } else {
        n
    }
}
