//! The world's API as a game loop uses it: validation with typed errors, generational
//! handles, waking on edits, kinematic and sensor bodies, impulses and forces,
//! materials, collision groups, user data and configuration changes between steps.

use glam::{Quat, Vec3};
use impact_narrow::Pose;
use impact_sim::scene::{BodyDesc, BodyKind, MassDesc, Scene, ShapeDesc};
use impact_sim::{BodyId, CollisionGroups, ContactEventKind, World, WorldConfig, WorldError};

fn world(text: &str) -> World {
    World::from_scene(&Scene::from_ron_str(text, "test").unwrap()).unwrap()
}

fn run(world: &mut World, steps: usize) {
    for _ in 0..steps {
        world.step().unwrap();
    }
}

fn cube(half: f32, position: Vec3) -> BodyDesc {
    BodyDesc::new(
        ShapeDesc::Box {
            half_extents: Vec3::splat(half),
        },
        position,
    )
}

fn y(world: &World, id: BodyId) -> f32 {
    world.body(id).unwrap().pose().translation.y
}

/// A 4 × 0.5 × 4 m kinematic slab at the origin.
fn platform() -> BodyDesc {
    BodyDesc {
        kind: BodyKind::Kinematic,
        ..BodyDesc::new(
            ShapeDesc::Box {
                half_extents: Vec3::new(2.0, 0.25, 2.0),
            },
            Vec3::ZERO,
        )
    }
}

const GROUND: &str = "Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)";

fn scene_with(effects: &str, bodies: &str) -> String {
    format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), {effects}], bodies: [{bodies}])"
    )
}

fn base_config() -> WorldConfig {
    Scene::from_ron_str(&scene_with("Friction(0.5)", ""), "c")
        .unwrap()
        .config()
}

#[test]
fn world_new_rejects_each_out_of_range_config_value_naming_it() {
    let good = base_config();
    assert!(World::new(good).is_ok());
    type Edit = fn(&mut WorldConfig);
    let cases: [(&str, Edit); 9] = [
        ("dt", |c| c.dt = f32::NAN),
        ("dt", |c| c.dt = -0.01),
        ("margin", |c| c.margin = -0.02),
        ("substeps", |c| c.substeps = 0),
        ("iterations", |c| c.iterations = 1_000_000),
        ("Friction", |c| c.effects.friction = Some(-1.0)),
        ("Restitution", |c| c.effects.restitution = Some(5.0)),
        ("Gravity", |c| {
            c.effects.gravity = Some(Vec3::new(0.0, f32::INFINITY, 0.0))
        }),
        ("recycle_distance", |c| c.recycle_distance = f32::NAN),
    ];
    for (field, edit) in cases {
        let mut config = good;
        edit(&mut config);
        match World::new(config) {
            Err(WorldError::Config { field: f, .. }) => assert_eq!(f, field),
            Err(e) => panic!("{field}: {e}"),
            Ok(_) => panic!("{field}: accepted"),
        }
    }
    let mut config = good;
    config.effects.contact = None;
    assert_eq!(
        World::new(config).err(),
        Some(WorldError::MissingEffect {
            effect: "Friction",
            needs: "Contact"
        })
    );
}

#[test]
fn nan_velocity_through_api_is_rejected() {
    let mut w = world(&scene_with("", GROUND));
    let ball = w.add_body(&cube(0.5, Vec3::new(0.0, 2.0, 0.0))).unwrap();
    let ground = w.handle(0).unwrap();
    let before = w.state_hash();
    let err = w
        .set_velocity(ball, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ZERO)
        .unwrap_err();
    assert!(matches!(
        err,
        WorldError::NonFiniteInput {
            field: "linear velocity",
            ..
        }
    ));
    let err = w
        .set_velocity(ball, Vec3::ZERO, Vec3::new(0.0, f32::INFINITY, 0.0))
        .unwrap_err();
    assert!(matches!(
        err,
        WorldError::NonFiniteInput {
            field: "angular velocity",
            ..
        }
    ));
    assert_eq!(w.state_hash(), before, "a refused call changes nothing");
    // A static body has no velocity to set, and the error says so.
    assert_eq!(
        w.set_velocity(ground, Vec3::X, Vec3::ZERO),
        Err(WorldError::WrongKind {
            body: ground,
            operation: "set_velocity",
            kind: BodyKind::Static,
            needs: "dynamic or kinematic"
        })
    );
    w.set_velocity(ball, Vec3::X, Vec3::ZERO).unwrap();
    assert_eq!(w.body(ball).unwrap().velocity(), Vec3::X);
    for _ in 0..10 {
        w.step().unwrap();
        let b = w.body(ball).unwrap();
        assert!(b.velocity().is_finite() && b.pose().translation.is_finite());
    }
}

