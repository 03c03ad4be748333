//! Named hard cases of the ray, membership and overlap queries.

use glam::Vec3;
use impact_accel::{generate, Brute, BuildOptions, Bvh, Degenerate, MeshHit, MeshQuery, TriMesh};
use impact_narrow::{Aabb, Kdop26, Obb, Pose, Ray, Sphere, Volume};
use impact_rng::SplitMix64;

/// The surface of the cube `[0, n]³`, each face cut into unit squares and each square into
/// two triangles, outward winding: integer corners make rays through edges and vertices
/// exact.
fn grid_cube(n: u32) -> TriMesh {
    let mut vertices = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut id = |p: [u32; 3], vertices: &mut Vec<Vec3>| {
        *index.entry(p).or_insert_with(|| {
            vertices.push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            vertices.len() as u32 - 1
        })
    };
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for side in [0, n] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let corner = |di: u32, dj: u32| {
                        let mut p = [0; 3];
                        p[axis] = side;
                        p[u] = i + di;
                        p[v] = j + dj;
                        p
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
                        .map(|p| id(p, &mut vertices));
                    // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
                    if side == n {
                        triangles.push([q[0], q[1], q[2]]);
                        triangles.push([q[0], q[2], q[3]]);
                    } else {
                        triangles.push([q[0], q[2], q[1]]);
                        triangles.push([q[0], q[3], q[2]]);
                    }
                }
            }
        }
    }
    TriMesh::new(vertices, triangles, Degenerate::Reject).unwrap()
}

/// Whether the line `o + t·d` passes through the open cube `(0, n)³`, exactly (in f64,
/// where these small dyadic inputs are exact).
fn crosses_interior(o: Vec3, d: Vec3, n: f32) -> bool {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        let (o, d) = (o[k] as f64, d[k] as f64);
        if d == 0.0 {
            if !(o > 0.0 && o < n as f64) {
                return false;
            }
        } else {
            let (a, b) = ((0.0 - o) / d, (n as f64 - o) / d);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    lo < hi && hi > 0.0
}

fn all_hits(q: &dyn MeshQuery, ray: &Ray) -> Vec<MeshHit> {
    let mut out = Vec::new();
    q.ray_all(ray, f32::INFINITY, &mut out);
    out
}

const DIRS: [Vec3; 6] = [
    Vec3::new(0.0, 0.0, 1.0),
    Vec3::new(1.0, 0.0, 0.0),
    Vec3::new(0.0, -1.0, 0.0),
    Vec3::new(1.0, 1.0, 1.0),
    Vec3::new(1.0, 2.0, 4.0),
    Vec3::new(-2.0, 1.0, 0.5),
];

#[test]
fn shared_edge_and_vertex_rays_hit_once_woop_benthin_wald_2013() {
    let n = 4;
    let cube = grid_cube(n);
    assert!(cube.is_watertight());
    let bvh = Bvh::<Aabb>::build(&cube, BuildOptions::default()).unwrap();
    let brute = Brute::new(&cube);
    let mut crossing_rays = 0;
    for d in DIRS {
        // Origins on a half-integer lattice one step back along the ray, so the rays pass
        // exactly through vertices (integer points) and edges (one half-integer coordinate).
        for i in -2..=(2 * n as i32 + 2) {
            for j in -2..=(2 * n as i32 + 2) {
                for k in [-1, 2 * n as i32 + 1] {
                    let target = Vec3::new(i as f32 * 0.5, j as f32 * 0.5, k as f32 * 0.5);
                    let o = target - d * 8.0;
                    let ray = Ray::new(o, d);
                    let hits = all_hits(&brute, &ray);
                    assert_eq!(hits, all_hits(&bvh, &ray));
                    let inside = crosses_interior(o, d, n as f32);
                    let on_face_plane =
                        (0..3).any(|a| d[a] == 0.0 && (o[a] == 0.0 || o[a] == n as f32));
                    if inside && !on_face_plane {
                        crossing_rays += 1;
                        assert_eq!(
                            hits.len(),
                            2,
                            "ray {ray:?} through the cube must enter once and leave once: {hits:?}"
                        );
                        assert!(bvh.ray_first(&ray, f32::INFINITY).is_some());
                    } else if !on_face_plane {
                        assert!(hits.len() & 1 == 0, "ray {ray:?} outside the cube touches an even number of times: {hits:?}");
                    }
                }
            }
        }
    }
    assert!(crossing_rays > 100);
}

#[test]
fn vertex_rays_through_fans_hit_once_on_a_sphere() {
    // Rays from the centre of a UV sphere to each of its vertices along an axis-exact
    // direction: the poles are fans of 32 triangles.
    let sphere = generate::uv_sphere(Vec3::ZERO, 2.0, 8, 32).unwrap();
    let bvh = Bvh::<Aabb>::build(&sphere, BuildOptions::default()).unwrap();
    for d in [Vec3::Z, -Vec3::Z] {
        let ray = Ray::new(Vec3::ZERO, d);
        let hits = all_hits(&bvh, &ray);
        assert_eq!(hits.len(), 1, "{hits:?}");
        assert_eq!(hits, all_hits(&Brute::new(&sphere), &ray));
    }
}

#[test]
fn grazing_ray_on_a_silhouette_edge_hits_an_even_number() {
    let cube = grid_cube(2);
    let bvh = Bvh::<Aabb>::build(&cube, BuildOptions::default()).unwrap();
    // Touches the cube only along the edge x = 0, z = 0.
    for y in [0.5f32, 1.0, 1.5] {
        let ray = Ray::new(Vec3::new(-1.0, y, 1.0), Vec3::new(1.0, 0.0, -1.0));
        let hits = all_hits(&bvh, &ray);
        assert!(hits.len() & 1 == 0, "{hits:?}");
        assert_eq!(hits, all_hits(&Brute::new(&cube), &ray));
    }
}

#[test]
fn ray_inside_a_triangle_plane_misses_it() {
    let tri = TriMesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        vec![[0, 1, 2]],
        Degenerate::Reject,
    )
    .unwrap();
    let bvh = Bvh::<Aabb>::build(&tri, BuildOptions::default()).unwrap();
    for ray in [
        Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X),
        Ray::new(Vec3::new(0.25, 0.25, 0.0), Vec3::new(1.0, 1.0, 0.0)),
    ] {
        assert_eq!(bvh.ray_first(&ray, f32::INFINITY), None);
        assert_eq!(Brute::new(&tri).ray_first(&ray, f32::INFINITY), None);
    }
    // Just off the plane it hits.
    let hit = bvh
        .ray_first(
            &Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z),
            f32::INFINITY,
        )
        .unwrap();
    assert_eq!((hit.t, hit.triangle), (1.0, 0));
    assert!((hit.barycentric - Vec3::new(0.5, 0.25, 0.25)).length() < 1e-6);
    assert_eq!(hit.normal, Vec3::Z);
}

