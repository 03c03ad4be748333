//! `World::snapshot` and `World::restore`: a restored world steps to the same hashes,
//! contacts and events as the world it came from, on every fixture scene and on a world
//! edited in code (removals, pending forces, kinematic targets, sleeping islands); and
//! corrupt bytes are refused with a typed error, never a panic.

mod common;

use glam::{Quat, Vec3};
use impact_narrow::Pose;
use impact_sim::scene::{
    BodyDesc, BodyKind, BroadPhaseKind, ContinuousParams, DampingParams, Effect, Scene, ShapeDesc,
    SleepParams,
};
use impact_sim::{
    ContactEvent, SnapshotError, World, WorldError, SNAPSHOT_MAGIC, SNAPSHOT_VERSION,
};

const CHECKPOINTS: [u64; 3] = [0, 10, 60];
const FURTHER: u64 = 60;

/// Steps `restored` on and checks it against the reference run: the hash after every
/// step, the events, and at the end the whole state, byte for byte.
fn check_against(
    restored: &mut World,
    hashes: &[u64],
    events: &[Vec<ContactEvent>],
    end: &[u8],
    what: &str,
) {
    let from = restored.steps() as usize;
    assert_eq!(restored.state_hash(), hashes[from], "{what}: as restored");
    for step in from + 1..=from + FURTHER as usize {
        restored.step().unwrap();
        assert_eq!(restored.state_hash(), hashes[step], "{what}: step {step}");
        assert_eq!(restored.events(), &events[step][..], "{what}: step {step}");
    }
    assert!(
        restored.snapshot() == end,
        "{what}: the whole state at the end"
    );
}

#[test]
fn every_fixture_scene_restored_at_steps_0_10_and_60_steps_on_bit_for_bit() {
    let paths = common::fixture_scene_paths();
    assert!(paths.len() >= 10, "{paths:?}");
    let mut checked = 0;
    for path in paths {
        let what = path.display().to_string();
        let scene = Scene::load(&path).unwrap();
        // The stress scenes take seconds per step; their machinery is the small ones'.
        if scene.resolve().unwrap().len() > 6_000 {
            continue;
        }
        let mut world = World::from_scene(&scene).unwrap();
        let last = CHECKPOINTS[2] + FURTHER;
        let (mut hashes, mut events, mut snaps) = (vec![world.state_hash()], vec![vec![]], vec![]);
        for step in 0..=last {
            if CHECKPOINTS.contains(&step) || CHECKPOINTS.contains(&step.wrapping_sub(FURTHER)) {
                snaps.push((step, world.snapshot()));
            }
            if step < last {
                world.step().unwrap();
                hashes.push(world.state_hash());
                events.push(world.events().to_vec());
            }
        }
        let snap = |step: u64| &snaps.iter().find(|s| s.0 == step).unwrap().1;
        for at in CHECKPOINTS {
            let bytes = snap(at);
            let mut restored = World::restore(bytes).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(restored.steps(), at, "{what}");
            assert!(
                restored.snapshot() == *bytes,
                "{what}: step {at} rewrites as read"
            );
            let end = snap(at + FURTHER);
            check_against(
                &mut restored,
                &hashes,
                &events,
                end,
                &format!("{what} from {at}"),
            );
        }
        assert!(
            world.contacts().next().is_some() || scene.effects.is_empty(),
            "{what}: the run reaches contact"
        );
        checked += 1;
    }
    assert!(checked >= 8, "{checked} fixture scenes checked");
}

/// A pile on a ground box with sleeping on, edited in code as a game would.
fn edited_world() -> World {
    let scene = Scene::from_ron_str(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: DynamicBvh,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.6), Restitution(0.2),
                     Sleeping(time: 0.2)],
           bodies: [Body(shape: Box(half_extents: (20.0, 0.5, 20.0)), position: (0.0, -0.5, 0.0), kind: Static)],
           generators: [Column(body: Body(shape: Box(half_extents: (0.5, 0.5, 0.5))), count: 4, origin: (0.0, 0.0, 0.0)),
                        Column(body: Body(shape: Sphere(radius: 0.4)), count: 3, origin: (5.0, 0.0, 0.0), gap: 0.1)])",
        "edited",
    )
    .unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let mut platform = BodyDesc::new(
        ShapeDesc::Box {
            half_extents: Vec3::new(1.0, 0.1, 1.0),
        },
        Vec3::new(-5.0, 0.5, 0.0),
    );
    platform.kind = BodyKind::Kinematic;
    let platform = world.add_body(&platform).unwrap();
    let mut rider = BodyDesc::new(ShapeDesc::Sphere { radius: 0.3 }, Vec3::new(-5.0, 0.9, 0.0));
    rider.friction = Some(1.0);
    world.add_body(&rider).unwrap();
    for step in 0..90 {
        world.step().unwrap();
        let x = -5.0 + 0.01 * step as f32;
        let turn = Quat::from_rotation_y(0.01 * step as f32);
        world
            .set_kinematic_target(platform, Pose::new(Vec3::new(x, 0.5, 0.0), turn).unwrap())
            .unwrap();
    }
    world
}

