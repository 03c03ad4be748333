//! Fits every bounding volume to every point set in `fixtures/shapes/` and prints how
//! tight each is: ρ = volume of the points' convex hull / volume of the bound (the
//! course's v(G)/v(V); 1 is perfect).
//!
//! ```sh
//! cargo run --release -p impact-narrow --example tightness [-- DIR]
//! ```
//!
//! Fit times are the best of several runs, for orientation only (the benchmarks are the
//! place for speed claims).

use clap::Parser;
use glam::Vec3;
use impact_narrow::fit;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Which point sets to fit.
#[derive(Parser)]
#[command(
    about = "Fits every bounding volume to every .xyz point set and prints how tight each is"
)]
struct Args {
    /// Directory of `.xyz` point sets (default: the repository's `fixtures/shapes/`).
    dir: Option<PathBuf>,
}

/// Best-of-`RUNS` wall time of `f`, and its last result.
fn timed<T>(mut f: impl FnMut() -> T) -> (T, Duration) {
    const RUNS: usize = 5;
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..RUNS {
        let start = Instant::now();
        let v = f();
        best = best.min(start.elapsed());
        out = Some(v);
    }
    (out.expect("RUNS > 0"), best)
}

/// Every fit as `(name, bound volume, fit time)`.
fn fits(points: &[Vec3]) -> Result<Vec<(&'static str, f32, Duration)>, impact_narrow::ShapeError> {
    macro_rules! row {
        ($name:literal, $fit:expr) => {{
            let (bound, time) = timed(|| $fit);
            ($name, bound?.volume(), time)
        }};
    }
    Ok(vec![
        row!("sphere (Ritter)", fit::sphere_ritter(points)),
        row!("sphere (Welzl)", fit::sphere(points)),
        row!("AABB", fit::aabb(points)),
        row!("OBB", fit::obb(points)),
        row!("capsule", fit::capsule(points)),
        row!("6-DOP", fit::kdop::<6>(points)),
        row!("14-DOP", fit::kdop::<14>(points)),
        row!("18-DOP", fit::kdop::<18>(points)),
        row!("26-DOP", fit::kdop::<26>(points)),
    ])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Args::parse()
        .dir
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/shapes"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xyz"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("no .xyz point sets in {}", dir.display()).into());
    }
    println!(
        "{:<10} {:>6} {:>10}  {:<16} {:>11} {:>7} {:>10}",
        "shape", "points", "hull vol", "bound", "bound vol", "rho", "fit time"
    );
    // One markdown row of ρ per shape, printed after the detail (the README quotes it).
    let mut summary: Vec<(String, Vec<(&'static str, f32)>)> = Vec::new();
    for path in files {
        let name = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let points = fit::parse_points(&std::fs::read_to_string(&path)?)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let (hull, hull_time) = timed(|| fit::convex_hull(&points));
        let hull = hull?;
        println!();
        println!(
            "{:<10} {:>6} {:>10.4}  {:<16} {:>11} {:>7} {:>10}",
            name,
            points.len(),
            hull.volume(),
            "(convex hull)",
            "",
            "",
            format_time(hull_time)
        );
        let mut row = Vec::new();
        for (bound, volume, time) in fits(&points)? {
            row.push((bound, hull.tightness(volume)?));
            println!(
                "{:<10} {:>6} {:>10}  {:<16} {:>11.4} {:>7.4} {:>10}",
                name,
                "",
                "",
                bound,
                volume,
                hull.tightness(volume)?,
                format_time(time)
            );
        }
        summary.push((name, row));
    }
    println!("\nρ = v(hull) / v(bound), 1 is a perfect fit:\n");
    if let Some((_, first)) = summary.first() {
        let heads: Vec<&str> = first.iter().map(|(b, _)| *b).collect();
        println!("| shape | {} |", heads.join(" | "));
        println!("|---|{}", "---|".repeat(heads.len()));
    }
    for (name, row) in &summary {
        let cells: Vec<String> = row.iter().map(|(_, rho)| format!("{rho:.3}")).collect();
        println!("| {name} | {} |", cells.join(" | "));
    }
    Ok(())
}

fn format_time(d: Duration) -> String {
    let us = d.as_secs_f64() * 1e6;
    if us < 1000.0 {
        format!("{us:.1} us")
    } else {
        format!("{:.2} ms", us / 1000.0)
    }
}
