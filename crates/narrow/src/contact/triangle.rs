//! Primitive–triangle contacts: sphere, capsule, box and convex polytope against one
//! triangle, the building block of mesh and heightfield contacts.
//!
//! The triangle is two-sided and has no thickness. Rounded shapes (sphere, capsule) use
//! exact closest points between their core and the triangle while the core is outside
//! it, and a separating-axis test over the faces of the core ⊕ triangle Minkowski sum
//! when the core touches it. Boxes and polytopes run the separating-axis test (triangle
//! normal, hull face normals, hull edge × triangle edge) and clip: the incident hull
//! face against the triangle's prism when the triangle is the reference face, the
//! triangle against the hull face's side planes when a hull face is.
//!
//! Every contact also says which triangle feature it is on ([`TriangleFeature`]), which
//! is what internal-edge handling in a mesh needs; [`shape_triangle_face`] recomputes a
//! contact with the triangle's front normal imposed, keeping only points over the
//! triangle itself.

use super::feature::{edge, face, pair, vertex, WHOLE};
use super::sat::{EDGE_AXIS_MIN_SIN, FACE_PREFERENCE};
use super::{Manifold, Shape, PARALLEL_SIN};
use crate::distance::closest_points_segments;
use crate::polytope::ConvexPolytope;
use crate::Pose;
use glam::Vec3;
use smallvec::SmallVec;

/// The feature of the triangle a contact lies on. Corners are numbered as given; edge
/// `k` runs from corner `k` to corner `k + 1` (mod 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriangleFeature {
    /// The interior: the normal is the triangle's (front or back) normal.
    Face,
    /// Edge `k`.
    Edge(u8),
    /// Corner `k`.
    Vertex(u8),
}

/// A contact with a triangle: the manifold (normal from the shape to the triangle,
/// world space) and the triangle feature it lies on.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleContact {
    /// The manifold, as [`contact`](super::contact) reports it.
    pub manifold: Manifold,
    /// Where on the triangle the contact is.
    pub feature: TriangleFeature,
}

/// The front normal `(b − a) × (c − a)` normalised; zero for a zero-area triangle.
#[inline]
fn front_normal(t: &[Vec3; 3]) -> Vec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()
}

/// A length for tolerances: the triangle's longest edge plus the shape's reach.
#[inline]
fn size_of(t: &[Vec3; 3], reach: f32) -> f32 {
    let e = (t[1] - t[0])
        .length()
        .max((t[2] - t[1]).length())
        .max((t[0] - t[2]).length());
    e.max(reach).max(f32::MIN_POSITIVE)
}

/// The contact between `shape` at `pose` and the triangle `tri` (world space), or
/// `None` when they are further apart than `margin` (negative or NaN counts as 0). The
/// normal points from the shape to the triangle. Planes have no triangle contact.
///
/// ```
/// use impact_narrow::contact::triangle::{shape_triangle, TriangleFeature};
/// use impact_narrow::contact::Shape;
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
/// let c = shape_triangle(&ball, &Pose::from_translation(Vec3::new(0.2, 0.2, 0.4)), &tri, 0.0).unwrap();
/// assert_eq!(c.feature, TriangleFeature::Face);
/// assert!((c.manifold.normal - -Vec3::Z).length() < 1e-6);
/// assert!((c.manifold.points[0].distance + 0.1).abs() < 1e-6);
/// ```
pub fn shape_triangle(
    shape: &Shape,
    pose: &Pose,
    tri: &[Vec3; 3],
    margin: f32,
) -> Option<TriangleContact> {
    let margin = if margin > 0.0 { margin } else { 0.0 };
    match shape {
        Shape::Sphere(s) => {
            let c = pose.transform_point(s.center);
            rounded(c, c, s.radius, tri, margin)
        }
        Shape::Capsule(k) => rounded(
            pose.transform_point(k.a),
            pose.transform_point(k.b),
            k.radius,
            tri,
            margin,
        ),
        Shape::Box { half_extents } => {
            let hull = BoxHull::new(*half_extents);
            hull_triangle(&hull, pose, tri, margin)
        }
        Shape::Convex(p) => hull_triangle(&PolyHull(p), pose, tri, margin),
        Shape::Plane { .. } => None,
    }
}

