use crate::error::{finite_vec, ShapeError};
use crate::pose::checked_rotation;
use crate::{Aabb, Pose};
use glam::{Mat3, Quat, Vec3};

/// An oriented box. The rotation is kept as a matrix (columns = local axes in world space)
/// rather than a quaternion: the separating-axis test reads the axes directly, and the
/// 20 bytes it costs buy the conversion on every test.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Obb {
    /// Centre.
    pub center: Vec3,
    /// Half size along each local axis, `>= 0`.
    pub half_extents: Vec3,
    /// Orthonormal columns: the box's local x, y, z axes in world space.
    pub axes: Mat3,
}

impl Obb {
    /// A validated box: finite centre, non-negative half extents, unit rotation.
    ///
    /// ```
    /// use impact_narrow::Obb;
    /// use glam::{Quat, Vec3};
    /// assert!(Obb::new(Vec3::ZERO, Vec3::new(1.0, -1.0, 1.0), Quat::IDENTITY).is_err());
    /// assert!(Obb::new(Vec3::ZERO, Vec3::ONE, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
    /// assert!(Obb::new(Vec3::ZERO, Vec3::ONE, Quat::from_rotation_z(0.3)).is_ok());
    /// ```
    pub fn new(center: Vec3, half_extents: Vec3, rotation: Quat) -> Result<Self, ShapeError> {
        finite_vec(center, "obb centre")?;
        crate::volumes::check_half_extents(half_extents, "obb half extents")?;
        Ok(Obb {
            center,
            half_extents,
            axes: Mat3::from_quat(checked_rotation(rotation)?),
        })
    }

    /// An OBB covering exactly the same points as `aabb`.
    pub fn from_aabb(aabb: &Aabb) -> Obb {
        Obb {
            center: aabb.center(),
            half_extents: aabb.half_extents(),
            axes: Mat3::IDENTITY,
        }
    }

    /// The rotation as a quaternion.
    pub fn rotation(&self) -> Quat {
        Quat::from_mat3(&self.axes)
    }

    /// The box's pose (centre and rotation); the box is `[-h, h]` in that frame.
    pub fn pose(&self) -> Pose {
        Pose {
            translation: self.center,
            rotation: self.rotation(),
        }
    }

    /// Maps a world point into box coordinates (box centre at the origin, axes aligned).
    #[inline]
    pub fn to_local(&self, p: Vec3) -> Vec3 {
        self.axes.transpose() * (p - self.center)
    }

    /// Closed containment.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        self.to_local(p).abs().cmple(self.half_extents).all()
    }

    /// Volume.
    pub fn volume(&self) -> f32 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }

    /// The same box moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> Obb {
        Obb {
            center: pose.transform_point(self.center),
            half_extents: self.half_extents,
            axes: pose.rotation_matrix() * self.axes,
        }
    }

    /// The tightest AABB around the box.
    pub fn aabb(&self) -> Aabb {
        let h = self.half_extents;
        let e = self.axes.x_axis.abs() * h.x
            + self.axes.y_axis.abs() * h.y
            + self.axes.z_axis.abs() * h.z;
        Aabb {
            min: self.center - e,
            max: self.center + e,
        }
    }

    /// The corner furthest along `dir`.
    #[inline]
    pub fn support(&self, dir: Vec3) -> Vec3 {
        let local = self.axes.transpose() * dir;
        let s = Vec3::select(
            local.cmpge(Vec3::ZERO),
            self.half_extents,
            -self.half_extents,
        );
        self.center + self.axes * s
    }

    /// The 8 corners, bit `i` of the index choosing `+h` on local axis `i`.
    pub fn corners(&self) -> [Vec3; 8] {
        let h = self.half_extents;
        std::array::from_fn(|i| {
            let s = Vec3::new(
                if i & 1 != 0 { h.x } else { -h.x },
                if i & 2 != 0 { h.y } else { -h.y },
                if i & 4 != 0 { h.z } else { -h.z },
            );
            self.center + self.axes * s
        })
    }
}
