//! A live session (a world built in code and edited between steps) recorded through
//! `Recorder::apply` replays bit for bit; a one-ulp change to a recorded impulse is caught
//! at the step it changes; scene recordings (version 1) still replay.

use glam::Vec3;
use impact_narrow::Pose;
use impact_rng::SplitMix64;
use impact_sim::record::{Edit, Recorder, Recording, Verdict, VERSION, VERSION_LIVE};
use impact_sim::scene::{BodyDesc, BodyKind, MassDesc, Scene, ShapeDesc};
use impact_sim::{BodyId, CollisionGroups, World};

const LEVEL: &str = r#"Scene(dt: 0.01, substeps: 2, steps: 0, broad_phase: DynamicBvh,
    effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5), Restitution(0.1), Sleeping()],
    bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)])"#;

fn v(rng: &mut SplitMix64, scale: f32) -> Vec3 {
    Vec3::new(
        rng.next_f32() * 2.0 - 1.0,
        rng.next_f32() * 2.0 - 1.0,
        rng.next_f32() * 2.0 - 1.0,
    ) * scale
}

fn pose(rng: &mut SplitMix64) -> Pose {
    Pose {
        translation: v(rng, 3.0) + Vec3::new(0.0, 4.0, 0.0),
        rotation: rng.next_rotation(),
    }
}

fn body(rng: &mut SplitMix64) -> BodyDesc {
    let shape = if rng.below(2) == 0 {
        ShapeDesc::Sphere {
            radius: 0.2 + 0.3 * rng.next_f32(),
        }
    } else {
        ShapeDesc::Box {
            half_extents: Vec3::splat(0.2) + v(rng, 0.1).abs(),
        }
    };
    let mut desc = BodyDesc::new(shape, pose(rng).translation);
    desc.rotation = rng.next_rotation();
    desc.velocity = v(rng, 1.0);
    desc.mass = MassDesc::Mass(0.5 + rng.next_f32());
    if rng.below(4) == 0 {
        desc.kind = BodyKind::Kinematic;
    }
    desc
}

/// One seeded edit of kind `tag` on a random live body.
fn edit(rng: &mut SplitMix64, world: &World, tag: u8) -> Edit {
    let ids: Vec<BodyId> = world.bodies().map(|(id, _)| id).collect();
    let id = ids[rng.below(ids.len() as u64) as usize];
    let kinds = [BodyKind::Dynamic, BodyKind::Kinematic, BodyKind::Static];
    match tag {
        0 => Edit::AddBody(Box::new(body(rng))),
        1 => Edit::RemoveBody(id),
        2 => Edit::SetPose(id, pose(rng)),
        3 => Edit::SetVelocity(id, v(rng, 2.0), v(rng, 2.0)),
        4 => Edit::ApplyImpulse(
            id,
            v(rng, 3.0),
            world.get(id).map_or(Vec3::ZERO, |b| b.pose().translation) + v(rng, 0.2),
        ),
        5 => Edit::ApplyAngularImpulse(id, v(rng, 0.5)),
        6 => Edit::ApplyForce(id, v(rng, 20.0)),
        7 => Edit::ApplyTorque(id, v(rng, 2.0)),
        8 => {
            // A target only moves a kinematic body: pick one where there is one.
            let kinematic: Vec<BodyId> = world
                .bodies()
                .filter(|(_, b)| b.kind() == BodyKind::Kinematic)
                .map(|(id, _)| id)
                .collect();
            let id = match kinematic.len() {
                0 => id,
                n => kinematic[rng.below(n as u64) as usize],
            };
            Edit::SetKinematicTarget(id, pose(rng))
        }
        9 => Edit::SetKind(id, kinds[rng.below(3) as usize]),
        10 => Edit::SetFriction(id, (rng.below(3) != 0).then(|| rng.next_f32())),
        11 => Edit::SetRestitution(id, (rng.below(3) != 0).then(|| rng.next_f32())),
        12 => Edit::SetGroups(
            id,
            CollisionGroups {
                memberships: 1 << rng.below(3),
                filter: u32::MAX >> rng.below(3),
            },
        ),
        13 => Edit::SetUserData(id, rng.next_u64()),
        14 => Edit::SetGravity(Vec3::new(0.0, -9.81, 0.0) + v(rng, 2.0)),
        _ => {
            let mut config = *world.config();
            config.dt = 0.005 + 0.01 * rng.next_f32();
            config.iterations = 1 + rng.below(8) as u32;
            Edit::SetConfig(config)
        }
    }
}

