use super::hull::convex_hull;
use super::linalg::complete_frame;
use super::radius_covering;
use super::sphere::{mtf_ball, shuffle};
use crate::distance::closest_point_on_segment;
use crate::error::ShapeError;
use crate::Capsule;
use glam::{DVec3, Vec3};
use std::f64::consts::PI;

/// A capsule around the points, along a principal axis.
///
/// For each of the three PCA axes `u` (of the hull surface): the points are projected
/// onto the plane normal to `u` and their minimum enclosing circle (Welzl) sets the axis
/// line and the radius `r` — the smallest radius any capsule along `u` can have, instead
/// of the largest distance to the line through the centroid. The segment is then shrunk
/// to the shortest that keeps every point within `r`: a point at axial `s` and radial
/// `ρ` needs the segment to reach `s ∓ √(r² − ρ²)`. The axis giving the least volume
/// wins, and its direction is then refined by a pattern search (tilts of shrinking size,
/// each accepted only if it lowers the volume) — the "shrink" step. The final f32 radius
/// is computed from the f32 distances `contains` uses, so every point is inside without
/// slack.
///
/// ```
/// use impact_narrow::fit;
/// use glam::Vec3;
/// // A rod along x of length 4 with a circular section of radius 0.5.
/// let pts: Vec<Vec3> = (0..200)
///     .map(|i| {
///         let a = i as f32 * 0.37;
///         Vec3::new(-2.0 + 4.0 * (i % 20) as f32 / 19.0, 0.5 * a.cos(), 0.5 * a.sin())
///     })
///     .collect();
/// let c = fit::capsule(&pts).unwrap();
/// assert!((c.radius - 0.5).abs() < 1e-3);
/// assert!(pts.iter().all(|&p| c.contains(p)));
/// ```
pub fn capsule(points: &[Vec3]) -> Result<Capsule, ShapeError> {
    let hull = convex_hull(points)?;
    let (q, pca) = hull.principal_axes();
    let best = [pca.x_axis, pca.y_axis, pca.z_axis]
        .into_iter()
        .map(|u| (capsule_along(&q, u), u))
        .min_by(|x, y| x.0 .0.total_cmp(&y.0 .0))
        .map(|(fit, u)| refine_axis(&q, u, fit));
    let (a, b) = best.map_or((points[0], points[0]), |(_, a, b)| {
        (a.as_vec3(), b.as_vec3())
    });
    let r2 = points
        .iter()
        .map(|&p| (p - closest_point_on_segment(p, a, b)).length_squared())
        .fold(0.0f32, f32::max);
    // Overflowing squared distances (points beyond ~1e19) give an infinite radius,
    // which the constructor rejects.
    Capsule::new(a, b, radius_covering(r2))
}

/// Pattern search on the axis direction from the best PCA axis: tilt it by `step`
/// towards each of the four directions normal to it, move while the volume drops, halve
/// the step when no tilt helps. PCA of a sparsely or unevenly sampled surface is off by a
/// few degrees, which costs the radius directly.
fn refine_axis(q: &[DVec3], mut u: DVec3, mut best: (f64, DVec3, DVec3)) -> (f64, DVec3, DVec3) {
    let mut step = 0.1;
    while step > 1e-5 {
        let (e1, e2) = complete_frame(u);
        let tilted = [e1, -e1, e2, -e2].map(|e| (u + e * step).normalize());
        let trial = tilted
            .into_iter()
            .map(|t| (capsule_along(q, t), t))
            .min_by(|x, y| x.0 .0.total_cmp(&y.0 .0))
            .filter(|(fit, _)| fit.0 < best.0);
        match trial {
            Some((fit, t)) => (best, u) = (fit, t),
            None => step *= 0.5,
        }
    }
    best
}

/// `(volume, a, b)` of the capsule along `u` described above.
fn capsule_along(q: &[DVec3], u: DVec3) -> (f64, DVec3, DVec3) {
    let (e1, e2) = complete_frame(u);
    let mut flat: Vec<DVec3> = q
        .iter()
        .map(|&p| DVec3::new(p.dot(e1), p.dot(e2), 0.0))
        .collect();
    shuffle(&mut flat);
    let n = flat.len();
    let circle = mtf_ball(&mut flat, n, &mut Vec::with_capacity(4));
    let r = circle.radius.max(0.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &p in q {
        let s = p.dot(u);
        let radial = DVec3::new(p.dot(e1), p.dot(e2), 0.0).distance_squared(circle.center);
        let w = (r * r - radial).max(0.0).sqrt();
        hi = hi.max(s - w);
        lo = lo.min(s + w);
    }
    // Every end point may be covered by the caps alone: a single point (a ball) then.
    if lo > hi {
        let mid = 0.5 * (lo + hi);
        (lo, hi) = (mid, mid);
    }
    let line = e1 * circle.center.x + e2 * circle.center.y;
    let volume = PI * r * r * (hi - lo) + 4.0 / 3.0 * PI * r * r * r;
    (volume, line + u * lo, line + u * hi)
}
