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

use criterion::{criterion_group, criterion_main, Criterion};
use glam::Vec3;
use impact_accel::contact::{contacts, Collider, ContactOptions, MeshShape};
use impact_accel::{generate, HeightField};
use impact_narrow::contact::{contact, Shape};
use impact_narrow::Pose;
use impact_oracle::complex::{heightfield_to_parry, mesh_to_parry};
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

/// A point on a surface and its up direction.
type Sampler = dyn Fn(&mut Rng) -> (Vec3, Vec3);

/// A terrain surface for the complex groups: ours, parry's twin and its pose, and a
/// point on it with its up direction.
struct Surface {
    name: &'static str,
    ours: Box<dyn Fn() -> Collider<'static>>,
    parry: Box<dyn PShape>,
    pose: PPose,
    sample: Box<Sampler>,
}

fn surfaces() -> Vec<Surface> {
    let mesh: &'static MeshShape = Box::leak(Box::new(
        MeshShape::new(generate::terrain(16, 16, 16.0, 1.5, 3).unwrap()).unwrap(),
    ));
    let field: &'static HeightField = Box::leak(Box::new(
        HeightField::generate(17, 17, 1.0, 1.5, 7).unwrap(),
    ));
    let (parry_field, field_pose) = heightfield_to_parry(field, &Pose::IDENTITY, true);
    vec![
        Surface {
            name: "trimesh",
            ours: Box::new(move || Collider::Mesh(mesh)),
            parry: Box::new(mesh_to_parry(mesh.mesh(), true)),
            pose: PPose::IDENTITY,
            sample: Box::new(move |rng| {
                let (x, y) = (rng.range(2.0, 14.0), rng.range(2.0, 14.0));
                let down = impact_narrow::Ray::new(Vec3::new(x, y, 10.0), -Vec3::Z);
                let t = mesh
                    .bvh()
                    .ray_first(&down, f32::INFINITY)
                    .map_or(10.0, |h| h.t);
                (Vec3::new(x, y, 10.0 - t), Vec3::Z)
            }),
        },
        Surface {
            name: "heightfield",
            ours: Box::new(move || Collider::HeightField(field)),
            parry: Box::new(parry_field),
            pose: field_pose,
            sample: Box::new(move |rng| {
                let (x, z) = (rng.range(2.0, 14.0), rng.range(2.0, 14.0));
                (
                    Vec3::new(x, field.height_at(x, z).unwrap_or(0.0), z),
                    Vec3::Y,
                )
            }),
        },
    ]
}

fn bench_surface(c: &mut Criterion, kind: Kind, surface: &Surface, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut cases = Vec::with_capacity(POSES);
    while cases.len() < POSES {
        let (shape, r) = random_shape(&mut rng, kind);
        let (on, up) = (surface.sample)(&mut rng);
        let pose = Pose::new(on + up * rng.range(-0.5 * r, r), rng.rotation()).unwrap();
        let (ps, pq) = to_parry(&shape, &pose);
        let hit = parry3d::query::contact(&pq, &*ps, &surface.pose, &*surface.parry, 0.0).unwrap();
        if hit.is_some_and(|h| h.dist < 0.0) {
            cases.push((shape, pose, ps, pq));
        }
    }
    let mut group = c.benchmark_group(format!("contact/{}_{}", kind.name(), surface.name));
    let mut i = 0;
    let mut out = Vec::new();
    let options = ContactOptions::default();
    group.bench_function("impact", |bench| {
        bench.iter(|| {
            i = (i + 1) % POSES;
            let (shape, pose, _, _) = &cases[i];
            out.clear();
            contacts(
                Collider::Shape(shape),
                pose,
                (surface.ours)(),
                &Pose::IDENTITY,
                &options,
                &mut out,
            );
            black_box(out.len())
        })
    });
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    group.bench_function("parry3d", |bench| {
        bench.iter(|| {
            i = (i + 1) % POSES;
            let (_, _, ps, pq) = &cases[i];
            let pos12 = pq.inv_mul(&surface.pose);
            let mut workspace = None;
            DefaultQueryDispatcher
                .contact_manifolds(
                    &pos12,
                    &**ps,
                    &*surface.parry,
                    0.0,
                    &mut manifolds,
                    &mut workspace,
                )
                .unwrap();
            black_box(manifolds.len())
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    for (seed, (ka, kb)) in PAIRS.into_iter().enumerate() {
        bench_pair(c, ka, kb, seed as u64 + 1);
    }
    let surfaces = surfaces();
    for (seed, kind) in [Kind::Sphere, Kind::Capsule, Kind::Box, Kind::Convex]
        .into_iter()
        .enumerate()
    {
        for surface in &surfaces {
            bench_surface(c, kind, surface, 100 + seed as u64);
        }
    }
}

criterion_group!(contact_benches, benches);
criterion_main!(contact_benches);
