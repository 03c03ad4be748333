//! Named hard cases of mesh, heightfield and compound contacts, each the known failure
//! of an engine or a case every tessellated surface meets. Floors are y up.

use glam::{Quat, Vec3};
use impact_accel::contact::{contacts, Collider, ContactOptions, MeshShape, PartContact};
use impact_accel::{Compound, Degenerate, HeightField, TriMesh};
use impact_narrow::contact::Shape;
use impact_narrow::{Capsule, Pose, Sphere};

/// cos 1°.
const COS_1_DEG: f32 = 0.999_847_7;

/// A flat floor at y = 0 over `[0, size]²` of `cell` squares, split along one diagonal
/// or the other.
fn floor(size: f32, cell: f32, other_diagonal: bool) -> MeshShape {
    let n = (size / cell).round() as u32;
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            v.push(Vec3::new(i as f32 * cell, 0.0, j as f32 * cell));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (p00, p01, p10, p11) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            if other_diagonal {
                t.push([p00, p11, p01]);
                t.push([p00, p10, p11]);
            } else {
                t.push([p00, p10, p01]);
                t.push([p10, p11, p01]);
            }
        }
    }
    MeshShape::new(TriMesh::new(v, t, Degenerate::Keep).unwrap()).unwrap()
}

fn run(shape: &Shape, pose: &Pose, other: Collider, options: &ContactOptions) -> Vec<PartContact> {
    let mut out = Vec::new();
    contacts(
        Collider::Shape(shape),
        pose,
        other,
        &Pose::IDENTITY,
        options,
        &mut out,
    );
    out
}

/// Every normal (shape → floor) within 1° of straight down, every point finite.
fn all_down(out: &[PartContact]) -> bool {
    out.iter().all(|c| {
        c.manifold.normal.dot(-Vec3::Y) >= COS_1_DEG
            && c.manifold
                .points
                .iter()
                .all(|p| p.point.is_finite() && p.distance.is_finite())
    })
}

fn deepest(out: &[PartContact]) -> f32 {
    out.iter()
        .filter_map(|c| c.manifold.deepest())
        .fold(f32::INFINITY, f32::min)
}

/// A box resting 1 cm deep on a floor of 0.5 m triangles, slid across the triangle
/// edges at many offsets and headings, both diagonal orientations: only up normals,
/// and the depth is the resting depth. Without the correction the same poses do catch
/// on edges (the test could fail).
#[test]
fn box_sliding_over_half_metre_triangles_keeps_up_normals() {
    let cube = Shape::cuboid(Vec3::new(0.4, 0.25, 0.3)).unwrap();
    let on = ContactOptions::default();
    let off = ContactOptions {
        internal_edges: false,
        ..on
    };
    let mut ghosts_without = 0;
    for other_diagonal in [false, true] {
        let mesh = floor(20.0, 0.5, other_diagonal);
        for step in 0..400 {
            let s = step as f32 / 400.0;
            let heading = Quat::from_rotation_y(s * 7.0);
            let centre = Vec3::new(5.0 + 3.1 * s, 0.24, 5.0 + 1.7 * s);
            let pose = Pose::new(centre, heading).unwrap();
            let out = run(&cube, &pose, Collider::Mesh(&mesh), &on);
            assert!(!out.is_empty(), "step {step}");
            assert!(all_down(&out), "step {step} diag {other_diagonal}: {out:?}");
            assert!((deepest(&out) + 0.01).abs() < 1e-4, "step {step}");
            // Tilted a little: the lower edge digs in, still only face normals.
            let tilted = Pose::new(centre, heading * Quat::from_rotation_x(0.01)).unwrap();
            let out = run(&cube, &tilted, Collider::Mesh(&mesh), &on);
            assert!(
                all_down(&out),
                "tilted step {step} diag {other_diagonal}: {out:?}"
            );
            let raw = run(&cube, &tilted, Collider::Mesh(&mesh), &off);
            ghosts_without += usize::from(!all_down(&raw));
        }
    }
    println!("poses with ghost normals without internal edges: {ghosts_without} of 800");
    assert!(
        ghosts_without > 0,
        "the poses must include ones that catch on edges"
    );
}

