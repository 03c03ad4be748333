//! `impact soak SCENE --steps N`: a long run that checks, every step, that nothing is
//! lost, and reports the figures that show it stays healthy: energy, memory, allocations.
//!
//! Checked every step: the state is finite (else the run stops there); no dynamic
//! body's centre passes below the ground's top (the highest top of the static boxes and
//! upward planes) while over the ground, nor leaves the ground's footprint; none goes
//! farther than 10 times the scene's initial extent (at least 100 m, at least the
//! ground's size) from where it started; the kinetic energy never exceeds the
//! mechanical energy the scene started with (kinetic plus potential above the ground,
//! 1% slack). Each violation is reported once per body and kind, with its step, and the
//! run goes on so that the figures cover all of it; the exit code is non-zero if any. Reported: peak and final resident memory
//! (VmHWM, VmRSS), and the allocations made by `World::step` after the warm-up (the
//! first tenth of the run, at most 1,000 steps), counted by the binary's allocator.

use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_sim::scene::{BodyKind, Effect, Scene};
use impact_sim::World;
use serde::Serialize;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The system allocator, counting allocations (one relaxed atomic add each).
pub struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards every call to `System` unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Arguments of `impact soak`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene (.ron).
    scene: PathBuf,
    /// Steps to take.
    #[arg(long)]
    steps: u64,
    /// Print the figures as one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// What a soak found.
#[derive(Serialize)]
struct Soak {
    scene: String,
    bodies: usize,
    steps: u64,
    seconds: f64,
    initial_mechanical_energy: f64,
    max_kinetic_energy: f64,
    max_kinetic_energy_step: u64,
    final_kinetic_energy: f64,
    lowest_centre_above_ground: f32,
    farthest_from_start: f32,
    warm_up_steps: u64,
    allocations_after_warm_up: u64,
    problems: Vec<String>,
    rss_after_warm_up_kb: Option<u64>,
    final_rss_kb: Option<u64>,
    peak_rss_kb: Option<u64>,
    state_hash: String,
}

/// A field of /proc/self/status in kB, where /proc exists.
fn proc_status_kb(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The ground: the highest top face of the static boxes or upward-facing static planes,
/// with its footprint on x and z (min, max; unbounded for a plane).
#[derive(Clone, Copy)]
struct Ground {
    top: f32,
    min: [f32; 2],
    max: [f32; 2],
}

impl Ground {
    fn under(&self, p: Vec3) -> bool {
        (self.min[0]..=self.max[0]).contains(&p.x) && (self.min[1]..=self.max[1]).contains(&p.z)
    }
}

fn ground(world: &World) -> Option<Ground> {
    world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Static)
        .filter_map(|(_, b)| {
            let c = b.pose().translation;
            match b.shape() {
                Shape::Box { half_extents: h } => Some(Ground {
                    top: c.y + h.y,
                    min: [c.x - h.x, c.z - h.z],
                    max: [c.x + h.x, c.z + h.z],
                }),
                Shape::Plane { normal, offset } if normal.y > 0.99 => Some(Ground {
                    top: offset / normal.y,
                    min: [f32::NEG_INFINITY; 2],
                    max: [f32::INFINITY; 2],
                }),
                _ => None,
            }
        })
        .max_by(|a, b| a.top.total_cmp(&b.top))
}

