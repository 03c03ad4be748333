//! The `impact` binary end to end: run (table and JSON), bench (table and CSV), record,
//! replay (OK, tampered, corrupt, detect-only), export-mujoco, contacts, errors.

use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
        .display()
        .to_string()
}

fn impact(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn run_prints_a_summary_table() {
    let (ok, out, err) = impact(&["run", &fixture("column.ron"), "--steps", "20"]);
    assert!(ok, "{err}");
    for row in [
        "steps",
        "bodies",
        "candidate pairs",
        "ms/step solve_contacts",
        "final kinetic energy",
        "max penetration",
    ] {
        assert!(out.contains(row), "missing {row:?} in\n{out}");
    }
    assert!(
        out.lines()
            .any(|l| l.starts_with("steps") && l.trim_end().ends_with(" 20")),
        "{out}"
    );
}

#[test]
fn run_json_is_one_object_with_the_same_figures() {
    let (ok, out, err) = impact(&[
        "run",
        &fixture("detection_static.ron"),
        "--steps",
        "3",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps"], 3);
    assert_eq!(v["bodies"], 8000);
    let stages: Vec<&str> = v["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stages,
        ["broad_phase", "narrow_phase"],
        "a detection-only static scene"
    );
    assert_eq!(v["final_kinetic_energy"], 0.0);
    assert_eq!(v["state_hash"].as_str().unwrap().len(), 16);
}

#[test]
fn bench_writes_medians_as_csv() {
    let csv = std::env::temp_dir().join(format!("impact-bench-{}.csv", std::process::id()));
    let csv_arg = csv.display().to_string();
    let (ok, out, err) = impact(&[
        "bench",
        &fixture("column.ron"),
        &fixture("detection_static.ron"),
        "--steps",
        "5",
        "--csv",
        &csv_arg,
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("column") && out.contains("detection_static"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let _ = std::fs::remove_file(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].starts_with("scene,file,bodies,steps,median_step_ms,median_broad_phase_ms"));
    let static_row: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(static_row[2], "8000");
    assert!(static_row[4].parse::<f64>().unwrap() > 0.0);
    // The solver never ran on the static scene: its column is empty.
    assert_eq!(static_row[5 + 3], "");
}

/// RFC 4180: a field holding a comma or a quote is quoted, its quotes doubled; a
/// hand-joined line would split such a scene name into extra columns.
#[test]
fn bench_csv_quotes_a_scene_name_with_a_comma_and_a_quote() {
    let name = r#"boxes, "stacked" high"#;
    let scene = temp("quoted.ron");
    std::fs::write(
        &scene,
        format!(
            "Scene(name: {name:?}, dt: 0.01, steps: 2, broad_phase: BruteForce, \
             bodies: [Body(shape: Sphere(radius: 0.5))])"
        ),
    )
    .unwrap();
    let csv_file = temp("quoted.csv");
    let (ok, _, err) = impact(&["bench", &arg(&scene), "--csv", &arg(&csv_file)]);
    let text = std::fs::read_to_string(&csv_file);
    let _ = std::fs::remove_file(&scene);
    let _ = std::fs::remove_file(&csv_file);
    assert!(ok, "{err}");
    let text = text.unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 1, "{text}");
    assert_eq!(rows[0].len(), header.len(), "{text}");
    assert_eq!(&rows[0][0], name);
    assert_eq!(&rows[0][1], arg(&scene));
    assert_eq!(&rows[0][2], "1");
    assert_eq!(&rows[0][3], "2");
    assert!(rows[0][4].parse::<f64>().unwrap() > 0.0, "{text}");
}

#[test]
fn bad_scenes_fail_with_a_located_message() {
    let path = std::env::temp_dir().join(format!("impact-bad-{}.ron", std::process::id()));
    std::fs::write(&path, "Scene(\n    dt: 0.01,\n    steps: ten,\n)").unwrap();
    let (ok, _, err) = impact(&["run", &path.display().to_string()]);
    let _ = std::fs::remove_file(&path);
    assert!(!ok);
    assert!(err.contains(&format!("{}:3:", path.display())), "{err}");
    let (ok, _, err) = impact(&["run", "/nonexistent/scene.ron"]);
    assert!(!ok && err.contains("/nonexistent/scene.ron"), "{err}");
}

#[test]
fn a_step_that_overflows_fails_naming_the_step_body_and_field() {
    // Finite, valid values whose first step overflows: the largest position, moving on.
    let path = temp("overflow.ron");
    std::fs::write(
        &path,
        "Scene(dt: 0.5, steps: 5, broad_phase: BruteForce, bodies: [
            Body(shape: Sphere(radius: 1.0)),
            Body(shape: Sphere(radius: 1.0), position: (3.0e38, 0.0, 0.0), velocity: (3.0e38, 0.0, 0.0))])",
    )
    .unwrap();
    let (ok, _, err) = impact(&["run", &arg(&path)]);
    let _ = std::fs::remove_file(&path);
    assert!(!ok);
    assert_eq!(err.trim_end(), "impact: step 1: body 1: position is inf");
}

/// A scratch file name unique to this test process and `tag`.
fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("impact-cli-{}-{tag}", std::process::id()))
}

