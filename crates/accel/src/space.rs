//! What the space partitions (grid, octrees, kd-tree, BSP tree) share: conservative ray
//! intervals, and every query written once over a structure's two walks.
//!
//! A space partition stores a triangle in every region it meets (the region's box grown by
//! the pad of `2⁻²⁰ ×` the mesh's [scale](crate::TriMesh::scale)), and a walk hands out
//! the regions a ray or a box may touch. Ray intervals are widened by a few ulps on both
//! ends, so each region's interval holds every `t` at which the ray is in it; together
//! with the pad this makes pruning conservative, and every query returns exactly what
//! brute force gives with the same primitive tests.

use crate::bvh::{before, MeshHit, TraversalStats};
use crate::closest::{point_triangle_distance_squared, triangle_meets_volume};
use crate::mailbox::with_mailbox;
use crate::mesh::triangle_normal;
use crate::triangle::{cross, intersect, Crossing, PreparedRay};
use glam::Vec3;
use impact_narrow::{Aabb, Ray, Volume};

/// Relative widening of an interval end: the slab distance `(plane − o) · (1 / d)` has
/// three roundings.
pub(crate) const WIDEN: f32 = 8.0 * f32::EPSILON;

/// `t` moved down by the widening.
#[inline(always)]
pub(crate) fn lower(t: f32) -> f32 {
    t - t.abs() * WIDEN
}

/// `t` moved up by the widening.
#[inline(always)]
pub(crate) fn upper(t: f32) -> f32 {
    t + t.abs() * WIDEN
}

/// The pad of stored regions over a mesh of this scale.
pub(crate) fn pad_for(scale: f32) -> f32 {
    scale * (1.0 / (1u32 << 20) as f32)
}

/// The widened interval of `[0, max_t]` in which the ray is inside `b`.
#[inline(always)]
pub(crate) fn box_interval(pr: &PreparedRay, b: &Aabb, max_t: f32) -> Option<(f32, f32)> {
    let o = pr.ray.origin;
    let t0 = (b.min - o) * pr.inv_dir;
    let t1 = (b.max - o) * pr.inv_dir;
    let near = lower(t0.min(t1).max_element()).max(0.0);
    let far = upper(t0.max(t1).min_element()).min(max_t);
    (near <= far).then_some((near, far))
}

/// A vector as four lanes, for indexing by an axis number without a bounds check.
#[inline(always)]
pub(crate) fn lanes(v: Vec3) -> [f32; 4] {
    [v.x, v.y, v.z, 0.0]
}

/// A widened ray interval, `None` when empty.
pub(crate) type Interval = Option<(f32, f32)>;

/// `[t0, t1]` cut at the plane `x[axis] = s`: whether the part met first is the upper
/// side, and the two widened parts in ray order (`None` when empty).
#[inline(always)]
pub(crate) fn split_interval(
    pr: &PreparedRay,
    axis: usize,
    s: f32,
    t0: f32,
    t1: f32,
) -> (bool, Interval, Interval) {
    let axis = axis & 3;
    split_at(
        lanes(pr.ray.origin)[axis],
        lanes(pr.inv_dir)[axis],
        s,
        t0,
        t1,
    )
}

/// [`split_interval`] from the ray's origin coordinate `o` and inverse direction
/// component `inv` on the plane's axis.
#[inline(always)]
pub(crate) fn split_at(o: f32, inv: f32, s: f32, t0: f32, t1: f32) -> (bool, Interval, Interval) {
    let ts = (s - o) * inv;
    // A ray moving up meets the lower side first (a zero component has the sign of its
    // stand-in inverse, so this is right for ±0 too).
    let first_upper = inv < 0.0;
    // Plain comparisons: nothing here is NaN (`inv` is finite, an overflow is ±∞).
    let w = ts.abs() * WIDEN;
    let (up, down) = (ts + w, ts - w);
    let a = if up < t1 { up } else { t1 };
    let b = if down > t0 { down } else { t0 };
    (
        first_upper,
        (t0 <= a).then_some((t0, a)),
        (b <= t1).then_some((b, t1)),
    )
}

