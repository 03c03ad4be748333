//! Hostile scenes: what a careless or malicious scene file can ask of the world. A mass
//! ratio of 1:10⁴ in one stack, bodies spinning at 10³ rad/s, bodies 10⁶ m from the
//! origin, a 100 MB scene file, RON nested a million deep, generator counts without end.
//! Each either runs with a finite, physically plausible state or is refused with a
//! clear error before any large allocation.

use impact_sim::scene::{Scene, SceneError};
use impact_sim::World;

fn scene(text: &str) -> Scene {
    Scene::from_ron_str(text, "hostile").unwrap_or_else(|e| panic!("{e}"))
}

fn world(scene: &Scene) -> World {
    World::from_scene(scene).unwrap_or_else(|e| panic!("{e}"))
}

/// Steps a world, checking every step that the state is finite.
fn run(world: &mut World, steps: usize) {
    for step in 1..=steps {
        if let Err(e) = world.step() {
            panic!("{e}");
        }
        if let Err(state) = world.checked_state_hash() {
            panic!("step {step}: {state}");
        }
    }
}

fn heights(world: &World) -> Vec<f32> {
    world
        .bodies()
        .map(|(_, b)| b.pose().translation.y)
        .collect()
}

/// A 10 t box on a 1 kg box on the ground: the light box is squeezed but the stack holds
/// its order, nothing sinks through the ground, and it comes to rest.
#[test]
fn stack_with_mass_ratio_1_to_10000_holds_its_order() {
    let mut world = world(&scene(
        r#"Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
        effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
        bodies: [
            Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
            Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 0.5, 0.0), mass: Mass(1.0)),
            Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 1.5, 0.0), mass: Mass(10000.0)),
        ])"#,
    ));
    run(&mut world, 600);
    let y = heights(&world);
    assert!(y[1] > 0.25, "the light box sank into the ground: {y:?}");
    assert!(
        y[2] > y[1] + 0.5,
        "the heavy box went through the light one: {y:?}"
    );
    assert!(y[2] < 1.6, "the heavy box was thrown up: {y:?}");
    let energy = world.kinetic_energy();
    assert!(energy < 1.0, "still moving after 10 s: {energy} J");
}

/// Boxes and capsules spinning at 10³ rad/s about every axis, dropped on the ground:
/// the state stays finite, rotations stay unit, nothing passes the ground, and the
/// kinetic energy never exceeds what they started with plus what gravity gave them.
#[test]
fn bodies_spinning_at_1000_rad_per_s_stay_finite_and_gain_no_energy() {
    let mut world = world(&scene(
        r#"Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
        effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
        bodies: [
            Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
            Body(shape: Box(half_extents: (0.5, 0.2, 0.3)), position: (0.0, 1.0, 0.0), angular_velocity: (1000.0, 0.0, 0.0)),
            Body(shape: Box(half_extents: (0.5, 0.2, 0.3)), position: (2.0, 1.0, 0.0), angular_velocity: (0.0, 1000.0, 0.0)),
            Body(shape: Box(half_extents: (0.5, 0.2, 0.3)), position: (4.0, 1.0, 0.0), angular_velocity: (577.0, 577.0, 577.0)),
            Body(shape: Capsule(half_height: 0.4, radius: 0.2), position: (6.0, 1.0, 0.0), angular_velocity: (0.0, 0.0, 1000.0)),
            Body(shape: Sphere(radius: 0.3), position: (8.0, 1.0, 0.0), angular_velocity: (1000.0, 0.0, 1000.0)),
        ])"#,
    ));
    let start = world.kinetic_energy();
    assert!(start > 1e3, "the spins carry energy: {start} J");
    // A 1 m drop gives each body at most m·g·1 m; the masses are below 1 t.
    let bound = start + 6.0 * 1000.0 * 9.81;
    for step in 1..=300 {
        if let Err(e) = world.step() {
            panic!("{e}");
        }
        if let Err(state) = world.checked_state_hash() {
            panic!("step {step}: {state}");
        }
        let energy = world.kinetic_energy();
        assert!(energy <= bound, "step {step}: {energy} J > {bound} J");
        for (id, body) in world.bodies().skip(1) {
            let p = body.pose();
            let r = p.rotation.length();
            assert!(
                (r - 1.0).abs() < 1e-3,
                "step {step}: body {}: |q| = {r}",
                id.index()
            );
            assert!(
                p.translation.y > 0.0,
                "step {step}: body {} below the ground",
                id.index()
            );
        }
    }
}

