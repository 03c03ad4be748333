//! Ray queries and builds over triangle meshes: impact-accel's hierarchies (one function
//! per `--structure` name) beside parry3d's `TriMesh` (its default BVH) and obvhs's CWBVH
//! (first hits), on the same triangles and rays, single thread.
//!
//! Groups `accel/<mesh>/<query>`: meshes `teapot-in-stadium` (≈ 254k triangles), `terrain`
//! (≈ 1M), `torus` (10k); queries `ray_first_coherent` (a 256 × 256 camera image),
//! `ray_first_incoherent` (65 536 rays, random origins and directions), `ray_any`
//! (incoherent segments), `inside` (closed meshes) and `build`. Throughput is in rays (or
//! points) per second; the memory of each structure is printed once as
//! `accel-memory <mesh> <structure> bytes_per_triangle=…`.
//!
//! The space partitions (`kdtree`, `octree`, `loose-octree`, `grid`, `bsp`) run in the same
//! groups under their `--structure` names; where one is too slow for the whole ray set
//! (the grid on the teapot in the stadium) it runs on a prefix, rays/s still per ray.
//! `accel/torus-100k/inside` compares the BSP tree's membership (a descent to a cell
//! classified in or out) with ray parity through `bvh-aabb` on a closed 100k-triangle
//! torus.
//!
//! ```text
//! cargo bench --bench accel -- 'accel/teapot-in-stadium/ray_first'
//! ```

#[path = "accel_scenes.rs"]
mod accel_scenes;

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use glam::Vec3;
use impact_accel::{
    generate, structure_name, BoundingVolume, BspOptions, BspTree, BuildOptions, Bvh, Grid,
    GridOptions, KdOptions, KdTree, MeshQuery, Octree, OctreeOptions, TriMesh,
};
use impact_narrow::{Aabb, Capsule, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Ray, Sphere};
use impact_rng::SplitMix64;
use parry3d::query::RayCast;
use std::hint::black_box;
use std::time::Duration;

use accel_scenes::{
    obvhs_build, obvhs_triangles, parry_mesh, parry_ray_first, scenes, ObvhsMesh, Scene,
};

fn configure<'a>(
    c: &'a mut Criterion,
    name: String,
    elements: usize,
) -> BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(elements as u64));
    g
}

/// Queries one kind of hierarchy in every group of a scene.
fn ours<V: BoundingVolume>(c: &mut Criterion, s: &Scene, segments: &[(Ray, f32)], points: &[Vec3]) {
    let name = structure_name::<V>();
    let bvh = Bvh::<V>::build(&s.mesh, BuildOptions::default()).unwrap();
    eprintln!(
        "accel-memory {} {name} bytes_per_triangle={:.1}",
        s.name,
        bvh.memory_bytes() as f64 / s.mesh.triangles().len() as f64
    );
    for (query, rays) in [
        ("ray_first_coherent", &s.coherent),
        ("ray_first_incoherent", &s.incoherent),
    ] {
        let mut g = configure(c, format!("accel/{}/{query}", s.name), rays.len());
        g.bench_function(name, |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| bvh.ray_first(r, f32::INFINITY).is_some())
                    .count()
            })
        });
        g.finish();
    }
    let mut g = configure(c, format!("accel/{}/ray_any", s.name), segments.len());
    g.bench_function(name, |b| {
        b.iter(|| segments.iter().filter(|(r, t)| bvh.ray_any(r, *t)).count())
    });
    g.finish();
    if !points.is_empty() {
        let mut g = configure(c, format!("accel/{}/inside", s.name), points.len());
        g.bench_function(name, |b| {
            b.iter(|| points.iter().filter(|p| bvh.contains_point(**p)).count())
        });
        g.finish();
    }
    let mut g = configure(
        c,
        format!("accel/{}/build", s.name),
        s.mesh.triangles().len(),
    );
    g.bench_function(name, |b| {
        b.iter(|| Bvh::<V>::build(black_box(&s.mesh), BuildOptions::default()).unwrap())
    });
    g.finish();
}

