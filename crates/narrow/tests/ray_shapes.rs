//! Rays against placed contact shapes: the polytope of a k-DOP against the k-DOP's own
//! slab test, placed boxes against the oriented box, and the half-space's hard cases.

use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::ray::ray_cast_half_space;
use impact_narrow::{Kdop14, Kdop26, Obb, Pose, Ray, RayCast};
use impact_testkit::kdop::random_kdop;
use impact_testkit::Rng;
use std::sync::Arc;

/// A ray from a random point near `reach` towards a random point near the origin, so
/// most rays hit and many start inside.
fn aimed_ray(rng: &mut Rng, reach: f32) -> Ray {
    let origin = rng.vec_in(reach);
    let target = rng.vec_in(0.5 * reach);
    Ray::new(origin, target - origin)
}

fn check_polytope_matches_kdop<const K: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let (mut hits, mut inside) = (0, 0);
    for _ in 0..300 {
        let k = random_kdop::<K>(&mut rng, 1.0, Vec3::ZERO);
        let poly = ConvexPolytope::from_kdop(&k);
        for _ in 0..10 {
            let ray = aimed_ray(&mut rng, 3.0);
            let want = k.ray_cast(&ray, 1.0);
            let got = poly.ray_cast(&ray, 1.0);
            // The polytope's planes are the k-DOP's slabs normalised, and touching planes
            // (through a vertex or edge) may be added: the entry agrees up to rounding;
            // a grazing ray may hit one and miss the other.
            match (want, got) {
                (Some(w), Some(g)) => {
                    hits += 1;
                    inside += (w.t == 0.0) as u32;
                    assert!((w.t - g.t).abs() <= 1e-5, "{ray:?}: {w:?} vs {g:?}");
                    if w.t > 1e-3 {
                        assert!(w.normal.dot(g.normal) > 0.999, "{ray:?}: {w:?} vs {g:?}");
                    }
                }
                (None, None) => {}
                (w, g) => {
                    let t = w.or(g).unwrap().t;
                    let p = ray.at(t);
                    let gap = poly
                        .planes()
                        .iter()
                        .map(|&(n, d)| n.dot(p) - d)
                        .fold(f32::NEG_INFINITY, f32::max);
                    assert!(gap.abs() < 1e-4, "{ray:?}: {w:?} vs {g:?}, gap {gap}");
                }
            }
        }
    }
    assert!(hits > 400 && inside > 5, "{hits} hits, {inside} inside");
}

#[test]
fn polytope_ray_matches_kdop14_slab_test() {
    check_polytope_matches_kdop::<14>(1);
}

#[test]
fn polytope_ray_matches_kdop26_slab_test() {
    check_polytope_matches_kdop::<26>(2);
}

#[test]
fn placed_box_matches_oriented_box() {
    let mut rng = Rng::new(3);
    let mut hits = 0;
    for _ in 0..2000 {
        let h = rng.vec(0.1, 1.5);
        let pose = rng.pose(2.0);
        let shape = Shape::cuboid(h).unwrap();
        let obb = Obb::new(pose.translation, h, pose.rotation).unwrap();
        let ray = aimed_ray(&mut rng, 4.0);
        let (want, got) = (obb.ray_cast(&ray, 1.0), shape.ray_cast(&pose, &ray, 1.0));
        match (want, got) {
            (Some(w), Some(g)) => {
                hits += 1;
                assert!((w.t - g.t).abs() < 1e-5, "{w:?} vs {g:?}");
                assert!((w.normal - g.normal).length() < 1e-4, "{w:?} vs {g:?}");
            }
            (None, None) => {}
            (w, g) => panic!("{ray:?}: {w:?} vs {g:?}"),
        }
    }
    assert!(hits > 300, "{hits}");
}

#[test]
fn placed_kdop_polytope_turns_with_its_pose() {
    // The unit cube as a k-DOP polytope, turned 90° about z and moved to x = 5: a ray
    // down the x axis enters its -x face at x = 4 with the world normal -x.
    let k = Kdop14::new([
        -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -3.0, 3.0, -3.0, 3.0, -3.0, 3.0, -3.0, 3.0,
    ])
    .unwrap();
    let shape = Shape::Convex(Arc::new(ConvexPolytope::from_kdop(&k)));
    let pose = Pose::new(
        Vec3::new(5.0, 0.0, 0.0),
        Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
    )
    .unwrap();
    let hit = shape
        .ray_cast(&pose, &Ray::new(Vec3::ZERO, Vec3::X), 10.0)
        .unwrap();
    assert!((hit.t - 4.0).abs() < 1e-5, "{hit:?}");
    assert!((hit.normal + Vec3::X).length() < 1e-5, "{hit:?}");
}

#[test]
fn kdop26_corner_cut_is_hit_on_its_diagonal_face() {
    let mut slabs = [0.0f32; 26];
    for i in 0..13 {
        let reach = if i < 3 { 1.0 } else { 3.0 };
        slabs[2 * i] = -reach;
        slabs[2 * i + 1] = reach;
    }
    // x + y + z <= 2 cuts the (+,+,+) corner.
    slabs[7] = 2.0;
    let k = Kdop26::new(slabs).unwrap();
    let shape = Shape::Convex(Arc::new(ConvexPolytope::from_kdop(&k)));
    let ray = Ray::new(Vec3::splat(3.0), -Vec3::ONE);
    let hit = shape.ray_cast(&Pose::IDENTITY, &ray, 10.0).unwrap();
    assert!((hit.t - 7.0 / 3.0).abs() < 1e-5, "{hit:?}");
    assert!(
        (hit.normal - Vec3::ONE.normalize()).length() < 1e-5,
        "{hit:?}"
    );
}

#[test]
fn half_space_parallel_above_misses_on_surface_hits_at_zero() {
    let n = Vec3::new(0.0, 0.6, 0.8);
    let above = Ray::new(n * 2.0, Vec3::X);
    assert!(ray_cast_half_space(n, 0.0, &above, f32::INFINITY).is_none());
    let on = Ray::new(Vec3::X, Vec3::X);
    let hit = ray_cast_half_space(n, 0.0, &on, 1.0).unwrap();
    assert_eq!((hit.t, hit.normal), (0.0, Vec3::ZERO));
    let inside = Ray::new(-n, n);
    assert_eq!(ray_cast_half_space(n, 0.0, &inside, 0.5).unwrap().t, 0.0);
    let down = Ray::new(n * 2.0, -n * 4.0);
    let hit = ray_cast_half_space(n, 0.0, &down, 1.0).unwrap();
    assert_eq!((hit.t, hit.normal), (0.5, n));
    // Moving up from above: never enters.
    assert!(ray_cast_half_space(n, 0.0, &Ray::new(n, n), 100.0).is_none());
}

#[test]
fn plane_shape_ignores_its_pose() {
    let ground = Shape::plane(Vec3::Y, 1.0).unwrap();
    let far = Pose::from_translation(Vec3::new(0.0, 50.0, 0.0));
    let ray = Ray::new(Vec3::new(0.0, 3.0, 0.0), -Vec3::Y);
    let hit = ground.ray_cast(&far, &ray, 10.0).unwrap();
    assert_eq!((hit.t, hit.normal), (2.0, Vec3::Y));
}
