//! Shapes as a *core* plus a radius, as Box2D's distance proxies are: a sphere is a point
//! inflated by its radius, a capsule a segment; boxes and polytopes have radius 0. The
//! distance between two shapes is the distance between their cores less both radii, so
//! the rounded part never goes through GJK (whose support map of a sphere is curved and
//! converges only linearly).

use crate::contact::Shape;
use crate::polytope::ConvexPolytope;
use glam::{Mat3A, Vec3, Vec3A, Vec4};

/// The core of a shape in its body's local frame.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Core<'a> {
    /// The static half-space `normal · p <= offset`, in the world.
    Plane { normal: Vec3, offset: f32 },
    /// A sphere's centre.
    Point(Vec3),
    /// A capsule's core segment.
    Segment(Vec3, Vec3),
    /// A box `[-half, half]`.
    Box(Vec3),
    /// A convex polytope's vertices.
    Convex(&'a ConvexPolytope),
}

impl<'a> Core<'a> {
    /// The core of `shape` and the radius around it.
    #[inline]
    pub fn of(shape: &'a Shape) -> (Core<'a>, f32) {
        match shape {
            Shape::Sphere(s) => (Core::Point(s.center), s.radius),
            Shape::Capsule(c) => (Core::Segment(c.a, c.b), c.radius),
            Shape::Box { half_extents } => (Core::Box(*half_extents), 0.0),
            Shape::Convex(c) => (Core::Convex(c), 0.0),
            Shape::Plane { normal, offset } => (
                Core::Plane {
                    normal: *normal,
                    offset: *offset,
                },
                0.0,
            ),
        }
    }

    /// Dispatch order of the distance pairs: the lower rank is shape a.
    #[inline]
    pub fn rank(&self) -> u8 {
        match self {
            Core::Plane { .. } => 0,
            Core::Point(_) => 1,
            Core::Segment(..) => 2,
            Core::Box(_) => 3,
            Core::Convex(_) => 4,
        }
    }

    /// The core point furthest along local direction `d` (the first on ties, so the
    /// answer is deterministic). A plane has no support point; it answers the origin.
    #[inline]
    pub fn support(&self, d: Vec3) -> Vec3 {
        SupportMap::support(self, d.into()).into()
    }

    /// The largest distance from `center` to a core point: bounds how fast a core point
    /// moves when the body turns about `center`. Planes do not move.
    pub fn reach_from(&self, center: Vec3) -> f32 {
        match *self {
            Core::Point(p) => p.distance(center),
            Core::Segment(a, b) => a.distance(center).max(b.distance(center)),
            Core::Box(h) => (h + center.abs()).length(),
            Core::Convex(c) => {
                let (x, y, z) = (
                    Vec4::splat(center.x),
                    Vec4::splat(center.y),
                    Vec4::splat(center.z),
                );
                let mut far = Vec4::ZERO;
                for [bx, by, bz] in c.columns() {
                    let (dx, dy, dz) = (*bx - x, *by - y, *bz - z);
                    far = far.max(dx * dx + dy * dy + dz * dz);
                }
                far.max_element().sqrt()
            }
            Core::Plane { .. } => 0.0,
        }
    }

    /// The core's diameter-like size (0 for a point or a plane), which scales the GJK
    /// tolerance.
    pub fn extent(&self) -> f32 {
        match *self {
            Core::Point(_) | Core::Plane { .. } => 0.0,
            Core::Segment(a, b) => a.distance(b),
            Core::Box(h) => 2.0 * h.length(),
            Core::Convex(c) => c.diagonal(),
        }
    }

    /// Whether every number of the core is finite.
    pub fn is_finite(&self) -> bool {
        match *self {
            Core::Point(p) => p.is_finite(),
            Core::Segment(a, b) => a.is_finite() && b.is_finite(),
            Core::Box(h) => h.is_finite(),
            // Built and validated by its constructors; vertices cannot be set by hand.
            Core::Convex(_) => true,
            Core::Plane { normal, offset } => normal.is_finite() && offset.is_finite(),
        }
    }
}