/// A space partition: its triangles and the two walks the queries are made of.
pub(crate) trait Partition: Sized {
    /// Corners by mesh triangle index.
    fn corners(&self) -> &[[Vec3; 3]];
    /// The mesh's scale.
    fn scale(&self) -> f32;
    /// Hands out the triangle ids of every region the ray may be in within `[0, max_t]`,
    /// roughly front to back; `visit` returns a bound, and regions the ray enters after
    /// it are skipped (a negative bound ends the walk). Counts regions in `stats.nodes`.
    fn ray_regions(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        visit: impl FnMut(&[u32]) -> f32,
    );
    /// Hands out the triangle ids of every region meeting the (padded) box.
    fn box_regions(&self, b: &Aabb, visit: impl FnMut(&[u32]));
    /// The first hit of a valid ray within `[0, max_t]`; by default the regions'
    /// triangles one at a time, each once (mailboxed).
    fn first_hit(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        first_hit_mailboxed(self, pr, max_t, stats)
    }
}

/// The first hit within `[0, max_t]` (see [`Bvh::ray_first`](crate::Bvh::ray_first)),
/// counting regions visited and triangles tested.
pub(crate) fn ray_first<P: Partition>(
    p: &P,
    ray: &Ray,
    max_t: f32,
    stats: &mut TraversalStats,
) -> Option<MeshHit> {
    let pr = PreparedRay::new(ray);
    if !pr.valid || max_t.is_nan() || max_t < 0.0 {
        return None;
    }
    p.first_hit(&pr, max_t, stats)
}

/// [`Partition::first_hit`]'s default: each triangle of the regions tested once.
fn first_hit_mailboxed<P: Partition>(
    p: &P,
    pr: &PreparedRay,
    max_t: f32,
    stats: &mut TraversalStats,
) -> Option<MeshHit> {
    let tris = p.corners();
    let mut best_t = max_t;
    let mut best: Option<(u32, f32, Vec3)> = None;
    let mut tested = 0u64;
    with_mailbox(tris.len(), |mb| {
        p.ray_regions(pr, max_t, stats, |ids| {
            for &id in ids {
                if mb.first_visit(id) {
                    tested += 1;
                    let [a, b, c] = tris[id as usize];
                    if let Some(h) = intersect(pr, a, b, c, best_t) {
                        if best.is_none_or(|(i, t, _)| before(h.t, id, t, i)) {
                            best_t = h.t;
                            best = Some((id, h.t, h.barycentric));
                        }
                    }
                }
            }
            best_t
        })
    });
    stats.triangles += tested;
    best.map(|(id, t, barycentric)| {
        let [a, b, c] = tris[id as usize];
        MeshHit {
            t,
            triangle: id,
            barycentric,
            normal: triangle_normal(a, b, c),
        }
    })
}

/// Whether anything is hit within `[0, max_t]` (stops at the first hit).
pub(crate) fn ray_any<P: Partition>(p: &P, ray: &Ray, max_t: f32) -> bool {
    let pr = PreparedRay::new(ray);
    if !pr.valid || max_t.is_nan() || max_t < 0.0 {
        return false;
    }
    let tris = p.corners();
    let mut hit = false;
    p.ray_regions(&pr, max_t, &mut TraversalStats::default(), |ids| {
        hit = ids.iter().any(|&id| {
            let [a, b, c] = tris[id as usize];
            intersect(&pr, a, b, c, max_t).is_some()
        });
        if hit {
            -1.0
        } else {
            max_t
        }
    });
    hit
}

/// Every hit within `[0, max_t]`, sorted by `t` then triangle, into `out` (cleared).
pub(crate) fn ray_all<P: Partition>(p: &P, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
    out.clear();
    let pr = PreparedRay::new(ray);
    if !pr.valid || max_t.is_nan() || max_t < 0.0 {
        return;
    }
    let tris = p.corners();
    with_mailbox(tris.len(), |mb| {
        p.ray_regions(&pr, max_t, &mut TraversalStats::default(), |ids| {
            for &id in ids {
                if !mb.first_visit(id) {
                    continue;
                }
                let [a, b, c] = tris[id as usize];
                if let Some(h) = intersect(&pr, a, b, c, max_t) {
                    out.push(MeshHit {
                        t: h.t,
                        triangle: id,
                        barycentric: h.barycentric,
                        normal: triangle_normal(a, b, c),
                    });
                }
            }
            max_t
        })
    });
    out.sort_unstable_by(|x, y| x.t.total_cmp(&y.t).then(x.triangle.cmp(&y.triangle)));
}

