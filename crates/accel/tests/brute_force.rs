//! Every structure equals brute force on seeded meshes and rays: first hits (10⁵ rays per
//! structure and mesh), any hits, all hits, membership, volume overlap, and mesh–mesh
//! pairs and closest distance.

use glam::Vec3;
use impact_accel::{generate, BoundingVolume, Brute, BuildOptions, Bvh, MeshHit, Split, TriMesh};
use impact_narrow::{
    Aabb, Capsule, Kdop, Kdop14, Kdop18, Kdop26, Kdop6, Obb, Pose, Ray, Sphere, Volume,
};
use impact_rng::SplitMix64;

const RAYS: usize = 100_000;

/// The mesh's box grown by half its size about its centre.
fn grown(mesh: &TriMesh) -> Aabb {
    let b = mesh.aabb();
    let (c, h) = (
        b.center(),
        b.half_extents() * 1.5 + Vec3::splat(1e-3 * mesh.scale()),
    );
    Aabb {
        min: c - h,
        max: c + h,
    }
}

/// Rays and their `max_t`: every other one is a segment of random length.
fn rays(mesh: &TriMesh, seed: u64) -> Vec<(Ray, f32)> {
    let mut rng = SplitMix64::new(seed ^ 0xabc);
    let diag = (mesh.aabb().max - mesh.aabb().min).length();
    generate::random_rays(&grown(mesh), RAYS, seed)
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            (
                r,
                if i % 2 == 0 {
                    f32::INFINITY
                } else {
                    rng.next_f32() * diag
                },
            )
        })
        .collect()
}

fn random_volume(rng: &mut SplitMix64, bounds: &Aabb, kind: u64) -> Volume {
    let size = (bounds.max - bounds.min).length();
    let mut point = || {
        bounds.min
            + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * (bounds.max - bounds.min)
    };
    let (c, d) = (point(), point());
    let r = size * 0.05;
    match kind % 8 {
        0 => Volume::Sphere(Sphere::new(c, r).unwrap()),
        1 => {
            Volume::Aabb(Aabb::from_center_half_extents(c, Vec3::new(r, 0.5 * r, 2.0 * r)).unwrap())
        }
        2 => Volume::Obb(
            Obb::new(
                c,
                Vec3::new(r, 0.3 * r, 1.5 * r),
                SplitMix64::new(kind).next_rotation(),
            )
            .unwrap(),
        ),
        3 => Volume::Capsule(Capsule::new(c, c + (d - c) * 0.2, 0.3 * r).unwrap()),
        4 => Volume::Kdop6(Kdop6::from_points([c, c + Vec3::splat(r)]).unwrap()),
        5 => Volume::Kdop14(
            Kdop14::from_points([c, c + Vec3::new(r, 0.0, 0.5 * r), c - Vec3::Y * r]).unwrap(),
        ),
        6 => Volume::Kdop18(Kdop18::from_points([c, c + (d - c) * 0.1, c + Vec3::Z * r]).unwrap()),
        _ => Volume::Kdop26(
            Kdop26::from_points([c, c + Vec3::new(r, r, 0.0), c + Vec3::new(0.0, 0.2 * r, r)])
                .unwrap(),
        ),
    }
}

/// What brute force says for the mesh, computed once and compared with every structure.
struct Reference {
    rays: Vec<(Ray, f32)>,
    first: Vec<Option<MeshHit>>,
    all: Vec<Vec<MeshHit>>,
    points: Vec<(Vec3, bool)>,
    volumes: Vec<(Volume, Vec<u32>)>,
}

