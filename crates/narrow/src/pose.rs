//! Rigid transforms.

use crate::error::{finite_vec, ShapeError};
use glam::{Mat3, Quat, Vec3};

/// How far a quaternion's length may stray from 1 before it is rejected rather than
/// renormalised. Loose enough for quaternions read from text with 6 digits, tight enough
/// to catch a zero or a scaled quaternion passed by mistake.
pub const ROTATION_LENGTH_TOLERANCE: f32 = 1e-3;

/// A rigid transform: rotate, then translate.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose {
    /// Where the local origin lands.
    pub translation: Vec3,
    /// Unit quaternion.
    pub rotation: Quat,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// No rotation, no translation.
    pub const IDENTITY: Pose = Pose {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
    };

    /// A validated pose: finite translation and a rotation of (nearly) unit length, which
    /// is renormalised.
    ///
    /// ```
    /// use impact_narrow::Pose;
    /// use glam::{Quat, Vec3};
    /// assert!(Pose::new(Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
    /// assert!(Pose::new(Vec3::X, Quat::IDENTITY).is_ok());
    /// ```
    pub fn new(translation: Vec3, rotation: Quat) -> Result<Self, ShapeError> {
        finite_vec(translation, "pose translation")?;
        Ok(Pose {
            translation,
            rotation: checked_rotation(rotation)?,
        })
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Pose {
            translation,
            rotation: Quat::IDENTITY,
        }
    }

    /// Maps a local point to the parent frame.
    #[inline]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// Rotates a local direction into the parent frame.
    #[inline]
    pub fn transform_vector(&self, v: Vec3) -> Vec3 {
        self.rotation * v
    }

    /// Maps a parent-frame point into the local frame.
    #[inline]
    pub fn inverse_transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation.inverse() * (p - self.translation)
    }

    /// The inverse transform.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let r = self.rotation.inverse();
        Pose {
            translation: r * -self.translation,
            rotation: r,
        }
    }

    /// `self * other`: apply `other`, then `self`.
    #[inline]
    pub fn mul_pose(&self, other: &Pose) -> Pose {
        Pose {
            translation: self.transform_point(other.translation),
            rotation: self.rotation * other.rotation,
        }
    }

    /// The rotation as a matrix whose columns are the local axes in the parent frame.
    #[inline]
    pub fn rotation_matrix(&self) -> Mat3 {
        Mat3::from_quat(self.rotation)
    }
}

/// Validates a rotation quaternion and renormalises it.
pub(crate) fn checked_rotation(q: Quat) -> Result<Quat, ShapeError> {
    if !q.is_finite() {
        return Err(ShapeError::NonFinite {
            what: "rotation quaternion",
        });
    }
    let length = q.length();
    if (length - 1.0).abs() > ROTATION_LENGTH_TOLERANCE {
        return Err(ShapeError::BadRotation { length });
    }
    Ok(q / length)
}