fn arg(path: &std::path::Path) -> String {
    path.display().to_string()
}

/// Records `steps` steps of a fixture; returns the file.
fn record(scene: &str, steps: u32, tag: &str) -> PathBuf {
    let file = temp(tag);
    let steps = steps.to_string();
    let (ok, _, err) = impact(&[
        "run",
        &fixture(scene),
        "--steps",
        &steps,
        "--record",
        &arg(&file),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains(&format!("recorded {steps} steps to")), "{err}");
    file
}

#[test]
fn record_then_replay_reports_ok() {
    let file = record("mixed_shapes.ron", 40, "ok.rec");
    let rec = impact_sim::record::Recording::load(&file).unwrap();
    assert_eq!(rec.steps(), 40);
    let (ok, out, err) = impact(&["replay", &arg(&file)]);
    let _ = std::fs::remove_file(&file);
    assert!(ok, "{out}{err}");
    assert!(out.starts_with("OK: 40 steps of"), "{out}");
}

#[test]
fn replay_of_a_tampered_recording_names_the_step_and_body_and_fails() {
    let file = record("column.ron", 30, "tampered.rec");
    let rec = impact_sim::record::Recording::load(&file).unwrap();
    let mut bytes = std::fs::read(&file).unwrap();
    // Lowest mantissa bit of body 4's position.x after step 17.
    bytes[rec.pose_offset(17, 4)] ^= 1;
    std::fs::write(&file, &bytes).unwrap();
    let (ok, out, err) = impact(&["replay", &arg(&file)]);
    let _ = std::fs::remove_file(&file);
    assert!(!ok, "a tampered recording replayed OK:\n{out}");
    assert!(out.starts_with("DIFFERS at step 17:"), "{out}");
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{out}");
    assert!(rows[0].contains("body      4  position.x"), "{out}");
    assert!(err.contains("differs from step 17"), "{err}");
}

#[test]
fn replay_of_truncated_or_foreign_files_is_a_clear_error() {
    let file = record("column.ron", 10, "cut.rec");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 100]).unwrap();
    let (ok, _, err) = impact(&["replay", &arg(&file)]);
    assert!(!ok && err.contains("truncated recording"), "{err}");
    let mut version = bytes.clone();
    version[8] = 2;
    std::fs::write(&file, &version).unwrap();
    let (ok, _, err) = impact(&["replay", &arg(&file), "--detect-only"]);
    assert!(!ok && err.contains("format version 2"), "{err}");
    let _ = std::fs::remove_file(&file);
    let (ok, _, err) = impact(&["replay", &fixture("column.ron")]);
    assert!(!ok && err.contains("not an impact recording"), "{err}");
    for (_, _, err) in [
        impact(&["replay", &arg(&file)]),
        impact(&["replay", &fixture("column.ron")]),
    ] {
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn replay_detect_only_prints_pairs_and_contacts_per_step() {
    let file = record("column.ron", 5, "detect.rec");
    let (ok, out, err) = impact(&["replay", &arg(&file), "--detect-only"]);
    assert!(ok, "{err}");
    let rows: Vec<&str> = out.lines().collect();
    assert!(rows[0].contains("candidates") && rows[0].contains("touching"));
    assert_eq!(rows.len(), 1 + 6, "a row per frame 0..=5:\n{out}");
    // The column of 10 boxes rests on the ground: 10 touching pairs in every frame.
    for row in &rows[1..] {
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cells[3], "10", "{row}");
    }
    let (ok, out, err) = impact(&["replay", &arg(&file), "--detect-only", "--json"]);
    let _ = std::fs::remove_file(&file);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 6);
    let pairs = frames[0]["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 10);
    assert_eq!((&pairs[0]["a"], &pairs[0]["b"]), (&0.into(), &1.into()));
    assert!(pairs[0]["touching_points"].as_u64().unwrap() >= 1);
}

