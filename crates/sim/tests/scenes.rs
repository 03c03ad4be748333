//! Scene loading: every fixture parses, generators make the counts the issue names, and
//! bad input is a located, named error rather than a panic.

use impact_sim::scene::{BodyError, BodyKind, Scene, SceneError};
use impact_sim::WorldError;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
}

fn dynamic_count(scene: &Scene) -> usize {
    scene
        .resolve()
        .unwrap()
        .iter()
        .filter(|b| b.kind == BodyKind::Dynamic)
        .count()
}

#[test]
fn every_fixture_parses_and_round_trips() {
    let dir = fixture("");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "fixtures: {names:?}");
    for path in names {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let again = Scene::from_ron_str(&scene.to_ron_string(), "round trip").unwrap();
        assert_eq!(scene, again, "{}", path.display());
    }
}

#[test]
fn generators_make_the_named_counts() {
    let count = |f: &str| dynamic_count(&Scene::load(fixture(f)).unwrap());
    assert_eq!(count("falling_boxes.ron"), 1000);
    assert_eq!(count("column.ron"), 10);
    assert_eq!(count("pyramid.ron"), 210);
    assert_eq!(count("large_pyramid.ron"), 5050);
    assert_eq!(count("stress_10k.ron"), 10_000);
    assert_eq!(count("stress_100k.ron"), 100_000);
    assert_eq!(count("heavy_heap.ron"), 400);
    assert_eq!(count("heavy_on_light.ron"), 9);
}

#[test]
fn pyramid_boxes_touch_and_rows_are_centred() {
    let scene = Scene::load(fixture("pyramid.ron")).unwrap();
    let bodies = scene.resolve().unwrap();
    let boxes: Vec<_> = bodies
        .iter()
        .filter(|b| b.kind == BodyKind::Dynamic)
        .collect();
    // Bottom row: 20 cubes resting on y = 0, centres one metre apart.
    assert_eq!(boxes[0].position.y, 0.5);
    assert_eq!(boxes[1].position.x - boxes[0].position.x, 1.0);
    // The top cube sits on the axis, 19.5 m up.
    let top = boxes.last().unwrap();
    assert_eq!((top.position.x, top.position.y), (0.0, 19.5));
}

#[test]
fn rain_is_seeded_and_inside_its_box() {
    let text = |seed: u64| {
        format!(
            "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, generators: [Rain(body: Body(shape: Sphere(radius: 0.1)), count: 100, min: (0.0, 1.0, 2.0), max: (1.0, 2.0, 3.0), seed: {seed})])"
        )
    };
    let a = Scene::from_ron_str(&text(5), "a")
        .unwrap()
        .resolve()
        .unwrap();
    let b = Scene::from_ron_str(&text(5), "b")
        .unwrap()
        .resolve()
        .unwrap();
    let c = Scene::from_ron_str(&text(6), "c")
        .unwrap()
        .resolve()
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    for body in &a {
        let p = body.position;
        assert!(
            (0.0..=1.0).contains(&p.x) && (1.0..=2.0).contains(&p.y) && (2.0..=3.0).contains(&p.z)
        );
    }
}

