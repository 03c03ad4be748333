//! Welzl's ball is the minimum enclosing ball: checked against brute force over every
//! support set of 2 to 4 points, and on closed-form cases.

use glam::{DVec3, Vec3};
use impact_narrow::fit;
use impact_testkit::points;
use impact_testkit::Rng;

/// The minimum enclosing ball by brute force: the smallest of the balls determined by 2,
/// 3 or 4 of the points (circumscribed, smallest through them) that contains them all.
fn brute_force_radius(pts: &[Vec3]) -> f64 {
    let p: Vec<DVec3> = pts.iter().map(|v| v.as_dvec3()).collect();
    let holds = |c: DVec3, r: f64| p.iter().all(|q| q.distance(c) <= r * (1.0 + 1e-9));
    let mut best = f64::INFINITY;
    let mut consider = |c: DVec3, r: f64| {
        if r < best && holds(c, r) {
            best = r;
        }
    };
    let n = p.len();
    for i in 0..n {
        for j in i + 1..n {
            consider((p[i] + p[j]) * 0.5, p[i].distance(p[j]) * 0.5);
            for k in j + 1..n {
                let (u, v) = (p[j] - p[i], p[k] - p[i]);
                let w = u.cross(v);
                if w.length_squared() > 1e-18 {
                    let o = (v.cross(w) * u.length_squared() + w.cross(u) * v.length_squared())
                        / (2.0 * w.length_squared());
                    consider(p[i] + o, o.length());
                }
                for l in k + 1..n {
                    let x = p[l] - p[i];
                    let det = u.dot(v.cross(x));
                    if det.abs() > 1e-12 {
                        let o = (v.cross(x) * u.length_squared()
                            + x.cross(u) * v.length_squared()
                            + u.cross(v) * x.length_squared())
                            / (2.0 * det);
                        consider(p[i] + o, o.length());
                    }
                }
            }
        }
    }
    best
}

#[test]
fn welzl_matches_brute_force_on_small_sets() {
    let mut rng = Rng::new(21);
    for case in 0..300 {
        let n = 2 + rng.below(10);
        let pts: Vec<Vec3> = (0..n)
            .map(|_| match case % 3 {
                0 => rng.vec(-1.0, 1.0),
                1 => rng.direction(),
                _ => rng.vec(-1.0, 1.0) * Vec3::new(3.0, 1.0, 0.2),
            })
            .collect();
        let exact = brute_force_radius(&pts) as f32;
        let s = fit::sphere(&pts).unwrap();
        assert!(
            (s.radius - exact).abs() <= 1e-5 * exact,
            "case {case}: Welzl {} vs brute force {exact}",
            s.radius
        );
    }
}

#[test]
fn closed_form_balls() {
    let cube: Vec<Vec3> = points::cube_corners().iter().map(|&p| p * 2.0).collect();
    let s = fit::sphere(&cube).unwrap();
    assert!((s.center - Vec3::ONE).length() < 1e-6 && (s.radius - 3f32.sqrt()).abs() < 1e-6);
    let s = fit::sphere(&[Vec3::X, Vec3::X * 3.0]).unwrap();
    assert!((s.center - Vec3::X * 2.0).length() < 1e-6 && (s.radius - 1.0).abs() < 1e-6);
    // A regular tetrahedron: circumradius √(3/8) · edge.
    let tet = [
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(1.0, -1.0, -1.0),
        Vec3::new(-1.0, 1.0, -1.0),
        Vec3::new(-1.0, -1.0, 1.0),
    ];
    let s = fit::sphere(&tet).unwrap();
    assert!((s.radius - 3f32.sqrt()).abs() < 1e-6 && s.center.length() < 1e-6);
}

/// 2000 cospherical points plus duplicates of each: Welzl must neither loop forever nor
/// return a ball larger than the sphere they lie on.
#[test]
fn cospherical_and_duplicate_points_welzl() {
    let mut rng = Rng::new(5);
    let mut pts: Vec<Vec3> = (0..2000).map(|_| rng.direction() * 3.0 + Vec3::X).collect();
    pts.extend(pts.clone());
    let s = fit::sphere(&pts).unwrap();
    assert!(
        s.radius <= 3.0 * (1.0 + 1e-6) && s.radius >= 3.0 * 0.99,
        "{}",
        s.radius
    );
    assert!(pts.iter().all(|&p| s.contains(p)));
}

/// Sorted input is the classic bad order for move-to-front; 100,000 points along a
/// helix must still be fitted (loops, no deep recursion) and be deterministic.
#[test]
fn large_sorted_input_is_fitted_deterministically() {
    let pts: Vec<Vec3> = (0..100_000)
        .map(|i| {
            let t = i as f32 * 1e-3;
            Vec3::new(t.cos(), t.sin(), t * 0.01)
        })
        .collect();
    let a = fit::sphere(&pts).unwrap();
    let b = fit::sphere(&pts).unwrap();
    assert_eq!(a, b);
    assert!(pts.iter().all(|&p| a.contains(p)));
    let ritter = fit::sphere_ritter(&pts).unwrap();
    assert!(a.radius <= ritter.radius);
}
