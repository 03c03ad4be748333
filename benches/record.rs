//! What crash-safe recording costs: the pyramid scene stepped alone, stepped and recorded
//! to a file flushed after every step (what `impact run --record` does), and recorded with
//! the file flushed only at the end.
//!
//! A measured iteration is a run of `STEPS` steps from the scene's initial state (world
//! and file made outside the timing); the recording is written to a temporary file.

use criterion::{criterion_group, criterion_main, Criterion};
use impact_sim::record::Recorder;
use impact_sim::scene::Scene;
use impact_sim::World;
use std::fs::File;
use std::io::BufWriter;
use std::time::{Duration, Instant};

const STEPS: usize = 120;

fn record(c: &mut Criterion) {
    let path = format!("{}/fixtures/scenes/pyramid.ron", env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let file = std::env::temp_dir().join(format!("impact-bench-{}.rec", std::process::id()));
    let mut group = c.benchmark_group("record/pyramid");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(2));
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("step only", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let mut world = World::from_scene(&scene).unwrap();
                let start = Instant::now();
                for _ in 0..STEPS {
                    world.step().unwrap();
                }
                total += start.elapsed();
            }
            total
        })
    });
    for (label, flush_every) in [("flush every step", 1), ("flush at the end", 0)] {
        group.bench_function(label, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut world = World::from_scene(&scene).unwrap();
                    let out = BufWriter::new(File::create(&file).unwrap());
                    let mut recorder = Recorder::new(out, &scene, &world).unwrap();
                    recorder.set_flush_interval(flush_every);
                    let start = Instant::now();
                    for _ in 0..STEPS {
                        world.step().unwrap();
                        recorder.record(&world).unwrap();
                    }
                    recorder.finish().unwrap();
                    total += start.elapsed();
                }
                total
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_file(&file);
}

criterion_group!(benches, record);
criterion_main!(benches);
