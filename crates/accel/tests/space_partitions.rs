//! The space partitions (grid, octree, loose octree, kd-tree, BSP tree) equal brute force
//! on every query, mesh kind and hard case, and their builds keep their invariants.

use glam::{DVec3, Vec3};
use impact_accel::closest::triangle_meets_volume;
use impact_accel::{
    build_structure, generate, Brute, BspOptions, BspTree, Degenerate, Grid, GridOptions,
    KdOptions, KdTree, MeshHit, MeshQuery, Octree, OctreeOptions, TriMesh,
};
use impact_narrow::{Aabb, Capsule, Kdop14, Obb, Ray, Sphere, Volume};
use impact_rng::SplitMix64;

const SPACE: [&str; 5] = ["grid", "octree", "loose-octree", "kdtree", "bsp"];
const RAYS: usize = 100_000;

fn structures(mesh: &TriMesh) -> Vec<Box<dyn MeshQuery + '_>> {
    SPACE
        .iter()
        .map(|name| build_structure(name, mesh).unwrap().unwrap())
        .collect()
}

fn point_in(rng: &mut SplitMix64, b: &Aabb) -> Vec3 {
    b.min + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * (b.max - b.min)
}

/// The mesh's box grown by half about its centre.
fn around(mesh: &TriMesh) -> Aabb {
    let b = mesh.aabb();
    let h = b.half_extents() * 1.5 + Vec3::splat(1e-3 * mesh.scale());
    Aabb {
        min: b.center() - h,
        max: b.center() + h,
    }
}

fn all(q: &dyn MeshQuery, ray: &Ray, max_t: f32) -> Vec<MeshHit> {
    let mut out = Vec::new();
    q.ray_all(ray, max_t, &mut out);
    out
}

/// Every query of every space partition against brute force: first and any hits of
/// `rays` (every other one a segment), all hits of a tenth, membership of random points
/// (closed meshes), triangles meeting random volumes of every kind.
fn equals_brute_force(mesh: &TriMesh, rays: &[Ray], seed: u64) {
    let brute = Brute::new(mesh);
    let mut rng = SplitMix64::new(seed);
    let diag = (mesh.aabb().max - mesh.aabb().min).length();
    let rays: Vec<(Ray, f32)> = rays
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let t = if i % 2 == 0 {
                f32::INFINITY
            } else {
                rng.next_f32() * diag
            };
            (*r, t)
        })
        .collect();
    let first: Vec<_> = rays.iter().map(|(r, t)| brute.ray_first(r, *t)).collect();
    let hits = first.iter().filter(|h| h.is_some()).count();
    assert!(hits > rays.len() / 20, "only {hits} hits");
    let some: Vec<_> = rays
        .iter()
        .step_by(10)
        .map(|(r, t)| all(&brute, r, *t))
        .collect();
    let bounds = around(mesh);
    let points: Vec<(Vec3, bool)> = if mesh.is_watertight() {
        (0..10_000)
            .map(|_| {
                let p = point_in(&mut rng, &bounds);
                (p, brute.contains_point(p))
            })
            .collect()
    } else {
        Vec::new()
    };
    let r = 0.05 * diag;
    let volumes: Vec<(Volume, Vec<u32>)> = (0..300)
        .map(|k| {
            let c = point_in(&mut rng, &mesh.aabb());
            let v = match k % 4 {
                0 => Volume::Sphere(Sphere::new(c, r).unwrap()),
                1 => Volume::Aabb(
                    Aabb::from_center_half_extents(c, Vec3::new(r, 0.5 * r, 2.0 * r)).unwrap(),
                ),
                2 => {
                    Volume::Obb(Obb::new(c, Vec3::new(r, 0.3 * r, r), rng.next_rotation()).unwrap())
                }
                _ => Volume::Capsule(
                    Capsule::new(c, c + Vec3::new(r, -r, 0.5 * r), 0.3 * r).unwrap(),
                ),
            };
            let mut out = Vec::new();
            brute.overlapping(&v, &mut out);
            (v, out)
        })
        .collect();
    assert!(volumes.iter().filter(|v| !v.1.is_empty()).count() > 20);
    for q in structures(mesh) {
        let name = q.name();
        for (i, ((ray, t), expected)) in rays.iter().zip(&first).enumerate() {
            assert_eq!(
                q.ray_first(ray, *t),
                *expected,
                "{name}: first hit of ray {i} {ray:?} max_t {t}"
            );
            assert_eq!(
                q.ray_any(ray, *t),
                expected.is_some(),
                "{name}: any hit of ray {i} {ray:?}"
            );
        }
        for ((ray, t), expected) in rays.iter().step_by(10).zip(&some) {
            assert_eq!(
                &all(q.as_ref(), ray, *t),
                expected,
                "{name}: all hits of {ray:?}"
            );
        }
        for &(p, inside) in &points {
            assert_eq!(q.contains_point(p), inside, "{name}: membership of {p}");
        }
        let mut out = Vec::new();
        for (v, expected) in &volumes {
            q.overlapping(v, &mut out);
            assert_eq!(&out, expected, "{name}: triangles meeting {v:?}");
        }
    }
}