#[test]
fn a_world_edited_in_code_restores_with_its_sleep_state_free_list_and_pending_edits() {
    let mut world = edited_world();
    assert!(
        world.bodies().any(|(_, b)| b.is_sleeping()),
        "the column sleeps"
    );
    // A removal from a resting stack: a pending End event, a free slot with its next
    // generation, and an island woken mid-rest.
    let top_ball = world.handle(7).unwrap();
    world.remove_body(top_ball).unwrap();
    let second = world.handle(2).unwrap();
    world
        .apply_force(second, Vec3::new(30.0, 0.0, 0.0))
        .unwrap();
    world
        .apply_torque(second, Vec3::new(0.0, 2.0, 0.0))
        .unwrap();
    let lowest_ball = world.handle(5).unwrap();
    world
        .apply_impulse(
            lowest_ball,
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(5.0, 0.5, 0.1),
        )
        .unwrap();

    let bytes = world.snapshot();
    let mut restored = World::restore(&bytes).unwrap();
    assert!(restored.snapshot() == bytes, "rewrites as read");
    assert_eq!(restored.steps(), world.steps());
    assert_eq!(
        restored.get(top_ball).unwrap_err(),
        WorldError::StaleHandle(top_ball)
    );
    let sleeping = |w: &World| w.bodies().filter(|(_, b)| b.is_sleeping()).count();
    assert_eq!(sleeping(&restored), sleeping(&world));
    assert!(
        restored.contacts().eq(world.contacts()),
        "contacts with their manifolds"
    );
    // The next addition reuses the freed slot in both, with its next generation.
    let ball = BodyDesc::new(ShapeDesc::Sphere { radius: 0.2 }, Vec3::new(2.0, 3.0, 0.0));
    let (a, b) = (
        world.add_body(&ball).unwrap(),
        restored.add_body(&ball).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!((a.index(), a.generation()), (top_ball.index(), 1));
    for step in 0..120 {
        world.step().unwrap();
        restored.step().unwrap();
        assert_eq!(restored.state_hash(), world.state_hash(), "step {step}");
        assert_eq!(restored.events(), world.events(), "step {step}");
    }
    assert!(restored.snapshot() == world.snapshot());
    // Once more from mid-run, the kinematic platform still carrying its velocities.
    assert_resumes(&mut world, 30, "edited, mid-run");
}

fn small_snapshot() -> Vec<u8> {
    let mut world = edited_world();
    world.remove_body(world.handle(7).unwrap()).unwrap();
    world
        .apply_force(world.handle(2).unwrap(), Vec3::X)
        .unwrap();
    world.snapshot()
}

#[test]
fn truncated_snapshots_are_refused_at_every_length() {
    let bytes = small_snapshot();
    for len in 0..bytes.len() {
        match World::restore(&bytes[..len]) {
            Err(SnapshotError::Truncated { .. }) => {}
            Err(SnapshotError::Magic) if len < SNAPSHOT_MAGIC.len() => {}
            other => panic!("{len} of {} bytes: {:?}", bytes.len(), other.map(|_| ())),
        }
    }
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[0, 0, 0]);
    assert!(matches!(
        World::restore(&longer),
        Err(SnapshotError::Trailing { count: 3 })
    ));
}