/// The contact of `shape` with the triangle's face alone, along its front normal
/// `(b − a) × (c − a)`: the normal is minus that normal (the shape is pushed out of the
/// front side) and only points over the triangle (inside its prism) within `margin` are
/// kept. `None` when no such point is left, for zero-area triangles and for planes.
///
/// This is the contact a mesh uses when an edge or vertex normal is not allowed there
/// (see `impact_accel::contact`): points are recomputed along the face normal, never
/// carried over from the rejected normal.
///
/// ```
/// use impact_narrow::contact::triangle::shape_triangle_face;
/// use impact_narrow::contact::Shape;
/// use impact_narrow::Pose;
/// use glam::Vec3;
/// let tri = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0)];
/// let cube = Shape::cuboid(Vec3::splat(0.25)).unwrap();
/// let m = shape_triangle_face(&cube, &Pose::from_translation(Vec3::new(0.5, 0.5, 0.24)), &tri, 0.0).unwrap();
/// assert_eq!(m.normal, -Vec3::Z);
/// assert_eq!(m.points.len(), 4);
/// ```
pub fn shape_triangle_face(
    shape: &Shape,
    pose: &Pose,
    tri: &[Vec3; 3],
    margin: f32,
) -> Option<Manifold> {
    let margin = if margin > 0.0 { margin } else { 0.0 };
    let n = front_normal(tri);
    if n == Vec3::ZERO {
        return None;
    }
    let mut m = Manifold::with_normal(-n);
    match shape {
        Shape::Sphere(s) => {
            let c = pose.transform_point(s.center);
            let mut seg = [c, c];
            if clip_segment_to_prism(&mut seg, tri, n) {
                let d = (c - tri[0]).dot(n) - s.radius;
                if d <= margin {
                    m.push(c - n * (s.radius + 0.5 * d), d, pair(WHOLE, face(0)));
                }
            }
        }
        Shape::Capsule(k) => {
            let (p, q) = (pose.transform_point(k.a), pose.transform_point(k.b));
            let mut seg = [p, q];
            if clip_segment_to_prism(&mut seg, tri, n) {
                let lying = (q - p).dot(n).abs() <= PARALLEL_SIN * (q - p).length();
                let ends: SmallVec<[(Vec3, u16); 2]> = if lying {
                    [(seg[0], edge(0)), (seg[1], edge(1))].into_iter().collect()
                } else {
                    let low = if (seg[0] - seg[1]).dot(n) <= 0.0 {
                        0
                    } else {
                        1
                    };
                    [(seg[low], vertex(low as u16))].into_iter().collect()
                };
                for (x, f) in ends {
                    let d = (x - tri[0]).dot(n) - k.radius;
                    if d <= margin {
                        m.push(x - n * (k.radius + 0.5 * d), d, pair(f, face(0)));
                    }
                }
            }
        }
        Shape::Box { half_extents } => {
            let hull = BoxHull::new(*half_extents);
            hull_face_contact(&hull, pose, tri, n, margin, &mut m);
        }
        Shape::Convex(p) => hull_face_contact(&PolyHull(p), pose, tri, n, margin, &mut m),
        Shape::Plane { .. } => return None,
    }
    m.non_empty()
}

/// Cuts the segment to the triangle's prism (the three side planes through its edges,
/// perpendicular to the face); `false` when nothing is left.
fn clip_segment_to_prism(seg: &mut [Vec3; 2], t: &[Vec3; 3], n: Vec3) -> bool {
    let size = size_of(t, 0.0);
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let out = (b - a).cross(n);
        let len = out.length();
        if len == 0.0 {
            continue;
        }
        let out = out / len;
        // Closed: a point on the edge itself is kept, within rounding of the size.
        let tol = 1e-6 * size;
        let (d0, d1) = ((seg[0] - a).dot(out) - tol, (seg[1] - a).dot(out) - tol);
        match (d0 > 0.0, d1 > 0.0) {
            (true, true) => return false,
            (false, false) => {}
            (true, false) => seg[0] = seg[0] + (seg[1] - seg[0]) * (d0 / (d0 - d1)),
            (false, true) => seg[1] = seg[0] + (seg[1] - seg[0]) * (d0 / (d0 - d1)),
        }
    }
    true
}

/// Closest point on the triangle to `p` and the feature it lies on (Ericson, Real-Time
/// Collision Detection, 5.1.5), for any triangle including zero-area ones.
fn closest_on_triangle(p: Vec3, t: &[Vec3; 3]) -> (Vec3, TriangleFeature) {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, TriangleFeature::Vertex(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, TriangleFeature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, TriangleFeature::Edge(0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, TriangleFeature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, TriangleFeature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, TriangleFeature::Edge(1));
    }
    let denom = va + vb + vc;
    if !(denom > 0.0) {
        // Zero area with p over no edge region: the nearest corner.
        let k = (0..3)
            .min_by(|&i, &j| {
                t[i].distance_squared(p)
                    .total_cmp(&t[j].distance_squared(p))
            })
            .unwrap_or(0);
        return (t[k], TriangleFeature::Vertex(k as u8));
    }
    let (v, w) = (vb / denom, vc / denom);
    (a + ab * v + ac * w, TriangleFeature::Face)
}

