//! World queries: impact's `World::cast_ray` and `World::overlap_shape` against rapier3d's
//! `QueryPipeline` (`cast_ray_and_get_normal`, `intersect_shape`) over the same bodies,
//! in the same run.
//!
//! Both worlds are built from one scene: a heap of `N` mixed bodies (spheres, capsules,
//! boxes of 0.3–1 m, randomly turned, from the scene's seeded `Heap` generator), no
//! gravity, stepped once so each engine's query structure holds every body (impact's
//! dynamic BVH, rapier's BVH broad phase). One iteration is 10,000 queries: rays from a
//! sphere around the heap aimed at random points inside it (first hit with its normal,
//! solid bodies), or spheres, boxes and capsules at random poses inside it (every body
//! overlapping). The checksum of the answers is compared between the engines once, so
//! both do the same work.
//!
//! `cargo bench --bench query`; a group alone: `cargo bench --bench query -- ray_world`.
//! Instruction counts per query, one world at a time:
//! `QUERY_BENCH_SIZES=1000 valgrind --tool=callgrind target/release/deps/query-<hash> --bench --profile-time 1`,
//! then the inclusive counts of `query::impact_rays` etc. over their calls (each call is
//! 10,000 queries).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::{Capsule, Pose, Ray, Sphere};
use impact_sim::scene::Scene;
use impact_sim::{QueryFilter, World};
use impact_testkit::Rng;
use rapier3d::prelude::{PhysicsWorld, QueryFilter as RapierFilter};
use std::hint::black_box;
use std::time::Duration;

const QUERIES: usize = 10_000;

fn scene(n: u32) -> Scene {
    let columns = ((n as f32 / 8.0).sqrt().ceil() as u32).max(1);
    let text = format!(
        "Scene(dt: 0.016666668, steps: 1, broad_phase: DynamicBvh, generators: [
            Heap(count: {n}, origin: (0.0, 0.0, 0.0), columns: ({columns}, {columns}),
                 size: (0.3, 1.0), density: (500.0, 1500.0), seed: 11),
        ])"
    );
    Scene::from_ron_str(&text, "query bench").unwrap_or_else(|e| panic!("{e}"))
}

/// The heap's bounds: its bodies' centres.
fn bounds(world: &World) -> (Vec3, Vec3) {
    world.bodies().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), (_, b)| (lo.min(b.pose().translation), hi.max(b.pose().translation)),
    )
}

fn rays(world: &World, seed: u64) -> Vec<Ray> {
    let (lo, hi) = bounds(world);
    let (centre, radius) = (0.5 * (lo + hi), 0.5 * (hi - lo).length() + 2.0);
    let mut rng = Rng::new(seed);
    (0..QUERIES)
        .map(|_| {
            let origin = centre + rng.direction() * radius;
            let target = lo + (hi - lo) * Vec3::new(rng.unit(), rng.unit(), rng.unit());
            Ray::new(origin, (target - origin).normalize())
        })
        .collect()
}

fn shapes(world: &World, seed: u64) -> Vec<(Shape, Pose)> {
    let (lo, hi) = bounds(world);
    let mut rng = Rng::new(seed);
    (0..QUERIES)
        .map(|i| {
            let size = rng.range(0.2, 0.6);
            let shape = match i % 3 {
                0 => Shape::Sphere(Sphere::new(Vec3::ZERO, size).unwrap()),
                1 => Shape::cuboid(Vec3::new(size, 0.7 * size, 0.5 * size)).unwrap(),
                _ => Shape::Capsule(
                    Capsule::new(
                        Vec3::new(0.0, -size, 0.0),
                        Vec3::new(0.0, size, 0.0),
                        0.5 * size,
                    )
                    .unwrap(),
                ),
            };
            let at = lo + (hi - lo) * Vec3::new(rng.unit(), rng.unit(), rng.unit());
            (shape, Pose::new(at, rng.rotation()).unwrap())
        })
        .collect()
}

fn worlds(n: u32) -> (World, PhysicsWorld) {
    let scene = scene(n);
    let mut ours = World::from_scene(&scene).unwrap();
    ours.step().unwrap();
    let (mut theirs, _) = impact_oracle::rapier::rapier_world(&scene).unwrap();
    theirs.step();
    (ours, theirs)
}

