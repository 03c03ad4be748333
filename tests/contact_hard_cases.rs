//! Named hard cases for contact manifolds, from docs/hard-cases.md (its sources:
//! FCL, coal, Jolt, Box2D v3, MuJoCo, parry and Ericson's RTCD), plus the margin,
//! feature-id and argument-order contracts.

use glam::{DMat3, DVec3, Quat, Vec3};
use impact_narrow::contact::{contact, feature, reduce, Manifold, Shape};
use impact_narrow::{Capsule, Pose, Sphere};
use impact_oracle::shapes::depth_is_minimal;
use impact_testkit::contact::{dquat, reference_f64};
use impact_testkit::shapes::{random_shape, Kind, PAIRS};
use impact_testkit::Rng;
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

fn pose(t: Vec3, q: Quat) -> Pose {
    Pose::new(t, q).unwrap()
}

fn ball(r: f32) -> Shape {
    Shape::Sphere(Sphere::new(Vec3::ZERO, r).unwrap())
}

fn capsule(a: Vec3, b: Vec3, r: f32) -> Shape {
    Shape::Capsule(Capsule::new(a, b, r).unwrap())
}

fn cuboid(h: Vec3) -> Shape {
    Shape::cuboid(h).unwrap()
}

/// The manifold of `a` placed at `at` (no rotation) against `b` at the origin, margin 0.
fn touch(a: &Shape, at: Vec3, b: &Shape) -> Manifold {
    contact(a, &Pose::from_translation(at), b, &Pose::IDENTITY, 0.0).unwrap()
}

fn unit_and_finite(m: &Manifold) {
    assert!(
        m.normal.is_finite() && (m.normal.length() - 1.0).abs() < 1e-5,
        "{m:?}"
    );
    for p in &m.points {
        assert!(p.point.is_finite() && p.distance.is_finite(), "{m:?}");
    }
}

/// Parry chooses +X for coincident centres (FCL reports zero, Jolt +Y); we document +X.
#[test]
fn coincident_sphere_centres_normal_plus_x_depth_r1_plus_r2() {
    let m = contact(
        &ball(1.0),
        &Pose::IDENTITY,
        &ball(0.5),
        &Pose::IDENTITY,
        0.0,
    )
    .unwrap();
    assert_eq!(m.normal, Vec3::X);
    assert_eq!(m.points[0].distance, -1.5);
}

/// Closed sets: exactly touching spheres are in contact at margin 0.
#[test]
fn exactly_touching_spheres_are_in_contact() {
    let m = contact(
        &ball(1.0),
        &Pose::IDENTITY,
        &ball(1.0),
        &Pose::from_translation(Vec3::X * 2.0),
        0.0,
    )
    .unwrap();
    assert_eq!(m.points[0].distance, 0.0);
}

/// FCL test_sphere_box: centre inside the box leaves through the nearest face, depth
/// r + distance to that face, within 20 ε L over random rotations; at the box centre
/// the tie goes to the thinnest axis, + side.
#[test]
fn sphere_centre_inside_box_fcl_test_sphere_box() {
    let h = Vec3::new(1.0, 2.0, 3.0);
    let mut rng = Rng::new(5);
    for _ in 0..1000 {
        let q = rng.rotation();
        let pb = pose(rng.direction(), q);
        let local = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-2.0, 2.0),
            rng.range(-3.0, 3.0),
        ) * 0.99;
        let r = rng.range(0.01, 0.5);
        let pa = Pose::from_translation(pb.transform_point(local));
        let m = contact(&ball(r), &pa, &cuboid(h), &pb, 0.0).unwrap();
        let room = h - local.abs();
        let k = room.min_position();
        let mut outward = Vec3::ZERO;
        outward[k] = local[k].signum();
        let expected = -(room[k] + r);
        assert!(
            (m.points[0].distance - expected).abs() <= 20.0 * f32::EPSILON * 3.0 * 4.0,
            "{m:?}"
        );
        // From the sphere to the box: against the box's outward face normal.
        assert!((m.normal + q * outward).length() < 1e-5);
    }
    let m = contact(
        &ball(0.1),
        &Pose::IDENTITY,
        &cuboid(h),
        &Pose::IDENTITY,
        0.0,
    )
    .unwrap();
    assert_eq!(m.normal, -Vec3::X);
    assert!((m.points[0].distance + 1.1).abs() < 1e-6);
    // On a face and on a corner: depth r.
    for c in [Vec3::new(1.0, 0.0, 0.0), h] {
        let m = touch(&ball(0.1), c, &cuboid(h));
        assert!((m.points[0].distance + 0.1).abs() < 1e-6, "{c:?} {m:?}");
        unit_and_finite(&m);
    }
}

