//! Section 3: broad phases on the moving-boxes benchmark scene
//! (`impact_testkit::moving_boxes`, mixed sizes, every box moving).
//!
//! A frame is what a simulation asks of a broad phase: `update` every moved box, then
//! `pairs`. The boxes of a frame are computed before its clock starts. The sweeps count
//! the candidate pairs each phase's structure makes it look at and how many of them turn
//! out not to touch (their boxes — the OBBs whose AABBs the phase sees — are disjoint):
//! for the grid, the pairs sharing a cell; for the BVH, the pairs whose fat boxes overlap.

use crate::plot::{self, Chart, Series};
use crate::table::{sig, Table};
use crate::timing::median;
use crate::{Progress, Report, ReportConfig, ReportError};
use impact_broad::{BroadPhase, BruteForce, DynamicBvh, Pair, SweepAndPrune, UniformGrid};
use impact_narrow::{Aabb, Overlaps};
use impact_testkit::moving_boxes::{MovingBoxes, Sizes};
use plotters::chart::SeriesLabelPosition;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// ms per frame of one phase at one body count.
#[derive(Clone, Debug, PartialEq)]
pub struct BroadRow {
    /// The phase.
    pub phase: &'static str,
    /// Bodies.
    pub bodies: usize,
    /// Median ms per frame.
    pub ms_per_frame: f64,
    /// Pairs reported in the last frame.
    pub pairs: usize,
}

/// One setting of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// Cell side (grid) or fat margin (BVH).
    pub parameter: f64,
    /// Median ms per frame.
    pub ms_per_frame: f64,
    /// Candidate pairs the structure looks at (last frame).
    pub candidates: usize,
    /// Of those, pairs whose boxes do not touch.
    pub not_touching: usize,
    /// Pairs reported (AABBs overlap).
    pub reported: usize,
    /// Reported pairs whose boxes touch.
    pub touching: usize,
}

pub(crate) struct Measured {
    pub scaling: Vec<BroadRow>,
    pub grid: Vec<SweepRow>,
    pub bvh: Vec<SweepRow>,
}

const GRID_FACTORS: [f64; 8] = [0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0];
const BVH_MARGINS: [f64; 8] = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2];
/// The BVH margin of the scaling run (the best of the README's margin scan).
const BVH_MARGIN: f32 = 0.3;

pub(crate) fn work_units(config: &ReportConfig) -> u64 {
    config.broad_sizes.len() as u64 + (GRID_FACTORS.len() + BVH_MARGINS.len()) as u64
}

fn frames_for(config: &ReportConfig, n: usize) -> u32 {
    if config.quick {
        4
    } else {
        (300_000 / n.max(1)).clamp(5, 200) as u32
    }
}

/// Median ms per frame over `frames` frames after `warm` frames, and the last frame's
/// pairs.
fn time_frames(
    phase: &mut dyn BroadPhase,
    scene: &MovingBoxes,
    warm: u32,
    frames: u32,
    out: &mut Vec<Pair>,
) -> f64 {
    let mut boxes = Vec::new();
    let mut times = Vec::with_capacity(frames as usize);
    for f in 0..warm + frames {
        scene.aabbs_at(f, &mut boxes);
        let t = Instant::now();
        scene.feed(phase, &boxes, f == 0);
        phase.pairs(out);
        let e = t.elapsed().as_secs_f64() * 1e3;
        if f >= warm {
            times.push(e);
        }
    }
    median(&mut times)
}

