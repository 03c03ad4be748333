use super::{check_points, radius_covering};
use crate::error::ShapeError;
use crate::Sphere;
use glam::{DVec3, Vec3};

/// The minimum enclosing ball of the points (Welzl 1991 with Gärtner's move-to-front
/// heuristic, 1999), computed in f64.
///
/// The recursion is over the *support set* only (at most 4 deep), the point list is
/// walked by loops, so large inputs cannot overflow the stack. The points are shuffled
/// with a fixed seed first (expected linear time, deterministic result). Degenerate
/// support sets (duplicates, three collinear or four coplanar points, common with
/// cospherical inputs) fall back to the smallest ball through fewer of them, and a point
/// counts as inside within a relative 1e-12 of the radius so that cospherical points do
/// not trigger endless re-fits. The f32 radius is finally taken from the f32 distances to
/// the f32 centre, rounded up, so every point passes [`Sphere::contains`].
///
/// ```
/// use impact_narrow::fit;
/// use glam::Vec3;
/// // An equilateral triangle: the circumcircle, not the AABB's circumsphere.
/// let h = 3f32.sqrt() / 2.0;
/// let s = fit::sphere(&[Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.0, h, 0.0)]).unwrap();
/// assert!((s.radius - 1.0 / 3f32.sqrt()).abs() < 1e-6);
/// ```
pub fn sphere(points: &[Vec3]) -> Result<Sphere, ShapeError> {
    check_points(points)?;
    // Relative to one of the points: the inside test's slack is relative to the radius,
    // and a small set far from the origin would otherwise see the rounding of its absolute
    // f64 coordinates exceed it, re-fit on support points that only look outside, and
    // settle on a larger ball.
    let origin = points[0].as_dvec3();
    let mut p: Vec<DVec3> = points.iter().map(|v| v.as_dvec3() - origin).collect();
    shuffle(&mut p);
    let mut support = Vec::with_capacity(4);
    let ball = mtf_ball(&mut p, points.len(), &mut support);
    covering_sphere(points, (ball.center + origin).as_vec3())
}

/// Ritter's bounding sphere (1990): a ball through two far-apart points, grown to take
/// in each point outside it. One pass, typically 5–20 % larger in radius than the minimum;
/// kept for comparison in the tightness table.
pub fn sphere_ritter(points: &[Vec3]) -> Result<Sphere, ShapeError> {
    check_points(points)?;
    let p: Vec<DVec3> = points.iter().map(|v| v.as_dvec3()).collect();
    let far_from = |q: DVec3| {
        p.iter().copied().fold(q, |best, v| {
            if v.distance_squared(q) > best.distance_squared(q) {
                v
            } else {
                best
            }
        })
    };
    let a = far_from(p[0]);
    let b = far_from(a);
    let mut ball = Ball {
        center: (a + b) * 0.5,
        radius: a.distance(b) * 0.5,
    };
    for &v in &p {
        let d = v.distance(ball.center);
        if d > ball.radius {
            let radius = 0.5 * (ball.radius + d);
            ball.center += (v - ball.center) * ((radius - ball.radius) / d);
            ball.radius = radius;
        }
    }
    covering_sphere(points, ball.center.as_vec3())
}