/// Hard cases, "Scale mismatch": box (15,1,1) with r = 0.01, and r = 10 with a small box.
#[test]
fn scale_mismatch_long_box_tiny_sphere_and_big_sphere_small_box() {
    let m = touch(
        &ball(0.01),
        Vec3::new(14.0, 1.005, 0.0),
        &cuboid(Vec3::new(15.0, 1.0, 1.0)),
    );
    assert!((m.points[0].distance + 0.005).abs() < 1e-5 && (m.normal + Vec3::Y).length() < 1e-5);
    let m = touch(
        &ball(10.0),
        Vec3::new(0.0, 0.0, 10.1),
        &cuboid(Vec3::new(0.1, 0.15, 0.2)),
    );
    assert!((m.points[0].distance + 0.1).abs() < 1e-5 && (m.normal + Vec3::Z).length() < 1e-5);
}

/// FCL test_fcl_capsule_capsule BothZeroLength / OneZeroLength: capsules of zero
/// length behave as spheres.
#[test]
fn zero_length_capsules_fcl_both_and_one_zero_length() {
    let point = capsule(Vec3::ZERO, Vec3::ZERO, 0.5);
    let far = Pose::from_translation(Vec3::new(0.6, 0.8, 0.0));
    let m = contact(&point, &Pose::IDENTITY, &point, &far, 0.0).unwrap();
    assert!(
        (m.points[0].distance + 0.0).abs() < 1e-6
            && (m.normal - Vec3::new(0.6, 0.8, 0.0)).length() < 1e-6
    );
    let long = capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.5);
    let m = contact(
        &long,
        &Pose::IDENTITY,
        &point,
        &Pose::from_translation(Vec3::new(0.3, 0.9, 0.0)),
        0.0,
    )
    .unwrap();
    assert!((m.points[0].distance + 0.1).abs() < 1e-6 && (m.normal - Vec3::Y).length() < 1e-6);
    assert_eq!(m.points.len(), 1);
    let m = contact(&point, &Pose::IDENTITY, &point, &Pose::IDENTITY, 0.0).unwrap();
    unit_and_finite(&m);
}

/// FCL ParallelSegments: parallel capsules give two points inside the shared span,
/// both at the exact depth.
#[test]
fn parallel_capsules_two_points_in_overlap_fcl_parallel_segments() {
    let c = capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.25);
    for dx in [0.0, 0.7, -1.5] {
        let m = contact(
            &c,
            &Pose::IDENTITY,
            &c,
            &Pose::from_translation(Vec3::new(dx, 0.45, 0.0)),
            0.0,
        )
        .unwrap();
        assert_eq!(m.points.len(), 2, "{m:?}");
        let (lo, hi) = ((dx - 1.0).max(-1.0), (dx + 1.0).min(1.0));
        for p in &m.points {
            assert!((p.distance + 0.05).abs() < 1e-6);
            assert!(p.point.x >= lo - 1e-6 && p.point.x <= hi + 1e-6, "{m:?}");
        }
        assert!((m.points[0].point.x - m.points[1].point.x).abs() > 0.4);
        assert_ne!(m.points[0].feature, m.points[1].feature);
    }
}

/// flexible-collision-library/fcl#436: capsule axes crossing (segment distance 0): normal along a1 × a2, depth
/// r1 + r2.
#[test]
fn crossing_capsule_axes_normal_along_cross_product_fcl_436() {
    let a = capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.3);
    let b = capsule(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.2);
    let m = contact(&a, &Pose::IDENTITY, &b, &Pose::IDENTITY, 0.0).unwrap();
    assert!(m.normal.cross(Vec3::Z).length() < 1e-6);
    assert!((m.points[0].distance + 0.5).abs() < 1e-6);
}

