//! Whole-step speed: impact against rapier3d on the same scenes.
//!
//! Both engines load the same RON fixture: the same bodies, time step, substeps
//! (rapier's `num_solver_iterations`), iterations per substep (rapier's
//! `num_internal_pgs_iterations`), friction, no restitution. Both run single-threaded
//! (rapier without its `parallel` feature), with sleeping off (no `Sleeping` effect;
//! `can_sleep(false)` on every rapier body) and CCD off (rapier's default).
//!
//! `step/falling_boxes` also times `impact_continuous`: the same scene with the
//! `Continuous` effect, where no body is fast enough to be swept (the stage's overhead).
//!
//! A measured step is one `step()` of a world that has run since its start; every
//! `RESET_AFTER` steps the world is rebuilt from the scene (outside the timing), so each
//! engine is measured over the same stretch of the same simulation.

use criterion::{criterion_group, Criterion};
use impact_sim::scene::Scene;
use impact_sim::World;
use rapier3d::prelude::*;
use std::time::{Duration, Instant};

const SCENES: [(&str, &str, u32); 4] = [
    ("falling_boxes", "fixtures/scenes/falling_boxes.ron", 300),
    ("large_pyramid", "fixtures/scenes/large_pyramid.ron", 500),
    // Complex shapes: 300 bodies onto a 256 × 256 heightfield, 1,000 into a
    // 20,352-triangle bowl; rapier gets the same heightfield and mesh (its
    // `FIX_INTERNAL_EDGES` on, the counterpart of our internal-edge handling).
    ("terrain", "fixtures/scenes/terrain.ron", 300),
    ("mesh_bowl", "fixtures/scenes/mesh_bowl.ron", 300),
];

fn scene(path: &str) -> Scene {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    Scene::load(full).unwrap_or_else(|e| panic!("{e}"))
}

fn rapier_world(scene: &Scene) -> PhysicsWorld {
    impact_oracle::rapier::rapier_world(scene)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// Times `iters` single steps of a world that persists between calls and is rebuilt
/// every `reset_after` steps.
fn timed_steps<W>(
    world: &mut Option<(W, u32)>,
    build: &dyn Fn() -> W,
    step: &dyn Fn(&mut W),
    reset_after: u32,
    iters: u64,
) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if world.as_ref().is_none_or(|(_, n)| *n >= reset_after) {
            *world = Some((build(), 0));
        }
        let (w, n) = world.as_mut().unwrap();
        let start = Instant::now();
        step(w);
        total += start.elapsed();
        *n += 1;
    }
    total
}

fn step(c: &mut Criterion) {
    for (name, path, reset_after) in SCENES {
        let scene = scene(path);
        let mut group = c.benchmark_group(format!("step/{name}"));
        group.sample_size(10);
        group.warm_up_time(Duration::from_secs(2));
        group.measurement_time(Duration::from_secs(15));

        let mut ours: Option<(World, u32)> = None;
        let build = || World::from_scene(&scene).unwrap();
        group.bench_function("impact", |b| {
            b.iter_custom(|iters| {
                timed_steps(
                    &mut ours,
                    &build,
                    &|w: &mut World| {
                        w.step().unwrap();
                    },
                    reset_after,
                    iters,
                )
            })
        });

        // The cost of the continuous stage where no body is fast: the same scene with
        // `Continuous` added, next to the plain one (target: within 10 %).
        if name == "falling_boxes" {
            let mut continuous = scene.clone();
            continuous
                .effects
                .push(impact_sim::scene::Effect::Continuous(Default::default()));
            let mut ours_ccd: Option<(World, u32)> = None;
            let build = || World::from_scene(&continuous).unwrap();
            group.bench_function("impact_continuous", |b| {
                b.iter_custom(|iters| {
                    timed_steps(
                        &mut ours_ccd,
                        &build,
                        &|w: &mut World| {
                            w.step().unwrap();
                        },
                        reset_after,
                        iters,
                    )
                })
            });
        }

        let mut theirs: Option<(PhysicsWorld, u32)> = None;
        let build = || rapier_world(&scene);
        group.bench_function("rapier3d", |b| {
            b.iter_custom(|iters| {
                timed_steps(
                    &mut theirs,
                    &build,
                    &|w: &mut PhysicsWorld| w.step(),
                    reset_after,
                    iters,
                )
            })
        });
        group.finish();
    }
}

criterion_group!(benches, step);

/// With `IMPACT_STEP_ONLY=<scene>:<engine>:<steps>` (engine `impact` or `rapier3d`), the
/// binary builds that scene's world and takes that many steps, untimed, then exits: the
/// run `valgrind --tool=callgrind --toggle-collect='*step*'` counts the instructions of
/// (see docs/complex-shapes.md). Otherwise it is the criterion benchmark.
fn main() {
    if let Ok(spec) = std::env::var("IMPACT_STEP_ONLY") {
        let mut it = spec.split(':');
        let (name, engine, steps) = (it.next(), it.next(), it.next());
        let steps: u32 = steps.and_then(|s| s.parse().ok()).unwrap_or(100);
        let (_, path, _) = SCENES
            .into_iter()
            .find(|s| Some(s.0) == name)
            .unwrap_or_else(|| panic!("IMPACT_STEP_ONLY: no scene {name:?}"));
        let scene = scene(path);
        match engine {
            Some("impact") => {
                let mut w = World::from_scene(&scene).unwrap();
                (0..steps).for_each(|_| step_impact(&mut w));
            }
            Some("rapier3d") => {
                let mut w = rapier_world(&scene);
                (0..steps).for_each(|_| step_rapier(&mut w));
            }
            other => panic!("IMPACT_STEP_ONLY: no engine {other:?}"),
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

/// One step of impact's world (its own function, for callgrind's `--toggle-collect`).
#[inline(never)]
fn step_impact(w: &mut World) {
    w.step().unwrap();
}

/// One step of rapier's world (its own function, for callgrind's `--toggle-collect`).
#[inline(never)]
fn step_rapier(w: &mut PhysicsWorld) {
    w.step();
}