/// A sphere sunk 1 cm over every kind of point of a triangulated floor (faces, edges,
/// the diagonal, vertices): up normals and the plane depth, never a tilted edge normal.
#[test]
fn sphere_over_triangle_edges_gets_up_normals() {
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.3).unwrap());
    for other_diagonal in [false, true] {
        let mesh = floor(4.0, 0.5, other_diagonal);
        for i in 0..=20 {
            for j in 0..=20 {
                let p = Vec3::new(1.0 + i as f32 * 0.025, 0.29, 1.0 + j as f32 * 0.025);
                let out = run(
                    &ball,
                    &Pose::from_translation(p),
                    Collider::Mesh(&mesh),
                    &ContactOptions::default(),
                );
                assert!(!out.is_empty() && all_down(&out), "{p}: {out:?}");
                assert!((deepest(&out) + 0.01).abs() < 1e-5, "{p}");
            }
        }
    }
}

/// Bullet's internal-edge utility turns an edge contact's normal into the face normal
/// but keeps its point and depth: a sphere over triangle B near its edge with A then
/// gets a contact from A whose point lies outside A. Here A's contact is recomputed
/// over A alone, which is empty: only B reports, with B's depth.
#[test]
fn no_spurious_corrected_contacts_bullet_adjust_internal_edge() {
    let mesh = floor(2.0, 1.0, false);
    // Cell (0, 0) is split along x + z = 1; its triangle 1 lies on the far side.
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.3).unwrap());
    let centre = Vec3::new(0.6, 0.25, 0.6);
    let out = run(
        &ball,
        &Pose::from_translation(centre),
        Collider::Mesh(&mesh),
        &ContactOptions::default(),
    );
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].part_b, 1);
    assert!((deepest(&out) + 0.05).abs() < 1e-5);
    let raw = run(
        &ball,
        &Pose::from_translation(centre),
        Collider::Mesh(&mesh),
        &ContactOptions {
            internal_edges: false,
            ..Default::default()
        },
    );
    assert_eq!(raw.len(), 2, "the neighbour's edge does touch the ball");
}

/// A floor with T-junctions: 1 m cells on the left meet 0.5 m cells on the right, whose
/// extra vertices lie in the middle of the 1 m triangles' edges (vertex indices are not
/// shared across the seam). Jolt's active edges miss this seam; boxes and spheres slid
/// across it get only up normals.
#[test]
fn t_junction_floor_keeps_up_normals_jolt_active_edges() {
    let mut v = Vec::new();
    let mut t = Vec::new();
    let grid = |x0: f32, n: u32, cell: f32, v: &mut Vec<Vec3>, t: &mut Vec<[u32; 3]>| {
        let base = v.len() as u32;
        let rows = (4.0 / cell) as u32;
        for j in 0..=rows {
            for i in 0..=n {
                v.push(Vec3::new(x0 + i as f32 * cell, 0.0, j as f32 * cell));
            }
        }
        let id = |i: u32, j: u32| base + j * (n + 1) + i;
        for j in 0..rows {
            for i in 0..n {
                t.push([id(i, j), id(i, j + 1), id(i + 1, j)]);
                t.push([id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
            }
        }
    };
    grid(0.0, 2, 1.0, &mut v, &mut t);
    grid(2.0, 4, 0.5, &mut v, &mut t);
    let mesh = MeshShape::new(TriMesh::new(v, t, Degenerate::Keep).unwrap()).unwrap();
    let cube = Shape::cuboid(Vec3::new(0.3, 0.2, 0.3)).unwrap();
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.25).unwrap());
    for step in 0..200 {
        let x = 1.4 + step as f32 * 0.006;
        let heading = Quat::from_rotation_y(step as f32 * 0.05);
        let tilted = heading * Quat::from_rotation_z(0.015);
        let pose = Pose::new(Vec3::new(x, 0.19, 1.3 + step as f32 * 0.004), tilted).unwrap();
        let out = run(
            &cube,
            &pose,
            Collider::Mesh(&mesh),
            &ContactOptions::default(),
        );
        assert!(!out.is_empty() && all_down(&out), "box at x = {x}: {out:?}");
        let ball_pose = Pose::from_translation(Vec3::new(x + 0.3, 0.24, 1.1 + step as f32 * 0.01));
        let out = run(
            &ball,
            &ball_pose,
            Collider::Mesh(&mesh),
            &ContactOptions::default(),
        );
        assert!(
            !out.is_empty() && all_down(&out),
            "ball at x = {x}: {out:?}"
        );
    }
}