fn random_rays(mesh: &TriMesh, seed: u64) -> Vec<Ray> {
    generate::random_rays(&around(mesh), RAYS, seed)
}

#[test]
fn torus_space_partitions_equal_brute_force() {
    let mesh = generate::torus_with_triangles(800).unwrap();
    equals_brute_force(&mesh, &random_rays(&mesh, 1), 1);
}

#[test]
fn sphere_space_partitions_equal_brute_force() {
    let mesh = generate::uv_sphere(Vec3::new(0.5, -0.25, 2.0), 1.5, 14, 30).unwrap();
    equals_brute_force(&mesh, &random_rays(&mesh, 2), 2);
}

#[test]
fn terrain_space_partitions_equal_brute_force() {
    let mesh = generate::terrain(24, 16, 10.0, 2.0, 3).unwrap();
    equals_brute_force(&mesh, &random_rays(&mesh, 3), 3);
}

#[test]
fn soup_space_partitions_equal_brute_force() {
    let mesh = generate::soup(800, 5.0, 0.6, 4).unwrap();
    equals_brute_force(&mesh, &random_rays(&mesh, 4), 4);
}

#[test]
fn teapot_in_stadium_haines_1988_space_partitions_equal_brute_force() {
    let mesh = generate::teapot_in_stadium(800).unwrap();
    let teapot = Aabb {
        min: Vec3::splat(-3.0),
        max: Vec3::splat(3.0),
    };
    let mut rays = generate::random_rays(&teapot, RAYS / 2, 5);
    rays.extend(random_rays(&mesh, 6).into_iter().take(RAYS / 2));
    equals_brute_force(&mesh, &rays, 5);
}

#[test]
fn triangle_spanning_the_whole_scene_in_a_soup() {
    let soup = generate::soup(600, 4.0, 0.4, 8).unwrap();
    let huge = TriMesh::new(
        vec![
            Vec3::new(-5.0, -5.0, -4.0),
            Vec3::new(5.0, -4.0, 5.0),
            Vec3::new(-4.0, 5.0, 4.5),
        ],
        vec![[0, 1, 2]],
        Degenerate::Reject,
    )
    .unwrap();
    let mesh = soup.merged(&huge).unwrap();
    equals_brute_force(
        &mesh,
        &random_rays(&mesh, 7)
            .into_iter()
            .take(30_000)
            .collect::<Vec<_>>(),
        7,
    );
}

/// The surface of the cube `[0, n]³`, unit squares of two triangles each, outward
/// winding: integer corners make rays through edges and vertices exact.
fn grid_cube(n: u32) -> TriMesh {
    let mut vertices = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for side in [0, n] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let q = [(0, 0), (1, 0), (1, 1), (0, 1)].map(|(di, dj)| {
                        let mut p = [0u32; 3];
                        p[axis] = side;
                        p[u] = i + di;
                        p[v] = j + dj;
                        *index.entry(p).or_insert_with(|| {
                            vertices.push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
                            vertices.len() as u32 - 1
                        })
                    });
                    if side == n {
                        triangles.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
                    } else {
                        triangles.extend([[q[0], q[2], q[1]], [q[0], q[3], q[2]]]);
                    }
                }
            }
        }
    }
    TriMesh::new(vertices, triangles, Degenerate::Reject).unwrap()
}

