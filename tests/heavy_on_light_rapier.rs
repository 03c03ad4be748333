//! Heavy on light, side by side with rapier3d: the named cases of
//! `fixtures/scenes/heavy_on_light.ron` and the 400-body `heavy_heap.ron` run in impact
//! and in a rapier3d world built from the same scene file, and impact's deepest resting
//! penetration may exceed rapier's nowhere (by more than [`TOLERANCE`]); where
//! rapier3d's case collapses (the light body squeezed out), impact's must stand.
//!
//! Both worlds are measured with one yardstick: parry3d's exact contact query on the
//! final poses, with the same parry shapes (the rapier colliders') for both.

use impact_sim::scene::Scene;
use impact_sim::World;
use rapier3d::parry::math::Pose as PPose;
use rapier3d::parry::shape::Shape as PShape;
use rapier3d::prelude::*;

/// How much deeper than rapier3d impact may rest, metres: a millimetre, a twentieth of
/// the smallest body in the cases (a 0.15 m ball of the heap) and below what either
/// engine's soft contacts hold at 1:1.
const TOLERANCE: f32 = 1e-3;

fn scene(name: &str) -> Scene {
    let path = format!("{}/fixtures/scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    Scene::load(path).unwrap_or_else(|e| panic!("{e}"))
}

fn rapier_world(scene: &Scene) -> (PhysicsWorld, Vec<ColliderHandle>) {
    impact_oracle::rapier::rapier_world(scene).unwrap_or_else(|e| panic!("{e}"))
}

/// Deepest penetration of each body pair (`i < j`, by scene order) on these poses,
/// metres; pairs that do not overlap are left out.
fn penetrations(shapes: &[&dyn PShape], poses: &[PPose]) -> Vec<(usize, usize, f32)> {
    let aabbs: Vec<_> = shapes
        .iter()
        .zip(poses)
        .map(|(s, p)| s.compute_aabb(p))
        .collect();
    let mut out = Vec::new();
    for i in 0..shapes.len() {
        for j in i + 1..shapes.len() {
            if !aabbs[i].intersects(&aabbs[j]) {
                continue;
            }
            let c =
                rapier3d::parry::query::contact(&poses[i], shapes[i], &poses[j], shapes[j], 0.0)
                    .expect("sphere, capsule and box pairs are supported");
            if let Some(c) = c.filter(|c| c.dist < 0.0) {
                out.push((i, j, -c.dist));
            }
        }
    }
    out
}

/// One engine's end of a run: each body pair's penetration (`i < j`, by scene order)
/// and each body's final position.
struct End {
    depths: Vec<(usize, usize, f32)>,
    positions: Vec<glam::Vec3>,
}

/// Runs `steps` steps of the scene in both engines; returns impact's end and rapier3d's.
fn side_by_side(scene: &Scene, steps: usize) -> (End, End) {
    let mut ours = World::from_scene(scene).unwrap();
    let (mut theirs, handles) = rapier_world(scene);
    for _ in 0..steps {
        ours.step().unwrap();
        theirs.step();
    }
    let shapes: Vec<&dyn PShape> = handles
        .iter()
        .map(|&h| theirs.colliders[h].shape())
        .collect();
    let our_poses: Vec<PPose> = ours
        .bodies()
        .map(|(_, b)| {
            let p = b.pose();
            PPose::from_parts(p.translation, p.rotation)
        })
        .collect();
    let their_poses: Vec<PPose> = handles
        .iter()
        .map(|&h| *theirs.colliders[h].position())
        .collect();
    let end = |poses: &[PPose]| End {
        depths: penetrations(&shapes, poses),
        positions: poses.iter().map(|p| p.translation).collect(),
    };
    (end(&our_poses), end(&their_poses))
}

fn deepest<'a>(depths: impl IntoIterator<Item = &'a (usize, usize, f32)>) -> f32 {
    depths.into_iter().map(|d| d.2).fold(0.0, f32::max)
}

