//! Continuous collision: the named hard cases of tunnelling, each with the effect (the
//! body stops) and without it (the old behaviour: it passes), and the effect changing no
//! bit where no body is fast.

use impact_narrow::contact::contact;
use impact_sim::scene::{Effect, Scene};
use impact_sim::World;

fn scene(bodies: &str, continuous: bool) -> Scene {
    let effects = if continuous {
        "[Contact(), Continuous()]"
    } else {
        "[Contact()]"
    };
    let text = format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: DynamicBvh,
               effects: {effects}, bodies: [{bodies}])"
    );
    Scene::from_ron_str(&text, "continuous").unwrap()
}

/// A 5 cm ball (radius 2.5 cm) shot along +x at a static wall 10 cm thick whose near face
/// is at x = 2.95: the ball's centre after each of 40 steps.
fn ball_at_wall(speed: f32, continuous: bool) -> Vec<f32> {
    let bodies = format!(
        "Body(shape: Sphere(radius: 0.025), velocity: ({speed}, 0.0, 0.0)),
         Body(shape: Box(half_extents: (0.05, 1.0, 1.0)), position: (3.0, 0.0, 0.0), kind: Static)"
    );
    let mut world = World::from_scene(&scene(&bodies, continuous)).unwrap();
    (0..40)
        .map(|_| {
            world.step().unwrap();
            world
                .handle(0)
                .and_then(|id| world.body(id))
                .unwrap()
                .pose()
                .translation
                .x
        })
        .collect()
}

/// Box2D v3's continuous stage keeps a fast ball out of a thin wall; without it the ball
/// ends beyond the wall at every speed: at 100 and 1,000 m/s it steps over the wall in
/// one step, at 10 m/s (17 cm a step) a step lands it inside the wall, where the soft
/// contact pushes it on through.
#[test]
fn ball_5cm_at_10_100_1000_mps_against_10cm_wall_box2d_v3_continuous() {
    for speed in [10.0f32, 100.0, 1000.0] {
        let path = ball_at_wall(speed, true);
        let furthest = path.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        // The centre never gets nearer the face than the radius less a small overlap.
        assert!(
            furthest < 2.95 - 0.025 + 0.005,
            "{speed} m/s: reached x = {furthest}"
        );
        assert!(path.iter().all(|x| x.is_finite()));
    }
    for speed in [10.0f32, 100.0, 1000.0] {
        let path = ball_at_wall(speed, false);
        let last = *path.last().unwrap();
        assert!(
            last > 3.05,
            "{speed} m/s without Continuous: stopped at x = {last}"
        );
    }
}

/// A 10 m capsule 10 cm thick spinning at 50 rad/s about z (its tips at 250 m/s, a
/// 48° turn per step) beside a thin wall whose face is 1 m from its centre: with the
/// effect no step ends with the capsule more than a quarter of the wall's thickness into
/// it (the soft contact's give) or past its face by as much.
#[test]
fn thin_capsule_10m_spinning_50_rad_s_next_to_wall() {
    let bodies = "Body(shape: Capsule(half_height: 5.0, radius: 0.05), angular_velocity: (0.0, 0.0, 50.0)),
                  Body(shape: Box(half_extents: (0.05, 6.0, 1.0)), position: (1.05, 0.0, 0.0), kind: Static)";
    let deepest = |continuous: bool| {
        let mut world = World::from_scene(&scene(bodies, continuous)).unwrap();
        let mut deepest = f32::INFINITY;
        let mut furthest = f32::NEG_INFINITY;
        for _ in 0..60 {
            world.step().unwrap();
            let (cap, wall) = (
                world.handle(0).and_then(|id| world.body(id)).unwrap(),
                world.handle(1).and_then(|id| world.body(id)).unwrap(),
            );
            if let Some(m) = contact(cap.shape(), &cap.pose(), wall.shape(), &wall.pose(), 0.0) {
                deepest = deepest.min(m.deepest().unwrap_or(0.0));
            }
            let impact_narrow::contact::Shape::Capsule(c) = cap.shape() else {
                unreachable!("the first body is the capsule")
            };
            let tips = [c.a, c.b].map(|p| cap.pose().transform_point(p).x);
            furthest = furthest.max(tips[0].max(tips[1]));
        }
        (deepest, furthest)
    };
    let (depth, reach) = deepest(true);
    let give = 0.25 * 0.1;
    assert!(depth > -give, "the capsule sank {depth} m into the wall");
    assert!(reach < 1.0 + give, "a tip reached x = {reach}");
    let (depth, reach) = deepest(false);
    assert!(
        depth < -0.05 || reach > 1.1,
        "without Continuous: depth {depth}, reach {reach}"
    );
}

/// A bullet (500 m/s) against a dynamic box coming towards it (10 m/s): swept against
/// dynamic bodies only as a bullet, so only then does it stop at the box.
#[test]
fn bullet_against_a_moving_box_box2d_bullet() {
    let run = |bullet: bool| {
        let bodies = format!(
            "Body(shape: Sphere(radius: 0.05), velocity: (500.0, 0.0, 0.0), bullet: {bullet}),
             Body(shape: Box(half_extents: (0.25, 0.25, 0.25)), position: (6.0, 0.0, 0.0), velocity: (-10.0, 0.0, 0.0))"
        );
        let mut world = World::from_scene(&scene(&bodies, true)).unwrap();
        let mut passed = false;
        for _ in 0..10 {
            world.step().unwrap();
            let (ball, cube) = (
                world.handle(0).and_then(|id| world.body(id)).unwrap(),
                world.handle(1).and_then(|id| world.body(id)).unwrap(),
            );
            passed |= ball.pose().translation.x > cube.pose().translation.x;
        }
        passed
    };
    assert!(!run(true), "the bullet passed the box");
    assert!(
        run(false),
        "a fast non-bullet is swept against static bodies only"
    );
}

/// With no body fast the effect changes no bit: the same state hash, step after step,
/// as the scene without it (the falling-boxes fixture, every body under the threshold).
#[test]
fn continuous_with_no_fast_body_changes_no_bit() {
    let path = format!(
        "{}/../../fixtures/scenes/falling_boxes.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let plain = Scene::load(&path).unwrap();
    let mut with = plain.clone();
    with.effects.push(Effect::Continuous(Default::default()));
    let (mut a, mut b) = (
        World::from_scene(&plain).unwrap(),
        World::from_scene(&with).unwrap(),
    );
    let mut fastest = 0.0f32;
    for _ in 0..120 {
        a.step().unwrap();
        fastest = a
            .bodies()
            .fold(fastest, |f, (_, body)| f.max(body.velocity().length()));
        let report = *b.step().unwrap();
        assert!(report.ran(impact_sim::pipeline::Stage::Continuous));
        assert_eq!(a.state_hash(), b.state_hash());
    }
    // The bodies did move (falling, landing): the stage had motion to judge.
    assert!(fastest > 1.0, "fastest {fastest} m/s");
}