/// Queries one space partition in every group of a scene; `max_rays` caps the rays of a
/// structure that would take too long on the whole set.
fn space<Q: MeshQuery>(
    c: &mut Criterion,
    s: &Scene,
    segments: &[(Ray, f32)],
    points: &[Vec3],
    build: impl Fn(&TriMesh) -> Q,
    bytes: fn(&Q) -> usize,
    max_rays: usize,
) {
    let q = build(&s.mesh);
    let name = q.name();
    eprintln!(
        "accel-memory {} {name} bytes_per_triangle={:.1}",
        s.name,
        bytes(&q) as f64 / s.mesh.triangles().len() as f64
    );
    for (query, rays) in [
        ("ray_first_coherent", &s.coherent),
        ("ray_first_incoherent", &s.incoherent),
    ] {
        let rays = &rays[..rays.len().min(max_rays)];
        let mut g = configure(c, format!("accel/{}/{query}", s.name), rays.len());
        g.bench_function(name, |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| q.ray_first(r, f32::INFINITY).is_some())
                    .count()
            })
        });
        g.finish();
    }
    let segments = &segments[..segments.len().min(max_rays)];
    let mut g = configure(c, format!("accel/{}/ray_any", s.name), segments.len());
    g.bench_function(name, |b| {
        b.iter(|| segments.iter().filter(|(r, t)| q.ray_any(r, *t)).count())
    });
    g.finish();
    if !points.is_empty() {
        let points = &points[..points.len().min(max_rays)];
        let mut g = configure(c, format!("accel/{}/inside", s.name), points.len());
        g.bench_function(name, |b| {
            b.iter(|| points.iter().filter(|p| q.contains_point(**p)).count())
        });
        g.finish();
    }
    let mut g = configure(
        c,
        format!("accel/{}/build", s.name),
        s.mesh.triangles().len(),
    );
    g.bench_function(name, |b| b.iter(|| build(black_box(&s.mesh))));
    g.finish();
}

/// Every space partition over a scene (the BSP tree on the small mesh only).
fn space_partitions(c: &mut Criterion, s: &Scene, segments: &[(Ray, f32)], points: &[Vec3]) {
    let all = usize::MAX;
    let clustered = s.name == "teapot-in-stadium";
    space(
        c,
        s,
        segments,
        points,
        |m| KdTree::build(m, KdOptions::default()).unwrap(),
        KdTree::memory_bytes,
        all,
    );
    space(
        c,
        s,
        segments,
        points,
        |m| Octree::build(m, OctreeOptions::plain()).unwrap(),
        Octree::memory_bytes,
        all,
    );
    space(
        c,
        s,
        segments,
        points,
        |m| Octree::build(m, OctreeOptions::loose()).unwrap(),
        Octree::memory_bytes,
        all,
    );
    let grid_rays = if clustered { 256 } else { all };
    space(
        c,
        s,
        segments,
        points,
        |m| Grid::build(m, GridOptions::default()).unwrap(),
        Grid::memory_bytes,
        grid_rays,
    );
    space(
        c,
        s,
        segments,
        points,
        |m| BspTree::build(m, BspOptions::default()).unwrap(),
        BspTree::memory_bytes,
        all,
    );
}

/// Membership on a closed 100k-triangle torus: the BSP tree's descent against ray parity
/// through the fastest hierarchy.
fn membership_100k(c: &mut Criterion) {
    let mesh = generate::torus_with_triangles(100_000).unwrap();
    let bounds = generate::around(&mesh);
    let points: Vec<Vec3> = generate::random_rays(&bounds, 16_384, 11)
        .iter()
        .map(|r| r.origin)
        .collect();
    let bvh = Bvh::<Aabb>::build(&mesh, BuildOptions::default()).unwrap();
    let bsp = BspTree::build(&mesh, BspOptions::default()).unwrap();
    let mut g = configure(c, "accel/torus-100k/inside".into(), points.len());
    g.bench_function("bvh-aabb", |b| {
        b.iter(|| points.iter().filter(|p| bvh.contains_point(**p)).count())
    });
    g.bench_function("bsp", |b| {
        b.iter(|| points.iter().filter(|p| bsp.contains_point(**p)).count())
    });
    g.finish();
}

