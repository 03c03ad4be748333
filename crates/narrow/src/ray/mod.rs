//! Ray casts against every volume.
//!
//! * boxes, k-DOPs, convex polytopes and half-spaces: the slab test (Kay–Kajiya; a k-DOP *is* an intersection of slabs,
//!   so the test is exact for it; a polytope is an intersection of half-spaces, slabs open
//!   below), made NaN-safe by treating a direction component that is
//!   exactly zero as parallel instead of dividing by it (Williams et al. 2005 discuss the
//!   `0 · ∞` case); a division by a non-zero component of a finite numerator never gives NaN;
//! * sphere: the geometric test with the numerically stable root (RTCD 5.3.2, Ray Tracing
//!   Gems ch. 7): the discriminant is taken from the closest-approach distance, not from
//!   `b² − ac`, and the near root as `c / q`;
//! * capsule: the union of a finite cylinder's side and two balls; from outside, the first
//!   hit of a union is the earliest first hit of its parts.
//!
//! All volumes are solid: an origin inside or on the surface hits at `t = 0` with a zero
//! normal. A zero `dir` is a point query. Ties (a hit exactly on an edge or corner) take
//! the lowest slab index: x before y before z for boxes, [`Kdop::axis_ids`](crate::Kdop::axis_ids)
//! order for k-DOPs; for capsules the side before cap `a` before cap `b`.

mod aabb;
mod capsule;
mod kdop;
mod obb;
mod polytope;
mod shape;
mod sphere;

pub use polytope::ray_cast_half_space;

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

    /// Whether origin and direction are finite; casts of other rays miss everything.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.origin.is_finite() && self.dir.is_finite()
    }
}

/// Whether a cast with this ray and `max_t` can hit anything at all: a finite ray and a
/// `max_t >= 0` (NaN fails).
#[inline]
pub(crate) fn castable(ray: &Ray, max_t: f32) -> bool {
    ray.is_finite() && max_t >= 0.0
}

/// The running interval `[t_enter, t_exit]` of the slab test and the slab that set
/// `t_enter`.
pub(crate) struct SlabClip {
    t_enter: f32,
    t_exit: f32,
    /// `(slab index, entered through the max side)`; `None` while the origin is inside
    /// every slab seen so far.
    entered: Option<(usize, bool)>,
}

impl SlabClip {
    #[inline]
    pub(crate) fn new(max_t: f32) -> Self {
        SlabClip {
            t_enter: 0.0,
            t_exit: max_t,
            entered: None,
        }
    }

    /// Clips by `lo <= o + t·d <= hi` (coordinates along the slab's axis). Returns `false`
    /// once the interval is empty.
    #[inline]
    pub(crate) fn clip(&mut self, slab: usize, o: f32, d: f32, lo: f32, hi: f32) -> bool {
        if d == 0.0 {
            // Parallel: dividing would give 0·∞ = NaN for an origin on the plane. Closed
            // slab, so an origin on the plane is inside it.
            if lo <= o && o <= hi {
                return true;
            }
            self.t_exit = f32::NEG_INFINITY;
            return false;
        }
        let t_lo = (lo - o) / d;
        let t_hi = (hi - o) / d;
        let (near, far, max_side) = if d > 0.0 {
            (t_lo, t_hi, false)
        } else {
            (t_hi, t_lo, true)
        };
        // Strict: an earlier slab keeps a tie, which fixes the edge/corner order.
        if near > self.t_enter {
            self.t_enter = near;
            self.entered = Some((slab, max_side));
        }
        if far < self.t_exit {
            self.t_exit = far;
        }
        self.t_enter <= self.t_exit
    }

    /// The hit, given the outward unit normal of the max side of each slab.
    #[inline]
    pub(crate) fn hit(&self, max_normal: impl Fn(usize) -> Vec3) -> Option<RayHit> {
        let nonempty = self.t_enter <= self.t_exit; // false for NaN too
        if !nonempty || !self.t_enter.is_finite() {
            return None;
        }
        let normal = match self.entered {
            None => Vec3::ZERO,
            Some((slab, true)) => max_normal(slab),
            Some((slab, false)) => -max_normal(slab),
        };
        Some(RayHit {
            t: self.t_enter,
            normal,
        })
    }
}

/// The first `t > 0` with `|m + t·n|² = rr`, for a start `m` outside (`|m|² > rr`): the
/// entry into a ball (or, with the axial parts removed, an infinite cylinder).
#[inline]
pub(crate) fn entry_root(m: Vec3, n: Vec3, rr: f32) -> Option<f32> {
    let a = n.length_squared();
    let b = m.dot(n);
    if a == 0.0 || b >= 0.0 {
        return None; // not moving, or moving away from the centre
    }
    // b² − ac loses everything to cancellation when the ray passes far away compared with
    // the radius; the closest-approach distance does not.
    let closest = m - n * (b / a);
    let disc = rr - closest.length_squared();
    if disc < 0.0 {
        return None;
    }
    let q = -b + (a * disc).sqrt();
    let c = m.length_squared() - rr;
    let t = c / q;
    t.is_finite().then_some(t)
}

/// The unit vector along `v`, or along `-dir` when `v` is (nearly) zero: a hit on a
/// zero-radius sphere or capsule has no surface normal, and facing the ray is the
/// least surprising choice.
#[inline]
pub(crate) fn unit_or_facing(v: Vec3, dir: Vec3) -> Vec3 {
    v.try_normalize()
        .unwrap_or_else(|| -dir.normalize_or_zero())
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
