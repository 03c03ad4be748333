//! Typed errors raised at the boundary: constructors and fitting reject bad input here so
//! that queries never see it.

use std::fmt;

/// Why a volume, pose or point set was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShapeError {
    /// A coordinate, radius, extent or quaternion component was NaN or infinite.
    NonFinite {
        /// Which input was not finite (e.g. `"sphere radius"`).
        what: &'static str,
    },
    /// A radius or extent was negative.
    Negative {
        /// Which input was negative.
        what: &'static str,
        /// The offending value.
        value: f32,
    },
    /// An AABB or k-DOP slab had `min > max`.
    InvertedBounds {
        /// Which input was inverted.
        what: &'static str,
    },
    /// A quaternion whose length is zero (or far from one) cannot be a rotation.
    BadRotation {
        /// The quaternion's length.
        length: f32,
    },
    /// A direction to be normalised (a plane's normal) has zero length, or a length
    /// that overflows f32.
    DegenerateDirection {
        /// Which input (e.g. `"plane normal"`).
        what: &'static str,
        /// Its length.
        length: f32,
    },
    /// Fitting was asked to bound an empty point set.
    EmptyPointSet,
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShapeError::NonFinite { what } => write!(f, "{what} is not finite"),
            ShapeError::Negative { what, value } => {
                write!(f, "{what} must not be negative (got {value})")
            }
            ShapeError::InvertedBounds { what } => write!(f, "{what} has min greater than max"),
            ShapeError::BadRotation { length } => write!(
                f,
                "rotation quaternion must have unit length (got length {length})"
            ),
            ShapeError::DegenerateDirection { what, length } => write!(
                f,
                "{what} must have a non-zero, finite length (got length {length})"
            ),
            ShapeError::EmptyPointSet => write!(f, "cannot fit a volume to an empty point set"),
        }
    }
}

impl std::error::Error for ShapeError {}

pub(crate) fn finite_vec(v: glam::Vec3, what: &'static str) -> Result<(), ShapeError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ShapeError::NonFinite { what })
    }
}

/// Accepts zero; rejects NaN, infinity and negatives.
pub(crate) fn non_negative(x: f32, what: &'static str) -> Result<(), ShapeError> {
    if !x.is_finite() {
        Err(ShapeError::NonFinite { what })
    } else if x < 0.0 {
        Err(ShapeError::Negative { what, value: x })
    } else {
        Ok(())
    }
}
