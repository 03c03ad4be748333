//! `impact`: run, benchmark, record and replay simulation scenes; export and detect
//! MuJoCo cross-check scenes.
//!
//! ```text
//! impact run fixtures/scenes/pyramid.ron --steps 600
//! impact run fixtures/scenes/falling_boxes.ron --json
//! impact bench fixtures/scenes/falling_boxes.ron fixtures/scenes/large_pyramid.ron --csv bench.csv
//! impact run fixtures/scenes/falling_boxes.ron --record boxes.rec && impact replay boxes.rec
//! impact replay boxes.rec --detect-only
//! impact export-mujoco boxes.rec -o boxes.xcheck.json --frames 50
//! impact contacts boxes.xcheck.json -o boxes.result.json
//! impact report accuracy -o benches/report
//! impact rays mesh.obj rays.json -o hits.json --structure bvh-aabb
//! impact inside mesh.obj points.json -o inside.json
//! impact soak fixtures/scenes/pyramid.ron --steps 100000
//! ```

mod mesh;
mod record;
mod replay;
mod report;
mod soak;
mod summary;
mod xcheck;

use clap::{Parser, Subcommand};
use impact_sim::scene::Scene;
use impact_sim::World;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use summary::{BenchRow, RunSummary};

#[derive(Parser)]
#[command(
    name = "impact",
    version,
    about = "Run, benchmark, record and replay impact simulation scenes; MuJoCo cross-check files"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Step a scene and print a summary table (or JSON).
    Run {
        /// The scene (.ron).
        scene: PathBuf,
        /// Steps to take (default: the scene's `steps`).
        #[arg(long)]
        steps: Option<u32>,
        /// Print the summary as one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Also write a recording (scene, initial state, per-step poses and state hashes)
        /// to this file, for `impact replay`.
        #[arg(long, value_name = "FILE")]
        record: Option<PathBuf>,
    },
    /// Median milliseconds per step and per stage, for each scene.
    Bench {
        /// The scenes (.ron).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Steps per scene (default: each scene's `steps`).
        #[arg(long)]
        steps: Option<u32>,
        /// Also write the results as CSV to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Re-simulate a recording and check every step bit for bit (exit code 0 only if all
    /// match), or run its poses through collision detection alone.
    Replay(replay::Args),
    /// Write an xcheck-scene/1 JSON file from a scene (simulated) or a recording.
    ExportMujoco(xcheck::ExportArgs),
    /// Run our collision detection on every frame of an xcheck-scene/1 file and write
    /// xcheck-result/1.
    Contacts(xcheck::ContactsArgs),
    /// Write a measured report (`impact report accuracy -o DIR`).
    Report {
        #[command(subcommand)]
        which: report::ReportCommand,
    },
    /// First hit of every ray of an impact-rays/1 file on an OBJ mesh (impact-hits/1).
    Rays(mesh::RaysArgs),
    /// Whether each point of an impact-points/1 file is inside a closed OBJ mesh
    /// (impact-inside/1; the surface counts as inside).
    Inside(mesh::InsideArgs),
    /// A long run checked every step (finite, nothing through the ground or lost, energy
    /// bounded), reporting energy, peak memory and allocations after the warm-up.
    Soak(soak::Args),
}

#[global_allocator]
static ALLOCATOR: soak::Counting = soak::Counting;

/// Runs longer than this many steps show a progress bar (on a terminal).
const PROGRESS_THRESHOLD: u32 = 100;

fn load(path: &PathBuf) -> Result<(Scene, World), String> {
    let scene = Scene::load(path).map_err(|e| e.to_string())?;
    let world = World::from_scene(&scene).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((scene, world))
}

/// A progress bar over `steps` (hidden below [`PROGRESS_THRESHOLD`]).
fn progress(steps: u32, label: &str) -> ProgressBar {
    if steps < PROGRESS_THRESHOLD {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(steps as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} steps ({per_sec}, eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(label.to_owned());
    bar
}

fn run(
    path: &PathBuf,
    steps: Option<u32>,
    json: bool,
    record: Option<&PathBuf>,
) -> Result<(), String> {
    let (scene, mut world) = load(path)?;
    let steps = steps.unwrap_or(scene.steps);
    let mut recording = record
        .map(|file| record::RecordFile::create(file, &scene, &world))
        .transpose()?;
    let bar = progress(steps, &scene.name);
    let mut summary = RunSummary::new(&scene, world.body_count());
    let mut warned = false;
    for step in 1..=steps {
        let report = match world.step() {
            Ok(report) => report,
            Err(e) => {
                bar.finish_and_clear();
                return Err(e.to_string());
            }
        };
        if report.pairs_over_limit > 0 && !warned {
            warned = true;
            bar.suspend(|| {
                eprintln!(
                    "impact: step {step}: {} of {} candidate pairs are past the limit of {} and got no contact (bodies spawned inside each other?)",
                    report.pairs_over_limit,
                    report.candidate_pairs,
                    impact_sim::pipeline::pair_limit(report.bodies)
                )
            });
        }
        summary.add(report);
        if let Some(e) = recording
            .as_mut()
            .and_then(|file| file.record(&world).err())
        {
            bar.finish_and_clear();
            return Err(match recording.take() {
                Some(file) => file.abandon(e),
                None => e.to_string(),
            });
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(file) = recording {
        eprintln!("{}", file.finish()?);
    }
    summary.finish(&world);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", summary.table());
    }
    Ok(())
}

fn bench(paths: &[PathBuf], steps: Option<u32>, csv: Option<&PathBuf>) -> Result<(), String> {
    let mut rows = Vec::new();
    for path in paths {
        let (scene, mut world) = load(path)?;
        let steps = steps.unwrap_or(scene.steps).max(1);
        let bar = progress(steps, &scene.name);
        let mut reports = Vec::with_capacity(steps as usize);
        for _ in 0..steps {
            reports.push(
                *world
                    .step()
                    .map_err(|e| format!("{}: {e}", path.display()))?,
            );
            bar.inc(1);
        }
        bar.finish_and_clear();
        rows.push(BenchRow::new(&scene, path, world.body_count(), &reports));
    }
    print!("{}", summary::bench_table(&rows));
    if let Some(file) = csv {
        summary::write_bench_csv(&rows, file).map_err(|e| format!("{}: {e}", file.display()))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run {
            scene,
            steps,
            json,
            record,
        } => run(scene, *steps, *json, record.as_ref()),
        Command::Bench { scenes, steps, csv } => bench(scenes, *steps, csv.as_ref()),
        Command::Replay(args) => replay::replay(args),
        Command::ExportMujoco(args) => xcheck::export_mujoco(args),
        Command::Contacts(args) => xcheck::contacts(args),
        Command::Report { which } => report::report(which),
        Command::Rays(args) => mesh::rays(args),
        Command::Inside(args) => mesh::inside(args),
        Command::Soak(args) => soak::soak(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("impact: {message}");
            ExitCode::FAILURE
        }
    }
}
