//! Determinism, golden state hashes, and recordings: record → replay round trips,
//! tampered and corrupt files, NaN states, and detection-only replays.

use glam::Vec3;
use impact_narrow::Pose;
use impact_sim::record::{Divergence, RecordError, Recorder, Recording, Verdict, END_MAGIC, MAGIC};
use impact_sim::scene::Scene;
use impact_sim::{World, WorldError};
use std::path::PathBuf;

mod common;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
}

fn hash_sequence(scene: &Scene, steps: usize) -> Vec<u64> {
    let mut world = World::from_scene(scene).unwrap();
    let mut hashes = vec![world.checked_state_hash().unwrap()];
    for _ in 0..steps {
        world.step().unwrap();
        hashes.push(world.checked_state_hash().unwrap());
    }
    hashes
}

#[test]
fn two_runs_of_every_fixture_scene_give_identical_hash_sequences() {
    let paths = common::fixture_scene_paths();
    assert!(paths.len() >= 10, "{paths:?}");
    for path in paths {
        let scene = Scene::load(&path).unwrap();
        let bodies = scene.resolve().unwrap().len();
        // Few steps for the stress scenes keep the test a few seconds in release; the
        // small scenes run long enough to pile up and touch.
        let steps = match bodies {
            0..=2_000 => 120,
            2_001..=20_000 => 10,
            _ => 4,
        };
        let (a, b) = (hash_sequence(&scene, steps), hash_sequence(&scene, steps));
        assert_eq!(a, b, "{}", path.display());
        assert!(
            a.windows(2).any(|w| w[0] != w[1]) || scene.effects.is_empty(),
            "{}: a scene with effects changes its state",
            path.display()
        );
    }
}

/// Pinned state hashes: (fixture, steps taken, hash after them).
///
/// They change legitimately whenever a change alters any simulated bit (the solver, the
/// contact manifolds, integration, the scene files, glam's float code); the
/// detection-only scene depends only on integration. After such a change, check the
/// simulation still behaves (the other tests) and regenerate each row with
/// `cargo run --release --bin impact -- run fixtures/scenes/<fixture> --steps <steps> --json`
/// (its `state_hash`). A change that should not alter the simulation (refactoring,
/// speed) must leave them as they are.
const GOLDEN: [(&str, u32, u64); 3] = [
    ("detection_only.ron", 100, 0xe969_8c28_d1fa_9f9d),
    ("pyramid.ron", 100, 0x617a_8ae7_219f_4d3c),
    ("mixed_shapes.ron", 100, 0x2a9c_fb9d_afbf_8121),
];

#[test]
fn golden_state_hashes() {
    for (name, steps, expected) in GOLDEN {
        let scene = Scene::load(fixture(name)).unwrap();
        let hash = *hash_sequence(&scene, steps as usize).last().unwrap();
        assert_eq!(
            hash, expected,
            "{name} after {steps} steps: {hash:#018x} (see GOLDEN for when to regenerate)"
        );
    }
}

const SCENE: &str = r#"Scene(name: "drop", dt: 0.016666668, substeps: 4, steps: 60,
    broad_phase: SweepAndPrune,
    effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
    bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
    generators: [Rain(body: Body(shape: Box(half_extents: (0.3, 0.2, 0.4))), count: 30,
        min: (-2.0, 0.5, -2.0), max: (2.0, 4.0, 2.0), seed: 3, random_rotation: true),
        Rain(body: Body(shape: Capsule(half_height: 0.3, radius: 0.2)), count: 10,
        min: (-2.0, 0.5, -2.0), max: (2.0, 4.0, 2.0), seed: 4, random_rotation: true)])"#;

fn record(text: &str, steps: usize) -> (Vec<u8>, World) {
    let scene = Scene::from_ron_str(text, "inline").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(Vec::new(), &scene, &world).unwrap();
    for _ in 0..steps {
        world.step().unwrap();
        recorder.record(&world).unwrap();
    }
    (recorder.finish().unwrap(), world)
}