#[test]
fn set_pose_rejects_non_finite_positions_and_degenerate_rotations() {
    let mut w = world(&scene_with("", ""));
    let id = w.add_body(&cube(0.5, Vec3::ZERO)).unwrap();
    let at = |t: Vec3, q: Quat| Pose {
        translation: t,
        rotation: q,
    };
    for t in [
        Vec3::new(f32::NAN, 0.0, 0.0),
        Vec3::new(0.0, 0.0, f32::INFINITY),
    ] {
        assert!(matches!(
            w.set_pose(id, at(t, Quat::IDENTITY)),
            Err(WorldError::NonFiniteInput {
                field: "position",
                ..
            })
        ));
    }
    for q in [
        Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
        Quat::from_xyzw(0.0, 0.0, 0.0, 2.0),
    ] {
        assert!(
            matches!(
                w.set_pose(id, at(Vec3::ZERO, q)),
                Err(WorldError::Rotation { .. })
            ),
            "{q}"
        );
    }
    // A quaternion a little off unit length is renormalised.
    let near = Quat::from_xyzw(0.0, 0.0, 0.0, 1.0005);
    w.set_pose(id, at(Vec3::Y, near)).unwrap();
    let q = w.body(id).unwrap().pose().rotation;
    assert!((q.length() - 1.0).abs() < 1e-6, "{q}");
}

#[test]
fn stale_handle_is_rejected_after_slot_reuse() {
    let mut w = world(&scene_with("", GROUND));
    let old = w.add_body(&cube(0.5, Vec3::new(0.0, 5.0, 0.0))).unwrap();
    w.set_user_data(old, 7).unwrap();
    w.remove_body(old).unwrap();
    let new = w.add_body(&cube(0.5, Vec3::new(3.0, 5.0, 0.0))).unwrap();
    assert_eq!(new.index(), old.index(), "the slot is reused");
    assert_ne!(new, old);
    assert!(old < new, "ordered by index, then generation");
    let stale = Err(WorldError::StaleHandle(old));
    assert_eq!(w.set_pose(old, Pose::IDENTITY), stale);
    assert_eq!(w.set_velocity(old, Vec3::X, Vec3::ZERO), stale);
    assert_eq!(w.apply_impulse(old, Vec3::X, Vec3::ZERO), stale);
    assert_eq!(w.apply_force(old, Vec3::X), stale);
    assert_eq!(w.set_user_data(old, 1), stale);
    assert_eq!(w.set_kind(old, BodyKind::Static), stale);
    assert_eq!(w.remove_body(old), stale);
    assert!(w.body(old).is_none());
    // The new body was not touched by any of it.
    let b = w.body(new).unwrap();
    assert_eq!(
        (b.pose().translation, b.velocity()),
        (Vec3::new(3.0, 5.0, 0.0), Vec3::ZERO)
    );
    assert_eq!(b.user_data(), 0);
    assert_eq!(w.handle(new.index()), Some(new));
}

#[test]
fn end_event_names_the_removed_handle_not_the_slots_new_body() {
    let mut w = world(&scene_with("", GROUND));
    let ground = w.handle(0).unwrap();
    let old = w.add_body(&cube(0.5, Vec3::new(0.0, 0.49, 0.0))).unwrap();
    run(&mut w, 2);
    w.remove_body(old).unwrap();
    // The slot's new body lands on the ground in the same place.
    let new = w.add_body(&cube(0.5, Vec3::new(0.0, 0.49, 0.0))).unwrap();
    assert_eq!(new.index(), old.index());
    w.step().unwrap();
    let events: Vec<_> = w.events().iter().map(|e| (e.kind, e.a, e.b)).collect();
    assert!(
        events.contains(&(ContactEventKind::End, ground, old)),
        "{events:?}"
    );
    assert!(
        events.contains(&(ContactEventKind::Begin, ground, new)),
        "{events:?}"
    );
    assert!(
        !events.contains(&(ContactEventKind::End, ground, new)),
        "{events:?}"
    );
    let end = w
        .events()
        .iter()
        .find(|e| e.kind == ContactEventKind::End)
        .unwrap();
    assert_eq!(
        end.normal_impulse, 0.0,
        "the removed body's pair took no impulse"
    );
}