/// Coaxial capsule inside a capsule: a finite unit normal perpendicular to the axis.
#[test]
fn coaxial_capsule_inside_capsule_normal_perpendicular() {
    let a = capsule(Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.0, 0.0, 2.0), 1.0);
    let b = capsule(Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.0, 0.0, 0.5), 0.2);
    let m = contact(&a, &Pose::IDENTITY, &b, &Pose::IDENTITY, 0.0).unwrap();
    unit_and_finite(&m);
    assert!(m.normal.z.abs() < 1e-6);
    assert!((m.deepest().unwrap() + 1.2).abs() < 1e-6);
}

/// Tiny capsule (L = 1e-4, r = 1e-5) on a plane: relative error at most 1e-3.
#[test]
fn tiny_capsule_on_plane_relative_error() {
    let c = capsule(Vec3::new(-5e-5, 0.0, 0.0), Vec3::new(5e-5, 0.0, 0.0), 1e-5);
    let m = contact(
        &Shape::plane(Vec3::Z, 0.0).unwrap(),
        &Pose::IDENTITY,
        &c,
        &Pose::from_translation(Vec3::new(3.0, 2.0, 0.5e-5)),
        0.0,
    )
    .unwrap();
    assert_eq!(m.points.len(), 2);
    for p in &m.points {
        assert!(
            (p.distance + 0.5e-5).abs() <= 1e-3 * 0.5e-5 + 1e-3 * 1e-5,
            "{m:?}"
        );
    }
}

/// A capsule tilted 2° with both ends sunk into a box face (from `mixed_shapes.ron` with
/// the sphere rain's seed 5: with one point at the deeper end the capsule pivoted on it
/// and sank through the ground). Both ends are points, as on a plane (MuJoCo's rule),
/// at their own depths along the face normal; the same for the box as a 6-DOP polytope.
#[test]
fn tilted_capsule_on_box_face_keeps_both_ends_mixed_shapes_seed5() {
    let ground = cuboid(Vec3::new(60.0, 0.5, 60.0));
    let ground_pose = Pose::from_translation(Vec3::new(0.0, -0.5, 0.0));
    let c = capsule(Vec3::new(0.0, -0.5, 0.0), Vec3::new(0.0, 0.5, 0.0), 0.25);
    let q = Quat::from_xyzw(0.39501467, -0.18023399, 0.6020163, 0.670116).normalize();
    let at = pose(Vec3::new(2.2617655, 0.18652728, -0.3248971), q);
    let ends = [Vec3::new(0.0, -0.5, 0.0), Vec3::new(0.0, 0.5, 0.0)]
        .map(|e| at.transform_point(e).y - 0.25);
    assert!(ends[0] < 0.0 && ends[1] < 0.0 && (ends[0] - ends[1]).abs() > 0.03);
    let slabs = [-60.0, 60.0, -0.5, 0.5, -60.0, 60.0];
    let polytope = Shape::Convex(std::sync::Arc::new(
        impact_narrow::polytope::ConvexPolytope::from_kdop(
            &impact_narrow::Kdop::<6>::new(slabs).unwrap(),
        ),
    ));
    for (name, b) in [("box", &ground), ("6-DOP", &polytope)] {
        for (m, flip) in [
            (contact(b, &ground_pose, &c, &at, 0.0).unwrap(), 1.0),
            (contact(&c, &at, b, &ground_pose, 0.0).unwrap(), -1.0),
        ] {
            assert_eq!(m.points.len(), 2, "{name}: {m:?}");
            assert!((m.normal * flip - Vec3::Y).length() < 1e-5, "{name}: {m:?}");
            let mut depths: Vec<f32> = m.points.iter().map(|p| p.distance).collect();
            depths.sort_by(f32::total_cmp);
            let mut want = ends.to_vec();
            want.sort_by(f32::total_cmp);
            for (got, want) in depths.iter().zip(&want) {
                assert!((got - want).abs() < 1e-4, "{name}: {depths:?} vs {want:?}");
            }
        }
    }
}

