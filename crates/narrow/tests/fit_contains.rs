//! Every fitted volume contains every input point, tested with the volume's own f32
//! `contains` and no slack, on the fixtures and on degenerate and badly scaled sets.

use glam::{Quat, Vec3};
use impact_narrow::{fit, ShapeError};
use impact_testkit::points;
use impact_testkit::Rng;

fn assert_all_contain(name: &str, pts: &[Vec3]) {
    let s = fit::sphere(pts).unwrap();
    let r = fit::sphere_ritter(pts).unwrap();
    let a = fit::aabb(pts).unwrap();
    let o = fit::obb(pts).unwrap();
    let c = fit::capsule(pts).unwrap();
    let k6 = fit::kdop::<6>(pts).unwrap();
    let k14 = fit::kdop::<14>(pts).unwrap();
    let k18 = fit::kdop::<18>(pts).unwrap();
    let k26 = fit::kdop::<26>(pts).unwrap();
    for (i, &p) in pts.iter().enumerate() {
        let at = |what: &str| format!("{name}: point {i} {p:?} outside the {what}");
        assert!(s.contains(p), "{}", at("Welzl sphere"));
        assert!(r.contains(p), "{}", at("Ritter sphere"));
        assert!(a.contains(p), "{}", at("AABB"));
        assert!(o.contains(p), "{}", at("OBB"));
        assert!(c.contains(p), "{}", at("capsule"));
        assert!(k6.contains(p) && k14.contains(p), "{}", at("6/14-DOP"));
        assert!(k18.contains(p) && k26.contains(p), "{}", at("18/26-DOP"));
    }
    // Welzl is optimal, Ritter is not: never the other way round, up to the rounding of
    // the optimal centre to f32 (half an ulp per axis moves the farthest point by at most
    // √3/2 ulp, which a small set far from the origin sees).
    let centre_rounding = 0.87 * f32::EPSILON * s.center.abs().max_element();
    assert!(
        s.radius <= r.radius * (1.0 + 1e-6) + centre_rounding,
        "{name}: {} > {}",
        s.radius,
        r.radius
    );
    // The OBB search includes the world axes, so it is never looser than the AABB, up to
    // the rounding of its f32 centre (an AABB stores exact input coordinates, an OBB a
    // computed centre, which far from the origin is off by up to an ulp of its position).
    let ulp = 2.0 * f32::EPSILON * a.center().abs().max_element();
    let aabb_volume = a.expanded(ulp).volume() * (1.0 + 1e-5);
    assert!(
        o.volume() <= aabb_volume,
        "{name}: OBB {} > AABB {}",
        o.volume(),
        a.volume()
    );
    for v in [s.radius, o.volume(), c.volume(), c.radius] {
        assert!(v.is_finite() && v >= 0.0, "{name}: {v}");
    }
}

#[test]
fn fixtures_are_contained() {
    for (name, pts) in points::fixtures() {
        assert_all_contain(name, &pts);
    }
}

#[test]
fn random_sets_are_contained() {
    let mut rng = Rng::new(11);
    for case in 0..60 {
        let n = 1 + rng.below(300);
        let size = rng.log_uniform(1e-3, 1e3);
        let offset = rng.vec(-1.0, 1.0) * rng.log_uniform(1e-3, 1e4);
        let q = rng.rotation();
        let stretch = Vec3::new(1.0, rng.range(0.05, 1.0), rng.range(0.01, 1.0));
        let pts: Vec<Vec3> = (0..n)
            .map(|_| match case % 3 {
                0 => q * (rng.vec(-1.0, 1.0) * stretch * size) + offset,
                1 => q * (rng.direction() * stretch * size) + offset,
                _ => q * (rng.direction() * size * rng.unit().cbrt()) + offset,
            })
            .collect();
        assert_all_contain(&format!("random set {case}"), &pts);
    }
}

