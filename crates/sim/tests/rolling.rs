//! Rolling resistance (`Effect::RollingResistance`, Box2D v3's `rollingResistance`): a
//! ball rolling on flat ground stops within the distance its coefficient predicts, rolls
//! on without it, and flat-faced bodies never feel it.

use impact_sim::scene::{BodyKind, Scene};
use impact_sim::{World, WorldError};

const G: f32 = 9.81;

/// A 0.5 m ball rolling without slipping at `speed` along +x on a static box, with
/// `effects` after gravity, contact and friction 0.8 (enough to keep it from slipping:
/// rolling resistance `c` needs `mu >= 5 c / 7`).
fn rolling_ball(effects: &str, speed: f32) -> World {
    let radius = 0.5;
    let text = format!(
        "Scene(dt: 0.01, substeps: 4, steps: 1, broad_phase: BruteForce,
            effects: [Gravity(0.0, -{G}, 0.0), Contact(), Friction(0.8){effects}],
            bodies: [
                Body(shape: Box(half_extents: (200.0, 0.5, 200.0)), position: (0.0, -0.5, 0.0), kind: Static),
                Body(shape: Sphere(radius: {radius}), position: (0.0, {radius}, 0.0),
                     velocity: ({speed}, 0.0, 0.0), angular_velocity: (0.0, 0.0, {}), mass: Density(500.0)),
            ])",
        -speed / radius
    );
    World::from_scene(&Scene::from_ron_str(&text, "rolling ball").unwrap()).unwrap()
}

fn ball(world: &World) -> &impact_sim::Body {
    world
        .bodies()
        .find(|(_, b)| b.kind() == BodyKind::Dynamic)
        .unwrap()
        .1
}

/// Steps until the ball is at rest (or `max_steps`); returns the distance it rolled and
/// the steps taken.
fn roll_out(world: &mut World, max_steps: usize) -> (f32, usize) {
    let start = ball(world).pose().translation;
    for step in 1..=max_steps {
        world.step().unwrap();
        if ball(world).velocity().length() < 1e-3 {
            return ((ball(world).pose().translation - start).length(), step);
        }
    }
    ((ball(world).pose().translation - start).length(), max_steps)
}

/// A solid ball rolling without slipping has kinetic energy `7/10 m v²`, and the
/// resisting torque `c r m g` does work `c m g d` over a distance `d`: it stops after
/// `d = 7 v² / (10 c g)`, the v²/(2 g c)-law of rolling resistance with the ball's spin
/// energy added.
#[test]
fn rolling_ball_stops_within_the_distance_its_coefficient_predicts() {
    let speed = 2.0;
    for c in [0.05f32, 0.2] {
        let mut world = rolling_ball(&format!(", RollingResistance({c})"), speed);
        let expected = 7.0 * speed * speed / (10.0 * c * G);
        let (rolled, steps) = roll_out(&mut world, 2_000);
        assert!(steps < 2_000, "c = {c}: still rolling after {rolled} m");
        assert!(
            (rolled - expected).abs() < 0.01 * expected,
            "c = {c}: stopped after {rolled} m, expected {expected} m"
        );
        // Once stopped it stays stopped: the resistance holds it like static friction.
        let here = ball(&world).pose().translation;
        for _ in 0..200 {
            world.step().unwrap();
        }
        let drift = (ball(&world).pose().translation - here).length();
        assert!(drift < 1e-4, "c = {c}: crept {drift} m after stopping");
    }
}

#[test]
fn rolling_ball_without_resistance_keeps_rolling() {
    let speed = 2.0;
    for effects in ["", ", RollingResistance(0.0)"] {
        let mut world = rolling_ball(effects, speed);
        for _ in 0..500 {
            world.step().unwrap();
        }
        let b = ball(&world);
        let (x, v) = (b.pose().translation.x, b.velocity().x);
        assert!(
            (v - speed).abs() < 0.01 * speed,
            "{effects:?}: speed {v} after 5 s"
        );
        assert!(
            (x - 5.0 * speed).abs() < 0.01 * 5.0 * speed,
            "{effects:?}: rolled {x} m in 5 s"
        );
    }
    // A zero coefficient is the effect left out, bit for bit.
    let hash = |effects: &str| {
        let mut world = rolling_ball(effects, speed);
        for _ in 0..200 {
            world.step().unwrap();
        }
        world.state_hash()
    };
    assert_eq!(hash(""), hash(", RollingResistance(0.0)"));
}

/// Boxes have no rolling radius (as Box2D's polygons without rounding): a stack of
/// boxes, one tipped onto an edge so that it rocks, runs bit for bit as without the
/// effect.
#[test]
fn resting_and_tipping_boxes_are_unaffected_by_rolling_resistance() {
    let hashes = |effects: &str| {
        let text = format!(
            "Scene(dt: 0.01, substeps: 4, steps: 1, broad_phase: BruteForce,
                effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5){effects}],
                bodies: [
                    Body(shape: Box(half_extents: (20.0, 0.5, 20.0)), position: (0.0, -0.5, 0.0), kind: Static),
                    Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 0.5, 0.0)),
                    Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 1.5, 0.0)),
                    Body(shape: Box(half_extents: (0.5, 0.25, 0.5)), position: (3.0, 0.6, 0.0),
                         rotation: (0.0, 0.0, 0.2588190, 0.9659258)),
                ])"
        );
        let mut world = World::from_scene(&Scene::from_ron_str(&text, "boxes").unwrap()).unwrap();
        (0..300)
            .map(|_| {
                world.step().unwrap();
                world.state_hash()
            })
            .collect::<Vec<_>>()
    };
    let without = hashes("");
    assert!(without.windows(2).any(|w| w[0] != w[1]), "the boxes move");
    assert_eq!(without, hashes(", RollingResistance(0.3)"));
}

