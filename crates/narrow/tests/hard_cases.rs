//! Named hard cases for segments, capsules, spheres and boxes, from
//! docs/hard-cases.md. Each test names the suite or text it comes from.

use glam::{Quat, Vec3};
use impact_narrow::distance::{
    closest_point_on_segment, closest_points_segments, segment_box_distance_squared,
};
use impact_narrow::{Aabb, Capsule, Obb, Overlaps, Pose, ShapeError, Sphere};

/// f64 reference for segment–segment distance: the distance from a point of segment 1 to
/// segment 2 is convex in the parameter, so a ternary search converges to the minimum.
fn segment_distance_f64(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> f64 {
    let v = |x: Vec3| [x.x as f64, x.y as f64, x.z as f64];
    let (p1, q1, p2, q2) = (v(p1), v(q1), v(p2), v(q2));
    let at = |a: [f64; 3], b: [f64; 3], s: f64| {
        [
            a[0] + (b[0] - a[0]) * s,
            a[1] + (b[1] - a[1]) * s,
            a[2] + (b[2] - a[2]) * s,
        ]
    };
    let dist_to_seg2 = |x: [f64; 3]| {
        let d = [q2[0] - p2[0], q2[1] - p2[1], q2[2] - p2[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let w = [x[0] - p2[0], x[1] - p2[1], x[2] - p2[2]];
        let t = if dd > 0.0 {
            ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = at(p2, q2, t);
        ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2)).sqrt()
    };
    let f = |s: f64| dist_to_seg2(at(p1, q1, s));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..300 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(m1) <= f(m2) {
            hi = m2
        } else {
            lo = m1
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

fn seg_dist(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> f32 {
    let (s, t, c1, c2) = closest_points_segments(p1, q1, p2, q2);
    assert!(
        (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t),
        "parameters out of range: {s} {t}"
    );
    assert!(c1.is_finite() && c2.is_finite());
    (c1 - c2).length()
}

// ---------------------------------------------------------------- segments and capsules

#[test]
fn both_segments_zero_length_fcl_capsule_capsule_both_zero_length() {
    let p = Vec3::new(3.0, 4.0, 0.0);
    assert_eq!(seg_dist(Vec3::ZERO, Vec3::ZERO, p, p), 5.0);
}

#[test]
fn one_segment_zero_length_fcl_capsule_capsule_one_zero_length() {
    // A point above the middle of a segment, then beyond its end.
    let p = Vec3::new(0.0, 2.0, 0.0);
    assert!((seg_dist(p, p, Vec3::new(-1.0, 0.0, 0.0), Vec3::X) - 2.0).abs() <= 1e-6);
    let q = Vec3::new(4.0, 0.0, 0.0);
    assert!((seg_dist(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, q, q) - 3.0).abs() <= 1e-6);
}

#[test]
fn parallel_segments_overlapping_witness_in_overlap_ericson_5_1_9() {
    // Two parallel segments 1 apart whose spans overlap on x ∈ [1, 3]: the distance is 1
    // and the witnesses must be a pair inside the overlap, facing each other.
    let (p1, q1) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0));
    let (p2, q2) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(5.0, 1.0, 0.0));
    let (_, _, c1, c2) = closest_points_segments(p1, q1, p2, q2);
    assert!(((c1 - c2).length() - 1.0).abs() <= 1e-6);
    assert!(
        c1.x >= 1.0 - 1e-6 && c1.x <= 3.0 + 1e-6,
        "witness {c1} outside the overlap"
    );
    assert!(
        (c1.x - c2.x).abs() <= 1e-6,
        "witnesses do not face each other: {c1} {c2}"
    );
    // Either argument order, and reversed directions, give the same distance.
    assert!((seg_dist(q2, p2, q1, p1) - 1.0).abs() <= 1e-6);
}

#[test]
fn parallel_colinear_segments_offset_shared_end_and_disjoint_fcl_parallel_segments() {
    let x = |v: f32| Vec3::new(v, 0.0, 0.0);
    // Co-linear overlapping, and sharing an end point: distance 0.
    assert!(seg_dist(Vec3::ZERO, x(2.0), x(1.0), x(3.0)) <= 1e-6);
    assert!(seg_dist(Vec3::ZERO, x(1.0), x(1.0), x(2.0)) <= 1e-6);
    // Co-linear disjoint: the gap between the near ends.
    assert!((seg_dist(Vec3::ZERO, x(1.0), x(1.5), x(2.5)) - 0.5).abs() <= 1e-6);
    // Parallel, offset sideways and along: the end-to-end diagonal.
    let d = seg_dist(
        Vec3::ZERO,
        x(1.0),
        Vec3::new(2.0, 1.0, 0.0),
        Vec3::new(3.0, 1.0, 0.0),
    );
    assert!((d - 2f32.sqrt()).abs() <= 1e-6);
}

#[test]
fn near_parallel_sweep_bounded_error_hard_cases_segments() {
    // Angle 10^-k for k = 1..12 between two segments of length 2, against an f64 reference:
    // the error stays within ε^(7/8)·L (docs/hard-cases.md; ~1.7e-6 for L = 2) and nothing is NaN.
    let bound = f32::EPSILON.powf(7.0 / 8.0) as f64 * 2.0;
    for k in 1..=12 {
        let angle = 10f32.powi(-k);
        for offset in [0.0f32, 0.01, 0.3] {
            for lift in [0.0f32, 0.01] {
                let (p1, q1) = (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
                let dir = Vec3::new(angle.cos(), angle.sin(), 0.0);
                let c = Vec3::new(offset, 0.0, lift);
                let (p2, q2) = (c - dir, c + dir);
                let ours = seg_dist(p1, q1, p2, q2) as f64;
                let reference = segment_distance_f64(p1, q1, p2, q2);
                assert!(
                    (ours - reference).abs() <= bound,
                    "angle 1e-{k}, offset {offset}, lift {lift}: ours {ours}, f64 {reference}"
                );
            }
        }
    }
}

#[test]
fn random_segments_match_f64_reference() {
    let mut seed = 99u64;
    let mut r = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    };
    for _ in 0..20_000 {
        let mut v = || Vec3::new(r(), r(), r());
        let p = [v(), v(), v(), v()];
        let ours = seg_dist(p[0], p[1], p[2], p[3]) as f64;
        let reference = segment_distance_f64(p[0], p[1], p[2], p[3]);
        assert!(
            (ours - reference).abs() <= 2e-6,
            "ours {ours} f64 {reference} for {p:?}"
        );
    }
}

#[test]
fn tiny_capsule_is_a_segment_not_a_point_relative_threshold() {
    // docs/hard-cases.md: parry's absolute threshold treats any f32 segment shorter than
    // ~0.35 mm as a point. Ours is relative: a 1e-4 long capsule of radius 1e-5 keeps its
    // length.
    let cap = Capsule::new(Vec3::ZERO, Vec3::new(1e-4, 0.0, 0.0), 1e-5).unwrap();
    let probe = Sphere::new(Vec3::new(1e-4, 1.5e-5, 0.0), 1e-6).unwrap();
    assert!(
        !cap.overlaps(&probe),
        "1.5e-5 from the far end: outside by 4e-6"
    );
    let probe = Sphere::new(Vec3::new(0.9e-4, 1.05e-5, 0.0), 1e-6).unwrap();
    assert!(
        cap.overlaps(&probe),
        "within the radius of the segment near its far end"
    );
    let q = closest_point_on_segment(Vec3::new(0.7e-4, 1.0, 0.0), cap.a, cap.b);
    assert!((q.x - 0.7e-4).abs() <= 1e-10);
}

#[test]
fn crossing_capsule_axes_overlap_fcl_436() {
    // Axes that cross (segment distance 0) overlap, whatever the radii.
    let a = Capsule::new(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, 0.0).unwrap();
    let b = Capsule::new(Vec3::new(0.0, -1.0, 0.0), Vec3::Y, 0.0).unwrap();
    assert!(a.overlaps(&b));
    let b = Capsule::new(Vec3::new(0.0, -1.0, 1e-3), Vec3::new(0.0, 1.0, 1e-3), 0.0).unwrap();
    assert!(!a.overlaps(&b));
}

#[test]
fn coaxial_capsule_inside_capsule_overlaps() {
    let outer = Capsule::new(Vec3::new(0.0, -2.0, 0.0), Vec3::new(0.0, 2.0, 0.0), 1.0).unwrap();
    let inner = Capsule::new(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.1).unwrap();
    assert!(outer.overlaps(&inner) && inner.overlaps(&outer));
}

// ---------------------------------------------------------------- spheres and boxes

#[test]
fn coincident_sphere_centres_overlap() {
    let a = Sphere::new(Vec3::splat(3.0), 0.5).unwrap();
    let b = Sphere::new(Vec3::splat(3.0), 0.0).unwrap();
    assert!(a.overlaps(&b) && b.overlaps(&a) && b.overlaps(&b));
}

#[test]
fn exactly_touching_spheres_overlap_closed_sets() {
    let a = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    assert!(a.overlaps(&Sphere::new(Vec3::new(3.0, 0.0, 0.0), 2.0).unwrap()));
    assert!(!a.overlaps(&Sphere::new(Vec3::new(3.0 + 1e-6, 0.0, 0.0), 2.0).unwrap()));
}

#[test]
fn sphere_centre_inside_box_on_face_corner_centre_fcl_test_sphere_box() {
    let h = Vec3::new(1.0, 2.0, 3.0);
    let mut seed = 5u32;
    let mut angle = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f32 / (1u32 << 24) as f32 * std::f32::consts::TAU
    };
    for _ in 0..200 {
        let q = Quat::from_euler(glam::EulerRot::XYZ, angle(), angle(), angle());
        let obb = Obb::new(Vec3::new(0.5, -0.25, 4.0), h, q).unwrap();
        for local in [
            Vec3::ZERO,
            Vec3::new(h.x, 0.0, 0.0),
            h,
            Vec3::new(0.3, -h.y, 0.2),
            -h,
        ] {
            let s = Sphere::new(obb.center + obb.axes * local, 1e-3).unwrap();
            assert!(
                s.overlaps(&obb) && obb.overlaps(&s),
                "sphere at local {local}"
            );
        }
    }
}

#[test]
fn scale_mismatch_long_box_tiny_sphere_and_big_sphere_small_box() {
    let long = Obb::new(
        Vec3::ZERO,
        Vec3::new(15.0, 1.0, 1.0),
        Quat::from_rotation_z(0.3),
    )
    .unwrap();
    let tip = long.center + long.axes * Vec3::new(15.0, 0.0, 0.0);
    let x = long.axes.x_axis;
    assert!(Sphere::new(tip + x * 0.009, 0.01).unwrap().overlaps(&long));
    assert!(!Sphere::new(tip + x * 0.011, 0.01).unwrap().overlaps(&long));
    let small = Obb::new(
        Vec3::ZERO,
        Vec3::new(0.1, 0.15, 0.2),
        Quat::from_rotation_y(1.0),
    )
    .unwrap();
    let top = small.center + small.axes * Vec3::new(0.0, 0.15, 0.0);
    let y = small.axes.y_axis;
    assert!(Sphere::new(top + y * 9.999, 10.0).unwrap().overlaps(&small));
    assert!(!Sphere::new(top + y * 10.001, 10.0)
        .unwrap()
        .overlaps(&small));
}

#[test]
fn thin_plank_point_5mm_off_short_end_box2d_shape_distance_short_edge() {
    // Box2D ShapeDistanceShortEdgeTest: GJK reports a false overlap below ~3.5 mm here.
    let h = Vec3::new(1.0, 0.0016, 0.5);
    let plank = Aabb::from_center_half_extents(Vec3::ZERO, h).unwrap();
    let point = Sphere::new(Vec3::new(1.005, 0.0, 0.0), 0.0).unwrap();
    assert!(!point.overlaps(&plank));
    assert!(Sphere::new(point.center, 0.005).unwrap().overlaps(&plank));
    let rotated = Obb::new(Vec3::ZERO, h, Quat::from_rotation_y(0.7)).unwrap();
    let end = rotated.axes * Vec3::new(1.005, 0.0, 0.0);
    assert!(!Sphere::new(end, 0.0).unwrap().overlaps(&rotated));
    let out = rotated.axes.x_axis;
    assert!(!Capsule::new(end, end + out, 0.004)
        .unwrap()
        .overlaps(&rotated));
    assert!(Capsule::new(end, end + out, 0.0051)
        .unwrap()
        .overlaps(&rotated));
}

#[test]
fn capsule_parallel_above_box_face_beyond_both_ends() {
    // The closest point is interior to the segment and over the face's interior: the
    // case an end-point-only method misses.
    let (p, q) = (Vec3::new(-5.0, 1.5, 0.2), Vec3::new(5.0, 1.5, 0.2));
    assert!((segment_box_distance_squared(p, q, Vec3::ONE) - 0.25).abs() <= 1e-6);
    let cube = Aabb::from_center_half_extents(Vec3::ZERO, Vec3::ONE).unwrap();
    assert!(Capsule::new(p, q, 0.5).unwrap().overlaps(&cube));
    assert!(!Capsule::new(p, q, 0.499).unwrap().overlaps(&cube));
}

// ---------------------------------------------------------------- oriented boxes

/// RAPID/Gottschalk, RTCD 4.4.1: near-parallel edges make the cross axes ~0. Relative
/// rotations {0, 1e-8, 1e-4} rad with gaps along a face axis: penetrations must overlap and
/// gaps beyond the 1e-6 guard band must separate, at sizes 1e-4 to 1e4.
#[test]
fn obb_near_parallel_edges_rapid_epsilon_guard() {
    for scale in [1e-4f32, 1e-2, 1.0, 1e2, 1e4] {
        for angle in [0.0f32, 1e-8, 1e-4] {
            for axis in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE.normalize()] {
                let h = Vec3::new(1.0, 0.5, 0.25) * scale;
                let a = Obb::new(Vec3::ZERO, h, Quat::IDENTITY).unwrap();
                // Worst-case growth of the rotated box along x: the tilt lifts a corner.
                let tilt = angle * (h.y + h.z) * 2.0;
                for (gap, expect) in [
                    (-1e-5f32, true),
                    (-1e-6, true),
                    (1e-4, false),
                    (1e-3, false),
                ] {
                    let offset = 2.0 * h.x + gap * scale + if expect { -tilt } else { tilt };
                    let q = Quat::from_axis_angle(axis, angle);
                    let b = Obb::new(Vec3::new(offset, 0.0, 0.0), h, q).unwrap();
                    let msg = format!("scale {scale} angle {angle} axis {axis} gap {gap}");
                    assert_eq!(a.overlaps(&b), expect, "{msg}");
                    assert_eq!(b.overlaps(&a), expect, "{msg}");
                }
            }
        }
    }
}