/// The sphere at `center` whose f32 radius covers every point under f32 arithmetic;
/// [`ShapeError::NonFinite`] when the points are spread so far (beyond ~1e19) that the
/// squared radius overflows f32.
fn covering_sphere(points: &[Vec3], center: Vec3) -> Result<Sphere, ShapeError> {
    let r2 = points
        .iter()
        .map(|&p| (p - center).length_squared())
        .fold(0.0f32, f32::max);
    Sphere::new(center, radius_covering(r2))
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Ball {
    pub(crate) center: DVec3,
    /// Negative for the empty ball.
    pub(crate) radius: f64,
}

impl Ball {
    const EMPTY: Ball = Ball {
        center: DVec3::ZERO,
        radius: -1.0,
    };

    fn contains(&self, p: DVec3) -> bool {
        self.radius >= 0.0 && p.distance(self.center) <= self.radius * (1.0 + 1e-12) + 1e-300
    }
}

/// The smallest ball containing `p[..end]` with every point of `support` on its surface.
/// Points found outside move to the front of `p`, so the points that matter are tried
/// first in later passes.
pub(crate) fn mtf_ball(p: &mut [DVec3], end: usize, support: &mut Vec<DVec3>) -> Ball {
    let mut ball = ball_through(support);
    if support.len() == 4 {
        return ball;
    }
    for i in 0..end {
        if !ball.contains(p[i]) {
            support.push(p[i]);
            ball = mtf_ball(p, i, support);
            support.pop();
            p[..=i].rotate_right(1);
        }
    }
    ball
}

/// The smallest ball with all of `s` (0 to 4 points) on its surface; for degenerate sets
/// (no such ball is well defined) the smallest ball through the best-spread subset.
fn ball_through(s: &[DVec3]) -> Ball {
    match *s {
        [] => Ball::EMPTY,
        [a] => Ball {
            center: a,
            radius: 0.0,
        },
        [a, b] => Ball {
            center: (a + b) * 0.5,
            radius: a.distance(b) * 0.5,
        },
        [a, b, c] => circumball(a, b, c).unwrap_or_else(|| widest_pair(s)),
        [a, b, c, d] => circumsphere(a, b, c, d).unwrap_or_else(|| {
            // Coplanar: the circle through the three that give the largest one that
            // still holds the fourth, else the widest pair.
            [[a, b, c], [a, b, d], [a, c, d], [b, c, d]]
                .iter()
                .filter_map(|t| circumball(t[0], t[1], t[2]))
                .filter(|ball| s.iter().all(|&q| ball.contains(q)))
                .min_by(|x, y| x.radius.total_cmp(&y.radius))
                .unwrap_or_else(|| widest_pair(s))
        }),
        _ => unreachable!("support sets have at most 4 points"),
    }
}

fn widest_pair(s: &[DVec3]) -> Ball {
    let mut best = ball_through(&s[..1]);
    for (i, &a) in s.iter().enumerate() {
        for &b in &s[i + 1..] {
            let ball = ball_through(&[a, b]);
            if ball.radius > best.radius {
                best = ball;
            }
        }
    }
    // Grow to hold the rest (only reached for degenerate sets).
    let r = s
        .iter()
        .map(|&q| q.distance(best.center))
        .fold(best.radius, f64::max);
    Ball {
        center: best.center,
        radius: r,
    }
}

/// The circle through three points, as a ball centred in their plane.
fn circumball(a: DVec3, b: DVec3, c: DVec3) -> Option<Ball> {
    let (u, v) = (b - a, c - a);
    let w = u.cross(v);
    let w2 = w.length_squared();
    if w2 <= 1e-24 * u.length_squared() * v.length_squared() {
        return None; // collinear
    }
    let offset = (v.cross(w) * u.length_squared() + w.cross(u) * v.length_squared()) / (2.0 * w2);
    Some(Ball {
        center: a + offset,
        radius: offset.length(),
    })
}

fn circumsphere(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Option<Ball> {
    let (u, v, w) = (b - a, c - a, d - a);
    let det = u.dot(v.cross(w));
    if det.abs() <= 1e-12 * u.length() * v.length() * w.length() {
        return None; // coplanar
    }
    let offset = (v.cross(w) * u.length_squared()
        + w.cross(u) * v.length_squared()
        + u.cross(v) * w.length_squared())
        / (2.0 * det);
    Some(Ball {
        center: a + offset,
        radius: offset.length(),
    })
}

/// Fisher–Yates with a fixed SplitMix64 stream: Welzl's expected linear time needs a
/// random order, determinism needs the same one every time.
pub(crate) fn shuffle<T>(v: &mut [T]) {
    let mut rng = impact_rng::SplitMix64::new(0x2545_F491_4F6C_DD1D);
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i as u64 + 1) as usize);
    }
}