#[test]
fn named_cases_rest_no_deeper_than_rapier3d() {
    let scene = scene("heavy_on_light.ron");
    let bodies = scene.resolve().unwrap();
    // The case of a pair: the `case/` prefix of its dynamic body's name.
    let case = |i: usize| {
        bodies[i]
            .name
            .as_deref()
            .and_then(|n| n.split_once('/'))
            .map(|c| c.0)
    };
    let mut cases: Vec<&str> = (0..bodies.len()).filter_map(case).collect();
    cases.dedup();
    assert_eq!(cases.len(), 4, "{cases:?}");
    let (ours, theirs) = side_by_side(&scene, 600);
    let of = |name: &str, end: &End| {
        let depth = deepest(
            end.depths
                .iter()
                .filter(|&&(i, j, _)| case(i).or(case(j)) == Some(name)),
        );
        // A case stands while every body is within 2 cm sideways of where it was built
        // (sinking is what the depth measures): a light body squeezed out from under
        // the heavy one leaves no heavy-on-light contact to compare.
        let sideways = |v: glam::Vec3| glam::Vec2::new(v.x, v.z).length();
        let stands = (0..bodies.len())
            .filter(|&i| case(i) == Some(name))
            .all(|i| sideways(end.positions[i] - bodies[i].position) < 0.02);
        (depth, stands)
    };
    let mut worse = Vec::new();
    for name in cases {
        let ((o, ours_stand), (t, theirs_stand)) = (of(name, &ours), of(name, &theirs));
        let verdict = |s: bool| if s { "stands" } else { "collapsed" };
        println!(
            "{name}: impact {:.2} mm ({}), rapier3d {:.2} mm ({})",
            o * 1e3,
            verdict(ours_stand),
            t * 1e3,
            verdict(theirs_stand)
        );
        let fine = match (ours_stand, theirs_stand) {
            (true, false) => true,
            (true, true) => o <= t + TOLERANCE,
            (false, _) => false,
        };
        if !fine {
            worse.push(name);
        }
    }
    assert!(worse.is_empty(), "worse than rapier3d: {worse:?}");
}

#[test]
fn mixed_heap_rests_no_deeper_than_rapier3d() {
    let scene = scene("heavy_heap.ron");
    let (ours, theirs) = side_by_side(&scene, scene.steps as usize);
    let over = |e: &End, t: f32| e.depths.iter().filter(|p| p.2 > t).count();
    let (o, t) = (deepest(&ours.depths), deepest(&theirs.depths));
    println!(
        "heavy_heap: impact {:.2} mm ({} pairs > 1 cm), rapier3d {:.2} mm ({} pairs > 1 cm)",
        o * 1e3,
        over(&ours, 0.01),
        t * 1e3,
        over(&theirs, 0.01)
    );
    assert!(o <= t + TOLERANCE, "impact {o} m, rapier3d {t} m");
}

/// The mass-ratio sweep: a unit cube of `ratio` kg on a 1 kg one on the ground, 1:1 to
/// 1:10⁴, 600 steps in each engine. impact may rest no deeper than rapier3d anywhere on
/// the sweep (or stand where rapier's stack collapses); the printed rows are the table of
/// `docs/heavy-on-light.md`.
#[test]
fn mass_ratio_sweep_rests_no_deeper_than_rapier3d() {
    println!("| mass ratio | impact mm | rapier3d mm |");
    println!("|---|---:|---:|");
    for ratio in [1.0f32, 10.0, 100.0, 1_000.0, 10_000.0] {
        let text = format!(
            r#"Scene(dt: 0.016666668, substeps: 4, iterations: 1, steps: 600,
                broad_phase: SweepAndPrune,
                effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5)],
                bodies: [
                    Body(shape: Box(half_extents: (5.0, 0.5, 5.0)), position: (0.0, -0.5, 0.0), kind: Static),
                    Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 0.5, 0.0), mass: Mass(1.0)),
                    Body(shape: Box(half_extents: (0.5, 0.5, 0.5)), position: (0.0, 1.5, 0.0), mass: Mass({ratio:?})),
                ])"#
        );
        let scene = Scene::from_ron_str(&text, "sweep").unwrap();
        let bodies = scene.resolve().unwrap();
        let (ours, theirs) = side_by_side(&scene, 600);
        let stands = |end: &End| {
            (1..bodies.len()).all(|i| {
                let d = end.positions[i] - bodies[i].position;
                glam::Vec2::new(d.x, d.z).length() < 0.02
            })
        };
        let (o, t) = (deepest(&ours.depths), deepest(&theirs.depths));
        let shown = |depth: f32, stands: bool| {
            if stands {
                format!("{:.2}", depth * 1e3)
            } else {
                "collapsed".to_string()
            }
        };
        println!(
            "| 1:{ratio} | {} | {} |",
            shown(o, stands(&ours)),
            shown(t, stands(&theirs))
        );
        assert!(stands(&ours), "1:{ratio}: impact's stack collapsed");
        assert!(
            !stands(&theirs) || o <= t + TOLERANCE,
            "1:{ratio}: impact {o} m deeper than rapier3d {t} m"
        );
    }
}