#[test]
fn heap_is_seeded_mixed_within_its_ranges_and_starts_apart() {
    use impact_sim::scene::{MassDesc, ShapeDesc};
    let text = |seed: u64, count: u32, columns: &str, size: &str| {
        format!(
            "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, generators: [Heap(count: {count}, origin: (1.0, 0.0, -2.0), columns: {columns}, size: {size}, density: (200.0, 3000.0), seed: {seed})])"
        )
    };
    let heap = |seed: u64| {
        Scene::from_ron_str(&text(seed, 300, "(6, 5)", "(0.15, 0.8)"), "heap")
            .unwrap()
            .resolve()
            .unwrap()
    };
    let (a, b, c) = (heap(7), heap(7), heap(8));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.len(), 300);
    let mut kinds = [0; 3];
    for body in &a {
        let s = match body.shape {
            ShapeDesc::Sphere { radius } => {
                kinds[0] += 1;
                2.0 * radius
            }
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => {
                kinds[1] += 1;
                assert_eq!(half_height, radius);
                4.0 * radius
            }
            ShapeDesc::Box { half_extents } => {
                kinds[2] += 1;
                2.0 * half_extents.max_element()
            }
            ref other => panic!("{other:?}"),
        };
        assert!((0.15..=0.8).contains(&s), "size {s}");
        let MassDesc::Density(rho) = body.mass else {
            panic!("{:?}", body.mass)
        };
        assert!((200.0..=3000.0).contains(&rho), "density {rho}");
        assert!(body.position.y > 0.0);
    }
    assert!(kinds.iter().all(|&k| k > 60), "{kinds:?}");
    // Ten layers of 30 cells; no two bodies' bounding spheres overlap at the start.
    let bound = |s: &ShapeDesc| s.local_half_extents().length();
    for (i, p) in a.iter().enumerate() {
        for q in &a[i + 1..] {
            let gap = p.position.distance(q.position) - bound(&p.shape) - bound(&q.shape);
            assert!(
                gap >= -1e-4,
                "{:?} and {:?} overlap",
                p.position,
                q.position
            );
        }
    }
    let bad = |columns: &str, size: &str| {
        Scene::from_ron_str(&text(1, 10, columns, size), "bad")
            .unwrap()
            .resolve()
            .unwrap_err()
            .to_string()
    };
    assert!(bad("(0, 4)", "(0.1, 0.2)").contains("columns"));
    assert!(bad("(4, 4)", "(0.3, 0.2)").contains("size range"));
    assert!(bad("(4, 4)", "(NaN, 0.2)").contains("size range"));
}