// Not inlined: instruction counts (callgrind) are read per call of this function.
#[inline(never)]
fn impact_rays(world: &World, rays: &[Ray]) -> (usize, f64) {
    let filter = QueryFilter::default();
    let (mut n, mut sum) = (0, 0.0);
    for ray in rays {
        if let Some(hit) = world.cast_ray(ray, 1.0e4, &filter) {
            n += 1;
            sum += hit.t as f64 + hit.normal.x as f64;
        }
    }
    (n, sum)
}

// Not inlined: instruction counts (callgrind) are read per call of this function.
#[inline(never)]
fn rapier_rays(world: &PhysicsWorld, rays: &[Ray]) -> (usize, f64) {
    let pipeline = world.query_pipeline_with_filter(RapierFilter::default());
    let (mut n, mut sum) = (0, 0.0);
    for ray in rays {
        let ray = rapier3d::parry::query::Ray::new(ray.origin, ray.dir);
        if let Some((_, hit)) = pipeline.cast_ray_and_get_normal(&ray, 1.0e4, true) {
            n += 1;
            sum += hit.time_of_impact as f64 + hit.normal.x as f64;
        }
    }
    (n, sum)
}

// Not inlined: instruction counts (callgrind) are read per call of this function.
#[inline(never)]
fn impact_overlaps(
    world: &World,
    shapes: &[(Shape, Pose)],
    out: &mut Vec<impact_sim::BodyId>,
) -> usize {
    let filter = QueryFilter::default();
    let mut n = 0;
    for (shape, pose) in shapes {
        world.overlap_shape(shape, pose, &filter, out);
        n += out.len();
    }
    n
}

// Not inlined: instruction counts (callgrind) are read per call of this function.
#[inline(never)]
fn rapier_overlaps(
    world: &PhysicsWorld,
    shapes: &[(
        Box<dyn rapier3d::parry::shape::Shape>,
        rapier3d::parry::math::Pose,
    )],
) -> usize {
    let pipeline = world.query_pipeline_with_filter(RapierFilter::default());
    shapes
        .iter()
        .map(|(shape, pose)| pipeline.intersect_shape(*pose, shape.as_ref()).count())
        .sum()
}

fn query(c: &mut Criterion) {
    // `QUERY_BENCH_SIZES=1000` builds only that world (for instruction counts under
    // callgrind, where the other world's setup would mix in).
    let sizes: Vec<u32> = std::env::var("QUERY_BENCH_SIZES")
        .ok()
        .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000]);
    for n in sizes {
        let (ours, theirs) = worlds(n);
        let rays = rays(&ours, 1);
        let (a, b) = (impact_rays(&ours, &rays), rapier_rays(&theirs, &rays));
        // Same hits; t and normals to f32 rounding.
        assert!(
            a.0.abs_diff(b.0) * 1000 <= a.0,
            "hit counts differ: {a:?} vs {b:?}"
        );
        assert!(
            (a.1 - b.1).abs() < 1e-3 * a.1.abs().max(1.0),
            "{a:?} vs {b:?}"
        );
        let mut group = c.benchmark_group("query/ray_world");
        group.sample_size(10);
        group.warm_up_time(Duration::from_secs(1));
        group.measurement_time(Duration::from_secs(5));
        group.bench_function(BenchmarkId::new("impact", n), |bench| {
            bench.iter(|| black_box(impact_rays(&ours, &rays)))
        });
        group.bench_function(BenchmarkId::new("rapier3d", n), |bench| {
            bench.iter(|| black_box(rapier_rays(&theirs, &rays)))
        });
        group.finish();

        let shapes = shapes(&ours, 2);
        let parry: Vec<_> = shapes
            .iter()
            .map(|(s, p)| impact_oracle::shapes::to_parry(s, p))
            .collect();
        let mut out = Vec::with_capacity(64);
        let (a, b) = (
            impact_overlaps(&ours, &shapes, &mut out),
            rapier_overlaps(&theirs, &parry),
        );
        // GJK's tolerance can decide a touching pair either way.
        assert!(a.abs_diff(b) * 1000 <= a.max(1), "{a} vs {b} overlaps");
        let mut group = c.benchmark_group("query/overlap_world");
        group.sample_size(10);
        group.warm_up_time(Duration::from_secs(1));
        group.measurement_time(Duration::from_secs(5));
        group.bench_function(BenchmarkId::new("impact", n), |bench| {
            bench.iter(|| black_box(impact_overlaps(&ours, &shapes, &mut out)))
        });
        group.bench_function(BenchmarkId::new("rapier3d", n), |bench| {
            bench.iter(|| black_box(rapier_overlaps(&theirs, &parry)))
        });
        group.finish();
    }
}

criterion_group!(benches, query);
criterion_main!(benches);