/// Closest points of the segment `[p, q]` and the triangle: (squared distance, point on
/// the segment, its parameter, point on the triangle, triangle feature). A segment that
/// crosses the triangle has distance 0.
fn segment_triangle_closest(
    p: Vec3,
    q: Vec3,
    t: &[Vec3; 3],
    n: Vec3,
) -> (f32, Vec3, f32, Vec3, TriangleFeature) {
    let mut best = {
        let (x, f) = closest_on_triangle(p, t);
        (p.distance_squared(x), p, 0.0, x, f)
    };
    if p == q {
        return best;
    }
    let (x, f) = closest_on_triangle(q, t);
    let d2 = q.distance_squared(x);
    if d2 < best.0 {
        best = (d2, q, 1.0, x, f);
    }
    for k in 0..3 {
        let (s, u, cs, ct) = closest_points_segments(p, q, t[k], t[(k + 1) % 3]);
        let d2 = cs.distance_squared(ct);
        if d2 < best.0 {
            let f = if u <= 0.0 {
                TriangleFeature::Vertex(k as u8)
            } else if u >= 1.0 {
                TriangleFeature::Vertex(((k + 1) % 3) as u8)
            } else {
                TriangleFeature::Edge(k as u8)
            };
            best = (d2, cs, s, ct, f);
        }
    }
    // A segment piercing the interior.
    if n != Vec3::ZERO {
        let (dp, dq) = ((p - t[0]).dot(n), (q - t[0]).dot(n));
        if (dp <= 0.0) != (dq <= 0.0) {
            let s = dp / (dp - dq);
            let x = p + (q - p) * s;
            let (y, f) = closest_on_triangle(x, t);
            if f == TriangleFeature::Face && x.distance_squared(y) <= best.0 {
                best = (0.0, x, s, y, f);
            }
        }
    }
    best
}

/// Sphere (`p == q`) or capsule core `[p, q]` with radius `r` against the triangle.
fn rounded(p: Vec3, q: Vec3, r: f32, t: &[Vec3; 3], margin: f32) -> Option<TriangleContact> {
    let n = front_normal(t);
    let size = size_of(t, r + p.distance(q));
    let (d2, x, s, y, feature) = segment_triangle_closest(p, q, t, n);
    let reach = r + margin;
    if !(d2 <= reach * reach) {
        return None;
    }
    let d = d2.sqrt();
    let capsule = p != q;
    let shape_feature = |s: f32| {
        if !capsule {
            WHOLE
        } else if s <= 0.0 {
            vertex(0)
        } else if s >= 1.0 {
            vertex(1)
        } else {
            edge(0)
        }
    };
    let tri_feature = |f: TriangleFeature| match f {
        TriangleFeature::Face => face(0),
        TriangleFeature::Edge(k) => edge(k as u16),
        TriangleFeature::Vertex(k) => vertex(k as u16),
    };
    if d > 1e-6 * size {
        let u = (y - x) / d;
        let distance = d - r;
        // A capsule lying on the face: the two ends of its part over the triangle.
        if capsule
            && feature == TriangleFeature::Face
            && (q - p).dot(n).abs() <= PARALLEL_SIN * (q - p).length()
        {
            let mut seg = [p, q];
            if clip_segment_to_prism(&mut seg, t, n) {
                let mut m = Manifold::with_normal(u);
                let side = -u.dot(n).signum();
                for (k, e) in seg.iter().enumerate() {
                    let de = (*e - t[0]).dot(n) * side - r;
                    if de <= margin {
                        m.push(*e + u * (r + 0.5 * de), de, pair(edge(k as u16), face(0)));
                    }
                }
                if m.deepest().is_some_and(|m| m <= distance + 1e-5 * size) {
                    return Some(TriangleContact {
                        manifold: m,
                        feature,
                    });
                }
            }
        }
        if !(distance <= margin) {
            return None;
        }
        let mut m = Manifold::with_normal(u);
        m.push(
            x + u * (r + 0.5 * distance),
            distance,
            pair(shape_feature(s), tri_feature(feature)),
        );
        return Some(TriangleContact {
            manifold: m,
            feature,
        });
    }
    // The core touches the triangle: least overlap over the Minkowski sum's faces.
    let verts = [p, q];
    let dirs = [q - p];
    let axis = best_axis(
        &verts[..if capsule { 2 } else { 1 }],
        std::iter::empty(),
        &dirs[..if capsule { 1 } else { 0 }],
        t,
        n,
        margin + r,
        size,
        true,
    )?
    .0;
    let u = axis.normal;
    let distance = axis.sep - r;
    if !(distance <= margin) {
        return None;
    }
    let (core, feature, sf) = match axis.kind {
        Axis::TriFace => {
            if capsule && (q - p).dot(n).abs() <= PARALLEL_SIN * (q - p).length() {
                let mut seg = [p, q];
                if clip_segment_to_prism(&mut seg, t, n) {
                    let mut m = Manifold::with_normal(u);
                    for (k, e) in seg.iter().enumerate() {
                        let de = (t[0] - *e).dot(u) - r;
                        if de <= margin {
                            m.push(*e + u * (r + 0.5 * de), de, pair(edge(k as u16), face(0)));
                        }
                    }
                    if m.deepest().is_some_and(|m| m <= distance + 1e-5 * size) {
                        return Some(TriangleContact {
                            manifold: m,
                            feature: TriangleFeature::Face,
                        });
                    }
                }
            }
            let k = if (q - p).dot(u) >= 0.0 { 1 } else { 0 };
            (verts[k], TriangleFeature::Face, shape_feature(k as f32))
        }
        Axis::Edge { tri_edge, .. } => {
            let (s, _, cs, _) = closest_points_segments(p, q, t[tri_edge], t[(tri_edge + 1) % 3]);
            (cs, TriangleFeature::Edge(tri_edge as u8), shape_feature(s))
        }
        Axis::InPlane { tri_edge } => {
            let k = if (q - p).dot(u) >= 0.0 { 1 } else { 0 };
            (
                verts[k],
                TriangleFeature::Edge(tri_edge as u8),
                shape_feature(k as f32),
            )
        }
        Axis::HullFace(_) => (x, feature, shape_feature(s)),
    };
    let mut m = Manifold::with_normal(u);
    m.push(
        core + u * (r + 0.5 * distance),
        distance,
        pair(sf, tri_feature(feature)),
    );
    Some(TriangleContact {
        manifold: m,
        feature,
    })
}

