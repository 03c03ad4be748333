//! What recording costs.
//!
//! `record/pyramid`: crash-safe recording of a scene, the pyramid stepped alone, stepped
//! and recorded to a file flushed after every step (what `impact run --record` does), and
//! recorded with the file flushed only at the end.
//!
//! `record/game_loop`: a live session, the game-loop example's 600 frames (529 steps of
//! 4 to 12 bodies, an edit or more before every step, a pick every 90 frames) played
//! alone and played while recorded as the example records it (every edit and pick
//! through the recorder, flushed once a second of play, a keyframe every 300 steps).
//!
//! A measured iteration is a run from the initial state (world and file made outside the
//! timing); the recording is written to a temporary file.

// The game of the example: its pub fields are read by the example, not here.
#[allow(dead_code)]
#[path = "../crates/sim/examples/game_loop/game.rs"]
mod game;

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

/// Frames of the game loop per measured iteration (as the test command runs it).
const FRAMES: u32 = 600;

fn game_loop(c: &mut Criterion) {
    let file = std::env::temp_dir().join(format!("impact-bench-game-{}.rec", std::process::id()));
    let mut group = c.benchmark_group("record/game_loop");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(2));
    group.measurement_time(Duration::from_secs(10));
    for (label, sink) in [
        ("play only", None),
        ("play and record to memory", Some(false)),
        ("play and record to a file", Some(true)),
    ] {
        group.bench_function(label, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut game = game::Game::new().unwrap();
                    // A new file each time, as a game writes: ext4 writes back a file that
                    // is truncated and rewritten when it is closed, which is not the cost
                    // of recording.
                    let _ = std::fs::remove_file(&file);
                    let start = Instant::now();
                    match sink {
                        Some(true) => game.record_to(&file, 300).unwrap(),
                        Some(false) => game.record_into(Box::new(Vec::new()), 300).unwrap(),
                        None => {}
                    }
                    for frame in 0..FRAMES {
                        game.frame(frame).unwrap();
                    }
                    game.finish_recording().unwrap();
                    total += start.elapsed();
                }
                total
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_file(&file);
}

criterion_group!(benches, record, game_loop);
criterion_main!(benches);
