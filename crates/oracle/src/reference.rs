//! f64 reference checks, independent of both the engine and parry3d: the third check where
//! the two disagree.
//!
//! * Sphere and capsule against anything: the distance from a point of the core segment
//!   to the other volume is convex along the segment, so a golden-section search finds its
//!   minimum; the point–volume distance is closed-form for spheres, boxes and capsules and
//!   an active-set enumeration over the half-spaces for k-DOPs.
//! * Polytope against polytope (AABB, OBB, k-DOP): the intersection of both half-space sets
//!   is non-empty iff some plane triple meets at a point inside every half-space.

use impact_narrow::{Kdop, Volume};
use impact_testkit::search::golden_section;

type V = [f64; 3];

fn v(x: glam::Vec3) -> V {
    [x.x as f64, x.y as f64, x.z as f64]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add_scaled(a: V, b: V, s: f64) -> V {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn lerp(a: V, b: V, s: f64) -> V {
    add_scaled(a, sub(b, a), s)
}
fn len(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// Unit-normal half-spaces `n · x <= d` of a polytope volume.
fn half_spaces(vol: &Volume) -> Option<Vec<(V, f64)>> {
    fn boxed(c: V, axes: [V; 3], h: V) -> Vec<(V, f64)> {
        let mut out = Vec::new();
        for i in 0..3 {
            let n = axes[i];
            out.push((n, dot(n, c) + h[i]));
            out.push(([-n[0], -n[1], -n[2]], -dot(n, c) + h[i]));
        }
        out
    }
    fn kdop<const K: usize>(k: &Kdop<K>) -> Vec<(V, f64)> {
        let mut out = Vec::new();
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let a = v(Kdop::<K>::axis(i));
            let l = len(a);
            let n = [a[0] / l, a[1] / l, a[2] / l];
            out.push((n, k.max(i) as f64 / l));
            out.push(([-n[0], -n[1], -n[2]], -(k.min(i) as f64) / l));
        }
        out
    }
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    Some(match vol {
        Volume::Aabb(b) => boxed(v(b.center()), id, v(b.half_extents())),
        Volume::Obb(b) => boxed(
            v(b.center),
            [v(b.axes.x_axis), v(b.axes.y_axis), v(b.axes.z_axis)],
            v(b.half_extents),
        ),
        Volume::Kdop6(k) => kdop(k),
        Volume::Kdop14(k) => kdop(k),
        Volume::Kdop18(k) => kdop(k),
        Volume::Kdop26(k) => kdop(k),
        _ => return None,
    })
}

fn scale_of(planes: &[(V, f64)]) -> f64 {
    planes.iter().map(|p| p.1.abs()).fold(1e-30, f64::max)
}

fn feasible(planes: &[(V, f64)], x: V, tol: f64) -> bool {
    planes.iter().all(|(n, d)| dot(*n, x) <= d + tol)
}

/// Distance from `p` to the polytope `∩ {n·x <= d}`: the closest point lies on a face, an
/// edge or a vertex, each the projection of `p` onto the intersection of 1, 2 or 3 planes;
/// the nearest feasible candidate is the answer.
fn point_polytope_distance(p: V, planes: &[(V, f64)]) -> f64 {
    let tol = 1e-9 * scale_of(planes).max(len(p));
    if feasible(planes, p, 0.0) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    let mut consider = |x: V| {
        if feasible(planes, x, tol) {
            best = best.min(len(sub(x, p)));
        }
    };
    // The closest face, edge or vertex has at least one plane that `p` violates, so the
    // first plane of every candidate is a violated one.
    let n = planes.len();
    let violated: Vec<usize> = (0..n)
        .filter(|&i| dot(planes[i].0, p) > planes[i].1)
        .collect();
    for &i in &violated {
        let (a, d) = planes[i];
        consider(add_scaled(p, a, d - dot(a, p)));
        for j in 0..n {
            if j == i {
                continue;
            }
            let (b, e) = planes[j];
            let dir = cross(a, b);
            if dot(dir, dir) < 1e-18 {
                continue;
            }
            // The point of the line a·x = d, b·x = e nearest p: x = p + α a + β b.
            let (aa, ab, bb) = (dot(a, a), dot(a, b), dot(b, b));
            let (ra, rb) = (d - dot(a, p), e - dot(b, p));
            let det = aa * bb - ab * ab;
            let alpha = (ra * bb - rb * ab) / det;
            let beta = (rb * aa - ra * ab) / det;
            consider(add_scaled(add_scaled(p, a, alpha), b, beta));
            for (l, &(c, f)) in planes.iter().enumerate().skip(j + 1) {
                if l == i {
                    continue;
                }
                let det = dot(a, cross(b, c));
                if det.abs() < 1e-9 {
                    continue;
                }
                // x = (d (b×c) + e (c×a) + f (a×b)) / det.
                let x = add_scaled(
                    add_scaled(
                        add_scaled([0.0; 3], cross(b, c), d / det),
                        cross(c, a),
                        e / det,
                    ),
                    dir,
                    f / det,
                );
                consider(x);
            }
        }
    }
    best
}

/// Distance from a point to the volume (0 inside).
fn point_distance(p: V, vol: &Volume) -> f64 {
    match vol {
        Volume::Sphere(s) => (len(sub(p, v(s.center))) - s.radius as f64).max(0.0),
        Volume::Aabb(b) => box_excess(sub(p, v(b.center())), v(b.half_extents())),
        Volume::Obb(b) => {
            let d = sub(p, v(b.center));
            let local = [
                dot(d, v(b.axes.x_axis)),
                dot(d, v(b.axes.y_axis)),
                dot(d, v(b.axes.z_axis)),
            ];
            box_excess(local, v(b.half_extents))
        }
        Volume::Capsule(c) => {
            let (a, b) = (v(c.a), v(c.b));
            let ab = sub(b, a);
            let l2 = dot(ab, ab);
            let t = if l2 > 0.0 {
                (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (len(sub(p, lerp(a, b, t))) - c.radius as f64).max(0.0)
        }
        other => point_polytope_distance(p, &half_spaces(other).unwrap()),
    }
}

fn box_excess(local: V, h: V) -> f64 {
    let e = [
        (local[0].abs() - h[0]).max(0.0),
        (local[1].abs() - h[1]).max(0.0),
        (local[2].abs() - h[2]).max(0.0),
    ];
    len(e)
}

/// The f64 distance (0 when overlapping) when one volume is a sphere or capsule.
pub fn distance(a: &Volume, b: &Volume) -> Option<f64> {
    let (core, radius, other) = match (a, b) {
        (Volume::Sphere(s), o) | (o, Volume::Sphere(s)) => {
            ((v(s.center), v(s.center)), s.radius, o)
        }
        (Volume::Capsule(c), o) | (o, Volume::Capsule(c)) => ((v(c.a), v(c.b)), c.radius, o),
        _ => return None,
    };
    let r = radius as f64;
    let f = |s: f64| point_distance(lerp(core.0, core.1, s), other);
    let mut best = f(0.0).min(f(1.0));
    // The distance is convex along the core segment.
    if core.0 != core.1 && best > r {
        best = best.min(f(golden_section(f)));
    }
    Some((best - r).max(0.0))
}

/// Exact (f64) overlap verdict for any pair.
pub fn overlaps(a: &Volume, b: &Volume) -> bool {
    if let Some(d) = distance(a, b) {
        return d == 0.0;
    }
    let mut planes = half_spaces(a).unwrap();
    planes.extend(half_spaces(b).unwrap());
    let tol = 1e-9 * scale_of(&planes);
    let n = planes.len();
    for i in 0..n {
        for j in i + 1..n {
            for l in j + 1..n {
                let ((pa, d), (pb, e), (pc, f)) = (planes[i], planes[j], planes[l]);
                let det = dot(pa, cross(pb, pc));
                if det.abs() < 1e-9 {
                    continue;
                }
                let x = add_scaled(
                    add_scaled(
                        add_scaled([0.0; 3], cross(pb, pc), d / det),
                        cross(pc, pa),
                        e / det,
                    ),
                    cross(pa, pb),
                    f / det,
                );
                if feasible(&planes, x, tol) {
                    return true;
                }
            }
        }
    }
    false
}

/// The f64 ray cast against a polytope volume (AABB, OBB, k-DOP) by clipping the ray
/// against each half-space; `None` for other kinds. The inner option is hit (entry `t`,
/// 0 when starting inside) or miss.
pub fn ray_cast(
    vol: &Volume,
    origin: glam::Vec3,
    dir: glam::Vec3,
    max_t: f32,
) -> Option<Option<f64>> {
    let planes = half_spaces(vol)?;
    let (o, d) = (v(origin), v(dir));
    let (mut enter, mut exit) = (0.0f64, max_t as f64);
    for (n, off) in planes {
        let denom = dot(n, d);
        let num = off - dot(n, o);
        if denom.abs() < 1e-300 {
            if num < 0.0 {
                return Some(None);
            }
        } else if denom > 0.0 {
            exit = exit.min(num / denom);
        } else {
            enter = enter.max(num / denom);
        }
    }
    Some((enter <= exit).then_some(enter))
}
