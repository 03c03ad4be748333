//! # impact-report
//!
//! `impact report accuracy`: what accuracy costs in time, measured on the machine that
//! runs it. [`run`] regenerates a markdown report and its SVG plots from scratch:
//!
//! 1. bounding volumes fitted to `fixtures/shapes/` under random rotations: bytes, ns per
//!    overlap and ray test, fit and re-bound time, tightness ρ, false-positive rate
//!    against the exact test between the shapes' convex hulls on near-miss poses;
//! 2. the cost model T = N_v·C_v + N_p·C_p on a BVH over a triangle mesh, per volume;
//! 3. broad phases: ms per frame against N, grid cell size and BVH margin sweeps;
//! 4. simulation: substeps and iterations against penetration, drift and ms per step,
//!    contact reduction, f32 error against distance from the origin;
//! 5. the BVH over each volume kind on the ray benchmarks' meshes: build, memory, nodes
//!    and triangles per ray, ns per ray against the cost model.
//! 6. object or space partitioning: the BVH against grid, octrees, kd-tree and BSP tree
//!    on the same meshes;
//! 7. low-level optimisation: circle points by `sin`/`cos` or a rotation recurrence
//!    (and its drift), ray–sphere in its algebraic and geometric forms.
//!
//! Every timing comes from a small harness (median of batches, `black_box`): the numbers
//! are measurements, and nothing asserts on them. [`ReportConfig::quick`] runs the same
//! code on small sizes, in a few seconds.
#![warn(missing_docs)]

mod broad;
mod bvh_volumes;
mod cost_model;
mod low_level;
mod machine;
mod partitions;
mod plot;
mod progress;
mod sim;
mod table;
mod timing;
mod volumes;

pub use broad::{BroadRow, SweepRow};
pub use bvh_volumes::BvhVolumeRow;
pub use cost_model::{CostRow, BVH_KINDS};
pub use low_level::{CircleRow, Grazing, LowLevel};
pub use machine::Machine;
pub use partitions::PartitionRow;
pub use progress::Progress;
pub use sim::{ReductionRow, ShiftRow, SolverRow};
pub use timing::median;
pub use volumes::{Kind, ReboundRow, ShapeRow, VolumeRow};

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What to measure and how much: [`ReportConfig::full`] for the committed report,
/// [`ReportConfig::quick`] for tests.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportConfig {
    /// Small sizes everywhere (seconds, not minutes); stated in the report.
    pub quick: bool,
    /// Seed of every random choice (poses, rays, queries).
    pub seed: u64,
    /// The `.xyz` point sets (`fixtures/shapes/`).
    pub shapes_dir: PathBuf,
    /// The scenes (`fixtures/scenes/`): the simulation section loads `sim_scene` from here.
    pub scenes_dir: PathBuf,
    /// Keep every `point_stride`-th point of each shape (1: all).
    pub point_stride: usize,
    /// Random rotations each shape is fitted under.
    pub rotations: usize,
    /// Near-miss poses per shape for the false-positive rate.
    pub near_miss_poses: usize,
    /// Bisection steps to find the touching distance of a near-miss pose.
    pub bisection_steps: u32,
    /// Torus mesh resolution (around the ring, around the tube) for the BVH cost model.
    pub mesh: (usize, usize),
    /// Query poses of the BVH cost model.
    pub queries: usize,
    /// Body counts of the broad-phase scaling run.
    pub broad_sizes: Vec<usize>,
    /// Largest body count given to `BruteForce`.
    pub brute_force_max: usize,
    /// Bodies in the grid cell-size and BVH margin sweeps.
    pub sweep_bodies: usize,
    /// The simulation scene file in `scenes_dir`.
    pub sim_scene: String,
    /// A second scene for the contact-reduction runs, its boxes yawed against each
    /// other so that manifolds exceed 4 points.
    pub reduction_scene: String,
    /// Steps before the simulation measurements start (settling).
    pub settle_steps: u32,
    /// Steps measured after settling.
    pub measure_steps: u32,
    /// Wall-time budget of one micro-measurement (split into batches).
    pub timing_budget: Duration,
}

fn repo_dir(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(sub)
}