#[test]
fn shared_edge_and_vertex_rays_woop_benthin_wald_2013() {
    let n = 4;
    let cube = grid_cube(n);
    let brute = Brute::new(&cube);
    let dirs = [
        Vec3::Z,
        Vec3::X,
        -Vec3::Y,
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(1.0, 2.0, 4.0),
        Vec3::new(-2.0, 1.0, 0.5),
    ];
    let mut rays = Vec::new();
    for d in dirs {
        // Through vertices (integer points) and edges (one half-integer coordinate).
        for i in -2..=(2 * n as i32 + 2) {
            for j in -2..=(2 * n as i32 + 2) {
                for k in [-1, 2 * n as i32 + 1] {
                    let target = Vec3::new(i as f32, j as f32, k as f32) * 0.5;
                    rays.push(Ray::new(target - d * 8.0, d));
                }
            }
        }
    }
    let mut crossing = 0;
    for q in structures(&cube) {
        for ray in &rays {
            let expected = all(&brute, ray, f32::INFINITY);
            crossing += (expected.len() == 2) as u32;
            assert_eq!(
                all(q.as_ref(), ray, f32::INFINITY),
                expected,
                "{}: {ray:?}",
                q.name()
            );
            assert_eq!(
                q.ray_first(ray, f32::INFINITY),
                brute.ray_first(ray, f32::INFINITY),
                "{}: {ray:?}",
                q.name()
            );
        }
    }
    assert!(crossing > 500);
}

#[test]
fn points_on_faces_edges_and_vertices_count_inside() {
    let cube = grid_cube(3);
    let torus = generate::torus(1.0, 0.4, 24, 12).unwrap();
    for mesh in [&cube, &torus] {
        let brute = Brute::new(mesh);
        for q in structures(mesh) {
            for i in 0..mesh.triangles().len() {
                let [a, b, c] = mesh.corners(i);
                for p in [a, (a + b) * 0.5, (b + c) * 0.5, (a + b + c) / 3.0] {
                    assert!(q.contains_point(p), "{}: {p} on triangle {i}", q.name());
                    assert!(brute.contains_point(p));
                }
            }
        }
    }
    // Lattice points: inside the closed cube (surface included) or out.
    for q in structures(&cube) {
        for x in -1..=4 {
            for y in -1..=4 {
                for z in -1..=4 {
                    let p = Vec3::new(x as f32, y as f32, z as f32);
                    let inside = [x, y, z].iter().all(|c| (0..=3).contains(c));
                    assert_eq!(q.contains_point(p), inside, "{}: {p}", q.name());
                }
            }
        }
    }
}