/// The crossings of an infinite ray and whether an edge-on triangle made them unreliable.
pub(crate) fn crossings<P: Partition>(p: &P, ray: &Ray) -> (u32, bool) {
    let pr = PreparedRay::new(ray);
    let tris = p.corners();
    let (mut count, mut edge_on) = (0, false);
    with_mailbox(tris.len(), |mb| {
        p.ray_regions(&pr, f32::INFINITY, &mut TraversalStats::default(), |ids| {
            for &id in ids {
                if !mb.first_visit(id) {
                    continue;
                }
                let [a, b, c] = tris[id as usize];
                match cross(&pr, a, b, c, f32::INFINITY) {
                    Crossing::Hit(_) => count += 1,
                    Crossing::EdgeOn => edge_on = true,
                    Crossing::Miss => {}
                }
            }
            f32::INFINITY
        })
    });
    (count, edge_on)
}

/// Whether some triangle is within `distance` of `q`.
pub(crate) fn near_surface<P: Partition>(p: &P, q: Vec3, distance: f32) -> bool {
    let tris = p.corners();
    let d2 = distance as f64 * distance as f64;
    let b = Aabb {
        min: q - Vec3::splat(distance),
        max: q + Vec3::splat(distance),
    };
    let mut near = false;
    p.box_regions(&b, |ids| {
        near = near
            || ids
                .iter()
                .any(|&id| point_triangle_distance_squared(q, tris[id as usize]) <= d2);
    });
    near
}

/// Point membership by ray parity (see [`crate::membership`]).
pub(crate) fn contains_point<P: Partition>(p: &P, q: Vec3) -> bool {
    crate::membership::contains(
        q,
        p.scale(),
        |x, d| near_surface(p, x, d),
        |r| crossings(p, r),
    )
}

/// Every triangle meeting the solid `query`, ascending, into `out` (cleared).
pub(crate) fn overlapping<P: Partition>(p: &P, query: &Volume, out: &mut Vec<u32>) {
    out.clear();
    let tris = p.corners();
    with_mailbox(tris.len(), |mb| {
        p.box_regions(&query.aabb(), |ids| {
            for &id in ids {
                if mb.first_visit(id) && triangle_meets_volume(tris[id as usize], query) {
                    out.push(id);
                }
            }
        })
    });
    out.sort_unstable();
}

/// Whether the triangle meets the box (closed sets): Akenine-Möller's thirteen
/// separating axes (the box's three, the triangle's normal, the nine edge × box-axis
/// crosses) in f64. The f32 corners' differences are exact there and the few roundings
/// of the projections are ~10⁻¹⁶ of the box, far inside the pad every region is grown by,
/// so the partitions list every triangle the exact test would. Degenerate triangles need
/// no case of their own: a zero axis separates nothing, and the remaining axes are
/// complete for a segment or a point. The builds call this once per triangle and region,
/// so it replaces the general polytope test of the queries here.
pub(crate) fn triangle_meets_box(tri: [Vec3; 3], b: &Aabb) -> bool {
    use glam::DVec3;
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    let centre = (lo + hi) * 0.5;
    let half = (hi - lo) * 0.5;
    let v = tri.map(|p| p.as_dvec3() - centre);
    if v[0].min(v[1]).min(v[2]).cmpgt(half).any() || v[0].max(v[1]).max(v[2]).cmplt(-half).any() {
        return false;
    }
    let separates = |axis: DVec3| {
        let p = v.map(|x| axis.dot(x));
        let r = half.dot(axis.abs());
        p[0].min(p[1]).min(p[2]) > r || p[0].max(p[1]).max(p[2]) < -r
    };
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    if separates(edges[0].cross(edges[1])) {
        return false;
    }
    !edges.iter().any(|e| {
        [DVec3::X, DVec3::Y, DVec3::Z]
            .iter()
            .any(|a| separates(a.cross(*e)))
    })
}

/// The box of a triangle.
#[inline]
pub(crate) fn triangle_box(t: &[Vec3; 3]) -> Aabb {
    Aabb {
        min: t[0].min(t[1]).min(t[2]),
        max: t[0].max(t[1]).max(t[2]),
    }
}

/// Whether two boxes share a point.
#[inline(always)]
pub(crate) fn boxes_meet(a: &Aabb, b: &Aabb) -> bool {
    a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

/// Implements [`MeshQuery`](crate::MeshQuery) and the inherent queries of a partition.
macro_rules! partition_queries {
    ($t:ty) => {
        impl $t {
            /// The first hit within `[0, max_t]`: smallest `t`, ties to the smaller
            /// triangle index; as [`Bvh::ray_first`](crate::Bvh::ray_first).
            pub fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
                $crate::space::ray_first(self, ray, max_t, &mut TraversalStats::default())
            }
            /// [`ray_first`](Self::ray_first), counting the regions (cells, nodes) visited
            /// and the triangles tested.
            pub fn ray_first_counted(
                &self,
                ray: &Ray,
                max_t: f32,
                stats: &mut TraversalStats,
            ) -> Option<MeshHit> {
                $crate::space::ray_first(self, ray, max_t, stats)
            }
            /// Whether any triangle is hit within `[0, max_t]`.
            pub fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
                $crate::space::ray_any(self, ray, max_t)
            }
            /// Every hit within `[0, max_t]`, sorted by `t` then triangle, into `out`.
            pub fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
                $crate::space::ray_all(self, ray, max_t, out)
            }
            /// Every triangle meeting the solid `query`, ascending, into `out`.
            pub fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
                $crate::space::overlapping(self, query, out)
            }
        }
    };
}
pub(crate) use partition_queries;