/// A column of three cubes asleep on a static slab, with sleeping on.
fn sleeping_stack() -> (World, BodyId, Vec<BodyId>) {
    let mut w = world(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.6), Sleeping()],
           bodies: [Body(shape: Box(half_extents: (2.0, 0.5, 2.0)), position: (0.0, -0.5, 0.0), kind: Static)],
           generators: [Column(body: Body(shape: Box(half_extents: (0.5, 0.5, 0.5))), count: 3, origin: (0.0, 0.0, 0.0))])",
    );
    let support = w.handle(0).unwrap();
    let stack: Vec<BodyId> = (1..4).map(|i| w.handle(i).unwrap()).collect();
    for _ in 0..300 {
        w.step().unwrap();
        if stack.iter().all(|&id| w.body(id).unwrap().is_sleeping()) {
            return (w, support, stack);
        }
    }
    panic!("the stack never fell asleep");
}

#[test]
fn teleported_support_wakes_sleeping_stack() {
    let (mut w, support, stack) = sleeping_stack();
    let top = stack[2];
    let before = y(&w, top);
    w.set_pose(support, Pose::from_translation(Vec3::new(100.0, -0.5, 0.0)))
        .unwrap();
    for &id in &stack {
        assert!(!w.body(id).unwrap().is_sleeping(), "{id} still asleep");
    }
    run(&mut w, 30);
    // Half a second of free fall: 1.2 m.
    assert!(
        before - y(&w, top) > 1.0,
        "the stack fell: {before} -> {}",
        y(&w, top)
    );
}

#[test]
fn removed_support_and_changed_kind_wake_the_stack() {
    let (mut w, support, stack) = sleeping_stack();
    w.remove_body(support).unwrap();
    assert!(stack.iter().all(|&id| !w.body(id).unwrap().is_sleeping()));
    let (mut w, _, stack) = sleeping_stack();
    // The bottom cube turned static: the two above wake (and settle on it again).
    w.set_kind(stack[0], BodyKind::Static).unwrap();
    assert!(stack[1..]
        .iter()
        .all(|&id| !w.body(id).unwrap().is_sleeping()));
    assert_eq!(w.body(stack[0]).unwrap().mass(), 0.0);
    let (mut w, _, stack) = sleeping_stack();
    // Waking by a velocity: the island wakes with the body at the next step.
    w.set_velocity(stack[0], Vec3::new(3.0, 0.0, 0.0), Vec3::ZERO)
        .unwrap();
    w.step().unwrap();
    assert!(stack.iter().all(|&id| !w.body(id).unwrap().is_sleeping()));
}

#[test]
fn kinematic_platform_carries_box() {
    let mut w = world(&scene_with("Friction(0.8)", ""));
    let platform = w.add_body(&platform()).unwrap();
    let crate_ = w.add_body(&cube(0.25, Vec3::new(0.0, 0.5, 0.0))).unwrap();
    run(&mut w, 30);
    let rest = y(&w, crate_);
    assert!((rest - 0.5).abs() < 0.02, "rests on the platform at {rest}");
    assert_eq!(w.body(platform).unwrap().mass(), 0.0);
    // Driven by a target pose each step: 1 m along x in one second.
    let dt = w.config().dt;
    let start = w.body(platform).unwrap().pose();
    for k in 1..=60 {
        let x = k as f32 * dt;
        let target = Pose::from_translation(start.translation + Vec3::new(x, 0.0, 0.0));
        w.set_kinematic_target(platform, target).unwrap();
        w.step().unwrap();
        assert_eq!(
            w.body(platform).unwrap().pose(),
            target,
            "ends on its target"
        );
    }
    let p = w.body(platform).unwrap();
    assert!((p.velocity().x - 1.0).abs() < 1e-3, "{}", p.velocity());
    let c = w.body(crate_).unwrap().pose().translation;
    assert!(c.x > 0.8, "the crate was carried: x = {}", c.x);
    assert!((c.y - rest).abs() < 0.02, "and stayed on top: y = {}", c.y);
    // Then by its velocity: it keeps moving, and gravity does not pull it.
    w.set_velocity(platform, Vec3::new(0.0, 0.5, 0.0), Vec3::ZERO)
        .unwrap();
    let y0 = y(&w, platform);
    run(&mut w, 60);
    assert!((y(&w, platform) - (y0 + 0.5)).abs() < 1e-3);
    assert!(y(&w, crate_) > rest + 0.4, "lifted with it");
    // Only kinematic bodies take targets.
    assert!(matches!(
        w.set_kinematic_target(crate_, Pose::IDENTITY),
        Err(WorldError::WrongKind { .. })
    ));
}

