//! Inputs the fuzzer (`scripts/fuzz.sh`) found, each reduced to the query that failed.
//! The raw inputs are replayed too, from `fixtures/fuzz/<target>/crash-*`.

use glam::{Quat, Vec3};
use impact_narrow::contact::{contact, Shape};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Capsule, Kdop14, Obb, Overlaps, Pose};
use std::sync::Arc;

/// Two capsules 10¹² m out whose segment distance rounds to either side of the radius
/// sum depending on the argument order: the verdict must not.
#[test]
fn capsule_overlap_is_symmetric_at_1e12_fuzz_volumes() {
    let a = Capsule::new(
        Vec3::new(551131550000.0, 907636050000.0, 907636050000.0),
        Vec3::new(7.652237e-39, 0.0, 549772100000.0),
        907636050000.0,
    )
    .unwrap();
    let b = Capsule::new(
        Vec3::new(907636050000.0, 1.1187478e-20, 907630600000.0),
        Vec3::new(-1.0025429, -1.0, 1.0000244),
        1.83671e-40,
    )
    .unwrap();
    assert_eq!(a.overlaps(&b), b.overlaps(&a));
}

/// The same for boxes: B in A's frame and A in B's round differently.
#[test]
fn obb_overlap_is_symmetric_near_touching() {
    let q = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(0.2);
    for k in 0..200 {
        let gap = 1.0 + (k as f32 - 100.0) * 1e-7;
        let a = Obb::new(Vec3::new(1e5, 0.0, 0.0), Vec3::splat(0.5), q).unwrap();
        let b = Obb::new(
            Vec3::new(1e5 + gap, 0.1, 0.0),
            Vec3::splat(0.5),
            q.inverse(),
        )
        .unwrap();
        assert_eq!(a.overlaps(&b), b.overlaps(&a), "gap {gap}");
    }
}

/// A k-DOP whose slabs are subnormal builds a polytope of one point with no faces; a
/// capsule through it found no separating axis and gave an infinite depth and a NaN
/// contact point.
#[test]
fn capsule_through_a_point_polytope_gives_a_finite_contact_fuzz_contact() {
    let mut slabs = [0.0f32; 14];
    slabs[7..].copy_from_slice(&[2.68e-43; 7]);
    let kdop = Kdop14::new(slabs).unwrap();
    let point = Shape::Convex(Arc::new(ConvexPolytope::from_kdop(&kdop)));
    let capsule = Shape::Capsule(Capsule::new(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, 0.1).unwrap());
    for (a, b) in [(&point, &capsule), (&capsule, &point)] {
        let m = contact(a, &Pose::IDENTITY, b, &Pose::IDENTITY, 0.01).expect("they touch");
        assert!(m.normal.is_finite(), "{m:?}");
        for p in &m.points {
            assert!(p.point.is_finite() && p.distance.is_finite(), "{m:?}");
            assert!(
                (p.distance + 0.1).abs() < 1e-6,
                "depth is the radius: {m:?}"
            );
        }
    }
}
