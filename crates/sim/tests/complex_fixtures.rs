//! The complex-shape fixtures hold together: nothing falls through the heightfield of
//! `terrain.ron`, the bowl of `mesh_bowl.ron` or the mesh ground of `compounds.ron` in
//! 2,000 steps. Each runs with fewer bodies (every generator's count divided by
//! `divisor`: 60 of terrain's 300, 200 of the bowl's 1,000, 45 of the 90 compounds) so
//! that the three fit the test budget; the full scenes run through `impact run` in
//! `tests/run.sh`.

use glam::Vec3;
use impact_sim::scene::{BodyKind, Generator, Scene};
use impact_sim::World;
use std::path::PathBuf;

const STEPS: usize = 2_000;

fn reduced(name: &str, divisor: u32) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name);
    let mut scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    for g in &mut scene.generators {
        if let Generator::Rain { count, .. } = g {
            *count = (*count / divisor).max(1);
        }
    }
    scene
}

/// Steps `scene` 2,000 times, checking after every 100 steps that each dynamic body's
/// centre is on the solid's open side (`above` says whether a point is) and that no
/// value went non-finite; `on` says whether a point is over the solid at all, and at
/// least the fraction `staying` of the bodies must end over it, at rest.
fn holds(
    name: &str,
    divisor: u32,
    staying: f32,
    on: &dyn Fn(Vec3) -> bool,
    above: &dyn Fn(Vec3) -> bool,
) {
    let scene = reduced(name, divisor);
    let mut world = World::from_scene(&scene).unwrap();
    let dynamic: Vec<_> = world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
        .map(|(id, _)| id)
        .collect();
    assert!(dynamic.len() >= 45, "{name}: {} bodies", dynamic.len());
    for step in 1..=STEPS {
        world.step().unwrap_or_else(|e| panic!("{name}: {e}"));
        if step % 100 == 0 {
            for &id in &dynamic {
                let p = world.body(id).unwrap().pose().translation;
                assert!(
                    above(p),
                    "{name}: body {id} fell through at step {step}: {p}"
                );
            }
        }
    }
    // What is still over the solid has come to rest rather than sinking on (a ball may
    // roll off a hill and over the edge: it falls freely, past every check).
    let over: Vec<_> = dynamic
        .iter()
        .map(|&id| world.body(id).unwrap())
        .filter(|b| on(b.pose().translation))
        .collect();
    assert!(
        over.len() as f32 >= staying * dynamic.len() as f32,
        "{name}: {} of {} bodies left on the solid",
        over.len(),
        dynamic.len()
    );
    // Balls and capsules roll on over hills (no rolling resistance); boxes stop.
    let fastest = over
        .iter()
        .filter(|b| matches!(b.shape(), impact_narrow::contact::Shape::Box { .. }))
        .map(|b| b.velocity().length())
        .fold(0.0f32, f32::max);
    assert!(fastest < 0.5, "{name}: still moving at {fastest} m/s");
}

#[test]
fn terrain_bodies_stay_on_the_heightfield_for_2000_steps() {
    let field = impact_accel::HeightField::generate(256, 256, 0.25, 1.5, 7).unwrap();
    let height = |p: Vec3| field.height_at(p.x + 31.875, p.z + 31.875);
    // Off the field a body falls freely; over it, its centre stays above the ground.
    // Balls have no rolling resistance: on the hills some roll to the edge and off
    // (the capsules and boxes stay).
    holds("terrain.ron", 5, 0.6, &|p| height(p).is_some(), &|p| {
        height(p).is_none_or(|h| p.y > h - 0.02)
    });
}

#[test]
fn mesh_bowl_bodies_stay_in_the_bowl_for_2000_steps() {
    // The bowl is the sphere of radius 12 about (0, 12, 0) below y = 6.
    let centre = Vec3::new(0.0, 12.0, 0.0);
    holds("mesh_bowl.ron", 5, 0.95, &|p| p.y < 6.0, &|p| {
        p.y > -0.01 && (p.y > 6.0 || p.distance(centre) < 12.0 + 0.01)
    });
}

#[test]
fn compounds_stay_on_the_mesh_ground_for_2000_steps() {
    let ground = impact_accel::generate::terrain(48, 48, 24.0, 0.3, 5).unwrap();
    let lowest = ground
        .vertices()
        .iter()
        .map(|v| v.z)
        .fold(f32::INFINITY, f32::min);
    let off = |p: Vec3| p.x.abs() > 12.0 || p.z.abs() > 12.0;
    holds("compounds.ron", 2, 0.8, &|p| !off(p), &|p| {
        off(p) || p.y > lowest
    });
}