#[test]
fn sensor_reports_overlap_without_contact_response() {
    let mut trigger = cube(1.0, Vec3::new(0.0, 1.0, 0.0));
    trigger.kind = BodyKind::Static;
    trigger.sensor = true;
    let mut w = world(&scene_with("", GROUND));
    let trigger = w.add_body(&trigger).unwrap();
    let ball = w
        .add_body(&BodyDesc::new(
            ShapeDesc::Sphere { radius: 0.25 },
            Vec3::new(0.0, 4.0, 0.0),
        ))
        .unwrap();
    let (mut began, mut ended) = (None, None);
    for step in 0..120 {
        w.step().unwrap();
        for e in w.events() {
            if (e.a, e.b) == (trigger, ball) {
                match e.kind {
                    ContactEventKind::Begin => began = Some(step),
                    ContactEventKind::End => ended = Some(step),
                }
                assert_eq!(e.normal_impulse, 0.0, "a sensor pushes nothing");
            }
        }
    }
    let began = began.expect("the ball entered the sensor");
    // It fell straight through the sensor onto the ground, which did stop it.
    assert!(ended.is_none(), "still inside at rest on the ground");
    assert!(
        (y(&w, ball) - 0.25).abs() < 0.02,
        "on the ground: {}",
        y(&w, ball)
    );
    assert!(began > 30, "entered after falling about 2 m (step {began})");
    // A dynamic sensor falls through the ground, reporting the overlap.
    let mut w = world(&scene_with("", GROUND));
    let mut ghost = cube(0.25, Vec3::new(0.0, 1.0, 0.0));
    ghost.sensor = true;
    let ghost = w.add_body(&ghost).unwrap();
    run(&mut w, 60);
    assert!(y(&w, ghost) < -2.0, "no response: {}", y(&w, ghost));
}

#[test]
fn contact_events_carry_normal_point_and_impulse() {
    let mut w = world(&scene_with("", GROUND));
    let ground = w.handle(0).unwrap();
    let mass = 2.0;
    let mut desc = cube(0.5, Vec3::new(0.0, 1.0, 0.0));
    desc.mass = MassDesc::Mass(mass);
    desc.velocity = Vec3::new(0.0, -5.0, 0.0);
    let id = w.add_body(&desc).unwrap();
    let mut begin = None;
    for _ in 0..30 {
        w.step().unwrap();
        if let Some(e) = w
            .events()
            .iter()
            .find(|e| e.kind == ContactEventKind::Begin)
        {
            begin = Some(*e);
            break;
        }
    }
    let e = begin.expect("it landed");
    assert_eq!((e.a, e.b), (ground, id));
    assert!((e.normal - Vec3::Y).length() < 1e-5, "{}", e.normal);
    assert!(e.point.y.abs() < 0.05, "{}", e.point);
    // Stopping the 2 kg box, launched down at 5 m/s from 0.5 m up, takes its momentum
    // at impact, m sqrt(v0² + 2 g h) = 11.8 N·s (plus up to a step of its weight).
    let p = mass * (25.0f32 + 2.0 * 9.81 * 0.5).sqrt();
    assert!(
        e.normal_impulse > 0.95 * p && e.normal_impulse < 1.1 * p,
        "{}",
        e.normal_impulse
    );
    // At rest the pair carries the weight: m g dt per step, and no more events.
    run(&mut w, 60);
    assert!(w.events().is_empty(), "{:?}", w.events());
}