impl ReportConfig {
    /// The committed report's sizes (a few minutes on two cores).
    pub fn full() -> Self {
        ReportConfig {
            quick: false,
            seed: 0x1DEA_5EED,
            shapes_dir: repo_dir("fixtures/shapes"),
            scenes_dir: repo_dir("fixtures/scenes"),
            point_stride: 1,
            rotations: 24,
            near_miss_poses: 200,
            bisection_steps: 24,
            mesh: (48, 24),
            queries: 24,
            broad_sizes: vec![100, 300, 1_000, 3_000, 10_000, 30_000, 100_000],
            brute_force_max: 3_000,
            sweep_bodies: 10_000,
            sim_scene: "pyramid.ron".into(),
            reduction_scene: "column.ron".into(),
            settle_steps: 600,
            measure_steps: 600,
            timing_budget: Duration::from_millis(60),
        }
    }

    /// Small sizes: every section and every table, in seconds (for tests).
    pub fn quick() -> Self {
        ReportConfig {
            quick: true,
            point_stride: 8,
            rotations: 4,
            near_miss_poses: 16,
            bisection_steps: 14,
            mesh: (12, 6),
            queries: 3,
            broad_sizes: vec![64, 256],
            brute_force_max: 256,
            sweep_bodies: 256,
            sim_scene: "column.ron".into(),
            reduction_scene: "column.ron".into(),
            settle_steps: 30,
            measure_steps: 30,
            timing_budget: Duration::from_millis(2),
            ..Self::full()
        }
    }
}

/// Why the report could not be made.
#[derive(Debug)]
pub enum ReportError {
    /// Reading an input or writing an output failed.
    Io(PathBuf, std::io::Error),
    /// An input (point set, scene) was invalid.
    Input(String),
    /// Drawing a plot failed.
    Plot(String),
}

impl fmt::Display for ReportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReportError::Io(path, e) => write!(f, "{}: {e}", path.display()),
            ReportError::Input(m) => write!(f, "{m}"),
            ReportError::Plot(m) => write!(f, "plot: {m}"),
        }
    }
}

impl std::error::Error for ReportError {}

/// Everything the report measured, and the files it wrote.
#[derive(Clone, Debug)]
pub struct Report {
    /// The machine, date and commit the numbers belong to.
    pub machine: Machine,
    /// One row per volume kind: the bounding-volume table.
    pub volumes: Vec<VolumeRow>,
    /// Tightness per shape and volume kind, over the rotations.
    pub shapes: Vec<ShapeRow>,
    /// Re-bounding strategies after a rotation (AABB, k-DOPs).
    pub rebound: Vec<ReboundRow>,
    /// One row per volume kind: the BVH cost model.
    pub cost: Vec<CostRow>,
    /// One row per mesh and volume kind: BVH first-hit rays.
    pub bvh_volumes: Vec<BvhVolumeRow>,
    /// ms per frame per broad phase and body count.
    pub broad: Vec<BroadRow>,
    /// The uniform grid's cell-size sweep.
    pub grid_sweep: Vec<SweepRow>,
    /// The dynamic BVH's fat-margin sweep.
    pub bvh_sweep: Vec<SweepRow>,
    /// Substeps × iterations.
    pub solver: Vec<SolverRow>,
    /// Reduced against unreduced manifolds.
    pub reduction: Vec<ReductionRow>,
    /// The scene shifted away from the origin.
    pub shift: Vec<ShiftRow>,
    /// The markdown text written to `report.md`.
    pub markdown: String,
    /// Every file written, `report.md` first.
    pub files: Vec<PathBuf>,
    /// Wall time of the whole run.
    pub elapsed: Duration,
}

/// Measures and renders the "Low-level optimisation" section alone (markdown).
pub fn low_level_section(config: &ReportConfig) -> String {
    low_level::section(config, &low_level::measure(config))
}

