//! The meshes and rays of the `accel/<mesh>/<query>` groups, shared by the benchmark and
//! the instruction-count profiles (`examples/ray_profile.rs`, `examples/build_profile.rs`)
//! so that all of them measure the same work.

// Each includer uses its own part of the module.
#![allow(dead_code)]

use glam::Vec3;
use impact_accel::{generate, TriMesh};
use impact_narrow::{Aabb, Ray};

/// The meshes, in the benchmark's order.
pub const SCENE_NAMES: [&str; 3] = ["teapot-in-stadium", "terrain", "torus"];

/// One mesh and its rays.
pub struct Scene {
    pub name: &'static str,
    pub mesh: TriMesh,
    /// A 256 × 256 camera image.
    pub coherent: Vec<Ray>,
    /// 65,536 random rays from inside the mesh's box (a little enlarged).
    pub incoherent: Vec<Ray>,
    /// Every kind, or only the kinds whose parents merge their children (fast to build on
    /// the large meshes).
    pub all_kinds: bool,
}

/// The mesh of one scene (generated alone, as the builds are timed on it).
pub fn scene_mesh(name: &str) -> Option<TriMesh> {
    let mesh = match name {
        "teapot-in-stadium" => generate::teapot_in_stadium(250_000),
        "terrain" => generate::terrain(708, 708, 100.0, 12.0, 1),
        "torus" => generate::torus_with_triangles(10_000),
        _ => return None,
    };
    Some(mesh.expect("generator parameters are valid"))
}

/// One scene by name, with its rays.
pub fn scene(name: &str) -> Option<Scene> {
    let mesh = scene_mesh(name)?;
    let camera = |eye: Vec3, target: Vec3| generate::camera_rays(eye, target, 0.9, 256, 256);
    let incoherent = |b: Aabb| generate::random_rays(&b, 65_536, 7);
    let around = generate::around(&mesh);
    let (name, coherent, incoherent, all_kinds) = match name {
        "teapot-in-stadium" => (
            "teapot-in-stadium",
            camera(Vec3::new(0.0, -5.0, 1.5), Vec3::ZERO),
            incoherent(Aabb {
                min: Vec3::splat(-3.0),
                max: Vec3::splat(3.0),
            }),
            false,
        ),
        "terrain" => (
            "terrain",
            camera(Vec3::new(50.0, -30.0, 50.0), Vec3::new(50.0, 50.0, 0.0)),
            incoherent(around),
            false,
        ),
        _ => (
            "torus",
            camera(Vec3::new(0.0, -4.0, 2.0), Vec3::ZERO),
            incoherent(around),
            true,
        ),
    };
    Some(Scene {
        name,
        mesh,
        coherent,
        incoherent,
        all_kinds,
    })
}

/// Every scene, in the benchmark's order.
pub fn scenes() -> Vec<Scene> {
    SCENE_NAMES.iter().filter_map(|n| scene(n)).collect()
}

/// parry3d's `TriMesh` (its default BVH) over the same triangles.
pub fn parry_mesh(mesh: &TriMesh) -> parry3d::shape::TriMesh {
    parry3d::shape::TriMesh::new(mesh.vertices().to_vec(), mesh.triangles().to_vec())
        .expect("a validated mesh is a valid parry3d mesh")
}

/// parry3d's first hit of a ray within `max_t`.
#[inline]
pub fn parry_ray_first(mesh: &parry3d::shape::TriMesh, r: &Ray, max_t: f32) -> Option<f32> {
    use parry3d::query::RayCast;
    mesh.cast_local_ray(&parry3d::query::Ray::new(r.origin, r.dir), max_t, false)
}

/// obvhs's compressed wide BVH over the same triangles, stored in the tree's order as
/// obvhs's own examples do (no index lookup per hit).
pub struct ObvhsMesh {
    pub bvh: obvhs::cwbvh::CwBvh,
    pub ordered: Vec<obvhs::triangle::Triangle>,
}

/// The triangles as obvhs takes them.
pub fn obvhs_triangles(mesh: &TriMesh) -> Vec<obvhs::triangle::Triangle> {
    let a = |v: Vec3| glam::Vec3A::from_array(v.to_array());
    (0..mesh.triangles().len())
        .map(|i| {
            let [p, q, r] = mesh.corners(i);
            obvhs::triangle::Triangle {
                v0: a(p),
                v1: a(q),
                v2: a(r),
            }
        })
        .collect()
}

/// obvhs's build with its medium settings.
pub fn obvhs_build(tris: &[obvhs::triangle::Triangle]) -> obvhs::cwbvh::CwBvh {
    obvhs::cwbvh::builder::build_cwbvh_from_tris(
        tris,
        obvhs::BvhBuildParams::medium_build(),
        &mut std::time::Duration::default(),
    )
}

impl ObvhsMesh {
    /// Builds over `mesh`'s triangles.
    pub fn new(mesh: &TriMesh) -> Self {
        let tris = obvhs_triangles(mesh);
        let bvh = obvhs_build(&tris);
        let ordered = bvh
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        ObvhsMesh { bvh, ordered }
    }

    /// Whether the unbounded ray hits a triangle.
    #[inline]
    pub fn hits(&self, r: &Ray) -> bool {
        let a = |v: Vec3| glam::Vec3A::from_array(v.to_array());
        let mut hit = obvhs::ray::RayHit::none();
        self.bvh.ray_traverse(
            obvhs::ray::Ray::new_inf(a(r.origin), a(r.dir)),
            &mut hit,
            |ray, id| self.ordered[id].intersect(ray),
        )
    }
}