/// A convex hull in its own frame, as the separating-axis test sees it.
trait Hull {
    fn verts(&self) -> &[Vec3];
    fn faces(&self) -> impl Iterator<Item = (Vec3, f32, &[u8])>;
    fn edge_dirs(&self) -> &[Vec3];
    fn edges(&self) -> &[[u8; 2]];
}

/// Box corners: bit `k` of the index set = `+h` on axis `k`, as the feature ids number
/// them.
struct BoxHull {
    v: [Vec3; 8],
    h: Vec3,
}

/// Box faces in feature order (face `2k + 1` is `+k`), corners counter-clockwise seen
/// from outside.
const BOX_FACES: [[u8; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

const BOX_EDGES: [[u8; 2]; 12] = [
    [0, 1],
    [2, 3],
    [4, 5],
    [6, 7],
    [0, 2],
    [1, 3],
    [4, 6],
    [5, 7],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

const BOX_DIRS: [Vec3; 3] = [Vec3::X, Vec3::Y, Vec3::Z];

impl BoxHull {
    fn new(h: Vec3) -> BoxHull {
        let v = std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 != 0 { h.x } else { -h.x },
                if i & 2 != 0 { h.y } else { -h.y },
                if i & 4 != 0 { h.z } else { -h.z },
            )
        });
        BoxHull { v, h }
    }
}

impl Hull for BoxHull {
    fn verts(&self) -> &[Vec3] {
        &self.v
    }
    fn faces(&self) -> impl Iterator<Item = (Vec3, f32, &[u8])> {
        BOX_FACES.iter().enumerate().map(|(i, f)| {
            let k = i / 2;
            let mut n = Vec3::ZERO;
            n[k] = if i % 2 == 1 { 1.0 } else { -1.0 };
            (n, self.h[k], &f[..])
        })
    }
    fn edge_dirs(&self) -> &[Vec3] {
        &BOX_DIRS
    }
    fn edges(&self) -> &[[u8; 2]] {
        &BOX_EDGES
    }
}

struct PolyHull<'a>(&'a ConvexPolytope);

impl Hull for PolyHull<'_> {
    fn verts(&self) -> &[Vec3] {
        self.0.vertices()
    }
    fn faces(&self) -> impl Iterator<Item = (Vec3, f32, &[u8])> {
        self.0.faces().map(|f| (f.normal, f.offset, f.vertices))
    }
    fn edge_dirs(&self) -> &[Vec3] {
        self.0.edge_directions()
    }
    fn edges(&self) -> &[[u8; 2]] {
        self.0.edges()
    }
}

/// Which kind of axis separates least.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Axis {
    /// The triangle's normal.
    TriFace,
    /// Hull face `i`.
    HullFace(usize),
    /// Hull edge direction `hull_dir` × triangle edge `tri_edge`.
    Edge { hull_dir: usize, tri_edge: usize },
    /// Triangle edge × triangle normal (only for a point or segment core, whose
    /// Minkowski sum with a triangle can be flat).
    InPlane { tri_edge: usize },
}

/// The best separating axis: its direction (from the hull to the triangle), its
/// separation (negative: overlap) and kind.
#[derive(Clone, Copy, Debug)]
struct BestAxis {
    normal: Vec3,
    sep: f32,
    kind: Axis,
}

#[inline]
fn project(points: &[Vec3], u: Vec3) -> (f32, f32) {
    points
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
            let d = p.dot(u);
            (lo.min(d), hi.max(d))
        })
}

