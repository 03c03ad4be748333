//! The bounding volumes a [`Bvh`](crate::Bvh) can be built over.

use crate::triangle::PreparedRay;
use glam::Vec3;
use impact_narrow::{fit, Aabb, Capsule, Kdop, Obb, Pose, RayCast, ShapeError, Sphere, Volume};

/// `1 + 2γ₃` with `γₙ = nε / (1 − nε)`, `ε = 2⁻²⁴`: scaling the far slab distance by it
/// makes the f32 slab test conservative (Ize 2013, "Robust BVH Ray Traversal").
pub(crate) const SLAB_FAR_SCALE: f32 =
    1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// A volume kind for the hierarchy: fitting (impact-narrow's [`fit`]), a conservative
/// ray entry, overlap through [`Volume`], and rigid motion.
pub trait BoundingVolume: Copy + std::fmt::Debug + Send + Sync + 'static {
    /// The kind's name as in `--structure bvh-NAME` (`"aabb"`, `"sphere"`, …).
    const NAME: &'static str;
    /// Whether the union bound of two children is the parent's own fit ([`merge`](Self::merge)).
    const MERGES: bool = false;
    /// Whether first-hit rays use the 4-wide SIMD layout (the AABB only).
    const WIDE: bool = false;

    /// The volume fitted to the triangles' corners.
    fn fit_triangles(tris: &[[Vec3; 3]]) -> Result<Self, ShapeError> {
        let points: Vec<Vec3> = tris.iter().flatten().copied().collect();
        Self::fit_points(&points)
    }
    /// The volume fitted to points.
    fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError>;
    /// The bound of two volumes, for kinds with [`MERGES`](Self::MERGES); others return `a`.
    fn merge(a: &Self, _b: &Self) -> Self {
        *a
    }
    /// The volume grown by `pad` in every direction.
    fn inflated(&self, pad: f32) -> Self;
    /// The `t` at which the ray enters the solid volume (0 from inside), if within
    /// `[0, max_t]`; may report an entry the exact volume does not have, never miss one.
    fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32>;
    /// As the general [`Volume`], for overlap tests with any kind.
    fn to_volume(&self) -> Volume;
    /// A bound of the volume moved by `pose`.
    fn transformed(&self, pose: &Pose) -> Self;
    /// Its axis-aligned box.
    fn bounds(&self) -> Aabb;
}

impl BoundingVolume for Aabb {
    const NAME: &'static str = "aabb";
    const MERGES: bool = true;
    const WIDE: bool = true;

