//! The [`Volume`] enum: one type for any bounding volume, dispatching each query to the
//! pair's own function.

use crate::overlap::Overlaps;
use crate::ray::{Ray, RayCast, RayHit};
use crate::{Aabb, Capsule, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Sphere};
use glam::Vec3;

/// Any of the bounding volumes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Volume {
    /// A ball.
    Sphere(Sphere),
    /// An axis-aligned box.
    Aabb(Aabb),
    /// An oriented box.
    Obb(Obb),
    /// A swept sphere.
    Capsule(Capsule),
    /// A 6-DOP.
    Kdop6(Kdop6),
    /// A 14-DOP.
    Kdop14(Kdop14),
    /// An 18-DOP.
    Kdop18(Kdop18),
    /// A 26-DOP.
    Kdop26(Kdop26),
}

/// Binds the concrete volume inside a [`Volume`] to `$x` and evaluates `$body` with it.
macro_rules! with_volume {
    ($v:expr, $x:ident => $body:expr) => {
        match $v {
            Volume::Sphere($x) => $body,
            Volume::Aabb($x) => $body,
            Volume::Obb($x) => $body,
            Volume::Capsule($x) => $body,
            Volume::Kdop6($x) => $body,
            Volume::Kdop14($x) => $body,
            Volume::Kdop18($x) => $body,
            Volume::Kdop26($x) => $body,
        }
    };
}

impl Volume {
    /// Short lowercase name of the kind (`"sphere"`, `"aabb"`, `"obb"`, `"capsule"`,
    /// `"kdop6"`, …), as used in test and benchmark names.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Volume::Sphere(_) => "sphere",
            Volume::Aabb(_) => "aabb",
            Volume::Obb(_) => "obb",
            Volume::Capsule(_) => "capsule",
            Volume::Kdop6(_) => "kdop6",
            Volume::Kdop14(_) => "kdop14",
            Volume::Kdop18(_) => "kdop18",
            Volume::Kdop26(_) => "kdop26",
        }
    }

    /// The tightest AABB of the volume (for a k-DOP, the box of its face slabs).
    pub fn aabb(&self) -> Aabb {
        match self {
            Volume::Aabb(b) => *b,
            Volume::Sphere(v) => v.aabb(),
            Volume::Obb(v) => v.aabb(),
            Volume::Capsule(v) => v.aabb(),
            Volume::Kdop6(v) => v.aabb(),
            Volume::Kdop14(v) => v.aabb(),
            Volume::Kdop18(v) => v.aabb(),
            Volume::Kdop26(v) => v.aabb(),
        }
    }

    /// Closed point containment.
    pub fn contains(&self, p: Vec3) -> bool {
        with_volume!(self, v => v.contains(p))
    }

    /// The first hit of a ray with this solid volume.
    pub fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit> {
        with_volume!(self, v => v.ray_cast(ray, max_t))
    }
}

/// Whether two volumes share a point (closed sets), whatever their kinds.
///
/// ```
/// use impact_narrow::{overlaps, Aabb, Sphere, Volume};
/// use glam::Vec3;
/// let a = Volume::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap());
/// let b = Volume::Aabb(Aabb::new(Vec3::new(1.0, -1.0, -1.0), Vec3::new(2.0, 1.0, 1.0)).unwrap());
/// assert!(overlaps(&a, &b)); // touching counts
/// ```
pub fn overlaps(a: &Volume, b: &Volume) -> bool {
    with_volume!(a, x => with_volume!(b, y => x.overlaps(y)))
}
