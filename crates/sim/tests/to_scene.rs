//! `World::to_scene` as the inverse of `World::from_scene`: every fixture scene and a
//! world built in code rebuild bit for bit, step to the same hashes, and write RON that
//! reads back.

mod common;

use glam::{Quat, Vec3};
use impact_narrow::Pose;
use impact_sim::scene::{BodyDesc, BodyKind, MassDesc, Scene, ShapeDesc};
use impact_sim::{Body, CollisionGroups, World};

/// Every number and flag a rebuilt body must repeat, as bits.
fn body_bits(body: &Body) -> Vec<u64> {
    let p = body.pose();
    let floats = [
        p.translation.to_array().to_vec(),
        p.rotation.to_array().to_vec(),
        body.velocity().to_array().to_vec(),
        body.angular_velocity().to_array().to_vec(),
        body.inertia().to_array().to_vec(),
        vec![
            body.mass(),
            body.inverse_mass(),
            body.friction().unwrap_or(-1.0),
            body.restitution().unwrap_or(-1.0),
        ],
    ]
    .concat();
    let mut bits: Vec<u64> = floats.iter().map(|x| x.to_bits() as u64).collect();
    let g = body.groups();
    bits.extend([
        body.kind() as u64,
        body.is_sensor() as u64,
        body.is_bullet() as u64,
        body.user_data(),
        g.memberships as u64,
        g.filter as u64,
    ]);
    bits
}

/// The live bodies of `a`, in order, against the bodies `0..n` of `b`.
fn assert_same_bodies(a: &World, b: &World, what: &str) {
    assert_eq!(a.body_count(), b.body_count(), "{what}");
    for (k, ((_, x), (id, y))) in a.bodies().zip(b.bodies()).enumerate() {
        assert_eq!(id.index() as usize, k, "{what}: slots are closed up");
        assert_eq!(id.generation(), 0, "{what}");
        assert_eq!(body_bits(x), body_bits(y), "{what}: body {k}");
    }
}

fn hashes(world: &mut World, steps: usize) -> Vec<u64> {
    let mut out = vec![world.checked_state_hash().unwrap()];
    for _ in 0..steps {
        world.step().unwrap();
        out.push(world.checked_state_hash().unwrap());
    }
    out
}

fn assert_ron_reads_back(scene: &Scene, what: &str) {
    let text = scene.to_ron_string();
    let back = Scene::from_ron_str(&text, what).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(&back, scene, "{what}");
    let (a, b) = (World::from_scene(scene), World::from_scene(&back));
    assert_eq!(a.unwrap().state_hash(), b.unwrap().state_hash(), "{what}");
}

#[test]
fn every_fixture_scene_rebuilds_from_to_scene_and_steps_to_the_same_hashes() {
    let paths = common::fixture_scene_paths();
    assert!(paths.len() >= 10, "{paths:?}");
    let mut checked = 0;
    for path in paths {
        let what = path.display().to_string();
        let scene = Scene::load(&path).unwrap();
        // The stress scenes take seconds per step; what they would add is covered by
        // the generators the small scenes use.
        if scene.resolve().unwrap().len() > 6_000 {
            continue;
        }
        let mut original = World::from_scene(&scene).unwrap();
        let written = original.to_scene();
        let mut rebuilt = World::from_scene(&written).unwrap();
        assert_eq!(rebuilt.config(), original.config(), "{what}");
        assert_eq!(rebuilt.pipeline(), original.pipeline(), "{what}");
        assert_same_bodies(&original, &rebuilt, &what);
        assert_eq!(
            hashes(&mut original, 50),
            hashes(&mut rebuilt, 50),
            "{what}: 50 steps from the start"
        );
        assert_ron_reads_back(&written, &what);

        // Mid-run the contacts and sleep state stay behind, but every body's state comes
        // back bit for bit, rotations included (loading renormalises them).
        let moved = original.to_scene();
        assert_same_bodies(&original, &World::from_scene(&moved).unwrap(), &what);
        assert_ron_reads_back(&moved, &what);
        checked += 1;
    }
    assert!(checked >= 8, "{checked} fixture scenes checked");
}

fn config_scene() -> Scene {
    Scene::from_ron_str(
        "Scene(dt: 0.0125, substeps: 3, iterations: 2, steps: 1, broad_phase: DynamicBvh,
           margin: 0.03, recycle_distance: 0.01, reduce_contacts: false,
           effects: [Gravity(0.5, -9.81, 0.0), Contact(hertz: 40.0), Friction(0.4),
                     Restitution(0.1), Sleeping(time: 0.2), Damping(linear: 0.01),
                     Continuous(threshold: 0.25)])",
        "code-built config",
    )
    .unwrap()
}

