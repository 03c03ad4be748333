//! A fixed ray workload for instruction-count profiling (`valgrind --tool=callgrind`):
//! first hits of camera and random rays on the 10k-triangle torus, a 64k-triangle
//! teapot in a stadium and a 125k-triangle terrain, printing a checksum so the work cannot be optimised away.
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
    // `ray_profile big`: the benchmark's 1M-triangle terrain instead.
    let side = if std::env::args().any(|a| a == "big") {
        708
    } else {
        250
    };
    let terrain = generate::terrain(side, side, 100.0, 12.0, 1).expect("terrain");
    let mut sum = 0.0f64;
    let mut hits = 0u64;
    for (mesh, eye, target) in [
        (&torus, Vec3::new(0.0, -4.0, 2.0), Vec3::ZERO),
        (&teapot, Vec3::new(0.0, -5.0, 1.5), Vec3::ZERO),
        (
            &terrain,
            Vec3::new(50.0, -30.0, 50.0),
            Vec3::new(50.0, 50.0, 0.0),
        ),
    ] {
        let bvh = Bvh::<Aabb>::build(mesh, BuildOptions::default()).expect("build");
        let b = mesh.aabb();
        let around = Aabb {
            min: b.center() - b.half_extents() * 1.2,
            max: b.center() + b.half_extents() * 1.2,
        };
        let coherent = generate::camera_rays(eye, target, 0.9, 128, 128);
        let incoherent = generate::random_rays(&around, 16_384, 7);
        let mut stats = TraversalStats::default();
        let start = std::time::Instant::now();
        for ray in coherent.iter().chain(&incoherent) {
            if let Some(h) = bvh.ray_first_counted(ray, f32::INFINITY, &mut stats) {
                sum += h.t as f64;
                hits += 1;
            }
        }
        let rays = (coherent.len() + incoherent.len()) as f64;
        println!(
            "{} triangles: {:.0} ns, {:.1} nodes, {:.1} triangles per ray",
            mesh.triangles().len(),
            start.elapsed().as_nanos() as f64 / rays,
            stats.nodes as f64 / rays,
            stats.triangles as f64 / rays
        );
    }
    println!("{hits} hits, sum of t {sum:.3}");
}