#[test]
fn rolling_resistance_is_validated_and_needs_contact() {
    let config = |effects: &str| {
        let text =
            format!("Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [{effects}])");
        Scene::from_ron_str(&text, "inline")
            .unwrap()
            .config()
            .validate()
    };
    assert!(config("Contact(), RollingResistance(0.1)").is_ok());
    assert!(matches!(
        config("RollingResistance(0.1)"),
        Err(WorldError::MissingEffect {
            effect: "RollingResistance",
            needs: "Contact"
        })
    ));
    for bad in ["-0.1", "inf", "NaN"] {
        assert!(
            matches!(
                config(&format!("Contact(), RollingResistance({bad})")),
                Err(WorldError::Config {
                    field: "RollingResistance",
                    ..
                })
            ),
            "{bad}"
        );
    }
}

/// A snapshot carries the effect: the restored world rolls to the same stop.
#[test]
fn snapshot_keeps_rolling_resistance() {
    let mut world = rolling_ball(", RollingResistance(0.1)", 2.0);
    for _ in 0..50 {
        world.step().unwrap();
    }
    let mut restored = World::restore(&world.snapshot()).unwrap();
    assert_eq!(restored.config(), world.config());
    for _ in 0..300 {
        world.step().unwrap();
        restored.step().unwrap();
    }
    assert_eq!(restored.state_hash(), world.state_hash());
}

/// A body's own coefficient replaces the effect's, and a pair takes the larger of its
/// two: the ball with 0.2 on a ground of the default 0.05 stops at the 0.2 distance. A
/// body's coefficient needs the effect, as a body's friction needs `Friction`.
#[test]
fn a_bodys_own_rolling_resistance_replaces_the_effects() {
    let speed = 2.0;
    let own = |effects: &str| {
        let text = format!(
            "Scene(dt: 0.01, substeps: 4, steps: 1, broad_phase: BruteForce,
                effects: [Gravity(0.0, -{G}, 0.0), Contact(), Friction(0.8){effects}],
                bodies: [
                    Body(shape: Box(half_extents: (200.0, 0.5, 200.0)), position: (0.0, -0.5, 0.0), kind: Static),
                    Body(shape: Sphere(radius: 0.5), position: (0.0, 0.5, 0.0), rolling_resistance: 0.2,
                         velocity: ({speed}, 0.0, 0.0), angular_velocity: (0.0, 0.0, {}), mass: Density(500.0)),
                ])",
            -speed / 0.5
        );
        World::from_scene(&Scene::from_ron_str(&text, "own coefficient").unwrap()).unwrap()
    };
    let mut world = own(", RollingResistance(0.05)");
    let expected = 7.0 * speed * speed / (10.0 * 0.2 * G);
    let (rolled, steps) = roll_out(&mut world, 2_000);
    assert!(steps < 2_000, "still rolling after {rolled} m");
    assert!(
        (rolled - expected).abs() < 0.01 * expected,
        "stopped after {rolled} m, expected {expected} m"
    );
    let mut without_effect = own("");
    for _ in 0..300 {
        without_effect.step().unwrap();
    }
    let v = ball(&without_effect).velocity().x;
    assert!(
        (v - speed).abs() < 0.01 * speed,
        "speed {v} without the effect"
    );
    // The coefficient is validated like the other materials.
    let bad = Scene::from_ron_str(
        "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce,
            bodies: [Body(shape: Sphere(radius: 0.5), rolling_resistance: -1.0)])",
        "bad",
    )
    .unwrap();
    let err = World::from_scene(&bad).err().map(|e| e.to_string());
    assert!(
        err.as_deref()
            .is_some_and(|e| e.contains("rolling_resistance")),
        "{err:?}"
    );
}

/// The mixed soak scene (`fixtures/scenes/mixed_soak.ron`, `mixed_shapes.ron` with
/// `RollingResistance(0.05)`): the spheres and capsules the pile sets rolling, which
/// roll off the 400 m ground without the effect (the first after 2,709 steps), have all
/// stopped on it within 4,000 steps.
#[test]
fn mixed_soak_scene_keeps_its_rolling_bodies_on_the_ground() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/scenes/mixed_soak.ron"
    );
    let mut world = World::from_scene(&Scene::load(path).unwrap()).unwrap();
    for _ in 0..4_000 {
        world.step().unwrap();
    }
    let mut fastest = 0.0f32;
    for (id, b) in world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
    {
        let p = b.pose().translation;
        assert!(
            p.x.abs() < 200.0 && p.z.abs() < 200.0 && p.y > 0.0,
            "body {id} at {p}"
        );
        fastest = fastest.max(b.velocity().length());
    }
    assert!(fastest < 0.01, "a body still moves at {fastest} m/s");
}
