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
use glam::{Vec3, Vec4};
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

/// What a caller (a mesh's internal-edge rule) makes of a contact on a triangle feature,
/// decided from the contact's normal and feature before its points are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Judged {
    /// The contact as found.
    Keep,
    /// The contact with the triangle's face alone in its place: the
    /// [`face`](TriangleQuery::face) contact of the triangle as given, or with its
    /// corners reversed when `back` (the shape is behind it). `front` is the
    /// triangle's front normal `((b − a) × (c − a))` normalised, as the caller worked it
    /// out for its judgement; the face contact is made along it (reversed when `back`).
    Face {
        /// The unit front normal of the triangle as given.
        front: Vec3,
        /// Whether the shape is on the back side.
        back: bool,
    },
    /// No contact.
    Drop,
}

/// The feature of a triangle with its corners reversed (`[a, c, b]`) that is `f` of
/// the triangle as given: edge `k` (corner `k` to `k + 1`) is edge `2 − k`, corner `k`
/// is corner `(3 − k) mod 3`.
#[inline]
fn reversed_feature(f: TriangleFeature) -> TriangleFeature {
    match f {
        TriangleFeature::Edge(k) => TriangleFeature::Edge(2 - k.min(2)),
        TriangleFeature::Vertex(k) => TriangleFeature::Vertex((3 - k.min(2)) % 3),
        f => f,
    }
}

/// The prism side a sphere's face contact in place of a contact on `feature` tests
/// first: a centre whose closest point is on an edge or corner is beyond that edge's
/// side (see [`TriangleQuery::face_replacing`]).
#[inline]
fn side_first(feature: TriangleFeature) -> usize {
    match feature {
        TriangleFeature::Face => 0,
        TriangleFeature::Edge(k) | TriangleFeature::Vertex(k) => k as usize % 3,
    }
}

/// The triangle in the frame `pose` places the shape in: `inverse_transform_point` of
/// each corner, written out (`array::map` does not fold away on this path).
#[inline]
fn local_triangle(pose: &Pose, tri: &[Vec3; 3]) -> [Vec3; 3] {
    let inv = pose.rotation.inverse();
    let f = |p: Vec3| inv * (p - pose.translation);
    [f(tri[0]), f(tri[1]), f(tri[2])]
}

/// The front normal `(b − a) × (c − a)` normalised; zero for a zero-area triangle.
#[inline]
fn front_normal(t: &[Vec3; 3]) -> Vec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()
}

/// A length for tolerances: the triangle's longest edge or the shape's reach, whichever
/// is longer.
#[inline]
fn size_of(t: &[Vec3; 3], reach: f32) -> f32 {
    size_with(longest_edge(t), reach)
}

/// The triangle's longest edge (the same for its corners in any order).
#[inline]
fn longest_edge(t: &[Vec3; 3]) -> f32 {
    (t[1] - t[0])
        .length()
        .max((t[2] - t[1]).length())
        .max((t[0] - t[2]).length())
}

/// [`size_of`] from the triangle's [`longest_edge`].
#[inline]
fn size_with(longest: f32, reach: f32) -> f32 {
    longest.max(reach).max(f32::MIN_POSITIVE)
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
    TriangleQuery::new(shape, pose).contact(tri, margin)
}

/// A shape at a pose, ready for contacts with many triangles (those of a mesh or a
/// heightfield under it): what depends only on the shape and its pose (the placed core
/// of a rounded shape, a hull's corners, centre and reach, a polytope's corners laid
/// out four to a lane) is worked out once instead of per triangle.
///
/// ```
/// use impact_narrow::contact::triangle::{shape_triangle, TriangleQuery};
/// use impact_narrow::contact::Shape;
/// use impact_narrow::Pose;
/// use glam::Vec3;
/// let cube = Shape::cuboid(Vec3::splat(0.25)).unwrap();
/// let pose = Pose::from_translation(Vec3::new(0.5, 0.5, 0.24));
/// let query = TriangleQuery::new(&cube, &pose);
/// let tri = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0)];
/// assert_eq!(query.contact(&tri, 0.0), shape_triangle(&cube, &pose, &tri, 0.0));
/// assert_eq!(query.face(&tri, 0.0).unwrap().points.len(), 4);
/// ```
#[derive(Clone, Debug)]
pub struct TriangleQuery<'a> {
    pose: Pose,
    placed: Placed<'a>,
}

/// The shape as the triangle tests use it. One lives on the stack per mesh query, so
/// the polytope's lanes stay inline rather than costing an allocation per query.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
enum Placed<'a> {
    /// Sphere (`p == q`) or capsule core, world space, and radius.
    Rounded {
        p: Vec3,
        q: Vec3,
        r: f32,
        capsule: bool,
    },
    Box(BoxHull),
    Convex(PolyHull<'a>),
    Plane,
}