/// `impact export-mujoco INPUT -o OUT EXTRA...`, read back.
fn export(input: &str, out: &std::path::Path, extra: &[&str]) -> impact_xcheck::XcheckScene {
    let out_arg = arg(out);
    let mut args = vec!["export-mujoco", input, "-o", &out_arg];
    args.extend_from_slice(extra);
    let (ok, _, err) = impact(&args);
    assert!(ok, "{err}");
    impact_xcheck::XcheckScene::from_json(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn export_mujoco_takes_a_scene_or_a_recording_by_content() {
    use impact_xcheck::ShapeSpec;
    let file = record("mixed_shapes.ron", 12, "export.rec");
    // A recording under a misleading name: the magic decides, not the extension.
    let renamed = temp("export.ron");
    std::fs::rename(&file, &renamed).unwrap();
    let out = temp("export.json");
    let doc = export(&arg(&renamed), &out, &[]);
    let rec = impact_sim::record::Recording::load(&renamed).unwrap();
    assert_eq!(doc.frames.len(), 13, "every recorded frame");
    // Bodies in order (the ground is a static box here, so a body): the recorded poses.
    assert!(doc.ground.is_none());
    assert_eq!(doc.bodies.len(), rec.body_count());
    let p = rec.pose(12, 1).unwrap();
    assert_eq!(doc.frames[12][1][1], p.translation.y as f64);
    assert_eq!(doc.frames[12][1][3], p.rotation.w as f64);
    assert!(doc
        .bodies
        .iter()
        .any(|b| matches!(b.shape, ShapeSpec::Convex { .. })));

    // The scene itself, simulated: frame 0 is the initial state, then one per step, so
    // it matches the recording frame for frame.
    assert_eq!(
        export(&fixture("mixed_shapes.ron"), &out, &["--frames", "13"]),
        doc
    );
    let (ok, _, err) = impact(&["export-mujoco", &arg(&out), "-o", &arg(&out)]);
    assert!(!ok && err.contains(&arg(&out)), "JSON is neither: {err}");

    // A plane becomes the ground, and the bodies after it move down one index.
    let plane = temp("plane.ron");
    std::fs::write(
        &plane,
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Gravity(0.0, -9.81, 0.0)],
         bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
                  Body(shape: Sphere(radius: 0.5), position: (0.0, 2.0, 0.0))])",
    )
    .unwrap();
    let doc = export(&arg(&plane), &out, &["--frames", "3"]);
    assert_eq!(doc.ground.unwrap().normal, [0.0, 1.0, 0.0]);
    assert_eq!((doc.bodies.len(), doc.frames.len()), (1, 3));
    assert_eq!(doc.frames[0][0][1], 2.0);
    assert!(doc.frames[2][0][1] < doc.frames[1][0][1], "falling");
    let _ = std::fs::remove_file(&plane);
    let _ = std::fs::remove_file(&renamed);
    let _ = std::fs::remove_file(&out);
}

