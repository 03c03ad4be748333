use crate::error::{finite_vec, non_negative, ShapeError};
use crate::{Aabb, Pose};
use glam::Vec3;

/// Every point within `radius` of the segment `a`–`b` (a swept sphere). `a == b` is a
/// sphere; `radius == 0` is a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Capsule {
    /// First end of the core segment.
    pub a: Vec3,
    /// Second end of the core segment.
    pub b: Vec3,
    /// Radius, `>= 0`.
    pub radius: f32,
}

impl Capsule {
    /// A validated capsule: finite end points, finite non-negative radius.
    ///
    /// ```
    /// use impact_narrow::Capsule;
    /// use glam::Vec3;
    /// assert!(Capsule::new(Vec3::ZERO, Vec3::Y, -0.1).is_err());
    /// assert!(Capsule::new(Vec3::ZERO, Vec3::ZERO, 0.5).is_ok()); // a sphere
    /// ```
    pub fn new(a: Vec3, b: Vec3, radius: f32) -> Result<Self, ShapeError> {
        finite_vec(a, "capsule end a")?;
        finite_vec(b, "capsule end b")?;
        non_negative(radius, "capsule radius")?;
        Ok(Capsule { a, b, radius })
    }

    /// Closed containment.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        let q = crate::distance::closest_point_on_segment(p, self.a, self.b);
        (p - q).length_squared() <= self.radius * self.radius
    }

    /// Length of the core segment.
    #[inline]
    pub fn segment_length(&self) -> f32 {
        (self.b - self.a).length()
    }

    /// `π r² L + 4/3 π r³`.
    pub fn volume(&self) -> f32 {
        let r = self.radius;
        std::f32::consts::PI * r * r * (self.segment_length() + 4.0 / 3.0 * r)
    }

    /// The same capsule moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> Capsule {
        Capsule {
            a: pose.transform_point(self.a),
            b: pose.transform_point(self.b),
            radius: self.radius,
        }
    }

    /// The tightest AABB around the capsule.
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: self.a.min(self.b) - Vec3::splat(self.radius),
            max: self.a.max(self.b) + Vec3::splat(self.radius),
        }
    }

    /// The point furthest along `dir`.
    #[inline]
    pub fn support(&self, dir: Vec3) -> Vec3 {
        let end = if dir.dot(self.b - self.a) >= 0.0 {
            self.b
        } else {
            self.a
        };
        end + dir.normalize_or_zero() * self.radius
    }
}
