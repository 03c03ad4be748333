//! Writes the point-set fixtures of `fixtures/shapes/` (see its README.md).
//!
//! ```sh
//! cargo run -p impact-narrow --example gen_shapes            # into fixtures/shapes/
//! cargo run -p impact-narrow --example gen_shapes -- DIR     # elsewhere
//! ```
//!
//! Seeded (`impact_testkit::Rng`, one seed per shape): the same files every run on one
//! platform.
//! Each shape is rotated off the world axes, so that OBBs have something to find.

use clap::Parser;
use glam::{Quat, Vec3};
use impact_testkit::Rng;
use std::f32::consts::TAU;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Standard normal (Box–Muller).
fn normal(rng: &mut Rng) -> f32 {
    let u = rng.unit().max(1e-7);
    (-2.0 * u.ln()).sqrt() * (TAU * rng.unit()).cos()
}

/// Where to write the point sets.
#[derive(Parser)]
#[command(about = "Writes the point-set fixtures of fixtures/shapes/")]
struct Args {
    /// Output directory (default: the repository's `fixtures/shapes/`).
    dir: Option<PathBuf>,
}

/// Points on the surface of the box `[lo, hi]`, area-weighted, plus its 8 corners.
fn box_surface(rng: &mut Rng, lo: Vec3, hi: Vec3, n: usize) -> Vec<Vec3> {
    let d = hi - lo;
    let areas = [d.y * d.z, d.x * d.z, d.x * d.y];
    let total: f32 = areas.iter().sum();
    let mut out: Vec<Vec3> = (0..8)
        .map(|i| Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), hi, lo))
        .collect();
    for _ in 0..n {
        let mut pick = rng.range(0.0, total);
        let mut axis = 0;
        while axis < 2 && pick > areas[axis] {
            pick -= areas[axis];
            axis += 1;
        }
        let mut p = lo + d * rng.vec(0.0, 1.0);
        p[axis] = if rng.unit() < 0.5 { lo[axis] } else { hi[axis] };
        out.push(p);
    }
    out
}

struct Shape {
    file: &'static str,
    description: &'static str,
    points: Vec<Vec3>,
}

fn shapes() -> Vec<Shape> {
    let place =
        |q: Quat, t: Vec3, pts: Vec<Vec3>| pts.into_iter().map(|p| q * p + t).collect::<Vec<_>>();

    let mut rng = Rng::new(1);
    let ellipsoid = (0..1500)
        .map(|_| rng.direction() * Vec3::new(3.0, 1.0, 0.6))
        .collect();
    let ellipsoid = place(
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.8),
        Vec3::new(1.0, -2.0, 0.5),
        ellipsoid,
    );

    let mut rng = Rng::new(2);
    let plank = box_surface(
        &mut rng,
        Vec3::new(-2.0, -0.5, -0.05),
        Vec3::new(2.0, 0.5, 0.05),
        600,
    );
    let plank = place(
        Quat::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 1.1),
        Vec3::new(-3.0, 0.0, 2.0),
        plank,
    );

    let mut rng = Rng::new(3);
    let (arm_x, arm_y) = (
        (Vec3::ZERO, Vec3::new(3.0, 1.0, 1.0)),
        (Vec3::ZERO, Vec3::new(1.0, 3.0, 1.0)),
    );
    let strictly_inside = |p: Vec3, (lo, hi): (Vec3, Vec3)| p.cmpgt(lo).all() && p.cmplt(hi).all();
    let mut l_block = box_surface(&mut rng, arm_x.0, arm_x.1, 500);
    l_block.retain(|&p| !strictly_inside(p, arm_y));
    let mut other = box_surface(&mut rng, arm_y.0, arm_y.1, 500);
    other.retain(|&p| !strictly_inside(p, arm_x));
    l_block.extend(other);
    let l_block = place(
        Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.5),
        Vec3::new(0.0, 4.0, -1.0),
        l_block,
    );

    let mut rng = Rng::new(4);
    let (big, small) = (2.0, 0.5);
    let torus = (0..1500)
        .map(|_| {
            let (u, v) = (rng.range(0.0, TAU), rng.range(0.0, TAU));
            let ring = big + small * v.cos();
            Vec3::new(ring * u.cos(), ring * u.sin(), small * v.sin())
        })
        .collect();
    let torus = place(
        Quat::from_axis_angle(Vec3::new(1.0, 0.0, 1.0).normalize(), 0.7),
        Vec3::new(2.0, 2.0, 2.0),
        torus,
    );

    let mut rng = Rng::new(5);
    let blob = (0..800)
        .map(|_| {
            Vec3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng))
                * Vec3::new(2.0, 1.2, 0.8)
        })
        .collect();
    let blob = place(
        Quat::from_axis_angle(Vec3::new(2.0, -1.0, 1.0).normalize(), 0.9),
        Vec3::new(-1.0, -1.0, -4.0),
        blob,
    );

    vec![
        Shape {
            file: "ellipsoid.xyz",
            description: "elongated ellipsoid, semi-axes 3 x 1 x 0.6, 1500 surface points",
            points: ellipsoid,
        },
        Shape {
            file: "plank.xyz",
            description: "thin plank 4 x 1 x 0.1, 8 corners + 600 surface points",
            points: plank,
        },
        Shape {
            file: "l_block.xyz",
            description: "L-shaped block, arms 3 x 1 x 1 and 1 x 3 x 1, corners + surface points",
            points: l_block,
        },
        Shape {
            file: "torus.xyz",
            description: "torus, radii 2 and 0.5, 1500 surface points",
            points: torus,
        },
        Shape {
            file: "blob.xyz",
            description: "random convex blob: 800 Gaussian points, sigma 2 x 1.2 x 0.8",
            points: blob,
        },
    ]
}

fn main() -> std::io::Result<()> {
    let dir = Args::parse()
        .dir
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/shapes"));
    std::fs::create_dir_all(&dir)?;
    for shape in shapes() {
        let mut text = String::new();
        writeln!(text, "# {}", shape.description).unwrap();
        writeln!(
            text,
            "# regenerate: cargo run -p impact-narrow --example gen_shapes"
        )
        .unwrap();
        writeln!(
            text,
            "# points: {}; one `x y z` per line",
            shape.points.len()
        )
        .unwrap();
        for p in &shape.points {
            writeln!(text, "{} {} {}", p.x, p.y, p.z).unwrap();
        }
        let path = dir.join(shape.file);
        std::fs::write(&path, text)?;
        println!("{:>5} points  {}", shape.points.len(), path.display());
    }
    Ok(())
}
