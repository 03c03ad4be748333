//! One pass of first-hit rays (64 × 64 camera rays, 4096 random rays) and, on a closed
//! mesh, of 1024 membership points, through any `--structure`, for instruction counts:
//!
//! ```text
//! cargo build --release -p impact-accel --example ray_passes
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*pass_*' \
//!     target/release/examples/ray_passes torus kdtree
//! callgrind_annotate --inclusive=yes callgrind.out.* | grep pass_
//! ```
//!
//! Meshes: `torus` (10⁴ triangles, closed), `torus100k` (10⁵), `teapot` (a 5·10⁴-triangle
//! torus in a stadium), `terrain` (8·10⁴) and `soup` (10⁴ random triangles).

use glam::Vec3;
use impact_accel::{build_structure, generate, MeshQuery, STRUCTURES};
use impact_narrow::Ray;
use std::hint::black_box;

#[inline(never)]
fn pass_coherent(q: &dyn MeshQuery, rays: &[Ray]) -> usize {
    rays.iter()
        .filter(|r| q.ray_first(r, f32::INFINITY).is_some())
        .count()
}

#[inline(never)]
fn pass_incoherent(q: &dyn MeshQuery, rays: &[Ray]) -> usize {
    // Walked backwards so that the linker cannot fold it into `pass_coherent`.
    rays.iter()
        .rev()
        .filter(|r| q.ray_first(r, f32::INFINITY).is_some())
        .count()
}

#[inline(never)]
fn pass_inside(q: &dyn MeshQuery, points: &[Vec3]) -> usize {
    points.iter().filter(|p| q.contains_point(**p)).count()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(mesh_name), Some(structure)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: ray_passes torus|torus100k|teapot|terrain|soup STRUCTURE (one of {})",
            STRUCTURES.join(", ")
        );
        std::process::exit(2);
    };
    let (mesh, eye, target) = match mesh_name.as_str() {
        "torus" => (
            generate::torus_with_triangles(10_000),
            Vec3::new(0.0, -4.0, 2.0),
            Vec3::ZERO,
        ),
        "torus100k" => (
            generate::torus_with_triangles(100_000),
            Vec3::new(0.0, -4.0, 2.0),
            Vec3::ZERO,
        ),
        "teapot" => (
            generate::teapot_in_stadium(50_000),
            Vec3::new(0.0, -5.0, 1.5),
            Vec3::ZERO,
        ),
        "terrain" => (
            generate::terrain(200, 200, 100.0, 12.0, 1),
            Vec3::new(50.0, -30.0, 50.0),
            Vec3::new(50.0, 50.0, 0.0),
        ),
        "soup" => (
            generate::soup(10_000, 6.0, 0.3, 3),
            Vec3::new(0.0, -15.0, 3.0),
            Vec3::ZERO,
        ),
        other => {
            eprintln!("unknown mesh {other:?}: torus, torus100k, teapot, terrain or soup");
            std::process::exit(2);
        }
    };
    let mesh = mesh.expect("generator parameters are valid");
    let bounds = generate::around(&mesh);
    let coherent = generate::camera_rays(eye, target, 0.9, 64, 64);
    let incoherent = generate::random_rays(&bounds, 4096, 7);
    let points: Vec<Vec3> = incoherent.iter().take(1024).map(|r| r.origin).collect();
    let query = match build_structure(structure, &mesh) {
        Ok(Some(q)) => q,
        Ok(None) => {
            eprintln!(
                "unknown structure {structure:?}: one of {}",
                STRUCTURES.join(", ")
            );
            std::process::exit(2);
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let q = black_box(query.as_ref());
    let mut hits = pass_coherent(q, &coherent) + pass_incoherent(q, &incoherent);
    if mesh.is_watertight() {
        hits += pass_inside(q, &points);
    }
    println!("{hits}");
}