/// A capsule lying across the edge between two floor triangles: each triangle gives the
/// two ends of the part of the capsule over it, all with up normals and the same depth;
/// across a convex ridge the normals stay within the ridge's fold.
#[test]
fn capsule_lying_across_a_mesh_edge() {
    let mesh = floor(2.0, 1.0, false);
    let capsule = Shape::Capsule(
        Capsule::new(Vec3::new(-0.4, 0.0, 0.0), Vec3::new(0.4, 0.0, 0.0), 0.1).unwrap(),
    );
    // Across the cell border x = 1.
    let pose = Pose::from_translation(Vec3::new(1.0, 0.095, 0.5));
    let out = run(
        &capsule,
        &pose,
        Collider::Mesh(&mesh),
        &ContactOptions::default(),
    );
    assert!(all_down(&out), "{out:?}");
    let points: usize = out.iter().map(|c| c.manifold.points.len()).sum();
    assert!(points >= 4, "{out:?}");
    for c in &out {
        for p in &c.manifold.points {
            assert!((p.distance + 0.005).abs() < 1e-5);
        }
    }
    // A ridge along z at x = 1 folding down 10° each side.
    let slope = 10f32.to_radians().tan();
    let v = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, slope, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, slope, 1.0),
        Vec3::new(2.0, 0.0, 1.0),
    ];
    let t = vec![[0, 3, 1], [3, 4, 1], [1, 4, 2], [4, 5, 2]];
    let ridge = MeshShape::new(TriMesh::new(v, t, Degenerate::Reject).unwrap()).unwrap();
    let on_ridge = Pose::from_translation(Vec3::new(1.0, slope + 0.095, 0.5));
    let out = run(
        &capsule,
        &on_ridge,
        Collider::Mesh(&ridge),
        &ContactOptions::default(),
    );
    assert!(!out.is_empty());
    let cos_fold = 10f32.to_radians().cos() - 1e-4;
    for c in &out {
        assert!(c.manifold.normal.dot(-Vec3::Y) >= cos_fold, "{c:?}");
    }
}

/// A box turned 45° about y sitting on a heightfield cell's diagonal, and a sphere over
/// the diagonal: up normals, the resting depth.
#[test]
fn box_and_sphere_on_a_heightfield_cell_diagonal() {
    let field = HeightField::new(5, 5, 1.0, vec![0.0; 25]).unwrap();
    let cube = Shape::cuboid(Vec3::new(0.3, 0.2, 0.05)).unwrap();
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.2).unwrap());
    for k in 0..50 {
        let s = k as f32 / 50.0;
        // Along the diagonal of cell (1, 1): from (1, 2) to (2, 1) in (x, z).
        let at = Vec3::new(1.0 + s, 0.0, 2.0 - s);
        let pose = Pose::new(
            at + Vec3::Y * 0.19,
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_4),
        )
        .unwrap();
        let out = run(
            &cube,
            &pose,
            Collider::HeightField(&field),
            &ContactOptions::default(),
        );
        assert!(!out.is_empty() && all_down(&out), "{s}: {out:?}");
        assert!((deepest(&out) + 0.01).abs() < 1e-4);
        let out = run(
            &ball,
            &Pose::from_translation(at + Vec3::Y * 0.19),
            Collider::HeightField(&field),
            &ContactOptions::default(),
        );
        assert!(!out.is_empty() && all_down(&out), "{s}: {out:?}");
        assert!((deepest(&out) + 0.01).abs() < 1e-5);
    }
}

