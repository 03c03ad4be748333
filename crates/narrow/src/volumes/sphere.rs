use crate::error::{finite_vec, non_negative, ShapeError};
use crate::{Aabb, Pose};
use glam::Vec3;

/// A closed ball: every point within `radius` of `center`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius, `>= 0`.
    pub radius: f32,
}

impl Sphere {
    /// A validated sphere: finite centre, finite non-negative radius (0 is a point).
    ///
    /// ```
    /// use impact_narrow::Sphere;
    /// use glam::Vec3;
    /// assert!(Sphere::new(Vec3::ZERO, -1.0).is_err());
    /// assert!(Sphere::new(Vec3::ZERO, f32::NAN).is_err());
    /// assert_eq!(Sphere::new(Vec3::ZERO, 2.0).unwrap().radius, 2.0);
    /// ```
    pub fn new(center: Vec3, radius: f32) -> Result<Self, ShapeError> {
        finite_vec(center, "sphere centre")?;
        non_negative(radius, "sphere radius")?;
        Ok(Sphere { center, radius })
    }

    /// Closed containment: points on the surface are inside.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        (p - self.center).length_squared() <= self.radius * self.radius
    }

    /// `4/3 π r³`.
    pub fn volume(&self) -> f32 {
        4.0 / 3.0 * std::f32::consts::PI * self.radius.powi(3)
    }

    /// The same ball moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> Sphere {
        Sphere {
            center: pose.transform_point(self.center),
            radius: self.radius,
        }
    }

    /// The tightest AABB around the ball.
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: self.center - Vec3::splat(self.radius),
            max: self.center + Vec3::splat(self.radius),
        }
    }

    /// The point of the ball furthest along `dir` (need not be normalised; a zero `dir`
    /// gives the centre).
    #[inline]
    pub fn support(&self, dir: Vec3) -> Vec3 {
        self.center + dir.normalize_or_zero() * self.radius
    }
}
