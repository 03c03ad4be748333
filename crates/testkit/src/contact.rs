//! References for contact tests that need no outside engine: f64 distances and depths
//! for the pairs whose closest features are easy to find another way, and exact
//! intersection tests for pairs with a convex polytope.

use glam::{DQuat, DVec3, Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Capsule, Obb, Pose};

use crate::search::golden_section;

/// Angle in radians between two unit vectors, accurate for small angles.
pub fn angle(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

/// An f64 reference for the pairs whose closest features are easy to find by a method
/// other than ours: capsule–capsule and capsule–box with the capsule's core segment
/// outside the other shape's core, by nested golden-section search over segment
/// parameters (the distance is convex in each), and for a capsule core entering a box
/// the least overlap over the box's 3 face normals and the 3 segment × edge axes, in
/// f64; and for a sphere or capsule outside a convex polytope the depth (no normal)
/// from the polytope's own exact distance functions. Returns the a→b normal (when known)
/// and the depth, or `None` for other pairs or when capsule cores intersect.
pub fn reference_f64(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> Option<(Option<DVec3>, f64)> {
    if let Some(depth) = convex_reference_depth(a, pa, b, pb) {
        return Some((None, depth));
    }
    let flip =
        |r: Option<(DVec3, f64)>, flip: bool| r.map(|(n, d)| (Some(if flip { -n } else { n }), d));
    match (a, b) {
        (Shape::Box { .. }, Shape::Capsule(_)) => flip(segment_reference(b, pb, a, pa), true),
        _ => flip(segment_reference(a, pa, b, pb), false),
    }
}

/// Depth of a sphere or capsule against a convex polytope: outside, from the polytope's
/// exact distance functions (written independently of the contact code); a capsule core
/// inside, by an f64 separating axis test over every edge (no deduplication).
fn convex_reference_depth(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> Option<f64> {
    let (Shape::Convex(c), other, op) = (match (a, b) {
        (Shape::Convex(_), _) => (a, b, pb),
        _ => (b, a, pa),
    }) else {
        return None;
    };
    let poly = c.transformed(if matches!(a, Shape::Convex(_)) {
        pa
    } else {
        pb
    });
    let (d2, r) = match other {
        Shape::Sphere(s) => (
            poly.distance_squared_to_point(op.transform_point(s.center)),
            s.radius,
        ),
        Shape::Capsule(k) => {
            let (p, q) = (op.transform_point(k.a), op.transform_point(k.b));
            let d2 = poly.distance_squared_to_segment(p, q);
            if d2 <= 1e-8 {
                return Some(segment_in_polytope_depth(&poly, p, q) + k.radius as f64);
            }
            (d2, k.radius)
        }
        _ => return None,
    };
    (d2 > 1e-8).then(|| r as f64 - (d2 as f64).sqrt())
}

/// Least overlap, in f64, of a segment entering a polytope over the face normals and the
/// segment × every edge (the faces of their Minkowski difference).
fn segment_in_polytope_depth(poly: &ConvexPolytope, p: Vec3, q: Vec3) -> f64 {
    let (p, q) = (p.as_dvec3(), q.as_dvec3());
    let v = poly.vertices();
    let mut axes: Vec<DVec3> = poly.faces().map(|f| f.normal.as_dvec3()).collect();
    for &[i, j] in poly.edges() {
        let e = (v[j as usize] - v[i as usize]).as_dvec3();
        let c = (q - p).cross(e);
        if c.length() > 1e-9 * e.length() * (q - p).length() {
            axes.push(c.normalize());
        }
    }
    axes.iter()
        .map(|&u| {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                    let d = x.as_dvec3().dot(u);
                    (l.min(d), h.max(d))
                });
            let (sp, sq) = (p.dot(u), q.dot(u));
            (hi - sp.min(sq)).min(sp.max(sq) - lo)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The segment references (capsule–capsule, capsule–box), see [`reference_f64`].
fn segment_reference(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> Option<(DVec3, f64)> {
    let seg = |s: &Shape, p: &Pose| match s {
        Shape::Capsule(c) => Some((
            p.transform_point(c.a).as_dvec3(),
            p.transform_point(c.b).as_dvec3(),
            c.radius as f64,
        )),
        _ => None,
    };
    match (a, b) {
        (Shape::Capsule(_), Shape::Capsule(_)) => {
            let (a0, a1, ra) = seg(a, pa)?;
            let (b0, b1, rb) = seg(b, pb)?;
            let f = |s: f64| {
                let x = a0.lerp(a1, s);
                let t = golden_section(|t| x.distance(b0.lerp(b1, t)));
                (x, b0.lerp(b1, t))
            };
            let s = golden_section(|s| {
                let (x, y) = f(s);
                x.distance(y)
            });
            let (x, y) = f(s);
            let d = y - x;
            (d.length() > 1e-6).then(|| (d.normalize(), ra + rb - d.length()))
        }
        (Shape::Capsule(_), Shape::Box { half_extents }) => {
            let (a0, a1, ra) = seg(a, pa)?;
            let h = half_extents.as_dvec3();
            let rot = dquat(pb.rotation);
            let centre = pb.translation.as_dvec3();
            let local = |p: DVec3| rot.inverse() * (p - centre);
            let (l0, l1) = (local(a0), local(a1));
            let dist = |s: f64| {
                let x = l0.lerp(l1, s);
                x.distance(x.clamp(-h, h))
            };
            let s = golden_section(dist);
            let x = l0.lerp(l1, s);
            let y = x.clamp(-h, h);
            let d = x - y;
            if d.length() > 1e-6 {
                // Normal from the capsule to the box, in the world.
                return Some((rot * (-d.normalize()), ra - d.length()));
            }
            // The core enters the box: the least overlap over the box's face normals
            // and the segment × edge directions (the face normals of the Minkowski
            // difference of a segment and a box).
            let seg = l1 - l0;
            let mut best = (DVec3::X, f64::INFINITY);
            for k in 0..3 {
                let e = DVec3::AXES[k];
                for u in [e, seg.cross(e)] {
                    if u.length() < 1e-9 {
                        continue;
                    }
                    let u = u.normalize();
                    let reach = h.dot(u.abs());
                    let (p0, p1) = (l0.dot(u), l1.dot(u));
                    // Pushing the capsule along +u or along -u.
                    for (n, depth) in [(u, reach - p0.min(p1)), (-u, p0.max(p1) + reach)] {
                        if depth < best.1 {
                            best = (n, depth);
                        }
                    }
                }
            }
            Some((rot * -best.0, best.1 + ra))
        }
        _ => None,
    }
}

/// Signed distance (surface to surface, f64) for capsule–capsule and capsule–box, by
/// golden-section search; `None` for other pairs. Negative values only mean
/// "intersecting" (their size is not the depth).
pub fn core_distance_f64(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> Option<f64> {
    let seg = |c: &Capsule, p: &Pose| {
        (
            p.transform_point(c.a).as_dvec3(),
            p.transform_point(c.b).as_dvec3(),
        )
    };
    match (a, b) {
        (Shape::Capsule(ca), Shape::Capsule(cb)) => {
            let (a0, a1) = seg(ca, pa);
            let (b0, b1) = seg(cb, pb);
            let inner = |x: DVec3| {
                let t = golden_section(|t| x.distance(b0.lerp(b1, t)));
                x.distance(b0.lerp(b1, t))
            };
            let s = golden_section(|s| inner(a0.lerp(a1, s)));
            Some(inner(a0.lerp(a1, s)) - ca.radius as f64 - cb.radius as f64)
        }
        (Shape::Capsule(c), Shape::Box { half_extents }) => {
            let (a0, a1) = seg(c, pa);
            let h = half_extents.as_dvec3();
            let rot = dquat(pb.rotation);
            let centre = pb.translation.as_dvec3();
            let (l0, l1) = (rot.inverse() * (a0 - centre), rot.inverse() * (a1 - centre));
            let dist = |s: f64| {
                let x = l0.lerp(l1, s);
                x.distance(x.clamp(-h, h))
            };
            let s = golden_section(dist);
            Some(dist(s) - c.radius as f64)
        }
        (Shape::Box { .. }, Shape::Capsule(_)) => core_distance_f64(b, pb, a, pa),
        _ => None,
    }
}

/// A rotation in f64, renormalised there.
pub fn dquat(q: Quat) -> DQuat {
    DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64).normalize()
}

/// The world-space polytope of a box or convex shape.
fn world_polytope(s: &Shape, p: &Pose) -> Option<ConvexPolytope> {
    match s {
        Shape::Convex(c) => Some(c.transformed(p)),
        Shape::Box { half_extents } => Some(ConvexPolytope::from_obb(&Obb {
            center: p.translation,
            half_extents: *half_extents,
            axes: p.rotation_matrix(),
        })),
        _ => None,
    }
}

/// Intersection of pairs with a convex polytope, exactly: two polytopes by an f64
/// separating axis test over every face normal and every edge × edge cross product (no
/// pruning, no deduplication); a sphere or capsule by the polytope's exact point and
/// segment distances (`ConvexPolytope::distance_squared_to_*`); a plane by its lowest
/// vertex. `None` when neither shape is a convex polytope.
pub fn convex_intersects(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> Option<bool> {
    if !matches!(a, Shape::Convex(_)) && !matches!(b, Shape::Convex(_)) {
        return None;
    }
    if let (Some(x), Some(y)) = (world_polytope(a, pa), world_polytope(b, pb)) {
        let (vx, vy) = (x.vertices(), y.vertices());
        let mut axes: Vec<DVec3> = x
            .faces()
            .chain(y.faces())
            .map(|f| f.normal.as_dvec3())
            .collect();
        for &[i, j] in x.edges() {
            for &[k, l] in y.edges() {
                let e1 = (vx[j as usize] - vx[i as usize]).as_dvec3();
                let e2 = (vy[l as usize] - vy[k as usize]).as_dvec3();
                let n = e1.cross(e2);
                if n.length() > 1e-9 * e1.length() * e2.length() {
                    axes.push(n.normalize());
                }
            }
        }
        let span = |v: &[Vec3], n: DVec3| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    let d = p.as_dvec3().dot(n);
                    (lo.min(d), hi.max(d))
                })
        };
        return Some(axes.iter().all(|&n| {
            let (l1, h1) = span(vx, n);
            let (l2, h2) = span(vy, n);
            l1 <= h2 && l2 <= h1
        }));
    }
    let (poly_shape, poly_pose, other, other_pose) = if matches!(a, Shape::Convex(_)) {
        (a, pa, b, pb)
    } else {
        (b, pb, a, pa)
    };
    let Shape::Convex(c) = poly_shape else {
        return None;
    };
    let poly = c.transformed(poly_pose);
    Some(match other {
        Shape::Sphere(s) => {
            let centre = other_pose.transform_point(s.center);
            poly.distance_squared_to_point(centre) <= s.radius * s.radius
        }
        Shape::Capsule(k) => {
            let (p, q) = (
                other_pose.transform_point(k.a),
                other_pose.transform_point(k.b),
            );
            poly.distance_squared_to_segment(p, q) <= k.radius * k.radius
        }
        Shape::Plane { normal, offset } => poly
            .vertices()
            .iter()
            .any(|v| normal.dot(*v) - offset <= 0.0),
        _ => return None,
    })
}
