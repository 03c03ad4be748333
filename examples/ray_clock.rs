//! First-hit rays of `accel/<mesh>/ray_first_*` by the wall clock: impact's default
//! `bvh-aabb`, parry3d's `TriMesh` and obvhs's CWBVH on the same meshes and rays,
//! interleaved so that the three share the machine's state. Criterion times each
//! function in its own window, and on a shared machine a peer's own time drifts between
//! windows; here each round passes over all the rays once per peer in the order impact,
//! parry3d, obvhs, obvhs, parry3d, impact, and a peer's ratio is the median over rounds
//! of its time over impact's in the same round (a slow spell falls on all three):
//!
//! ```text
//! cargo build --release --example ray_clock
//! target/release/examples/ray_clock terrain 25
//! ```
//!
//! Arguments: mesh (`teapot-in-stadium`, `terrain`, `torus`: the meshes of
//! `benches/accel.rs`), rounds (default 15). Prints, per ray set (the 256 × 256 camera
//! image, 65,536 random rays), the best pass's rays per second of each and the median
//! ratios with their quartiles. (`ray_profile` counts the same calls' instructions; the
//! two are separate programs so that this one's code cannot change how that one's is
//! compiled.)

#[path = "../benches/accel_scenes.rs"]
mod accel_scenes;

use accel_scenes::{parry_mesh, parry_ray_first, scene, ObvhsMesh, Scene, SCENE_NAMES};
use impact_accel::{BuildOptions, Bvh};
use impact_narrow::{Aabb, Ray};
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = format!("usage: ray_clock {} [ROUNDS]", SCENE_NAMES.join("|"));
    let Some(s) = args.first().and_then(|n| scene(n)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    match args.get(1).map_or(Ok(15), |r| r.parse::<usize>()) {
        Ok(rounds) if rounds > 0 => {
            clock(&s, rounds);
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("{usage}");
            ExitCode::from(2)
        }
    }
}

/// Interleaved wall-clock rounds of the three peers on both ray sets (see the header).
fn clock(s: &Scene, rounds: usize) {
    let bvh =
        Bvh::<Aabb>::build(&s.mesh, BuildOptions::default()).expect("a generated mesh builds");
    let mesh = parry_mesh(&s.mesh);
    let peer = ObvhsMesh::new(&s.mesh);
    let impact = |r: &Ray| bvh.ray_first(r, f32::INFINITY).is_some();
    let parry3d = |r: &Ray| parry_ray_first(&mesh, r, f32::MAX).is_some();
    let obvhs = |r: &Ray| peer.hits(r);
    let peers: [&dyn Fn(&Ray) -> bool; 3] = [&impact, &parry3d, &obvhs];
    for (kind, rays) in [("coherent", &s.coherent), ("incoherent", &s.incoherent)] {
        let mut best = [f64::INFINITY; 3];
        let mut ratios = [vec![], vec![]];
        for _ in 0..rounds {
            let mut round = [0.0; 3];
            for p in [0, 1, 2, 2, 1, 0] {
                let start = Instant::now();
                black_box(rays.iter().filter(|r| peers[p](black_box(r))).count());
                let t = start.elapsed().as_secs_f64();
                round[p] += t;
                best[p] = best[p].min(t);
            }
            ratios[0].push(round[1] / round[0]);
            ratios[1].push(round[2] / round[0]);
        }
        let rate = |t: f64| rays.len() as f64 / t / 1e6;
        let quartiles = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            let at = |q: usize| v[(q * (v.len() - 1)) / 4];
            (at(2), at(1), at(3))
        };
        let (pm, pl, ph) = quartiles(&mut ratios[0]);
        let (om, ol, oh) = quartiles(&mut ratios[1]);
        println!(
            "{} {kind}: impact {:.2} M rays/s, parry3d {:.2}, obvhs {:.2} (best pass, {rounds} rounds); \
             parry3d / impact {pm:.2}× ({pl:.2}–{ph:.2}), obvhs / impact {om:.2}× ({ol:.2}–{oh:.2})",
            s.name,
            rate(best[0]),
            rate(best[1]),
            rate(best[2]),
        );
    }
}