/// A seeded session of 300 steps with 4–6 edits of random kinds before each; returns the
/// file, the edits the world accepted, and their count per kind.
fn session(seed: u64) -> (Vec<u8>, Vec<Edit>, [usize; 16]) {
    let mut rng = SplitMix64::new(seed);
    let mut world = World::from_scene(&Scene::from_ron_str(LEVEL, "level").unwrap()).unwrap();
    for _ in 0..8 {
        world.add_body(&body(&mut rng)).unwrap();
    }
    let mut recorder = Recorder::from_world(Vec::new(), &world).unwrap();
    let (mut made, mut kinds) = (Vec::new(), [0usize; 16]);
    for _ in 0..300 {
        for _ in 0..4 + rng.below(3) {
            // Removals only while the level stays busy, additions only while it is small.
            let mut tag = rng.below(16) as u8;
            if (tag == 1 && world.body_count() < 6) || (tag == 0 && world.body_count() > 30) {
                tag = 13;
            }
            let e = edit(&mut rng, &world, tag);
            if recorder.apply(&mut world, &e).is_ok() {
                kinds[e.tag() as usize] += 1;
                made.push(e);
            }
        }
        world.step().unwrap();
        recorder.record(&world).unwrap();
    }
    (recorder.finish().unwrap(), made, kinds)
}

#[test]
fn live_session_of_every_edit_kind_replays_bit_for_bit() {
    let (bytes, made, kinds) = session(18);
    assert!(made.len() >= 1_000, "{} edits", made.len());
    for (tag, &count) in kinds.iter().enumerate() {
        assert!(count >= 20, "{}: {count} edits", Edit::NAMES[tag]);
    }
    let recording = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(recording.version(), VERSION_LIVE);
    assert_eq!(recording.steps(), 300);
    let read: Vec<Edit> = recording.edits().iter().map(|e| e.edit.clone()).collect();
    assert_eq!(read, made, "edits read back as made");
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 300 }
    );
    assert!(
        recording.detect(|_, _| {}).is_err(),
        "detection alone refuses edits"
    );
}

#[test]
fn one_ulp_impulse_change_is_caught_at_its_step() {
    let (bytes, _, _) = session(7);
    let recording = Recording::from_bytes(&bytes).unwrap();
    let impulses: Vec<_> = recording
        .edits()
        .iter()
        .filter(|e| matches!(e.edit, Edit::ApplyImpulse(..)))
        .take(12)
        .collect();
    assert_eq!(impulses.len(), 12);
    let mut caught = 0;
    for e in impulses {
        let Edit::ApplyImpulse(_, j, _) = e.edit else {
            unreachable!()
        };
        // The largest component, so that one ulp of it reaches the velocity.
        let axis = (0..3)
            .max_by(|&a, &b| j[a].abs().total_cmp(&j[b].abs()))
            .unwrap();
        let at = e.offset + 1 + 8 + 4 * axis;
        let mut tampered = bytes.clone();
        let bits = u32::from_le_bytes(tampered[at..at + 4].try_into().unwrap()) + 1;
        tampered[at..at + 4].copy_from_slice(&bits.to_le_bytes());
        let changed = Recording::from_bytes(&tampered).unwrap();
        let Edit::ApplyImpulse(_, k, _) =
            changed.edits()[recording.edits().iter().position(|x| x == e).unwrap()].edit
        else {
            unreachable!()
        };
        assert_eq!(k[axis].to_bits(), j[axis].to_bits() + 1);
        if let Verdict::Diverged(d) = changed.replay(|_| {}).unwrap() {
            assert_eq!(d.step, e.step, "caught at the step the impulse came before");
            let last = d.last_edit.expect("the divergence names the last edit");
            assert!(last.step == e.step && last.index >= e.index);
            caught += 1;
        }
    }
    // An ulp can round away in `v + j / m` (then the state is bit for bit the same and
    // the replay rightly matches); most must not.
    assert!(caught >= 9, "{caught} of 12 one-ulp changes caught");
}

#[test]
fn scene_recordings_still_replay() {
    let committed = include_bytes!("../../../fixtures/fuzz/recording/seed-tiny-3-steps.rec");
    let recording = Recording::from_bytes(committed).unwrap();
    assert_eq!(recording.version(), VERSION);
    assert!(recording.edits().is_empty());
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match {
            steps: recording.steps()
        }
    );

    let scene = Scene::from_ron_str(LEVEL, "level").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(Vec::new(), &scene, &world).unwrap();
    let e = Edit::SetGravity(Vec3::ZERO);
    assert!(
        recorder.apply(&mut world, &e).is_err(),
        "a scene's recording holds no edits"
    );
    for _ in 0..5 {
        world.step().unwrap();
        recorder.record(&world).unwrap();
    }
    let bytes = recorder.finish().unwrap();
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()),
        VERSION
    );
    let recording = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 5 }
    );
}

#[test]
fn unfinished_live_session_reads_to_its_last_whole_step() {
    let (bytes, _, _) = session(3);
    let cut = &bytes[..bytes.len() - 16 - 5];
    assert!(Recording::from_bytes(cut).is_err());
    let partial = Recording::from_bytes_partial(cut).unwrap();
    assert_eq!(partial.steps(), 299);
    assert!(!partial.is_finished());
    assert_eq!(
        partial.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 299 }
    );
}
