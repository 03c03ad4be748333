//! Brute force over all triangles: the reference every structure is tested against.

use crate::bvh::{before, MeshHit};
use crate::closest::{
    point_triangle_distance_squared, triangle_distance_squared, triangle_meets_volume,
    triangles_meet,
};
use crate::mesh::{triangle_normal, TriMesh};
use crate::triangle::{cross, intersect, Crossing, PreparedRay};
use glam::Vec3;
use impact_narrow::{Pose, Ray, Volume};

/// Every query by testing every triangle, with the same primitive tests as the BVH.
#[derive(Clone, Copy, Debug)]
pub struct Brute<'a> {
    mesh: &'a TriMesh,
    scale: f32,
}

impl<'a> Brute<'a> {
    /// Brute force over `mesh`.
    pub fn new(mesh: &'a TriMesh) -> Brute<'a> {
        Brute {
            mesh,
            scale: mesh.scale(),
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriMesh {
        self.mesh
    }

    fn corners(&self) -> impl Iterator<Item = (u32, [Vec3; 3])> + '_ {
        (0..self.mesh.triangles().len()).map(|i| (i as u32, self.mesh.corners(i)))
    }

    /// See [`Bvh::ray_first`](crate::Bvh::ray_first).
    pub fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
        let pr = PreparedRay::new(ray);
        if !pr.valid || max_t.is_nan() || max_t < 0.0 {
            return None;
        }
        let mut best: Option<MeshHit> = None;
        for (i, [a, b, c]) in self.corners() {
            if let Some(h) = intersect(&pr, a, b, c, max_t) {
                if best.is_none_or(|x| before(h.t, i, x.t, x.triangle)) {
                    best = Some(MeshHit {
                        t: h.t,
                        triangle: i,
                        barycentric: h.barycentric,
                        normal: triangle_normal(a, b, c),
                    });
                }
            }
        }
        best
    }

    /// See [`Bvh::ray_any`](crate::Bvh::ray_any).
    pub fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
        self.ray_first(ray, max_t).is_some()
    }

    /// See [`Bvh::ray_all`](crate::Bvh::ray_all).
    pub fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
        out.clear();
        let pr = PreparedRay::new(ray);
        if !pr.valid || max_t.is_nan() || max_t < 0.0 {
            return;
        }
        for (i, [a, b, c]) in self.corners() {
            if let Some(h) = intersect(&pr, a, b, c, max_t) {
                out.push(MeshHit {
                    t: h.t,
                    triangle: i,
                    barycentric: h.barycentric,
                    normal: triangle_normal(a, b, c),
                });
            }
        }
        out.sort_unstable_by(|x, y| x.t.total_cmp(&y.t).then(x.triangle.cmp(&y.triangle)));
    }

    /// See [`Bvh::contains_point`](crate::Bvh::contains_point).
    pub fn contains_point(&self, p: Vec3) -> bool {
        crate::membership::contains(
            p,
            self.scale,
            |q, d| {
                let d2 = d as f64 * d as f64;
                self.corners()
                    .any(|(_, t)| point_triangle_distance_squared(q, t) <= d2)
            },
            |r| {
                let pr = PreparedRay::new(r);
                let (mut n, mut edge_on) = (0, false);
                for (_, [a, b, c]) in self.corners() {
                    match cross(&pr, a, b, c, f32::INFINITY) {
                        Crossing::Hit(_) => n += 1,
                        Crossing::EdgeOn => edge_on = true,
                        Crossing::Miss => {}
                    }
                }
                (n, edge_on)
            },
        )
    }

    /// See [`Bvh::overlapping`](crate::Bvh::overlapping).
    pub fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
        out.clear();
        out.extend(
            self.corners()
                .filter(|(_, t)| triangle_meets_volume(*t, query))
                .map(|(i, _)| i),
        );
    }

    /// See [`Bvh::overlapping_pairs`](crate::Bvh::overlapping_pairs).
    pub fn overlapping_pairs(&self, other: &Brute<'_>, pose: &Pose, out: &mut Vec<[u32; 2]>) {
        out.clear();
        for (j, t) in other.corners() {
            let tb = t.map(|v| pose.transform_point(v));
            for (i, ta) in self.corners() {
                if triangles_meet(ta, tb) {
                    out.push([i, j]);
                }
            }
        }
        out.sort_unstable();
    }

    /// See [`Bvh::closest`](crate::Bvh::closest).
    pub fn closest(&self, other: &Brute<'_>, pose: &Pose) -> (f32, [u32; 2]) {
        let mut best = (f64::INFINITY, [u32::MAX; 2]);
        for (j, t) in other.corners() {
            let tb = t.map(|v| pose.transform_point(v));
            for (i, ta) in self.corners() {
                let d = triangle_distance_squared(ta, tb);
                if d < best.0 || (d == best.0 && [i, j] < best.1) {
                    best = (d, [i, j]);
                }
            }
        }
        (best.0.sqrt() as f32, best.1)
    }
}
