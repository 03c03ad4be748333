//! Contact manifolds for simulation: where two shapes touch, along which normal, how deep,
//! with feature ids that persist from frame to frame for warm starting.
//!
//! Shapes live in their body's local frame and are placed by a [`Pose`]; the manifold is
//! in world space. [`contact`] returns the *raw* manifold (box–box keeps every clipped
//! vertex, up to 8, as MuJoCo does); [`reduce`] keeps at most 4 points for a solver.
//!
//! ```
//! use impact_narrow::contact::{contact, reduce, Shape};
//! use impact_narrow::Pose;
//! use glam::{Quat, Vec3};
//! let ground = Shape::plane(Vec3::Z, 0.0).unwrap();
//! let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
//! let resting = Pose::from_translation(Vec3::new(0.0, 0.0, 0.499));
//! let m = contact(&ground, &Pose::IDENTITY, &cube, &resting, 0.0).unwrap();
//! assert_eq!(m.normal, Vec3::Z);
//! assert_eq!(m.points.len(), 4);
//! assert!((m.deepest().unwrap() + 0.001).abs() < 1e-6);
//! assert_eq!(reduce(&m).points.len(), 4);
//! ```

// `!(distance <= margin)` is deliberate throughout: it also rejects NaN, which
// `distance > margin` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod box_box;
mod box_convex;
mod capsule_box;
mod capsule_capsule;
mod capsule_convex;
mod clip;
mod convex;
mod convex_convex;
pub mod feature;
mod plane_box;
mod plane_capsule;
mod plane_convex;
mod plane_sphere;
mod reduce;
mod sat;
mod sphere_box;
mod sphere_capsule;
mod sphere_convex;
mod sphere_sphere;
pub mod triangle;

pub use reduce::reduce;
pub use sat::FACE_PREFERENCE;

use crate::error::{finite_vec, ShapeError};
use crate::{Capsule, Obb, Pose, Sphere};
use glam::Vec3;
use smallvec::SmallVec;

/// Sine of the angle under which two directions count as parallel when deciding
/// whether a capsule lies along a segment, face or edge (two contact points) rather than
/// crossing it (one). About 0.6°: wide enough that a capsule resting on a box does not
/// flip between one and two points from solver jitter, narrow enough that the two
/// points' depths, measured along the one normal, stay within 1% of the segment length.
pub(crate) const PARALLEL_SIN: f32 = 0.01;

/// A collision shape in its body's local frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A ball (local centre usually the origin).
    Sphere(Sphere),
    /// A capsule (local segment and radius).
    Capsule(Capsule),
    /// A box `[-half_extents, half_extents]` centred at the body origin.
    Box {
        /// Half size on each local axis.
        half_extents: Vec3,
    },
    /// A convex polytope (a k-DOP attached to a body), shared because it is large.
    Convex(std::sync::Arc<crate::polytope::ConvexPolytope>),
    /// The static half-space `normal · p <= offset` in world space (its pose is ignored).
    Plane {
        /// Unit outward normal of the surface.
        normal: Vec3,
        /// Offset along the normal.
        offset: f32,
    },
}

impl Shape {
    /// A validated box shape: finite, non-negative half extents.
    ///
    /// ```
    /// use impact_narrow::contact::Shape;
    /// use glam::Vec3;
    /// assert!(Shape::cuboid(Vec3::new(1.0, -1.0, 1.0)).is_err());
    /// assert!(Shape::cuboid(Vec3::ONE).is_ok());
    /// ```
    pub fn cuboid(half_extents: Vec3) -> Result<Shape, ShapeError> {
        crate::volumes::check_half_extents(half_extents, "box half extents")?;
        Ok(Shape::Box { half_extents })
    }

    /// A validated ground half-space `normal · p <= offset`; `normal` is normalised and
    /// must be finite and non-zero ([`ShapeError::DegenerateDirection`] otherwise).
    ///
    /// ```
    /// use impact_narrow::contact::Shape;
    /// use impact_narrow::ShapeError;
    /// use glam::Vec3;
    /// assert!(matches!(
    ///     Shape::plane(Vec3::ZERO, 0.0),
    ///     Err(ShapeError::DegenerateDirection { what: "plane normal", .. })
    /// ));
    /// assert_eq!(
    ///     Shape::plane(Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap(),
    ///     Shape::Plane { normal: Vec3::Z, offset: 1.0 }
    /// );
    /// ```
    pub fn plane(normal: Vec3, offset: f32) -> Result<Shape, ShapeError> {
        finite_vec(normal, "plane normal")?;
        if !offset.is_finite() {
            return Err(ShapeError::NonFinite {
                what: "plane offset",
            });
        }
        let length = normal.length();
        if !(length > 0.0 && length.is_finite()) {
            return Err(ShapeError::DegenerateDirection {
                what: "plane normal",
                length,
            });
        }
        Ok(Shape::Plane {
            normal: normal / length,
            offset,
        })
    }