#[test]
fn kissing_tilted_boxes_sizes_0_01_to_1000_fcl_493() {
    // A box turned to stand on a corner against the +x face of an axis-aligned one. Gaps
    // of ±1e-15·max(1, L) are decided by rounding (either verdict, but no panic and the
    // same both ways); gaps of ±1e-3·L must be decided right.
    let q = Quat::from_rotation_z(std::f32::consts::FRAC_PI_4) * Quat::from_rotation_x(0.615_479_7);
    for size in [0.01f32, 0.1, 1.0, 10.0, 100.0, 1000.0] {
        let h = Vec3::splat(size);
        let a = Obb::new(Vec3::ZERO, h, Quat::IDENTITY).unwrap();
        let probe = Obb::new(Vec3::ZERO, h, q).unwrap();
        let reach = probe
            .corners()
            .iter()
            .map(|c| -c.x)
            .fold(f32::MIN, f32::max);
        let at = |gap: f32| Obb::new(Vec3::new(size + reach + gap, 0.0, 0.0), h, q).unwrap();
        for gap in [-1e-15f32, 1e-15] {
            let b = at(gap * size.max(1.0));
            assert_eq!(a.overlaps(&b), b.overlaps(&a));
        }
        assert!(a.overlaps(&at(-1e-3 * size)), "size {size}: penetrating");
        assert!(!a.overlaps(&at(1e-3 * size)), "size {size}: apart");
    }
}

