//! Heavy bodies resting on light ones, where soft-step and PGS solvers leave pairs
//! squeezed into each other: a 10 t box on a 10 kg ball, 1:100 and 1:1,000 two-box
//! stacks, a 1 t plank across two 2 kg capsules (`heavy_on_light.ron`), and a 400-body
//! heap with mass ratios up to 10⁴ (`heavy_heap.ron`). Each settles with the scene's
//! default settings; the resting penetration is then measured on the final poses by the
//! exact contact query, not read from the solver's (possibly recycled) manifolds.

use impact_sim::scene::{BodyKind, Scene};
use impact_sim::{BodyId, World};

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
            let depth = m
                .points
                .iter()
                .map(|p| -p.distance)
                .fold(0.0f32, f32::max);
            Some(Depth {
                a: a.0,
                b: b.0,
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
        world.step();
    }
    world
}

/// Deepest resting penetration per case of `heavy_on_light.ron` after 10 s.
fn named_cases() -> Vec<(String, f32)> {
    let scene = load("heavy_on_light.ron");
    let world = settled(&scene, 600);
    let depths = penetrations(&world);
    let mut cases: Vec<(String, f32)> = Vec::new();
    for d in depths {
        let case = case_of(&scene, d.a).or_else(|| case_of(&scene, d.b)).unwrap();
        match cases.iter_mut().find(|(c, _)| *c == case) {
            Some((_, deepest)) => *deepest = deepest.max(d.depth),
            None => cases.push((case, d.depth)),
        }
    }
    cases.sort_by(|x, y| x.0.cmp(&y.0));
    cases
}

#[test]
fn print_baseline() {
    for (case, depth) in named_cases() {
        println!("{case}: {:.2} mm", depth * 1e3);
    }
    let scene = load("heavy_heap.ron");
    let world = settled(&scene, 1500);
    let depths = penetrations(&world);
    let deeper = |t: f32| depths.iter().filter(|d| d.depth > t).count();
    println!(
        "heap: deepest {:.2} mm, {} pairs > 2 cm, {} > 1 cm",
        depths[0].depth * 1e3,
        deeper(0.02),
        deeper(0.01)
    );
    for d in &depths[..5] {
        let (a, b) = (world.body(BodyId(d.a)).unwrap(), world.body(BodyId(d.b)).unwrap());
        println!("  {:.1} mm  {:?} {:.2} kg  /  {:?} {:.2} kg", d.depth * 1e3, a.kind(), a.mass(), b.kind(), b.mass());
    }
    let fast = world.bodies().filter(|(_, b)| b.kind() == BodyKind::Dynamic && (b.velocity().length() > 1.0 || b.pose().translation.y < -1.0)).count();
    println!("heap: bodies moving or fallen: {fast}, KE {}", world.kinetic_energy());
}

#[test]
fn print_poses() {
    let scene = load("heavy_on_light.ron");
    let world = settled(&scene, 600);
    for (id, b) in world.bodies() {
        println!("{:?} {:?} {}", id, scene.resolve().unwrap()[id.0 as usize].name, b.pose().translation);
    }
    let scene = load("heavy_heap.ron");
    let world = settled(&scene, 1500);
    for (id, b) in world.bodies() {
        if b.pose().translation.y < 0.0 || b.velocity().length() > 1.0 {
            println!("{:?} {} {} m {}", id, b.pose().translation, b.velocity(), b.mass());
        }
    }
}