impl Reference {
    fn new(mesh: &TriMesh, seed: u64) -> Reference {
        let brute = Brute::new(mesh);
        let rays = rays(mesh, seed);
        let first: Vec<_> = rays.iter().map(|(r, t)| brute.ray_first(r, *t)).collect();
        let all = rays[..RAYS / 10]
            .iter()
            .map(|(r, t)| {
                let mut out = Vec::new();
                brute.ray_all(r, *t, &mut out);
                out
            })
            .collect();
        let mut rng = SplitMix64::new(seed + 1);
        let bounds = grown(mesh);
        let points = if mesh.is_watertight() {
            (0..10_000)
                .map(|_| {
                    let p = bounds.min
                        + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
                            * (bounds.max - bounds.min);
                    (p, brute.contains_point(p))
                })
                .collect()
        } else {
            Vec::new()
        };
        let volumes = (0..400)
            .map(|k| {
                let v = random_volume(&mut rng, &mesh.aabb(), k);
                let mut out = Vec::new();
                brute.overlapping(&v, &mut out);
                (v, out)
            })
            .collect();
        let r = Reference {
            rays,
            first,
            all,
            points,
            volumes,
        };
        // Guard against a vacuous comparison.
        let hits = r.first.iter().filter(|h| h.is_some()).count();
        assert!(hits > RAYS / 20, "only {hits} hits");
        if !r.points.is_empty() {
            let inside = r.points.iter().filter(|p| p.1).count();
            assert!(inside > 100 && inside < 9_900, "{inside} inside");
        }
        assert!(r.volumes.iter().filter(|v| !v.1.is_empty()).count() > 20);
        r
    }

    fn check<V: BoundingVolume>(&self, mesh: &TriMesh, options: BuildOptions) {
        let bvh = Bvh::<V>::build(mesh, options).unwrap();
        let name = V::NAME;
        for (i, ((ray, max_t), expected)) in self.rays.iter().zip(&self.first).enumerate() {
            assert_eq!(
                bvh.ray_first(ray, *max_t),
                *expected,
                "{name}: first hit of ray {i} {ray:?} max_t {max_t}"
            );
            assert_eq!(
                bvh.ray_any(ray, *max_t),
                expected.is_some(),
                "{name}: any hit of ray {i}"
            );
        }
        let mut out = Vec::new();
        for ((ray, max_t), expected) in self.rays.iter().zip(&self.all) {
            bvh.ray_all(ray, *max_t, &mut out);
            assert_eq!(&out, expected, "{name}: all hits of {ray:?}");
        }
        for &(p, inside) in &self.points {
            assert_eq!(bvh.contains_point(p), inside, "{name}: membership of {p}");
        }
        let mut tris = Vec::new();
        for (v, expected) in &self.volumes {
            bvh.overlapping(v, &mut tris);
            assert_eq!(&tris, expected, "{name}: triangles overlapping {v:?}");
        }
    }

    fn check_all_kinds(&self, mesh: &TriMesh) {
        let o = BuildOptions::default();
        self.check::<Aabb>(mesh, o);
        self.check::<Aabb>(
            mesh,
            BuildOptions {
                split: Split::Median,
                max_leaf: 2,
            },
        );
        self.check::<Aabb>(
            mesh,
            BuildOptions {
                split: Split::Sah { bins: 8 },
                max_leaf: 1,
            },
        );
        self.check::<Sphere>(mesh, o);
        self.check::<Obb>(mesh, o);
        self.check::<Capsule>(mesh, o);
        self.check::<Kdop<6>>(mesh, o);
        self.check::<Kdop<14>>(mesh, o);
        self.check::<Kdop<18>>(mesh, o);
        self.check::<Kdop<26>>(mesh, o);
    }
}

#[test]
fn torus_every_structure_equals_brute_force() {
    let mesh = generate::torus_with_triangles(1500).unwrap();
    Reference::new(&mesh, 1).check_all_kinds(&mesh);
}

#[test]
fn sphere_every_structure_equals_brute_force() {
    let mesh = generate::uv_sphere(Vec3::new(0.5, -0.25, 2.0), 1.5, 20, 40).unwrap();
    Reference::new(&mesh, 2).check_all_kinds(&mesh);
}

#[test]
fn terrain_every_structure_equals_brute_force() {
    let mesh = generate::terrain(32, 24, 10.0, 2.0, 3).unwrap();
    Reference::new(&mesh, 3).check_all_kinds(&mesh);
}

#[test]
fn soup_every_structure_equals_brute_force() {
    let mesh = generate::soup(1200, 5.0, 0.6, 4).unwrap();
    Reference::new(&mesh, 4).check_all_kinds(&mesh);
}

