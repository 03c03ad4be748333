//! Builds of `accel/<mesh>/build`: impact's default `bvh-aabb` against parry3d's
//! `TriMesh::new` on the same triangles, for instruction counts under callgrind and for
//! interleaved wall-clock timing (each round builds both, best of the rounds):
//!
//! ```text
//! cargo build --release --example build_profile
//! valgrind --tool=callgrind --toggle-collect='*build_profile*measured*' \
//!     target/release/examples/build_profile terrain impact 1
//! target/release/examples/build_profile terrain both 7
//! ```
//!
//! Arguments: mesh (`terrain`: 10⁶ triangles, `teapot-in-stadium`: ≈ 2.5·10⁵, `torus`:
//! 10⁴; the meshes of `benches/accel.rs`), side (`impact`, `parry3d`, or `both` to time
//! them interleaved), rounds (default 1).

#[path = "../benches/accel_scenes.rs"]
mod accel_scenes;

use impact_accel::{BuildOptions, Bvh, TriMesh};
use impact_narrow::Aabb;
use std::hint::black_box;
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[inline(never)]
fn measured_impact(mesh: &TriMesh) -> usize {
    let bvh = Bvh::<Aabb>::build(black_box(mesh), BuildOptions::default())
        .expect("a generated mesh builds");
    black_box(&bvh);
    mesh.triangles().len()
}

#[inline(never)]
fn measured_parry3d(mesh: &TriMesh) -> usize {
    let built = parry3d::shape::TriMesh::new(mesh.vertices().to_vec(), mesh.triangles().to_vec())
        .expect("a generated mesh builds");
    black_box(&built);
    built.indices().len()
}

fn timed(build: fn(&TriMesh) -> usize, mesh: &TriMesh, best: &mut Duration) {
    let start = Instant::now();
    black_box(build(mesh));
    *best = (*best).min(start.elapsed());
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: build_profile terrain|teapot-in-stadium|torus impact|parry3d|both [ROUNDS]";
    let (Some(name), Some(side)) = (args.first(), args.get(1)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let rounds = match args.get(2).map(|r| r.parse::<usize>()) {
        None => 1,
        Some(Ok(r)) if r > 0 => r,
        Some(_) => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let Some(mesh) = accel_scenes::scene_mesh(name) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let (mut ours, mut theirs) = (Duration::MAX, Duration::MAX);
    for _ in 0..rounds {
        match side.as_str() {
            "impact" => timed(measured_impact, &mesh, &mut ours),
            "parry3d" => timed(measured_parry3d, &mesh, &mut theirs),
            "both" => {
                timed(measured_impact, &mesh, &mut ours);
                timed(measured_parry3d, &mesh, &mut theirs);
            }
            _ => {
                eprintln!("{usage}");
                return ExitCode::from(2);
            }
        }
    }
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    if ours != Duration::MAX {
        println!("impact  {:9.1} ms (best of {rounds})", ms(ours));
    }
    if theirs != Duration::MAX {
        println!("parry3d {:9.1} ms (best of {rounds})", ms(theirs));
    }
    if ours != Duration::MAX && theirs != Duration::MAX {
        println!("parry3d / impact {:.2}×", ms(theirs) / ms(ours));
    }
    ExitCode::SUCCESS
}
