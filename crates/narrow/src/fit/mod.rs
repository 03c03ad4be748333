//! Fitting volumes to point sets, and their tightness.
//!
//! | volume | method | optimal? |
//! |---|---|---|
//! | [`sphere`] | Welzl's minimum enclosing ball, move-to-front, in f64 ([`sphere_ritter`] is the fast approximation) | yes (up to f64 rounding) |
//! | [`aabb`] | min/max per axis | yes |
//! | [`obb`] | PCA of the convex hull's surface, then for every candidate axis (world, PCA, hull face normals) the minimum-area rectangle of the projection onto the plane normal to it; smallest volume kept | near (one face flush with a hull face) |
//! | [`capsule`] | for each PCA axis: the minimum enclosing circle of the points projected along it sets the axis line and radius, then the shortest segment keeping every point within that radius; smallest volume kept | no (axis from PCA) |
//! | [`kdop`] | min/max along its axes | yes |
//!
//! Every fitted volume contains every input point *as tested by its own f32 `contains`*,
//! with no slack: the final radius or extents are computed from the same f32 expressions
//! that `contains` evaluates (and rounded up), after the f64 search chose the shape.
//!
//! Tightness ([`tightness`]) is the course's ρ = v(G) / v(V): the volume of the points'
//! [`convex_hull`] over the volume of the bound, 1 for a perfect fit.
//!
//! ```
//! use impact_narrow::fit;
//! use glam::Vec3;
//! let cube: Vec<Vec3> = (0..8)
//!     .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
//!     .collect();
//! let ball = fit::sphere(&cube).unwrap();
//! assert!((ball.radius - 3f32.sqrt() / 2.0).abs() < 1e-6);
//! let rho = fit::tightness(&cube, fit::aabb(&cube).unwrap().volume()).unwrap();
//! assert!((rho - 1.0).abs() < 1e-6);
//! assert!(fit::sphere(&[]).is_err());
//! ```

mod boxes;
mod capsule;
mod hull;
mod linalg;
mod obb;
mod points;
mod sphere;

pub use boxes::{aabb, kdop};
pub use capsule::capsule;
pub use hull::{convex_hull, ConvexHull};
pub use obb::obb;
pub use points::{parse_points, ParsePointsError};
pub use sphere::{sphere, sphere_ritter};

use crate::error::ShapeError;
use glam::Vec3;

/// Rejects what no fit can bound: an empty set or a non-finite coordinate.
pub(crate) fn check_points(points: &[Vec3]) -> Result<(), ShapeError> {
    if points.is_empty() {
        return Err(ShapeError::EmptyPointSet);
    }
    if points.iter().any(|p| !p.is_finite()) {
        return Err(ShapeError::NonFinite { what: "fit point" });
    }
    Ok(())
}

/// ρ = v(hull) / v(bound) for the points' convex hull: 1 is a perfect fit, smaller is
/// looser. A flat (zero-volume) bound of a flat point set counts as perfect (ρ = 1).
///
/// Errors: an empty or non-finite point set, or a negative or non-finite `bound_volume`.
/// When fitting several volumes to one set, build the hull once and use
/// [`ConvexHull::tightness`].
pub fn tightness(points: &[Vec3], bound_volume: f32) -> Result<f32, ShapeError> {
    convex_hull(points)?.tightness(bound_volume)
}

/// The volume of the points' convex hull (see [`convex_hull`]); 0 for flat sets.
///
/// ```
/// use impact_narrow::fit;
/// use glam::Vec3;
/// let v = fit::hull_volume(&[Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z]).unwrap();
/// assert!((v - 1.0 / 6.0).abs() < 1e-7);
/// ```
pub fn hull_volume(points: &[Vec3]) -> Result<f32, ShapeError> {
    Ok(convex_hull(points)?.volume())
}

/// The smallest `f32` whose square is at least `r2` as f32 arithmetic computes it: the
/// radius that makes `d2 <= r * r` true for every squared distance `d2 <= r2`.
pub(crate) fn radius_covering(r2: f32) -> f32 {
    let mut r = r2.max(0.0).sqrt();
    // An infinite r2 ends at r = ∞ (∞ < ∞ is false); the caller rejects it.
    while r * r < r2 {
        r = next_up(r);
    }
    r
}

/// The next representable f32 above a finite non-negative `x`.
pub(crate) fn next_up(x: f32) -> f32 {
    if x == 0.0 {
        f32::from_bits(1)
    } else {
        f32::from_bits(x.to_bits() + 1)
    }
}
