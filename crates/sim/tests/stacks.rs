//! Stacks settle and stay: the 10-box column and the 210-box pyramid drift less than
//! 1 mm over 10 s of simulated time once settled; the mixed scene never gains energy.
//! Tall stacks stand: a 60-cube column and the 5,050-cube pyramid.
//! Sleeping is off in all of these, so nothing is frozen into place.

use glam::Vec3;
use impact_sim::scene::{BodyKind, Scene};
use impact_sim::World;

fn fixture(name: &str) -> World {
    let path = format!(
        "{}/../../fixtures/scenes/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene = Scene::load(path).unwrap();
    assert!(
        !scene
            .effects
            .iter()
            .any(|e| matches!(e, impact_sim::scene::Effect::Sleeping(_))),
        "{name}: these checks need sleeping off"
    );
    World::from_scene(&scene).unwrap()
}

fn dynamic_positions(world: &World) -> Vec<Vec3> {
    world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
        .map(|(_, b)| b.pose().translation)
        .collect()
}

/// Settles for `settle` steps (10 s: a soft-contact stack sways slowly before it comes
/// to rest), then returns the largest displacement of any body over
/// the next 10 s and the positions before and after.
fn drift_over_ten_seconds(world: &mut World, settle: usize) -> (f32, Vec<Vec3>, Vec<Vec3>) {
    for _ in 0..settle {
        world.step().unwrap();
    }
    let before = dynamic_positions(world);
    let steps = (10.0 / world.config().dt).round() as usize;
    for _ in 0..steps {
        world.step().unwrap();
    }
    let after = dynamic_positions(world);
    let drift = before
        .iter()
        .zip(&after)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    (drift, before, after)
}

#[test]
fn ten_box_column_settles_and_stays() {
    let mut world = fixture("column.ron");
    let start = dynamic_positions(&world);
    let (drift, _, after) = drift_over_ten_seconds(&mut world, 600);
    assert!(drift < 1e-3, "column drifted {drift} m");
    // It stands where it was built (settling only takes up the slop).
    for (a, b) in start.iter().zip(&after) {
        assert!(
            (a.x - b.x).abs() < 0.02 && (a.z - b.z).abs() < 0.02,
            "{a} -> {b}"
        );
        assert!((a.y - b.y).abs() < 0.1, "{a} -> {b}");
    }
}

#[test]
fn pyramid_of_210_boxes_settles_and_stays() {
    let mut world = fixture("pyramid.ron");
    let (drift, _, after) = drift_over_ten_seconds(&mut world, 600);
    assert!(drift < 1e-3, "pyramid drifted {drift} m");
    // While it settles into its soft contacts the top moves ~1 cm sideways (the solve
    // order, by colour, is not mirror-symmetric); 2 cm is 1e-3 of the height.
    let top = after.last().unwrap();
    assert!(top.y > 19.3 && top.x.abs() < 0.02, "top box at {top}");
}

fn total_energy(world: &World, gravity: Vec3) -> f64 {
    world
        .bodies()
        .map(|(_, b)| {
            b.kinetic_energy() as f64 - (b.mass() * gravity.dot(b.pose().translation)) as f64
        })
        .sum()
}

#[test]
fn mixed_scene_stays_bounded_without_energy_gain() {
    let mut world = fixture("mixed_shapes.ron");
    let g = Vec3::new(0.0, -9.81, 0.0);
    let e0 = total_energy(&world, g);
    let mut worst_gain = f64::MIN;
    for _ in 0..600 {
        world.step().unwrap();
        worst_gain = worst_gain.max(total_energy(&world, g) - e0);
        for (_, b) in world
            .bodies()
            .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
        {
            assert!(b.pose().translation.is_finite() && b.velocity().is_finite());
            // Nothing falls through the ground or flies off, the k-DOP included.
            assert!(b.velocity().length() < 20.0 && b.pose().translation.y > -0.5);
        }
    }
    // Contacts and friction only take energy out; allow rounding of a 1e5 J total.
    assert!(
        worst_gain < 1e-3 * e0.abs().max(1.0),
        "energy grew by {worst_gain} J"
    );
    let ke = world.kinetic_energy();
    assert!(ke.is_finite());
}

#[test]
fn mixed_scene_lands_and_dissipates_what_it_fell() {
    let mut world = fixture("mixed_shapes.ron");
    let g = Vec3::new(0.0, -9.81, 0.0);
    let potential = |w: &World| total_energy(w, g) - w.kinetic_energy();
    let start = potential(&world);
    for _ in 0..900 {
        world.step().unwrap();
    }
    // 15 s in: everything has landed (the rain starts up to 12 m high)...
    for (_, b) in world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
    {
        let y = b.pose().translation.y;
        assert!(y > 0.0 && y < 3.0, "{:?}", b.pose().translation);
    }
    // ...and most of the energy of the fall is gone (spheres may still roll: there is
    // no rolling resistance).
    let released = start - potential(&world);
    let ke = world.kinetic_energy();
    assert!(
        released > 0.0 && ke < 0.1 * released,
        "kinetic {ke} J of {released} J released"
    );
}

/// The largest sideways displacement of any dynamic body from where it was built.
fn worst_lateral(world: &World, start: &[Vec3]) -> f32 {
    dynamic_positions(world)
        .iter()
        .zip(start)
        .map(|(p, s)| (p.x - s.x).hypot(p.z - s.z))
        .fold(0.0, f32::max)
}

/// A 60-cube column on soft contacts is statically unstable: any lean grows. Re-derived
/// lever arms feed the lean back into the torque of the warm-started impulses and it
/// fell by step 250; with the arms frozen while a pair's manifold is recycled (rapier
/// 0.36's anchor freezing) the lean stays bounded. 1,500 steps is 25 s.
#[test]
fn column_of_60_cubes_stands_rapier_anchor_freezing() {
    let path = format!(
        "{}/../../fixtures/scenes/column.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let scene = Scene::from_ron_str(&text.replace("count: 10", "count: 60"), "column60").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    assert_eq!(world.body_count(), 61);
    let start = dynamic_positions(&world);
    let mut worst = 0.0f32;
    for _ in 0..1500 {
        world.step().unwrap();
        worst = worst.max(worst_lateral(&world, &start));
    }
    assert!(worst < 0.1, "a cube moved {worst} m sideways");
    // Without recycling the same column falls: the freezing is what holds it.
    let mut scene = scene;
    scene.recycle_distance = 0.0;
    let mut world = World::from_scene(&scene).unwrap();
    let fell = (0..1500).any(|_| {
        world.step().unwrap();
        worst_lateral(&world, &start) > 1.0
    });
    assert!(
        fell,
        "the control run without recycling stood: the test shows nothing"
    );
}

/// The Box2D/Box3D benchmark scene (the large pyramid: base 100, 5,050 unit cubes):
/// still standing after 500 steps, every cube within 0.25 m of where it was built.
#[test]
fn large_pyramid_of_5050_cubes_stands_500_steps_box3d_benchmark() {
    let mut world = fixture("large_pyramid.ron");
    let start = dynamic_positions(&world);
    let top_y = start.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    for _ in 0..500 {
        world.step().unwrap();
    }
    let worst = worst_lateral(&world, &start);
    assert!(worst < 0.25, "a cube moved {worst} m sideways");
    let top = dynamic_positions(&world)
        .iter()
        .map(|p| p.y)
        .fold(f32::MIN, f32::max);
    // Settling into soft contacts lowers the top by the sum of 100 compressions.
    assert!(top > top_y - 1.0, "top at {top}, built at {top_y}");
}