/// A scene written by hand (not by `export-mujoco`): z up, a resting cube, a ball on
/// it, a capsule lying on the ground, a convex tetrahedron in the air.
const HAND_WRITTEN: &str = r#"{
  "format": "xcheck-scene/1",
  "ground": {"normal": [0, 0, 2], "offset": 0},
  "bodies": [
    {"name": "cube", "shape": {"type": "box", "half_extents": [0.5, 0.5, 0.5]}},
    {"name": "ball", "shape": {"type": "sphere", "radius": 0.25}},
    {"name": "rod", "shape": {"type": "capsule", "radius": 0.1, "a": [-0.5, 0, 0], "b": [0.5, 0, 0]}},
    {"shape": {"type": "convex", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}}
  ],
  "frames": [
    [[0, 0, 0.499, 1, 0, 0, 0], [0, 0, 1.24, 1, 0, 0, 0], [3, 0, 0.09, 1, 0, 0, 0], [0, 5, 3, 1, 0, 0, 0]],
    [[0, 0, 0.6, 1, 0, 0, 0], [0, 0, 1.36, 1, 0, 0, 0], [3, 0, 0.2, 0.7071068, 0, 0, 0.7071068], [0, 5, -0.01, 1, 0, 0, 0]]
  ]
}"#;

#[test]
fn contacts_reads_scenes_it_did_not_write_and_matches_the_library() {
    use impact_xcheck::{detect, XcheckResult, XcheckScene};
    let input = temp("hand.json");
    let out = temp("hand.result.json");
    std::fs::write(&input, HAND_WRITTEN).unwrap();
    let xcheck_fixture =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/xcheck/mixed.json");
    for scene in [input.clone(), xcheck_fixture] {
        let (ok, _, err) = impact(&["contacts", &arg(&scene), "-o", &arg(&out)]);
        assert!(ok, "{err}");
        let ours = XcheckResult::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let text = std::fs::read_to_string(&scene).unwrap();
        assert_eq!(
            ours,
            detect(&XcheckScene::from_json(&text).unwrap()).unwrap()
        );
    }
    let ours = XcheckResult::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(ours.frames.iter().any(|f| !f.pairs.is_empty()));
    // The hand-written frames: cube–ground (4), ball–cube (1), rod–ground (2); then
    // only the tetrahedron's face sunk 0.01 into the ground (its 3 vertices).
    let (ok, _, err) = impact(&["contacts", &arg(&input), "-o", &arg(&out)]);
    assert!(ok, "{err}");
    let hand = XcheckResult::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let pairs = |f: usize| -> Vec<(i64, i64, u64)> {
        hand.frames[f]
            .pairs
            .iter()
            .map(|p| (p.a, p.b, p.contacts))
            .collect()
    };
    assert_eq!(pairs(0), [(-1, 0, 4), (-1, 2, 2), (0, 1, 1)]);
    assert_eq!(pairs(1), [(-1, 3, 3)]);
    std::fs::write(
        &input,
        HAND_WRITTEN.replace("xcheck-scene/1", "xcheck-scene/3"),
    )
    .unwrap();
    let (ok, _, err) = impact(&["contacts", &arg(&input), "-o", &arg(&out)]);
    assert!(!ok && err.contains("xcheck-scene/3"), "{err}");
    let _ = std::fs::remove_file(&input);
    let _ = std::fs::remove_file(&out);
}