/// The separating-axis test of a hull (`verts`, `faces`, edge directions `dirs`) and
/// the triangle `t` with normal `n`, all in one frame; `None` when some axis separates
/// them by more than `limit`. `in_plane` (for a point or segment core) adds the
/// triangle edge × normal axes and drops the face preference. With a
/// face axis kept over a shallower edge pair by the face preference, that edge pair
/// comes second: it is the contact when the face's clipped points do not reach the
/// face's depth.
#[allow(clippy::too_many_arguments)]
fn best_axis<'a>(
    verts: &[Vec3],
    faces: impl Iterator<Item = (Vec3, f32, &'a [u8])>,
    dirs: &[Vec3],
    t: &[Vec3; 3],
    n: Vec3,
    limit: f32,
    size: f32,
    in_plane: bool,
) -> Option<(BestAxis, Option<BestAxis>)> {
    let mut face_best: Option<BestAxis> = None;
    if n != Vec3::ZERO {
        let d = n.dot(t[0]);
        let (lo, hi) = project(verts, n);
        let (front, back) = (lo - d, d - hi);
        let (sep, normal) = if front >= back {
            (front, -n)
        } else {
            (back, n)
        };
        if !(sep <= limit) {
            return None;
        }
        face_best = Some(BestAxis {
            normal,
            sep,
            kind: Axis::TriFace,
        });
    }
    // Hull faces lose exact ties to the triangle face (resting on a floor both are the
    // same plane), and win only by more than rounding.
    let tie = 1e-5 * size;
    for (i, (m, offset, _)) in faces.enumerate() {
        let (lo, _) = project(t, m);
        let sep = lo - offset;
        if !(sep <= limit) {
            return None;
        }
        if face_best.is_none_or(|b| sep > b.sep + tie) {
            face_best = Some(BestAxis {
                normal: m,
                sep,
                kind: Axis::HullFace(i),
            });
        }
    }
    let mut edge_best: Option<BestAxis> = None;
    let centre = (t[0] + t[1] + t[2]) / 3.0;
    let hull_centre = verts.iter().copied().sum::<Vec3>() / verts.len().max(1) as f32;
    let mut consider = |u: Vec3, kind: Axis| -> bool {
        let (hl, hh) = project(verts, u);
        let (tl, th) = project(t, u);
        let (a, b) = (tl - hh, hl - th);
        let (sep, normal) = if a > b || (a == b && (centre - hull_centre).dot(u) >= 0.0) {
            (a, u)
        } else {
            (b, -u)
        };
        if !(sep <= limit) {
            return false;
        }
        if edge_best.is_none_or(|e| sep > e.sep) {
            edge_best = Some(BestAxis { normal, sep, kind });
        }
        true
    };
    for k in 0..3 {
        let te = t[(k + 1) % 3] - t[k];
        for (j, &hd) in dirs.iter().enumerate() {
            let c = hd.cross(te);
            let len = c.length();
            if !(len > EDGE_AXIS_MIN_SIN * hd.length() * te.length()) {
                continue;
            }
            if !consider(
                c / len,
                Axis::Edge {
                    hull_dir: j,
                    tri_edge: k,
                },
            ) {
                return None;
            }
        }
        if in_plane && n != Vec3::ZERO {
            let c = te.cross(n);
            let len = c.length();
            if len > 0.0 && !consider(c / len, Axis::InPlane { tri_edge: k }) {
                return None;
            }
        }
    }
    match (face_best, edge_best) {
        (Some(f), Some(e)) => {
            // The preference keeps resting hulls on their faces; a rounded core (whose
            // contact has one point either way) takes the exact least overlap.
            let preference = if in_plane {
                0.0
            } else {
                (FACE_PREFERENCE - 1.0) * e.sep.abs().min(0.05 * size)
            };
            let beats = e.sep > f.sep + preference + tie;
            Some(if beats {
                (e, None)
            } else {
                (f, (e.sep > f.sep).then_some(e))
            })
        }
        (f, e) => f.or(e).map(|a| (a, None)),
    }
}

/// The triangle feature deepest along `u` (from the shape to the triangle): the
/// corners lowest along `u`, one a vertex, two an edge, three the face.
fn deepest_tri_feature(t: &[Vec3; 3], u: Vec3, size: f32) -> TriangleFeature {
    let d = t.map(|p| p.dot(u));
    let lo = d[0].min(d[1]).min(d[2]);
    let tol = 1e-5 * size;
    let low: SmallVec<[usize; 3]> = (0..3).filter(|&k| d[k] <= lo + tol).collect();
    match low.as_slice() {
        [k] => TriangleFeature::Vertex(*k as u8),
        [0, 1] => TriangleFeature::Edge(0),
        [1, 2] => TriangleFeature::Edge(1),
        [0, 2] => TriangleFeature::Edge(2),
        _ => TriangleFeature::Face,
    }
}

/// A polygon vertex with its feature id (shape half, triangle half).
type ClipPoint = (Vec3, u32);

