//! GJK distance between two convex cores given by support maps (Gilbert, Johnson and
//! Keerthi 1988), with the closest-point-on-simplex steps of Ericson's RTCD 5.1.5 and
//! 5.1.6 in place of Johnson's sub-algorithm, as Box2D v3's `b2ShapeDistance` does in 2D.
//!
//! The simplex lives in the Minkowski difference `B − A`; each step moves to the point of
//! the current simplex closest to the origin, `v`, and adds the support point `w` of
//! `B − A` along `−v`. `|v|` is an upper bound on the distance and `v · w / |v|` a lower
//! bound, so stopping when they are within [`GJK_TOLERANCE`] × (size of both cores) of
//! each other bounds the error by that. It also stops when a support point repeats or
//! `|v|` stops decreasing (f32 has then nothing more to give), and after
//! [`GJK_MAX_ITERATIONS`] steps; all exits report the best simplex found, so the answer
//! is an upper bound on the true distance, never NaN.

// `!(x > 0.0)` and the like are deliberate: they also take the NaN branch, which
// `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::support::{Placed, SupportMap};
use glam::{Vec3, Vec3A};

/// The stopping gap between GJK's upper and lower distance bounds, relative to the sum of
/// both cores' extents (their diameters): 1e-5 is about 100 f32 ulps of a coordinate of
/// the size of the shapes, small against any contact or TOI tolerance.
pub const GJK_TOLERANCE: f32 = 1e-5;

/// The most GJK steps one query takes. A step adds one support point; boxes and k-DOP
/// polytopes (at most 48 vertices) converge in well under 20, and every exit keeps the
/// best simplex, so the cap only bounds the time of degenerate, flat-on-flat cases.
pub const GJK_MAX_ITERATIONS: u32 = 32;

/// One simplex vertex: the support points on a and b and their difference.
#[derive(Clone, Copy, Debug, Default)]
struct Vertex {
    a: Vec3A,
    b: Vec3A,
    w: Vec3A,
}

/// Up to four vertices with the barycentric weights of the closest point.
#[derive(Clone, Copy, Debug, Default)]
struct Simplex {
    v: [Vertex; 4],
    weight: [f32; 4],
    len: usize,
}

/// The outcome of [`gjk`], in the query frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GjkOutput {
    /// Closest point on core a.
    pub point_a: Vec3,
    /// Closest point on core b.
    pub point_b: Vec3,
    /// `|point_b − point_a|`; 0 when the cores overlap.
    pub distance: f32,
    /// Whether the cores overlap (or touch within the tolerance).
    pub overlap: bool,
}

/// Distance between core `a` (at the query frame's origin) and placed core `b`, to within `tol` ([`GJK_TOLERANCE`] × the sum of
/// the cores' extents); `hint` (any non-zero vector, e.g. the previous normal) seeds the
/// first search direction.
pub(crate) fn gjk<A: SupportMap, B: SupportMap>(
    a: &A,
    b: &Placed<B>,
    hint: Vec3,
    tol: f32,
) -> GjkOutput {
    let hint = Vec3A::from(hint);
    let mut dir = if hint.length_squared() > 0.0 && hint.is_finite() {
        hint
    } else {
        b.translation
    };
    if !(dir.length_squared() > 0.0) {
        dir = Vec3A::X;
    }
    let support = |d: Vec3A| {
        // Support of B − A along d.
        let pa = a.support(-d);
        let pb = b.support(d);
        Vertex {
            a: pa,
            b: pb,
            w: pb - pa,
        }
    };
    let mut s = Simplex {
        len: 1,
        ..Default::default()
    };
    s.v[0] = support(-dir);
    s.weight[0] = 1.0;
    let mut v = s.v[0].w;
    let mut overlap = false;
    for _ in 0..GJK_MAX_ITERATIONS {
        let vv = v.length_squared();
        if vv <= tol * tol {
            overlap = true;
            break;
        }
        let w = support(-v);
        let len = vv.sqrt();
        // Upper bound |v| minus lower bound v·w/|v|, times |v|.
        if vv - v.dot(w.w) <= (tol * len).max(1e-6 * vv) {
            break;
        }
        if s.v[..s.len].iter().any(|x| x.w == w.w) {
            break;
        }
        let saved = s;
        s.v[s.len] = w;
        s.len += 1;
        match s.solve() {
            None => {
                overlap = true;
                break;
            }
            Some(next) if next.length_squared() < vv => v = next,
            Some(_) => {
                s = saved;
                break;
            }
        }
    }
    let (point_a, point_b) = s.witnesses();
    GjkOutput {
        point_a: point_a.into(),
        point_b: point_b.into(),
        distance: if overlap { 0.0 } else { v.length() },
        overlap,
    }
}