#[test]
fn parse_errors_give_file_line_column_and_what_was_expected() {
    let err =
        Scene::from_ron_str("Scene(\n  dt: 0.01,\n  steps: \"ten\",\n)", "bad.ron").unwrap_err();
    match &err {
        SceneError::Parse {
            file,
            line,
            column,
            message,
        } => {
            assert_eq!((file.as_str(), *line), ("bad.ron", 3));
            assert!(*column > 1);
            assert!(message.to_lowercase().contains("expected"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().starts_with("bad.ron:3:"));
    let unknown = Scene::from_ron_str(
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, gravity: 1.0)",
        "u",
    )
    .unwrap_err();
    assert!(unknown.to_string().contains("gravity"), "{unknown}");
    let missing = Scene::load(fixture("no_such_scene.ron")).unwrap_err();
    assert!(matches!(missing, SceneError::Io { .. }));
}

fn body_error(body: &str) -> String {
    let text = format!(
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [Body(shape: Sphere(radius: 1.0)), {body}])"
    );
    match Scene::from_ron_str(&text, "t").unwrap().resolve() {
        Err(SceneError::Body { body, error }) => format!("{body}: {error}"),
        other => panic!("expected a body error, got {other:?}"),
    }
}

#[test]
fn invalid_bodies_are_rejected_with_the_body_named() {
    let e = body_error("Body(name: Some(\"crate\"), shape: Box(half_extents: (1.0, -1.0, 1.0)))");
    assert!(
        e.starts_with("body 1 (\"crate\")") && e.contains("half extent y"),
        "{e}"
    );
    let e = body_error("Body(shape: Sphere(radius: NaN))");
    assert!(e.starts_with("body 1") && e.contains("radius"), "{e}");
    let e = body_error("Body(shape: Sphere(radius: 1.0), mass: Mass(0.0))");
    assert!(e.contains("positive finite mass"), "{e}");
    let e = body_error("Body(shape: Sphere(radius: 1.0), mass: Density(0.0))");
    assert!(e.contains("positive finite mass"), "{e}");
    let e = body_error(
        "Body(shape: Box(half_extents: (1.0, 1.0, 1.0)), rotation: (0.0, 0.0, 0.0, 2.0))",
    );
    assert!(e.contains("unit length"), "{e}");
    let e = body_error("Body(shape: Sphere(radius: 1.0), position: (0.0, inf, 0.0))");
    assert!(e.contains("position"), "{e}");
    let e = body_error("Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0))");
    assert!(e.contains("plane must be static"), "{e}");
    let e = body_error("Body(shape: Kdop(slabs: [-1.0, 1.0, -1.0, 1.0]))");
    assert!(e.contains("6, 14, 18 or 26"), "{e}");
    // A static body needs no mass.
    let ok = "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [Body(shape: Sphere(radius: 1.0), kind: Static, mass: Mass(0.0))])";
    assert!(Scene::from_ron_str(ok, "ok").unwrap().resolve().is_ok());
}

#[test]
fn invalid_generated_bodies_name_the_generator() {
    let text = "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, generators: [Column(body: Body(shape: Sphere(radius: 1.0)), count: 2, origin: (0.0, 0.0, 0.0)), Pyramid(body: Body(shape: Box(half_extents: (1.0, 0.0, 1.0))), base: 3, origin: (0.0, 0.0, 0.0))])";
    let err = Scene::from_ron_str(text, "g")
        .unwrap()
        .resolve()
        .unwrap_err();
    assert!(
        err.to_string().starts_with("generator 1 (Pyramid) body 0"),
        "{err}"
    );
    let huge = "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, generators: [Grid(body: Body(shape: Sphere(radius: 1.0)), origin: (0.0, 0.0, 0.0), counts: (100000, 100000, 100000), spacing: (1.0, 1.0, 1.0))])";
    let err = Scene::from_ron_str(huge, "h")
        .unwrap()
        .resolve()
        .unwrap_err();
    assert!(err.to_string().contains("at most"), "{err}");
}

#[test]
fn invalid_scene_parameters_are_rejected() {
    let param = |s: &str| {
        let text = format!("Scene({s})");
        Scene::from_ron_str(&text, "p")
            .unwrap()
            .resolve()
            .unwrap_err()
            .to_string()
    };
    assert!(param("dt: 0.0, steps: 1, broad_phase: BruteForce").contains("dt"));
    assert!(
        param("dt: 0.01, steps: 1, broad_phase: BruteForce, recycle_distance: -0.1")
            .contains("recycle_distance")
    );
    assert!(param("dt: 0.01, substeps: 0, steps: 1, broad_phase: BruteForce").contains("substeps"));
    assert!(param("dt: 0.01, steps: 1, broad_phase: UniformGrid(-1.0)").contains("cell size"));
    assert!(
        param("dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Friction(0.5)]")
            .contains("needs the Contact effect")
    );
    assert_eq!(
        param(
            "dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Contact(), Restitution(1.5)]"
        ),
        "scene: Restitution must be in [0, 1] (got 1.5)"
    );
    for (text, field) in [
        ("dt: NaN, steps: 1, broad_phase: BruteForce", "dt"),
        ("dt: -0.01, steps: 1, broad_phase: BruteForce", "dt"),
        (
            "dt: 0.01, steps: 1, broad_phase: BruteForce, margin: -0.1",
            "margin",
        ),
        (
            "dt: 0.01, steps: 1, iterations: 1001, broad_phase: BruteForce",
            "iterations",
        ),
        (
            "dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Contact(), Friction(-1.0)]",
            "Friction",
        ),
        (
            "dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Contact(hertz: 0.0)]",
            "Contact.hertz",
        ),
    ] {
        let err = scene_error(text);
        assert!(
            matches!(err, SceneError::Config(WorldError::Config { field: f, .. }) if f == field),
            "{text}: {err}"
        );
    }
}

fn scene_error(fields: &str) -> SceneError {
    Scene::from_ron_str(&format!("Scene({fields})"), "p")
        .unwrap()
        .resolve()
        .unwrap_err()
}

#[test]
fn substeps_99999999_is_rejected() {
    let err = scene_error("dt: 0.01, substeps: 99999999, steps: 1, broad_phase: BruteForce");
    assert_eq!(
        err,
        SceneError::Config(WorldError::Config {
            field: "substeps",
            expected: "in 1..=1000",
            value: 99999999.0
        })
    );
    assert_eq!(
        err.to_string(),
        "scene: substeps must be in 1..=1000 (got 99999999)"
    );
    // The largest stated count is accepted.
    let ok = "Scene(dt: 0.01, substeps: 1000, iterations: 1000, steps: 1, broad_phase: BruteForce)";
    assert!(Scene::from_ron_str(ok, "p").unwrap().resolve().is_ok());
}

#[test]
fn gravity_1e20_is_rejected_at_load() {
    for (gravity, worst) in [
        ("1e20, -9.81, 0.0", 1e20f32),
        ("0.0, -9.81, 3.4028235e38", f32::MAX),
    ] {
        let err = scene_error(&format!(
            "dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Gravity({gravity})]"
        ));
        let SceneError::Config(WorldError::Config { field, value, .. }) = err else {
            panic!("{gravity}: {err}");
        };
        assert_eq!((field, value), ("Gravity", worst as f64), "{gravity}");
    }
    // Strong but bounded gravity loads.
    let ok =
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Gravity(0.0, -1e6, 0.0)])";
    assert!(Scene::from_ron_str(ok, "p").unwrap().resolve().is_ok());
}