pub(crate) fn measure(config: &ReportConfig, progress: &Progress) -> Result<Measured, ReportError> {
    let mut scaling = Vec::new();
    let mut out = Vec::new();
    for &n in &config.broad_sizes {
        let scene = MovingBoxes::new(Sizes::Mixed, n, config.seed);
        let frames = frames_for(config, n);
        let mut phases: Vec<(&'static str, Box<dyn BroadPhase>)> = vec![
            ("SweepAndPrune", Box::new(SweepAndPrune::new())),
            ("UniformGrid", Box::new(UniformGrid::new())),
            ("DynamicBvh", Box::new(DynamicBvh::new(BVH_MARGIN))),
        ];
        if n <= config.brute_force_max {
            phases.insert(0, ("BruteForce", Box::new(BruteForce::new())));
        }
        for (name, phase) in &mut phases {
            let ms = time_frames(phase.as_mut(), &scene, 5, frames, &mut out);
            scaling.push(BroadRow {
                phase: name,
                bodies: n,
                ms_per_frame: ms,
                pairs: out.len(),
            });
        }
        progress.tick("broad phase: scaling");
    }

    let n = config.sweep_bodies;
    let scene = MovingBoxes::new(Sizes::Mixed, n, config.seed ^ 0x5EE9);
    let (warm, frames) = (5, if config.quick { 4 } else { 20 });
    let last = warm + frames - 1;
    let (mut boxes, mut obbs) = (Vec::new(), Vec::new());
    scene.aabbs_at(last, &mut boxes);
    scene.obbs_at(last, &mut obbs);
    let touch = |p: &Pair| obbs[p.lo as usize].overlaps(&obbs[p.hi as usize]);
    let mean_side = boxes
        .iter()
        .map(|b| (b.max - b.min).max_element() as f64)
        .sum::<f64>()
        / boxes.len().max(1) as f64;

    let mut grid = Vec::new();
    for f in GRID_FACTORS {
        let cell = (f * mean_side) as f32;
        let mut phase = UniformGrid::with_cell_size(cell);
        let ms = time_frames(&mut phase, &scene, warm, frames, &mut out);
        let candidates = pairs_sharing_a_cell(&boxes, cell);
        let touching = candidates.iter().filter(|p| touch(p)).count();
        grid.push(SweepRow {
            parameter: cell as f64,
            ms_per_frame: ms,
            candidates: candidates.len(),
            not_touching: candidates.len() - touching,
            reported: out.len(),
            touching: out.iter().filter(|p| touch(p)).count(),
        });
        progress.tick("broad phase: grid sweep");
    }

    let mut bvh = Vec::new();
    for m in BVH_MARGINS {
        let mut phase = DynamicBvh::new(m as f32);
        let ms = time_frames(&mut phase, &scene, warm, frames, &mut out);
        let fat: Vec<Aabb> = (0..n as u32)
            .map(|id| phase.fat_aabb(id).unwrap_or(boxes[id as usize]))
            .collect();
        let candidates = overlapping_pairs(&fat);
        let touching = candidates.iter().filter(|p| touch(p)).count();
        bvh.push(SweepRow {
            parameter: m,
            ms_per_frame: ms,
            candidates: candidates.len(),
            not_touching: candidates.len() - touching,
            reported: out.len(),
            touching: out.iter().filter(|p| touch(p)).count(),
        });
        progress.tick("broad phase: BVH margin sweep");
    }
    Ok(Measured { scaling, grid, bvh })
}

/// The pairs of boxes whose AABBs overlap (sweep and prune, which is exact).
fn overlapping_pairs(boxes: &[Aabb]) -> Vec<Pair> {
    let mut sap = SweepAndPrune::new();
    for (i, b) in boxes.iter().enumerate() {
        sap.insert(i as u32, *b);
    }
    let mut out = Vec::new();
    sap.pairs(&mut out);
    out
}