/// A world built in code: a tilted plane given by an unnormalised normal, mixed shapes
/// with materials, groups and user data, a kinematic platform, a sensor, a bullet.
fn code_built() -> World {
    let mut world = World::new(config_scene().config()).unwrap();
    let ground = ShapeDesc::Plane {
        normal: Vec3::new(0.1, 2.0, 0.0),
        offset: -0.25,
    };
    let mut plane = BodyDesc::new(ground, Vec3::ZERO);
    plane.kind = BodyKind::Static;
    plane.friction = Some(0.9);
    world.add_body(&plane).unwrap();
    let mut rng = impact_rng::SplitMix64::new(18);
    let shapes = [
        ShapeDesc::Sphere { radius: 0.3 },
        ShapeDesc::Box {
            half_extents: Vec3::new(0.4, 0.2, 0.3),
        },
        ShapeDesc::Capsule {
            half_height: 0.5,
            radius: 0.2,
        },
        ShapeDesc::Kdop {
            slabs: vec![-0.3, 0.3, -0.2, 0.25, -0.3, 0.3],
        },
    ];
    for i in 0..12u32 {
        let mut desc = BodyDesc::new(
            shapes[i as usize % shapes.len()].clone(),
            Vec3::new(i as f32 * 1.1 - 6.0, 1.0 + 0.3 * i as f32, 0.0),
        );
        desc.rotation = rng.next_rotation();
        desc.velocity = Vec3::new(rng.next_f32() - 0.5, 0.0, rng.next_f32());
        desc.angular_velocity = Vec3::new(0.0, rng.next_f32(), 0.0);
        desc.mass = if i % 2 == 0 {
            MassDesc::Density(700.0 + 10.0 * i as f32)
        } else {
            MassDesc::Mass(3.0 + i as f32)
        };
        if i % 3 == 0 {
            desc.friction = Some(0.2);
            desc.restitution = Some(0.6);
        }
        if i % 4 == 1 {
            desc.groups = CollisionGroups::new(0b11, 0b101);
        }
        desc.user_data = 1000 + i as u64;
        desc.bullet = i == 5;
        world.add_body(&desc).unwrap();
    }
    let mut platform = BodyDesc::new(
        ShapeDesc::Box {
            half_extents: Vec3::new(2.0, 0.1, 2.0),
        },
        Vec3::new(0.0, 0.5, 3.0),
    );
    platform.kind = BodyKind::Kinematic;
    platform.velocity = Vec3::new(0.0, 0.0, -0.5);
    platform.angular_velocity = Vec3::new(0.0, 0.3, 0.0);
    world.add_body(&platform).unwrap();
    let mut trigger = BodyDesc::new(
        ShapeDesc::Box {
            half_extents: Vec3::splat(1.0),
        },
        Vec3::new(3.0, 1.0, 0.0),
    );
    trigger.kind = BodyKind::Static;
    trigger.sensor = true;
    world.add_body(&trigger).unwrap();
    world
}

#[test]
fn a_world_built_in_code_with_a_removal_rebuilds_with_the_same_state_hash() {
    let mut world = code_built();
    // Edits after adding: a removal whose slot the next addition takes (generation 1),
    // and setters whose values must come back.
    let removed = world.handle(4).unwrap();
    world.remove_body(removed).unwrap();
    let mut late = BodyDesc::new(ShapeDesc::Sphere { radius: 0.25 }, Vec3::new(0.0, 4.0, 0.0));
    late.rotation = Quat::from_rotation_z(0.3);
    let reused = world.add_body(&late).unwrap();
    assert_eq!((reused.index(), reused.generation()), (4, 1));
    let third = world.handle(3).unwrap();
    world.set_friction(third, Some(0.05)).unwrap();
    world.set_restitution(third, None).unwrap();
    world.set_user_data(third, 77).unwrap();
    world
        .set_kind(world.handle(6).unwrap(), BodyKind::Kinematic)
        .unwrap();
    world
        .set_velocity(world.handle(7).unwrap(), Vec3::new(0.0, 3.0, 0.0), Vec3::X)
        .unwrap();
    world
        .set_pose(
            world.handle(8).unwrap(),
            Pose::new(Vec3::new(-3.0, 2.0, 1.0), Quat::from_rotation_x(1.0)).unwrap(),
        )
        .unwrap();

    let scene = world.to_scene();
    assert_eq!(scene.bodies.len(), world.body_count());
    let mut rebuilt = World::from_scene(&scene).unwrap();
    assert_eq!(rebuilt.config(), world.config());
    assert_eq!(rebuilt.state_hash(), world.state_hash());
    assert_same_bodies(&world, &rebuilt, "code-built");
    // Nothing has touched yet, so the rebuilt world also steps the same.
    assert_eq!(hashes(&mut world, 50), hashes(&mut rebuilt, 50));
    assert!(
        world.contacts().next().is_some(),
        "the bodies come to touch"
    );
    assert_ron_reads_back(&scene, "code-built");
}

#[test]
fn the_slot_of_a_removed_body_is_closed_up_in_to_scene() {
    let mut world = code_built();
    let removed = world.handle(2).unwrap();
    world.remove_body(removed).unwrap();
    let scene = world.to_scene();
    let rebuilt = World::from_scene(&scene).unwrap();
    // Slot 3 onwards move down by one: the k-th live body becomes body k.
    assert_same_bodies(&world, &rebuilt, "with a gap");
    let moved = world.body(world.handle(3).unwrap()).unwrap();
    let now = rebuilt.body(rebuilt.handle(2).unwrap()).unwrap();
    assert_eq!(body_bits(moved), body_bits(now));
    assert_eq!(rebuilt.handle(world.body_count() as u32), None);
}

#[test]
fn an_empty_world_writes_a_scene_of_its_configuration_alone() {
    let world = World::new(config_scene().config()).unwrap();
    let scene = world.to_scene();
    assert!(scene.bodies.is_empty() && scene.generators.is_empty());
    assert_eq!(scene.config(), *world.config());
    assert_eq!(scene.effects.len(), 7);
    assert_ron_reads_back(&scene, "empty");
}