impl Simplex {
    fn witnesses(&self) -> (Vec3A, Vec3A) {
        let mut pa = Vec3A::ZERO;
        let mut pb = Vec3A::ZERO;
        for k in 0..self.len {
            pa += self.v[k].a * self.weight[k];
            pb += self.v[k].b * self.weight[k];
        }
        (pa, pb)
    }

    /// Keeps the smallest face of the simplex holding its point closest to the origin,
    /// with that point's weights; returns the point, or `None` when the origin is inside
    /// the tetrahedron.
    fn solve(&mut self) -> Option<Vec3A> {
        let (sub, p) = self.closest()?;
        self.keep(sub);
        Some(p)
    }

    /// The smallest face holding the simplex's point closest to the origin and that
    /// point, the simplex unchanged; `None` when the origin is inside the tetrahedron.
    fn closest(&self) -> Option<(Sub, Vec3A)> {
        let w = |k: usize| self.v[k].w;
        let sub = match self.len {
            1 => VERTEX_0,
            2 => segment(w(0), w(1), [0, 1]),
            3 => triangle(w(0), w(1), w(2)),
            _ => tetrahedron(w(0), w(1), w(2), w(3))?,
        };
        let mut p = Vec3A::ZERO;
        for k in 0..sub.2 {
            p += self.v[sub.0[k]].w * sub.1[k];
        }
        Some((sub, p))
    }

    /// Keeps the face `sub` with its weights: a fixed copy of three vertices without
    /// branches (the slots past the face's count are unused).
    #[inline]
    fn keep(&mut self, (ids, weights, n): Sub) {
        let picked = ids.map(|k| self.v[k]);
        self.v[..3].copy_from_slice(&picked);
        self.weight = [weights[0], weights[1], weights[2], 0.0];
        self.len = n;
    }
}

/// Indices (into the vertices passed), weights and count of a sub-simplex.
type Sub = ([usize; 3], [f32; 3], usize);

/// The point a sub-simplex of `pts` stands for.
#[inline]
fn point_of(sub: &Sub, pts: &[Vec3A]) -> Vec3A {
    let mut p = Vec3A::ZERO;
    for k in 0..sub.2 {
        p += pts[sub.0[k]] * sub.1[k];
    }
    p
}

const VERTEX_0: Sub = ([0, 0, 0], [1.0, 0.0, 0.0], 1);

/// Closest point of segment `a–b` to the origin.
#[inline]
fn segment(a: Vec3A, b: Vec3A, id: [usize; 2]) -> Sub {
    let ab = b - a;
    let t = -a.dot(ab);
    let dd = ab.length_squared();
    if !(t > 0.0) {
        ([id[0], 0, 0], [1.0, 0.0, 0.0], 1)
    } else if t >= dd {
        ([id[1], 0, 0], [1.0, 0.0, 0.0], 1)
    } else {
        let u = t / dd;
        ([id[0], id[1], 0], [1.0 - u, u, 0.0], 2)
    }
}