#[test]
fn impulses_forces_and_torques_change_velocities_as_stated() {
    let mut w = world(
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Gravity(0.0, 0.0, 0.0)])",
    );
    let mut desc = cube(0.5, Vec3::ZERO);
    desc.mass = MassDesc::Mass(2.0);
    let id = w.add_body(&desc).unwrap();
    let b = w.body(id).unwrap();
    assert_eq!(b.mass(), 2.0);
    assert_eq!(b.inverse_mass(), 0.5);
    // A unit cube of 2 kg: I = m (1 + 1) / 12 = 1/3 about each axis.
    assert!((b.inertia() - Vec3::splat(1.0 / 3.0)).abs().max_element() < 1e-6);
    w.apply_impulse(id, Vec3::new(4.0, 0.0, 0.0), Vec3::ZERO)
        .unwrap();
    assert_eq!(w.body(id).unwrap().velocity(), Vec3::new(2.0, 0.0, 0.0));
    // Off the centre: also a spin, (r × J) / I.
    w.apply_impulse(id, Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.5, 0.0))
        .unwrap();
    let w_after = w.body(id).unwrap().angular_velocity();
    assert!(
        (w_after - Vec3::new(1.5, 0.0, 0.0)).length() < 1e-5,
        "{w_after}"
    );
    w.apply_angular_impulse(id, Vec3::new(-0.5, 0.0, 0.0))
        .unwrap();
    assert!(w.body(id).unwrap().angular_velocity().length() < 1e-5);
    // A force acts for one step (F dt / m), then is cleared.
    w.set_velocity(id, Vec3::ZERO, Vec3::ZERO).unwrap();
    w.apply_force(id, Vec3::new(0.0, 100.0, 0.0)).unwrap();
    w.apply_force(id, Vec3::new(0.0, 100.0, 0.0)).unwrap();
    w.apply_torque(id, Vec3::new(0.0, 0.0, 1.0)).unwrap();
    w.step().unwrap();
    let b = w.body(id).unwrap();
    assert!((b.velocity().y - 1.0).abs() < 1e-5, "{}", b.velocity());
    assert!(
        (b.angular_velocity().z - 0.03).abs() < 1e-5,
        "{}",
        b.angular_velocity()
    );
    w.step().unwrap();
    assert!(
        (w.body(id).unwrap().velocity().y - 1.0).abs() < 1e-5,
        "cleared"
    );
    // Only dynamic bodies take impulses; non-finite ones are refused.
    assert!(matches!(
        w.apply_impulse(id, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ZERO),
        Err(WorldError::NonFiniteInput {
            field: "impulse",
            ..
        })
    ));
    w.set_kind(id, BodyKind::Kinematic).unwrap();
    assert!(matches!(
        w.apply_force(id, Vec3::X),
        Err(WorldError::WrongKind { .. })
    ));
}

#[test]
fn collision_groups_drop_pairs_before_the_narrow_phase() {
    let mut w = world(&scene_with("", GROUND));
    let ground = w.handle(0).unwrap();
    let mut ghost = cube(0.25, Vec3::new(0.0, 1.0, 0.0));
    ghost.groups = CollisionGroups::new(0b10, !0b01);
    w.set_groups(ground, CollisionGroups::new(0b01, u32::MAX))
        .unwrap();
    let ghost = w.add_body(&ghost).unwrap();
    let solid = w.add_body(&cube(0.25, Vec3::new(2.0, 1.0, 0.0))).unwrap();
    run(&mut w, 60);
    assert!(
        y(&w, ghost) < -2.0,
        "falls through the ground it does not see"
    );
    assert!((y(&w, solid) - 0.25).abs() < 0.02, "the other one rests");
    assert!(w.contacts().all(|(a, b, _)| a != ghost && b != ghost));
    // Groups read from a scene.
    let text = scene_with(
        "",
        &format!(
            "{GROUND}, Body(shape: Sphere(radius: 0.5), groups: Groups(memberships: 2, filter: 2))"
        ),
    );
    let w = world(&text);
    assert_eq!(
        w.body(w.handle(1).unwrap()).unwrap().groups(),
        CollisionGroups::new(2, 2)
    );
}

#[test]
fn per_body_restitution_and_friction_combine_by_the_stated_rules() {
    // The pair bounces with the larger restitution: a bouncy ball on a dead floor.
    let bounce = |ball_e: Option<f32>| {
        let mut w = world(&scene_with("Restitution(0.0)", GROUND));
        let mut ball = BodyDesc::new(ShapeDesc::Sphere { radius: 0.5 }, Vec3::new(0.0, 3.0, 0.0));
        ball.restitution = ball_e;
        let id = w.add_body(&ball).unwrap();
        let mut landed = false;
        let mut peak = 0.0f32;
        for _ in 0..200 {
            w.step().unwrap();
            let h = y(&w, id);
            landed |= h < 0.6;
            if landed {
                peak = peak.max(h);
            }
        }
        peak
    };
    assert!(bounce(None) < 0.6, "no bounce by default");
    assert!(bounce(Some(0.9)) > 1.5, "the ball's own restitution");
    // Friction sqrt(a b): a frictionless puck slides, a rough one stops.
    let slide = |mu: f32| {
        let mut w = world(&scene_with("Friction(0.8)", GROUND));
        let mut puck = cube(0.25, Vec3::new(0.0, 0.25, 0.0));
        puck.velocity = Vec3::new(3.0, 0.0, 0.0);
        puck.friction = Some(mu);
        let id = w.add_body(&puck).unwrap();
        run(&mut w, 60);
        w.body(id).unwrap().pose().translation.x
    };
    let (smooth, rough) = (slide(0.0), slide(0.8));
    assert!(smooth > 2.9, "frictionless: {smooth}");
    assert!(rough < 1.0, "rough: {rough}");
    let mut w = world(&scene_with("", GROUND));
    let id = w.add_body(&cube(0.5, Vec3::Y)).unwrap();
    assert!(matches!(
        w.set_restitution(id, Some(5.0)),
        Err(WorldError::OutOfRange {
            field: "restitution",
            ..
        })
    ));
    assert!(matches!(
        w.set_friction(id, Some(-1.0)),
        Err(WorldError::OutOfRange {
            field: "friction",
            ..
        })
    ));
}