/// Near-parallel sweep: angle 10^-k, k = 1..12, against an f64 reference: bounded
/// error, never NaN.
#[test]
fn near_parallel_capsules_sweep_10_pow_minus_k() {
    for k in 1..=12 {
        let angle = 10f64.powi(-k);
        let a = capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.3);
        let dir = DVec3::new(angle.cos(), angle.sin(), 0.0);
        let (p, q) = (
            DVec3::new(0.2, 0.0, 0.5) - dir,
            DVec3::new(0.2, 0.0, 0.5) + dir,
        );
        let b = capsule(p.as_vec3(), q.as_vec3(), 0.3);
        let m = contact(&a, &Pose::IDENTITY, &b, &Pose::IDENTITY, 0.0).unwrap();
        unit_and_finite(&m);
        // f64: the segments' distance; the lines cross above x = 0.2 - cos·(0.2 / ...).
        let reference = reference_f64(&a, &Pose::IDENTITY, &b, &Pose::IDENTITY).unwrap();
        assert!(
            (-m.deepest().unwrap() as f64 - reference.1).abs() < 1e-5,
            "k {k}: {m:?} vs {reference:?}"
        );
        assert!(
            m.normal.as_dvec3().angle_between(reference.0.unwrap()) < 1e-3,
            "k {k}"
        );
    }
}