#[cfg(test)]
mod tests {
    use super::*;
    use impact_rng::SplitMix64;

    fn exact(t: [Vec3; 3], b: &Aabb) -> bool {
        triangle_meets_volume(t, &Volume::Aabb(*b))
    }

    fn point(rng: &mut SplitMix64) -> Vec3 {
        Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0
    }

    /// Against the exact polytope test on triangles (a fifth of them segments or points)
    /// and boxes in general position: every verdict that a 10⁻⁶ change of the box does
    /// not flip must agree.
    #[test]
    fn triangle_box_sat_agrees_with_the_exact_test() {
        let mut rng = SplitMix64::new(11);
        let (mut checked, mut met) = (0, 0);
        for i in 0..100_000 {
            let a = point(&mut rng);
            let b = if i % 10 == 0 { a } else { point(&mut rng) };
            let c = if i % 5 == 0 {
                a.lerp(b, rng.next_f32())
            } else {
                point(&mut rng)
            };
            let centre = point(&mut rng) * 0.5;
            let half = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) + 0.01;
            let bx = Aabb {
                min: centre - half,
                max: centre + half,
            };
            let e = 1e-6;
            let (grown, shrunk) = (
                exact([a, b, c], &bx.expanded(e)),
                exact([a, b, c], &bx.expanded(-e)),
            );
            if grown != shrunk {
                continue;
            }
            checked += 1;
            met += grown as usize;
            assert_eq!(
                triangle_meets_box([a, b, c], &bx),
                grown,
                "case {i}: {a} {b} {c} in {bx:?}"
            );
        }
        assert!(
            checked > 99_000 && met > 20_000 && met < checked - 20_000,
            "{checked} {met}"
        );
    }

    /// Separated only by an edge × box-axis cross product (Akenine-Möller 2001, "Fast 3D
    /// triangle-box overlap testing"; Ericson 5.2.9): the triangle's edge passes the
    /// cube's vertical edge at `x = y = 1`, its box overlaps the cube and its plane cuts it.
    #[test]
    fn separated_by_an_edge_cross_axis_akenine_moller_2001() {
        let cube = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let t = [
            Vec3::new(2.2, 0.0, 0.0),
            Vec3::new(0.0, 2.2, 0.0),
            Vec3::new(3.0, 3.0, 0.5),
        ];
        assert!(!exact(t, &cube));
        assert!(!triangle_meets_box(t, &cube));
        let closer = t.map(|p| p - Vec3::new(0.3, 0.3, 0.0));
        assert!(exact(closer, &cube));
        assert!(triangle_meets_box(closer, &cube));
    }

    /// Closed sets: a vertex on a corner, an edge along a face, a triangle in a face's
    /// plane all meet; a point and a segment are handled without a normal.
    #[test]
    fn touching_and_degenerate_triangles_meet_closed_boxes_ericson_5_2_9() {
        let cube = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let corner = [
            Vec3::ONE,
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(1.0, 2.0, 3.0),
        ];
        let in_face = [
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::new(3.0, 0.5, 1.0),
            Vec3::new(0.5, 3.0, 1.0),
        ];
        let point = [Vec3::splat(0.5); 3];
        let segment = [
            Vec3::new(-1.0, 0.5, 0.5),
            Vec3::new(2.0, 0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.5),
        ];
        let outside_segment = [
            Vec3::new(-1.0, 0.5, 0.5),
            Vec3::new(0.5, -1.0, 0.5),
            Vec3::new(0.5, -1.0, 0.5),
        ];
        for (t, meets) in [
            (corner, true),
            (in_face, true),
            (point, true),
            (segment, true),
            (outside_segment, false),
        ] {
            assert_eq!(triangle_meets_box(t, &cube), meets, "{t:?}");
            assert_eq!(exact(t, &cube), meets, "{t:?}");
        }
    }
}