/// A live session written through the library: balls dropped on a plane, an impulse and
/// a ray cast before every step, a keyframe every 10 steps.
fn live_session(tag: &str) -> (PathBuf, impact_sim::record::Recording) {
    use impact_sim::record::{Edit, Recorder, Recording};
    use impact_sim::scene::{BodyDesc, Scene, ShapeDesc};
    let scene = Scene::from_ron_str(
        "Scene(dt: 0.01, steps: 0, broad_phase: DynamicBvh,
            effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
            bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)])",
        "inline",
    )
    .unwrap();
    let mut world = impact_sim::World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::from_world(Vec::new(), &world).unwrap();
    recorder.set_keyframe_interval(10);
    for step in 0..30u32 {
        if step % 5 == 0 {
            let at = glam::Vec3::new(step as f32 * 0.3, 0.6, 0.0);
            let ball = BodyDesc::new(ShapeDesc::Sphere { radius: 0.5 }, at);
            recorder
                .apply(&mut world, &Edit::AddBody(Box::new(ball)))
                .unwrap();
        }
        let ray = impact_narrow::Ray::new(glam::Vec3::new(0.0, 5.0, 0.0), -glam::Vec3::Y);
        let filter = impact_sim::QueryFilter::default();
        recorder.cast_ray(&world, &ray, 10.0, &filter).unwrap();
        world.step().unwrap();
        recorder.record(&world).unwrap();
    }
    let bytes = recorder.finish().unwrap();
    let file = temp(tag);
    std::fs::write(&file, &bytes).unwrap();
    (file, Recording::from_bytes(&bytes).unwrap())
}

#[test]
fn replay_of_a_live_session_checks_queries_and_starts_from_a_keyframe() {
    let (file, rec) = live_session("live.rec");
    let (ok, out, err) = impact(&["replay", &arg(&file)]);
    assert!(ok, "{out}{err}");
    assert!(
        out.starts_with("OK: 30 steps of 1 bodies with 6 edits and 30 queries replayed"),
        "{out}"
    );
    let (ok, out, err) = impact(&["replay", &arg(&file), "--from-step", "25"]);
    assert!(ok, "{out}{err}");
    assert!(
        out.starts_with("OK: 10 steps") && out.contains("from the keyframe at step 20"),
        "{out}"
    );
    let (ok, out, err) = impact(&["replay", &arg(&file), "--from-step", "31"]);
    assert!(
        !ok && err.contains("the recording has 30 steps"),
        "{out}{err}"
    );

    // The 8th ray's hit `t`, one ulp further.
    let q = &rec.queries()[7];
    let mut bytes = std::fs::read(&file).unwrap();
    let at = q.answer_offset + 4 + 8;
    let bits = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) + 1;
    bytes[at..at + 4].copy_from_slice(&bits.to_le_bytes());
    std::fs::write(&file, &bytes).unwrap();
    let (ok, out, err) = impact(&["replay", &arg(&file)]);
    let _ = std::fs::remove_file(&file);
    assert!(!ok, "a changed answer replayed OK:\n{out}");
    let first = format!(
        "DIFFERS at query {} before step {}: cast_ray",
        q.index, q.step
    );
    assert!(out.starts_with(&first), "{out}");
    assert!(
        out.contains("recorded  body") && out.contains("replayed  body"),
        "{out}"
    );
    assert!(
        err.contains(&format!("differs from step {}", q.step)),
        "{err}"
    );
}

#[test]
fn replay_detect_only_reads_live_sessions() {
    let (file, rec) = live_session("live-detect.rec");
    let (ok, out, err) = impact(&["replay", &arg(&file), "--detect-only"]);
    let _ = std::fs::remove_file(&file);
    assert!(ok, "{err}");
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 31, "a row per frame 0..=30:\n{out}");
    // Frame k holds the balls added before step k, each over the plane; they are
    // 0.3 · 5 m apart, further than their diameter, so at most each touches the plane.
    for (frame, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split_whitespace().collect();
        let balls = rec.frame_ids(frame).len() - 1;
        assert_eq!(cells[0], frame.to_string(), "{row}");
        assert!(
            cells[3].parse::<usize>().unwrap() <= balls,
            "frame {frame}: {row}"
        );
    }
    let last: Vec<&str> = rows[30].split_whitespace().collect();
    assert!(
        last[3] != "0",
        "the first balls have landed by step 30: {}",
        rows[30]
    );
    let v2 = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/recordings/live-v2-game-loop.rec");
    let (ok, out, err) = impact(&["replay", &arg(&v2), "--detect-only"]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 1 + 36, "{out}");
    let (ok, out, err) = impact(&["replay", &arg(&v2)]);
    assert!(ok && out.starts_with("OK: 35 steps"), "{out}{err}");
}
