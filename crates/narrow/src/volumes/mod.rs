//! The bounding-volume value types.

mod aabb;
mod capsule;
mod kdop;
mod obb;
mod sphere;

pub use aabb::Aabb;
pub use capsule::Capsule;
pub use kdop::{Kdop, Kdop14, Kdop18, Kdop26, Kdop6, KDOP_AXES};
pub use obb::Obb;
pub use sphere::Sphere;

use crate::error::{finite_vec, ShapeError};
use glam::Vec3;

pub(crate) fn check_half_extents(h: Vec3, what: &'static str) -> Result<(), ShapeError> {
    finite_vec(h, what)?;
    if h.cmplt(Vec3::ZERO).any() {
        return Err(ShapeError::Negative {
            what,
            value: h.min_element(),
        });
    }
    Ok(())
}