/// Measures everything `config` asks for, writes `report.md` and the SVG plots into
/// `out_dir` (created if missing; files of the same names are replaced), and returns
/// the numbers. `progress` is told about each unit of work (use
/// [`Progress::hidden`] for none).
pub fn run(
    config: &ReportConfig,
    out_dir: &Path,
    progress: &Progress,
) -> Result<Report, ReportError> {
    let start = Instant::now();
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io(out_dir.to_path_buf(), e))?;
    let machine = Machine::detect();
    progress.set_length(
        volumes::work_units(config)
            + cost_model::work_units(config)
            + broad::work_units(config)
            + sim::work_units(config)
            + bvh_volumes::work_units(config),
    );
    let mut plots = Vec::new();

    let bv = volumes::measure(config, progress)?;
    plots.push(volumes::pareto_plot(&bv.rows, out_dir)?);
    let cost = cost_model::measure(config, progress)?;
    let br = broad::measure(config, progress)?;
    plots.extend(broad::plots(&br, out_dir)?);
    let sm = sim::measure(config, progress)?;
    plots.extend(sim::plots(&sm, out_dir)?);
    let bvh_rows = bvh_volumes::measure(config, progress)?;
    let bvh_plot = bvh_volumes::plot(&bvh_rows, out_dir)?;

    let mut report = Report {
        machine,
        volumes: bv.rows,
        shapes: bv.shapes,
        rebound: bv.rebound,
        cost,
        bvh_volumes: bvh_rows,
        broad: br.scaling,
        grid_sweep: br.grid,
        bvh_sweep: br.bvh,
        solver: sm.solver,
        reduction: sm.reduction,
        shift: sm.shift,
        markdown: String::new(),
        files: Vec::new(),
        elapsed: Duration::ZERO,
    };
    report.elapsed = start.elapsed();
    let bvh_plot_name = bvh_plot
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    plots.push(bvh_plot);
    report.markdown = markdown(config, &report, &bv.notes, &sm.notes, &bvh_plot_name);
    let parts = partitions::measure(config)?;
    plots.push(partitions::plot(&parts, out_dir)?);
    report
        .markdown
        .push_str(&partitions::section(config, &parts));
    report.markdown.push_str(&low_level_section(config));
    let md = out_dir.join("report.md");
    std::fs::write(&md, &report.markdown).map_err(|e| ReportError::Io(md.clone(), e))?;
    report.files.push(md);
    report.files.extend(plots);
    progress.finish();
    Ok(report)
}

/// Section 5 alone, the BVH over each volume kind on the ray benchmarks' meshes (the
/// table in `docs/bvh-volumes.md`): measures it, writes its plot into `out_dir` and
/// returns the rows and the section's markdown.
pub fn bvh_volumes(
    config: &ReportConfig,
    out_dir: &Path,
    progress: &Progress,
) -> Result<(Vec<BvhVolumeRow>, String), ReportError> {
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io(out_dir.to_path_buf(), e))?;
    progress.set_length(bvh_volumes::work_units(config));
    let rows = bvh_volumes::measure(config, progress)?;
    let plot = bvh_volumes::plot(&rows, out_dir)?;
    let name = plot
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let text = bvh_volumes::section(config, &rows, &name);
    progress.finish();
    Ok((rows, text))
}

fn markdown(
    config: &ReportConfig,
    r: &Report,
    volume_notes: &volumes::Notes,
    sim_notes: &sim::Notes,
    bvh_plot: &str,
) -> String {
    let mut s = String::new();
    let push = |s: &mut String, text: &str| {
        s.push_str(text);
        s.push('\n');
    };
    push(&mut s, "# What accuracy costs: a measured report\n");
    push(
        &mut s,
        &format!(
            "Generated by `impact report accuracy{}` in {:.0} s. Machine: {}, {} cores; date {}; commit `{}`.{}\n",
            if config.quick { " --quick" } else { "" },
            r.elapsed.as_secs_f64(),
            r.machine.cpu,
            r.machine.cores,
            r.machine.date,
            r.machine.commit,
            if config.quick {
                " **Quick mode: small sizes, the numbers are only smoke.**"
            } else {
                ""
            }
        ),
    );
    push(
        &mut s,
        "Every number is measured on that machine by this run (median of batches of repeated \
         calls, `std::hint::black_box` around inputs and results). On a shared or busy machine \
         times are inflated and noisy; compare within a table, and regenerate on an idle one.\n",
    );
    s.push_str(&volumes::section(config, r, volume_notes));
    s.push_str(&cost_model::section(config, &r.cost));
    s.push_str(&broad::section(config, r));
    s.push_str(&sim::section(config, r, sim_notes));
    s.push_str(&bvh_volumes::section(config, &r.bvh_volumes, bvh_plot));
    s
}