    /// Dispatch order: a pair is computed with the lower rank first, then flipped.
    fn rank(&self) -> u8 {
        match self {
            Shape::Plane { .. } => 0,
            Shape::Sphere(_) => 1,
            Shape::Capsule(_) => 2,
            Shape::Box { .. } => 3,
            Shape::Convex(_) => 4,
        }
    }
}

/// One contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// World-space point, midway between the two surfaces.
    pub point: Vec3,
    /// Signed distance along the manifold normal: negative = penetration, positive =
    /// within the speculative margin.
    pub distance: f32,
    /// Identifies the pair of features (vertex, edge, face ids of both shapes) that made
    /// the point, stable while the configuration changes smoothly; see [`feature`] for
    /// the encoding.
    pub feature: u32,
}

/// The points of contact between two shapes with one shared normal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Manifold {
    /// Unit normal pointing from shape a towards shape b.
    pub normal: Vec3,
    /// Up to 8 points raw (box–box clipping, as MuJoCo keeps); at most 4 after
    /// reduction.
    pub points: SmallVec<[ContactPoint; 8]>,
}

impl Manifold {
    /// The most negative signed distance, or `None` for an empty manifold.
    pub fn deepest(&self) -> Option<f32> {
        self.points
            .iter()
            .map(|p| p.distance)
            .min_by(f32::total_cmp)
    }

    /// The manifold seen from the other shape: normal reversed, feature halves swapped.
    #[inline]
    pub fn flipped(mut self) -> Manifold {
        self.normal = -self.normal;
        for p in &mut self.points {
            p.feature = feature::swapped(p.feature);
        }
        self
    }

    /// The manifold carried from a body's frame to the world by `pose`.
    #[inline]
    pub(crate) fn moved(mut self, pose: &Pose) -> Manifold {
        self.normal = pose.transform_vector(self.normal);
        for p in &mut self.points {
            p.point = pose.transform_point(p.point);
        }
        self
    }

    /// Keeps at most 4 of the points, like [`reduce`]; a manifold with 4 or fewer is
    /// left as it is. In place because a manifold is about 180 bytes: moving one
    /// through `Option::map` and a by-value call costs more than a 4-point contact.
    ///
    /// ```
    /// use impact_narrow::contact::{contact, Shape};
    /// use impact_narrow::Pose;
    /// use glam::{Quat, Vec3};
    /// let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    /// // A cube resting face down on a slightly turned one: 8 clipped points raw.
    /// let above = Pose::new(Vec3::new(0.0, 0.0, 0.95), Quat::from_rotation_z(0.3)).unwrap();
    /// let mut m = contact(&cube, &Pose::IDENTITY, &cube, &above, 0.0).unwrap();
    /// assert!(m.points.len() > 4);
    /// m.reduce_in_place();
    /// assert_eq!(m.points.len(), 4);
    /// ```
    #[inline]
    pub fn reduce_in_place(&mut self) {
        if self.points.len() > 4 {
            *self = reduce(self);
        }
    }

    /// A manifold with one normal and no points yet.
    #[inline]
    pub(crate) fn with_normal(normal: Vec3) -> Manifold {
        Manifold {
            normal,
            points: SmallVec::new(),
        }
    }

    #[inline]
    pub(crate) fn push(&mut self, point: Vec3, distance: f32, feature: u32) {
        self.points.push(ContactPoint {
            point,
            distance,
            feature,
        });
    }

    /// `Some(self)` when at least one point survived the margin test.
    #[inline]
    pub(crate) fn non_empty(self) -> Option<Manifold> {
        (!self.points.is_empty()).then_some(self)
    }
}

