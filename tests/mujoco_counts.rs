//! Raw contact counts against MuJoCo's (docs/mujoco.md, "Contact counts per pair
//! type", measured with mujoco-core 4.0.1 at margin 0 and penetration 1e-3), in both
//! argument orders, plus MuJoCo's random-pose rules on 2,000 poses each.

use glam::{Quat, Vec3};
use impact_narrow::contact::{contact, reduce, Shape};
use impact_narrow::{Capsule, Pose, Sphere};
use impact_testkit::shapes::{random_shape, Kind};
use impact_testkit::Rng;
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

/// MuJoCo's canonical configurations overlap by this much.
const PEN: f32 = 1e-3;

fn count(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> usize {
    let n = contact(a, pa, b, pb, 0.0).map_or(0, |m| m.points.len());
    let reversed = contact(b, pb, a, pa, 0.0).map_or(0, |m| m.points.len());
    assert_eq!(n, reversed, "argument order changed the count");
    n
}

fn pose(t: Vec3, q: Quat) -> Pose {
    Pose::new(t, q).unwrap()
}

fn ground() -> Shape {
    Shape::plane(Vec3::Z, 0.0).unwrap()
}

fn cube(h: f32) -> Shape {
    Shape::cuboid(Vec3::splat(h)).unwrap()
}

/// A capsule along local x with half length `hl`.
fn capsule_x(hl: f32, r: f32) -> Shape {
    Shape::Capsule(Capsule::new(Vec3::new(-hl, 0.0, 0.0), Vec3::new(hl, 0.0, 0.0), r).unwrap())
}

/// Height at which a box of half size `h` rotated by `q` dips `PEN` into z = 0.
fn resting_height(h: Vec3, q: Quat) -> f32 {
    let m = glam::Mat3::from_quat(q);
    let reach = (m.row(2).abs() * h).element_sum();
    reach - PEN
}

/// Rotation that points a cube's body diagonal (1,1,1) straight down.
fn corner_down() -> Quat {
    Quat::from_rotation_arc(Vec3::ONE.normalize(), -Vec3::Z)
}

#[test]
fn sphere_with_anything_is_one_point() {
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
    let up = |z: f32| Pose::from_translation(Vec3::new(0.0, 0.0, z));
    assert_eq!(count(&ground(), &Pose::IDENTITY, &ball, &up(0.5 - PEN)), 1);
    assert_eq!(count(&ball, &Pose::IDENTITY, &ball, &up(1.0 - PEN)), 1);
    assert_eq!(count(&cube(0.5), &Pose::IDENTITY, &ball, &up(1.0 - PEN)), 1);
    // Over a box edge.
    let edge = Pose::from_translation(Vec3::new(0.5 + 0.35, 0.0, 0.5 + 0.35));
    assert_eq!(count(&cube(0.5), &Pose::IDENTITY, &ball, &edge), 1);
    assert_eq!(
        count(&capsule_x(1.0, 0.5), &Pose::IDENTITY, &ball, &up(1.0 - PEN)),
        1
    );
}

#[test]
fn box_on_plane_flat_tilted_edge_corner_4_2_2_1() {
    let h = Vec3::splat(0.5);
    let cases = [
        (Quat::IDENTITY, 4),
        (Quat::from_rotation_x(1f32.to_radians()), 2),
        (Quat::from_rotation_x(FRAC_PI_4), 2),
        (corner_down(), 1),
    ];
    for (q, expected) in cases {
        let p = pose(Vec3::new(0.3, -0.2, resting_height(h, q)), q);
        assert_eq!(
            count(&ground(), &Pose::IDENTITY, &cube(0.5), &p),
            expected,
            "{q:?}"
        );
    }
}

#[test]
fn capsule_on_plane_lying_2_standing_1() {
    let c = capsule_x(0.8, 0.2);
    let lying = Pose::from_translation(Vec3::new(0.0, 0.0, 0.2 - PEN));
    assert_eq!(count(&ground(), &Pose::IDENTITY, &c, &lying), 2);
    let standing = pose(
        Vec3::new(0.0, 0.0, 1.0 - PEN),
        Quat::from_rotation_y(FRAC_PI_2),
    );
    assert_eq!(count(&ground(), &Pose::IDENTITY, &c, &standing), 1);
}

#[test]
fn capsules_parallel_2_half_offset_2_crossing_1_random_angle_1() {
    let c = capsule_x(1.0, 0.25);
    let side = |dx: f32, q: Quat| pose(Vec3::new(dx, 0.0, 0.5 - PEN), q);
    assert_eq!(
        count(&c, &Pose::IDENTITY, &c, &side(0.0, Quat::IDENTITY)),
        2
    );
    assert_eq!(
        count(&c, &Pose::IDENTITY, &c, &side(1.0, Quat::IDENTITY)),
        2
    );
    assert_eq!(
        count(
            &c,
            &Pose::IDENTITY,
            &c,
            &side(0.0, Quat::from_rotation_z(FRAC_PI_2))
        ),
        1
    );
    assert_eq!(
        count(
            &c,
            &Pose::IDENTITY,
            &c,
            &side(0.3, Quat::from_rotation_z(0.5))
        ),
        1
    );
}

#[test]
fn box_box_face_aligned_offset_small_on_big_twisted_4_4_4_8() {
    let stacked = |h: f32, dx: f32, q: Quat| pose(Vec3::new(dx, 0.1 * dx, 0.5 + h - PEN), q);
    let big = cube(0.5);
    assert_eq!(
        count(
            &big,
            &Pose::IDENTITY,
            &big,
            &stacked(0.5, 0.0, Quat::IDENTITY)
        ),
        4
    );
    assert_eq!(
        count(
            &big,
            &Pose::IDENTITY,
            &big,
            &stacked(0.5, 0.3, Quat::IDENTITY)
        ),
        4
    );
    assert_eq!(
        count(
            &big,
            &Pose::IDENTITY,
            &cube(0.2),
            &stacked(0.2, 0.1, Quat::IDENTITY)
        ),
        4
    );
    let twisted = stacked(0.5, 0.0, Quat::from_rotation_z(FRAC_PI_4));
    assert_eq!(count(&big, &Pose::IDENTITY, &big, &twisted), 8);
}

#[test]
fn box_box_edge_on_face_2_edge_edge_1_corner_on_face_1() {
    let big = cube(0.5);
    let h = Vec3::splat(0.5);
    let on_top = |q: Quat| pose(Vec3::new(0.05, 0.02, 0.5 + resting_height(h, q)), q);
    assert_eq!(
        count(
            &big,
            &Pose::IDENTITY,
            &big,
            &on_top(Quat::from_rotation_x(FRAC_PI_4))
        ),
        2
    );
    assert_eq!(
        count(&big, &Pose::IDENTITY, &big, &on_top(corner_down())),
        1
    );
    // Two ridges crossing: the lower box shows an edge along x, the upper one along y.
    let ridge_x = Quat::from_rotation_x(FRAC_PI_4);
    let ridge_y = Quat::from_rotation_y(FRAC_PI_4);
    let reach = 0.5 * std::f32::consts::SQRT_2;
    let upper = pose(Vec3::new(0.0, 0.0, 2.0 * reach - PEN), ridge_y);
    assert_eq!(count(&big, &pose(Vec3::ZERO, ridge_x), &big, &upper), 1);
}

#[test]
fn box_capsule_lying_2_standing_1_along_edge_2_across_edge_1() {
    let big = cube(0.5);
    let c = capsule_x(0.3, 0.1);
    let lying = Pose::from_translation(Vec3::new(0.1, 0.0, 0.6 - PEN));
    assert_eq!(count(&big, &Pose::IDENTITY, &c, &lying), 2);
    let standing = pose(
        Vec3::new(0.1, 0.0, 0.9 - PEN),
        Quat::from_rotation_y(FRAC_PI_2),
    );
    assert_eq!(count(&big, &Pose::IDENTITY, &c, &standing), 1);
    // A box turned 45° about x shows a ridge along x on top.
    let ridge = pose(Vec3::ZERO, Quat::from_rotation_x(FRAC_PI_4));
    let top = 0.5 * std::f32::consts::SQRT_2 + 0.1 - PEN;
    let along = Pose::from_translation(Vec3::new(0.0, 0.0, top));
    assert_eq!(count(&big, &ridge, &c, &along), 2);
    let across = pose(Vec3::new(0.0, 0.0, top), Quat::from_rotation_z(FRAC_PI_2));
    assert_eq!(count(&big, &ridge, &c, &across), 1);
}

/// MuJoCo's rule, 0 mismatches in 2000 poses: box–plane = min(corners below, 4).
#[test]
fn box_plane_random_poses_min_corners_below_4() {
    let mut rng = Rng::new(41);
    for _ in 0..2000 {
        let n = rng.direction();
        let offset = rng.range(-1.0, 1.0);
        let plane = Shape::plane(n, offset).unwrap();
        let h = rng.vec(0.05, 1.0);
        let p = pose(
            n * (offset + rng.range(-1.0, 1.0)) + rng.direction(),
            rng.rotation(),
        );
        let below = (0..8)
            .filter(|&v| {
                let s = Vec3::new(
                    if v & 1 != 0 { 1.0 } else { -1.0 },
                    if v & 2 != 0 { 1.0 } else { -1.0 },
                    if v & 4 != 0 { 1.0 } else { -1.0 },
                );
                n.dot(p.transform_point(s * h)) - offset <= 0.0
            })
            .count();
        let got = count(&plane, &Pose::IDENTITY, &Shape::cuboid(h).unwrap(), &p);
        assert_eq!(got, below.min(4), "h {h:?} pose {p:?} plane {n:?} {offset}");
    }
}

/// MuJoCo's rule, 0 mismatches in 2000 poses: capsule–plane = segment ends below.
#[test]
fn capsule_plane_random_poses_ends_below() {
    let mut rng = Rng::new(42);
    for _ in 0..2000 {
        let n = rng.direction();
        let offset = rng.range(-1.0, 1.0);
        let plane = Shape::plane(n, offset).unwrap();
        let (hl, r) = (rng.range(0.05, 1.0), rng.range(0.05, 0.5));
        let c = capsule_x(hl, r);
        let p = pose(
            n * (offset + rng.range(-1.0, 1.0)) + rng.direction(),
            rng.rotation(),
        );
        let below = [-hl, hl]
            .into_iter()
            .filter(|&x| n.dot(p.transform_point(Vec3::new(x, 0.0, 0.0))) - offset - r <= 0.0)
            .count();
        assert_eq!(count(&plane, &Pose::IDENTITY, &c, &p), below);
    }
}

/// MuJoCo's histograms: random overlapping box–box poses give 1 to 8 points, box–capsule
/// 1 or 2; the reduced manifold has at most 4, keeps the deepest point and is a subset.
#[test]
fn random_box_box_1_to_8_box_capsule_1_or_2_reduced_at_most_4() {
    let mut rng = Rng::new(43);
    let mut seen = [0usize; 9];
    let mut pairs = 0;
    while pairs < 2000 {
        let ha = rng.vec(0.1, 1.0);
        let hb = rng.vec(0.1, 1.0);
        let pa = pose(Vec3::ZERO, rng.rotation());
        let pb = rng.pose(2.0);
        let (a, b) = (Shape::cuboid(ha).unwrap(), Shape::cuboid(hb).unwrap());
        let Some(m) = contact(&a, &pa, &b, &pb, 0.0) else {
            continue;
        };
        pairs += 1;
        assert!((1..=8).contains(&m.points.len()), "{m:?}");
        seen[m.points.len()] += 1;
        let r = reduce(&m);
        assert!(r.points.len() <= 4 && r.points.len() == m.points.len().min(4));
        assert_eq!(r.deepest(), m.deepest());
        assert!(r.points.iter().all(|p| m.points.contains(p)));
        let c = capsule_x(rng.range(0.0, 1.0), rng.range(0.05, 0.5));
        if let Some(m) = contact(&a, &pa, &c, &pb, 0.0) {
            assert!((1..=2).contains(&m.points.len()), "{m:?}");
        }
    }
    // Face contacts (4 and more) must be common, as in MuJoCo's histogram.
    assert!(seen[4..].iter().sum::<usize>() > 200, "{seen:?}");
    println!("box_box random counts {seen:?}");
}

/// MuJoCo's mesh–plane rule: between 1 and min(vertices below, 4) points, here exactly
/// min(vertices below, 4) (the deepest vertex, then the ones spreading the area), on
/// 2,000 random k-DOP poses.
#[test]
fn convex_plane_random_poses_min_vertices_below_4() {
    let mut rng = Rng::new(44);
    for _ in 0..2000 {
        let n = rng.direction();
        let offset = rng.range(-1.0, 1.0);
        let plane = Shape::plane(n, offset).unwrap();
        let (poly, size) = random_shape(&mut rng, Kind::Convex);
        let p = pose(
            n * (offset + rng.range(-size, size)) + rng.direction(),
            rng.rotation(),
        );
        let Shape::Convex(c) = &poly else {
            unreachable!()
        };
        let below = c
            .vertices()
            .iter()
            .filter(|&&v| n.dot(p.transform_point(v)) - offset <= 0.0)
            .count();
        assert_eq!(count(&plane, &Pose::IDENTITY, &poly, &p), below.min(4));
    }
}