#[test]
fn record_then_replay_is_ok_and_holds_every_step() {
    let (bytes, world) = record(SCENE, 60);
    let scene = Scene::from_ron_str(SCENE, "inline").unwrap();
    assert_eq!(
        bytes.len(),
        Recording::file_size(&scene.to_ron_string(), 41, 60)
    );
    let rec = Recording::from_bytes(&bytes).unwrap();
    assert_eq!((rec.body_count(), rec.steps()), (41, 60));
    assert_eq!(rec.scene(), &scene);
    assert_eq!(rec.hash(60), world.state_hash());
    for (i, (_, body)) in world.bodies().enumerate() {
        assert_eq!(rec.pose(60, i).unwrap(), body.pose());
    }
    let mut seen = Vec::new();
    assert_eq!(
        rec.replay(|step| seen.push(step)).unwrap(),
        Verdict::Match { steps: 60 }
    );
    assert_eq!(seen, (1..=60).collect::<Vec<_>>());
}

#[test]
fn a_flipped_pose_bit_is_reported_with_its_step_and_body() {
    let (mut bytes, _) = record(SCENE, 30);
    let rec = Recording::from_bytes(&bytes).unwrap();
    // Lowest mantissa bit of body 17's rotation.z after step 12.
    bytes[rec.pose_offset(12, 17) + 5 * 4] ^= 1;
    let d = divergence(&bytes);
    assert_eq!(d.step, 12);
    assert_eq!(d.recorded_hash, d.replayed_hash, "the hash was not touched");
    assert_eq!(d.bodies.len(), 1);
    assert_eq!(d.bodies[0].body.index(), 17);
    let f = d.bodies[0].fields[..].to_vec();
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].field, "rotation.z");
    assert_eq!(f[0].recorded.to_bits() ^ f[0].replayed.to_bits(), 1);
}

#[test]
fn a_flipped_hash_bit_is_a_hash_difference_with_identical_poses() {
    let (mut bytes, _) = record(SCENE, 10);
    let rec = Recording::from_bytes(&bytes).unwrap();
    bytes[rec.pose_offset(7, 0) - 8] ^= 0x80; // step 7's hash
    let d = divergence(&bytes);
    assert_eq!((d.step, d.bodies.len()), (7, 0));
    assert_ne!(d.recorded_hash, d.replayed_hash);
}

#[test]
fn a_changed_scene_diverges_at_the_first_step_it_affects() {
    let (bytes, _) = record(SCENE, 20);
    let rec = Recording::from_bytes(&bytes).unwrap();
    let ron = rec.scene_ron();
    // Same initial state, other friction: the recording's own scene text is replaced.
    let changed = ron.replace("Friction(0.5)", "Friction(0.4)");
    assert_ne!(changed, ron);
    let mut edited = bytes[..16].to_vec();
    edited.extend_from_slice(&(changed.len() as u32).to_le_bytes());
    edited.extend_from_slice(changed.as_bytes());
    edited.extend_from_slice(&bytes[20 + ron.len()..]);
    let d = divergence(&edited);
    assert!(d.step >= 1 && !d.bodies.is_empty(), "{d:?}");
}

fn divergence(bytes: &[u8]) -> Divergence {
    match Recording::from_bytes(bytes)
        .unwrap()
        .replay(|_| {})
        .unwrap()
    {
        Verdict::Diverged(d) => d,
        Verdict::Match { .. } => panic!("a changed recording replayed OK"),
    }
}

fn format_error(bytes: &[u8]) -> String {
    match Recording::from_bytes(bytes) {
        Err(RecordError::Format(m)) => m,
        other => panic!("expected a format error, got {other:?}"),
    }
}

