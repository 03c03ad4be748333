//! Closest points between segments (RTCD 5.1.9), made robust for the cases that break it:
//! degenerate (point) segments, exactly and nearly parallel segments.

use glam::Vec3;

/// Squared relative size below which a segment counts as a point, and below which the
/// squared sine of the angle between two segments counts as parallel. A *relative*
/// threshold, so a 1e-4 capsule is as well handled as a 1e4 one (parry's absolute
/// threshold turns any f32 segment shorter than ~0.35 mm into a point).
const DEGENERATE_REL_SQ: f32 = 1e-12;

/// The closest pair of points between segments `p1–q1` and `p2–q2`.
///
/// Returns `(s, t, c1, c2)` with `c1 = p1 + s (q1 - p1)`, `c2 = p2 + t (q2 - p2)`,
/// `s, t ∈ [0, 1]`. For parallel segments with an overlapping span the witness is the
/// middle of the overlap, which keeps it stable from frame to frame.
///
/// ```
/// use impact_narrow::distance::closest_points_segments;
/// use glam::Vec3;
/// let (_, _, c1, c2) = closest_points_segments(
///     Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0),
///     Vec3::new(0.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.0));
/// assert_eq!((c1, c2), (Vec3::ZERO, Vec3::Z));
/// ```
pub fn closest_points_segments(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> (f32, f32, Vec3, Vec3) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let scale = a.max(e);
    let point1 = a <= DEGENERATE_REL_SQ * scale || a < f32::MIN_POSITIVE;
    let point2 = e <= DEGENERATE_REL_SQ * scale || e < f32::MIN_POSITIVE;
    let r = p1 - p2;

    let (s, t) = match (point1, point2) {
        (true, true) => (0.0, 0.0),
        (true, false) => (0.0, clamp01(d2.dot(r) / e)),
        (false, true) => (clamp01(-d1.dot(r) / a), 0.0),
        (false, false) => {
            let n = d1.cross(d2);
            let nn = n.length_squared();
            let s = if nn > DEGENERATE_REL_SQ * a * e {
                // The cross-product form loses only ε/θ of relative accuracy at angle θ,
                // where `(b f - c e) / (a e - b²)` loses ε/θ².
                clamp01((p2 - p1).cross(d2).dot(n) / nn)
            } else {
                parallel_overlap_middle(p1, d1, a, p2, q2)
            };
            // Best t for that s; if t is clamped, s is re-solved against the clamped end.
            let t = d2.dot(p1 + d1 * s - p2) / e;
            if t < 0.0 {
                (clamp01(-d1.dot(r) / a), 0.0)
            } else if t > 1.0 {
                (clamp01(d1.dot(q2 - p1) / a), 1.0)
            } else {
                (s, t)
            }
        }
    };
    (s, t, p1 + d1 * s, p2 + d2 * t)
}

/// For parallel segments: the parameter on segment 1 of the middle of the span that both
/// segments cover (or of the nearest end when they do not overlap).
fn parallel_overlap_middle(p1: Vec3, d1: Vec3, a: f32, p2: Vec3, q2: Vec3) -> f32 {
    let u0 = d1.dot(p2 - p1) / a;
    let u1 = d1.dot(q2 - p1) / a;
    let lo = u0.min(u1).max(0.0);
    let hi = u0.max(u1).min(1.0);
    if lo <= hi {
        0.5 * (lo + hi)
    } else {
        // Disjoint spans: the segment-1 end nearer to segment 2.
        clamp01(0.5 * (u0 + u1))
    }
}

/// The point of segment `a–b` closest to `p` (a degenerate segment gives `a`).
#[inline]
pub fn closest_point_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let d = b - a;
    let dd = d.length_squared();
    if dd < f32::MIN_POSITIVE {
        return a;
    }
    a + d * clamp01((p - a).dot(d) / dd)
}

/// Squared distance between two segments.
#[inline]
pub fn segment_segment_distance_squared(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> f32 {
    let (_, _, c1, c2) = closest_points_segments(p1, q1, p2, q2);
    (c1 - c2).length_squared()
}

/// `x` clamped to `[0, 1]`, with NaN mapped to 0 so that no NaN escapes a query.
#[inline]
pub(crate) fn clamp01(x: f32) -> f32 {
    if x > 0.0 {
        x.min(1.0)
    } else {
        0.0
    }
}
