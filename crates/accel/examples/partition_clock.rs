//! Wall clock of membership on a closed 10⁵-triangle torus: build time (the best of three
//! builds) and ns per membership query (the best of five passes of 16,384 random points
//! in the torus's box grown by 20 %) of `bvh-aabb` (ray parity), `bsp` (solid cells;
//! its build includes the `bvh-aabb` that classifies the cells), `kdtree` and `grid`.
//! Prints a markdown table:
//!
//! ```text
//! cargo run --release -p impact-accel --example partition_clock
//! ```

use glam::Vec3;
use impact_accel::{build_structure, generate, MeshQuery};
use std::hint::black_box;
use std::time::Instant;

const STRUCTURES: [&str; 4] = ["bvh-aabb", "bsp", "kdtree", "grid"];

fn main() {
    let mesh = generate::torus_with_triangles(100_000).expect("generator parameters are valid");
    let bounds = generate::around(&mesh);
    let points: Vec<Vec3> = generate::random_rays(&bounds, 16_384, 11)
        .iter()
        .map(|r| r.origin)
        .collect();
    println!(
        "torus of {} triangles, {} points\n",
        mesh.triangles().len(),
        points.len()
    );
    println!("| structure | build ms | membership ns | inside |");
    println!("|---|---:|---:|---:|");
    for name in STRUCTURES {
        let mut build_ms = f64::INFINITY;
        let mut query: Option<Box<dyn MeshQuery>> = None;
        for _ in 0..3 {
            let t = Instant::now();
            let q = build_structure(name, &mesh)
                .expect("a generated mesh builds")
                .expect("a known structure");
            build_ms = build_ms.min(t.elapsed().as_secs_f64() * 1e3);
            query = Some(q);
        }
        let q = query.expect("built three times");
        let mut ns = f64::INFINITY;
        let mut inside = 0;
        for _ in 0..5 {
            let t = Instant::now();
            inside = points
                .iter()
                .filter(|p| q.contains_point(black_box(**p)))
                .count();
            ns = ns.min(t.elapsed().as_secs_f64() * 1e9 / points.len() as f64);
        }
        println!("| {name} | {build_ms:.0} | {ns:.0} | {inside} |");
    }
}
