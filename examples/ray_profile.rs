//! First-hit rays of `accel/<mesh>/ray_first_*`: impact's default `bvh-aabb`, parry3d's
//! `TriMesh` and obvhs's CWBVH on the same meshes and rays, for instruction counts under
//! callgrind (a shared machine times badly; counts do not drift):
//!
//! ```text
//! cargo build --release --example ray_profile
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*ray_profile*measured*' \
//!     target/release/examples/ray_profile terrain impact
//! callgrind_annotate --inclusive=yes callgrind.out.* | grep measured_
//! ```
//!
//! Arguments: mesh (`teapot-in-stadium`, `terrain`, `torus`: the meshes of
//! `benches/accel.rs`), side (`impact`, `parry3d`, `obvhs`). Each of
//! `measured_coherent` (the 256 × 256 camera image) and `measured_incoherent` (65,536
//! random rays) divided by 65,536 is the cost of one ray; `scripts/ray_counts.sh` runs
//! every mesh and side.

#[path = "../benches/accel_scenes.rs"]
mod accel_scenes;

use accel_scenes::{parry_mesh, parry_ray_first, scene, ObvhsMesh, SCENE_NAMES};
use impact_accel::{BuildOptions, Bvh};
use impact_narrow::{Aabb, Ray};
use std::hint::black_box;
use std::process::ExitCode;

#[inline(never)]
fn measured_coherent(rays: &[Ray], first: &dyn Fn(&Ray) -> bool) -> usize {
    rays.iter().filter(|r| first(black_box(r))).count()
}

#[inline(never)]
fn measured_incoherent(rays: &[Ray], first: &dyn Fn(&Ray) -> bool) -> usize {
    // Walked backwards so that the linker cannot fold it into `measured_coherent`.
    rays.iter().rev().filter(|r| first(black_box(r))).count()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = format!(
        "usage: ray_profile {} impact|parry3d|obvhs",
        SCENE_NAMES.join("|")
    );
    let (Some(s), Some(side)) = (args.first().and_then(|n| scene(n)), args.get(1)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let first: Box<dyn Fn(&Ray) -> bool> = match side.as_str() {
        "impact" => {
            let bvh = Bvh::<Aabb>::build(&s.mesh, BuildOptions::default())
                .expect("a generated mesh builds");
            Box::new(move |r| bvh.ray_first(r, f32::INFINITY).is_some())
        }
        "parry3d" => {
            let mesh = parry_mesh(&s.mesh);
            Box::new(move |r| parry_ray_first(&mesh, r, f32::MAX).is_some())
        }
        "obvhs" => {
            let peer = ObvhsMesh::new(&s.mesh);
            Box::new(move |r| peer.hits(r))
        }
        _ => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let hits = measured_coherent(&s.coherent, &first) + measured_incoherent(&s.incoherent, &first);
    println!("{} {side}: {hits} hits", s.name);
    ExitCode::SUCCESS
}