#[test]
fn teapot_in_stadium_every_structure_equals_brute_force() {
    let mesh = generate::teapot_in_stadium(800).unwrap();
    // Rays around the teapot, where the dense part is.
    let teapot_box = Aabb {
        min: Vec3::splat(-3.0),
        max: Vec3::splat(3.0),
    };
    let mut reference = Reference::new(&generate::torus_with_triangles(800).unwrap(), 5);
    let brute = Brute::new(&mesh);
    reference.rays = generate::random_rays(&teapot_box, RAYS, 5)
        .into_iter()
        .map(|r| (r, f32::INFINITY))
        .collect();
    reference.first = reference
        .rays
        .iter()
        .map(|(r, t)| brute.ray_first(r, *t))
        .collect();
    reference.all = reference.rays[..RAYS / 10]
        .iter()
        .map(|(r, t)| {
            let mut out = Vec::new();
            brute.ray_all(r, *t, &mut out);
            out
        })
        .collect();
    reference.points.clear();
    for (v, out) in &mut reference.volumes {
        brute.overlapping(v, out);
    }
    reference.check_all_kinds(&mesh);
}

fn check_pairs<V: BoundingVolume>(a: &TriMesh, b: &TriMesh, poses: &[Pose]) {
    let (ba, bb) = (Brute::new(a), Brute::new(b));
    let ta = Bvh::<V>::build(a, BuildOptions::default()).unwrap();
    let tb = Bvh::<V>::build(b, BuildOptions::default()).unwrap();
    let (mut got, mut expected) = (Vec::new(), Vec::new());
    let mut touching = 0;
    for pose in poses {
        ta.overlapping_pairs(&tb, pose, &mut got);
        ba.overlapping_pairs(&bb, pose, &mut expected);
        assert_eq!(got, expected, "{}: pairs at {pose:?}", V::NAME);
        touching += !got.is_empty() as u32;
        assert_eq!(
            ta.closest(&tb, pose),
            ba.closest(&bb, pose),
            "{}: closest at {pose:?}",
            V::NAME
        );
    }
    assert!(touching > 0 && touching < poses.len() as u32);
}

#[test]
fn mesh_pairs_and_closest_distance_equal_brute_force() {
    let a = generate::torus(1.0, 0.4, 16, 10).unwrap();
    let b = generate::uv_sphere(Vec3::ZERO, 0.5, 8, 12).unwrap();
    let mut rng = SplitMix64::new(9);
    let poses: Vec<Pose> = (0..8)
        .map(|_| {
            let t =
                Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 3.0 - Vec3::splat(1.5);
            Pose::new(t, rng.next_rotation()).unwrap()
        })
        .collect();
    check_pairs::<Aabb>(&a, &b, &poses);
    check_pairs::<Sphere>(&a, &b, &poses);
    check_pairs::<Obb>(&a, &b, &poses);
    check_pairs::<Capsule>(&a, &b, &poses);
    check_pairs::<Kdop<14>>(&a, &b, &poses);
    check_pairs::<Kdop<26>>(&a, &b, &poses);
}

#[test]
fn refit_after_moving_vertices_equals_a_rebuild() {
    let mut mesh = generate::torus_with_triangles(2000).unwrap();
    let mut bvh = Bvh::<Kdop<14>>::build(&mesh, BuildOptions::default()).unwrap();
    let twisted: Vec<Vec3> = mesh
        .vertices()
        .iter()
        .map(|v| glam::Quat::from_rotation_z(v.z * 2.0) * *v * (1.0 + 0.3 * v.x))
        .collect();
    mesh.set_vertices(&twisted).unwrap();
    bvh.refit(&mesh).unwrap();
    let brute = Brute::new(&mesh);
    let mut hits = 0;
    for ray in generate::random_rays(&grown(&mesh), 20_000, 12) {
        let b = brute.ray_first(&ray, f32::INFINITY);
        assert_eq!(bvh.ray_first(&ray, f32::INFINITY), b);
        hits += b.is_some() as u32;
    }
    assert!(hits > 1000);
}
