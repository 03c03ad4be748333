//! One interface over every structure, chosen by name (as the CLI's `--structure`).

use crate::brute::Brute;
use crate::bsp::{BspOptions, BspTree};
use crate::build::BuildOptions;
use crate::bv::BoundingVolume;
use crate::bvh::{Bvh, MeshHit};
use crate::error::MeshError;
use crate::grid::{Grid, GridOptions};
use crate::kdtree::{KdOptions, KdTree};
use crate::mesh::TriMesh;
use crate::octree::{Octree, OctreeOptions};
use glam::Vec3;
use impact_narrow::{Aabb, Capsule, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Ray, Sphere, Volume};

/// The queries every structure answers, identically.
pub trait MeshQuery: Send + Sync {
    /// The structure's name (`"bvh-aabb"`, …, `"brute"`).
    fn name(&self) -> &'static str;
    /// First hit within `[0, max_t]` (smallest `t`, then smallest triangle).
    fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit>;
    /// Whether anything is hit within `[0, max_t]`.
    fn ray_any(&self, ray: &Ray, max_t: f32) -> bool;
    /// Every hit within `[0, max_t]`, sorted by `t` then triangle.
    fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>);
    /// Point membership (the surface counts as inside).
    fn contains_point(&self, p: Vec3) -> bool;
    /// Triangles meeting a solid volume, ascending.
    fn overlapping(&self, query: &Volume, out: &mut Vec<u32>);
    /// First hits of a batch: `hits[i]` for `rays[i]` (the shorter length is used).
    fn ray_first_batch(&self, rays: &[Ray], max_t: f32, hits: &mut [Option<MeshHit>]) {
        for (ray, hit) in rays.iter().zip(hits.iter_mut()) {
            *hit = self.ray_first(ray, max_t);
        }
    }
}

impl<V: BoundingVolume> MeshQuery for Bvh<V> {
    fn name(&self) -> &'static str {
        structure_name::<V>()
    }
    fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
        Bvh::ray_first(self, ray, max_t)
    }
    fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
        Bvh::ray_any(self, ray, max_t)
    }
    fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
        Bvh::ray_all(self, ray, max_t, out)
    }
    fn contains_point(&self, p: Vec3) -> bool {
        Bvh::contains_point(self, p)
    }
    fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
        Bvh::overlapping(self, query, out)
    }
}

/// The space partitions' [`MeshQuery`]: their inherent queries.
macro_rules! partition_query {
    ($t:ty, $self:ident => $name:expr) => {
        impl MeshQuery for $t {
            fn name(&$self) -> &'static str {
                $name
            }
            fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
                <$t>::ray_first(self, ray, max_t)
            }
            fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
                <$t>::ray_any(self, ray, max_t)
            }
            fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
                <$t>::ray_all(self, ray, max_t, out)
            }
            fn contains_point(&self, p: Vec3) -> bool {
                <$t>::contains_point(self, p)
            }
            fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
                <$t>::overlapping(self, query, out)
            }
        }
    };
}

partition_query!(Grid, self => "grid");
partition_query!(KdTree, self => "kdtree");
partition_query!(BspTree, self => "bsp");
partition_query!(Octree, self => if self.options().looseness.is_some() {
    "loose-octree"
} else {
    "octree"
});

impl MeshQuery for Brute<'_> {
    fn name(&self) -> &'static str {
        "brute"
    }
    fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
        Brute::ray_first(self, ray, max_t)
    }
    fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
        Brute::ray_any(self, ray, max_t)
    }
    fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
        Brute::ray_all(self, ray, max_t, out)
    }
    fn contains_point(&self, p: Vec3) -> bool {
        Brute::contains_point(self, p)
    }
    fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
        Brute::overlapping(self, query, out)
    }
}

/// `"bvh-"` and the volume kind's name.
pub fn structure_name<V: BoundingVolume>() -> &'static str {
    match V::NAME {
        "aabb" => "bvh-aabb",
        "sphere" => "bvh-sphere",
        "obb" => "bvh-obb",
        "capsule" => "bvh-capsule",
        "kdop6" => "bvh-kdop6",
        "kdop14" => "bvh-kdop14",
        "kdop18" => "bvh-kdop18",
        _ => "bvh-kdop26",
    }
}

/// Every structure name, the fastest (the default) first: the hierarchies, the space
/// partitions, brute force.
pub const STRUCTURES: [&str; 14] = [
    "bvh-aabb",
    "bvh-kdop6",
    "bvh-kdop14",
    "bvh-kdop18",
    "bvh-kdop26",
    "bvh-sphere",
    "bvh-obb",
    "bvh-capsule",
    "kdtree",
    "octree",
    "loose-octree",
    "grid",
    "bsp",
    "brute",
];

/// The structure named `name` over `mesh`, built with default options. `Ok(None)` for an
/// unknown name.
pub fn build_structure<'a>(
    name: &str,
    mesh: &'a TriMesh,
) -> Result<Option<Box<dyn MeshQuery + 'a>>, MeshError> {
    let o = BuildOptions::default();
    Ok(Some(match name {
        "bvh-aabb" => Box::new(Bvh::<Aabb>::build(mesh, o)?),
        "bvh-sphere" => Box::new(Bvh::<Sphere>::build(mesh, o)?),
        "bvh-obb" => Box::new(Bvh::<Obb>::build(mesh, o)?),
        "bvh-capsule" => Box::new(Bvh::<Capsule>::build(mesh, o)?),
        "bvh-kdop6" => Box::new(Bvh::<Kdop6>::build(mesh, o)?),
        "bvh-kdop14" => Box::new(Bvh::<Kdop14>::build(mesh, o)?),
        "bvh-kdop18" => Box::new(Bvh::<Kdop18>::build(mesh, o)?),
        "bvh-kdop26" => Box::new(Bvh::<Kdop26>::build(mesh, o)?),
        "grid" => Box::new(Grid::build(mesh, GridOptions::default())?),
        "octree" => Box::new(Octree::build(mesh, OctreeOptions::plain())?),
        "loose-octree" => Box::new(Octree::build(mesh, OctreeOptions::loose())?),
        "kdtree" => Box::new(KdTree::build(mesh, KdOptions::default())?),
        "bsp" => Box::new(BspTree::build(mesh, BspOptions::default())?),
        "brute" => Box::new(Brute::new(mesh)),
        _ => return Ok(None),
    }))
}