/// The contact manifold between shape `a` placed at `pose_a` and shape `b` at `pose_b`,
/// or `None` when they are further apart than `margin`.
///
/// Every point has `distance <= margin`; `margin = 0` reports only touching and
/// penetrating points (a negative or NaN margin counts as 0). The normal points from `a`
/// to `b`; swapping the arguments flips it and swaps the feature halves. Two planes never
/// collide.
///
/// Raw counts follow MuJoCo: box–plane keeps `min(corners below, 4)`, capsule–plane the
/// ends below, box–box every clipped vertex (up to 8; edge–edge is one point), and
/// capsule–capsule, capsule–box and capsule–convex two points when the capsule lies
/// along the other feature (within 0.01 rad), else one. Pairs with a convex polytope
/// (box–convex, convex–convex, plane–convex) keep at most 4 points, as MuJoCo's convex
/// colliders do.
///
/// ```
/// use impact_narrow::contact::{contact, Shape};
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap());
/// let near = Pose::from_translation(Vec3::new(2.05, 0.0, 0.0));
/// assert!(contact(&ball, &Pose::IDENTITY, &ball, &near, 0.0).is_none());
/// let m = contact(&ball, &Pose::IDENTITY, &ball, &near, 0.1).unwrap();
/// assert_eq!(m.normal, Vec3::X);
/// assert!((m.points[0].distance - 0.05).abs() < 1e-6);
/// ```
#[inline]
pub fn contact(
    a: &Shape,
    pose_a: &Pose,
    b: &Shape,
    pose_b: &Pose,
    margin: f32,
) -> Option<Manifold> {
    let margin = if margin > 0.0 { margin } else { 0.0 };
    if a.rank() > b.rank() {
        return ordered(b, pose_b, a, pose_a, margin).map(Manifold::flipped);
    }
    ordered(a, pose_a, b, pose_b, margin)
}

/// [`contact`] for `a.rank() <= b.rank()`.
#[inline]
fn ordered(a: &Shape, pose_a: &Pose, b: &Shape, pose_b: &Pose, margin: f32) -> Option<Manifold> {
    use Shape::*;
    match (a, b) {
        (Plane { .. }, Plane { .. }) => None,
        (Plane { normal, offset }, Sphere(s)) => {
            plane_sphere::plane_sphere(*normal, *offset, &s.transformed(pose_b), margin)
        }
        (Plane { normal, offset }, Capsule(c)) => {
            plane_capsule::plane_capsule(*normal, *offset, &c.transformed(pose_b), margin)
        }
        (Plane { normal, offset }, Box { half_extents }) => {
            plane_box::plane_box(*normal, *offset, &world_box(*half_extents, pose_b), margin)
        }
        (Sphere(sa), Sphere(sb)) => {
            sphere_sphere::sphere_sphere(&sa.transformed(pose_a), &sb.transformed(pose_b), margin)
        }
        (Sphere(s), Capsule(c)) => {
            sphere_capsule::sphere_capsule(&s.transformed(pose_a), &c.transformed(pose_b), margin)
        }
        (Sphere(s), Box { half_extents }) => sphere_box::sphere_box(
            &s.transformed(pose_a),
            &world_box(*half_extents, pose_b),
            margin,
        ),
        (Capsule(ca), Capsule(cb)) => capsule_capsule::capsule_capsule(
            &ca.transformed(pose_a),
            &cb.transformed(pose_b),
            margin,
        ),
        (Capsule(c), Box { half_extents }) => capsule_box::capsule_box(
            &c.transformed(pose_a),
            &world_box(*half_extents, pose_b),
            margin,
        ),
        (Box { half_extents: ha }, Box { half_extents: hb }) => {
            box_box::box_box(&world_box(*ha, pose_a), &world_box(*hb, pose_b), margin)
        }
        // Against a polytope, the other shape moves into the polytope's frame: cheaper
        // than moving the polytope's vertices, planes and bounds.
        (Plane { normal, offset }, Convex(c)) => {
            let n = pose_b.rotation.inverse() * *normal;
            let local_offset = *offset - normal.dot(pose_b.translation);
            plane_convex::plane_convex(n, local_offset, c, margin, pose_b)
        }
        (Sphere(s), Convex(c)) => {
            let local = s.transformed(&pose_b.inverse().mul_pose(pose_a));
            sphere_convex::sphere_convex(&local, c, margin).map(|m| m.moved(pose_b))
        }
        (Capsule(k), Convex(c)) => {
            let local = k.transformed(&pose_b.inverse().mul_pose(pose_a));
            capsule_convex::capsule_convex(&local, c, margin).map(|m| m.moved(pose_b))
        }
        (Box { half_extents }, Convex(c)) => {
            let local = world_box(*half_extents, &pose_b.inverse().mul_pose(pose_a));
            box_convex::box_convex(&local, c, margin).map(|m| m.moved(pose_b))
        }
        (Convex(ca), Convex(cb)) => {
            let local = ca.transformed(&pose_b.inverse().mul_pose(pose_a));
            convex_convex::convex_convex(&local, cb, margin).map(|m| m.moved(pose_b))
        }
        // `ordered` is only called with a.rank() <= b.rank().
        _ => None,
    }
}

/// The box shape placed in the world, as an [`Obb`].
#[inline]
fn world_box(half_extents: Vec3, pose: &Pose) -> Obb {
    Obb {
        center: pose.translation,
        half_extents,
        axes: pose.rotation_matrix(),
    }
}
