//! The calls of one `contact/<shape>_<surface>` benchmark group in a plain loop, for
//! instruction counts under callgrind (a shared, noisy machine times badly; counts do
//! not drift):
//!
//! ```text
//! cargo build --release --example complex_contact_profile
//! valgrind --tool=callgrind --toggle-collect='*complex_contact_profile*measured*' \
//!     target/release/examples/complex_contact_profile box trimesh impact 2560
//! ```
//!
//! Arguments: shape (`sphere`, `capsule`, `box`, `convex`), surface (`trimesh`,
//! `heightfield`), side (`impact`, `parry3d`), calls (default 2,560: each of the 256
//! poses ten times). The count of the collected function divided by the calls is the
//! cost of one call; `scripts/complex_contact_counts.sh` runs every group.

#[path = "../benches/complex_surfaces.rs"]
mod complex_surfaces;

use complex_surfaces::{
    impact_surface, parry_surface, surface_cases, surfaces, Surface, SurfaceCase, SURFACE_KINDS,
};
use impact_accel::contact::ContactOptions;
use std::hint::black_box;
use std::process::ExitCode;

#[inline(never)]
fn measured(cases: &[SurfaceCase], surface: &Surface, parry: bool, calls: usize) -> usize {
    let (mut out, mut manifolds) = (Vec::new(), Vec::new());
    let options = ContactOptions::default();
    let mut total = 0;
    for i in 0..calls {
        let case = &cases[i % cases.len()];
        total += if parry {
            parry_surface(case, surface, &mut manifolds)
        } else {
            impact_surface(case, surface, &options, &mut out)
        };
        black_box(&out);
    }
    total
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: complex_contact_profile SHAPE SURFACE impact|parry3d [CALLS]";
    let (Some(shape), Some(surface), Some(side)) = (args.first(), args.get(1), args.get(2)) else {
        eprintln!("{usage}");
        return ExitCode::FAILURE;
    };
    let calls = match args.get(3).map(|c| c.parse::<usize>()) {
        None => 2_560,
        Some(Ok(c)) => c,
        Some(Err(_)) => {
            eprintln!("{usage}");
            return ExitCode::FAILURE;
        }
    };
    let Some(&(kind, seed)) = SURFACE_KINDS.iter().find(|(k, _)| k.name() == shape) else {
        eprintln!("unknown shape {shape}; {usage}");
        return ExitCode::FAILURE;
    };
    let all = surfaces();
    let Some(surface) = all.iter().find(|s| s.name == surface) else {
        eprintln!("unknown surface {surface}; {usage}");
        return ExitCode::FAILURE;
    };
    let parry = match side.as_str() {
        "impact" => false,
        "parry3d" => true,
        _ => {
            eprintln!("{usage}");
            return ExitCode::FAILURE;
        }
    };
    let cases = surface_cases(kind, surface, seed);
    let total = measured(&cases, surface, parry, calls);
    println!(
        "{shape}_{} {side} calls={calls} manifolds={total}",
        surface.name
    );
    ExitCode::SUCCESS
}
