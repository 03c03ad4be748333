//! Meshes, heightfields and compounds in a world: bodies rolling, sliding and resting on
//! them without catching on internal edges, typed errors for bad descriptions, queries
//! against them, and scenes and snapshots that carry them.

use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::{Pose, Ray};
use impact_sim::scene::{
    BodyDesc, BodyError, BodyKind, ChildDesc, HeightSource, MeshSource, Scene, SceneError,
    ShapeDesc,
};
use impact_sim::{BodyId, QueryFilter, World, WorldError};

/// A flat 20 × 20 m floor of 0.5 m cells (two triangles each), its top at y = 0,
/// centred on the origin.
const MESH_FLOOR: &str = "Body(shape: TriMesh(mesh: Terrain(cells: (40, 40), size: 20.0, height: 0.0, seed: 1)), position: (-10.0, 0.0, 10.0), kind: Static)";
const FIELD_FLOOR: &str = "Body(shape: HeightField(cell_size: 0.5, heights: Noise(rows: 41, columns: 41, amplitude: 0.0, seed: 1)), position: (-10.0, 0.0, -10.0), kind: Static)";

const DT: f32 = 0.016666668;

fn world(floor: &str, bodies: &str) -> World {
    let text = format!(
        "Scene(dt: {DT}, substeps: 4, steps: 1, broad_phase: DynamicBvh,
            effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
            bodies: [{floor}, {bodies}])"
    );
    let scene = Scene::from_ron_str(&text, "inline").unwrap_or_else(|e| panic!("{e}"));
    World::from_scene(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn body1(world: &World) -> BodyId {
    world.handle(1).unwrap()
}

/// A ball rolling at 2 m/s, its spin matching, diagonally across the cells: it keeps
/// its line and its height, crossing several hundred triangle edges.
fn rolls_straight(floor: &str) {
    let (r, v) = (0.25f32, Vec3::new(2.0, 0.0, 0.7));
    let w = Vec3::new(v.z, 0.0, -v.x) / r;
    let mut world = world(
        floor,
        &format!(
            "Body(shape: Sphere(radius: {r}), position: (-7.0, {r}, -2.0), velocity: ({}, 0.0, {}), angular_velocity: ({}, 0.0, {}))",
            v.x, v.z, w.x, w.z
        ),
    );
    let ball = body1(&world);
    let start = world.body(ball).unwrap().pose().translation;
    let dir = v.normalize();
    let mut worst_vy = 0.0f32;
    let mut y = start.y;
    for step in 0..180 {
        world.step().unwrap();
        let b = world.body(ball).unwrap();
        let p = b.pose().translation;
        // The vertical speed the ball moves at (the first step settles it from its
        // exact touch into its resting overlap over a few steps).
        if step > 4 {
            worst_vy = worst_vy.max((p.y - y).abs() / DT);
        }
        y = p.y;
        let off = (p - start) - dir * (p - start).dot(dir);
        assert!(off.length() < 0.01, "left its line by {off} at {p}");
        assert!((p.y - r).abs() < 0.005, "height {} at {p}", p.y);
    }
    let b = world.body(ball).unwrap();
    assert!(worst_vy < 1e-3, "vertical speed up to {worst_vy} m/s");
    let travelled = (b.pose().translation - start).dot(dir);
    assert!(travelled > 5.0, "rolled {travelled} m");
    let speed = Vec3::new(b.velocity().x, 0.0, b.velocity().z).length();
    assert!(
        (speed - v.length()).abs() < 0.03 * v.length(),
        "speed {speed}"
    );
}

#[test]
fn sphere_rolls_straight_across_a_tessellated_flat_mesh() {
    rolls_straight(MESH_FLOOR);
}

#[test]
fn sphere_rolls_straight_across_a_flat_heightfield() {
    rolls_straight(FIELD_FLOOR);
}

#[test]
fn box_slides_across_a_mesh_and_comes_to_rest_without_hops() {
    let h = 0.25f32;
    let mut world = world(
        MESH_FLOOR,
        &format!("Body(shape: Box(half_extents: ({h}, {h}, {h})), position: (-3.0, {h}, 0.3), velocity: (2.0, 0.0, 0.5))"),
    );
    let cube = body1(&world);
    let mut top = 0.0f32;
    let mut y = h;
    for step in 0..120 {
        world.step().unwrap();
        let b = world.body(cube).unwrap();
        let p = b.pose().translation;
        top = top.max(p.y);
        let vy = (p.y - y) / DT;
        y = p.y;
        assert!(step < 5 || vy.abs() < 1e-3, "hop: {vy} m/s at step {step}");
        for (_, _, m) in world.contacts() {
            assert!(
                m.normal.angle_between(-Vec3::Y) < 1f32.to_radians()
                    || m.normal.angle_between(Vec3::Y) < 1f32.to_radians(),
                "normal {}",
                m.normal
            );
        }
    }
    let b = world.body(cube).unwrap();
    assert!(top < h + 2e-3, "rose to {top}");
    assert!(
        b.velocity().length() < 1e-2,
        "still sliding at {}",
        b.velocity()
    );
    assert!(b.pose().rotation.angle_between(Quat::IDENTITY) < 1f32.to_radians());
    assert!(
        b.pose().translation.x > -2.8,
        "it slid: {}",
        b.pose().translation
    );
}

/// Two flat boxes joined at a right angle, both lying on the floor.
fn l_shape() -> ShapeDesc {
    let plank = |h: Vec3, p: Vec3| ChildDesc {
        shape: ShapeDesc::Box { half_extents: h },
        position: p,
        rotation: Quat::IDENTITY,
    };
    ShapeDesc::Compound {
        children: vec![
            plank(Vec3::new(0.6, 0.1, 0.1), Vec3::new(0.5, 0.0, 0.0)),
            plank(Vec3::new(0.1, 0.1, 0.4), Vec3::new(0.0, 0.0, 0.5)),
        ],
    }
}

#[test]
fn compound_l_shape_rests_stably_on_its_two_feet() {
    let mut world = world(
        MESH_FLOOR,
        "Body(shape: Sphere(radius: 0.1), position: (5.0, 0.1, 5.0))",
    );
    let mut desc = BodyDesc::new(l_shape(), Vec3::new(1.0, 0.1, 1.0));
    desc.rotation = Quat::from_rotation_y(0.3);
    let l = world.add_body(&desc).unwrap();
    let start = world.body(l).unwrap().pose();
    // The body's pose is its centre of mass: between the arms, off both.
    assert!(start.translation.distance(Vec3::new(1.0, 0.1, 1.0)) > 0.1);
    for _ in 0..180 {
        world.step().unwrap();
    }
    let b = world.body(l).unwrap();
    assert!(b.velocity().length() < 1e-3, "moving at {}", b.velocity());
    assert!(b.angular_velocity().length() < 1e-2);
    assert!(b.pose().rotation.angle_between(start.rotation) < 0.5f32.to_radians());
    assert!((b.pose().translation.y - start.translation.y).abs() < 3e-3);
    let feet = world
        .contacts()
        .filter(|(a, c, m)| (*a == l || *c == l) && m.points.iter().any(|p| p.distance <= 0.0))
        .count();
    assert_eq!(feet, 2, "one manifold per arm on the floor");
}

#[test]
fn a_compound_on_a_compound_stacks() {
    let mut world = world(
        FIELD_FLOOR,
        "Body(shape: Sphere(radius: 0.1), position: (5.0, 0.1, 5.0))",
    );
    let lower = world
        .add_body(&BodyDesc::new(l_shape(), Vec3::new(0.0, 0.1, 0.0)))
        .unwrap();
    let upper = world
        .add_body(&BodyDesc::new(l_shape(), Vec3::new(0.0, 0.31, 0.0)))
        .unwrap();
    for _ in 0..240 {
        world.step().unwrap();
    }
    let (a, b) = (world.body(lower).unwrap(), world.body(upper).unwrap());
    assert!(b.pose().translation.y - a.pose().translation.y > 0.19);
    assert!(b.velocity().length() < 1e-2 && a.velocity().length() < 1e-2);
}

#[test]
fn meshes_and_heightfields_are_static_only() {
    for floor in [MESH_FLOOR, FIELD_FLOOR] {
        let text = format!(
            "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [{}])",
            floor.replace("kind: Static", "kind: Dynamic")
        );
        let err = Scene::from_ron_str(&text, "inline")
            .unwrap()
            .resolve()
            .unwrap_err();
        assert!(
            matches!(
                err,
                SceneError::Body {
                    error: BodyError::StaticOnly { .. },
                    ..
                }
            ),
            "{err}"
        );
    }
    let mut world = world(MESH_FLOOR, "Body(shape: Sphere(radius: 0.1))");
    let mesh = world.handle(0).unwrap();
    assert!(matches!(
        world.set_kind(mesh, BodyKind::Dynamic),
        Err(WorldError::WrongKind { .. })
    ));
    assert!(matches!(
        world.set_kind(mesh, BodyKind::Kinematic),
        Err(WorldError::WrongKind { .. })
    ));
}

/// A world with no bodies and no effects, for descriptions to be added to.
fn empty_world() -> World {
    let scene = Scene::from_ron_str(
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce)",
        "inline",
    );
    World::from_scene(&scene.unwrap()).unwrap()
}