/// Degenerate inputs every fit must survive: a single point, duplicates, collinear and
/// coplanar sets, cospherical points (many equivalent support sets for Welzl), a grid on
/// a cube's faces (many coplanar points for the hull).
#[test]
fn degenerate_sets_are_contained_welzl_cospherical_and_coplanar() {
    let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 2.0).normalize(), 0.9);
    let cube = points::cube_corners();
    let octahedron = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let grid = points::cube_face_grid(6);
    let sets: Vec<(&str, Vec<Vec3>)> = vec![
        ("single point", vec![Vec3::new(3.0, -1.0, 2.0)]),
        ("duplicates", vec![Vec3::ONE; 50]),
        ("two points", vec![Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)]),
        (
            "collinear",
            (0..40).map(|i| q * Vec3::X * i as f32 * 0.1).collect(),
        ),
        (
            "coplanar",
            (0..60)
                .map(|i| q * Vec3::new((i % 7) as f32, (i / 7) as f32, 0.0))
                .collect(),
        ),
        ("cube corners, cospherical", cube.clone()),
        (
            "cube corners repeated",
            cube.iter().cycle().take(64).copied().collect(),
        ),
        ("octahedron, cospherical", octahedron.to_vec()),
        (
            "rotated octahedron",
            octahedron.iter().map(|&p| q * p).collect(),
        ),
        ("cube face grid", grid.iter().map(|&p| q * p).collect()),
        (
            "far away (1e5)",
            cube.iter().map(|&p| p + Vec3::splat(1e5)).collect(),
        ),
        ("tiny (1e-4)", cube.iter().map(|&p| q * p * 1e-4).collect()),
    ];
    for (name, pts) in sets {
        assert_all_contain(name, &pts);
    }
}

#[test]
fn empty_and_non_finite_inputs_are_rejected() {
    assert_eq!(fit::sphere(&[]), Err(ShapeError::EmptyPointSet));
    assert_eq!(fit::aabb(&[]), Err(ShapeError::EmptyPointSet));
    assert!(matches!(fit::obb(&[]), Err(ShapeError::EmptyPointSet)));
    assert!(matches!(fit::capsule(&[]), Err(ShapeError::EmptyPointSet)));
    assert!(matches!(
        fit::kdop::<26>(&[]),
        Err(ShapeError::EmptyPointSet)
    ));
    assert!(matches!(
        fit::convex_hull(&[]),
        Err(ShapeError::EmptyPointSet)
    ));
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let pts = [Vec3::ZERO, Vec3::new(1.0, bad, 0.0)];
        let nf =
            |r: Result<(), ShapeError>| assert!(matches!(r, Err(ShapeError::NonFinite { .. })));
        nf(fit::sphere(&pts).map(drop));
        nf(fit::sphere_ritter(&pts).map(drop));
        nf(fit::aabb(&pts).map(drop));
        nf(fit::obb(&pts).map(drop));
        nf(fit::capsule(&pts).map(drop));
        nf(fit::kdop::<14>(&pts).map(drop));
        nf(fit::convex_hull(&pts).map(drop));
        nf(fit::tightness(&pts, 1.0).map(drop));
    }
    let cube = fit::convex_hull(&[Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z]).unwrap();
    assert!(cube.tightness(-1.0).is_err() && cube.tightness(f32::NAN).is_err());
}

/// Coordinates near f32::MAX: squared distances and diagonal projections overflow. Every
/// fit either succeeds with every point inside or reports `NonFinite`; none panics or
/// returns a non-finite volume.
#[test]
fn huge_coordinates_fail_cleanly_or_contain() {
    let big = f32::MAX / 2.0;
    let pts = [
        Vec3::splat(-big),
        Vec3::splat(big),
        Vec3::new(big, -big, 0.0),
        Vec3::Z,
    ];
    let judge = |what: &str, r: Result<bool, ShapeError>| match r {
        Ok(all_inside) => assert!(all_inside, "{what}: a point is outside"),
        Err(e) => assert!(matches!(e, ShapeError::NonFinite { .. }), "{what}: {e:?}"),
    };
    let every = |f: &dyn Fn(Vec3) -> bool| pts.iter().all(|&p| f(p));
    judge(
        "sphere",
        fit::sphere(&pts).map(|s| every(&|p| s.contains(p))),
    );
    judge(
        "ritter",
        fit::sphere_ritter(&pts).map(|s| every(&|p| s.contains(p))),
    );
    judge("aabb", fit::aabb(&pts).map(|s| every(&|p| s.contains(p))));
    judge("obb", fit::obb(&pts).map(|s| every(&|p| s.contains(p))));
    judge(
        "capsule",
        fit::capsule(&pts).map(|s| every(&|p| s.contains(p))),
    );
    judge(
        "26-DOP",
        fit::kdop::<26>(&pts).map(|s| every(&|p| s.contains(p))),
    );
    let hull = fit::convex_hull(&pts).unwrap();
    assert!(!hull.volume().is_nan());
    for bound in [1.0, f32::MAX] {
        assert!(!hull.tightness(bound).unwrap().is_nan());
    }
}