/// f64 SAT over the 15 axes: the separation (positive) or minus the depth of two boxes.
fn box_box_separation_f64(ha: Vec3, pa: &Pose, hb: Vec3, pb: &Pose) -> f64 {
    let rot = |q: Quat| DMat3::from_quat(dquat(q));
    let (ra, rb) = (rot(pa.rotation), rot(pb.rotation));
    let (ha, hb) = (ha.as_dvec3(), hb.as_dvec3());
    let t = pb.translation.as_dvec3() - pa.translation.as_dvec3();
    let ax = [ra.x_axis, ra.y_axis, ra.z_axis];
    let bx = [rb.x_axis, rb.y_axis, rb.z_axis];
    let mut axes: Vec<DVec3> = ax.iter().chain(bx.iter()).copied().collect();
    for a in ax {
        for b in bx {
            let l = a.cross(b);
            if l.length() > 1e-12 {
                axes.push(l.normalize());
            }
        }
    }
    axes.iter()
        .map(|&u| {
            let reach = |h: DVec3, m: [DVec3; 3]| {
                h.x * m[0].dot(u).abs() + h.y * m[1].dot(u).abs() + h.z * m[2].dot(u).abs()
            };
            t.dot(u).abs() - reach(ha, ax) - reach(hb, bx)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// RTCD 4.4.1 / RAPID: near-parallel edges make the cross axes ~0. Relative rotations
/// {0, 1e-8, 1e-4} about random axes with gaps ±1e-6 L against an f64 SAT: the depth
/// agrees within 2e-6 L (rounding of f32 poses at this size) and separated boxes give
/// no contact.
#[test]
fn near_parallel_box_edges_rtcd_4_4_1() {
    let mut rng = Rng::new(17);
    for size in [1.0f32, 100.0] {
        for angle in [0.0f32, 1e-8, 1e-4] {
            for gap in [1e-6f32, -1e-6] {
                for _ in 0..50 {
                    let h = Vec3::new(0.5, 0.4, 0.3) * size;
                    let q = Quat::from_axis_angle(rng.direction(), angle);
                    let base = rng.rotation();
                    let pa = pose(Vec3::ZERO, base);
                    let lateral = Vec3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), 0.0) * size;
                    let local = lateral + Vec3::Z * (2.0 * h.z + gap * size);
                    let pb = pose(base * local, base * q);
                    let reference = box_box_separation_f64(h, &pa, h, &pb);
                    let ours = contact(&cuboid(h), &pa, &cuboid(h), &pb, 0.0);
                    let got = ours.as_ref().map_or(0.0, |m| {
                        unit_and_finite(m);
                        m.deepest().unwrap() as f64
                    });
                    let tol = 2e-6 * size as f64;
                    assert!(
                        (got - reference.min(0.0)).abs() <= tol,
                        "size {size} angle {angle} gap {gap}: {got} vs {reference}"
                    );
                }
            }
        }
    }
}

/// FCL test_fcl_box_box face–face: 4 points, depth and normal exact; the 45° twist an
/// octagon of 8; edge–edge one point with the edge normal.
#[test]
fn box_box_face_face_exact_twist_octagon_edge_edge_one_point() {
    let h = Vec3::splat(0.5);
    let m = contact(
        &cuboid(h),
        &Pose::IDENTITY,
        &cuboid(h),
        &Pose::from_translation(Vec3::new(0.1, 0.2, 0.9)),
        0.0,
    )
    .unwrap();
    assert_eq!(m.points.len(), 4);
    assert_eq!(m.normal, Vec3::Z);
    assert!(m.points.iter().all(|p| (p.distance + 0.1).abs() < 1e-6));
    let twisted = pose(Vec3::new(0.0, 0.0, 0.95), Quat::from_rotation_z(FRAC_PI_4));
    let m = contact(&cuboid(h), &Pose::IDENTITY, &cuboid(h), &twisted, 0.0).unwrap();
    assert_eq!(m.points.len(), 8);
    let ids: std::collections::BTreeSet<u32> = m.points.iter().map(|p| p.feature).collect();
    assert_eq!(ids.len(), 8, "feature ids must be distinct");
    // Ridge along x under a ridge along y: one point, normal straight up.
    let reach = 0.5 * std::f32::consts::SQRT_2;
    let lower = pose(Vec3::ZERO, Quat::from_rotation_x(FRAC_PI_4));
    let upper = pose(
        Vec3::new(0.0, 0.0, 2.0 * reach - 0.01),
        Quat::from_rotation_y(FRAC_PI_4),
    );
    let m = contact(&cuboid(h), &lower, &cuboid(h), &upper, 0.0).unwrap();
    assert_eq!(m.points.len(), 1);
    assert!((m.normal - Vec3::Z).length() < 1e-5);
    assert!((m.points[0].distance + 0.01).abs() < 1e-5);
    let (fa, fb) = (
        feature::of_a(m.points[0].feature),
        feature::of_b(m.points[0].feature),
    );
    assert_eq!(
        (fa & 0xf000, fb & 0xf000),
        (feature::edge(0), feature::edge(0))
    );
}

/// flexible-collision-library/fcl#493: kissing tilted boxes of sizes 0.01 … 1000 with gaps of ±1e-15 max(1, L):
/// no panic, and every reported point lies on both surfaces to f32 resolution.
#[test]
fn kissing_tilted_boxes_sizes_0_01_to_1000_fcl_493() {
    let mut rng = Rng::new(493);
    for size in [0.01f32, 0.1, 1.0, 10.0, 100.0, 1000.0] {
        for sign in [1.0f32, -1.0] {
            for _ in 0..20 {
                let ha = Vec3::new(1.0, 0.7, 0.5) * size;
                let hb = Vec3::new(0.6, 0.8, 0.4) * size;
                let q = rng.rotation();
                let m = glam::Mat3::from_quat(q);
                let reach = (m.row(2).abs() * hb).element_sum();
                let gap = sign * 1e-15 * size.max(1.0);
                let pb = pose(Vec3::new(0.1 * size, -0.2 * size, ha.z + reach + gap), q);
                let Some(man) = contact(&cuboid(ha), &Pose::IDENTITY, &cuboid(hb), &pb, 0.0) else {
                    continue;
                };
                unit_and_finite(&man);
                let tol = 8.0 * f32::EPSILON * size * 4.0;
                for p in &man.points {
                    assert!(p.distance.abs() <= tol, "size {size}: {man:?}");
                    let on_a = (p.point.abs() - ha).max(Vec3::ZERO).length();
                    let local_b = pb.inverse_transform_point(p.point);
                    let on_b = (local_b.abs() - hb).max(Vec3::ZERO).length();
                    assert!(on_a <= tol && on_b <= tol, "size {size}: {p:?}");
                }
            }
        }
    }
}

/// MuJoCo engine_collision_box_test: concentric and contained boxes, and a thin box
/// tunnelled halfway into another, give finite manifolds with the SAT depth.
#[test]
fn deep_penetration_concentric_contained_tunnelled_mujoco_box_test() {
    let big = Vec3::new(1.0, 1.5, 2.0);
    let m = contact(
        &cuboid(big),
        &Pose::IDENTITY,
        &cuboid(big),
        &Pose::IDENTITY,
        0.0,
    )
    .unwrap();
    unit_and_finite(&m);
    assert!((m.deepest().unwrap() + 2.0).abs() < 1e-5, "{m:?}");
    let small = Vec3::splat(0.2);
    let inside = pose(Vec3::new(0.1, 0.2, -0.3), Quat::from_rotation_y(0.3));
    let m = contact(&cuboid(big), &Pose::IDENTITY, &cuboid(small), &inside, 0.0).unwrap();
    unit_and_finite(&m);
    let reference = box_box_separation_f64(big, &Pose::IDENTITY, small, &inside);
    assert!(
        (m.deepest().unwrap() as f64 - reference).abs() < 1e-5,
        "{m:?} {reference}"
    );
    let thin = Vec3::new(2.0, 2.0, 0.01);
    let tunnelled = pose(Vec3::new(0.0, 0.0, 0.5), Quat::from_rotation_x(FRAC_PI_2));
    let m = contact(
        &cuboid(Vec3::splat(0.5)),
        &Pose::IDENTITY,
        &cuboid(thin),
        &tunnelled,
        0.0,
    )
    .unwrap();
    unit_and_finite(&m);
    let reference = box_box_separation_f64(Vec3::splat(0.5), &Pose::IDENTITY, thin, &tunnelled);
    assert!((m.deepest().unwrap() as f64 - reference).abs() < 1e-5);
}

/// Box2D ShapeDistanceShortEdgeTest: a plank of half-thickness 1.6 mm and a point 5 mm
/// off its short end: separated, with a unit normal, inside the margin.
#[test]
fn thin_plank_short_end_box2d_shape_distance() {
    let plank = cuboid(Vec3::new(0.5, 0.0016, 0.2));
    let point = ball(0.0);
    let at = Pose::from_translation(Vec3::new(0.505, 0.0, 0.0));
    assert!(contact(&plank, &Pose::IDENTITY, &point, &at, 0.0).is_none());
    let m = contact(&plank, &Pose::IDENTITY, &point, &at, 0.01).unwrap();
    assert!((m.points[0].distance - 0.005).abs() < 1e-6 && (m.normal - Vec3::X).length() < 1e-6);
}

/// Random poses for a pair, with b within reach of a.
fn random_pair(rng: &mut Rng, ka: Kind, kb: Kind) -> (Shape, Pose, Shape, Pose) {
    let (a, ra) = random_shape(rng, ka);
    let (b, rb) = random_shape(rng, kb);
    let pa = rng.pose(1.0);
    let centre = if let Shape::Plane { normal, offset } = a {
        normal * (offset + rng.range(-rb, rb)) + rng.direction()
    } else {
        pa.translation + rng.direction() * rng.range(0.0, ra + rb)
    };
    (a, pa, b, pose(centre, rng.rotation()))
}

/// Jolt LongCapsuleVsEmbeddedBox's metamorphic test on 1,000 random penetrating poses
/// per pair: moving b by 1.01 × depth along the normal separates, by 0.99 × does not.
#[test]
fn metamorphic_1_01_separates_0_99_overlaps_1000_poses_per_pair() {
    let mut rng = Rng::new(101);
    for (ka, kb) in PAIRS {
        let mut done = 0;
        while done < 1000 {
            let (a, pa, b, pb) = random_pair(&mut rng, ka, kb);
            let Some(m) = contact(&a, &pa, &b, &pb, 0.0) else {
                continue;
            };
            let depth = -m.deepest().unwrap();
            if depth <= 1e-3 {
                continue;
            }
            done += 1;
            assert!(
                depth_is_minimal(&a, &pa, &b, &pb, m.normal, depth, 0.01),
                "{ka:?} {kb:?}: {a:?} {pa:?} {b:?} {pb:?} {m:?}"
            );
        }
    }
}

/// Speculative contacts: within the margin every pair reports points with positive
/// distance equal to the gap; margin 0 reports nothing.
#[test]
fn margin_reports_separated_points_with_positive_distance() {
    let gap = 0.05;
    let h = Vec3::splat(0.5);
    let c = capsule(Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), 0.25);
    let cases: Vec<(Shape, Shape, f32)> = vec![
        (ball(0.5), ball(0.25), 0.75),
        (ball(0.5), c.clone(), 0.75),
        (ball(0.5), cuboid(h), 1.0),
        (c.clone(), c.clone(), 0.5),
        (c.clone(), cuboid(h), 0.75),
        (cuboid(h), cuboid(h), 1.0),
    ];
    for (a, b, touching) in cases {
        let pb = Pose::from_translation(Vec3::Z * (touching + gap));
        assert!(
            contact(&a, &Pose::IDENTITY, &b, &pb, 0.0).is_none(),
            "{a:?} {b:?}"
        );
        assert!(
            contact(&a, &Pose::IDENTITY, &b, &pb, 0.04).is_none(),
            "{a:?} {b:?}"
        );
        let m = contact(&a, &Pose::IDENTITY, &b, &pb, 0.1).unwrap();
        assert!(
            m.points.iter().all(|p| (p.distance - gap).abs() < 1e-5),
            "{a:?} {b:?} {m:?}"
        );
        assert!((m.normal - Vec3::Z).length() < 1e-5);
    }
    let ground = Shape::plane(Vec3::Z, 0.0).unwrap();
    for b in [ball(0.5), c.clone(), cuboid(h)] {
        let lowest = match &b {
            Shape::Box { .. } => 0.5,
            Shape::Capsule(_) => 0.25,
            _ => 0.5,
        };
        let pb = Pose::from_translation(Vec3::Z * (lowest + gap));
        assert!(contact(&ground, &Pose::IDENTITY, &b, &pb, 0.0).is_none());
        let m = contact(&ground, &Pose::IDENTITY, &b, &pb, 0.1).unwrap();
        assert!(m.points.iter().all(|p| (p.distance - gap).abs() < 1e-5));
    }
}

