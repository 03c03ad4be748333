//! The terrain surfaces and seeded poses of the `contact/<shape>_trimesh` and
//! `contact/<shape>_heightfield` groups, shared by the benchmark and the
//! instruction-count profile (`examples/complex_contact_profile.rs`) so that both
//! measure the same calls.

use glam::Vec3;
use impact_accel::contact::{contacts, Collider, ContactOptions, MeshShape, PartContact};
use impact_accel::{generate, HeightField};
use impact_narrow::contact::Shape;
use impact_narrow::Pose;
use impact_oracle::complex::{heightfield_to_parry, mesh_to_parry};
use impact_oracle::shapes::to_parry;
use impact_testkit::shapes::{random_shape, Kind};
use impact_testkit::Rng;
use parry3d::math::Pose as PPose;
use parry3d::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d::shape::Shape as PShape;

/// Poses per group; each call takes the next.
pub const SURFACE_POSES: usize = 256;

/// The shapes run against each surface, with the seed of their poses.
pub const SURFACE_KINDS: [(Kind, u64); 4] = [
    (Kind::Sphere, 100),
    (Kind::Capsule, 101),
    (Kind::Box, 102),
    (Kind::Convex, 103),
];

/// A point on a surface and its up direction.
type Sampler = dyn Fn(&mut Rng) -> (Vec3, Vec3);

/// A terrain surface: ours, parry's twin and its pose, and a point on it with its up
/// direction.
pub struct Surface {
    /// `trimesh` or `heightfield`.
    pub name: &'static str,
    ours: Box<dyn Fn() -> Collider<'static>>,
    parry: Box<dyn PShape>,
    pose: PPose,
    sample: Box<Sampler>,
}

/// A 512-triangle terrain mesh and a 17 × 17 heightfield, both 16 m square, parry's
/// twins with `FIX_INTERNAL_EDGES`.
pub fn surfaces() -> Vec<Surface> {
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

/// One pose of a shape against a surface, ours and parry's.
pub struct SurfaceCase {
    shape: Shape,
    pose: Pose,
    parry_shape: Box<dyn PShape>,
    parry_pose: PPose,
}

/// [`SURFACE_POSES`] poses of a `kind` shape penetrating the surface (by parry's
/// `query::contact`), drawn from `seed`.
pub fn surface_cases(kind: Kind, surface: &Surface, seed: u64) -> Vec<SurfaceCase> {
    let mut rng = Rng::new(seed);
    let mut cases = Vec::with_capacity(SURFACE_POSES);
    while cases.len() < SURFACE_POSES {
        let (shape, r) = random_shape(&mut rng, kind);
        let (on, up) = (surface.sample)(&mut rng);
        let pose = Pose::new(on + up * rng.range(-0.5 * r, r), rng.rotation()).unwrap();
        let (parry_shape, parry_pose) = to_parry(&shape, &pose);
        let hit = parry3d::query::contact(
            &parry_pose,
            &*parry_shape,
            &surface.pose,
            &*surface.parry,
            0.0,
        )
        .unwrap();
        if hit.is_some_and(|h| h.dist < 0.0) {
            cases.push(SurfaceCase {
                shape,
                pose,
                parry_shape,
                parry_pose,
            });
        }
    }
    cases
}

/// Our manifolds of the case (internal edges on) into `out`; their count.
#[inline]
pub fn impact_surface(
    case: &SurfaceCase,
    surface: &Surface,
    options: &ContactOptions,
    out: &mut Vec<PartContact>,
) -> usize {
    out.clear();
    contacts(
        Collider::Shape(&case.shape),
        &case.pose,
        (surface.ours)(),
        &Pose::IDENTITY,
        options,
        out,
    );
    out.len()
}

/// Parry's manifolds of the case (`contact_manifolds`, a fresh workspace since the
/// poses are unrelated) into `manifolds`; their count.
#[inline]
pub fn parry_surface(
    case: &SurfaceCase,
    surface: &Surface,
    manifolds: &mut Vec<ContactManifold<(), ()>>,
) -> usize {
    let pos12 = case.parry_pose.inv_mul(&surface.pose);
    let mut workspace = None;
    DefaultQueryDispatcher
        .contact_manifolds(
            &pos12,
            &*case.parry_shape,
            &*surface.parry,
            0.0,
            manifolds,
            &mut workspace,
        )
        .unwrap();
    manifolds.len()
}
