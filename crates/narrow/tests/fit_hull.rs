//! The convex hull against closed-form volumes, and its topology (closed, outward,
//! holding every point) on random and degenerate sets.

use glam::{Quat, Vec3};
use impact_narrow::fit::{self, ConvexHull};
use impact_testkit::points;
use impact_testkit::Rng;
use std::collections::BTreeMap;
use std::f32::consts::PI;

/// Closed 2-manifold (every directed edge's reverse is in exactly one other face), Euler
/// characteristic 2, and every input point on the inner side of every face plane.
fn assert_valid(name: &str, hull: &ConvexHull, points: &[Vec3]) {
    let v = hull.vertices();
    let mut edges = BTreeMap::new();
    for f in hull.faces() {
        for k in 0..3 {
            let e = (f[k], f[(k + 1) % 3]);
            assert!(
                edges.insert(e, ()).is_none(),
                "{name}: edge {e:?} used twice"
            );
        }
    }
    for &(a, b) in edges.keys() {
        assert!(
            edges.contains_key(&(b, a)),
            "{name}: edge {a}->{b} has no twin"
        );
    }
    let (nv, ne, nf) = (
        v.len() as i64,
        edges.len() as i64 / 2,
        hull.faces().len() as i64,
    );
    assert_eq!(nv - ne + nf, 2, "{name}: Euler characteristic");
    let scale = points
        .iter()
        .fold(0.0f32, |s, p| s.max(p.abs().max_element())) as f64;
    for f in hull.faces() {
        let [a, b, c] = f.map(|i| v[i as usize].as_dvec3());
        // Slivers (points collinear up to f32 rounding, e.g. along a sampled cube edge)
        // are exact on the hull's integer grid, but their f64 normals point anywhere.
        let (u, v) = (b - a, c - a);
        let w = u.cross(v);
        if w.length() < 1e-3 * u.length() * v.length() {
            continue;
        }
        let n = w.normalize();
        for p in points {
            let d = n.dot(p.as_dvec3() - a);
            assert!(
                d <= 1e-5 * scale,
                "{name}: point {p:?} is {d} outside a face"
            );
        }
    }
}

#[test]
fn cube_volume_is_one() {
    let hull = fit::convex_hull(&points::cube_corners()).unwrap();
    assert_eq!((hull.vertices().len(), hull.faces().len()), (8, 12));
    assert!((hull.volume() - 1.0).abs() < 1e-6);
    assert_valid("cube", &hull, &points::cube_corners());
}

#[test]
fn tetrahedron_volume_is_one_sixth() {
    let q = Quat::from_rotation_y(0.4);
    let pts: Vec<Vec3> = [Vec3::ZERO, Vec3::X * 2.0, Vec3::Y * 3.0, Vec3::Z]
        .iter()
        .map(|&p| q * p + Vec3::splat(7.0))
        .collect();
    let hull = fit::convex_hull(&pts).unwrap();
    assert!((hull.volume() - 1.0).abs() < 1e-5, "{}", hull.volume()); // 2·3·1/6
    assert_valid("tetrahedron", &hull, &pts);
}

/// Many coplanar points (a 9×9 grid on each face of a rotated cube): the hard input for
/// hulls, since each face is one plane sampled 81 times.
#[test]
fn coplanar_face_grid_keeps_cube_volume() {
    let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 2.0).normalize(), 0.9);
    let pts: Vec<Vec3> = points::cube_face_grid(8)
        .iter()
        .map(|&p| q * (p * 3.0) - Vec3::X)
        .collect();
    let hull = fit::convex_hull(&pts).unwrap();
    assert_valid("face grid", &hull, &pts);
    assert!(
        (hull.volume() - 27.0).abs() < 27.0 * 1e-5,
        "{}",
        hull.volume()
    );
}

/// Points on a sphere: the hull volume approaches 4/3 π r³ from below as the sampling
/// gets denser.
#[test]
fn sampled_sphere_approaches_ball_volume() {
    let mut rng = Rng::new(3);
    let ball = 4.0 / 3.0 * PI * 8.0;
    let mut last_error = f32::INFINITY;
    for n in [50, 400, 3200] {
        let pts: Vec<Vec3> = (0..n).map(|_| rng.direction() * 2.0).collect();
        let hull = fit::convex_hull(&pts).unwrap();
        assert_valid("sphere", &hull, &pts);
        let error = (ball - hull.volume()) / ball;
        assert!(
            error > 0.0 && error < last_error,
            "n = {n}: relative deficit {error}"
        );
        last_error = error;
    }
    assert!(last_error < 0.01, "{last_error}");
}

#[test]
fn random_hulls_are_closed_convex_and_order_independent() {
    let mut rng = Rng::new(99);
    for case in 0..40 {
        let n = 4 + rng.below(500);
        let offset = rng.vec(-1.0, 1.0) * rng.log_uniform(1e-2, 1e4);
        let size = rng.log_uniform(1e-3, 1e2);
        let mut pts: Vec<Vec3> = (0..n)
            .map(|_| match case % 2 {
                0 => rng.vec(-1.0, 1.0) * size + offset,
                _ => rng.direction() * size + offset,
            })
            .collect();
        let hull = fit::convex_hull(&pts).unwrap();
        assert_valid(&format!("random {case}"), &hull, &pts);
        pts.reverse();
        let again = fit::convex_hull(&pts).unwrap();
        let (v1, v2) = (hull.volume(), again.volume());
        assert!((v1 - v2).abs() <= 1e-4 * v1, "case {case}: {v1} vs {v2}");
    }
}

#[test]
fn flat_sets_have_zero_volume() {
    let plane: Vec<Vec3> = (0..30)
        .map(|i| Vec3::new((i % 5) as f32, 2.0, (i / 5) as f32))
        .collect();
    let line: Vec<Vec3> = (0..10).map(|i| Vec3::ONE * i as f32).collect();
    for pts in [plane, line, vec![Vec3::ONE], vec![Vec3::ONE; 5]] {
        let hull = fit::convex_hull(&pts).unwrap();
        assert!(hull.is_flat() && hull.volume() == 0.0);
        assert_eq!(hull.tightness(0.0).unwrap(), 1.0);
        assert_eq!(hull.tightness(1.0).unwrap(), 0.0);
    }
    // Rotated in f32 the plane's points are no longer exactly coplanar: a sliver of
    // rounding thickness, not a flat set, but of negligible volume.
    let q = Quat::from_rotation_x(0.7);
    let tilted: Vec<Vec3> = (0..30)
        .map(|i| q * Vec3::new((i % 5) as f32, (i / 5) as f32, 2.0))
        .collect();
    let hull = fit::convex_hull(&tilted).unwrap();
    assert!(hull.volume() < 1e-5, "{}", hull.volume());
}

/// The sampled ellipsoid fixture's hull is just inside the ellipsoid it samples.
#[test]
fn ellipsoid_fixture_hull_is_near_closed_form() {
    let (_, pts) = points::fixtures()
        .into_iter()
        .find(|(n, _)| *n == "ellipsoid.xyz")
        .unwrap();
    let hull = fit::convex_hull(&pts).unwrap();
    assert_valid("ellipsoid", &hull, &pts);
    let exact = 4.0 / 3.0 * PI * 3.0 * 1.0 * 0.6;
    let ratio = hull.volume() / exact;
    assert!(ratio > 0.98 && ratio < 1.0, "{ratio}");
}