/// Warm starting needs the same ids frame to frame: for a resting box and a box stack
/// jittered by 1e-4, every point that persists (within 1e-3 of a point of the unjittered
/// manifold) keeps its id, and the ids within a manifold are distinct. (Same-size
/// stacked boxes may gain clipped corner points from the jitter: those are new points
/// with new ids.)
#[test]
fn feature_ids_stable_under_small_motion() {
    let h = Vec3::splat(0.5);
    let distinct = |m: &Manifold| {
        let ids: std::collections::BTreeSet<_> = m.points.iter().map(|p| p.feature).collect();
        ids.len() == m.points.len()
    };
    let ground = Shape::plane(Vec3::Z, 0.0).unwrap();
    let at = |dx: f32, angle: f32, z: f32| {
        pose(
            Vec3::new(dx, 0.0, z),
            Quat::from_rotation_z(angle) * Quat::from_rotation_x(angle),
        )
    };
    let small = Vec3::splat(0.3);
    // The three scenes at jitter (dx, angle).
    let scenes = |dx: f32, angle: f32| {
        [
            (ground.clone(), cuboid(h), 0.49),
            (cuboid(h), cuboid(h), 0.99),
            (cuboid(h), cuboid(small), 0.79),
        ]
        .map(|(a, b, z)| contact(&a, &Pose::IDENTITY, &b, &at(dx, angle, z), 0.0).unwrap())
    };
    let base = scenes(0.0, 0.0);
    assert!(base.iter().all(|m| m.points.len() == 4 && distinct(m)));
    let mut rng = Rng::new(9);
    let mut persisted = 0;
    for _ in 0..200 {
        let (dx, angle) = (rng.range(-1e-4, 1e-4), rng.range(-1e-4, 1e-4));
        let now = scenes(dx, angle);
        for (m, b) in now.iter().zip(&base) {
            assert!(distinct(m), "{m:?}");
            for p in &m.points {
                if let Some(q) = b
                    .points
                    .iter()
                    .find(|q| (q.point - p.point).length() < 1e-3)
                {
                    assert_eq!(p.feature, q.feature, "{m:?} vs {b:?}");
                    persisted += 1;
                }
            }
        }
    }
    // The resting box and the small box on the big one keep all 4 points every frame.
    assert!(persisted >= 200 * 8, "{persisted}");
}