#[test]
fn one_triangle_mesh_matches_brute_force() {
    let tri = TriMesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        vec![[0, 1, 2]],
        Degenerate::Reject,
    )
    .unwrap();
    let bvh = Bvh::<Obb>::build(&tri, BuildOptions::default()).unwrap();
    let brute = Brute::new(&tri);
    let bounds = Aabb {
        min: Vec3::splat(-1.0),
        max: Vec3::splat(2.0),
    };
    let mut hits = 0;
    for ray in generate::random_rays(&bounds, 20_000, 1) {
        let b = brute.ray_first(&ray, f32::INFINITY);
        assert_eq!(bvh.ray_first(&ray, f32::INFINITY), b);
        hits += b.is_some() as u32;
    }
    assert!(hits > 100);
}

#[test]
fn zero_area_triangles_are_reported_and_never_hit() {
    let v = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.5, 0.0, 0.0),
    ];
    let t = vec![[0, 1, 2], [0, 3, 4], [1, 1, 2]];
    assert_eq!(
        TriMesh::new(v.clone(), t.clone(), Degenerate::Reject),
        Err(impact_accel::MeshError::DegenerateTriangles {
            triangles: vec![1, 2]
        })
    );
    let kept = TriMesh::new(v.clone(), t.clone(), Degenerate::Keep).unwrap();
    assert_eq!(kept.degenerate(), &[1, 2]);
    let dropped = TriMesh::new(v, t, Degenerate::Drop).unwrap();
    assert_eq!(
        (dropped.triangles().len(), dropped.degenerate()),
        (1, &[1u32, 2][..])
    );
    let bvh = Bvh::<Aabb>::build(&kept, BuildOptions::default()).unwrap();
    // A ray straight down through the collinear triangle's segment hits only triangle 0.
    let mut hits = Vec::new();
    bvh.ray_all(
        &Ray::new(Vec3::new(0.3, 0.0, 1.0), -Vec3::Z),
        f32::INFINITY,
        &mut hits,
    );
    assert!(hits.iter().all(|h| h.triangle == 0), "{hits:?}");
    // Overlap treats it as the segment it is: a box around (1.5, 0, 0) meets only it.
    let b = Aabb {
        min: Vec3::new(1.4, -0.1, -0.1),
        max: Vec3::new(1.6, 0.1, 0.1),
    };
    let mut out = Vec::new();
    bvh.overlapping(&Volume::Aabb(b), &mut out);
    assert_eq!(out, vec![1]);
}

