//! A live session (a world built in code, edited and queried between steps) recorded
//! through `Recorder::apply` and the recorder's queries replays bit for bit; a one-ulp
//! change to a recorded impulse or to a query's answer is caught at the step it changes;
//! a recording started mid-run and a replay from a keyframe match the full run bit for
//! bit; scene recordings (version 1) and version 2 live sessions still replay.

use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Aabb, Capsule, Pose, Ray, Sphere};
use impact_rng::SplitMix64;
use impact_sim::record::{
    Answer, Edit, Query, QueryCall, Recorder, Recording, Verdict, VERSION, VERSION_LIVE,
    VERSION_LIVE_V2,
};
use impact_sim::scene::{BodyDesc, BodyKind, MassDesc, Scene, ShapeDesc};
use impact_sim::{Body, BodyId, CollisionGroups, QueryFilter, World};
use std::sync::Arc;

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

/// A query shape: mostly ones the recording stores, now and then a convex polytope,
/// which it does not.
fn query_shape(rng: &mut SplitMix64) -> Shape {
    match rng.below(9) {
        0..=2 => Shape::Sphere(Sphere {
            center: Vec3::ZERO,
            radius: 0.3 + rng.next_f32(),
        }),
        3..=5 => Shape::Box {
            half_extents: Vec3::splat(0.2) + v(rng, 0.5).abs(),
        },
        6 | 7 => Shape::Capsule(Capsule {
            a: -Vec3::Y * 0.4,
            b: Vec3::Y * 0.4,
            radius: 0.3,
        }),
        _ => Shape::Convex(Arc::new(ConvexPolytope::from_aabb(
            &Aabb::new(-Vec3::splat(0.4), Vec3::splat(0.4)).unwrap(),
        ))),
    }
}

fn low_half(_: BodyId, body: &Body) -> bool {
    body.pose().translation.y < 2.0
}

/// One seeded query of each kind (in a seeded order) through the recorder, with a
/// filter that is the default, a group mask, an exclusion or (one time in six) a
/// predicate; returns how many had a predicate or an unstored shape.
fn queries(rng: &mut SplitMix64, recorder: &mut Recorder<Vec<u8>>, world: &World) -> usize {
    let ids: Vec<BodyId> = world.bodies().map(|(id, _)| id).collect();
    let mut unchecked = 0;
    let (mut hits, mut bodies) = (Vec::new(), Vec::new());
    for kind in 0..4 {
        let exclude = [ids[rng.below(ids.len() as u64) as usize]];
        let mut filter = QueryFilter::default();
        match rng.below(6) {
            0 => filter.groups = CollisionGroups::new(u32::MAX, 1 << rng.below(3)),
            1 => filter.exclude = &exclude,
            2 => filter.predicate = Some(&low_half),
            _ => {}
        }
        let from = pose(rng);
        // Aimed near a body, so that most rays hit something.
        let target = world
            .get(exclude[0])
            .map_or(Vec3::ZERO, |b| b.pose().translation);
        let ray = Ray::new(from.translation, target + v(rng, 0.5) - from.translation);
        let shape = query_shape(rng);
        let stored = !matches!(shape, Shape::Convex(_)) || kind < 2;
        unchecked += usize::from(filter.predicate.is_some() || !stored);
        match kind {
            0 => {
                recorder.cast_ray(world, &ray, 20.0, &filter).unwrap();
            }
            1 => recorder
                .cast_ray_all(world, &ray, 20.0, &filter, &mut hits)
                .unwrap(),
            2 => {
                let at = Pose {
                    translation: target + v(rng, 0.6),
                    rotation: rng.next_rotation(),
                };
                recorder
                    .overlap_shape(world, &shape, &at, &filter, &mut bodies)
                    .unwrap()
            }
            _ => {
                let motion = target + v(rng, 0.5) - from.translation;
                recorder
                    .cast_shape(world, &shape, &from, motion, 1.0, &filter)
                    .unwrap();
            }
        }
    }
    unchecked
}

/// A seeded session of 300 steps with 4–6 edits of random kinds before each and one
/// query of every kind among them; returns the file, the edits the world accepted, and
/// their count per kind.
fn session(seed: u64) -> (Vec<u8>, Vec<Edit>, [usize; 16]) {
    session_with_unchecked(seed).0
}

