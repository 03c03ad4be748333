//! Manifold reduction to at most 4 points for a solver: the deepest point, the point
//! furthest from it, the one spanning the largest triangle with them, and the one adding
//! the most area to that triangle (the approach of Bullet's and Jolt's reducers).

use super::{ContactPoint, Manifold};
use glam::Vec3;
use smallvec::SmallVec;

/// At most 4 of `manifold`'s points, deepest first, chosen to cover the largest area in
/// the plane of the normal; the normal and the chosen points are unchanged. Ties are
/// broken by the points' order, so the choice is deterministic.
/// [`Manifold::reduce_in_place`] does the same without a copy.
///
/// ```
/// use impact_narrow::contact::{contact, reduce, Shape};
/// use impact_narrow::Pose;
/// use glam::{Quat, Vec3};
/// let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
/// // The top cube turned 45° about the shared normal: an octagon of 8 points.
/// let top = Pose::new(Vec3::new(0.0, 0.0, 0.999), Quat::from_rotation_z(std::f32::consts::FRAC_PI_4)).unwrap();
/// let raw = contact(&cube, &Pose::IDENTITY, &cube, &top, 0.0).unwrap();
/// assert_eq!(raw.points.len(), 8);
/// let four = reduce(&raw);
/// assert_eq!(four.points.len(), 4);
/// assert_eq!(four.deepest(), raw.deepest());
/// ```
pub fn reduce(manifold: &Manifold) -> Manifold {
    reduce_points(manifold.normal, &manifold.points)
}

/// [`reduce`] on a slice of points sharing the normal `n`, for callers that gather more
/// points than a manifold holds inline.
pub(crate) fn reduce_points(n: Vec3, pts: &[ContactPoint]) -> Manifold {
    if pts.len() <= 4 {
        return Manifold {
            normal: n,
            points: pts.iter().copied().collect(),
        };
    }
    // Positions in the contact plane: depth differences must not buy area.
    let flat: SmallVec<[Vec3; 48]> = pts.iter().map(|c| c.point - n * n.dot(c.point)).collect();
    let mut chosen = [0usize; 4];

    chosen[0] = argmax(pts.len(), |i| -pts[i].distance);
    let p0 = flat[chosen[0]];
    chosen[1] = argmax(pts.len(), |i| (flat[i] - p0).length_squared());
    let p1 = flat[chosen[1]];
    chosen[2] = argmax(pts.len(), |i| (p1 - p0).cross(flat[i] - p0).dot(n).abs());
    let p2 = flat[chosen[2]];
    // Orient the triangle counter-clockwise about n; the fourth point is the one
    // furthest outside any of its edges, i.e. adding the largest triangle.
    let (q0, q1, q2) = if (p1 - p0).cross(p2 - p0).dot(n) >= 0.0 {
        (p0, p1, p2)
    } else {
        (p0, p2, p1)
    };
    chosen[3] = argmax(pts.len(), |i| {
        if chosen[..3].contains(&i) {
            return f32::NEG_INFINITY;
        }
        let x = flat[i];
        let outside = |a: Vec3, b: Vec3| -(b - a).cross(x - a).dot(n);
        outside(q0, q1).max(outside(q1, q2)).max(outside(q2, q0))
    });

    let mut points: SmallVec<[ContactPoint; 8]> = SmallVec::new();
    for (c, &i) in chosen.iter().enumerate() {
        // Coincident points can make a later pick repeat an earlier one.
        if !chosen[..c].contains(&i) {
            points.push(pts[i]);
        }
    }
    Manifold { normal: n, points }
}

/// The first index with the largest finite score (`total_cmp`, so NaN never wins over a
/// number).
fn argmax(len: usize, score: impl Fn(usize) -> f32) -> usize {
    let mut best = 0;
    let mut best_score = f32::NEG_INFINITY;
    for i in 0..len {
        let s = score(i);
        if s > best_score {
            (best, best_score) = (i, s);
        }
    }
    best
}
