//! Heavy bodies resting on light ones, where soft-step and PGS solvers leave pairs
//! squeezed into each other: a 10 t box on a 10 kg ball, 1:100 and 1:1,000 two-box
//! stacks, a 1 t plank across two 2 kg capsules (`heavy_on_light.ron`), and a 400-body
//! heap with mass ratios up to 10⁴ (`heavy_heap.ron`). Each settles with the scene's
//! default settings; the resting penetration is then measured on the final poses by the
//! exact contact query, not read from the solver's (possibly recycled) manifolds.

use impact_sim::scene::{BodyKind, Scene};
use impact_sim::World;

fn load(name: &str) -> Scene {
    let path = format!(
        "{}/../../fixtures/scenes/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::load(path).unwrap()
}

/// One pair's penetration on the final poses, metres (>= 0), with its bodies.
#[derive(Clone, Copy, Debug)]
struct Depth {
    a: u32,
    b: u32,
    depth: f32,
}

/// The penetration of every pair the world last found in contact, recomputed exactly on
/// the poses the last step left, deepest first.
fn penetrations(world: &World) -> Vec<Depth> {
    let mut out: Vec<Depth> = world
        .contacts()
        .filter_map(|(a, b, _)| {
            let (ba, bb) = (world.body(a)?, world.body(b)?);
            let m = impact_narrow::contact::contact(
                ba.shape(),
                &ba.pose(),
                bb.shape(),
                &bb.pose(),
                0.0,
            )?;
            let depth = m.points.iter().map(|p| -p.distance).fold(0.0f32, f32::max);
            Some(Depth {
                a: a.index(),
                b: b.index(),
                depth,
            })
        })
        .collect();
    out.sort_by(|x, y| y.depth.total_cmp(&x.depth));
    out
}

/// The case a body belongs to: the part of its name before `/` (`None` for the shared
/// ground).
fn case_of(scene: &Scene, body: u32) -> Option<String> {
    let bodies = scene.resolve().unwrap();
    let name = bodies[body as usize].name.as_deref()?;
    name.split_once('/').map(|(case, _)| case.to_owned())
}

fn settled(scene: &Scene, steps: usize) -> World {
    let mut world = World::from_scene(scene).unwrap();
    for _ in 0..steps {
        world.step().unwrap();
    }
    world
}

/// The deepest resting penetration a heavy-on-light pair may keep: a centimetre, a
/// fifteenth of the smallest body here (the heap's 0.15 m balls).
const REST_DEPTH: f32 = 0.01;

/// Runs `heavy_on_light.ron` for 10 s; returns the deepest penetration of `case` and
/// how far its farthest-moved body ended from where it was built.
fn named_case(case: &str) -> (f32, f32) {
    let scene = load("heavy_on_light.ron");
    let start = scene.resolve().unwrap();
    let world = settled(&scene, 600);
    let deepest = penetrations(&world)
        .iter()
        .filter(|d| {
            case_of(&scene, d.a)
                .or_else(|| case_of(&scene, d.b))
                .as_deref()
                == Some(case)
        })
        .map(|d| d.depth)
        .fold(0.0, f32::max);
    let moved = world
        .bodies()
        .filter(|(id, _)| case_of(&scene, id.index()).as_deref() == Some(case))
        .map(|(id, b)| {
            b.pose()
                .translation
                .distance(start[id.index() as usize].position)
        })
        .fold(0.0, f32::max);
    assert!(moved > 0.0, "{case}: no body of the case moved at all");
    (deepest, moved)
}

/// The case stays as built (nothing squeezed out sideways or sunk through: each body
/// within 2 cm of where it started) and rests with no pair deeper than [`REST_DEPTH`].
fn assert_rests(case: &str) {
    let (deepest, moved) = named_case(case);
    assert!(
        moved < 0.02,
        "{case}: a body moved {moved} m from where it was built"
    );
    assert!(deepest <= REST_DEPTH, "{case}: rests {deepest} m deep");
}

#[test]
fn ten_tonne_box_on_ten_kilogram_ball_heavy_on_light_1_to_1000() {
    assert_rests("box_on_ball");
}

#[test]
fn two_box_stack_heavy_on_light_1_to_100() {
    assert_rests("stack_1_100");
}

#[test]
fn two_box_stack_heavy_on_light_1_to_1000() {
    assert_rests("stack_1_1000");
}

#[test]
fn heavy_plank_across_two_light_capsules_1_to_500() {
    assert_rests("plank_on_capsules");
}

/// The mixed heap of the report that named the weakness: 400 bodies, mass ratios up to
/// about 10⁴, 1,500 steps; no pair rests deeper than [`REST_DEPTH`] and nothing has
/// been pushed through the ground.
#[test]
fn mixed_heap_of_400_heavy_on_light_1500_steps() {
    let scene = load("heavy_heap.ron");
    let world = settled(&scene, scene.steps as usize);
    let depths = penetrations(&world);
    assert!(
        depths.len() > 400,
        "the heap rests in contact ({} pairs)",
        depths.len()
    );
    let deep: Vec<_> = depths.iter().filter(|d| d.depth > REST_DEPTH).collect();
    assert!(
        deep.is_empty(),
        "pairs deeper than {REST_DEPTH} m: {deep:?}"
    );
    for (id, b) in world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
    {
        assert!(
            b.pose().translation.y > 0.0,
            "{id:?} at {}",
            b.pose().translation
        );
    }
}