#[allow(clippy::type_complexity)]
fn session_with_unchecked(seed: u64) -> ((Vec<u8>, Vec<Edit>, [usize; 16]), usize) {
    let mut rng = SplitMix64::new(seed);
    // Queries draw from their own stream, so that they leave the edits as they were.
    let mut asking = SplitMix64::new(seed ^ 0x5eed);
    let mut unchecked = 0;
    let mut world = World::from_scene(&Scene::from_ron_str(LEVEL, "level").unwrap()).unwrap();
    for _ in 0..8 {
        world.add_body(&body(&mut rng)).unwrap();
    }
    let mut recorder = Recorder::from_world(Vec::new(), &world).unwrap();
    let (mut made, mut kinds) = (Vec::new(), [0usize; 16]);
    for _ in 0..300 {
        let ask_after = asking.below(4);
        for i in 0..4 + rng.below(3) {
            if i == ask_after {
                unchecked += queries(&mut asking, &mut recorder, &world);
            }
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
    ((recorder.finish().unwrap(), made, kinds), unchecked)
}

#[test]
fn live_session_of_every_edit_and_query_kind_replays_bit_for_bit() {
    let ((bytes, made, kinds), unchecked) = session_with_unchecked(18);
    assert!(made.len() >= 1_000, "{} edits", made.len());
    for (tag, &count) in kinds.iter().enumerate() {
        assert!(count >= 20, "{}: {count} edits", Edit::NAMES[tag]);
    }
    let recording = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(recording.version(), VERSION_LIVE);
    assert_eq!(recording.steps(), 300);
    let read: Vec<Edit> = recording.edits().iter().map(|e| e.edit.clone()).collect();
    assert_eq!(read, made, "edits read back as made");
    let queries = recording.queries();
    assert_eq!(queries.len(), 4 * 300);
    for name in QueryCall::NAMES {
        let (mut asked, mut answered) = (0, 0);
        for q in queries.iter().filter(|q| q.call.name() == name) {
            asked += 1;
            answered += usize::from(match &q.call.answer {
                Answer::Hit(h) => h.is_some(),
                Answer::Hits(h) => !h.is_empty(),
                Answer::Bodies(b) => !b.is_empty(),
                Answer::ShapeHit(h) => h.is_some(),
            });
        }
        assert_eq!(asked, 300, "{name}");
        assert!(answered >= 50, "{name}: {answered} of 300 found something");
    }
    assert!(queries.iter().any(|q| q.call.predicate));
    assert_eq!(recording.unchecked_queries(), unchecked);
    assert!(unchecked > 100 && unchecked < 600, "{unchecked} unchecked");
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 300 }
    );
    let mut frames = 0;
    recording
        .detect(|frame, world| {
            assert_eq!(world.body_count(), recording.frame_ids(frame).len());
            frames += 1;
        })
        .unwrap();
    assert_eq!(
        frames, 301,
        "detection alone makes the edits and visits every frame"
    );
}

/// The one-ulp change of a recorded answer: a hit's `t`, the first of a list's, or a
/// handle's index.
fn tamper_answer(bytes: &[u8], at: usize, answer: &Answer) -> Option<Vec<u8>> {
    let word = match answer {
        Answer::Hit(Some(_)) | Answer::ShapeHit(Some(_)) => at + 4 + 8,
        Answer::Hits(h) if !h.is_empty() => at + 4 + 8,
        Answer::Bodies(b) if !b.is_empty() => at + 4,
        _ => return None,
    };
    let mut out = bytes.to_vec();
    let bits = u32::from_le_bytes(out[word..word + 4].try_into().unwrap()) + 1;
    out[word..word + 4].copy_from_slice(&bits.to_le_bytes());
    Some(out)
}

#[test]
fn one_ulp_change_of_a_query_answer_is_caught_naming_the_step_and_query() {
    let bytes = session(11).0;
    let recording = Recording::from_bytes(&bytes).unwrap();
    let mut caught = 0;
    for name in QueryCall::NAMES {
        let mut tried = 0;
        for q in recording.queries().iter().filter(|q| q.call.name() == name) {
            let unstored = matches!(
                q.call.query,
                Query::OverlapShape(None, _) | Query::CastShape(None, ..)
            );
            if q.call.predicate || unstored {
                continue;
            }
            let Some(tampered) = tamper_answer(&bytes, q.answer_offset, &q.call.answer) else {
                continue;
            };
            let changed = Recording::from_bytes(&tampered).unwrap();
            let verdict = changed.replay(|_| {}).unwrap();
            let Verdict::Diverged(d) = verdict else {
                panic!("{name} before step {}: a changed answer replayed", q.step)
            };
            let found = d.query.expect("a query divergence");
            assert_eq!((d.step, found.recorded.step), (q.step, q.step));
            assert_eq!(found.recorded.index, q.index);
            assert_eq!(found.recorded.call.name(), name);
            assert!(
                found.replayed.same_bits(&q.call.answer),
                "the replay answers as first recorded"
            );
            assert!(d.bodies.is_empty());
            caught += 1;
            tried += 1;
            if tried == 3 {
                break;
            }
        }
    }
    assert_eq!(
        caught, 12,
        "three changed answers of every query kind caught"
    );

    // A query whose filter had a predicate cannot be asked again (the closure is not
    // stored), so a change to its answer goes unseen, as documented.
    let with_predicate: Vec<_> = recording
        .queries()
        .iter()
        .filter(|q| q.call.predicate)
        .filter_map(|q| tamper_answer(&bytes, q.answer_offset, &q.call.answer))
        .take(3)
        .collect();
    assert_eq!(with_predicate.len(), 3);
    for tampered in with_predicate {
        let changed = Recording::from_bytes(&tampered).unwrap();
        assert_eq!(
            changed.replay(|_| {}).unwrap(),
            Verdict::Match { steps: 300 }
        );
    }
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

#[test]
fn version_2_live_sessions_still_replay() {
    // Written by the game-loop example (35 steps, platform targets and spawned balls)
    // before queries, whole states and snapshots were recorded.
    let committed = include_bytes!("../../../fixtures/recordings/live-v2-game-loop.rec");
    let recording = Recording::from_bytes(committed).unwrap();
    assert_eq!(recording.version(), VERSION_LIVE_V2);
    assert_eq!(recording.steps(), 35);
    assert!(recording.edits().len() > 35);
    assert!(recording.queries().is_empty());
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 35 }
    );
    let mut frames = 0;
    recording.detect(|_, _| frames += 1).unwrap();
    assert_eq!(frames, 36);
}

