//! Point membership for closed meshes.
//!
//! **Convention: points on the surface count as inside.** "On the surface" is within
//! `2⁻²⁰ ×` the mesh's [scale](crate::TriMesh::scale) of some triangle (closest-point
//! distance in f64), a band far wider than the rounding of an f32 point placed on a face,
//! an edge or a vertex, so such points are inside whatever rounding put them on either
//! side.
//!
//! Farther points cast a ray and count its crossings with the watertight test: odd is
//! inside. The test's edge rule makes a ray through a shared edge or vertex cross once,
//! and a ray touching a silhouette cross twice or not at all, so only a ray running
//! inside some triangle's plane is unreliable; the test reports those ("edge-on"), and the
//! point is then re-cast along the next of a fixed sequence of directions. If every
//! direction is unreliable (a point inside a pile of triangles in every one of those
//! planes) the majority of the parities decides. Meshes that are not closed get the
//! parity of the first reliable ray, which is what "inside" means for them at best.

use glam::Vec3;
use impact_narrow::Ray;
use impact_rng::SplitMix64;

/// Directions tried before the majority vote.
const ATTEMPTS: u32 = 7;

/// The width of the surface band, over a mesh of this scale.
pub fn surface_tolerance(scale: f32) -> f32 {
    scale * (1.0 / (1u32 << 20) as f32)
}

/// Membership from the two primitive queries of a structure: whether a triangle lies
/// within a distance of a point, and the crossings of a ray.
pub(crate) fn contains(
    p: Vec3,
    scale: f32,
    near_surface: impl Fn(Vec3, f32) -> bool,
    crossings: impl Fn(&Ray) -> (u32, bool),
) -> bool {
    if !p.is_finite() {
        return false;
    }
    if near_surface(p, surface_tolerance(scale)) {
        return true;
    }
    let mut directions = SplitMix64::new(0x6d65_6d62_6572);
    let mut odd_votes = 0;
    for _ in 0..ATTEMPTS {
        let dir = directions.next_rotation() * Vec3::Z;
        let (count, edge_on) = crossings(&Ray::new(p, dir));
        if !edge_on {
            return count % 2 == 1;
        }
        odd_votes += count % 2;
    }
    2 * odd_votes > ATTEMPTS
}