/// Either argument order: same points and distances, normal flipped, feature halves
/// swapped (shapes of the same kind: equal to rounding, as the pair is computed in the
/// other shape's frame); plane–plane never collides.
#[test]
fn argument_order_flips_normal_and_swaps_features() {
    let mut rng = Rng::new(77);
    for (ka, kb) in PAIRS {
        for _ in 0..500 {
            let (a, pa, b, pb) = random_pair(&mut rng, ka, kb);
            let ab = contact(&a, &pa, &b, &pb, 0.05);
            let ba = contact(&b, &pb, &a, &pa, 0.05);
            assert_eq!(ab.is_some(), ba.is_some());
            if let (Some(ab), Some(ba)) = (ab, ba) {
                if ka == kb {
                    // Same kinds compute in the other shape's frame: equal to rounding.
                    assert!((ab.normal + ba.normal).length() < 1e-4, "{ab:?} {ba:?}");
                    let (da, db) = (ab.deepest().unwrap(), ba.deepest().unwrap());
                    assert!((da - db).abs() < 1e-5, "{ab:?} {ba:?}");
                } else {
                    assert_eq!(ab.normal, -ba.normal);
                    assert_eq!(ab.points.len(), ba.points.len());
                    for (p, q) in ab.points.iter().zip(&ba.points) {
                        assert_eq!((p.point, p.distance), (q.point, q.distance));
                        assert_eq!(p.feature, feature::swapped(q.feature));
                    }
                }
                assert!(ab.points.iter().all(|p| p.distance <= 0.05));
                let r = reduce(&ab);
                assert!(r.points.len() <= 4 && r.deepest() == ab.deepest());
            }
        }
    }
    let ground = Shape::plane(Vec3::Z, 0.0).unwrap();
    assert!(contact(&ground, &Pose::IDENTITY, &ground, &Pose::IDENTITY, 1.0).is_none());
}