#[test]
fn triangles_lying_in_a_split_plane() {
    // The cube [0, 4]³ with a square across its middle plane x = 2: the octree's first
    // cut, the kd-tree's and the BSP's planes run through triangles.
    let cube = grid_cube(4);
    let wall = TriMesh::new(
        vec![
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 4.0, 0.0),
            Vec3::new(2.0, 4.0, 4.0),
            Vec3::new(2.0, 0.0, 4.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
        Degenerate::Reject,
    )
    .unwrap();
    let mesh = cube.merged(&wall).unwrap();
    let brute = Brute::new(&mesh);
    let mut rng = SplitMix64::new(21);
    let mut rays = Vec::new();
    for _ in 0..4000 {
        let target = Vec3::new(2.0, 4.0 * rng.next_f32(), 4.0 * rng.next_f32());
        let d = rng.next_rotation() * Vec3::Z;
        rays.push(Ray::new(target - d * 3.0, d));
        // In the plane itself.
        let d = Vec3::new(0.0, d.y, d.z);
        rays.push(Ray::new(target - d * 3.0, d));
    }
    for q in structures(&mesh) {
        for ray in &rays {
            assert_eq!(
                q.ray_first(ray, f32::INFINITY),
                brute.ray_first(ray, f32::INFINITY),
                "{}: {ray:?}",
                q.name()
            );
            assert_eq!(
                all(q.as_ref(), ray, f32::INFINITY),
                all(&brute, ray, f32::INFINITY),
                "{}: {ray:?}",
                q.name()
            );
        }
        let mut out = Vec::new();
        let mut expected = Vec::new();
        for y in 0..8 {
            let c = Vec3::new(2.0, 0.5 * y as f32, 1.0);
            let v =
                Volume::Kdop14(Kdop14::from_points([c, c + Vec3::new(0.0, 0.25, 0.5)]).unwrap());
            q.overlapping(&v, &mut out);
            brute.overlapping(&v, &mut expected);
            assert_eq!(out, expected, "{}: {v:?}", q.name());
        }
    }
}

#[test]
fn zero_area_triangles_never_hit_and_overlap_as_segments() {
    let v = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.5, 0.0, 0.0),
    ];
    let mesh = TriMesh::new(v, vec![[0, 1, 2], [0, 3, 4], [1, 1, 2]], Degenerate::Keep).unwrap();
    let brute = Brute::new(&mesh);
    let bounds = Aabb {
        min: Vec3::splat(-1.0),
        max: Vec3::splat(3.0),
    };
    let rays = generate::random_rays(&bounds, 5000, 3);
    let mut segment = vec![Ray::new(Vec3::new(0.3, 0.0, 1.0), -Vec3::Z)];
    segment.extend(rays);
    for q in structures(&mesh) {
        for ray in &segment {
            let hits = all(q.as_ref(), ray, f32::INFINITY);
            assert!(
                hits.iter().all(|h| h.triangle == 0),
                "{}: {hits:?}",
                q.name()
            );
            assert_eq!(hits, all(&brute, ray, f32::INFINITY));
        }
        let b = Aabb {
            min: Vec3::new(1.4, -0.1, -0.1),
            max: Vec3::new(1.6, 0.1, 0.1),
        };
        let mut out = Vec::new();
        q.overlapping(&Volume::Aabb(b), &mut out);
        assert_eq!(out, vec![1], "{}", q.name());
    }
}

/// Every triangle is listed by every region whose box it meets.
fn reachable(mesh: &TriMesh, regions: &[(Aabb, &[u32])], what: &str) {
    let mut listed = 0;
    for (b, ids) in regions {
        for i in 0..mesh.triangles().len() {
            if triangle_meets_volume(mesh.corners(i), &Volume::Aabb(*b)) {
                assert!(
                    ids.contains(&(i as u32)),
                    "{what}: triangle {i} meets {b:?} but is not listed"
                );
                listed += 1;
            }
        }
    }
    assert!(listed >= mesh.triangles().len(), "{what}: {listed}");
}

