//! A triangle clipped to a box (Sutherland–Hodgman in f64), for split candidates taken
//! from the part of a triangle inside a node ("perfect splits", Havran 2000).

use glam::{DVec3, Vec3};

/// Most corners: a triangle cut by six box faces has at most nine; repeated cuts on
/// nearly the same plane can add rounding slivers.
const CAP: usize = 16;

/// A convex polygon in f64 (a segment or a point for a zero-area triangle).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Polygon {
    pts: [DVec3; CAP],
    len: usize,
}

impl Polygon {
    /// The triangle `(a, b, c)`.
    pub(crate) fn triangle(t: [Vec3; 3]) -> Polygon {
        let mut pts = [DVec3::ZERO; CAP];
        for (p, v) in pts.iter_mut().zip(t) {
            *p = v.as_dvec3();
        }
        Polygon { pts, len: 3 }
    }

    /// Whether nothing is left.
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The box of the corners, `(min, max)`.
    pub(crate) fn bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for p in &self.pts[..self.len] {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }

    /// The part with `x[axis] <= s` (`keep_below`) or `x[axis] >= s`. If the cut would
    /// need more than the capacity, the polygon is kept whole (a superset).
    pub(crate) fn clipped(&self, axis: usize, s: f64, keep_below: bool) -> Polygon {
        let side = |p: &DVec3| if keep_below { s - p[axis] } else { p[axis] - s };
        let mut out = Polygon {
            pts: [DVec3::ZERO; CAP],
            len: 0,
        };
        let n = self.len;
        for i in 0..n {
            let (p, q) = (self.pts[i], self.pts[(i + 1) % n]);
            let (dp, dq) = (side(&p), side(&q));
            let mut push = |v: DVec3| {
                if out.len < CAP {
                    out.pts[out.len] = v;
                }
                out.len += 1;
            };
            if dp >= 0.0 {
                push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let mut x = p + (q - p) * (dp / (dp - dq));
                x[axis] = s;
                push(x);
            }
        }
        if out.len > CAP {
            return *self;
        }
        out
    }

    /// The part inside the box `[lo, hi]`, clipped only at the faces it crosses.
    pub(crate) fn clipped_to(&self, lo: DVec3, hi: DVec3) -> Polygon {
        let mut p = *self;
        for a in 0..3 {
            if !p.is_empty() && p.bounds().0[a] < lo[a] {
                p = p.clipped(a, lo[a], false);
            }
            if !p.is_empty() && p.bounds().1[a] > hi[a] {
                p = p.clipped(a, hi[a], true);
            }
        }
        p
    }

    /// The corners, in order.
    pub(crate) fn corners(&self) -> &[DVec3] {
        &self.pts[..self.len.min(CAP)]
    }
}