fn parry(c: &mut Criterion, s: &Scene, segments: &[(Ray, f32)], points: &[Vec3]) {
    let build = || parry_mesh(&s.mesh);
    let mesh = build();
    let cast = |r: &Ray, t: f32| parry_ray_first(&mesh, r, t);
    for (query, rays) in [
        ("ray_first_coherent", &s.coherent),
        ("ray_first_incoherent", &s.incoherent),
    ] {
        let mut g = configure(c, format!("accel/{}/{query}", s.name), rays.len());
        g.bench_function("parry3d", |b| {
            b.iter(|| rays.iter().filter(|r| cast(r, f32::MAX).is_some()).count())
        });
        g.finish();
    }
    let mut g = configure(c, format!("accel/{}/ray_any", s.name), segments.len());
    g.bench_function("parry3d", |b| {
        b.iter(|| {
            segments
                .iter()
                .filter(|(r, t)| {
                    mesh.intersects_local_ray(&parry3d::query::Ray::new(r.origin, r.dir), *t)
                })
                .count()
        })
    });
    g.finish();
    if !points.is_empty() {
        // parry's TriMesh without topology has no inside test; its point projection with
        // `solid` gives one for oriented closed meshes once pseudo-normals are computed.
        let solid = parry3d::shape::TriMesh::with_flags(
            s.mesh.vertices().to_vec(),
            s.mesh.triangles().to_vec(),
            parry3d::shape::TriMeshFlags::ORIENTED,
        )
        .unwrap();
        use parry3d::query::PointQuery;
        let mut g = configure(c, format!("accel/{}/inside", s.name), points.len());
        g.bench_function("parry3d", |b| {
            b.iter(|| {
                points
                    .iter()
                    .filter(|p| solid.contains_local_point(**p))
                    .count()
            })
        });
        g.finish();
    }
    let mut g = configure(
        c,
        format!("accel/{}/build", s.name),
        s.mesh.triangles().len(),
    );
    g.bench_function("parry3d", |b| b.iter(build));
    g.finish();
}

fn obvhs_peer(c: &mut Criterion, s: &Scene) {
    let peer = ObvhsMesh::new(&s.mesh);
    for (query, rays) in [
        ("ray_first_coherent", &s.coherent),
        ("ray_first_incoherent", &s.incoherent),
    ] {
        let mut g = configure(c, format!("accel/{}/{query}", s.name), rays.len());
        g.bench_function("obvhs", |b| {
            b.iter(|| rays.iter().filter(|r| peer.hits(r)).count())
        });
        g.finish();
    }
    let tris = obvhs_triangles(&s.mesh);
    let mut g = configure(
        c,
        format!("accel/{}/build", s.name),
        s.mesh.triangles().len(),
    );
    g.bench_function("obvhs", |b| b.iter(|| obvhs_build(&tris)));
    g.finish();
}

fn bench(c: &mut Criterion) {
    for s in scenes() {
        let mut rng = SplitMix64::new(3);
        let diag = (s.mesh.aabb().max - s.mesh.aabb().min).length();
        let segments: Vec<(Ray, f32)> = s
            .incoherent
            .iter()
            .map(|r| (*r, rng.next_f32() * 0.2 * diag))
            .collect();
        let points: Vec<Vec3> = if s.mesh.is_watertight() {
            s.incoherent.iter().take(16_384).map(|r| r.origin).collect()
        } else {
            Vec::new()
        };
        ours::<Aabb>(c, &s, &segments, &points);
        ours::<Kdop6>(c, &s, &segments, &points);
        ours::<Kdop14>(c, &s, &segments, &points);
        ours::<Kdop18>(c, &s, &segments, &points);
        ours::<Kdop26>(c, &s, &segments, &points);
        if s.all_kinds {
            ours::<Sphere>(c, &s, &segments, &points);
            ours::<Obb>(c, &s, &segments, &points);
            ours::<Capsule>(c, &s, &segments, &points);
        }
        space_partitions(c, &s, &segments, &points);
        parry(c, &s, &segments, &points);
        obvhs_peer(c, &s);
    }
    membership_100k(c);
}

criterion_group!(benches, bench);
criterion_main!(benches);