/// Closest point of triangle `a b c` to the origin (RTCD 5.1.5, the query point at the
/// origin); indices 0, 1, 2 name a, b, c. A collinear triangle answers its best edge.
#[inline(always)]
fn triangle(a: Vec3A, b: Vec3A, c: Vec3A) -> Sub {
    let ab = b - a;
    let ac = c - a;
    let d1 = -ab.dot(a);
    let d2 = -ac.dot(a);
    if d1 <= 0.0 && d2 <= 0.0 {
        return VERTEX_0;
    }
    let d3 = -ab.dot(b);
    let d4 = -ac.dot(b);
    if d3 >= 0.0 && d4 <= d3 {
        return ([1, 0, 0], [1.0, 0.0, 0.0], 1);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return ([0, 1, 0], [1.0 - v, v, 0.0], 2);
    }
    let d5 = -ab.dot(c);
    let d6 = -ac.dot(c);
    if d6 >= 0.0 && d5 <= d6 {
        return ([2, 0, 0], [1.0, 0.0, 0.0], 1);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return ([0, 2, 0], [1.0 - w, w, 0.0], 2);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([1, 2, 0], [1.0 - w, w, 0.0], 2);
    }
    let denom = va + vb + vc;
    if denom > 0.0 && denom.is_finite() {
        let v = vb / denom;
        let w = vc / denom;
        return ([0, 1, 2], [1.0 - v - w, v, w], 3);
    }
    // Collinear (or rounding put the origin in no region): the best edge.
    let pts = [a, b, c];
    [
        segment(a, b, [0, 1]),
        segment(a, c, [0, 2]),
        segment(b, c, [1, 2]),
    ]
    .into_iter()
    .map(|e| (point_of(&e, &pts).length_squared(), e))
    .fold((f32::INFINITY, VERTEX_0), |best, e| {
        if e.0 < best.0 {
            e
        } else {
            best
        }
    })
    .1
}

/// Closest point of tetrahedron `a b c d` to the origin (RTCD 5.1.6): the best of the
/// faces the origin lies outside of; `None` when it is inside. `d` is GJK's newest
/// vertex, found beyond face `a b c` towards the origin, so the faces through `d` are
/// tried first and `a b c` only if rounding put the origin outside none of them. A flat
/// tetrahedron counts the origin as outside every face, so it answers its best face
/// rather than a false overlap.
fn tetrahedron(a: Vec3A, b: Vec3A, c: Vec3A, d: Vec3A) -> Option<Sub> {
    const FACES: [([usize; 3], usize); 4] = [
        ([0, 2, 3], 1),
        ([0, 3, 1], 2),
        ([1, 3, 2], 0),
        ([0, 1, 2], 3),
    ];
    let pts = [a, b, c, d];
    let mut best: Option<(f32, Sub)> = None;
    for (k, (id, opposite)) in FACES.into_iter().enumerate() {
        if k == 3 && best.is_some() {
            break;
        }
        let [p, q, r] = id.map(|k| pts[k]);
        let o = pts[opposite];
        let n = (q - p).cross(r - p);
        let sign_origin = -p.dot(n);
        let sign_opposite = (o - p).dot(n);
        // The flatness test only where the signs alone would skip the face.
        if !(sign_origin * sign_opposite < 0.0)
            && !(sign_opposite * sign_opposite
                <= 1e-10 * n.length_squared() * (o - p).length_squared())
        {
            continue;
        }
        let local = triangle(p, q, r);
        let sub = (local.0.map(|k| id[k]), local.1, local.2);
        let dist = point_of(&sub, &pts).length_squared();
        if best.is_none_or(|(bd, _)| dist < bd) {
            best = Some((dist, sub));
        }
    }
    best.map(|(_, sub)| sub)
}

