//! Overlap and ray-cast speed, impact vs parry3d on the same 1,024 poses per pair.
//!
//! `cargo bench --bench overlap`; `python3 scripts/bench_table.py overlap ray` turns the
//! results into the README table (ns per test = time per iteration / 1,024).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use impact_narrow::{overlaps, Aabb, Capsule, Obb, Overlaps, Ray, Sphere, Volume};
use impact_oracle::volumes::to_parry;
use impact_testkit::volumes::{all_pairs, random_volume, size, translated, Kind};
use impact_testkit::Rng;
use parry3d::math::Pose as PPose;
use parry3d::shape::SharedShape;
use std::hint::black_box;
use std::time::Duration;

const POSES: usize = 1024;

fn pair_poses(ka: Kind, kb: Kind, seed: u64) -> Vec<(Volume, Volume)> {
    let mut rng = Rng::new(seed);
    (0..POSES)
        .map(|i| {
            let s = rng.log_uniform(1e-2, 1e2);
            let a = random_volume(ka, &mut rng, s, i);
            let sb = s * rng.log_uniform(0.3, 3.0);
            let b = random_volume(kb, &mut rng, sb, i / 4);
            // Centres spread over about twice the combined size: roughly half overlap.
            let d = rng.direction() * rng.range(0.0, 1.5) * (size(&a) + size(&b));
            (a, translated(&b, d))
        })
        .collect()
}

fn bench_overlap(c: &mut Criterion) {
    for (index, (ka, kb)) in all_pairs().into_iter().enumerate() {
        let poses = pair_poses(ka, kb, 77 + index as u64);
        let twins: Vec<((PPose, SharedShape), (PPose, SharedShape))> = poses
            .iter()
            .map(|(a, b)| (to_parry(a), to_parry(b)))
            .collect();
        let mut group = c.benchmark_group(format!("overlap/{}_{}", ka.name(), kb.name()));
        group.throughput(Throughput::Elements(POSES as u64));
        // `impact`: the pair's own function on concrete types, as a caller that knows its
        // volumes uses it. k-DOP pairs mix K = 6..26 per pose, so they go through the enum.
        // `impact_volume`: every pair through the `Volume` enum dispatch.
        use Kind::*;
        match (ka, kb) {
            (Sphere, Sphere) => {
                typed::<impact_narrow::Sphere, impact_narrow::Sphere>(&mut group, &poses)
            }
            (Sphere, Aabb) => {
                typed::<impact_narrow::Sphere, impact_narrow::Aabb>(&mut group, &poses)
            }
            (Sphere, Obb) => typed::<impact_narrow::Sphere, impact_narrow::Obb>(&mut group, &poses),
            (Sphere, Capsule) => {
                typed::<impact_narrow::Sphere, impact_narrow::Capsule>(&mut group, &poses)
            }
            (Aabb, Aabb) => typed::<impact_narrow::Aabb, impact_narrow::Aabb>(&mut group, &poses),
            (Aabb, Obb) => typed::<impact_narrow::Aabb, impact_narrow::Obb>(&mut group, &poses),
            (Aabb, Capsule) => {
                typed::<impact_narrow::Aabb, impact_narrow::Capsule>(&mut group, &poses)
            }
            (Obb, Obb) => typed::<impact_narrow::Obb, impact_narrow::Obb>(&mut group, &poses),
            (Obb, Capsule) => {
                typed::<impact_narrow::Obb, impact_narrow::Capsule>(&mut group, &poses)
            }
            (Capsule, Capsule) => {
                typed::<impact_narrow::Capsule, impact_narrow::Capsule>(&mut group, &poses)
            }
            _ => {
                group.bench_function("impact", |bench| bench.iter(|| count_volume_hits(&poses)));
            }
        }
        group.bench_function("impact_volume", |bench| {
            bench.iter(|| count_volume_hits(&poses))
        });
        group.bench_function("parry3d", |bench| {
            bench.iter(|| {
                let mut hits = 0u32;
                for ((pa, sa), (pb, sb)) in &twins {
                    hits += parry3d::query::intersection_test(
                        black_box(pa),
                        sa.as_ref(),
                        pb,
                        sb.as_ref(),
                    )
                    .unwrap()
                    .intersecting as u32;
                }
                hits
            })
        });
        group.finish();
    }
}

fn count_volume_hits(poses: &[(Volume, Volume)]) -> u32 {
    let mut hits = 0u32;
    for (a, b) in poses {
        hits += overlaps(black_box(a), black_box(b)) as u32;
    }
    hits
}

/// Unwraps a `Volume` into its concrete type for the typed benchmark.
trait Concrete: Sized + Copy {
    fn from_volume(v: &Volume) -> Self;
}
macro_rules! concrete {
    ($t:ident) => {
        impl Concrete for $t {
            fn from_volume(v: &Volume) -> Self {
                match v {
                    Volume::$t(x) => *x,
                    other => panic!(
                        "expected {} in the bench poses, got {other:?}",
                        stringify!($t)
                    ),
                }
            }
        }
    };
}
concrete!(Sphere);
concrete!(Aabb);
concrete!(Obb);
concrete!(Capsule);

fn typed<A: Concrete + Overlaps<B>, B: Concrete>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    poses: &[(Volume, Volume)],
) {
    let pairs: Vec<(A, B)> = poses
        .iter()
        .map(|(a, b)| (A::from_volume(a), B::from_volume(b)))
        .collect();
    group.bench_function("impact", |bench| {
        bench.iter(|| {
            let mut hits = 0u32;
            for (a, b) in &pairs {
                hits += black_box(a).overlaps(black_box(b)) as u32;
            }
            hits
        })
    });
}

fn bench_ray(c: &mut Criterion) {
    for (index, kind) in Kind::ALL.into_iter().enumerate() {
        let mut rng = Rng::new(991 + index as u64);
        let cases: Vec<(Volume, Ray)> = (0..POSES)
            .map(|i| {
                let s = rng.log_uniform(1e-2, 1e2);
                let v = random_volume(kind, &mut rng, s, i);
                let e = size(&v);
                let origin = rng.direction() * e * rng.range(1.2, 4.0);
                let dir = rng.vec_in(1.2) * e - origin;
                (v, Ray::new(origin, dir))
            })
            .collect();
        let twins: Vec<((PPose, SharedShape), parry3d::query::Ray)> = cases
            .iter()
            .map(|(v, r)| (to_parry(v), parry3d::query::Ray::new(r.origin, r.dir)))
            .collect();
        let mut group = c.benchmark_group(format!("ray/{}", kind.name()));
        group.throughput(Throughput::Elements(POSES as u64));
        group.bench_function("impact", |bench| {
            bench.iter(|| {
                let mut sum = 0.0f32;
                for (v, r) in &cases {
                    if let Some(h) = black_box(v).ray_cast(black_box(r), f32::MAX) {
                        sum += h.t;
                    }
                }
                sum
            })
        });
        group.bench_function("parry3d", |bench| {
            bench.iter(|| {
                let mut sum = 0.0f32;
                for ((pose, shape), r) in &twins {
                    if let Some(t) = shape.cast_ray(black_box(pose), black_box(r), f32::MAX, true) {
                        sum += t;
                    }
                }
                sum
            })
        });
        group.finish();
    }
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1200))
}

criterion_group! { name = benches; config = config(); targets = bench_overlap, bench_ray }
criterion_main!(benches);