#[test]
fn a_wrong_magic_or_version_is_refused_by_name() {
    let bytes = small_snapshot();
    let mut wrong = bytes.clone();
    wrong[0] ^= 0x20;
    assert_eq!(World::restore(&wrong).err(), Some(SnapshotError::Magic));
    let mut later = bytes.clone();
    later[8..12].copy_from_slice(&(SNAPSHOT_VERSION + 1).to_le_bytes());
    assert_eq!(
        World::restore(&later).err(),
        Some(SnapshotError::Version {
            found: SNAPSHOT_VERSION + 1,
            supported: SNAPSHOT_VERSION
        })
    );
    // A NaN where the first body's pose begins is refused, not restored.
    let mut nan = bytes.clone();
    let pose = first_pose_offset(&bytes);
    nan[pose..pose + 4].copy_from_slice(&f32::NAN.to_bits().to_le_bytes());
    assert!(matches!(
        World::restore(&nan),
        Err(SnapshotError::Invalid { .. })
    ));
}

/// Where the first body's position starts: after the header, the configuration (the
/// edited world's: gravity, contact, friction, restitution and sleeping on, continuous
/// and rolling resistance off), the step counter, the two flags, the body count and the
/// ground's box shape.
fn first_pose_offset(bytes: &[u8]) -> usize {
    let header = 8 + 4;
    let config =
        4 + 4 + 4 + 4 + 4 + 1 + 1 + (1 + 12) + 1 + (1 + 16) + (1 + 4) + (1 + 4) + (1 + 12) + 1 + 1;
    let at = header + config + 8 + 2 + 4 + (1 + 12);
    assert!(at + 4 <= bytes.len());
    at
}

#[test]
fn corrupt_bytes_never_panic_and_what_restores_steps_or_errs() {
    let bytes = small_snapshot();
    let mut rng = impact_rng::SplitMix64::new(0x5eed);
    let mut refused = 0;
    for _ in 0..5_000 {
        let mut bad = bytes.clone();
        for _ in 0..1 + rng.below(3) {
            let at = rng.below(bad.len() as u64) as usize;
            bad[at] ^= 1 << rng.below(8);
        }
        match World::restore(&bad) {
            Ok(mut world) => {
                for _ in 0..3 {
                    if world.step().is_err() {
                        break;
                    }
                }
            }
            Err(_) => refused += 1,
        }
    }
    assert!(refused > 0, "some flips hit a checked value");
}

/// Snapshots `world`, restores it, and steps both `steps` steps, comparing hashes and
/// events after each and the whole state at the end.
fn assert_resumes(world: &mut World, steps: usize, what: &str) {
    let mut restored = World::restore(&world.snapshot()).unwrap_or_else(|e| panic!("{what}: {e}"));
    for step in 0..steps {
        world.step().unwrap();
        restored.step().unwrap();
        assert_eq!(
            restored.state_hash(),
            world.state_hash(),
            "{what}: step {step}"
        );
        assert_eq!(restored.events(), world.events(), "{what}: step {step}");
    }
    assert!(
        restored.snapshot() == world.snapshot(),
        "{what}: the whole state"
    );
}

#[test]
fn mixed_shapes_resumes_under_every_broad_phase_with_every_effect_on() {
    let path = common::fixture_scene_paths()
        .into_iter()
        .find(|p| p.ends_with("mixed_shapes.ron"))
        .unwrap();
    let mut scene = Scene::load(&path).unwrap();
    scene.effects.extend([
        Effect::Damping(DampingParams {
            linear: 0.1,
            angular: 0.2,
        }),
        Effect::Continuous(ContinuousParams::default()),
        Effect::Sleeping(SleepParams {
            time: 0.1,
            ..SleepParams::default()
        }),
    ]);
    let mut bullet = BodyDesc::new(ShapeDesc::Sphere { radius: 0.1 }, Vec3::new(0.0, 6.0, 0.0));
    bullet.bullet = true;
    bullet.velocity = Vec3::new(0.0, -40.0, 0.0);
    let mut sensor = BodyDesc::new(
        ShapeDesc::Box {
            half_extents: Vec3::splat(2.0),
        },
        Vec3::new(0.0, 1.0, 0.0),
    );
    sensor.kind = BodyKind::Static;
    sensor.sensor = true;
    scene.bodies.extend([bullet, sensor]);
    for broad_phase in [
        BroadPhaseKind::BruteForce,
        BroadPhaseKind::SweepAndPrune,
        BroadPhaseKind::UniformGrid(1.5),
        BroadPhaseKind::DynamicBvh,
    ] {
        scene.broad_phase = broad_phase;
        let mut world = World::from_scene(&scene).unwrap();
        for _ in 0..45 {
            world.step().unwrap();
        }
        assert_resumes(&mut world, 60, &format!("{broad_phase:?}"));
        assert!(world.contacts().next().is_some());
    }
}