/// A convex set given by the point furthest along a direction, in its own frame: what
/// GJK reads of a core. The pairs GJK runs most (box and polytope cores) have their own
/// maps, so that their queries are compiled without the dispatch on the core's kind.
pub(crate) trait SupportMap {
    /// The point furthest along `d`, the first on ties.
    fn support(&self, d: Vec3A) -> Vec3A;
}

impl SupportMap for Core<'_> {
    #[inline]
    fn support(&self, d: Vec3A) -> Vec3A {
        match *self {
            Core::Point(p) => p.into(),
            Core::Segment(a, b) => {
                if d.dot(Vec3A::from(b - a)) > 0.0 {
                    b.into()
                } else {
                    a.into()
                }
            }
            Core::Box(h) => BoxCore(h.into()).support(d),
            Core::Convex(c) => convex_support(c, d),
            Core::Plane { .. } => Vec3A::ZERO,
        }
    }
}

/// A box core `[-half, half]`: its support is a sign-select of the half extents.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxCore(pub Vec3A);

impl SupportMap for BoxCore {
    #[inline]
    fn support(&self, d: Vec3A) -> Vec3A {
        Vec3A::select(d.cmpge(Vec3A::ZERO), self.0, -self.0)
    }
}

impl SupportMap for ConvexPolytope {
    #[inline]
    fn support(&self, d: Vec3A) -> Vec3A {
        convex_support(self, d)
    }
}

impl<S: SupportMap + ?Sized> SupportMap for &S {
    #[inline]
    fn support(&self, d: Vec3A) -> Vec3A {
        (**self).support(d)
    }
}

/// A core placed by a rotation and a translation (in the frame the query runs in).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Placed<S> {
    pub core: S,
    pub rotation: Mat3A,
    /// `rotation` transposed, once rather than per support call.
    pub inverse: Mat3A,
    pub translation: Vec3A,
}

impl<S: SupportMap> Placed<S> {
    #[inline]
    pub fn new(core: S, rotation: impl Into<Mat3A>, translation: impl Into<Vec3A>) -> Self {
        let rotation = rotation.into();
        Placed {
            core,
            rotation,
            inverse: rotation.transpose(),
            translation: translation.into(),
        }
    }
}

impl<S: SupportMap> SupportMap for Placed<S> {
    /// The placed core's point furthest along `d`.
    #[inline]
    fn support(&self, d: Vec3A) -> Vec3A {
        self.rotation * self.core.support(self.inverse * d) + self.translation
    }
}

/// The vertex of `c` furthest along `d` from its four-wide vertex columns, the lowest
/// index on ties (the column padding repeats vertex 0, which ties resolve to it). A
/// polytope without vertices, or a direction along which no projection is a number
/// above −∞, answers vertex 0 (the origin without vertices).
///
/// Two passes: the largest projection, then the first vertex whose projection (the same
/// arithmetic) equals it; cheaper than carrying an index per lane through the scan.
#[inline]
fn convex_support(c: &ConvexPolytope, d: Vec3A) -> Vec3A {
    let cols = c.columns();
    let Some(first) = cols.first() else {
        return Vec3A::ZERO;
    };
    let (x, y, z) = (Vec4::splat(d.x), Vec4::splat(d.y), Vec4::splat(d.z));
    let project = |[bx, by, bz]: &[Vec4; 3]| *bx * x + *by * y + *bz * z;
    let vertex = |[bx, by, bz]: &[Vec4; 3], lane: usize| {
        Vec3A::new(
            bx.to_array()[lane],
            by.to_array()[lane],
            bz.to_array()[lane],
        )
    };
    // `max` keeps its second operand where the first is NaN: NaN never wins, and `best`
    // is never NaN.
    let mut best = Vec4::NEG_INFINITY;
    for block in cols {
        best = project(block).max(best);
    }
    let best = best.max_element();
    if best == f32::NEG_INFINITY {
        return vertex(first, 0);
    }
    let target = Vec4::splat(best);
    for block in cols {
        let hits = project(block).cmpeq(target).bitmask();
        if hits != 0 {
            return vertex(block, hits.trailing_zeros() as usize);
        }
    }
    vertex(first, 0)
}