/// An L-shaped compound whose two boxes overlap each other, resting on a floor and on a
/// heightfield, and against another compound: every child reports its own contacts,
/// the overlap changes nothing, and the mass counts each child whole.
#[test]
fn compound_whose_children_overlap_each_other() {
    let long = Shape::cuboid(Vec3::new(0.6, 0.1, 0.1)).unwrap();
    let upright = Shape::cuboid(Vec3::new(0.1, 0.4, 0.1)).unwrap();
    let l = Compound::new(vec![
        (Pose::IDENTITY, long),
        (Pose::from_translation(Vec3::new(-0.5, 0.3, 0.0)), upright),
    ])
    .unwrap();
    let mp = l.mass_properties(1.0).unwrap();
    assert!((mp.mass - (0.048 + 0.032)).abs() < 1e-6);
    let mesh = floor(4.0, 0.5, true);
    let field = HeightField::new(5, 5, 1.0, vec![0.0; 25]).unwrap();
    let pose = Pose::from_translation(Vec3::new(1.8, 0.095, 1.9));
    for other in [Collider::Mesh(&mesh), Collider::HeightField(&field)] {
        let mut out = Vec::new();
        contacts(
            Collider::Compound(&l),
            &pose,
            other,
            &Pose::IDENTITY,
            &ContactOptions::default(),
            &mut out,
        );
        assert!(all_down(&out), "{out:?}");
        let children: Vec<u32> = out.iter().map(|c| c.part_a).collect();
        assert!(
            children.contains(&0) && children.contains(&1),
            "{children:?}"
        );
        assert!(children.windows(2).all(|w| w[0] <= w[1]));
    }
    // Compound on compound: the upright of one through the long box of the other.
    let above = Pose::from_translation(Vec3::new(1.8 + 0.2, 0.095 + 0.19, 1.9));
    let mut out = Vec::new();
    contacts(
        Collider::Compound(&l),
        &pose,
        Collider::Compound(&l),
        &above,
        &ContactOptions::default(),
        &mut out,
    );
    assert!(!out.is_empty());
    for c in &out {
        assert!(c.manifold.normal.is_finite() && c.manifold.deepest().unwrap() < 0.0);
    }
    // Reversed order: the same parts swapped, normals flipped.
    let mut back = Vec::new();
    contacts(
        Collider::Compound(&l),
        &above,
        Collider::Compound(&l),
        &pose,
        &ContactOptions::default(),
        &mut back,
    );
    assert_eq!(out.len(), back.len());
    for c in &out {
        let twin = back
            .iter()
            .find(|b| b.part_a == c.part_b && b.part_b == c.part_a)
            .unwrap();
        assert!((twin.manifold.normal + c.manifold.normal).length() < 1e-5);
    }
}

/// A mesh of one triangle: every edge a border, so a sphere beside an edge or a corner
/// is pushed out sideways along the true closest-point normal.
#[test]
fn one_triangle_mesh() {
    let mesh = MeshShape::new(
        TriMesh::new(
            vec![Vec3::ZERO, Vec3::Z, Vec3::X],
            vec![[0, 1, 2]],
            Degenerate::Reject,
        )
        .unwrap(),
    )
    .unwrap();
    assert_eq!(mesh.edges().border_edges(), 3);
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.2).unwrap());
    let o = ContactOptions::default();
    // Over the face.
    let out = run(
        &ball,
        &Pose::from_translation(Vec3::new(0.2, 0.15, 0.2)),
        Collider::Mesh(&mesh),
        &o,
    );
    assert!(all_down(&out) && (deepest(&out) + 0.05).abs() < 1e-5);
    // Beside the corner at the origin, level with the triangle.
    let out = run(
        &ball,
        &Pose::from_translation(Vec3::new(-0.1, 0.0, -0.1)),
        Collider::Mesh(&mesh),
        &o,
    );
    assert_eq!(out.len(), 1);
    let n = out[0].manifold.normal;
    assert!(
        (n - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-5,
        "{n}"
    );
    // Beside the hypotenuse, above it: a tilted edge normal.
    let out = run(
        &ball,
        &Pose::from_translation(Vec3::new(0.6, 0.1, 0.6)),
        Collider::Mesh(&mesh),
        &o,
    );
    assert_eq!(out.len(), 1);
    let n = out[0].manifold.normal;
    assert!(n.y < -0.3 && n.x < -0.3 && (n.x - n.z).abs() < 1e-5, "{n}");
}