/// Every pair of boxes that share at least one grid cell of side `cell` (cells from the
/// boxes' lowest corner), sorted: the pairs a uniform grid compares. Boxes spanning
/// more than 4,096 cells are paired with every box, as the grid's overflow list is.
fn pairs_sharing_a_cell(boxes: &[Aabb], cell: f32) -> Vec<Pair> {
    let origin = boxes
        .iter()
        .fold(glam::Vec3::splat(f32::INFINITY), |o, b| o.min(b.min));
    let inv = 1.0 / cell;
    let mut entries: Vec<(u64, u32)> = Vec::new();
    let mut overflow = Vec::new();
    for (id, b) in boxes.iter().enumerate() {
        let lo = ((b.min - origin) * inv)
            .floor()
            .as_ivec3()
            .max(glam::IVec3::ZERO);
        let hi = ((b.max - origin) * inv).floor().as_ivec3().max(lo);
        let span = (hi - lo + glam::IVec3::ONE).as_i64vec3();
        if span.x * span.y * span.z > 4096 {
            overflow.push(id as u32);
            continue;
        }
        for x in lo.x..=hi.x {
            for y in lo.y..=hi.y {
                for z in lo.z..=hi.z {
                    let key = ((x as u64) << 42) | ((y as u64) << 21) | z as u64;
                    entries.push((key, id as u32));
                }
            }
        }
    }
    entries.sort_unstable();
    let mut pairs = Vec::new();
    let mut start = 0;
    while start < entries.len() {
        let mut end = start + 1;
        while end < entries.len() && entries[end].0 == entries[start].0 {
            end += 1;
        }
        for i in start..end {
            for j in i + 1..end {
                pairs.push(Pair::new(entries[i].1, entries[j].1));
            }
        }
        start = end;
    }
    for &big in &overflow {
        for id in 0..boxes.len() as u32 {
            if id != big {
                pairs.push(Pair::new(big, id));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

pub(crate) fn plots(m: &Measured, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut names: Vec<&'static str> = Vec::new();
    for r in &m.scaling {
        if !names.contains(&r.phase) {
            names.push(r.phase);
        }
    }
    let series: Vec<Series> = names
        .iter()
        .map(|&name| Series {
            name: name.into(),
            points: m
                .scaling
                .iter()
                .filter(|r| r.phase == name)
                .map(|r| (r.bodies as f64, r.ms_per_frame))
                .collect(),
        })
        .collect();
    let scaling = plot::draw(
        dir,
        &Chart {
            file: "broad_scaling.svg",
            title: "Broad phases: ms per frame against N (moving boxes, mixed sizes)",
            x_label: "bodies N (log)",
            y_label: "ms per frame (log)",
            log_x: true,
            log_y: true,
            lines: true,
            legend: Some(SeriesLabelPosition::UpperLeft),
        },
        &series,
        &[],
    )?;
    let sweep = |rows: &[SweepRow], name: &str| Series {
        name: name.into(),
        points: rows
            .iter()
            .map(|r| (r.not_touching.max(1) as f64, r.ms_per_frame))
            .collect(),
    };
    let mut labels: Vec<(String, f64, f64)> = m
        .grid
        .iter()
        .map(|r| {
            (
                format!(" cell {:.2}", r.parameter),
                r.not_touching.max(1) as f64,
                r.ms_per_frame,
            )
        })
        .collect();
    labels.extend(m.bvh.iter().map(|r| {
        (
            format!(" margin {}", r.parameter),
            r.not_touching.max(1) as f64,
            r.ms_per_frame,
        )
    }));
    let sweeps = plot::draw(
        dir,
        &Chart {
            file: "broad_sweeps.svg",
            title: "Grid cell size and BVH margin: time against wasted candidates",
            x_label: "candidate pairs whose boxes do not touch (log)",
            y_label: "ms per frame",
            log_x: true,
            log_y: false,
            lines: true,
            legend: Some(SeriesLabelPosition::UpperRight),
        },
        &[
            sweep(&m.grid, "UniformGrid (cell side)"),
            sweep(&m.bvh, "DynamicBvh (fat margin)"),
        ],
        &labels,
    )?;
    Ok(vec![scaling, sweeps])
}

pub(crate) fn section(config: &ReportConfig, r: &Report) -> String {
    let mut s = String::from(
        "## 3. Broad phase\n\nThe moving-boxes scene of `impact_testkit::moving_boxes` \
         (mixed sizes, every box oscillating and spinning). A frame = update every box + \
         `pairs`; median over the timed frames after 5 warm-up frames. `BruteForce` only \
         at small N; `DynamicBvh` with a fat margin of 0.3.\n\n",
    );
    let mut sizes: Vec<usize> = r.broad.iter().map(|b| b.bodies).collect();
    sizes.dedup();
    let phases = ["BruteForce", "SweepAndPrune", "UniformGrid", "DynamicBvh"];
    let mut head = vec!["N"];
    head.extend(phases);
    head.push("pairs");
    let mut t = Table::new(&head);
    for n in &sizes {
        let mut cells = vec![n.to_string()];
        let mut pairs = 0;
        for p in phases {
            match r.broad.iter().find(|b| b.bodies == *n && b.phase == p) {
                Some(b) => {
                    cells.push(sig(b.ms_per_frame));
                    pairs = b.pairs;
                }
                None => cells.push("–".into()),
            }
        }
        cells.push(pairs.to_string());
        t.row(cells);
    }
    s.push_str("ms per frame:\n\n");
    s.push_str(&t.render());
    s.push_str("![ms per frame against N](broad_scaling.svg)\n\n");
    s.push_str(&format!(
        "Sweeps at N = {}: the grid's cell side (the grid's own choice is 2× the mean \
         largest box side) and the BVH's fat margin. *Candidates* are the pairs the \
         structure makes the phase compare (grid: pairs sharing a cell; BVH: pairs whose \
         fat boxes overlap); *not touching* are those whose boxes are disjoint. Every \
         phase then reports the same pairs (AABBs overlap), of which the last column's \
         boxes touch: the rest is what the narrow phase rejects.\n\n",
        config.sweep_bodies
    ));
    for (title, rows, label) in [
        ("UniformGrid", &r.grid_sweep, "cell side"),
        ("DynamicBvh", &r.bvh_sweep, "fat margin"),
    ] {
        let mut t = Table::new(&[
            label,
            "ms per frame",
            "candidates",
            "not touching",
            "reported",
            "touching",
        ]);
        for row in rows.iter() {
            t.row(vec![
                sig(row.parameter),
                sig(row.ms_per_frame),
                row.candidates.to_string(),
                row.not_touching.to_string(),
                row.reported.to_string(),
                row.touching.to_string(),
            ]);
        }
        s.push_str(&format!("{title}:\n\n"));
        s.push_str(&t.render());
        if let Some(best) = rows
            .iter()
            .min_by(|a, b| a.ms_per_frame.total_cmp(&b.ms_per_frame))
        {
            s.push_str(&format!(
                "Fastest {label}: {} ({} ms per frame, {} wasted candidates).\n\n",
                sig(best.parameter),
                sig(best.ms_per_frame),
                best.not_touching
            ));
        }
    }
    s.push_str("![time against wasted candidates](broad_sweeps.svg)\n\n");
    s
}