#[test]
fn membership_on_faces_edges_and_vertices_counts_inside() {
    let cube = grid_cube(3);
    let torus = generate::torus(1.0, 0.4, 24, 12).unwrap();
    for mesh in [&cube, &torus] {
        let bvh = Bvh::<Aabb>::build(mesh, BuildOptions::default()).unwrap();
        let brute = Brute::new(mesh);
        for i in 0..mesh.triangles().len() {
            let [a, b, c] = mesh.corners(i);
            for p in [a, (a + b) * 0.5, (b + c) * 0.5, (a + b + c) / 3.0] {
                assert!(bvh.contains_point(p), "{p} on triangle {i}");
                assert!(brute.contains_point(p));
            }
        }
    }
    let bvh = Bvh::<Aabb>::build(&cube, BuildOptions::default()).unwrap();
    // Lattice points strictly inside are in, just outside are out: the rays from them
    // run along grid lines and through edges and vertices.
    for x in -1..=4 {
        for y in -1..=4 {
            for z in -1..=4 {
                let p = Vec3::new(x as f32, y as f32, z as f32) + Vec3::splat(0.0);
                let inside = (0..=3).contains(&x) && (0..=3).contains(&y) && (0..=3).contains(&z);
                assert_eq!(bvh.contains_point(p), inside, "{p}");
                assert_eq!(Brute::new(&cube).contains_point(p), inside, "{p}");
            }
        }
    }
}

/// First hits and membership on a torus scaled by `scale`, against brute force.
fn scaled_torus_matches(scale: f32) {
    let torus = generate::torus(1.0, 0.4, 40, 20)
        .unwrap()
        .transformed(scale, &Pose::IDENTITY)
        .unwrap();
    let bvh = Bvh::<Kdop26>::build(&torus, BuildOptions::default()).unwrap();
    let aabb = Bvh::<Aabb>::build(&torus, BuildOptions::default()).unwrap();
    let brute = Brute::new(&torus);
    let bounds = torus.aabb();
    let grown = Aabb {
        min: bounds.min * 1.5,
        max: bounds.max * 1.5,
    };
    let mut hits = 0;
    for ray in generate::random_rays(&grown, 5000, 7) {
        let b = brute.ray_first(&ray, f32::INFINITY);
        assert_eq!(bvh.ray_first(&ray, f32::INFINITY), b);
        assert_eq!(aabb.ray_first(&ray, f32::INFINITY), b);
        hits += b.is_some() as u32;
    }
    assert!(hits > 1000);
    let mut rng = SplitMix64::new(3);
    let mut inside = 0;
    for _ in 0..500 {
        let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let p = grown.min + u * (grown.max - grown.min);
        let b = brute.contains_point(p);
        assert_eq!(aabb.contains_point(p), b);
        inside += b as u32;
    }
    assert!(inside > 10);
}

#[test]
fn torus_scaled_by_1e_minus_3_matches_brute_force() {
    scaled_torus_matches(1e-3);
}

#[test]
fn torus_scaled_by_1e4_matches_brute_force() {
    scaled_torus_matches(1e4);
}

#[test]
fn million_triangle_terrain_matches_brute_force() {
    let terrain = generate::terrain(1000, 500, 100.0, 10.0, 5).unwrap();
    assert_eq!(terrain.triangles().len(), 1_000_000);
    let bvh = Bvh::<Aabb>::build(&terrain, BuildOptions::default()).unwrap();
    let brute = Brute::new(&terrain);
    let mut rng = SplitMix64::new(11);
    let mut hits = 0;
    for _ in 0..100 {
        let o = Vec3::new(rng.next_f32() * 100.0, rng.next_f32() * 50.0, 20.0);
        let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, -1.0);
        let ray = Ray::new(o, d);
        let b = brute.ray_first(&ray, f32::INFINITY);
        assert_eq!(bvh.ray_first(&ray, f32::INFINITY), b);
        hits += b.is_some() as u32;
    }
    assert!(hits > 50);
    let mut out = Vec::new();
    let ball = Volume::Sphere(Sphere::new(Vec3::new(50.0, 25.0, 0.0), 2.0).unwrap());
    bvh.overlapping(&ball, &mut out);
    let mut expected = Vec::new();
    brute.overlapping(&ball, &mut expected);
    assert_eq!(out, expected);
}