impl<'a> TriangleQuery<'a> {
    /// `shape` placed at `pose`.
    #[inline]
    pub fn new(shape: &'a Shape, pose: &Pose) -> TriangleQuery<'a> {
        let placed = match shape {
            Shape::Sphere(s) => {
                let c = pose.transform_point(s.center);
                Placed::Rounded {
                    p: c,
                    q: c,
                    r: s.radius,
                    capsule: false,
                }
            }
            Shape::Capsule(k) => Placed::Rounded {
                p: pose.transform_point(k.a),
                q: pose.transform_point(k.b),
                r: k.radius,
                capsule: true,
            },
            Shape::Box { half_extents } => Placed::Box(BoxHull::new(*half_extents)),
            Shape::Convex(p) => Placed::Convex(PolyHull::new(p)),
            Shape::Plane { .. } => Placed::Plane,
        };
        TriangleQuery {
            pose: *pose,
            placed,
        }
    }

    /// [`shape_triangle`] of this shape and pose.
    #[inline]
    pub fn contact(&self, tri: &[Vec3; 3], margin: f32) -> Option<TriangleContact> {
        self.judged(tri, margin, |_, _| Judged::Keep)
    }

    /// The manifold of [`contact`](Self::contact) after `judge` (world normal, triangle
    /// feature) has said what becomes of it: kept, replaced by the face contact
    /// ([`face_for`](Self::face_for)), or dropped. `judge` is asked once, about the
    /// contact [`contact`](Self::contact) would return, before its points are made:
    /// a contact that is dropped or replaced costs no clipping, and the face contact is
    /// made from what the test of the triangle already worked out (for a box or
    /// polytope, the triangle in the hull's frame) instead of starting over.
    #[inline]
    pub fn contact_judged(
        &self,
        tri: &[Vec3; 3],
        margin: f32,
        judge: impl FnOnce(Vec3, TriangleFeature) -> Judged,
    ) -> Option<Manifold> {
        self.judged(tri, margin, judge).map(|c| c.manifold)
    }

    /// [`contact_judged`](Self::contact_judged) with the feature of the contact found
    /// (a face contact put in its place is on the face).
    #[inline]
    fn judged(
        &self,
        tri: &[Vec3; 3],
        margin: f32,
        judge: impl FnOnce(Vec3, TriangleFeature) -> Judged,
    ) -> Option<TriangleContact> {
        let margin = if margin > 0.0 { margin } else { 0.0 };
        match &self.placed {
            Placed::Rounded { p, q, r, .. } if p == q => sphere(self, *p, *r, tri, margin, judge),
            Placed::Rounded { p, q, r, .. } => {
                if out_of_reach(*p, *q, *r + margin, tri) {
                    return None;
                }
                let c = rounded(*p, *q, *r, tri, margin)?;
                self.resolve(tri, margin, c, judge)
            }
            Placed::Box(hull) => hull_triangle(hull, &self.pose, tri, margin, judge),
            Placed::Convex(hull) => hull_triangle(hull, &self.pose, tri, margin, judge),
            Placed::Plane => None,
        }
    }

    /// `c` after `judge`'s verdict on it, the face contact made the general way.
    #[inline]
    fn resolve(
        &self,
        tri: &[Vec3; 3],
        margin: f32,
        c: TriangleContact,
        judge: impl FnOnce(Vec3, TriangleFeature) -> Judged,
    ) -> Option<TriangleContact> {
        match judge(c.manifold.normal, c.feature) {
            Judged::Keep => Some(c),
            Judged::Face { back, .. } => self
                .face_for(tri, margin, c.feature, back)
                .map(face_contact),
            Judged::Drop => None,
        }
    }

    /// The face contact in place of a contact on `feature` of `tri`: the
    /// [`face_replacing`](Self::face_replacing) contact of the triangle as given, or of
    /// its corners reversed (`[a, c, b]`, the feature renumbered to match) when `back`.
    #[inline]
    pub fn face_for(
        &self,
        tri: &[Vec3; 3],
        margin: f32,
        feature: TriangleFeature,
        back: bool,
    ) -> Option<Manifold> {
        if back {
            self.face_replacing(&[tri[0], tri[2], tri[1]], margin, reversed_feature(feature))
        } else {
            self.face_replacing(tri, margin, feature)
        }
    }

    /// [`shape_triangle_face`] of this shape and pose.
    #[inline]
    pub fn face(&self, tri: &[Vec3; 3], margin: f32) -> Option<Manifold> {
        self.face_from(tri, margin, 0)
    }

    /// [`face`](Self::face) in place of a contact on `feature` of `tri`: the same
    /// manifold, found sooner. A sphere whose closest point is on an edge or corner
    /// has its centre outside that edge's side of the prism, so that side is tested
    /// first (for a point the sides' verdicts do not depend on their order).
    #[inline]
    pub fn face_replacing(
        &self,
        tri: &[Vec3; 3],
        margin: f32,
        feature: TriangleFeature,
    ) -> Option<Manifold> {
        self.face_from(tri, margin, side_first(feature))
    }

    /// [`face`](Self::face) testing a sphere's centre against prism side `first` first.
    fn face_from(&self, tri: &[Vec3; 3], margin: f32, first: usize) -> Option<Manifold> {
        let margin = if margin > 0.0 { margin } else { 0.0 };
        let n = front_normal(tri);
        if n == Vec3::ZERO {
            return None;
        }
        // A sphere's one point is known before its manifold is made.
        if let Placed::Rounded {
            p,
            r,
            capsule: false,
            ..
        } = &self.placed
        {
            return sphere_face(*p, *r, tri, n, first, size_of(tri, 0.0), margin);
        }
        let mut m = Manifold::with_normal(-n);
        match &self.placed {
            Placed::Rounded { capsule: false, .. } => {}
            Placed::Rounded { p, q, r, .. } => {
                let (p, q, r) = (*p, *q, *r);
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
                        let d = (x - tri[0]).dot(n) - r;
                        if d <= margin {
                            m.push(x - n * (r + 0.5 * d), d, pair(f, face(0)));
                        }
                    }
                }
            }
            Placed::Box(hull) => hull_face_contact(hull, &self.pose, tri, n, margin, &mut m),
            Placed::Convex(hull) => hull_face_contact(hull, &self.pose, tri, n, margin, &mut m),
            Placed::Plane => return None,
        }
        m.non_empty()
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
    TriangleQuery::new(shape, pose).face(tri, margin)
}

/// The prism's side through edge `k`: a point on it and its unit outward normal; `None`
/// for a zero-length edge, which bounds nothing.
#[inline(always)]
fn prism_side(t: &[Vec3; 3], n: Vec3, k: usize) -> Option<(Vec3, Vec3)> {
    let a = t[k];
    let out = (t[(k + 1) % 3] - a).cross(n);
    let len = out.length();
    (len != 0.0).then(|| (a, out / len))
}

