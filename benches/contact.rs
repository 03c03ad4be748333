//! Contact manifolds, impact vs parry3d 0.31 on the same seeded penetrating poses.
//!
//! Groups `contact/<a>_<b>`; functions `impact` (the raw manifold), `impact_reduced`
//! (raw, then reduced to at most 4 points by `Manifold::reduce_in_place`) and `parry3d` (`contact_manifolds` through
//! its `DefaultQueryDispatcher`, the path rapier uses). Each iteration is one pair at the
//! next of 256 poses, so the reported time is per call.
//!
//! Groups `contact/<shape>_trimesh` and `contact/<shape>_heightfield` (sphere, capsule,
//! box, convex): functions `impact` (every manifold against a 512-triangle terrain
//! mesh or a 17 × 17 heightfield through `impact_accel::contact::contacts`, internal
//! edges on) and `parry3d` (`contact_manifolds` against its `TriMesh` / `HeightField`
//! with `FIX_INTERNAL_EDGES`, a fresh workspace per call since the poses are unrelated),
//! on the same 256 penetrating poses.
//!
//! `cargo bench --bench contact`

mod complex_surfaces;

use complex_surfaces::{
    impact_surface, parry_surface, surface_cases, surfaces, Surface, SURFACE_KINDS, SURFACE_POSES,
};
use criterion::{criterion_group, criterion_main, Criterion};
use impact_accel::contact::ContactOptions;
use impact_narrow::contact::{contact, Shape};
use impact_narrow::Pose;
use impact_oracle::shapes::to_parry;
use impact_testkit::shapes::{random_shape, Kind, PAIRS};
use impact_testkit::Rng;
use parry3d::math::Pose as PPose;
use parry3d::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d::shape::Shape as PShape;
use std::hint::black_box;

const POSES: usize = 256;

struct Case {
    a: Shape,
    pa: Pose,
    b: Shape,
    pb: Pose,
    parry_a: Box<dyn PShape>,
    qa: PPose,
    parry_b: Box<dyn PShape>,
    qb: PPose,
}

/// Penetrating poses (by parry's `query::contact`), drawn as in tests/contact_oracle.rs.
fn cases(ka: Kind, kb: Kind, seed: u64) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(POSES);
    while out.len() < POSES {
        let (a, ra) = random_shape(&mut rng, ka);
        let (b, rb) = random_shape(&mut rng, kb);
        let pa = rng.pose(1.0);
        let centre = if let Shape::Plane { normal, offset } = a {
            normal * (offset + rng.range(-rb, rb)) + rng.direction()
        } else {
            pa.translation + rng.direction() * rng.range(0.0, ra + rb)
        };
        let pb = Pose::new(centre, rng.rotation()).unwrap();
        let (parry_a, qa) = to_parry(&a, &pa);
        let (parry_b, qb) = to_parry(&b, &pb);
        let hit = parry3d::query::contact(&qa, &*parry_a, &qb, &*parry_b, 0.0).unwrap();
        if hit.is_some_and(|c| c.dist < 0.0) {
            out.push(Case {
                a,
                pa,
                b,
                pb,
                parry_a,
                qa,
                parry_b,
                qb,
            });
        }
    }
    out
}

fn bench_pair(c: &mut Criterion, ka: Kind, kb: Kind, seed: u64) {
    let cases = cases(ka, kb, seed);
    let mut group = c.benchmark_group(format!("contact/{}_{}", ka.name(), kb.name()));
    let mut i = 0;
    group.bench_function("impact", |bench| {
        bench.iter(|| {
            i = (i + 1) % POSES;
            let k = &cases[i];
            black_box(contact(&k.a, &k.pa, &k.b, &k.pb, 0.0))
        })
    });
    group.bench_function("impact_reduced", |bench| {
        bench.iter(|| {
            i = (i + 1) % POSES;
            let k = &cases[i];
            let mut m = contact(&k.a, &k.pa, &k.b, &k.pb, 0.0);
            if let Some(m) = &mut m {
                m.reduce_in_place();
            }
            black_box(m)
        })
    });
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    let mut workspace = None;
    group.bench_function("parry3d", |bench| {
        bench.iter(|| {
            i = (i + 1) % POSES;
            let k = &cases[i];
            let pos12 = k.qa.inv_mul(&k.qb);
            DefaultQueryDispatcher
                .contact_manifolds(
                    &pos12,
                    &*k.parry_a,
                    &*k.parry_b,
                    0.0,
                    &mut manifolds,
                    &mut workspace,
                )
                .unwrap();
            black_box(manifolds.first().map(|m| m.points.len()))
        })
    });
    group.finish();
}

fn bench_surface(c: &mut Criterion, kind: Kind, surface: &Surface, seed: u64) {
    let cases = surface_cases(kind, surface, seed);
    let mut group = c.benchmark_group(format!("contact/{}_{}", kind.name(), surface.name));
    let mut i = 0;
    let mut out = Vec::new();
    let options = ContactOptions::default();
    group.bench_function("impact", |bench| {
        bench.iter(|| {
            i = (i + 1) % SURFACE_POSES;
            black_box(impact_surface(&cases[i], surface, &options, &mut out))
        })
    });
    let mut manifolds = Vec::new();
    group.bench_function("parry3d", |bench| {
        bench.iter(|| {
            i = (i + 1) % SURFACE_POSES;
            black_box(parry_surface(&cases[i], surface, &mut manifolds))
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    for (seed, (ka, kb)) in PAIRS.into_iter().enumerate() {
        bench_pair(c, ka, kb, seed as u64 + 1);
    }
    let surfaces = surfaces();
    for (kind, seed) in SURFACE_KINDS {
        for surface in &surfaces {
            bench_surface(c, kind, surface, seed);
        }
    }
}

criterion_group!(contact_benches, benches);
criterion_main!(contact_benches);