/// A world run to step 150 with contacts, warm-start impulses and sleepers in play.
fn mid_run_world(seed: u64) -> (World, SplitMix64) {
    let mut rng = SplitMix64::new(seed);
    let mut world = World::from_scene(&Scene::from_ron_str(LEVEL, "level").unwrap()).unwrap();
    for _ in 0..20 {
        let mut desc = body(&mut rng);
        desc.kind = BodyKind::Dynamic;
        world.add_body(&desc).unwrap();
    }
    for _ in 0..150 {
        world.step().unwrap();
    }
    (world, rng)
}

#[test]
fn recording_started_mid_run_replays_as_the_full_run() {
    let (mut world, mut rng) = mid_run_world(5);
    assert!(
        world.contacts().count() > 5,
        "a recording mid-run starts among contacts"
    );
    let mut full = World::restore(&world.snapshot()).unwrap();
    let mut recorder = Recorder::from_world(Vec::new(), &world).unwrap();
    let mut hashes = Vec::new();
    for step in 0..120 {
        if step % 10 == 0 {
            let e = edit(&mut rng, &world, 4);
            if recorder.apply(&mut world, &e).is_ok() {
                e.apply(&mut full).unwrap();
            }
        }
        world.step().unwrap();
        full.step().unwrap();
        recorder.record(&world).unwrap();
        hashes.push(full.state_hash());
    }
    let recording = Recording::from_bytes(&recorder.finish().unwrap()).unwrap();
    assert_eq!(recording.start_step(), 150);
    for (k, &h) in hashes.iter().enumerate() {
        assert_eq!(recording.hash(k + 1), h, "frame {}", k + 1);
    }
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 120 }
    );
}

#[test]
fn replay_from_a_keyframe_starts_there_and_matches_the_full_run() {
    let (mut world, mut rng) = mid_run_world(9);
    let mut recorder = Recorder::from_world(Vec::new(), &world).unwrap();
    recorder.set_keyframe_interval(50);
    for _ in 0..160 {
        let tag = [2, 3, 4, 6, 13][rng.below(5) as usize];
        let e = edit(&mut rng, &world, tag);
        // The plane refuses forces and impulses: a refused edit is not recorded.
        let _ = recorder.apply(&mut world, &e);
        world.step().unwrap();
        recorder.record(&world).unwrap();
    }
    let bytes = recorder.finish().unwrap();
    let recording = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(recording.keyframes().collect::<Vec<_>>(), [50, 100, 150]);
    assert_eq!(
        (
            recording.start_frame(49),
            recording.start_frame(120),
            recording.start_frame(150)
        ),
        (0, 100, 150)
    );
    let mut checked = Vec::new();
    let verdict = recording.replay_from(120, |k| checked.push(k)).unwrap();
    assert_eq!(verdict, Verdict::Match { steps: 60 });
    assert_eq!(
        checked,
        (101..=160).collect::<Vec<_>>(),
        "replayed from the keyframe at 100"
    );
    assert_eq!(
        recording.replay(|_| {}).unwrap(),
        Verdict::Match { steps: 160 }
    );

    // A change before the keyframe is found by the full replay, not by one that starts
    // after it; a change after it, by both.
    let impulse = |after: usize| {
        recording
            .edits()
            .iter()
            .find(|e| e.step > after && matches!(e.edit, Edit::ApplyImpulse(..)))
            .unwrap()
            .clone()
    };
    for (e, seen_from_keyframe) in [(impulse(20), false), (impulse(110), true)] {
        let mut tampered = bytes.clone();
        let at = e.offset + 1 + 8;
        let bits = u32::from_le_bytes(tampered[at..at + 4].try_into().unwrap()) ^ 0x0040_0000;
        tampered[at..at + 4].copy_from_slice(&bits.to_le_bytes());
        let changed = Recording::from_bytes(&tampered).unwrap();
        let Verdict::Diverged(d) = changed.replay(|_| {}).unwrap() else {
            panic!("a changed impulse before step {} replayed", e.step)
        };
        assert_eq!(d.step, e.step);
        let from_keyframe = changed.replay_from(100, |_| {}).unwrap();
        assert_eq!(
            !matches!(from_keyframe, Verdict::Match { .. }),
            seen_from_keyframe
        );
    }
    assert!(recording.replay_from(161, |_| {}).is_err());
}