/// Violations, each reported once per body and kind.
#[derive(Default)]
struct Problems {
    seen: std::collections::BTreeSet<(u32, &'static str)>,
    lines: Vec<String>,
}

impl Problems {
    fn report(&mut self, body: u32, kind: &'static str, line: impl FnOnce() -> String) {
        if self.seen.insert((body, kind)) {
            self.lines.push(line());
        }
    }
}

fn gravity(scene: &Scene) -> f32 {
    scene
        .effects
        .iter()
        .filter_map(|e| match e {
            Effect::Gravity(g) => Some(g.length()),
            _ => None,
        })
        .next_back()
        .unwrap_or(0.0)
}

fn dynamic(world: &World) -> impl Iterator<Item = (u32, &impact_sim::Body)> {
    world
        .bodies()
        .filter(|(_, b)| b.kind() == BodyKind::Dynamic)
        .map(|(id, b)| (id.index(), b))
}

/// Runs `impact soak`.
pub fn soak(args: &Args) -> Result<(), String> {
    let (scene, mut world) = crate::load(&args.scene)?;
    let ground = ground(&world);
    let ground_top = ground.map(|g| g.top);
    let g = gravity(&scene) as f64;
    let starts: Vec<Vec3> = world.bodies().map(|(_, b)| b.pose().translation).collect();
    let (lo, hi) = starts.iter().filter(|p| p.is_finite()).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let ground_size = ground.map_or(0.0, |g| {
        let size = Vec3::new(g.max[0] - g.min[0], 0.0, g.max[1] - g.min[1]).length();
        if size.is_finite() {
            size
        } else {
            0.0
        }
    });
    let reach = (10.0 * (hi - lo).length()).max(100.0).max(ground_size);
    let potential: f64 = dynamic(&world)
        .map(|(_, b)| {
            let height = b.pose().translation.y - ground_top.unwrap_or(0.0);
            b.mass() as f64 * g * height.max(0.0) as f64
        })
        .sum();
    let initial = world.kinetic_energy() + potential;
    let bound = initial * 1.01 + 1e-6;
    let warm_up = (args.steps / 10).min(1_000);
    let bar = crate::progress(args.steps.min(u32::MAX as u64) as u32, &scene.name);
    let mut soak = Soak {
        scene: scene.name.clone(),
        bodies: world.body_count(),
        steps: args.steps,
        seconds: 0.0,
        initial_mechanical_energy: initial,
        max_kinetic_energy: 0.0,
        max_kinetic_energy_step: 0,
        final_kinetic_energy: 0.0,
        lowest_centre_above_ground: f32::INFINITY,
        farthest_from_start: 0.0,
        warm_up_steps: warm_up,
        allocations_after_warm_up: 0,
        problems: Vec::new(),
        rss_after_warm_up_kb: None,
        final_rss_kb: None,
        peak_rss_kb: None,
        state_hash: String::new(),
    };
    let start = Instant::now();
    let mut counted_from = 0;
    let mut problems = Problems::default();
    for step in 1..=args.steps {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let stepped = world.step().map(|_| ());
        if let Err(e) = stepped {
            bar.finish_and_clear();
            return Err(e.to_string());
        }
        if step > warm_up {
            soak.allocations_after_warm_up += ALLOCATIONS.load(Ordering::Relaxed) - before;
        }
        if step == warm_up {
            soak.rss_after_warm_up_kb = proc_status_kb("VmRSS:");
            counted_from = step;
        }
        if let Err(state) = world.checked_state_hash() {
            bar.finish_and_clear();
            return Err(format!("step {step}: {state}"));
        }
        let energy = world.kinetic_energy();
        if energy > soak.max_kinetic_energy {
            soak.max_kinetic_energy = energy;
            soak.max_kinetic_energy_step = step;
        }
        if energy > bound {
            problems.report(u32::MAX, "energy", || {
                format!("step {step}: kinetic energy {energy:.3} J exceeds the {initial:.3} J the scene started with")
            });
        }
        for (id, body) in dynamic(&world) {
            let p = body.pose().translation;
            if let Some(g) = ground {
                if !g.under(p) {
                    problems.report(id, "edge", || {
                        format!("step {step}: body {id} left the ground's footprint at ({:.2}, {:.2}, {:.2}), moving at {:.2} m/s", p.x, p.y, p.z, body.velocity().length())
                    });
                } else {
                    let above = p.y - g.top;
                    soak.lowest_centre_above_ground = soak.lowest_centre_above_ground.min(above);
                    if above < 0.0 {
                        problems.report(id, "ground", || {
                            format!("step {step}: body {id} went through the ground (centre {:.4} m below its top)", -above)
                        });
                    }
                }
            }
            let moved = (p - starts[id as usize]).length();
            soak.farthest_from_start = soak.farthest_from_start.max(moved);
            if moved > reach {
                problems.report(id, "lost", || {
                    format!("step {step}: body {id} is lost ({moved:.1} m from where it started, more than {reach:.1} m)")
                });
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    soak.seconds = start.elapsed().as_secs_f64();
    soak.final_kinetic_energy = world.kinetic_energy();
    soak.final_rss_kb = proc_status_kb("VmRSS:");
    soak.peak_rss_kb = proc_status_kb("VmHWM:");
    soak.state_hash = format!("{:016x}", world.state_hash());
    soak.problems = problems.lines.clone();
    if args.json {
        let text = serde_json::to_string_pretty(&soak).map_err(|e| e.to_string())?;
        println!("{text}");
    } else {
        print!("{}", table(&soak, counted_from));
        for line in &problems.lines {
            println!("PROBLEM {line}");
        }
    }
    if problems.lines.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{}: {} problems over {} steps",
            soak.scene,
            problems.lines.len(),
            soak.steps
        ))
    }
}

fn kb(v: Option<u64>) -> String {
    v.map_or("n/a".into(), |kb| format!("{:.1} MB", kb as f64 / 1024.0))
}

fn table(s: &Soak, counted_from: u64) -> String {
    let rows = [
        ("scene", s.scene.clone()),
        ("bodies", s.bodies.to_string()),
        ("steps", s.steps.to_string()),
        ("wall time (s)", format!("{:.1}", s.seconds)),
        (
            "initial mechanical energy (J)",
            format!("{:.3}", s.initial_mechanical_energy),
        ),
        (
            "max kinetic energy (J, step)",
            format!(
                "{:.3} ({})",
                s.max_kinetic_energy, s.max_kinetic_energy_step
            ),
        ),
        (
            "final kinetic energy (J)",
            format!("{:.6}", s.final_kinetic_energy),
        ),
        (
            "lowest centre above ground (m)",
            format!("{:.4}", s.lowest_centre_above_ground),
        ),
        (
            "farthest from start (m)",
            format!("{:.3}", s.farthest_from_start),
        ),
        (
            "allocations in World::step",
            format!(
                "{} (steps {}..={})",
                s.allocations_after_warm_up,
                counted_from + 1,
                s.steps
            ),
        ),
        ("RSS after warm-up", kb(s.rss_after_warm_up_kb)),
        ("RSS at the end", kb(s.final_rss_kb)),
        ("peak RSS (VmHWM)", kb(s.peak_rss_kb)),
        ("state hash", s.state_hash.clone()),
    ];
    let mut out = String::new();
    for (k, v) in rows {
        out.push_str(&format!("{k:<32}{v}\n"));
    }
    out
}
