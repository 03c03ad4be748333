//! A fixed ray workload for instruction-count profiling (`valgrind --tool=callgrind`):
//! first hits of camera and random rays on the 10k-triangle torus and a 64k-triangle
//! teapot in a stadium, printing a checksum so the work cannot be optimised away.
//!
//! ```text
//! cargo build --release -p impact-accel --example ray_profile
//! valgrind --tool=callgrind --toggle-collect='*ray_first*' target/release/examples/ray_profile
//! ```

use glam::Vec3;
use impact_accel::{generate, BuildOptions, Bvh, TraversalStats};
use impact_narrow::Aabb;

fn main() {
    let torus = generate::torus_with_triangles(10_000).expect("torus");
    let teapot = generate::teapot_in_stadium(64_000).expect("teapot in a stadium");
    let mut sum = 0.0f64;
    let mut hits = 0u64;
    for (mesh, eye) in [
        (&torus, Vec3::new(0.0, -4.0, 2.0)),
        (&teapot, Vec3::new(0.0, -5.0, 1.5)),
    ] {
        let bvh = Bvh::<Aabb>::build(mesh, BuildOptions::default()).expect("build");
        let b = mesh.aabb();
        let around = Aabb {
            min: b.center() - b.half_extents() * 1.2,
            max: b.center() + b.half_extents() * 1.2,
        };
        let coherent = generate::camera_rays(eye, Vec3::ZERO, 0.9, 128, 128);
        let incoherent = generate::random_rays(&around, 16_384, 7);
        let mut stats = TraversalStats::default();
        for ray in coherent.iter().chain(&incoherent) {
            if let Some(h) = bvh.ray_first_counted(ray, f32::INFINITY, &mut stats) {
                sum += h.t as f64;
                hits += 1;
            }
        }
        let rays = (coherent.len() + incoherent.len()) as f64;
        println!(
            "{} triangles: {:.1} nodes, {:.1} triangles per ray",
            mesh.triangles().len(),
            stats.nodes as f64 / rays,
            stats.triangles as f64 / rays
        );
    }
    println!("{hits} hits, sum of t {sum:.3}");
}
