//! `World::step` allocates nothing in steady state: a counting global allocator sees no
//! allocation over many steps once the buffers have grown; neither does recording them,
//! as a scene's recording or as a live session with edits and queries.
//!

use impact_narrow::Pose;
use impact_sim::record::{Edit, Recorder};
use impact_sim::{scene::Scene, World};
use impact_testkit::alloc::allocations;

#[global_allocator]
static GLOBAL: impact_testkit::alloc::Counting = impact_testkit::alloc::Counting;

#[test]
fn steady_state_steps_allocate_nothing() {
    // Awake (no sleeping: every stage works every step) and with sleeping.
    for sleeping in ["", "Sleeping(),"] {
        check(sleeping);
    }
}

fn check(sleeping: &str) {
    let text = format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5), Restitution(0.3), {sleeping} Damping(linear: 0.1, angular: 0.1)],
           bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
                    Body(shape: Box(half_extents: (1.0, 0.1, 1.0)), position: (3.0, 0.1, 0.0), kind: Kinematic),
                    Body(shape: Box(half_extents: (0.2, 0.2, 0.2)), position: (3.0, 0.4, 0.0)),
                    Body(shape: Box(half_extents: (1.0, 1.0, 1.0)), position: (0.0, 1.0, 0.0), kind: Static, sensor: true)],
           generators: [Grid(body: Body(shape: Sphere(radius: 0.25)), origin: (-1.0, 0.25, -1.0), counts: (5, 4, 5), spacing: (0.5, 0.5, 0.5))])"
    );
    let scene = Scene::from_ron_str(&text, "alloc").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    // Let the pile settle so the contact count (and so every buffer) stops growing.
    for _ in 0..600 {
        world.step().unwrap();
    }
    let touching = world.report().touching_pairs;
    assert!(touching > 20, "the scene has resting contacts ({touching})");
    // The game loop's calls each step: a platform driven to a target (carrying its
    // box), a push on the box, and events read.
    let platform = world.handle(1).unwrap();
    let load = world.handle(2).unwrap();
    let start = world.body(platform).unwrap().pose();
    let drive = |world: &mut World, k: usize| {
        let offset = glam::Vec3::new(0.0, 0.0, 0.5 * (k as f32 * 0.02).sin());
        let target = Pose::from_translation(start.translation + offset);
        world.set_kinematic_target(platform, target).unwrap();
        world
            .apply_force(load, glam::Vec3::new(0.1, 0.0, 0.0))
            .unwrap();
        world.step().unwrap();
        world.events().len()
    };
    for k in 0..60 {
        drive(&mut world, k);
    }
    let before = allocations();
    let mut events = 0;
    for k in 60..360 {
        events += drive(&mut world, k);
    }
    let during = allocations() - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 300 steady-state steps ({sleeping:?})"
    );
    let sensed = world
        .contacts()
        .filter(|(a, b, _)| {
            world.body(*a).unwrap().is_sensor() || world.body(*b).unwrap().is_sensor()
        })
        .count();
    assert!(
        sensed > 10,
        "the sensor overlaps the pile ({sensed} pairs, {events} events)"
    );
    assert!(
        world.body(load).unwrap().pose().translation.y > 0.2,
        "the box rides the platform"
    );

    // The same steps recorded (a recording starts from the scene, so the world is rebuilt
    // and settled again with the recorder running).
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(std::io::sink(), &scene, &world).unwrap();
    let mut step = |world: &mut World| {
        world.step().unwrap();
        recorder.record(world).unwrap();
    };
    for _ in 0..600 {
        step(&mut world);
    }
    let before = allocations();
    for _ in 0..300 {
        step(&mut world);
    }
    let during = allocations() - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 300 recorded steady-state steps ({sleeping:?})"
    );

    // A live session recorded from this moment: the game loop's edits and its queries
    // (a ray, all hits of a ray, an overlap) through the recorder every step.
    let mut recorder = Recorder::from_world(std::io::sink(), &world).unwrap();
    let (mut hits, mut overlapping) = (Vec::new(), Vec::new());
    let ray = impact_narrow::Ray::new(glam::Vec3::new(0.0, 5.0, 0.0), -glam::Vec3::Y);
    let ball = impact_narrow::contact::Shape::Sphere(impact_narrow::Sphere {
        center: glam::Vec3::ZERO,
        radius: 0.6,
    });
    let filter = impact_sim::QueryFilter::default();
    let mut live = |world: &mut World, k: usize| {
        let offset = glam::Vec3::new(0.0, 0.0, 0.5 * (k as f32 * 0.02).sin());
        let target = Pose::from_translation(start.translation + offset);
        let edits = [
            Edit::SetKinematicTarget(platform, target),
            Edit::ApplyForce(load, glam::Vec3::new(0.1, 0.0, 0.0)),
        ];
        for edit in &edits {
            recorder.apply(world, edit).unwrap();
        }
        recorder.cast_ray(world, &ray, 10.0, &filter).unwrap();
        recorder
            .cast_ray_all(world, &ray, 10.0, &filter, &mut hits)
            .unwrap();
        let at = Pose::from_translation(glam::Vec3::new(0.0, 0.5, 0.0));
        recorder
            .overlap_shape(world, &ball, &at, &filter, &mut overlapping)
            .unwrap();
        world.step().unwrap();
        recorder.record(world).unwrap();
    };
    for k in 0..60 {
        live(&mut world, k);
    }
    let before = allocations();
    for k in 60..360 {
        live(&mut world, k);
    }
    let during = allocations() - before;
    assert!(!hits.is_empty() && !overlapping.is_empty());
    assert_eq!(
        during, 0,
        "{during} allocations in 300 steady-state steps of a recorded live session ({sleeping:?})"
    );
}