/// A floor with a zero-area triangle (three collinear corners on a cell edge): it never
/// reports, its neighbours cover the surface, nothing is NaN.
#[test]
fn mesh_with_a_degenerate_triangle() {
    let v = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.5, 0.0, 0.5),
    ];
    // Two floor triangles split along the diagonal, and a sliver on that diagonal.
    let t = vec![[0, 3, 1], [3, 2, 1], [3, 4, 1]];
    let mesh = MeshShape::new(TriMesh::new(v, t, Degenerate::Keep).unwrap()).unwrap();
    assert_eq!(mesh.mesh().degenerate(), &[2]);
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.2).unwrap());
    let cube = Shape::cuboid(Vec3::splat(0.1)).unwrap();
    for k in 0..=20 {
        let s = 0.2 + 0.6 * k as f32 / 20.0;
        let p = Vec3::new(s, 0.19, 1.0 - s);
        let out = run(
            &ball,
            &Pose::from_translation(p),
            Collider::Mesh(&mesh),
            &ContactOptions::default(),
        );
        assert!(
            !out.is_empty() && all_down(&out) && out.iter().all(|c| c.part_b != 2),
            "{out:?}"
        );
        let q = Pose::new(p - Vec3::Y * 0.1, Quat::from_rotation_y(0.3)).unwrap();
        let out = run(&cube, &q, Collider::Mesh(&mesh), &ContactOptions::default());
        assert!(
            !out.is_empty() && all_down(&out) && out.iter().all(|c| c.part_b != 2),
            "{out:?}"
        );
    }
}

/// The mesh query judges an edge contact before clipping it (and the heightfield its
/// triangles made on the fly): over seeded poses on a rough terrain, every manifold
/// must be the one the per-triangle contact followed by `internal_edges::corrected`
/// gives, bit for bit, for every shape kind and with a margin.
#[test]
fn judged_mesh_contacts_match_per_triangle_corrected_terrain() {
    use impact_accel::contact::{internal_edges, shape_aabb};
    use impact_narrow::contact::triangle::{shape_triangle, TriangleFeature};
    use impact_narrow::polytope::ConvexPolytope;
    use impact_narrow::Aabb;
    use impact_rng::SplitMix64;
    use std::sync::Arc;

    let mesh =
        MeshShape::new(impact_accel::generate::terrain(8, 8, 8.0, 1.5, 11).unwrap()).unwrap();
    let shapes = [
        Shape::Sphere(Sphere::new(Vec3::ZERO, 0.6).unwrap()),
        Shape::Capsule(
            Capsule::new(Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), 0.3).unwrap(),
        ),
        Shape::cuboid(Vec3::new(0.6, 0.4, 0.3)).unwrap(),
        Shape::Convex(Arc::new(ConvexPolytope::from_aabb(&Aabb {
            min: Vec3::new(-0.5, -0.3, -0.4),
            max: Vec3::new(0.4, 0.5, 0.3),
        }))),
    ];
    let mut rng = SplitMix64::new(5);
    let mut compared = 0;
    for shape in &shapes {
        for margin in [0.0, 0.05] {
            let options = ContactOptions {
                margin,
                internal_edges: true,
            };
            for _ in 0..150 {
                let at = Vec3::new(
                    1.0 + 6.0 * rng.next_f32(),
                    1.0 + 6.0 * rng.next_f32(),
                    1.5 * rng.next_f32() - 0.2,
                );
                let pose = Pose::new(at, rng.next_rotation()).unwrap();
                let got = run(shape, &pose, Collider::Mesh(&mesh), &options);
                let b = shape_aabb(shape, &pose).unwrap();
                let centre = (b.min + b.max) * 0.5;
                let mut want = Vec::new();
                for i in 0..mesh.mesh().triangles().len() {
                    let tri = mesh.mesh().corners(i);
                    if impact_accel::is_degenerate(tri[0], tri[1], tri[2]) {
                        continue;
                    }
                    let Some(c) = shape_triangle(shape, &pose, &tri, margin) else {
                        continue;
                    };
                    let m = if c.feature == TriangleFeature::Face {
                        Some(c.manifold)
                    } else {
                        let n = mesh.edges().of(i);
                        internal_edges::corrected(shape, &pose, centre, &tri, &n, c, margin)
                    };
                    if let Some(m) = m {
                        want.push((i as u32, m));
                    }
                }
                let got: Vec<_> = got.into_iter().map(|c| (c.part_b, c.manifold)).collect();
                assert_eq!(got, want, "{shape:?} at {pose:?}, margin {margin}");
                compared += got.len();
            }
        }
    }
    assert!(compared > 500, "only {compared} manifolds compared");
}
