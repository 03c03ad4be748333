//! Contact manifolds for simulation: where two shapes touch, along which normal, how deep,
//! with feature ids that persist from frame to frame for warm starting.
//!
//! Shapes live in their body's local frame and are placed by a [`Pose`](crate::Pose); the manifold is
//! in world space.

use crate::{Capsule, Sphere};
use glam::Vec3;
use smallvec::SmallVec;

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

/// One contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// World-space point, midway between the two surfaces.
    pub point: Vec3,
    /// Signed distance along the manifold normal: negative = penetration, positive =
    /// within the speculative margin.
    pub distance: f32,
    /// Identifies the pair of features (vertex, edge, face ids of both shapes) that made
    /// the point, stable while the configuration changes smoothly.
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
}
