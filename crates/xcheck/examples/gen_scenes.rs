//! `cargo run -p impact-xcheck --example gen_scenes [-- DIR]`: writes the cross-check
//! scenes (default `fixtures/xcheck/`), deterministically (a fixed-seed SplitMix64).
//!
//! The poses are generated directly, not simulated: bodies resting on the ground or on
//! each other with small random penetrations or gaps (so most pairs are clearly touching
//! or clearly apart, and a few land near the touching band), falling, piled, with random
//! rotations, moved a little from frame to frame. Positions and quaternions are rounded to
//! 6 decimals to keep the files small (both checkers read the same rounded numbers; the
//! quaternions are renormalised on reading).

use clap::Parser;
use glam::{DQuat, DVec3, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Capsule, Kdop, Pose, Sphere};
use impact_testkit::Rng;
use impact_xcheck::{
    export, Body, DetectScene, Geom, Ground, HFieldSpec, ShapeSpec, XcheckScene, SCENE_FORMAT,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::PathBuf;
use std::sync::Arc;

/// A rotation by at most `angle` about a random axis: the small frame-to-frame turn.
fn nudge(rng: &mut Rng, angle: f64) -> DQuat {
    let axis = vector(rng, 1.0);
    DQuat::from_axis_angle(axis.normalize_or(DVec3::Z), rng.range_f64(-angle, angle))
}

/// A point uniform in the cube `[-r, r)³`.
fn vector(rng: &mut Rng, r: f64) -> DVec3 {
    DVec3::new(
        rng.range_f64(-r, r),
        rng.range_f64(-r, r),
        rng.range_f64(-r, r),
    )
}

/// Where to write the scenes.
#[derive(Parser)]
#[command(about = "Writes the cross-check scenes")]
struct Args {
    /// Output directory.
    #[arg(default_value = "fixtures/xcheck")]
    dir: PathBuf,
}

fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

fn pose(t: DVec3, q: DQuat) -> [f64; 7] {
    let q = q.normalize();
    [t.x, t.y, t.z, q.w, q.x, q.y, q.z].map(round6)
}

/// The lowest extent of `shape` rotated by `q` along `up` (negative: below the origin).
fn lowest(shape: &ShapeSpec, q: DQuat, up: DVec3) -> f64 {
    let local_up = q.inverse() * up;
    match shape {
        ShapeSpec::Sphere { radius } => -radius,
        ShapeSpec::Box { half_extents } => -(local_up.abs().dot(DVec3::from_array(*half_extents))),
        ShapeSpec::Capsule { radius, a, b } => {
            local_up
                .dot(DVec3::from_array(*a))
                .min(local_up.dot(DVec3::from_array(*b)))
                - radius
        }
        ShapeSpec::Convex { vertices } => vertices
            .iter()
            .map(|v| local_up.dot(DVec3::from_array(*v)))
            .fold(f64::INFINITY, f64::min),
        ShapeSpec::Compound { geoms } => geoms
            .iter()
            .map(|g| {
                let (t, gq) = split_pose(&g.pose);
                up.dot(q * t) + lowest(&g.shape, q * gq, up)
            })
            .fold(f64::INFINITY, f64::min),
    }
}

/// A file pose as translation and rotation.
fn split_pose(p: &[f64; 7]) -> (DVec3, DQuat) {
    (
        DVec3::new(p[0], p[1], p[2]),
        DQuat::from_xyzw(p[4], p[5], p[6], p[3]).normalize(),
    )
}

fn scene(ground_up: DVec3, specs: Vec<ShapeSpec>, frames: Vec<Vec<[f64; 7]>>) -> XcheckScene {
    XcheckScene {
        format: SCENE_FORMAT.to_string(),
        ground: Some(Ground {
            normal: ground_up.to_array(),
            offset: 0.0,
        }),
        hfield: None,
        bodies: named(specs),
        frames,
    }
}

/// The polytope of a random 14-, 18- or 26-DOP around a cloud of points.
fn kdop_polytope(rng: &mut Rng, size: f64) -> ConvexPolytope {
    let cloud: Vec<Vec3> = (0..12)
        .map(|_| {
            let p = vector(rng, 1.0);
            (p.normalize_or(DVec3::X) * size * rng.range_f64(0.6, 1.0)).as_vec3()
        })
        .collect();
    let polytope = match rng.below(3) {
        0 => Kdop::<14>::from_points(cloud).map(|k| k.polytope()),
        1 => Kdop::<18>::from_points(cloud).map(|k| k.polytope()),
        _ => Kdop::<26>::from_points(cloud).map(|k| k.polytope()),
    };
    polytope.unwrap_or_default()
}

/// A random k-DOP exported as its polytope's vertices.
fn kdop_vertices(rng: &mut Rng, size: f64) -> Vec<[f64; 3]> {
    kdop_polytope(rng, size)
        .vertices()
        .iter()
        .map(|v| v.as_dvec3().to_array())
        .collect()
}

/// Spheres falling under gravity onto a y-up ground, each coming to rest slightly
/// embedded (or just above) where it lands; resting spheres overlap their neighbours.
fn sphere_rain(rng: &mut Rng) -> XcheckScene {
    let n = 300;
    let up = DVec3::Y;
    let specs: Vec<ShapeSpec> = (0..n)
        .map(|_| ShapeSpec::Sphere {
            radius: round6(rng.range_f64(0.03, 0.08)),
        })
        .collect();
    let starts: Vec<(DVec3, f64, f64)> = specs
        .iter()
        .map(|s| {
            let r = s.bounding_radius();
            let rest = r - rng.range_f64(-5e-4, 2e-3);
            let xz = DVec3::new(rng.range_f64(-0.6, 0.6), 0.0, rng.range_f64(-0.6, 0.6));
            (xz, rest, rng.range_f64(0.0, 1.5))
        })
        .collect();
    let frames = (0..40)
        .map(|k| {
            let t = k as f64 * 0.0125;
            starts
                .iter()
                .map(|&(xz, rest, drop)| {
                    let height = (rest + drop - 4.9 * t * t).max(rest);
                    pose(xz + up * height, DQuat::IDENTITY)
                })
                .collect()
        })
        .collect();
    scene(up, specs, frames)
}

/// 100 boxes on a 10×10 grid on a z-up plane: flat, tilted by 1°, on an edge or on a
/// corner, random yaw, embedded by up to 2 mm or hovering by up to 1 mm, jittering.
fn boxes_spread(rng: &mut Rng) -> XcheckScene {
    let mut specs = Vec::new();
    let mut base = Vec::new();
    for i in 0..100 {
        let h = [
            0.05,
            0.05 * rng.range_f64(0.6, 1.4),
            0.05 * rng.range_f64(0.6, 1.4),
        ]
        .map(round6);
        let yaw = DQuat::from_rotation_z(rng.range_f64(-PI, PI));
        let tilt = match i % 4 {
            0 => DQuat::IDENTITY,
            1 => DQuat::from_rotation_x(1f64.to_radians()),
            2 => DQuat::from_rotation_x(FRAC_PI_4),
            _ => DQuat::from_rotation_arc(DVec3::ONE.normalize(), -DVec3::Z),
        };
        let q = yaw * tilt;
        let spec = ShapeSpec::Box { half_extents: h };
        let z = -lowest(&spec, q, DVec3::Z) - rng.range_f64(-1e-3, 2e-3);
        let xy = DVec3::new((i % 10) as f64 * 0.3, (i / 10) as f64 * 0.3, 0.0);
        base.push((xy + DVec3::Z * z, q));
        specs.push(spec);
    }
    let frames = jitter(rng, &base, 20, 2e-4, 2e-3);
    scene(DVec3::Z, specs, frames)
}

/// Each frame: the base poses moved by a random walk of `step` per frame (translation)
/// and `turn` radians (rotation).
fn jitter(
    rng: &mut Rng,
    base: &[(DVec3, DQuat)],
    frames: usize,
    step: f64,
    turn: f64,
) -> Vec<Vec<[f64; 7]>> {
    let mut now = base.to_vec();
    (0..frames)
        .map(|_| {
            let frame = now.iter().map(|&(t, q)| pose(t, q)).collect();
            for (t, q) in &mut now {
                *t += vector(rng, step);
                *q = (nudge(rng, turn) * *q).normalize();
            }
            frame
        })
        .collect()
}

/// 100 cubes piled 5×5×4: each layer on the one below with small offsets, random yaw
/// (face–face contacts turned about the normal), small tilts and overlaps of up to 1.5 mm.
fn boxes_piled(rng: &mut Rng) -> XcheckScene {
    let h = 0.05;
    let mut specs = Vec::new();
    let mut base = Vec::new();
    for layer in 0..4 {
        for i in 0..25 {
            let spec = ShapeSpec::Box {
                half_extents: [h; 3],
            };
            let q = DQuat::from_rotation_z(rng.range_f64(-FRAC_PI_4, FRAC_PI_4)) * nudge(rng, 1e-3);
            let xy = DVec3::new(
                (i % 5) as f64 * 2.05 * h + rng.range_f64(-0.01, 0.01),
                (i / 5) as f64 * 2.05 * h + rng.range_f64(-0.01, 0.01),
                0.0,
            );
            let z = h + layer as f64 * (2.0 * h - 1e-3) - rng.range_f64(-5e-4, 1.5e-3);
            base.push((xy + DVec3::Z * z, q));
            specs.push(spec);
        }
    }
    let frames = jitter(rng, &base, 20, 1e-4, 1e-3);
    scene(DVec3::Z, specs, frames)
}

/// Mixed shapes written through [`export`] from our own shape types: spheres, boxes,
/// capsules and k-DOPs (as polytope vertices) scattered and resting, plus capsule
/// configurations MuJoCo has rules for (lying, standing, parallel side by side,
/// crossing).
fn mixed(rng: &mut Rng) -> XcheckScene {
    let mut shapes = vec![Shape::plane(Vec3::Z, 0.0).expect("unit z")];
    let mut base: Vec<(DVec3, DQuat)> = vec![(DVec3::ZERO, DQuat::IDENTITY)];
    let capsule = |hl: f64, r: f64| {
        Shape::Capsule(
            Capsule::new(
                Vec3::new(0.0, 0.0, -hl as f32),
                Vec3::new(0.0, 0.0, hl as f32),
                r as f32,
            )
            .expect("valid capsule"),
        )
    };
    // Random bodies on a 6×6×2 lattice with neighbours overlapping a little.
    for i in 0..72 {
        let shape = match i % 4 {
            0 => Shape::Sphere(
                Sphere::new(Vec3::ZERO, rng.range_f64(0.05, 0.07) as f32).expect("radius"),
            ),
            1 => {
                Shape::cuboid(vector(rng, 0.02).abs().as_vec3() + Vec3::splat(0.035)).expect("box")
            }
            2 => capsule(rng.range_f64(0.02, 0.05), rng.range_f64(0.025, 0.04)),
            _ => Shape::Convex(Arc::new(kdop_polytope(rng, 0.065))),
        };
        let q = rng.rotation().as_dquat();
        let spec = export(std::slice::from_ref(&shape), &[vec![Pose::IDENTITY]])
            .expect("one shape")
            .bodies[0]
            .shape
            .clone();
        let (col, row, layer) = (i % 6, (i / 6) % 6, i / 36);
        let low = -lowest(&spec, q, DVec3::Z);
        let z = if layer == 0 {
            low - rng.range_f64(-5e-4, 2e-3)
        } else {
            0.13 + low + rng.range_f64(-0.01, 0.01)
        };
        let xy = DVec3::new(col as f64 * 0.12, row as f64 * 0.12, 0.0) + vector(rng, 0.006);
        shapes.push(shape);
        base.push((DVec3::new(xy.x, xy.y, z), q));
    }
    // Capsules MuJoCo has count rules for, away from the lattice.
    let lying = DQuat::from_rotation_y(FRAC_PI_2);
    let r = 0.03;
    let specials = [
        (DVec3::new(1.2, 0.0, r - 1e-3), lying), // lying: 2 ends below
        (DVec3::new(1.2, 0.3, 0.06 + r - 1e-3), DQuat::IDENTITY), // standing: 1
        (DVec3::new(1.2, 0.6, r - 1e-3), lying), // parallel pair ...
        (DVec3::new(1.2, 0.6 + 2.0 * r - 1e-3, r - 1e-3), lying), // ... side by side
        (DVec3::new(1.2, 0.9, r - 1e-3), lying), // crossing pair:
        (
            DVec3::new(1.2, 0.9, 3.0 * r - 2e-3),
            DQuat::from_rotation_z(FRAC_PI_2) * lying,
        ),
    ];
    for (t, q) in specials {
        shapes.push(capsule(0.06, r));
        base.push((t, q));
    }
    // Frames: the lattice settles a little; the special capsules stay put so their
    // configurations (exactly parallel, exactly lying) hold in every frame.
    let lattice = 1..=72;
    let mut now = base.clone();
    let frames: Vec<Vec<Pose>> = (0..30)
        .map(|_| {
            let frame = now
                .iter()
                .map(|(t, q)| Pose::new(t.as_vec3(), q.as_quat()).expect("finite pose"))
                .collect();
            for i in lattice.clone() {
                now[i].0 += vector(rng, 2e-4);
                now[i].1 = (nudge(rng, 2e-3) * now[i].1).normalize();
            }
            frame
        })
        .collect();
    export(&shapes, &frames).expect("one pose per shape")
}

/// 1,000 mixed bodies × 100 frames: a 10×10 grid of columns 10 bodies high, each body
/// randomly rotated in its cell, cells sized so that neighbours overlap by small amounts
/// about half of the time; the whole lattice drifts and turns a little per frame.
fn large(rng: &mut Rng) -> XcheckScene {
    let cell = 0.1;
    let mut specs = Vec::new();
    let mut base = Vec::new();
    for i in 0..1000 {
        let size = cell * 0.5 * rng.range_f64(0.85, 1.0);
        let spec = match rng.below(4) {
            0 => ShapeSpec::Sphere {
                radius: round6(size),
            },
            1 => ShapeSpec::Box {
                half_extents: [
                    size * 0.75,
                    size * rng.range_f64(0.5, 0.75),
                    size * rng.range_f64(0.5, 0.75),
                ]
                .map(round6),
            },
            2 => {
                let hl = round6(size * 0.5);
                ShapeSpec::Capsule {
                    radius: round6(size * 0.5),
                    a: [-hl, 0.0, 0.0],
                    b: [hl, 0.0, 0.0],
                }
            }
            _ => ShapeSpec::Convex {
                vertices: kdop_vertices(rng, size),
            },
        };
        let q = rng.rotation().as_dquat();
        let (col, row, layer) = (i % 10, (i / 10) % 10, i / 100);
        let z = if layer == 0 {
            -lowest(&spec, q, DVec3::Z) - rng.range_f64(-1e-3, 2e-3)
        } else {
            cell * (layer as f64 + 0.5) + rng.range_f64(-0.004, 0.004)
        };
        let xy = DVec3::new(col as f64 * cell, row as f64 * cell, 0.0) + vector(rng, 0.004);
        base.push((DVec3::new(xy.x, xy.y, z), q));
        specs.push(spec);
    }
    let frames = jitter(rng, &base, 100, 2e-4, 2e-3);
    scene(DVec3::Z, specs, frames)
}

/// A geom of a compound at translation `t` and rotation `q` in the body frame.
fn geom(t: DVec3, q: DQuat, shape: ShapeSpec) -> Geom {
    Geom {
        pose: pose(t, q),
        shape,
    }
}

/// One of four compound bodies scaled by `s` (about 0.1–0.2 m across): a table (box top,
/// four capsule legs placed by their geom poses), an L-block (two boxes, one turned by
/// its geom rotation), a dumbbell (two spheres and a capsule bar) and a snowman (two
/// overlapping spheres and a k-DOP hat).
fn compound(rng: &mut Rng, kind: usize, s: f64) -> ShapeSpec {
    let sphere = |r: f64| ShapeSpec::Sphere { radius: round6(r) };
    let cuboid = |h: [f64; 3]| ShapeSpec::Box {
        half_extents: h.map(round6),
    };
    let id = DQuat::IDENTITY;
    let geoms = match kind % 4 {
        0 => {
            let mut g = vec![geom(
                DVec3::new(0.0, 0.0, 0.05 * s),
                id,
                cuboid([0.08 * s, 0.07 * s, 0.01 * s]),
            )];
            for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let leg = ShapeSpec::Capsule {
                    radius: round6(0.01 * s),
                    a: [0.0, 0.0, round6(-0.045 * s)],
                    b: [0.0, 0.0, round6(0.035 * s)],
                };
                g.push(geom(DVec3::new(0.065 * x * s, 0.055 * y * s, 0.0), id, leg));
            }
            g
        }
        1 => vec![
            geom(DVec3::ZERO, id, cuboid([0.06 * s, 0.025 * s, 0.02 * s])),
            geom(
                DVec3::new(-0.04 * s, 0.0, 0.05 * s),
                DQuat::from_rotation_y(FRAC_PI_2),
                cuboid([0.035 * s, 0.025 * s, 0.02 * s]),
            ),
        ],
        2 => vec![
            geom(DVec3::new(-0.06 * s, 0.0, 0.0), id, sphere(0.03 * s)),
            geom(DVec3::new(0.06 * s, 0.0, 0.0), id, sphere(0.03 * s)),
            geom(
                DVec3::ZERO,
                id,
                ShapeSpec::Capsule {
                    radius: round6(0.012 * s),
                    a: [round6(-0.06 * s), 0.0, 0.0],
                    b: [round6(0.06 * s), 0.0, 0.0],
                },
            ),
        ],
        _ => vec![
            geom(DVec3::ZERO, id, sphere(0.045 * s)),
            geom(DVec3::new(0.0, 0.0, 0.06 * s), id, sphere(0.032 * s)),
            geom(
                DVec3::new(0.0, 0.0, 0.1 * s),
                rng.rotation().as_dquat(),
                ShapeSpec::Convex {
                    vertices: kdop_vertices(rng, 0.025 * s),
                },
            ),
        ],
    };
    ShapeSpec::Compound { geoms }
}