/// How [`gjk_cast`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum CastEnd {
    /// The cores come within `target + tolerance` at `t`; at or above `target` in exact
    /// arithmetic (every advance keeps a separating plane `target` away).
    Hit,
    /// A separating plane stays `target` away for every later `t`, or the first `t`
    /// reaching it is past `t_max`.
    Miss,
    /// Within `target + tolerance` already at `t = 0` (the caller measures how deep).
    AtStart,
    /// Rounding stopped progress at `t` before the target (a conservative time).
    Stalled,
}

/// The outcome of [`gjk_cast`], in the query frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CastOutput {
    pub end: CastEnd,
    pub t: f32,
    pub point_a: Vec3A,
    pub point_b: Vec3A,
    pub iterations: u32,
}

/// The first `t ∈ [0, t_max]` at which placed core `b` moved by `t · r` comes within
/// `target` of core `a` (at the query frame's origin): GJK ray casting (van den Bergen 2004, as Box2D v3's `b2ShapeCast`), which is
/// conservative advancement on GJK's running lower bound: each support point gives a
/// plane separating the Minkowski difference from the origin, `t` advances to where that
/// plane is `target` away, and the simplex is kept, shifted with `b`, rather than
/// restarted (every shifted vertex is still a point of the moved difference).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gjk_cast<A: SupportMap, B: SupportMap>(
    a: &A,
    b: &Placed<B>,
    r: Vec3A,
    target: f32,
    tolerance: f32,
    t_max: f32,
    hint: Vec3A,
    max_iterations: u32,
) -> CastOutput {
    let mut dir = if hint.length_squared() > 0.0 && hint.is_finite() {
        hint
    } else {
        b.translation
    };
    if !(dir.length_squared() > 0.0) {
        dir = Vec3A::X;
    }
    // A vertex of the difference at t = 0; `w` is moved to the current t by the caller.
    let support = |d: Vec3A| {
        let pa = a.support(-d);
        let pb = b.support(d);
        Vertex {
            a: pa,
            b: pb,
            w: pb - pa,
        }
    };
    let mut t = 0.0f32;
    let mut s = Simplex {
        len: 1,
        ..Default::default()
    };
    s.v[0] = support(-dir);
    s.weight[0] = 1.0;
    let mut iterations = 0;
    let out = |end, t, s: &Simplex, iterations| {
        let (point_a, point_b) = s.witnesses();
        CastOutput {
            end,
            t,
            point_a,
            point_b: point_b + r * t,
            iterations,
        }
    };
    let limit = target + tolerance;
    let mut v = s.v[0].w;
    let mut vv = v.length_squared();
    while vv > limit * limit {
        if iterations >= max_iterations {
            return out(CastEnd::Stalled, t, &s, iterations);
        }
        iterations += 1;
        let len = vv.sqrt();
        let mut w = support(-v);
        let at_zero = w.w;
        w.w = at_zero + r * t;
        // Lowest point of the moved difference along v, times |v| (no normalisation).
        // Past the hit band the plane proves a gap and t advances to where it closes to
        // the target; within it, the simplex is refined until |v| settles whether this t
        // is already a hit.
        let along = v.dot(w.w);
        let advanced = along > limit * len;
        if advanced {
            // The approach rate along v, times |v|.
            let rate = -v.dot(r);
            if !(rate > 0.0) {
                return out(CastEnd::Miss, t, &s, iterations);
            }
            let next = t + (along - target * len) / rate;
            if !(next <= t_max) {
                return out(CastEnd::Miss, t_max, &s, iterations);
            }
            if !(next > t) {
                return out(CastEnd::Stalled, t, &s, iterations);
            }
            t = next;
            let shift = r * t;
            for x in &mut s.v[..s.len] {
                x.w = (x.b - x.a) + shift;
            }
            w.w = at_zero + shift;
        }
        let repeat = s.v[..s.len].iter().any(|x| x.a == w.a && x.b == w.b);
        if repeat && !advanced {
            return out(CastEnd::Stalled, t, &s, iterations);
        }
        // The simplex before this step is `s` cut back to `kept` vertices: the new one
        // goes past them and nothing else changes until a face is kept.
        let kept = s.len;
        if !repeat {
            s.v[s.len] = w;
            s.len += 1;
        }
        match s.closest() {
            // The origin inside the moved difference: only reachable through rounding
            // once t > 0, as every advance keeps the target's gap.
            None => {
                let end = if t == 0.0 {
                    CastEnd::AtStart
                } else {
                    CastEnd::Stalled
                };
                s.len = kept;
                return out(end, t, &s, iterations);
            }
            Some((sub, next)) => {
                let next_vv = next.length_squared();
                if !advanced && !(next_vv < vv) {
                    s.len = kept;
                    return out(CastEnd::Stalled, t, &s, iterations);
                }
                s.keep(sub);
                v = next;
                vv = next_vv;
            }
        }
    }
    let end = if t == 0.0 {
        CastEnd::AtStart
    } else {
        CastEnd::Hit
    };
    out(end, t, &s, iterations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::support::{BoxCore, Core};
    use crate::polytope::ConvexPolytope;
    use crate::Kdop;
    use glam::Mat3;
    use impact_rng::SplitMix64;

    fn point(rng: &mut SplitMix64) -> Vec3 {
        Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5
    }

    /// The box and polytope support maps that the polytope pairs are compiled with
    /// answer what the dispatch on the core answers, so a cast through them is the
    /// same cast, bit for bit, as through `Core`.
    #[test]
    fn cast_with_own_support_maps_matches_the_core_dispatch_bit_for_bit() {
        let mut rng = SplitMix64::new(77);
        let mut hits = 0;
        for _ in 0..2000 {
            let h = (point(&mut rng) + 0.6).abs();
            let points: Vec<Vec3> = (0..10).map(|_| point(&mut rng)).collect();
            let poly = ConvexPolytope::from_kdop(&Kdop::<18>::from_points(points).unwrap());
            let rotation = Mat3::from_quat(rng.next_rotation());
            let translation = point(&mut rng) * 6.0;
            let r = Vec3A::from(-translation + point(&mut rng));
            let cast = |a: &dyn Fn() -> CastOutput, b: &dyn Fn() -> CastOutput| {
                let (x, y) = (a(), b());
                assert_eq!(x.end, y.end);
                assert_eq!(x.t.to_bits(), y.t.to_bits());
                assert_eq!(x.iterations, y.iterations);
                for (p, q) in [(x.point_a, y.point_a), (x.point_b, y.point_b)] {
                    assert_eq!(
                        p.to_array().map(f32::to_bits),
                        q.to_array().map(f32::to_bits)
                    );
                }
                x.end == CastEnd::Hit
            };
            let own_bb = || {
                let b = Placed::new(BoxCore(h.into()), rotation, translation);
                gjk_cast(&BoxCore(h.into()), &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            let core_bb = || {
                let b = Placed::new(Core::Box(h), rotation, translation);
                gjk_cast(&Core::Box(h), &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            let own_bc = || {
                let b = Placed::new(&poly, rotation, translation);
                gjk_cast(&BoxCore(h.into()), &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            let core_bc = || {
                let b = Placed::new(Core::Convex(&poly), rotation, translation);
                gjk_cast(&Core::Box(h), &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            let own_cc = || {
                let b = Placed::new(&poly, rotation, translation);
                gjk_cast(&&poly, &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            let core_cc = || {
                let b = Placed::new(Core::Convex(&poly), rotation, translation);
                gjk_cast(&Core::Convex(&poly), &b, r, 0.01, 0.0025, 1.0, -r, 32)
            };
            hits += cast(&own_bb, &core_bb) as u32;
            hits += cast(&own_bc, &core_bc) as u32;
            hits += cast(&own_cc, &core_cc) as u32;
        }
        // Most casts aim at the other core: the comparison covers hits, not only misses.
        assert!(hits > 3000, "{hits} hits");
    }
}
