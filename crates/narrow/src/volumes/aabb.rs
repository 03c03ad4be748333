use crate::error::{finite_vec, ShapeError};
use crate::Pose;
use glam::Vec3;

/// An axis-aligned box `[min, max]`, closed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Aabb {
    /// Lowest corner.
    pub min: Vec3,
    /// Highest corner, `>= min` on every axis.
    pub max: Vec3,
}

impl Aabb {
    /// A validated box: finite corners with `min <= max` (equal is a flat or point box).
    ///
    /// ```
    /// use impact_narrow::Aabb;
    /// use glam::Vec3;
    /// assert!(Aabb::new(Vec3::ONE, Vec3::ZERO).is_err());
    /// assert!(Aabb::new(Vec3::ZERO, Vec3::ZERO).is_ok());
    /// ```
    pub fn new(min: Vec3, max: Vec3) -> Result<Self, ShapeError> {
        finite_vec(min, "aabb min")?;
        finite_vec(max, "aabb max")?;
        if min.cmpgt(max).any() {
            return Err(ShapeError::InvertedBounds { what: "aabb" });
        }
        Ok(Aabb { min, max })
    }

    /// A validated box from its centre and non-negative half extents.
    pub fn from_center_half_extents(center: Vec3, half_extents: Vec3) -> Result<Self, ShapeError> {
        finite_vec(center, "aabb centre")?;
        crate::volumes::check_half_extents(half_extents, "aabb half extents")?;
        Ok(Aabb {
            min: center - half_extents,
            max: center + half_extents,
        })
    }

    /// The smallest box containing every point; `None` for an empty iterator.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let (min, max) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Aabb { min, max })
    }

    /// Centre point.
    #[inline]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the size on each axis.
    #[inline]
    pub fn half_extents(&self) -> Vec3 {
        (self.max - self.min) * 0.5
    }

    /// Closed containment.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Whether `other` lies entirely inside `self`.
    #[inline]
    pub fn contains_aabb(&self, other: &Aabb) -> bool {
        other.min.cmpge(self.min).all() && other.max.cmple(self.max).all()
    }

    /// The smallest box holding both.
    #[inline]
    pub fn merged(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box grown by `margin` on every side.
    #[inline]
    pub fn expanded(&self, margin: f32) -> Aabb {
        Aabb {
            min: self.min - Vec3::splat(margin),
            max: self.max + Vec3::splat(margin),
        }
    }

    /// Half the surface area (the SAH cost measure; the factor 2 never matters).
    #[inline]
    pub fn half_area(&self) -> f32 {
        let d = self.max - self.min;
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    /// Volume.
    pub fn volume(&self) -> f32 {
        let d = self.max - self.min;
        d.x * d.y * d.z
    }

    /// The tightest AABB around this box after moving it by `pose` (Arvo's method).
    pub fn transformed(&self, pose: &Pose) -> Aabb {
        let m = pose.rotation_matrix();
        let c = pose.transform_point(self.center());
        let h = self.half_extents();
        let e = m.x_axis.abs() * h.x + m.y_axis.abs() * h.y + m.z_axis.abs() * h.z;
        Aabb {
            min: c - e,
            max: c + e,
        }
    }

    /// The corner furthest along `dir`.
    #[inline]
    pub fn support(&self, dir: Vec3) -> Vec3 {
        Vec3::select(dir.cmpge(Vec3::ZERO), self.max, self.min)
    }

    /// The 8 corners, bit `i` of the index choosing max on axis `i`.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 != 0 { self.max.x } else { self.min.x },
                if i & 2 != 0 { self.max.y } else { self.min.y },
                if i & 4 != 0 { self.max.z } else { self.min.z },
            )
        })
    }
}