/// Sutherland–Hodgman: keeps the part of `poly` with `(p − origin) · out <= 0`; a new
/// vertex gets `cut(edge index)` as its id.
fn clip_polygon(
    poly: &SmallVec<[ClipPoint; 12]>,
    origin: Vec3,
    out: Vec3,
    cut: impl Fn(usize) -> u32,
) -> SmallVec<[ClipPoint; 12]> {
    let mut next = SmallVec::new();
    let len = poly.len();
    for i in 0..len {
        let (p, fp) = poly[i];
        let (q, _) = poly[(i + 1) % len];
        let (dp, dq) = ((p - origin).dot(out), (q - origin).dot(out));
        if dp <= 0.0 {
            next.push((p, fp));
        }
        if (dp <= 0.0) != (dq <= 0.0) && next.len() < 12 {
            next.push((p + (q - p) * (dp / (dp - dq)), cut(i)));
        }
        if next.len() >= 12 {
            break;
        }
    }
    next
}

/// Box or polytope at `pose` against the triangle: the test and the clipping happen in
/// the hull's frame.
fn hull_triangle(
    hull: &impl Hull,
    pose: &Pose,
    tri: &[Vec3; 3],
    margin: f32,
) -> Option<TriangleContact> {
    let t = tri.map(|p| pose.inverse_transform_point(p));
    let n = front_normal(&t);
    let reach = hull.verts().iter().fold(0.0f32, |r, v| r.max(v.length()));
    let size = size_of(&t, reach);
    let (axis, edge) = best_axis(
        hull.verts(),
        hull.faces(),
        hull.edge_dirs(),
        &t,
        n,
        margin,
        size,
        false,
    )?;
    let reaches =
        |m: &Manifold, axis: &BestAxis| m.deepest().is_some_and(|d| d <= axis.sep + 1e-5 * size);
    let (mut m, mut feature) = hull_manifold(hull, &t, &axis, margin, size);
    let mut axis = axis;
    if let Some(e) = edge.filter(|_| !reaches(&m, &axis)) {
        (m, feature) = hull_manifold(hull, &t, &e, margin, size);
        axis = e;
    }
    let u = axis.normal;
    // Clipping found nothing as deep as the axis (rounding at a grazing face): the
    // support vertex alone.
    if !reaches(&m, &axis) {
        m = Manifold::with_normal(u);
        let (i, p) = hull
            .verts()
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.dot(u).total_cmp(&b.1.dot(u)))?;
        m.push(
            p + u * (0.5 * axis.sep),
            axis.sep,
            pair(vertex(i as u16), face(0)),
        );
    }
    Some(TriangleContact {
        manifold: m.moved(pose),
        feature,
    })
}

/// The manifold of one axis of a hull–triangle pair, in the hull's frame, and the
/// triangle feature it lies on.
fn hull_manifold(
    hull: &impl Hull,
    t: &[Vec3; 3],
    axis: &BestAxis,
    margin: f32,
    size: f32,
) -> (Manifold, TriangleFeature) {
    let u = axis.normal;
    let mut m = Manifold::with_normal(u);
    let feature = match axis.kind {
        Axis::TriFace => {
            clip_incident_hull_face(hull, t, u, margin, &mut m);
            TriangleFeature::Face
        }
        Axis::HullFace(i) => {
            clip_triangle_to_hull_face(hull, i, t, margin, &mut m);
            deepest_tri_feature(t, u, size)
        }
        Axis::Edge { hull_dir, tri_edge } => {
            edge_point(hull, hull_dir, tri_edge, t, u, axis.sep, &mut m);
            TriangleFeature::Edge(tri_edge as u8)
        }
        Axis::InPlane { tri_edge } => TriangleFeature::Edge(tri_edge as u8),
    };
    (m, feature)
}

/// The face contact with the triangle's front normal imposed (hull frame work, world
/// result into `m`).
fn hull_face_contact(
    hull: &impl Hull,
    pose: &Pose,
    tri: &[Vec3; 3],
    n_world: Vec3,
    margin: f32,
    m: &mut Manifold,
) {
    let t = tri.map(|p| pose.inverse_transform_point(p));
    let u = pose.rotation.inverse() * -n_world;
    let mut local = Manifold::with_normal(u);
    clip_incident_hull_face(hull, &t, u, margin, &mut local);
    for p in local.moved(pose).points {
        m.points.push(p);
    }
}

/// The triangle as reference face (normal `u` from the hull to it): the hull face most
/// along `u` clipped to the triangle's prism.
fn clip_incident_hull_face(
    hull: &impl Hull,
    t: &[Vec3; 3],
    u: Vec3,
    margin: f32,
    m: &mut Manifold,
) {
    let Some((fi, (_, _, cycle))) = hull
        .faces()
        .enumerate()
        .max_by(|a, b| a.1 .0.dot(u).total_cmp(&b.1 .0.dot(u)))
    else {
        return;
    };
    let v = hull.verts();
    let mut poly: SmallVec<[ClipPoint; 12]> = cycle
        .iter()
        .map(|&i| (v[i as usize], pair(vertex(i as u16), face(0))))
        .collect();
    // The prism's side planes face outward whichever side of the triangle the hull is.
    let n = front_normal(t);
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let out = (b - a).cross(n);
        if out == Vec3::ZERO {
            continue;
        }
        poly = clip_polygon(&poly, a, out, |j| {
            pair(edge(((fi as u16) << 4 | j as u16) & 0x0fff), edge(k as u16))
        });
        if poly.is_empty() {
            return;
        }
    }
    for (p, f) in poly {
        let s = (t[0] - p).dot(u);
        if s <= margin {
            m.push(p + u * (0.5 * s), s, f);
        }
    }
}