/// A three-box stack 10⁶ m from the origin (where f32 spacing is 6 cm) on its own
/// ground: it stays a stack on the ground, within the spacing of its coordinates.
#[test]
fn stack_a_million_metres_from_the_origin_rests_on_its_ground() {
    let mut world = world(&scene(
        r#"Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
        effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
        bodies: [
            Body(shape: Box(half_extents: (50.0, 0.5, 50.0)), position: (1000000.0, -0.5, -1000000.0), kind: Static),
            Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (1000000.0, 0.5, -1000000.0)),
            Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (1000000.0, 1.5, -1000000.0)),
            Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (1000000.0, 2.5, -1000000.0)),
        ])"#,
    ));
    run(&mut world, 300);
    let spacing = 1e6f32.next_up() - 1e6;
    for (i, (_, body)) in world.bodies().enumerate().skip(1) {
        let p = body.pose().translation;
        let rest = i as f32 - 0.5;
        assert!(
            (p.y - rest).abs() < 0.05,
            "box {i} at height {} (rest {rest})",
            p.y
        );
        assert!(
            (p.x - 1e6).abs() <= 4.0 * spacing,
            "box {i} slid to x = {}",
            p.x
        );
        assert!(
            (p.z + 1e6).abs() <= 4.0 * spacing,
            "box {i} slid to z = {}",
            p.z
        );
    }
    assert!(
        world.kinetic_energy() < 1e-2,
        "{} J",
        world.kinetic_energy()
    );
}

/// Generator counts at `u32::MAX`, and a Grid whose three counts multiply to exactly
/// 2⁶⁴, are refused by the generator's limit before anything is allocated.
#[test]
fn endless_generator_counts_are_rejected_before_allocation() {
    let body = "Body(shape: Sphere(radius: 0.5))";
    for generator in [
        format!("Rain(body: {body}, count: 4294967295, min: (0.0, 0.0, 0.0), max: (1.0, 1.0, 1.0), seed: 1)"),
        format!("Grid(body: {body}, origin: (0.0, 0.0, 0.0), counts: (4294967295, 4294967295, 4294967295), spacing: (1.0, 1.0, 1.0))"),
        // 2²² · 2²² · 2²⁰ = 2⁶⁴, which a wrapping product read as 0 bodies to reserve
        // before looping over all of them.
        format!("Grid(body: {body}, origin: (0.0, 0.0, 0.0), counts: (4194304, 4194304, 1048576), spacing: (1.0, 1.0, 1.0))"),
        format!("Pyramid(body: {body}, base: 4294967295, origin: (0.0, 0.0, 0.0))"),
        format!("Column(body: {body}, count: 4294967295, origin: (0.0, 0.0, 0.0))"),
    ] {
        let text = format!(
            "Scene(dt: 0.01, steps: 1, broad_phase: SweepAndPrune, generators: [{generator}])"
        );
        let scene = scene(&text);
        let err = scene.resolve().unwrap_err();
        assert!(
            matches!(err, SceneError::Generator { .. }) && err.to_string().contains("at most"),
            "{generator}: {err}"
        );
        assert!(World::from_scene(&scene).is_err());
    }
}

/// A 100 MB scene file is refused by its size without being read past the limit.
#[test]
fn a_100_mb_scene_file_is_refused_before_reading() {
    let path = std::env::temp_dir().join(format!("impact-hostile-{}.ron", std::process::id()));
    let file = std::fs::File::create(&path).unwrap();
    // Sparse: the file claims 100 MB without the test writing them.
    file.set_len(100 * 1024 * 1024).unwrap();
    drop(file);
    let err = Scene::load(&path).unwrap_err();
    let _ = std::fs::remove_file(&path);
    let message = err.to_string();
    assert!(
        matches!(err, SceneError::Io { .. }) && message.contains("larger than"),
        "{message}"
    );
}

/// RON nested far deeper than any scene is a parse error naming the limit, not a stack
/// overflow, both from text and in a field that takes nested values.
#[test]
fn deeply_nested_ron_is_a_parse_error() {
    for depth in [200, 1_000_000] {
        let nested = format!("{}{}", "[".repeat(depth), "]".repeat(depth));
        for text in [
            nested.clone(),
            format!("Scene(dt: 0.01, steps: 1, broad_phase: SweepAndPrune, bodies: {nested})"),
            format!(
                "Scene(dt: 0.01, steps: 1, broad_phase: SweepAndPrune, effects: [Gravity{}",
                "(".repeat(depth)
            ),
        ] {
            let err = Scene::from_ron_str(&text, "nested").unwrap_err();
            assert!(
                matches!(err, SceneError::Parse { .. }),
                "depth {depth}: {err}"
            );
        }
    }
}