#[test]
fn truncated_and_corrupt_files_are_clear_errors() {
    let (bytes, _) = record(SCENE, 5);
    assert!(format_error(b"").contains("not an impact recording"));
    assert!(format_error(b"{\"format\": 1}").contains("not an impact recording"));
    let mut version = bytes.clone();
    version[8] = 9;
    assert!(format_error(&version).contains("version 9"));
    // Cut inside the header, the scene or the initial state: truncated, partial or not.
    for cut in [10, 30, 900] {
        let m = format_error(&bytes[..cut]);
        assert!(m.starts_with("truncated recording"), "cut at {cut}: {m}");
        assert!(Recording::from_bytes_partial(&bytes[..cut]).is_err());
    }
    // Cut inside a step or the marker: unfinished, with the complete steps counted.
    for (cut, complete) in [(bytes.len() - 100, 4), (bytes.len() - 3, 5)] {
        let err = Recording::from_bytes(&bytes[..cut]).unwrap_err();
        assert!(
            matches!(err, RecordError::Unfinished { steps, bodies: 41 } if steps == complete),
            "cut at {cut}: {err:?}"
        );
        assert!(err.to_string().starts_with("truncated recording"), "{err}");
    }
    // A step count that does not match the steps present.
    let mut count = bytes.clone();
    let last = count.len() - 8;
    count[last] = 4;
    assert!(format_error(&count).contains("end marker says 4 steps"));
    assert_eq!(&bytes[bytes.len() - 16..bytes.len() - 8], &END_MAGIC);
    // An exponent bit set to all ones: infinity, which no recorder writes.
    let mut inf = bytes.clone();
    let rec = Recording::from_bytes(&bytes).unwrap();
    let at = rec.pose_offset(3, 2);
    inf[at..at + 4].copy_from_slice(&f32::INFINITY.to_bits().to_le_bytes());
    let m = format_error(&inf);
    assert!(
        m.contains("frame 3, body 2") && m.contains("non-finite"),
        "{m}"
    );
    // A scene that no longer parses is named as the recorded scene's error.
    let mut scene = bytes.clone();
    scene[20] = b'{';
    assert!(matches!(
        Recording::from_bytes(&scene),
        Err(RecordError::Scene(_))
    ));
    assert!(bytes.starts_with(&MAGIC));
}

/// Every prefix of a recording, as a killed recorder leaves it, reads up to its last
/// complete step, and those steps are the finished recording's, bit for bit.
#[test]
fn every_prefix_of_a_recording_reads_up_to_its_last_complete_step() {
    let (bytes, _) = record(SCENE, 6);
    let full = Recording::from_bytes(&bytes).unwrap();
    assert!(full.is_finished());
    let header = full.pose_offset(1, 0) - 8;
    let record = full.pose_offset(2, 0) - full.pose_offset(1, 0);
    for cut in header..bytes.len() {
        let rec = Recording::from_bytes_partial(&bytes[..cut]).unwrap();
        let complete = ((cut - header) / record).min(6);
        assert_eq!(rec.steps(), complete, "cut at {cut}");
        assert!(!rec.is_finished());
        for frame in 0..=complete {
            assert_eq!(rec.hash(frame), full.hash(frame));
            assert_eq!(rec.frame(frame), full.frame(frame));
        }
    }
    for cut in [header, header + 3 * record + 17] {
        let rec = Recording::from_bytes_partial(&bytes[..cut]).unwrap();
        assert_eq!(
            rec.replay(|_| {}).unwrap(),
            Verdict::Match { steps: rec.steps() }
        );
    }
    let finished = Recording::from_bytes_partial(&bytes).unwrap();
    assert!(finished.is_finished() && finished.steps() == 6);
}

/// The recorder hands every step to the file as it is recorded, so a killed process
/// loses none: the writer sees a flush per step (or per `k` steps when asked).
#[test]
fn the_recorder_flushes_every_step_unless_told_otherwise() {
    struct Flushes(Vec<usize>, usize);
    impl std::io::Write for Flushes {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.1 += buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.0.push(self.1);
            Ok(())
        }
    }
    let scene = Scene::from_ron_str(SCENE, "inline").unwrap();
    for (k, expected) in [(1, 1 + 6 + 1), (3, 1 + 2 + 1), (0, 1 + 1)] {
        let mut world = World::from_scene(&scene).unwrap();
        let mut recorder = Recorder::new(Flushes(Vec::new(), 0), &scene, &world).unwrap();
        recorder.set_flush_interval(k);
        for _ in 0..6 {
            world.step().unwrap();
            recorder.record(&world).unwrap();
        }
        let out = recorder.finish().unwrap();
        assert_eq!(out.0.len(), expected, "k = {k}: flushed at {:?}", out.0);
        // Each flush leaves whole steps: the header, then a multiple of the step record.
        let steps = out.0[0]..out.1 - 16;
        assert_eq!(steps.len() % (8 + 41 * 28), 0);
        for at in &out.0[1..out.0.len() - 1] {
            assert_eq!((at - out.0[0]) % (8 + 41 * 28), 0, "k = {k}");
        }
    }
}