#[test]
fn every_triangle_is_listed_in_every_region_it_meets() {
    let mesh = generate::torus(1.0, 0.4, 24, 12).unwrap();
    let mut meshes = vec![mesh, grid_cube(3)];
    meshes.push(generate::soup(300, 2.0, 0.5, 2).unwrap());
    for mesh in &meshes {
        let grid = Grid::build(mesh, GridOptions::default()).unwrap();
        let [rx, ry, rz] = grid.resolution();
        assert!(rx * ry * rz > 8);
        let cells: Vec<_> = (0..rz)
            .flat_map(|z| (0..ry).flat_map(move |y| (0..rx).map(move |x| [x, y, z])))
            .map(|c| (grid.cell_box(c), grid.cell_triangles(c)))
            .collect();
        reachable(mesh, &cells, "grid");
        let octree = Octree::build(mesh, OctreeOptions::plain()).unwrap();
        let leaves: Vec<_> = octree
            .regions()
            .into_iter()
            .filter(|r| r.2)
            .map(|(b, ids, _)| (b, ids))
            .collect();
        assert!(leaves.len() > 8);
        reachable(mesh, &leaves, "octree");
        let kd = KdTree::build(mesh, KdOptions::default()).unwrap();
        assert!(kd.leaves().len() > 4);
        reachable(mesh, &kd.leaves(), "kd-tree");
        // The loose tree stores each triangle once, inside its node's loose box.
        let loose = Octree::build(mesh, OctreeOptions::loose()).unwrap();
        let mut seen = vec![0; mesh.triangles().len()];
        for (b, ids, _) in loose.regions() {
            for &i in ids {
                seen[i as usize] += 1;
                let [p, q, r] = mesh.corners(i as usize);
                assert!(b.contains(p) && b.contains(q) && b.contains(r));
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
    }
}

#[test]
fn bsp_fragments_cover_their_triangle_exactly() {
    let mut cut = 0;
    for mesh in [
        generate::torus(1.0, 0.4, 24, 12).unwrap(),
        grid_cube(3),
        generate::soup(200, 2.0, 0.6, 5).unwrap(),
    ] {
        let (tree, fragments) =
            BspTree::build_with_fragments(&mesh, BspOptions::default()).unwrap();
        // At least one node per plane (the cube has six).
        assert!(tree.node_count() >= 6);
        let mut area = vec![0.0f64; mesh.triangles().len()];
        for f in &fragments {
            let [a, b, c] = mesh.corners(f.triangle as usize).map(|v| v.as_dvec3());
            let n = (b - a).cross(c - a);
            let scale = (b - a).length().max((c - a).length());
            for &p in &f.corners {
                // In the triangle's plane and inside its edges.
                assert!((p - a).dot(n.normalize()).abs() <= 1e-9 * scale);
                for (u, v) in [(a, b), (b, c), (c, a)] {
                    assert!((v - u).cross(p - u).dot(n) >= -1e-9 * n.length() * scale);
                }
            }
            let poly = &f.corners;
            let mut twice = DVec3::ZERO;
            for i in 1..poly.len().saturating_sub(1) {
                twice += (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]);
            }
            area[f.triangle as usize] += 0.5 * twice.dot(n.normalize());
            cut += (f.corners.len() != 3 || f.corners[..] != [a, b, c]) as u32;
        }
        for (i, covered) in area.iter().enumerate() {
            let [a, b, c] = mesh.corners(i).map(|v| v.as_dvec3());
            let exact = 0.5 * (b - a).cross(c - a).length();
            assert!(
                (covered - exact).abs() <= 1e-9 * exact,
                "triangle {i}: {covered} of {exact}"
            );
        }
    }
    assert!(cut > 0, "no triangle was cut");
}

#[test]
fn bsp_membership_is_a_descent_on_closed_meshes_only() {
    let torus = generate::torus(1.0, 0.4, 24, 12).unwrap();
    assert!(BspTree::build(&torus, BspOptions::default())
        .unwrap()
        .is_solid());
    let terrain = generate::terrain(8, 8, 4.0, 1.0, 1).unwrap();
    assert!(!BspTree::build(&terrain, BspOptions::default())
        .unwrap()
        .is_solid());
    // Planar faces back to back (two cubes sharing a face) are not solid either.
    let pair = grid_cube(1)
        .merged(
            &grid_cube(1)
                .transformed(1.0, &impact_narrow::Pose::from_translation(Vec3::X))
                .unwrap(),
        )
        .unwrap();
    let tree = BspTree::build(&pair, BspOptions::default()).unwrap();
    let brute = Brute::new(&pair);
    let mut rng = SplitMix64::new(4);
    let b = around(&pair);
    for _ in 0..2000 {
        let p = point_in(&mut rng, &b);
        assert_eq!(tree.contains_point(p), brute.contains_point(p), "{p}");
    }
}

#[test]
fn invalid_options_are_errors() {
    let mesh = generate::torus(1.0, 0.4, 8, 4).unwrap();
    let bad_grid = GridOptions {
        cells_per_triangle: f32::NAN,
        ..GridOptions::default()
    };
    assert!(Grid::build(&mesh, bad_grid).is_err());
    let bad_octree = OctreeOptions {
        looseness: Some(0.5),
        ..OctreeOptions::loose()
    };
    assert!(Octree::build(&mesh, bad_octree).is_err());
    let bad_kd = KdOptions {
        bins: 1,
        ..KdOptions::default()
    };
    assert!(KdTree::build(&mesh, bad_kd).is_err());
    let bad_bsp = BspOptions {
        leaf_size: 0,
        ..BspOptions::default()
    };
    assert!(BspTree::build(&mesh, bad_bsp).is_err());
}