    fn fit_triangles(tris: &[[Vec3; 3]]) -> Result<Self, ShapeError> {
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for t in tris {
            for &v in t {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if tris.is_empty() {
            return Err(ShapeError::EmptyPointSet);
        }
        Ok(Aabb { min: lo, max: hi })
    }
    fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError> {
        fit::aabb(points)
    }
    #[inline]
    fn merge(a: &Self, b: &Self) -> Self {
        a.merged(b)
    }
    fn inflated(&self, pad: f32) -> Self {
        self.expanded(pad)
    }
    #[inline(always)]
    fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32> {
        let o = ray.ray.origin;
        let t0 = (self.min - o) * ray.inv_dir;
        let t1 = (self.max - o) * ray.inv_dir;
        let near = t0.min(t1).max_element().max(0.0);
        let far = (t0.max(t1).min_element() * SLAB_FAR_SCALE).min(max_t);
        (near <= far).then_some(near)
    }
    fn to_volume(&self) -> Volume {
        Volume::Aabb(*self)
    }
    fn transformed(&self, pose: &Pose) -> Self {
        Aabb::transformed(self, pose)
    }
    fn bounds(&self) -> Aabb {
        *self
    }
}

/// The entry `t` of narrow's solid ray cast, its `max_t` widened by a few ulps so that a
/// triangle at the far end of a leaf is not lost to rounding.
#[inline]
fn narrow_entry(v: &impl RayCast, ray: &PreparedRay, max_t: f32) -> Option<f32> {
    v.ray_cast(&ray.ray, max_t * SLAB_FAR_SCALE).map(|h| h.t)
}

impl BoundingVolume for Sphere {
    const NAME: &'static str = "sphere";
    fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError> {
        fit::sphere(points)
    }
    fn inflated(&self, pad: f32) -> Self {
        Sphere {
            center: self.center,
            radius: self.radius + pad,
        }
    }
    fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32> {
        narrow_entry(self, ray, max_t)
    }
    fn to_volume(&self) -> Volume {
        Volume::Sphere(*self)
    }
    fn transformed(&self, pose: &Pose) -> Self {
        Sphere::transformed(self, pose)
    }
    fn bounds(&self) -> Aabb {
        self.aabb()
    }
}

impl BoundingVolume for Obb {
    const NAME: &'static str = "obb";
    fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError> {
        fit::obb(points)
    }
    fn inflated(&self, pad: f32) -> Self {
        Obb {
            half_extents: self.half_extents + Vec3::splat(pad),
            ..*self
        }
    }
    fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32> {
        narrow_entry(self, ray, max_t)
    }
    fn to_volume(&self) -> Volume {
        Volume::Obb(*self)
    }
    fn transformed(&self, pose: &Pose) -> Self {
        Obb::transformed(self, pose)
    }
    fn bounds(&self) -> Aabb {
        self.aabb()
    }
}

impl BoundingVolume for Capsule {
    const NAME: &'static str = "capsule";
    fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError> {
        fit::capsule(points)
    }
    fn inflated(&self, pad: f32) -> Self {
        Capsule {
            radius: self.radius + pad,
            ..*self
        }
    }
    fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32> {
        narrow_entry(self, ray, max_t)
    }
    fn to_volume(&self) -> Volume {
        Volume::Capsule(*self)
    }
    fn transformed(&self, pose: &Pose) -> Self {
        Capsule::transformed(self, pose)
    }
    fn bounds(&self) -> Aabb {
        self.aabb()
    }
}

macro_rules! kdop_volume {
    ($k:literal, $name:literal, $variant:ident) => {
        impl BoundingVolume for Kdop<$k> {
            const NAME: &'static str = $name;
            const MERGES: bool = true;
            fn fit_points(points: &[Vec3]) -> Result<Self, ShapeError> {
                fit::kdop::<$k>(points)
            }
            fn merge(a: &Self, b: &Self) -> Self {
                let mut slabs = a.slabs;
                for i in 0..$k / 2 {
                    slabs[2 * i] = slabs[2 * i].min(b.slabs[2 * i]);
                    slabs[2 * i + 1] = slabs[2 * i + 1].max(b.slabs[2 * i + 1]);
                }
                Kdop { slabs }
            }
            fn inflated(&self, pad: f32) -> Self {
                let mut slabs = self.slabs;
                for i in 0..$k / 2 {
                    // Slab coordinates are along unnormalised axes (length up to √3).
                    let grow = pad * Kdop::<$k>::axis(i).length() * 1.0001;
                    slabs[2 * i] -= grow;
                    slabs[2 * i + 1] += grow;
                }
                Kdop { slabs }
            }
            fn ray_entry(&self, ray: &PreparedRay, max_t: f32) -> Option<f32> {
                narrow_entry(self, ray, max_t)
            }
            fn to_volume(&self) -> Volume {
                Volume::$variant(*self)
            }
            fn transformed(&self, pose: &Pose) -> Self {
                moved_box_kdop(self, pose)
            }
            fn bounds(&self) -> Aabb {
                self.aabb()
            }
        }
    };
}

/// A bound of the k-DOP `k` moved by `pose`: the k-DOP of its box's eight moved corners,
/// each slab widened by the rounding of the move and of the projections. Looser than
/// re-bounding `k`'s own polytope ([`Kdop::rebound`]: the diagonal slabs are dropped
/// before the move) and hundreds of times cheaper (no polytope is built), which is what
/// a hierarchy pair query can afford per node test; the triangle tests stay exact.
fn moved_box_kdop<const K: usize>(k: &Kdop<K>, pose: &Pose) -> Kdop<K> {
    let b = k.aabb();
    let corners = b.corners().map(|c| pose.transform_point(c));
    let Some(mut out) = Kdop::<K>::from_points(corners) else {
        // Not finite: the box moved by the pose bounds nothing better than itself.
        return *k;
    };
    // A moved corner is within a few ulps of its largest coordinate, and so is each
    // projection of it on an axis (length at most √3).
    let reach = pose.translation.abs().max_element()
        + b.min.abs().max(b.max.abs()).max_element() * 3.0f32.sqrt();
    for i in 0..Kdop::<K>::AXIS_COUNT {
        let margin = 32.0 * f32::EPSILON * reach * Kdop::<K>::axis(i).length();
        out.slabs[2 * i] -= margin;
        out.slabs[2 * i + 1] += margin;
    }
    out
}

kdop_volume!(6, "kdop6", Kdop6);
kdop_volume!(14, "kdop14", Kdop14);
kdop_volume!(18, "kdop18", Kdop18);
kdop_volume!(26, "kdop26", Kdop26);

#[cfg(test)]
mod tests {
    use super::*;
    use impact_rng::SplitMix64;

    /// Every vertex of a k-DOP, moved by the pose, inside the moved bound; far from the
    /// origin too, where the move's rounding is largest.
    fn check_moved_kdops_contain_their_moved_vertices<const K: usize>()
    where
        Kdop<K>: BoundingVolume,
    {
        let mut rng = SplitMix64::new(0xB0D5 + K as u64);
        for case in 0..200 {
            let far = [1.0, 1.0e3, 1.0e5][case % 3];
            let mut point =
                || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
            let centre = point() * far;
            let points: Vec<Vec3> = (0..6).map(|_| centre + point()).collect();
            let k = Kdop::<K>::from_points(points.iter().copied()).unwrap();
            let pose = Pose::new(point() * far, rng.next_rotation()).unwrap();
            let moved = k.transformed(&pose);
            for &v in k.polytope().vertices() {
                let p = pose.transform_point(v);
                assert!(moved.contains(p), "{K}-DOP, case {case}: {p:?} outside");
            }
        }
    }

    #[test]
    fn moved_kdops_contain_their_moved_vertices_klosowski_1998() {
        // Klosowski et al. 1998 (k-DOP hierarchies) re-bound a rotated k-DOP
        // approximately; any approximation must stay a bound.
        check_moved_kdops_contain_their_moved_vertices::<6>();
        check_moved_kdops_contain_their_moved_vertices::<14>();
        check_moved_kdops_contain_their_moved_vertices::<18>();
        check_moved_kdops_contain_their_moved_vertices::<26>();
    }
}