#[test]
fn a_step_that_overflows_stops_naming_the_body_and_records_nothing() {
    let scene = Scene::from_ron_str(SCENE, "inline").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(Vec::new(), &scene, &world).unwrap();
    world.step().unwrap();
    recorder.record(&world).unwrap();
    let id = world.handle(5).unwrap();
    // A NaN never enters through the API...
    let nan = Pose {
        translation: Vec3::new(0.0, f32::NAN, 0.0),
        rotation: glam::Quat::IDENTITY,
    };
    assert!(matches!(
        world.set_pose(id, nan),
        Err(WorldError::NonFiniteInput {
            field: "position",
            ..
        })
    ));
    // ...but finite inputs can overflow in a step: the largest speed, pushed further.
    world
        .set_pose(id, Pose::from_translation(Vec3::new(0.0, 1000.0, 0.0)))
        .unwrap();
    world
        .set_velocity(id, Vec3::new(f32::MAX, 0.0, 0.0), Vec3::ZERO)
        .unwrap();
    world
        .apply_force(id, Vec3::new(f32::MAX, 0.0, 0.0))
        .unwrap();
    let before = world.state_hash();
    let err = world.step().unwrap_err();
    assert_eq!(
        err,
        WorldError::NonFinite {
            step: 2,
            body: id,
            field: "linear velocity",
            value: f32::INFINITY
        }
    );
    assert_eq!(err.to_string(), "step 2: body 5: linear velocity is inf");
    // Nothing of the failed step was written, and nothing non-finite is held.
    assert_eq!(world.steps(), 1);
    assert_eq!(world.state_hash(), before);
    assert!(world.checked_state_hash().is_ok());
    assert!(matches!(
        recorder.record(&world),
        Err(RecordError::WorldChanged { step: 2, .. })
    ));
    assert_eq!(recorder.steps(), 1);
    let rec = Recording::from_bytes(&recorder.finish().unwrap()).unwrap();
    assert_eq!(rec.steps(), 1);
}

#[test]
fn a_stepped_world_cannot_start_a_recording() {
    let scene = Scene::from_ron_str(SCENE, "inline").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    world.step().unwrap();
    assert!(matches!(
        Recorder::new(Vec::new(), &scene, &world),
        Err(RecordError::NotFresh { steps: 1 })
    ));
}

/// The contacts of detection alone on frame `k` are the ones step `k + 1` of the
/// simulation computed: detection runs the same narrow phase on the same poses, contact
/// recycling included (no fixture here sleeps).
#[test]
fn detect_only_replay_finds_the_contacts_the_simulation_found() {
    let scene = Scene::from_ron_str(SCENE, "inline").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(Vec::new(), &scene, &world).unwrap();
    let mut simulated = Vec::new();
    for _ in 0..60 {
        world.step().unwrap();
        recorder.record(&world).unwrap();
        simulated.push(contact_summary(&world));
    }
    let rec = Recording::from_bytes(&recorder.finish().unwrap()).unwrap();
    let mut detected = Vec::new();
    rec.detect(|frame, w| {
        assert_eq!(w.steps(), 0, "detection does not step");
        detected.push((frame, contact_summary(w)));
    })
    .unwrap();
    assert_eq!(detected.len(), 61);
    let touching: usize = simulated.iter().map(|s| s.len()).sum();
    assert!(touching > 100, "the boxes land: {touching} manifolds");
    for (frame, contacts) in &detected[..60] {
        assert_eq!(contacts, &simulated[*frame], "frame {frame}");
    }
}

/// Each manifold's pair and its points' distances and positions, as bits.
fn contact_summary(world: &World) -> Vec<(u32, u32, Vec<[u32; 4]>)> {
    world
        .contacts()
        .map(|(a, b, m)| {
            let points = m
                .points
                .iter()
                .map(|p| {
                    let q = p.point;
                    [p.distance, q.x, q.y, q.z].map(f32::to_bits)
                })
                .collect();
            (a.index(), b.index(), points)
        })
        .collect()
}
