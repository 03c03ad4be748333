//! # impact-narrow
//!
//! Narrow-phase collision queries on small `Copy` value types over glam's `f32` vectors:
//! spheres, AABBs, OBBs, capsules and k-DOPs (K = 6, 14, 18, 26).
//!
//! * [`Overlaps`]: exact boolean overlap for every pair, either order, closed sets;
//! * `contains(point)` on every volume;
//! * [`RayCast`]: solid ray casts;
//! * [`fit`]: each volume fitted to a point set, with its tightness;
//! * [`contact`]: contact manifolds for simulation;
//! * [`distance::shape_distance`] and [`toi::time_of_impact`]: distance and time of impact
//!   between placed and moving shapes.
//!
//! Constructors validate and return [`ShapeError`]; queries on valid volumes never panic
//! and never return NaN.
//!
//! ```
//! use impact_narrow::{Obb, Overlaps, Sphere};
//! use glam::{Quat, Vec3};
//! let obb = Obb::new(Vec3::ZERO, Vec3::new(1.0, 0.1, 0.1), Quat::from_rotation_z(0.5)).unwrap();
//! let ball = Sphere::new(Vec3::new(0.0, 2.0, 0.0), 0.5).unwrap();
//! assert!(!obb.overlaps(&ball));
//! ```
#![warn(missing_docs)]

pub mod contact;
pub mod distance;
mod error;
pub mod fit;
pub mod overlap;
pub mod polytope;
mod pose;
pub mod ray;
pub mod toi;
mod volume;
mod volumes;

pub use error::ShapeError;
pub use overlap::Overlaps;
pub use pose::{Pose, ROTATION_LENGTH_TOLERANCE};
pub use ray::{Ray, RayCast, RayHit};
pub use volume::{overlaps, Volume};
pub use volumes::{Aabb, Capsule, Kdop, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Sphere, KDOP_AXES};