/// The terrain of [`hfield_mixed`]: 41 × 41 samples 0.1 m apart, rolling hills up to
/// about ±0.1 m with a little noise, placed z-up centred on the origin (the
/// heightfield's y axis turned onto the world's z).
fn terrain(rng: &mut Rng) -> HFieldSpec {
    let (n, cell) = (41, 0.1);
    let heights = (0..n * n)
        .map(|i| {
            let (x, z) = ((i % n) as f64 * cell, (i / n) as f64 * cell);
            let h = 0.07 * (0.9 * x).sin() * (0.7 * z).cos()
                + 0.025 * (2.1 * x + 1.3 * z).sin()
                + rng.range_f64(-0.004, 0.004);
            round6(h)
        })
        .collect();
    HFieldSpec {
        rows: n,
        columns: n,
        cell,
        heights,
        pose: pose(
            DVec3::new(-2.0, 2.0, 0.0),
            DQuat::from_rotation_x(FRAC_PI_2),
        ),
    }
}

/// The height at which `spec` turned by `q`, lowered from `top` above `(x, y)` onto
/// `statics` (a scene's ground and heightfield, no bodies) and the bodies already placed
/// (shape and pose; those more than `reach` away sideways are left out), first meets
/// them with signed distance `-depth` (our contacts; a negative depth is a gap): a 1 mm
/// scan down, then bisection within the step.
fn settle(
    statics: &XcheckScene,
    placed: &[(ShapeSpec, [f64; 7])],
    (spec, q): (&ShapeSpec, DQuat),
    (x, y, top): (f64, f64, f64),
    depth: f64,
) -> f64 {
    let reach = 0.4;
    let near: Vec<&(ShapeSpec, [f64; 7])> = placed
        .iter()
        .filter(|(_, p)| (p[0] - x).abs() < reach && (p[1] - y).abs() < reach)
        .collect();
    let mut probe = statics.clone();
    probe.format = impact_xcheck::SCENE_FORMAT_2.to_string();
    probe.bodies = near
        .iter()
        .map(|(shape, _)| shape.clone())
        .chain([spec.clone()])
        .map(|shape| Body {
            name: String::new(),
            shape,
        })
        .collect();
    let detect = DetectScene::new(&probe).expect("a valid probe");
    let me = near.len() as i64;
    let mut poses: Vec<Pose> = near
        .iter()
        .map(|(_, p)| impact_xcheck::to_pose(p).expect("a placed pose"))
        .collect();
    poses.push(Pose::IDENTITY);
    let target = -depth.max(0.0);
    let mut reached = |z: f64| {
        poses[near.len()] = Pose::new(DVec3::new(x, y, z).as_vec3(), q.as_quat()).expect("finite");
        detect
            .frame(&poses)
            .pairs
            .iter()
            .filter(|p| p.b == me)
            .any(|p| p.min_dist <= target)
    };
    let step = 1e-3;
    let mut hi = top;
    while !reached(hi - step) {
        hi -= step;
    }
    let mut lo = hi - step;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if reached(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi - depth.min(0.0)
}

/// 68 bodies on a heightfield, a ground plane 0.3 m below it: spheres, boxes, capsules,
/// k-DOPs and the four compounds, randomly turned, resting on the terrain embedded by up
/// to 2 mm or hovering by up to 1 mm, a third of them falling onto it first; 8 more
/// bodies beside the terrain rest on the ground.
fn hfield_mixed(rng: &mut Rng) -> XcheckScene {
    let hfield = terrain(rng);
    let up = DVec3::Z;
    let ground = -0.3;
    let statics = XcheckScene {
        format: impact_xcheck::SCENE_FORMAT_2.to_string(),
        ground: None,
        hfield: Some(hfield.clone()),
        bodies: Vec::new(),
        frames: Vec::new(),
    };
    let mut specs = Vec::new();
    // Per body: rest position, rotation, drop height.
    let mut base: Vec<(DVec3, DQuat, f64)> = Vec::new();
    for i in 0..76 {
        let size = rng.range_f64(0.04, 0.06);
        let spec = match i % 8 {
            0 => ShapeSpec::Sphere {
                radius: round6(size),
            },
            1 => ShapeSpec::Box {
                half_extents: [size, size * rng.range_f64(0.5, 1.0), size * 0.6].map(round6),
            },
            2 => ShapeSpec::Capsule {
                radius: round6(size * 0.5),
                a: [round6(-size), 0.0, 0.0],
                b: [round6(size), 0.0, 0.0],
            },
            3 => ShapeSpec::Convex {
                vertices: kdop_vertices(rng, size),
            },
            k => {
                let scale = rng.range_f64(0.9, 1.1);
                compound(rng, k, scale)
            }
        };
        let q = rng.rotation().as_dquat();
        let depth = rng.range_f64(-1e-3, 2e-3);
        let t = if i < 68 {
            let (col, row) = ((i % 9) as f64, (i / 9) as f64);
            let x = -1.8 + col * 0.45 + rng.range_f64(-0.05, 0.05);
            let y = -1.6 + row * 0.45 + rng.range_f64(-0.05, 0.05);
            DVec3::new(x, y, settle(&statics, &[], (&spec, q), (x, y, 0.4), depth))
        } else {
            let y = -1.4 + (i - 68) as f64 * 0.4;
            DVec3::new(2.5, y, ground - lowest(&spec, q, up) - depth)
        };
        let drop = if i % 3 == 0 {
            rng.range_f64(0.1, 0.5)
        } else {
            0.0
        };
        base.push((t, q, drop));
        specs.push(spec);
    }
    let frames = (0..30)
        .map(|k| {
            let t = k as f64 * 0.0125;
            base.iter()
                .map(|&(rest, q, drop)| {
                    let fall = (drop - 4.9 * t * t).max(0.0);
                    pose(rest + up * fall, q)
                })
                .collect()
        })
        .collect();
    XcheckScene {
        format: impact_xcheck::SCENE_FORMAT_2.to_string(),
        ground: Some(Ground {
            normal: up.to_array(),
            offset: ground,
        }),
        hfield: Some(hfield),
        bodies: named(specs),
        frames,
    }
}

/// 96 compound bodies (tables, L-blocks, dumbbells, snowmen) piled on a z-up ground:
/// dropped one at a time, randomly turned, onto 24 columns 0.16 m apart (jittered), each
/// lowered until its deepest contact with the ground or the bodies already there reaches
/// a random depth between −1 mm (a gap) and 2 mm; the pile jitters from frame to frame.
fn compounds_piled(rng: &mut Rng) -> XcheckScene {
    let cell = 0.16;
    let mut statics = scene(DVec3::Z, Vec::new(), Vec::new());
    statics.format = impact_xcheck::SCENE_FORMAT_2.to_string();
    let mut placed: Vec<(ShapeSpec, [f64; 7])> = Vec::new();
    for i in 0..96 {
        let scale = rng.range_f64(0.9, 1.08);
        let spec = compound(rng, i, scale);
        let q = rng.rotation().as_dquat();
        let (col, row) = (i % 6, (i / 6) % 4);
        let x = col as f64 * cell + rng.range_f64(-0.02, 0.02);
        let y = row as f64 * cell + rng.range_f64(-0.02, 0.02);
        let depth = rng.range_f64(-1e-3, 2e-3);
        let top = placed.iter().map(|(_, p)| p[2]).fold(0.0, f64::max) + 0.4;
        let z = settle(&statics, &placed, (&spec, q), (x, y, top), depth);
        placed.push((spec, pose(DVec3::new(x, y, z), q)));
    }
    let base: Vec<(DVec3, DQuat)> = placed.iter().map(|(_, p)| split_pose(p)).collect();
    let frames = jitter(rng, &base, 20, 1e-4, 1e-3);
    let mut scene = scene(
        DVec3::Z,
        placed.into_iter().map(|(shape, _)| shape).collect(),
        frames,
    );
    scene.format = impact_xcheck::SCENE_FORMAT_2.to_string();
    scene
}

/// Writes one scene from the shared random stream.
type SceneMaker = fn(&mut Rng) -> XcheckScene;

fn main() {
    let dir = Args::parse().dir;
    std::fs::create_dir_all(&dir).expect("create the output directory");
    let mut rng = Rng::new(0x5EED_0006);
    let scenes: [(&str, SceneMaker); 7] = [
        ("sphere_rain", sphere_rain),
        ("boxes_spread", boxes_spread),
        ("boxes_piled", boxes_piled),
        ("mixed", mixed),
        ("large_1000", large),
        ("hfield_mixed", hfield_mixed),
        ("compounds_piled", compounds_piled),
    ];
    for (name, make) in scenes {
        let scene = make(&mut rng);
        scene.validate().expect("generated scenes are valid");
        assert_eq!(scene.format, scene.required_format());
        let path = dir.join(format!("{name}.json"));
        let text = scene.to_json();
        std::fs::write(&path, &text).expect("write the scene");
        eprintln!(
            "{}: {} bodies × {} frames, {:.1} MB",
            path.display(),
            scene.bodies.len(),
            scene.frames.len(),
            text.len() as f64 / 1e6
        );
    }
}

/// The bodies of a scene, named `b0`, `b1`, … in order.
fn named(specs: Vec<ShapeSpec>) -> Vec<Body> {
    specs
        .into_iter()
        .enumerate()
        .map(|(i, shape)| Body {
            name: format!("b{i}"),
            shape,
        })
        .collect()
}