/// Cuts the segment to the triangle's prism (the three side planes through its edges,
/// perpendicular to the face); `false` when nothing is left.
fn clip_segment_to_prism(seg: &mut [Vec3; 2], t: &[Vec3; 3], n: Vec3) -> bool {
    let size = size_of(t, 0.0);
    for k in 0..3 {
        let Some((a, out)) = prism_side(t, n, k) else {
            continue;
        };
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

/// Whether `clip_segment_to_prism` keeps the point `c` (the segment `[c, c]`): the
/// same test per side, starting with side `first`; `size` is the triangle's
/// [`size_of`] with reach 0.
fn point_in_prism(c: Vec3, t: &[Vec3; 3], n: Vec3, first: usize, size: f32) -> bool {
    for j in 0..3 {
        let Some((a, out)) = prism_side(t, n, (first + j) % 3) else {
            continue;
        };
        let tol = 1e-6 * size;
        if (c - a).dot(out) - tol > 0.0 {
            return false;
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

/// A sphere (centre `c`, radius `r`) of `query` against the triangle: [`rounded`]'s
/// contact for `p == q`, judged before the point is made. Only a centre on the triangle
/// itself (no normal from the closest point) takes [`rounded`]'s separating-axis path.
#[inline]
fn sphere(
    query: &TriangleQuery,
    c: Vec3,
    r: f32,
    t: &[Vec3; 3],
    margin: f32,
    judge: impl FnOnce(Vec3, TriangleFeature) -> Judged,
) -> Option<TriangleContact> {
    let (y, feature) = closest_on_triangle(c, t);
    let d2 = c.distance_squared(y);
    let reach = r + margin;
    if !(d2 <= reach * reach) {
        return None;
    }
    // `rounded`'s size for a point core: the reach is `r + 0.0`. The longest edge
    // serves the face contact's prism test too.
    let d = d2.sqrt();
    let longest = longest_edge(t);
    if !(d > 1e-6 * size_with(longest, r + 0.0)) {
        let contact = rounded(c, c, r, t, margin)?;
        return query.resolve(t, margin, contact, judge);
    }
    let u = (y - c) / d;
    let distance = d - r;
    if !(distance <= margin) {
        return None;
    }
    match judge(u, feature) {
        Judged::Keep => {}
        Judged::Drop => return None,
        // `face_for`'s contact, with the normal the judge found (on the back side
        // the reversed triangle's own: the reversed cross product is the negated
        // one but for zeros' signs) and the edge this centre is beyond tested first
        // (see `face_replacing`).
        Judged::Face { front, back } => {
            let (tri, n, f) = if back {
                let r = [t[0], t[2], t[1]];
                (r, front_normal(&r), reversed_feature(feature))
            } else {
                (*t, front, feature)
            };
            let size = size_with(longest, 0.0);
            return sphere_face(c, r, &tri, n, side_first(f), size, margin).map(face_contact);
        }
    }
    let mut m = Manifold::with_normal(u);
    let tri_feature = match feature {
        TriangleFeature::Face => face(0),
        TriangleFeature::Edge(k) => edge(k as u16),
        TriangleFeature::Vertex(k) => vertex(k as u16),
    };
    m.push(
        c + u * (r + 0.5 * distance),
        distance,
        pair(WHOLE, tri_feature),
    );
    Some(TriangleContact {
        manifold: m,
        feature,
    })
}

/// A face contact as a triangle contact: it lies on the face.
#[inline]
fn face_contact(manifold: Manifold) -> TriangleContact {
    TriangleContact {
        manifold,
        feature: TriangleFeature::Face,
    }
}

/// The face contact of a sphere (centre `c`, radius `r`) with the triangle of unit
/// front normal `n` and [`size_of`] `size` (reach 0): its one point when the centre is
/// over the triangle (prism side `first` tested first) and within `margin`.
#[inline]
fn sphere_face(
    c: Vec3,
    r: f32,
    tri: &[Vec3; 3],
    n: Vec3,
    first: usize,
    size: f32,
    margin: f32,
) -> Option<Manifold> {
    if !point_in_prism(c, tri, n, first, size) {
        return None;
    }
    let d = (c - tri[0]).dot(n) - r;
    if !(d <= margin) {
        return None;
    }
    let mut m = Manifold::with_normal(-n);
    m.push(c - n * (r + 0.5 * d), d, pair(WHOLE, face(0)));
    Some(m)
}

/// Whether the segment `[p, q]` is surely further than `reach` from the triangle: a
/// separating axis from the segment's point nearest the triangle's centroid towards
/// it (the triangle's corners all beyond the segment's ends along it), a test of a few
/// products that spares most of a mesh's far candidates the five closest-point
/// problems of [`segment_triangle_closest`]. The slack (relative to the coordinates'
/// size, far above their rounding) keeps it to triangles that [`rounded`] rejects
/// too, so it changes no answer.
#[inline(always)]
fn out_of_reach(p: Vec3, q: Vec3, reach: f32, t: &[Vec3; 3]) -> bool {
    let centroid = (t[0] + t[1] + t[2]) * (1.0 / 3.0);
    let d = q - p;
    let s = ((centroid - p).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    let w = (centroid - (p + d * s)).normalize_or_zero();
    let near = t[0].dot(w).min(t[1].dot(w)).min(t[2].dot(w));
    let gap = near - p.dot(w).max(q.dot(w));
    let scale = centroid.abs().max_element() + p.abs().max(q.abs()).max_element() + reach;
    gap > reach + 1e-4 * scale
}

/// Sphere (`p == q`) or capsule core `[p, q]` with radius `r` against the triangle.
fn rounded(p: Vec3, q: Vec3, r: f32, t: &[Vec3; 3], margin: f32) -> Option<TriangleContact> {
    // A sphere's closest point needs no normal; most triangles under a query's box
    // are out of reach, so the normal and size wait for the ones that are not.
    let core_n = if p == q { Vec3::ZERO } else { front_normal(t) };
    let (d2, x, s, y, feature) = segment_triangle_closest(p, q, t, core_n);
    let reach = r + margin;
    if !(d2 <= reach * reach) {
        return None;
    }
    let n = if p == q { front_normal(t) } else { core_n };
    let size = size_of(t, r + p.distance(q));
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
    let dir_lengths = [dirs[0].length()];
    let core = &verts[..if capsule { 2 } else { 1 }];
    let axis = best_axis(
        |u| project(core, u),
        core.iter().copied().sum::<Vec3>() / core.len() as f32,
        std::iter::empty(),
        &dirs[..if capsule { 1 } else { 0 }],
        &dir_lengths,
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
    /// The lengths of [`edge_dirs`](Hull::edge_dirs), worked out once.
    fn edge_dir_lengths(&self) -> &[f32];
    fn edges(&self) -> &[[u8; 2]];
    /// The lowest and highest corner along `u`: what the separating-axis test asks
    /// most, so each hull answers it its fastest way.
    fn interval(&self, u: Vec3) -> (f32, f32);
    /// The mean of the corners.
    fn centre(&self) -> Vec3;
    /// The distance of the furthest corner from the origin.
    fn reach(&self) -> f32;
    /// Whether [`best_axis`](Hull::best_axis) surely finds the triangle `t` more than
    /// `limit` beyond one of the hull's faces (and so returns `None`), told without
    /// the triangle's normal: `false` when not sure.
    #[inline]
    fn beyond_a_face(&self, _t: &[Vec3; 3], _limit: f32) -> bool {
        false
    }
    /// The separating-axis test of the hull and the triangle `t` (normal `n`) in the
    /// hull's frame: [`best_axis`].
    #[inline]
    fn best_axis(
        &self,
        t: &[Vec3; 3],
        n: Vec3,
        limit: f32,
        size: f32,
    ) -> Option<(BestAxis, Option<BestAxis>)> {
        best_axis(
            |u| self.interval(u),
            self.centre(),
            self.faces(),
            self.edge_dirs(),
            self.edge_dir_lengths(),
            t,
            n,
            limit,
            size,
            false,
        )
    }
    /// The face whose normal is most along `u` (the last of equals, as `max_by` picks),
    /// its index and corner cycle.
    fn incident_face(&self, u: Vec3) -> Option<(usize, &[u8])> {
        let mut best: Option<(usize, &[u8], f32)> = None;
        for (i, (n, _, cycle)) in self.faces().enumerate() {
            let d = n.dot(u);
            if best.is_none_or(|(_, _, b)| b.total_cmp(&d) != std::cmp::Ordering::Greater) {
                best = Some((i, cycle, d));
            }
        }
        best.map(|(i, cycle, _)| (i, cycle))
    }
}

/// Box corners: bit `k` of the index set = `+h` on axis `k`, as the feature ids number
/// them.
#[derive(Clone, Debug)]
struct BoxHull {
    v: [Vec3; 8],
    h: Vec3,
    /// Whether the half extents are far enough from zero for [`box_best_axis`].
    closed_form: bool,
    /// `|h|`, the furthest corner's distance.
    reach: f32,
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

/// The box's face normals in feature order, as [`BoxHull`]'s faces make them.
const BOX_FACE_NORMALS: [Vec3; 6] = [
    Vec3::new(-1.0, 0.0, 0.0),
    Vec3::X,
    Vec3::new(0.0, -1.0, 0.0),
    Vec3::Y,
    Vec3::new(0.0, 0.0, -1.0),
    Vec3::Z,
];

impl BoxHull {
    fn new(h: Vec3) -> BoxHull {
        let v = std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 != 0 { h.x } else { -h.x },
                if i & 2 != 0 { h.y } else { -h.y },
                if i & 4 != 0 { h.z } else { -h.z },
            )
        });
        BoxHull {
            v,
            h,
            closed_form: h.cmpge(Vec3::splat(1e-30)).all(),
            reach: h.length(),
        }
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
    fn edge_dir_lengths(&self) -> &[f32] {
        &[1.0; 3]
    }
    fn edges(&self) -> &[[u8; 2]] {
        &BOX_EDGES
    }
    /// Corner `i` has coordinate `k` of sign bit `k` of `i`, so the highest corner along
    /// `u` takes every term `|u_k h_k|`: the same sum, rounded the same, as the corner
    /// loop would find, and the lowest is its mirror.
    #[inline]
    fn interval(&self, u: Vec3) -> (f32, f32) {
        let r = (self.h.x * u.x).abs() + (self.h.y * u.y).abs() + (self.h.z * u.z).abs();
        (-r, r)
    }
    fn centre(&self) -> Vec3 {
        Vec3::ZERO
    }
    fn reach(&self) -> f32 {
        self.reach
    }
    /// The general rule over the six face normals as [`faces`](Hull::faces) makes
    /// them, without walking the faces.
    #[inline]
    fn incident_face(&self, u: Vec3) -> Option<(usize, &[u8])> {
        let mut best = (0, BOX_FACE_NORMALS[0].dot(u));
        for (i, n) in BOX_FACE_NORMALS.iter().enumerate().skip(1) {
            let d = n.dot(u);
            if best.1.total_cmp(&d) != std::cmp::Ordering::Greater {
                best = (i, d);
            }
        }
        Some((best.0, &BOX_FACES[best.0][..]))
    }
    /// [`box_best_axis`]'s own face test, where its closed forms hold.
    #[inline]
    fn beyond_a_face(&self, t: &[Vec3; 3], limit: f32) -> bool {
        self.closed_form && box_beyond_a_face(self.h, t, limit)
    }
    /// [`box_best_axis`] where its closed forms hold (half extents far from zero, a
    /// finite triangle), the general test elsewhere.
    #[inline]
    fn best_axis(
        &self,
        t: &[Vec3; 3],
        n: Vec3,
        limit: f32,
        size: f32,
    ) -> Option<(BestAxis, Option<BestAxis>)> {
        // A sum of magnitudes is finite only if every coordinate is (an overflow just
        // takes the general test).
        if self.closed_form && (t[0].abs() + t[1].abs() + t[2].abs()).is_finite() {
            return box_best_axis(self.h, t, n, limit, size);
        }
        best_axis(
            |u| self.interval(u),
            Vec3::ZERO,
            self.faces(),
            &BOX_DIRS,
            &[1.0; 3],
            t,
            n,
            limit,
            size,
            false,
        )
    }
}

/// A polytope with its corners also laid out four to a lane (`x`, `y`, `z` of four
/// corners per entry, the last corner repeated to fill), so that projecting them all
/// onto an axis takes a quarter of the steps.
#[derive(Clone, Debug)]
struct PolyHull<'a> {
    poly: &'a ConvexPolytope,
    lanes: SmallVec<[[Vec4; 3]; 12]>,
    dir_lengths: SmallVec<[f32; 48]>,
    centre: Vec3,
    reach: f32,
}

impl<'a> PolyHull<'a> {
    fn new(poly: &'a ConvexPolytope) -> PolyHull<'a> {
        let v = poly.vertices();
        let lanes = v
            .chunks(4)
            .map(|c| {
                let at = |i: usize| c[i.min(c.len() - 1)];
                let (a, b, d, e) = (at(0), at(1), at(2), at(3));
                [
                    Vec4::new(a.x, b.x, d.x, e.x),
                    Vec4::new(a.y, b.y, d.y, e.y),
                    Vec4::new(a.z, b.z, d.z, e.z),
                ]
            })
            .collect();
        PolyHull {
            poly,
            lanes,
            dir_lengths: poly.edge_directions().iter().map(|d| d.length()).collect(),
            centre: v.iter().copied().sum::<Vec3>() / v.len().max(1) as f32,
            reach: v.iter().fold(0.0f32, |r, p| r.max(p.length())),
        }
    }
}

impl Hull for PolyHull<'_> {
    fn verts(&self) -> &[Vec3] {
        self.poly.vertices()
    }
    fn faces(&self) -> impl Iterator<Item = (Vec3, f32, &[u8])> {
        self.poly.faces().map(|f| (f.normal, f.offset, f.vertices))
    }
    fn edge_dirs(&self) -> &[Vec3] {
        self.poly.edge_directions()
    }
    fn edge_dir_lengths(&self) -> &[f32] {
        &self.dir_lengths
    }
    fn edges(&self) -> &[[u8; 2]] {
        self.poly.edges()
    }
    /// Each lane's dot product is summed x, y, z as `Vec3::dot` sums it: the same
    /// values as the corner loop.
    #[inline]
    fn interval(&self, u: Vec3) -> (f32, f32) {
        let (ux, uy, uz) = (Vec4::splat(u.x), Vec4::splat(u.y), Vec4::splat(u.z));
        let (mut lo, mut hi) = (Vec4::splat(f32::INFINITY), Vec4::splat(f32::NEG_INFINITY));
        for [x, y, z] in &self.lanes {
            let d = *x * ux + *y * uy + *z * uz;
            lo = lo.min(d);
            hi = hi.max(d);
        }
        (lo.min_element(), hi.max_element())
    }
    fn centre(&self) -> Vec3 {
        self.centre
    }
    fn reach(&self) -> f32 {
        self.reach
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
    interval: impl Fn(Vec3) -> (f32, f32),
    hull_centre: Vec3,
    faces: impl Iterator<Item = (Vec3, f32, &'a [u8])>,
    dirs: &[Vec3],
    dir_lengths: &[f32],
    t: &[Vec3; 3],
    n: Vec3,
    limit: f32,
    size: f32,
    in_plane: bool,
) -> Option<(BestAxis, Option<BestAxis>)> {
    let mut face_best = tri_face_axis(&interval, t, n, limit)?;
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
    let mut consider = |u: Vec3, kind: Axis| -> bool {
        let (hl, hh) = interval(u);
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
        let te_len = te.length();
        for (j, (&hd, &hd_len)) in dirs.iter().zip(dir_lengths).enumerate() {
            let c = hd.cross(te);
            let len = c.length();
            if !(len > EDGE_AXIS_MIN_SIN * hd_len * te_len) {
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
    pick(face_best, edge_best, in_plane, size)
}

/// [`best_axis`] of a box with positive half extents and a finite triangle, in closed
/// form: along a box face normal `±e_k` the triangle's extent is its corners' `k`
/// coordinates, and an edge axis `e_j × te` has one zero component, so its length,
/// the box's reach and the triangle's projections drop that component's terms. Those
/// terms are products with zero, which the general test adds without changing any sum
/// but a zero's sign, and no separation or its comparison depends on that sign (every
/// separation subtracts a nonzero reach); the winning edge axis's normal is then made
/// as the general test makes it. Same axes, same separations, same normal bits.
fn box_best_axis(
    h: Vec3,
    t: &[Vec3; 3],
    n: Vec3,
    limit: f32,
    size: f32,
) -> Option<(BestAxis, Option<BestAxis>)> {
    let interval = |u: Vec3| {
        let r = (h.x * u.x).abs() + (h.y * u.y).abs() + (h.z * u.z).abs();
        (-r, r)
    };
    let mut face_best = tri_face_axis(interval, t, n, limit)?;
    let tie = 1e-5 * size;
    for (i, (&sep, &normal)) in box_face_seps(h, t)
        .iter()
        .zip(&BOX_FACE_NORMALS)
        .enumerate()
    {
        if !(sep <= limit) {
            return None;
        }
        if face_best.is_none_or(|b| sep > b.sep + tie) {
            face_best = Some(BestAxis {
                normal,
                sep,
                kind: Axis::HullFace(i),
            });
        }
    }
    // (separation, whether the normal is +u, box axis, triangle edge, |e_j × te|)
    let mut edge_best: Option<(f32, bool, usize, usize, f32)> = None;
    let centre = (t[0] + t[1] + t[2]) / 3.0;
    let (xs, ys, zs) = (
        [t[0].x, t[1].x, t[2].x],
        [t[0].y, t[1].y, t[2].y],
        [t[0].z, t[1].z, t[2].z],
    );
    // The axis whose nonzero components (p, q) sit at the coordinates with half
    // extents (ha, hb), the corners' coordinates (ca, cb) and the centre's (ma, mb):
    // `false` when it separates.
    let mut axis = |(ha, hb): (f32, f32),
                    (ca, cb): ([f32; 3], [f32; 3]),
                    (ma, mb): (f32, f32),
                    (p, q): (f32, f32),
                    min_len: f32,
                    j: usize,
                    k: usize| {
        let len = (p * p + q * q).sqrt();
        if !(len > min_len) {
            return true;
        }
        let (ua, ub) = (p / len, q / len);
        let r = (ha * ua).abs() + (hb * ub).abs();
        let (d0, d1, d2) = (
            ca[0] * ua + cb[0] * ub,
            ca[1] * ua + cb[1] * ub,
            ca[2] * ua + cb[2] * ub,
        );
        let (tl, th) = (min3(d0, d1, d2), max3(d0, d1, d2));
        let (above, below) = (tl - r, -r - th);
        let positive = above > below || (above == below && ma * ua + mb * ub >= 0.0);
        let sep = if positive { above } else { below };
        if !(sep <= limit) {
            return false;
        }
        if edge_best.is_none_or(|e| sep > e.0) {
            edge_best = Some((sep, positive, j, k, len));
        }
        true
    };
    for k in 0..3 {
        let te = t[(k + 1) % 3] - t[k];
        let min_len = EDGE_AXIS_MIN_SIN * 1.0 * te.length();
        // e_x × te = (0, −te_z, te_y), e_y × te = (te_z, 0, −te_x),
        // e_z × te = (−te_y, te_x, 0).
        if !axis(
            (h.y, h.z),
            (ys, zs),
            (centre.y, centre.z),
            (-te.z, te.y),
            min_len,
            0,
            k,
        ) || !axis(
            (h.x, h.z),
            (xs, zs),
            (centre.x, centre.z),
            (te.z, -te.x),
            min_len,
            1,
            k,
        ) || !axis(
            (h.x, h.y),
            (xs, ys),
            (centre.x, centre.y),
            (-te.y, te.x),
            min_len,
            2,
            k,
        ) {
            return None;
        }
    }
    let edge_best = edge_best.map(|(sep, positive, j, k, len)| {
        let u = BOX_DIRS[j].cross(t[(k + 1) % 3] - t[k]) / len;
        BestAxis {
            normal: if positive { u } else { -u },
            sep,
            kind: Axis::Edge {
                hull_dir: j,
                tri_edge: k,
            },
        }
    });
    pick(face_best, edge_best, false, size)
}

/// The least of three values none of which is NaN, by comparisons (one instruction
/// each, where `f32::min` spends several on NaN). Of equal values it may pick another
/// than `f32::min` would, which shows only as the sign of a zero: the closed-form box
/// test subtracts a nonzero half extent from every extent it takes this of, which
/// makes the same separation of either zero.
#[inline(always)]
fn min3(a: f32, b: f32, c: f32) -> f32 {
    let m = if a < b { a } else { b };
    if m < c {
        m
    } else {
        c
    }
}

/// The greatest of three values none of which is NaN: [`min3`]'s mirror.
#[inline(always)]
fn max3(a: f32, b: f32, c: f32) -> f32 {
    let m = if a > b { a } else { b };
    if m > c {
        m
    } else {
        c
    }
}

/// The separations of the triangle from the box's faces, in [`BOX_FACE_NORMALS`] order:
/// along `±e_k` the triangle's extent is its corners' `k` coordinates.
#[inline]
fn box_face_seps(h: Vec3, t: &[Vec3; 3]) -> [f32; 6] {
    let lo = Vec3::new(
        min3(t[0].x, t[1].x, t[2].x),
        min3(t[0].y, t[1].y, t[2].y),
        min3(t[0].z, t[1].z, t[2].z),
    );
    let hi = Vec3::new(
        max3(t[0].x, t[1].x, t[2].x),
        max3(t[0].y, t[1].y, t[2].y),
        max3(t[0].z, t[1].z, t[2].z),
    );
    [
        -hi.x - h.x,
        lo.x - h.x,
        -hi.y - h.y,
        lo.y - h.y,
        -hi.z - h.z,
        lo.z - h.z,
    ]
}

/// Whether one of [`box_best_axis`]'s face axes separates the box and the triangle by
/// more than `limit` (then it returns `None`, whatever the other axes say): the same
/// separations and comparisons, for a finite triangle.
#[inline]
fn box_beyond_a_face(h: Vec3, t: &[Vec3; 3], limit: f32) -> bool {
    (t[0].abs() + t[1].abs() + t[2].abs()).is_finite()
        && box_face_seps(h, t).iter().any(|&sep| !(sep <= limit))
}

/// The triangle-normal axis of the separating-axis test: `None` when it separates by
/// more than `limit`, `Some(None)` for a zero-area triangle (no normal).
#[inline]
fn tri_face_axis(
    interval: impl Fn(Vec3) -> (f32, f32),
    t: &[Vec3; 3],
    n: Vec3,
    limit: f32,
) -> Option<Option<BestAxis>> {
    if n == Vec3::ZERO {
        return Some(None);
    }
    let d = n.dot(t[0]);
    let (lo, hi) = interval(n);
    let (front, back) = (lo - d, d - hi);
    let (sep, normal) = if front >= back {
        (front, -n)
    } else {
        (back, n)
    };
    if !(sep <= limit) {
        return None;
    }
    Some(Some(BestAxis {
        normal,
        sep,
        kind: Axis::TriFace,
    }))
}

/// The face axis or the edge axis, whichever the test ends with (see [`best_axis`]).
#[inline]
fn pick(
    face_best: Option<BestAxis>,
    edge_best: Option<BestAxis>,
    in_plane: bool,
    size: f32,
) -> Option<(BestAxis, Option<BestAxis>)> {
    let tie = 1e-5 * size;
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
    let d = [t[0].dot(u), t[1].dot(u), t[2].dot(u)];
    let lo = d[0].min(d[1]).min(d[2]);
    let tol = 1e-5 * size;
    let low = (0..3).fold(0u8, |bits, k| bits | (u8::from(d[k] <= lo + tol) << k));
    match low {
        0b001 => TriangleFeature::Vertex(0),
        0b010 => TriangleFeature::Vertex(1),
        0b100 => TriangleFeature::Vertex(2),
        0b011 => TriangleFeature::Edge(0),
        0b110 => TriangleFeature::Edge(1),
        0b101 => TriangleFeature::Edge(2),
        _ => TriangleFeature::Face,
    }
}

/// A polygon vertex with its feature id (shape half, triangle half).
type ClipPoint = (Vec3, u32);

/// The most corners a clipped polygon keeps.
const CLIP_MAX: usize = 12;

/// A polygon being clipped: the input as given (any length), then two fixed buffers
/// that the clipping passes alternate between, since a pass keeps at most
/// [`CLIP_MAX`] corners: no allocation, and no 200-byte copy per pass.
struct Clipper {
    input: SmallVec<[ClipPoint; 16]>,
    buffers: [[ClipPoint; CLIP_MAX]; 2],
    len: usize,
    /// The buffer holding the polygon; `None` while it is still the input.
    current: Option<usize>,
}

impl Clipper {
    fn new(corners: impl ExactSizeIterator<Item = ClipPoint>) -> Clipper {
        let mut c = Clipper {
            input: SmallVec::new(),
            buffers: [[(Vec3::ZERO, 0); CLIP_MAX]; 2],
            len: 0,
            current: None,
        };
        if corners.len() <= CLIP_MAX {
            for (slot, p) in c.buffers[0].iter_mut().zip(corners) {
                *slot = p;
                c.len += 1;
            }
            c.current = Some(0);
        } else {
            c.input.extend(corners);
        }
        c
    }

    fn points(&self) -> &[ClipPoint] {
        match self.current {
            None => &self.input,
            Some(c) => &self.buffers[c][..self.len],
        }
    }

    /// Sutherland–Hodgman: keeps the part with `(p − origin) · out <= 0`; a new corner
    /// gets `cut(edge index)` as its id. `false` when nothing is left.
    fn clip(&mut self, origin: Vec3, out: Vec3, cut: impl Fn(usize) -> u32) -> bool {
        let [a, b] = &mut self.buffers;
        let (poly, next, into): (&[ClipPoint], _, _) = match self.current {
            None => (&self.input, a, 0),
            Some(0) => (&a[..self.len], b, 1),
            Some(_) => (&b[..self.len], a, 0),
        };
        let mut n = 0;
        // Each corner's side is found once and carried to the next edge.
        let side = |p: Vec3| (p - origin).dot(out);
        let first = poly.first().map_or(0.0, |c| side(c.0));
        let mut dp = first;
        for (i, &(p, fp)) in poly.iter().enumerate() {
            let (q, dq) = match poly.get(i + 1) {
                Some(&(q, _)) => (q, side(q)),
                None => (poly[0].0, first),
            };
            if dp <= 0.0 {
                next[n] = (p, fp);
                n += 1;
            }
            if (dp <= 0.0) != (dq <= 0.0) && n < CLIP_MAX {
                next[n] = (p + (q - p) * (dp / (dp - dq)), cut(i));
                n += 1;
            }
            if n >= CLIP_MAX {
                break;
            }
            dp = dq;
        }
        self.len = n;
        self.current = Some(into);
        n > 0
    }
}

/// Box or polytope at `pose` against the triangle: the test and the clipping happen in
/// the hull's frame.
fn hull_triangle(
    hull: &impl Hull,
    pose: &Pose,
    tri: &[Vec3; 3],
    margin: f32,
    judge: impl FnOnce(Vec3, TriangleFeature) -> Judged,
) -> Option<TriangleContact> {
    let t = local_triangle(pose, tri);
    // Most of a mesh query's candidates lie beyond one of a box's face planes, which
    // the test finds without the triangle's normal or size.
    if hull.beyond_a_face(&t, margin) {
        return None;
    }
    let n = front_normal(&t);
    let size = size_of(&t, hull.reach());
    let (axis, edge) = hull.best_axis(&t, n, margin, size)?;
    // With no second axis to fall back on, the normal and feature are known before
    // any clipping: a contact that is dropped or replaced is spared it.
    let (c, judged) = if edge.is_none() {
        let feature = axis_feature(&t, &axis, size);
        let judged = judge(pose.transform_vector(axis.normal), feature);
        if judged != Judged::Keep {
            (None, judged)
        } else {
            let c = hull_points(hull, pose, &t, n, axis, None, margin, size);
            return Some(c);
        }
    } else {
        let c = hull_points(hull, pose, &t, n, axis, edge, margin, size);
        let judged = judge(c.manifold.normal, c.feature);
        (Some(c), judged)
    };
    match judged {
        Judged::Keep => c,
        Judged::Drop => None,
        // `face_for`'s contact from the triangle already in the hull's frame: its
        // corners reversed with it on the back side, and the normals worked out anew
        // there (the reversed cross product is the negated one but for zeros' signs).
        Judged::Face { front, back } => {
            let (t, n, n_world) = if back {
                let r = [t[0], t[2], t[1]];
                (r, front_normal(&r), front_normal(&[tri[0], tri[2], tri[1]]))
            } else {
                (t, n, front)
            };
            let mut m = Manifold::with_normal(-n_world);
            hull_face_points(hull, pose, &t, n, n_world, margin, &mut m);
            m.non_empty().map(face_contact)
        }
    }
}

/// The points of the best axis (or of the second one, when the first one's clipped
/// points do not reach its depth), world space.
#[allow(clippy::too_many_arguments)]
fn hull_points(
    hull: &impl Hull,
    pose: &Pose,
    t: &[Vec3; 3],
    n: Vec3,
    axis: BestAxis,
    edge: Option<BestAxis>,
    margin: f32,
    size: f32,
) -> TriangleContact {
    let reaches =
        |m: &Manifold, axis: &BestAxis| m.deepest().is_some_and(|d| d <= axis.sep + 1e-5 * size);
    let (mut m, mut feature) = hull_manifold(hull, t, n, &axis, margin, size);
    let mut axis = axis;
    if let Some(e) = edge.filter(|_| !reaches(&m, &axis)) {
        (m, feature) = hull_manifold(hull, t, n, &e, margin, size);
        axis = e;
    }
    let u = axis.normal;
    // Clipping found nothing as deep as the axis (rounding at a grazing face): the
    // support vertex alone.
    if !reaches(&m, &axis) {
        m = Manifold::with_normal(u);
        let top = hull
            .verts()
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.dot(u).total_cmp(&b.1.dot(u)));
        if let Some((i, p)) = top {
            m.push(
                p + u * (0.5 * axis.sep),
                axis.sep,
                pair(vertex(i as u16), face(0)),
            );
        }
    }
    TriangleContact {
        manifold: m.moved(pose),
        feature,
    }
}

/// The triangle feature of an axis's contact, as [`hull_manifold`] reports it.
fn axis_feature(t: &[Vec3; 3], axis: &BestAxis, size: f32) -> TriangleFeature {
    match axis.kind {
        Axis::TriFace => TriangleFeature::Face,
        Axis::HullFace(_) => deepest_tri_feature(t, axis.normal, size),
        Axis::Edge { tri_edge, .. } | Axis::InPlane { tri_edge } => {
            TriangleFeature::Edge(tri_edge as u8)
        }
    }
}

/// The manifold of one axis of a hull–triangle pair, in the hull's frame, and the
/// triangle feature it lies on; `n` is the triangle's front normal.
fn hull_manifold(
    hull: &impl Hull,
    t: &[Vec3; 3],
    n: Vec3,
    axis: &BestAxis,
    margin: f32,
    size: f32,
) -> (Manifold, TriangleFeature) {
    let u = axis.normal;
    let mut m = Manifold::with_normal(u);
    match axis.kind {
        Axis::TriFace => {
            clip_incident_hull_face(hull, t, n, u, margin, |p, s, f| m.push(p, s, f));
        }
        Axis::HullFace(i) => clip_triangle_to_hull_face(hull, i, t, margin, &mut m),
        Axis::Edge { hull_dir, tri_edge } => {
            edge_point(hull, hull_dir, tri_edge, t, u, axis.sep, &mut m);
        }
        Axis::InPlane { .. } => {}
    }
    (m, axis_feature(t, axis, size))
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
    let t = local_triangle(pose, tri);
    hull_face_points(hull, pose, &t, front_normal(&t), n_world, margin, m);
}

/// [`hull_face_contact`] of the triangle `t` in the hull's frame, with its front normal
/// `n` there and `n_world` in the world.
fn hull_face_points(
    hull: &impl Hull,
    pose: &Pose,
    t: &[Vec3; 3],
    n: Vec3,
    n_world: Vec3,
    margin: f32,
    m: &mut Manifold,
) {
    let u = pose.rotation.inverse() * -n_world;
    clip_incident_hull_face(hull, t, n, u, margin, |p, s, f| {
        m.push(pose.transform_point(p), s, f)
    });
}

/// The triangle (front normal `n`) as reference face (normal `u` from the hull to it):
/// the hull face most along `u` clipped to the triangle's prism.
fn clip_incident_hull_face(
    hull: &impl Hull,
    t: &[Vec3; 3],
    n: Vec3,
    u: Vec3,
    margin: f32,
    mut emit: impl FnMut(Vec3, f32, u32),
) {
    let Some((fi, cycle)) = hull.incident_face(u) else {
        return;
    };
    let v = hull.verts();
    let mut poly = Clipper::new(
        cycle
            .iter()
            .map(|&i| (v[i as usize], pair(vertex(i as u16), face(0)))),
    );
    // The prism's side planes face outward whichever side of the triangle the hull is.
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let out = (b - a).cross(n);
        if out == Vec3::ZERO {
            continue;
        }
        let cut = |j: usize| pair(edge(((fi as u16) << 4 | j as u16) & 0x0fff), edge(k as u16));
        if !poly.clip(a, out, cut) {
            return;
        }
    }
    for &(p, f) in poly.points() {
        let s = (t[0] - p).dot(u);
        if s <= margin {
            emit(p + u * (0.5 * s), s, f);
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
    let mut poly = Clipper::new((0..3).map(|k| (t[k], pair(face(i as u16), vertex(k as u16)))));
    let len = cycle.len();
    for j in 0..len {
        let (a, b) = (v[cycle[j] as usize], v[cycle[(j + 1) % len] as usize]);
        let out = (b - a).cross(normal);
        if !poly.clip(a, out, |k| pair(edge(j as u16), edge(k as u16))) {
            return;
        }
    }
    for &(p, f) in poly.points() {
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
