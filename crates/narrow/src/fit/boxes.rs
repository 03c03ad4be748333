use super::check_points;
use crate::error::ShapeError;
use crate::{Aabb, Kdop};
use glam::Vec3;

/// The tightest AABB around the points (min/max per axis).
///
/// ```
/// use impact_narrow::fit;
/// use glam::Vec3;
/// let b = fit::aabb(&[Vec3::ZERO, Vec3::new(1.0, -2.0, 3.0)]).unwrap();
/// assert_eq!((b.min, b.max), (Vec3::new(0.0, -2.0, 0.0), Vec3::new(1.0, 0.0, 3.0)));
/// ```
pub fn aabb(points: &[Vec3]) -> Result<Aabb, ShapeError> {
    check_points(points)?;
    Aabb::from_points(points.iter().copied()).ok_or(ShapeError::EmptyPointSet)
}

/// The tightest k-DOP around the points: min/max of their projections on each of its
/// axes (exact: the axes are small integers, see [`crate::KDOP_AXES`]). Coordinates so
/// large that a projection overflows f32 give [`ShapeError::NonFinite`].
///
/// ```
/// use impact_narrow::{fit, Kdop18};
/// use glam::Vec3;
/// let k: Kdop18 = fit::kdop(&[Vec3::ZERO, Vec3::X, Vec3::Y]).unwrap();
/// assert!(k.contains(Vec3::new(0.5, 0.5, 0.0)) && !k.contains(Vec3::new(0.6, 0.6, 0.0)));
/// ```
pub fn kdop<const K: usize>(points: &[Vec3]) -> Result<Kdop<K>, ShapeError> {
    check_points(points)?;
    let k = Kdop::<K>::from_points(points.iter().copied()).ok_or(ShapeError::EmptyPointSet)?;
    // A projection onto a diagonal axis sums up to three coordinates: near f32::MAX that
    // overflows, and an infinite slab is not a k-DOP.
    Kdop::new(k.slabs)
}
