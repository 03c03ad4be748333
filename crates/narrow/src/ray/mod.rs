//! Ray casts against every volume.

use glam::Vec3;

/// A ray `origin + t · dir`, `t >= 0`. `dir` need not be normalised: `t` is measured in
/// units of `dir`, as in parry, so `max_t = 1` casts a segment `origin → origin + dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (any length; zero is a point query).
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// Where a ray first meets a volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Parameter of the hit, in `[0, max_t]`.
    pub t: f32,
    /// Outward unit normal of the surface at the hit; zero when the origin starts inside
    /// (`t = 0`, no surface crossed).
    pub normal: Vec3,
}

/// Ray casting against a solid volume.
pub trait RayCast {
    /// The first hit with `0 <= t <= max_t`, or `None`. The volume is solid: an origin
    /// inside (or on the surface) hits at `t = 0`.
    fn ray_cast(&self, ray: &Ray, max_t: f32) -> Option<RayHit>;
}
mod placeholder;