#[test]
fn box_half_extent_1e20_is_rejected_at_load() {
    for kind in ["Dynamic", "Static"] {
        let err = scene_error(&format!(
            "dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [Body(shape: Box(half_extents: (1.0, 1e20, 1.0)), kind: {kind})]"
        ));
        let SceneError::Body { error, .. } = &err else {
            panic!("{err}");
        };
        assert_eq!(
            *error,
            BodyError::TooLarge {
                field: "box half extent y",
                value: 1e20,
                max: impact_sim::scene::MAX_SIZE
            },
            "{kind}"
        );
    }
}

#[test]
fn body_materials_out_of_range_are_rejected_at_load() {
    for (field, text) in [
        ("friction", "friction: -1.0"),
        ("restitution", "restitution: 5.0"),
        ("restitution", "restitution: NaN"),
    ] {
        let err = scene_error(&format!(
            "dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [Body(shape: Sphere(radius: 1.0), {text})]"
        ));
        assert!(
            matches!(&err, SceneError::Body { error: BodyError::Material { field: f, .. }, .. } if *f == field),
            "{text}: {err}"
        );
    }
}

#[test]
fn every_fixture_builds_a_world() {
    for name in [
        "falling_spheres.ron",
        "falling_boxes.ron",
        "mixed_shapes.ron",
        "column.ron",
        "pyramid.ron",
        "large_pyramid.ron",
        "detection_only.ron",
        "detection_static.ron",
        "stress_10k.ron",
        "stress_100k.ron",
    ] {
        let scene = Scene::load(fixture(name)).unwrap();
        let world = impact_sim::World::from_scene(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(world.body_count(), scene.resolve().unwrap().len(), "{name}");
    }
}

/// The complete example in SCENES.md is a scene that loads (the format's documentation
/// cannot drift from the parser).
#[test]
fn the_documented_example_scene_loads() {
    let doc = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("SCENES.md"))
        .unwrap();
    let start = doc.find("```ron\n").expect("SCENES.md has a ron block") + 7;
    let end = start + doc[start..].find("```").unwrap();
    let scene =
        Scene::from_ron_str(&doc[start..end], "SCENES.md").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.recycle_distance, 0.05);
    assert!(scene.resolve().unwrap().len() > 1000);
}
