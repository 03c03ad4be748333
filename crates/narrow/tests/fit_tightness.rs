//! Tightness ρ = v(hull) / v(bound) on the fixtures: the orderings theory fixes, and the
//! k-DOP volumes against an independent vertex enumeration.

use glam::{DVec3, Vec3};
use impact_narrow::{fit, Kdop};
use impact_testkit::points;
use impact_testkit::Rng;

struct Rho {
    ritter: f32,
    welzl: f32,
    aabb: f32,
    obb: f32,
    capsule: f32,
    k6: f32,
    k14: f32,
    k18: f32,
    k26: f32,
}

fn rho(points: &[Vec3]) -> Rho {
    let hull = fit::convex_hull(points).unwrap();
    let t = |v: f32| hull.tightness(v).unwrap();
    Rho {
        ritter: t(fit::sphere_ritter(points).unwrap().volume()),
        welzl: t(fit::sphere(points).unwrap().volume()),
        aabb: t(fit::aabb(points).unwrap().volume()),
        obb: t(fit::obb(points).unwrap().volume()),
        capsule: t(fit::capsule(points).unwrap().volume()),
        k6: t(fit::kdop::<6>(points).unwrap().volume()),
        k14: t(fit::kdop::<14>(points).unwrap().volume()),
        k18: t(fit::kdop::<18>(points).unwrap().volume()),
        k26: t(fit::kdop::<26>(points).unwrap().volume()),
    }
}

/// `a >= b` up to f32 rounding of the two volumes (each computed in f64, rounded once).
fn at_least(a: f32, b: f32) -> bool {
    a >= b * (1.0 - 1e-5)
}

/// Tight k-DOPs nest: the 26-DOP's slabs include the 14- and 18-DOP's, which include the
/// 6-DOP's, so the polytopes are subsets and ρ can only grow. Every bound contains the
/// hull, so ρ <= 1. Welzl's ball is the smallest ball, so at least as tight as Ritter's.
#[test]
fn tightness_orderings_hold_on_fixtures() {
    for (name, pts) in points::fixtures() {
        let r = rho(&pts);
        let all = [
            r.ritter, r.welzl, r.aabb, r.obb, r.capsule, r.k6, r.k14, r.k18, r.k26,
        ];
        for v in all {
            assert!(v > 0.0 && v <= 1.0 + 1e-5, "{name}: rho = {v}");
        }
        let pairs = [
            ("26-DOP", r.k26, "14-DOP", r.k14),
            ("26-DOP", r.k26, "18-DOP", r.k18),
            ("14-DOP", r.k14, "6-DOP", r.k6),
            ("18-DOP", r.k18, "6-DOP", r.k6),
            ("Welzl sphere", r.welzl, "Ritter sphere", r.ritter),
        ];
        for (tight, a, loose, b) in pairs {
            assert!(at_least(a, b), "{name}: rho {tight} {a} < {loose} {b}");
        }
        // A 6-DOP is an AABB.
        assert!(
            (r.k6 - r.aabb).abs() <= 1e-5 * r.aabb,
            "{name}: {} vs {}",
            r.k6,
            r.aabb
        );
    }
}

/// Every fixture is rotated off the world axes: there the OBB must beat the AABB clearly
/// (it can never be worse, as its search includes the world axes).
#[test]
fn obb_beats_aabb_on_rotated_fixtures() {
    for (name, pts) in points::fixtures() {
        let r = rho(&pts);
        assert!(
            r.obb >= 1.5 * r.aabb,
            "{name}: OBB rho {} vs AABB rho {}",
            r.obb,
            r.aabb
        );
    }
}

/// Exact optima that the fits must find: the plank is a box (OBB ρ = 1), the L-block's
/// best box is its 3 × 3 × 1 bounding box (ρ = 7/9), a capsule-shaped point set is fitted
/// by nearly that capsule.
#[test]
fn known_optimal_fits() {
    let fixtures = points::fixtures();
    let get = |n: &str| &fixtures.iter().find(|(f, _)| *f == n).unwrap().1;
    let r = rho(get("plank.xyz"));
    assert!(r.obb > 0.9999, "plank OBB rho {}", r.obb);
    let r = rho(get("l_block.xyz"));
    assert!(
        (r.obb - 7.0 / 9.0).abs() < 1e-4,
        "L-block OBB rho {}",
        r.obb
    );

    let mut rng = Rng::new(8);
    let q = rng.rotation();
    let pill: Vec<Vec3> = (0..3000)
        .map(|_| {
            let d = rng.direction();
            let shift = if d.z > 0.0 { 1.5 } else { -1.5 };
            q * (d + Vec3::Z * shift) + Vec3::new(3.0, -2.0, 1.0)
        })
        .collect();
    let c = fit::capsule(&pill).unwrap();
    let ideal = std::f32::consts::PI * (3.0 + 4.0 / 3.0);
    assert!(
        c.volume() <= ideal * 1.01,
        "capsule {} vs ideal {ideal}",
        c.volume()
    );
    assert!((c.radius - 1.0).abs() < 0.01, "radius {}", c.radius);
}

/// The k-DOP volume (from `Kdop::volume`, via its polytope) against an independent
/// computation: every vertex is the intersection of three slab planes that satisfies all
/// slabs; the convex hull of those vertices has the k-DOP's volume.
#[test]
fn kdop_volume_matches_plane_triple_vertices() {
    fn by_vertices<const K: usize>(k: &Kdop<K>) -> f32 {
        let mut planes = Vec::new();
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let n = Kdop::<K>::axis(i).as_dvec3();
            planes.push((n, k.min(i) as f64));
            planes.push((n, k.max(i) as f64));
        }
        let inside = |p: DVec3| {
            (0..Kdop::<K>::AXIS_COUNT).all(|i| {
                let d = Kdop::<K>::axis(i).as_dvec3().dot(p);
                let slack = 1e-9 * (1.0 + d.abs());
                d >= k.min(i) as f64 - slack && d <= k.max(i) as f64 + slack
            })
        };
        let mut vertices = Vec::new();
        for a in 0..planes.len() {
            for b in a + 1..planes.len() {
                for c in b + 1..planes.len() {
                    let m =
                        glam::DMat3::from_cols(planes[a].0, planes[b].0, planes[c].0).transpose();
                    if m.determinant().abs() < 1e-9 {
                        continue;
                    }
                    let p = m.inverse() * DVec3::new(planes[a].1, planes[b].1, planes[c].1);
                    if inside(p) {
                        vertices.push(p.as_vec3());
                    }
                }
            }
        }
        fit::convex_hull(&vertices).map_or(0.0, |h| h.volume())
    }
    for (name, pts) in points::fixtures() {
        let check = |ours: f32, independent: f32, k: usize| {
            assert!(
                (ours - independent).abs() <= 1e-4 * independent,
                "{name}: {k}-DOP volume {ours} vs vertex hull {independent}"
            );
        };
        let k = fit::kdop::<14>(&pts).unwrap();
        check(k.volume(), by_vertices(&k), 14);
        let k = fit::kdop::<18>(&pts).unwrap();
        check(k.volume(), by_vertices(&k), 18);
        let k = fit::kdop::<26>(&pts).unwrap();
        check(k.volume(), by_vertices(&k), 26);
    }
}