/// Hard cases, "Bad input", and the hard inputs every query must survive: coordinates of 1e5, sizes of 1e-4,
/// rotations of 1e-8: never NaN, never a panic.
#[test]
fn extreme_coordinates_and_sizes_never_nan() {
    let mut rng = Rng::new(1234);
    let shapes = [
        ball(1e-4),
        capsule(Vec3::ZERO, Vec3::new(1e-4, 0.0, 0.0), 1e-4),
        cuboid(Vec3::splat(1e-4)),
        cuboid(Vec3::new(1e3, 1e-4, 1.0)),
        capsule(Vec3::ZERO, Vec3::ZERO, 0.0),
        cuboid(Vec3::ZERO),
    ];
    for a in &shapes {
        for b in &shapes {
            for _ in 0..200 {
                let base = Vec3::splat(1e5);
                let pa = pose(base, Quat::from_axis_angle(rng.direction(), 1e-8));
                let pb = pose(
                    base + rng.direction() * rng.range(0.0, 2e-4),
                    rng.rotation(),
                );
                if let Some(m) = contact(a, &pa, b, &pb, 1e-3) {
                    unit_and_finite(&m);
                }
            }
        }
    }
    assert!(contact(
        &ball(1.0),
        &Pose::IDENTITY,
        &ball(1.0),
        &Pose::IDENTITY,
        f32::NAN
    )
    .is_some());
}

#[test]
fn plane_rejects_zero_and_nan_normals() {
    assert!(Shape::plane(Vec3::ZERO, 0.0).is_err());
    assert!(Shape::plane(Vec3::new(f32::NAN, 0.0, 1.0), 0.0).is_err());
    assert!(Shape::plane(Vec3::Z, f32::INFINITY).is_err());
    assert!(Shape::cuboid(Vec3::new(1.0, f32::NAN, 1.0)).is_err());
}

/// Two 10 cm cubes stacked with a 13° twist about the vertical and tilts of 1e-4 rad,
/// from frame 0 of the MuJoCo cross-check scene `boxes_piled` (bodies 0 and 25). The
/// edge pair (top edge of one, bottom edge of the other) lies in the touching faces and
/// separates a hair less than the faces; taking it gave one point where MuJoCo reports
/// the clipped face (8 points: the twisted square's corners and crossings).
#[test]
fn twisted_stacked_cubes_give_the_face_manifold_mujoco_boxes_piled() {
    let cube = cuboid(Vec3::splat(0.05));
    let q = |w: f32, x: f32, y: f32, z: f32| Quat::from_xyzw(x, y, z, w).normalize();
    let lower = pose(
        Vec3::new(0.002108, -0.007126, 0.050352),
        q(0.965144, -0.000222, -0.000146, 0.26172),
    );
    let upper = pose(
        Vec3::new(0.007461, -0.00983, 0.147581),
        q(0.94483, 5.8e-5, 8.7e-5, 0.327561),
    );
    let m = contact(&cube, &lower, &cube, &upper, 0.0).unwrap();
    unit_and_finite(&m);
    assert!(m.normal.z > 0.9999, "{m:?}");
    assert_eq!(m.points.len(), 8, "{m:?}");
    // Same depth as MuJoCo's deepest point (2.817e-3), to 1e-4 of the size.
    let deepest = m.deepest().unwrap();
    assert!((deepest + 2.8175e-3).abs() < 1e-5, "{deepest}");
}
