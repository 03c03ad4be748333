//! Scaling run: time per body per frame against N for each of our broad phases on the
//! benchmark scene (`impact_testkit::moving_boxes`, mixed sizes, constant density). Reports
//! wall time and this thread's CPU time (Linux `schedstat`); the per-body figure and its
//! ratio to N = 10,000 use CPU time when available, as it is steadier on a shared machine.
//!
//! `cargo run --release -p impact-broad --example scaling -- --max 1000000`
//! (`--max N` limits the largest scene, `--frames F` the timed frames per size,
//! `--scene uniform|resting` picks another scene).

use clap::Parser;
use impact_broad::{BroadPhase, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_testkit::moving_boxes::{MovingBoxes, Sizes};
use std::time::{Duration, Instant};

/// What to time.
#[derive(Parser)]
#[command(about = "Time per body per frame against N for each broad phase")]
struct Args {
    /// The largest scene (sizes are 1,000, 10,000, 100,000 and 1,000,000 up to this).
    #[arg(long, default_value_t = 1_000_000)]
    max: usize,
    /// Timed frames per size.
    #[arg(long, default_value_t = 20)]
    frames: u32,
    /// The scene: mixed, uniform or resting.
    #[arg(long = "scene", value_name = "SCENE", default_value = "mixed")]
    sizes: Sizes,
}

/// CPU time this thread has run, from `/proc/thread-self/schedstat` (Linux), in ns: on a
/// shared machine it is far steadier than the wall clock.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Mean wall and CPU time of a frame (update the moved bodies + pairs) over `frames`
/// frames after a warm-up, and the mean pair count.
fn time_phase(
    phase: &mut dyn BroadPhase,
    scene: &MovingBoxes,
    frames: u32,
) -> (Duration, Option<Duration>, f64) {
    let (mut boxes, mut out) = (Vec::new(), Vec::new());
    // The fat boxes made at insertion take about ten frames to start escaping: time the
    // steady state, not the flattering first frames.
    const WARM_UP: u32 = 30;
    let (mut wall, mut cpu) = (Duration::ZERO, Some(0u64));
    let mut pairs = 0usize;
    for frame in 0..WARM_UP + frames {
        scene.aabbs_at(frame, &mut boxes);
        let cpu_start = thread_cpu_ns();
        let start = Instant::now();
        scene.feed(phase, &boxes, frame == 0);
        phase.pairs(&mut out);
        if frame >= WARM_UP {
            wall += start.elapsed();
            cpu = match (cpu, cpu_start, thread_cpu_ns()) {
                (Some(c), Some(a), Some(b)) => Some(c + (b - a)),
                _ => None,
            };
            pairs += out.len();
        }
    }
    let cpu = cpu.map(|c| Duration::from_nanos(c / frames as u64));
    (wall / frames, cpu, pairs as f64 / frames as f64)
}

fn main() {
    let args = Args::parse();
    let sizes: Vec<usize> = [1_000, 10_000, 100_000, 1_000_000]
        .into_iter()
        .filter(|&n| n <= args.max)
        .collect();
    println!(
        "scene {}, {} timed frames per size",
        args.sizes.name(),
        args.frames
    );
    println!(
        "{:>9} {:>6} {:>13} {:>12} {:>14} {:>12} {:>10}",
        "N",
        "phase",
        "wall ms/frame",
        "cpu ms/frame",
        "cpu ns/body/fr",
        "vs N=10,000",
        "pairs/body"
    );
    let mut at_10k = [None; 3];
    for &n in &sizes {
        let scene = MovingBoxes::new(args.sizes, n, 1);
        let phases: [(&str, Box<dyn BroadPhase>); 3] = [
            ("sap", Box::new(SweepAndPrune::new())),
            ("grid", Box::new(UniformGrid::new())),
            ("bvh", Box::new(DynamicBvh::new(0.3))),
        ];
        for (k, (name, mut phase)) in phases.into_iter().enumerate() {
            // Small scenes get more frames, so every size is timed over similar work.
            let frames = if n >= 1_000_000 {
                args.frames.div_ceil(2).max(1)
            } else {
                args.frames * (100_000 / n as u32).max(1)
            };
            let (wall, cpu, pairs) = time_phase(phase.as_mut(), &scene, frames);
            let per_body = cpu.unwrap_or(wall).as_nanos() as f64 / n as f64;
            if n == 10_000 {
                at_10k[k] = Some(per_body);
            }
            let ratio = at_10k[k].map_or("-".to_string(), |r| format!("{:.2}x", per_body / r));
            let cpu_ms = cpu.map_or("-".to_string(), |c| format!("{:.3}", c.as_secs_f64() * 1e3));
            println!(
                "{n:>9} {name:>6} {:>13.3} {cpu_ms:>12} {per_body:>14.1} {ratio:>12} {:>10.2}",
                wall.as_secs_f64() * 1e3,
                pairs / n as f64
            );
        }
    }
}