#[test]
fn gravity_and_config_change_between_steps_validated() {
    let mut w = world(&scene_with("", ""));
    let id = w.add_body(&cube(0.5, Vec3::ZERO)).unwrap();
    w.set_gravity(Vec3::new(0.0, 10.0, 0.0)).unwrap();
    run(&mut w, 10);
    assert!(w.body(id).unwrap().velocity().y > 1.6, "falls up");
    let before = *w.config();
    assert!(matches!(
        w.set_gravity(Vec3::new(1e20, 0.0, 0.0)),
        Err(WorldError::Config {
            field: "Gravity",
            ..
        })
    ));
    let mut bad = before;
    bad.substeps = 99_999_999;
    assert!(matches!(
        w.set_config(bad),
        Err(WorldError::Config {
            field: "substeps",
            ..
        })
    ));
    assert_eq!(*w.config(), before, "a refused change changes nothing");
    let mut faster = before;
    faster.dt = 0.001;
    faster.iterations = 2;
    faster.broad_phase = impact_sim::scene::BroadPhaseKind::DynamicBvh;
    w.set_config(faster).unwrap();
    let v = w.body(id).unwrap().velocity().y;
    w.step().unwrap();
    assert!((w.body(id).unwrap().velocity().y - v - 0.01).abs() < 1e-4);
}

#[test]
fn user_data_round_trips_and_scene_fields_default() {
    let text = scene_with(
        "",
        &format!("{GROUND}, Body(shape: Sphere(radius: 0.5), user_data: 42, friction: 0.3, restitution: 0.5, sensor: true)"),
    );
    let scene = Scene::from_ron_str(&text, "u").unwrap();
    let mut w = World::from_scene(&scene).unwrap();
    let (ground, ball) = (w.handle(0).unwrap(), w.handle(1).unwrap());
    let b = w.body(ball).unwrap();
    assert_eq!(
        (b.user_data(), b.friction(), b.restitution(), b.is_sensor()),
        (42, Some(0.3), Some(0.5), true)
    );
    let g = w.body(ground).unwrap();
    assert_eq!(
        (g.user_data(), g.friction(), g.is_sensor()),
        (0, None, false)
    );
    w.set_user_data(ground, u64::MAX).unwrap();
    assert_eq!(w.body(ground).unwrap().user_data(), u64::MAX);
    // Written back out and read again, the new fields survive.
    let again = Scene::from_ron_str(&scene.to_ron_string(), "again").unwrap();
    assert_eq!(again, scene);
}

#[test]
fn moving_platform_wakes_its_sleeping_load() {
    let mut w = world(&scene_with("Friction(0.8), Sleeping()", ""));
    let platform = w.add_body(&platform()).unwrap();
    let load = w.add_body(&cube(0.25, Vec3::new(0.0, 0.5, 0.0))).unwrap();
    let mut slept = false;
    for _ in 0..200 {
        w.step().unwrap();
        if w.body(load).unwrap().is_sleeping() {
            slept = true;
            break;
        }
    }
    assert!(slept, "the load falls asleep on the stopped platform");
    assert!(
        !w.body(platform).unwrap().is_sleeping(),
        "kinematic bodies never sleep"
    );
    w.set_velocity(platform, Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO)
        .unwrap();
    let before = y(&w, load);
    run(&mut w, 30);
    assert!(!w.body(load).unwrap().is_sleeping());
    assert!(
        y(&w, load) > before + 0.3,
        "lifted: {before} -> {}",
        y(&w, load)
    );
}