fn add_at_origin(world: &mut World, shape: ShapeDesc, kind: BodyKind) -> Result<BodyId, BodyError> {
    let mut d = BodyDesc::new(shape, Vec3::ZERO);
    d.kind = kind;
    world.add_body(&d)
}

#[test]
fn bad_complex_descriptions_are_typed_errors() {
    let mut world = empty_world();
    let mut add = |shape: ShapeDesc, kind: BodyKind| add_at_origin(&mut world, shape, kind);
    let nan = ShapeDesc::HeightField {
        cell_size: 0.5,
        heights: HeightSource::Heights {
            rows: 2,
            columns: 2,
            heights: vec![0.0, 0.0, f32::NAN, 0.0],
        },
    };
    assert!(matches!(
        add(nan, BodyKind::Static),
        Err(BodyError::HeightField {
            error: impact_accel::HeightFieldError::NonFiniteHeight { index: 2 }
        })
    ));
    let short = ShapeDesc::HeightField {
        cell_size: 0.5,
        heights: HeightSource::Heights {
            rows: 2,
            columns: 3,
            heights: vec![0.0; 5],
        },
    };
    assert!(matches!(
        add(short, BodyKind::Static),
        Err(BodyError::HeightField { .. })
    ));
    let cell = ShapeDesc::HeightField {
        cell_size: -1.0,
        heights: HeightSource::Noise {
            rows: 4,
            columns: 4,
            amplitude: 1.0,
            seed: 1,
        },
    };
    assert!(matches!(
        add(cell, BodyKind::Static),
        Err(BodyError::NotPositive {
            field: "HeightField cell_size",
            ..
        })
    ));
    let empty = ShapeDesc::Compound { children: vec![] };
    assert!(matches!(
        add(empty, BodyKind::Dynamic),
        Err(BodyError::Compound(
            impact_accel::CompoundError::TooFewChildren(0)
        ))
    ));
    let ball = ChildDesc {
        shape: ShapeDesc::Sphere { radius: 0.5 },
        position: Vec3::ZERO,
        rotation: Quat::IDENTITY,
    };
    let with_plane = ShapeDesc::Compound {
        children: vec![
            ball.clone(),
            ChildDesc {
                shape: ShapeDesc::Plane {
                    normal: Vec3::Y,
                    offset: 0.0,
                },
                ..ball.clone()
            },
        ],
    };
    assert!(matches!(
        add(with_plane, BodyKind::Dynamic),
        Err(BodyError::CompoundChildKind {
            child: 1,
            kind: "Plane"
        })
    ));
    let bad_child = ShapeDesc::Compound {
        children: vec![
            ball.clone(),
            ChildDesc {
                shape: ShapeDesc::Sphere { radius: -1.0 },
                ..ball.clone()
            },
        ],
    };
    let err = add(bad_child, BodyKind::Dynamic).unwrap_err();
    assert!(
        matches!(err, BodyError::CompoundChild { child: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("sphere radius"), "{err}");
    let missing = ShapeDesc::TriMesh {
        mesh: MeshSource::Obj {
            path: "no/such/mesh.obj".into(),
            scale: 1.0,
        },
    };
    let err = add(missing, BodyKind::Static).unwrap_err();
    assert!(matches!(err, BodyError::MeshSource { .. }), "{err}");
    assert!(err.to_string().contains("no/such/mesh.obj"), "{err}");
    let bowl = ShapeDesc::TriMesh {
        mesh: MeshSource::Bowl {
            radius: 1.0,
            depth: 2.0,
            rings: 4,
            segments: 8,
        },
    };
    assert!(matches!(
        add(bowl, BodyKind::Static),
        Err(BodyError::MeshSource { .. })
    ));
}

/// A generator count is user data: an endless terrain, bowl or heightfield is refused
/// with a typed error before anything is allocated (a corrupt snapshot once asked for a
/// terrain of 2³¹ quads and was killed for memory).
#[test]
fn endless_mesh_and_heightfield_generators_are_refused_before_allocation() {
    use impact_sim::scene::{MAX_GENERATED_SAMPLES, MAX_GENERATED_TRIANGLES};
    let mut world = empty_world();
    let mut add = |shape: ShapeDesc| add_at_origin(&mut world, shape, BodyKind::Static);
    let side = (MAX_GENERATED_TRIANGLES as f64 / 2.0).sqrt() as u32;
    let terrain = |n: u32| ShapeDesc::TriMesh {
        mesh: MeshSource::Terrain {
            cells: [n, n + 1],
            size: 10.0,
            height: 1.0,
            seed: 1,
        },
    };
    assert!(matches!(
        add(terrain(side)),
        Err(BodyError::MeshSource { .. })
    ));
    assert!(matches!(
        add(terrain(u32::MAX)),
        Err(BodyError::MeshSource { .. })
    ));
    assert!(add(terrain(8)).is_ok());
    let bowl = ShapeDesc::TriMesh {
        mesh: MeshSource::Bowl {
            radius: 1.0,
            depth: 0.5,
            rings: u32::MAX,
            segments: u32::MAX,
        },
    };
    assert!(matches!(add(bowl), Err(BodyError::MeshSource { .. })));
    let rows = (MAX_GENERATED_SAMPLES as f64).sqrt() as u32;
    let field = ShapeDesc::HeightField {
        cell_size: 0.5,
        heights: HeightSource::Noise {
            rows,
            columns: rows + 1,
            amplitude: 1.0,
            seed: 1,
        },
    };
    assert!(matches!(
        add(field),
        Err(BodyError::HeightField {
            error: impact_accel::HeightFieldError::TooLarge { .. }
        })
    ));
}

#[test]
fn an_obj_path_resolves_against_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("impact-complex-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(
        dir.join("meshes/quad.obj"),
        "v -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 3 2\nf 1 4 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("scene.ron"),
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: BruteForce,
            effects: [Gravity(0.0, -9.81, 0.0), Contact()],
            bodies: [Body(shape: TriMesh(mesh: Obj(path: \"meshes/quad.obj\")), kind: Static),
                     Body(shape: Sphere(radius: 0.5), position: (0.0, 1.0, 0.0))])",
    )
    .unwrap();
    let scene = Scene::load(dir.join("scene.ron")).unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    for _ in 0..120 {
        world.step().unwrap();
    }
    let y = world.body(body1(&world)).unwrap().pose().translation.y;
    assert!((y - 0.5).abs() < 0.01, "rests at {y}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rays_and_overlaps_see_meshes_heightfields_and_compounds() {
    let noise = "Body(shape: HeightField(cell_size: 0.25, heights: Noise(rows: 65, columns: 65, amplitude: 1.0, seed: 3)), position: (20.0, 0.0, 0.0), kind: Static)";
    let mut world = world(MESH_FLOOR, noise);
    let l = world
        .add_body(&BodyDesc::new(l_shape(), Vec3::new(0.0, 3.0, 0.0)))
        .unwrap();
    let (mesh, field) = (world.handle(0).unwrap(), world.handle(1).unwrap());
    let all = QueryFilter::default();
    let down = |x: f32, z: f32| Ray::new(Vec3::new(x, 10.0, z), Vec3::NEG_Y);
    let hit = world.cast_ray(&down(3.3, -4.1), 100.0, &all).unwrap();
    assert_eq!(hit.body, mesh);
    assert!((hit.t - 10.0).abs() < 1e-4 && hit.normal.dot(Vec3::Y) > 0.999);
    // Up from below: the mesh is seen from its back, the normal facing the ray.
    let up = world
        .cast_ray(&Ray::new(Vec3::new(3.3, -1.0, -4.1), Vec3::Y), 100.0, &all)
        .unwrap();
    assert_eq!(up.body, mesh);
    assert!(up.normal.dot(Vec3::NEG_Y) > 0.999);
    // The heightfield: the hit lies on its surface (within a rounding of its heights).
    let field_shape = world.body(field).unwrap();
    assert!(field_shape.is_complex());
    // (28, 8) is a sample: the ray passes through the corner of six triangles.
    for (x, z) in [(21.3, 4.7), (35.9, 15.2), (28.0, 8.0), (30.0, 3.3)] {
        let hit = world.cast_ray(&down(x, z), 100.0, &all).unwrap();
        assert_eq!(hit.body, field);
        let hf = impact_accel::HeightField::generate(65, 65, 0.25, 1.0, 3).unwrap();
        let want = hf.height_at(x - 20.0, z).unwrap();
        assert!(
            (hit.point.y - want).abs() < 1e-4,
            "{} vs {want}",
            hit.point.y
        );
    }
    // A slanted ray across the heightfield finds the same surface as the vertical one.
    let target = world.cast_ray(&down(30.0, 6.0), 100.0, &all).unwrap().point;
    let from = Vec3::new(19.0, 3.0, 1.0);
    let slanted = world
        .cast_ray(&Ray::new(from, target - from), 2.0, &all)
        .unwrap();
    assert!(slanted.t <= 1.0 + 1e-4, "{}", slanted.t);
    // The compound: its arm's top face.
    let hit = world.cast_ray(&down(0.0, 0.5), 100.0, &all).unwrap();
    assert_eq!(hit.body, l);
    assert!((hit.point.y - 3.1).abs() < 1e-4, "{}", hit.point.y);
    assert!(world
        .cast_ray(&down(0.5, 0.5), 100.0, &all)
        .is_some_and(|h| h.body == mesh));

    let ball = |r: f32| Shape::Sphere(impact_narrow::Sphere::new(Vec3::ZERO, r).unwrap());
    let mut out = Vec::new();
    world.overlap_shape(
        &ball(0.3),
        &Pose::from_translation(Vec3::new(1.0, 0.2, 1.0)),
        &all,
        &mut out,
    );
    assert_eq!(out, vec![mesh]);
    world.overlap_shape(
        &ball(0.3),
        &Pose::from_translation(Vec3::new(1.0, 0.4, 1.0)),
        &all,
        &mut out,
    );
    assert!(out.is_empty());
    world.overlap_shape(
        &ball(0.05),
        &Pose::from_translation(Vec3::new(0.9, 3.0, 0.0)),
        &all,
        &mut out,
    );
    assert_eq!(out, vec![l]);
    world.overlap_shape(
        &ball(0.05),
        &Pose::from_translation(Vec3::new(0.5, 3.0, 0.5)),
        &all,
        &mut out,
    );
    assert!(out.is_empty(), "between the arms: {out:?}");
    let h = impact_accel::HeightField::generate(65, 65, 0.25, 1.0, 3)
        .unwrap()
        .height_at(5.0, 5.0)
        .unwrap();
    world.overlap_shape(
        &ball(0.1),
        &Pose::from_translation(Vec3::new(25.0, h + 0.05, 5.0)),
        &all,
        &mut out,
    );
    assert_eq!(out, vec![field]);
    world.overlap_shape(
        &ball(0.1),
        &Pose::from_translation(Vec3::new(25.0, h + 0.2, 5.0)),
        &all,
        &mut out,
    );
    assert!(out.is_empty());
}

/// A world with every new shape: a mesh, a heightfield, compounds dynamic and static.
fn every_shape() -> World {
    let mut world = world(
        MESH_FLOOR,
        "Body(shape: HeightField(cell_size: 0.5, heights: Heights(rows: 3, columns: 3, heights: [0.0, 0.1, 0.0, 0.2, 0.3, 0.1, 0.0, 0.0, 0.1])), position: (12.0, 0.0, 0.0), kind: Static),
         Body(shape: TriMesh(mesh: Bowl(radius: 3.0, depth: 1.0, rings: 6, segments: 12)), position: (-14.0, 0.0, 0.0), kind: Static)",
    );
    world
        .add_body(&BodyDesc::new(l_shape(), Vec3::new(0.0, 0.5, 0.0)))
        .unwrap();
    let mut fixed = BodyDesc::new(l_shape(), Vec3::new(3.0, 0.1, 0.0));
    fixed.kind = BodyKind::Static;
    world.add_body(&fixed).unwrap();
    let mut tilted = BodyDesc::new(l_shape(), Vec3::new(3.0, 1.0, 0.2));
    tilted.rotation = Quat::from_rotation_z(0.4);
    world.add_body(&tilted).unwrap();
    world
        .add_body(&BodyDesc::new(
            ShapeDesc::Sphere { radius: 0.3 },
            Vec3::new(-14.0, 2.0, 0.5),
        ))
        .unwrap();
    world
        .add_body(&BodyDesc::new(
            ShapeDesc::Box {
                half_extents: Vec3::splat(0.2),
            },
            Vec3::new(12.4, 1.0, 0.4),
        ))
        .unwrap();
    world
}

#[test]
fn to_scene_carries_every_complex_shape() {
    let mut original = every_shape();
    for _ in 0..20 {
        original.step().unwrap();
    }
    let written = original.to_scene();
    let reread = Scene::from_ron_str(&written.to_ron_string(), "written").unwrap();
    assert_eq!(reread, written);
    let mut rebuilt = World::from_scene(&reread).unwrap();
    assert_eq!(rebuilt.state_hash(), original.state_hash());
    assert_eq!(rebuilt.to_scene(), written, "a fixed point");
    for (a, b) in original.bodies().zip(rebuilt.bodies()) {
        assert_eq!(a.1.inertia(), b.1.inertia());
        assert_eq!(a.1.mass(), b.1.mass());
    }
    // From a fresh start both step alike.
    let mut fresh = every_shape();
    let mut again = World::from_scene(&fresh.to_scene()).unwrap();
    for _ in 0..60 {
        fresh.step().unwrap();
        again.step().unwrap();
        assert_eq!(fresh.state_hash(), again.state_hash());
    }
    rebuilt.step().unwrap();
}

#[test]
fn snapshots_carry_every_complex_shape_and_their_contacts() {
    let mut world = every_shape();
    for _ in 0..40 {
        world.step().unwrap();
    }
    assert!(
        world.contacts().count() > world.body_count(),
        "several manifolds per pair"
    );
    let bytes = world.snapshot();
    let mut restored = World::restore(&bytes).unwrap();
    assert_eq!(restored.snapshot(), bytes);
    for _ in 0..40 {
        world.step().unwrap();
        restored.step().unwrap();
        assert_eq!(world.state_hash(), restored.state_hash());
        assert_eq!(world.events(), restored.events());
    }
}

#[test]
fn bodies_of_one_description_share_its_mesh() {
    let mut world = world(MESH_FLOOR, "Body(shape: Sphere(radius: 0.1))");
    let floor = world.to_scene().bodies[0].clone();
    let mut second = floor.clone();
    second.position.y -= 5.0;
    let id = world.add_body(&second).unwrap();
    let (a, b) = (
        world.body(world.handle(0).unwrap()).unwrap(),
        world.body(id).unwrap(),
    );
    match (a.collider(), b.collider()) {
        (impact_accel::contact::Collider::Mesh(x), impact_accel::contact::Collider::Mesh(y)) => {
            assert!(std::ptr::eq(x, y), "one mesh, two bodies")
        }
        _ => panic!("both are meshes"),
    }
}
