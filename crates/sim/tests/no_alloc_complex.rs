//! `World::step` allocates nothing in steady state with meshes, heightfields and
//! compounds: bodies sliding and rolling over a mesh (its triangles under them changing
//! every step) and a heightfield, and compounds against both and each other. (Its own
//! test binary with one test, so the counter sees only this test.)

use impact_sim::{scene::Scene, World};
use impact_testkit::alloc::allocations;

#[global_allocator]
static GLOBAL: impact_testkit::alloc::Counting = impact_testkit::alloc::Counting;

#[test]
fn steady_state_steps_with_complex_shapes_allocate_nothing() {
    let l = "Compound(children: [Child(shape: Box(half_extents: (0.5, 0.1, 0.15))), Child(shape: Box(half_extents: (0.1, 0.35, 0.15)), position: (-0.4, 0.45, 0.0))])";
    let text = format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact()],
           bodies: [
             Body(shape: TriMesh(mesh: Terrain(cells: (40, 40), size: 20.0, height: 0.0, seed: 1)), position: (-10.0, 0.0, 10.0), kind: Static),
             Body(shape: HeightField(cell_size: 0.5, heights: Noise(rows: 41, columns: 41, amplitude: 0.0, seed: 1)), position: (10.0, 0.0, -10.0), kind: Static),
             Body(shape: Sphere(radius: 0.25), position: (-8.0, 0.25, 0.0), velocity: (0.4, 0.0, 0.1)),
             Body(shape: Box(half_extents: (0.2, 0.2, 0.2)), position: (12.0, 0.2, 0.0), velocity: (0.5, 0.0, 0.2)),
             Body(shape: {l}, position: (-4.0, 0.1, 2.0), velocity: (0.3, 0.0, 0.0)),
             Body(shape: {l}, position: (-4.0, 0.35, 2.0), velocity: (0.3, 0.0, 0.0)),
             Body(shape: {l}, position: (14.0, 0.1, 8.0), velocity: (0.3, 0.0, 0.1)),
           ])"
    );
    let scene = Scene::from_ron_str(&text, "alloc").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    // Long enough for every buffer to reach the most this scene needs.
    for _ in 0..420 {
        world.step().unwrap();
    }
    let before = allocations();
    for _ in 0..300 {
        world.step().unwrap();
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "{during} allocations in 300 steady-state steps");
    // Everything was still moving over the surfaces (no friction), and touching them.
    assert!(world.report().touching_pairs >= 5, "{:?}", world.report());
    let moving = world
        .bodies()
        .filter(|(_, b)| b.velocity().length() > 0.05)
        .count();
    assert!(moving >= 4, "{moving} bodies still sliding");
}