#[test]
fn far_from_origin_1e5_keeps_verdicts() {
    let shift = Vec3::new(1e5, -1e5, 1e5);
    let a = Obb::new(shift, Vec3::new(1.0, 2.0, 0.5), Quat::from_rotation_x(0.4)).unwrap();
    let b = Obb::new(
        shift + a.axes.y_axis * 2.45,
        Vec3::splat(0.5),
        Quat::IDENTITY,
    )
    .unwrap();
    assert!(a.overlaps(&b));
    let b = Obb {
        center: shift + a.axes.y_axis * 3.5,
        ..b
    };
    assert!(!a.overlaps(&b));
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_input_is_a_typed_error_hard_cases_bad_input() {
    assert!(matches!(
        Sphere::new(Vec3::ZERO, -1.0),
        Err(ShapeError::Negative { .. })
    ));
    assert!(matches!(
        Sphere::new(Vec3::NAN, 1.0),
        Err(ShapeError::NonFinite { .. })
    ));
    assert!(matches!(
        Sphere::new(Vec3::ZERO, f32::INFINITY),
        Err(ShapeError::NonFinite { .. })
    ));
    assert!(matches!(
        Aabb::new(Vec3::ONE, Vec3::ZERO),
        Err(ShapeError::InvertedBounds { .. })
    ));
    let bad_h = Vec3::new(1.0, -0.1, 1.0);
    assert!(matches!(
        Obb::new(Vec3::ZERO, bad_h, Quat::IDENTITY),
        Err(ShapeError::Negative { .. })
    ));
    let zero_q = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        Obb::new(Vec3::ZERO, Vec3::ONE, zero_q),
        Err(ShapeError::BadRotation { .. })
    ));
    let long_q = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    assert!(matches!(
        Pose::new(Vec3::ZERO, long_q),
        Err(ShapeError::BadRotation { .. })
    ));
    let nan_t = Vec3::new(f32::NAN, 0.0, 0.0);
    assert!(matches!(
        Pose::new(nan_t, Quat::IDENTITY),
        Err(ShapeError::NonFinite { .. })
    ));
    assert!(matches!(
        Capsule::new(Vec3::ZERO, Vec3::INFINITY, 1.0),
        Err(ShapeError::NonFinite { .. })
    ));
    // A quaternion slightly off unit length (text with 4 digits) is renormalised.
    let p = Pose::new(Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.7072, 0.7072)).unwrap();
    assert!((p.rotation.length() - 1.0).abs() <= 1e-6);
    let e = Sphere::new(Vec3::ZERO, -2.0).unwrap_err();
    assert_eq!(e.to_string(), "sphere radius must not be negative (got -2)");
}

#[test]
fn zero_size_volumes_are_points_and_never_nan() {
    let point_box = Aabb::new(Vec3::ONE, Vec3::ONE).unwrap();
    let point_obb = Obb::new(Vec3::ONE, Vec3::ZERO, Quat::IDENTITY).unwrap();
    let point_cap = Capsule::new(Vec3::ONE, Vec3::ONE, 0.0).unwrap();
    let point_sph = Sphere::new(Vec3::ONE, 0.0).unwrap();
    assert!(point_box.overlaps(&point_obb) && point_obb.overlaps(&point_cap));
    assert!(point_cap.overlaps(&point_sph) && point_sph.overlaps(&point_box));
    assert!(point_cap.overlaps(&point_cap) && point_obb.overlaps(&point_obb));
    let other = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    assert!(!point_cap.overlaps(&other) && !point_obb.overlaps(&other));
}