/// Hull face `i` as reference face: the triangle clipped by the face's side planes.
fn clip_triangle_to_hull_face(
    hull: &impl Hull,
    i: usize,
    t: &[Vec3; 3],
    margin: f32,
    m: &mut Manifold,
) {
    let Some((normal, offset, cycle)) = hull.faces().nth(i) else {
        return;
    };
    let v = hull.verts();
    let mut poly: SmallVec<[ClipPoint; 12]> = (0..3)
        .map(|k| (t[k], pair(face(i as u16), vertex(k as u16))))
        .collect();
    let len = cycle.len();
    for j in 0..len {
        let (a, b) = (v[cycle[j] as usize], v[cycle[(j + 1) % len] as usize]);
        let out = (b - a).cross(normal);
        poly = clip_polygon(&poly, a, out, |k| pair(edge(j as u16), edge(k as u16)));
        if poly.is_empty() {
            return;
        }
    }
    for (p, f) in poly {
        let s = p.dot(normal) - offset;
        if s <= margin {
            m.push(p - normal * (0.5 * s), s, f);
        }
    }
}

/// Edge–edge: the midpoint of the closest points of the hull's support edge along
/// `u` with direction `hull_dir` and triangle edge `k`.
fn edge_point(
    hull: &impl Hull,
    hull_dir: usize,
    k: usize,
    t: &[Vec3; 3],
    u: Vec3,
    sep: f32,
    m: &mut Manifold,
) {
    let v = hull.verts();
    let dir = hull.edge_dirs()[hull_dir].normalize_or_zero();
    let best = hull
        .edges()
        .iter()
        .enumerate()
        .filter(|(_, e)| {
            let d = (v[e[1] as usize] - v[e[0] as usize]).normalize_or_zero();
            d.dot(dir).abs() > 1.0 - 1e-5
        })
        .max_by(|a, b| {
            let h = |e: &[u8; 2]| v[e[0] as usize].dot(u) + v[e[1] as usize].dot(u);
            h(a.1).total_cmp(&h(b.1)).then(b.0.cmp(&a.0))
        });
    let Some((ei, e)) = best else {
        return;
    };
    let (_, _, ch, ct) =
        closest_points_segments(v[e[0] as usize], v[e[1] as usize], t[k], t[(k + 1) % 3]);
    m.push((ch + ct) * 0.5, sep, pair(edge(ei as u16), edge(k as u16)));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Aabb, Capsule, Sphere};
    use glam::Quat;
    use std::sync::Arc;

    const TRI: [Vec3; 3] = [
        Vec3::new(-2.0, -2.0, 0.0),
        Vec3::new(2.0, -2.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
    ];

    /// A cube balanced on a corner over the face: one point, the corner's depth.
    #[test]
    fn box_corner_into_triangle_face() {
        let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
        // The corner (-h, -h, -h) turned to point straight down.
        let down = Quat::from_rotation_arc((-Vec3::ONE).normalize(), -Vec3::Z);
        let reach = 0.5 * 3f32.sqrt();
        let pose = Pose::new(Vec3::new(0.1, 0.0, reach - 0.02), down).unwrap();
        let c = shape_triangle(&cube, &pose, &TRI, 0.0).unwrap();
        assert_eq!(c.feature, TriangleFeature::Face);
        assert!((c.manifold.normal + Vec3::Z).length() < 1e-5);
        assert_eq!(c.manifold.points.len(), 1);
        assert!((c.manifold.points[0].distance + 0.02).abs() < 1e-5);
    }

    /// A box edge across the triangle's edge, beside the triangle's face: whatever axis
    /// wins, moving the box back along the normal by the depth separates it.
    #[test]
    fn box_edge_across_triangle_edge_separates_by_its_depth() {
        let slab = Shape::cuboid(Vec3::new(0.2, 1.0, 0.2)).unwrap();
        // Turned 45° about y: its lowest edge runs along y, crossing the triangle's
        // edge 1 ((2,-2) → (0,2)) at a slant outside the face.
        let pose = Pose::new(
            Vec3::new(1.2, 0.0, -0.05),
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_4) * Quat::from_rotation_x(0.3),
        )
        .unwrap();
        let c = shape_triangle(&slab, &pose, &TRI, 0.0).unwrap();
        let n = c.manifold.normal;
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5);
        // Moving the box back along the normal by the depth (and a hair) separates it.
        let d = -c.manifold.deepest().unwrap();
        assert!(d > 0.0);
        let back = Pose::new(pose.translation - n * (d * 1.01 + 1e-5), pose.rotation).unwrap();
        assert!(shape_triangle(&slab, &back, &TRI, 0.0).is_none());
        let half = Pose::new(pose.translation - n * (d * 0.99), pose.rotation).unwrap();
        assert!(shape_triangle(&slab, &half, &TRI, 0.0).is_some());
    }

    /// A capsule lying on the face: two points, the ends of its part over the triangle
    /// (MuJoCo's count for a capsule lying on a face).
    #[test]
    fn capsule_lying_on_triangle_gives_two_points_mujoco() {
        let k = Shape::Capsule(
            Capsule::new(Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), 0.1).unwrap(),
        );
        let c = shape_triangle(
            &k,
            &Pose::from_translation(Vec3::new(0.0, 0.0, 0.09)),
            &TRI,
            0.0,
        )
        .unwrap();
        assert_eq!(c.manifold.points.len(), 2);
        for p in &c.manifold.points {
            assert!((p.distance + 0.01).abs() < 1e-6);
        }
        // Across edge 1 (x = 1 − y/2): the clipped end lies on the edge.
        let over = Pose::from_translation(Vec3::new(1.0, 0.8, 0.09));
        let m = shape_triangle_face(&k, &over, &TRI, 0.0).unwrap();
        assert_eq!(m.points.len(), 2);
        assert!(m.points.iter().all(|p| p.point.x <= 1.0 - 0.8 / 2.0 + 1e-4));
    }

    /// A sphere beside a corner: the normal points from the centre at the corner, the
    /// feature is that vertex.
    #[test]
    fn sphere_beside_triangle_vertex() {
        let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
        let centre = Vec3::new(0.0, 2.3, 0.2);
        let c = shape_triangle(&ball, &Pose::from_translation(centre), &TRI, 0.0).unwrap();
        assert_eq!(c.feature, TriangleFeature::Vertex(2));
        let expect = (TRI[2] - centre).normalize();
        assert!((c.manifold.normal - expect).length() < 1e-6);
        assert!((c.manifold.points[0].distance - ((TRI[2] - centre).length() - 0.5)).abs() < 1e-6);
    }

    /// Zero-area triangles (a segment, a point) give finite contacts or none, never NaN;
    /// their face contact is empty.
    #[test]
    fn degenerate_triangles_never_give_nan() {
        let seg = [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)];
        let point = [Vec3::ONE; 3];
        let shapes = [
            Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap()),
            Shape::Capsule(Capsule::new(-Vec3::Y, Vec3::Y, 0.3).unwrap()),
            Shape::cuboid(Vec3::splat(0.4)).unwrap(),
            Shape::Convex(Arc::new(ConvexPolytope::from_aabb(&Aabb {
                min: Vec3::splat(-0.4),
                max: Vec3::splat(0.4),
            }))),
        ];
        for s in &shapes {
            for t in [&seg, &point] {
                for z in [0.0, 0.2, 0.35] {
                    let pose = Pose::new(t[0] + Vec3::new(0.3, 0.1, z), Quat::from_rotation_z(0.3))
                        .unwrap();
                    if let Some(c) = shape_triangle(s, &pose, t, 0.0) {
                        assert!(c.manifold.normal.is_finite(), "{s:?} {t:?}");
                        assert!(c
                            .manifold
                            .points
                            .iter()
                            .all(|p| p.point.is_finite() && p.distance.is_finite()));
                    }
                    assert!(shape_triangle_face(s, &pose, t, 0.0).is_none());
                }
            }
        }
    }

    /// The box as a polytope gives the box's depth and normal.
    #[test]
    fn convex_box_matches_box() {
        let h = Vec3::new(0.4, 0.3, 0.2);
        let cube = Shape::cuboid(h).unwrap();
        let poly = Shape::Convex(Arc::new(ConvexPolytope::from_aabb(&Aabb {
            min: -h,
            max: h,
        })));
        for k in 0..20 {
            let a = k as f32 * 0.31;
            let pose = Pose::new(
                Vec3::new(0.3 * a.sin(), 0.2, 0.25),
                Quat::from_rotation_x(a) * Quat::from_rotation_y(0.7 * a),
            )
            .unwrap();
            let (b, c) = (
                shape_triangle(&cube, &pose, &TRI, 0.0),
                shape_triangle(&poly, &pose, &TRI, 0.0),
            );
            assert_eq!(b.is_some(), c.is_some());
            if let (Some(b), Some(c)) = (b, c) {
                assert!(
                    (b.manifold.deepest().unwrap() - c.manifold.deepest().unwrap()).abs() < 1e-5
                );
                assert!((b.manifold.normal - c.manifold.normal).length() < 1e-4);
            }
        }
    }
}
