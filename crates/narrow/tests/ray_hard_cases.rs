//! Named hard cases for ray casts, each citing where it comes from.

use glam::{Quat, Vec3};
use impact_narrow::{Aabb, Capsule, Kdop14, Kdop26, Kdop6, Obb, Ray, RayCast, RayHit, Sphere};

/// The unit box `[-1, 1]³` as each of the three box-like volumes: every box case must give
/// the same answer for all of them.
fn unit_boxes() -> Vec<(&'static str, Box<dyn RayCast>)> {
    let aabb = Aabb::new(Vec3::splat(-1.0), Vec3::ONE).unwrap();
    vec![
        ("aabb", Box::new(aabb)),
        ("obb", Box::new(Obb::from_aabb(&aabb))),
        (
            "kdop6",
            Box::new(Kdop6::new([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0]).unwrap()),
        ),
    ]
}

/// Casts the segment `p1 → p2` (`max_t = 1`), as Box2D's `b2AABB_RayCast` does.
fn cast_segment(v: &dyn RayCast, p1: Vec3, p2: Vec3) -> Option<RayHit> {
    v.ray_cast(&Ray::new(p1, p2 - p1), 1.0)
}

fn assert_hit(hit: Option<RayHit>, t: f32, normal: Vec3, what: &str) {
    let hit = hit.unwrap_or_else(|| panic!("{what}: expected a hit"));
    assert!((hit.t - t).abs() <= 1e-6, "{what}: t = {} != {t}", hit.t);
    assert!(
        (hit.normal - normal).length() <= 1e-6,
        "{what}: normal {:?} != {normal:?}",
        hit.normal
    );
}

fn xy(x: f32, y: f32) -> Vec3 {
    Vec3::new(x, y, 0.0)
}

#[test]
fn side_hits_box2d_aabb_ray_cast_test_1_to_4() {
    for (name, b) in unit_boxes() {
        let cases = [
            (xy(-3.0, 0.0), xy(3.0, 0.0), Vec3::NEG_X),
            (xy(3.0, 0.0), xy(-3.0, 0.0), Vec3::X),
            (xy(0.0, -3.0), xy(0.0, 3.0), Vec3::NEG_Y),
            (xy(0.0, 3.0), xy(0.0, -3.0), Vec3::Y),
        ];
        for (p1, p2, n) in cases {
            assert_hit(cast_segment(&*b, p1, p2), 1.0 / 3.0, n, name);
        }
    }
}

#[test]
fn parallel_outside_misses_box2d_aabb_ray_cast_test_5_6_9() {
    for (name, b) in unit_boxes() {
        for (p1, p2) in [
            (xy(-3.0, 2.0), xy(3.0, 2.0)),
            (xy(2.0, -3.0), xy(2.0, 3.0)),
            (xy(-2.0, 1.5), xy(2.0, 1.5)),
        ] {
            assert!(cast_segment(&*b, p1, p2).is_none(), "{name}");
        }
    }
}

/// Box2D's boxes are hollow (no hit from inside); ours are solid: `t = 0`, zero normal.
#[test]
fn start_inside_is_t0_box2d_aabb_ray_cast_test_7() {
    for (name, b) in unit_boxes() {
        assert_hit(
            cast_segment(&*b, xy(0.0, 0.0), xy(2.0, 0.0)),
            0.0,
            Vec3::ZERO,
            name,
        );
    }
}

/// Through a corner both x and y slabs are entered at once: the fixed tie order picks x.
#[test]
fn through_corner_box2d_aabb_ray_cast_test_8() {
    for (name, b) in unit_boxes() {
        assert_hit(
            cast_segment(&*b, xy(-2.0, -2.0), xy(2.0, 2.0)),
            0.25,
            Vec3::NEG_X,
            name,
        );
        let corner = Vec3::splat(-2.0);
        assert_hit(cast_segment(&*b, corner, -corner), 0.25, Vec3::NEG_X, name);
    }
}

#[test]
fn parallel_on_boundary_hits_box2d_aabb_ray_cast_test_10() {
    for (name, b) in unit_boxes() {
        assert_hit(
            cast_segment(&*b, xy(-2.0, 1.0), xy(2.0, 1.0)),
            0.25,
            Vec3::NEG_X,
            name,
        );
    }
}

#[test]
fn short_ray_misses_box2d_aabb_ray_cast_test_11() {
    for (name, b) in unit_boxes() {
        assert!(
            cast_segment(&*b, xy(-3.0, 0.0), xy(-2.5, 0.0)).is_none(),
            "{name}"
        );
    }
}

/// A zero-length ray is a point query: inside hits at `t = 0`, outside misses.
#[test]
fn zero_length_ray_box2d_aabb_ray_cast_test_12() {
    for (name, b) in unit_boxes() {
        assert_hit(
            cast_segment(&*b, Vec3::ZERO, Vec3::ZERO),
            0.0,
            Vec3::ZERO,
            name,
        );
        assert_hit(
            cast_segment(&*b, Vec3::ONE, Vec3::ONE),
            0.0,
            Vec3::ZERO,
            name,
        );
        assert!(
            cast_segment(&*b, xy(2.0, 0.0), xy(2.0, 0.0)).is_none(),
            "{name}"
        );
    }
    let round: [Box<dyn RayCast>; 2] = [
        Box::new(Sphere::new(Vec3::ZERO, 1.0).unwrap()),
        Box::new(Capsule::new(Vec3::NEG_Y, Vec3::Y, 1.0).unwrap()),
    ];
    for v in round {
        assert_hit(
            cast_segment(&*v, Vec3::ZERO, Vec3::ZERO),
            0.0,
            Vec3::ZERO,
            "round",
        );
        assert!(cast_segment(&*v, xy(2.0, 0.0), xy(2.0, 0.0)).is_none());
    }
}

/// The segment ends exactly on the face: closed interval, so `t = max_t = 1` hits.
#[test]
fn exact_t_equals_max_t_box2d_aabb_ray_cast_test_13() {
    for (name, b) in unit_boxes() {
        assert_hit(
            cast_segment(&*b, xy(-2.0, 0.0), xy(-1.0, 0.0)),
            1.0,
            Vec3::NEG_X,
            name,
        );
        let short = b.ray_cast(&Ray::new(xy(-2.0, 0.0), Vec3::X), 0.999_999);
        assert!(short.is_none(), "{name}");
    }
    let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    assert_hit(
        cast_segment(&s, xy(-2.0, 0.0), xy(-1.0, 0.0)),
        1.0,
        Vec3::NEG_X,
        "sphere",
    );
}

#[test]
fn offset_box_box2d_aabb_ray_cast_test_14() {
    let b = Aabb::new(Vec3::new(2.0, 3.0, -1.0), Vec3::new(4.0, 5.0, 1.0)).unwrap();
    let hit = cast_segment(&b, xy(0.0, 4.0), xy(6.0, 4.0));
    assert_hit(hit, 1.0 / 3.0, Vec3::NEG_X, "offset");
    let p = xy(0.0, 4.0) + xy(6.0, 0.0) * hit.unwrap().t;
    assert!((p - xy(2.0, 4.0)).length() < 1e-6);
}

/// Direction component 0 with the origin exactly on that slab's plane: a naive
/// `(min - o) * (1 / d)` computes `0 · ∞ = NaN` (Williams, Barrus, Morley, Shirley 2005,
/// "An efficient and robust ray–box intersection algorithm"). Also with `-0.0`.
#[test]
fn zero_direction_component_origin_on_slab_plane_williams_2005() {
    for (name, b) in unit_boxes() {
        for zero in [0.0, -0.0] {
            // On the x = -1 plane, travelling along z.
            let r = Ray::new(Vec3::new(-1.0, 0.3, -2.0), Vec3::new(zero, 0.0, 1.0));
            assert_hit(b.ray_cast(&r, 10.0), 1.0, Vec3::NEG_Z, name);
            // On the y = 1 plane, travelling along x.
            let r = Ray::new(Vec3::new(-3.0, 1.0, 0.0), Vec3::new(1.0, zero, zero));
            assert_hit(b.ray_cast(&r, 10.0), 2.0, Vec3::NEG_X, name);
            // On an edge line (x = 1, y = 1), travelling along z.
            let r = Ray::new(Vec3::new(1.0, 1.0, 5.0), Vec3::new(zero, zero, -2.0));
            assert_hit(b.ray_cast(&r, 10.0), 2.0, Vec3::Z, name);
            // Just off the plane: miss.
            let r = Ray::new(Vec3::new(-1.000_001, 0.3, -2.0), Vec3::new(zero, 0.0, 1.0));
            assert!(b.ray_cast(&r, 10.0).is_none(), "{name}");
        }
    }
    // The diagonal slab of a 14-DOP: origin on the plane x + y + z = 3, direction
    // perpendicular to (1, 1, 1), so that slab's component is exactly 0.
    let k = Kdop14::from_points([Vec3::splat(-1.0), Vec3::ONE]).unwrap();
    let r = Ray::new(Vec3::new(2.0, 0.0, 1.0), Vec3::new(-1.0, 1.0, 0.0));
    let hit = k.ray_cast(&r, 10.0).unwrap();
    assert!((hit.t - 1.0).abs() < 1e-6 && (hit.normal - Vec3::X).length() < 1e-6);
    assert!(hit.t.is_finite() && hit.normal.is_finite());
}

/// An empty (inconsistent) k-DOP is never hit, not even from "inside" its face slabs.
#[test]
fn empty_kdop_is_never_hit_hard_cases_degenerate_slabs() {
    // The box allows x + y + z <= 3; the diagonal slab asks for >= 3.5.
    let slabs = [
        -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 3.5, 4.0, -3.0, 3.0, -3.0, 3.0, -3.0, 3.0,
    ];
    let k = Kdop14::new(slabs).unwrap();
    for dir in [Vec3::X, Vec3::ONE, Vec3::ZERO] {
        assert!(k.ray_cast(&Ray::new(Vec3::ZERO, dir), 10.0).is_none());
        assert!(k
            .ray_cast(&Ray::new(Vec3::splat(-5.0), dir), 10.0)
            .is_none());
    }
}

/// A flat k-DOP (all points on one plane) is hit on its plane with the plane's normal.
#[test]
fn flat_kdop_hit_hard_cases_degenerate_slabs() {
    let quad = [xy(-1.0, 0.0), xy(1.0, 0.0), xy(0.0, 1.0), xy(0.0, -1.0)];
    let k = Kdop26::from_points(quad).unwrap();
    let hit = k.ray_cast(&Ray::new(Vec3::new(0.2, 0.1, 4.0), Vec3::NEG_Z), 10.0);
    assert_hit(hit, 4.0, Vec3::Z, "flat 26-DOP");
    let miss = k.ray_cast(&Ray::new(Vec3::new(0.9, 0.9, 4.0), Vec3::NEG_Z), 10.0);
    assert!(
        miss.is_none(),
        "outside the diamond: cut by the (1, 1, 0) edge slab"
    );
}

/// Far from the origin f32 spacing is ~0.008: the hit must still be within a few ulps of
/// the coordinate magnitude (hard cases: rays at 1e5).
#[test]
fn rays_at_1e5_coordinates() {
    let c = Vec3::new(1e5, -1e5, 1e5);
    let q = Quat::from_rotation_y(0.3);
    let obb = Obb::new(c, Vec3::ONE, q).unwrap();
    let volumes: Vec<(&str, Box<dyn RayCast>, f32, Vec3)> = vec![
        (
            "sphere",
            Box::new(Sphere::new(c, 1.0).unwrap()),
            9.0,
            Vec3::NEG_X,
        ),
        (
            "aabb",
            Box::new(Aabb::from_center_half_extents(c, Vec3::ONE).unwrap()),
            9.0,
            Vec3::NEG_X,
        ),
        (
            "obb",
            Box::new(obb),
            10.0 - 1.0 / 0.3f32.cos(),
            -obb.axes.x_axis,
        ),
        (
            "capsule",
            Box::new(Capsule::new(c - Vec3::Y, c + Vec3::Y, 1.0).unwrap()),
            9.0,
            Vec3::NEG_X,
        ),
        (
            "kdop26",
            Box::new(
                Kdop26::from_points(
                    Aabb::from_center_half_extents(c, Vec3::ONE)
                        .unwrap()
                        .corners(),
                )
                .unwrap(),
            ),
            9.0,
            Vec3::NEG_X,
        ),
    ];
    for (name, v, t, normal) in volumes {
        let r = Ray::new(c - Vec3::new(10.0, 0.0, 0.0), Vec3::X);
        let hit = v.ray_cast(&r, 100.0).unwrap_or_else(|| panic!("{name}"));
        // 0.02: a few f32 ulps at 1e5 (0.0078 each).
        assert!((hit.t - t).abs() < 0.02, "{name}: t = {} != {t}", hit.t);
        assert!(
            (hit.normal - normal).length() < 1e-3,
            "{name}: {:?}",
            hit.normal
        );
        // Passing 2 units to the side misses.
        let r = Ray::new(c - Vec3::new(10.0, 0.0, 2.5), Vec3::X);
        assert!(v.ray_cast(&r, 100.0).is_none(), "{name}");
    }
}

/// Volumes of size 1e-4: nothing in the tests may be absolute.
#[test]
fn rays_at_1e_minus_4_sizes() {
    let s = 1e-4;
    let volumes: Vec<(&str, Box<dyn RayCast>)> = vec![
        ("sphere", Box::new(Sphere::new(Vec3::ZERO, s).unwrap())),
        (
            "aabb",
            Box::new(Aabb::from_center_half_extents(Vec3::ZERO, Vec3::splat(s)).unwrap()),
        ),
        (
            "obb",
            Box::new(Obb::new(Vec3::ZERO, Vec3::splat(s), Quat::from_rotation_y(0.3)).unwrap()),
        ),
        (
            "capsule",
            Box::new(Capsule::new(Vec3::NEG_Y * s, Vec3::Y * s, s).unwrap()),
        ),
        (
            "kdop14",
            Box::new(Kdop14::from_points([Vec3::splat(-s), Vec3::splat(s)]).unwrap()),
        ),
    ];
    for (name, v) in volumes {
        let r = Ray::new(Vec3::new(-10.0 * s, 0.0, 0.0), Vec3::X * s);
        let hit = v.ray_cast(&r, 100.0).unwrap_or_else(|| panic!("{name}"));
        let expect = if name == "obb" {
            10.0 - 1.0 / 0.3f32.cos()
        } else {
            9.0
        };
        assert!((hit.t - expect).abs() < 1e-4, "{name}: t = {}", hit.t);
        let r = Ray::new(Vec3::new(-10.0 * s, 0.0, 2.5 * s), Vec3::X * s);
        assert!(v.ray_cast(&r, 100.0).is_none(), "{name}");
    }
}

/// Grazing a sphere far from its centre, where `b² − ac` cancels catastrophically
/// (Haines et al., Ray Tracing Gems ch. 7): the tangent ray hits, a ray 1e-3 R further out
/// misses, and the hit point lies on the surface.
#[test]
fn grazing_far_sphere_precision_ray_tracing_gems_7() {
    let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    let origin = Vec3::new(-1e4, 0.999, 0.0);
    let hit = s.ray_cast(&Ray::new(origin, Vec3::X), 1e5).unwrap();
    let p = origin + Vec3::X * hit.t;
    assert!(
        (p.length() - 1.0).abs() < 1e-3,
        "hit point off the surface: {p:?}"
    );
    assert!(s
        .ray_cast(&Ray::new(Vec3::new(-1e4, 1.001, 0.0), Vec3::X), 1e5)
        .is_none());
}

/// The capsule's first hit may be its side, cap `a` or cap `b`; a ray along the axis
/// enters through a cap, and one parallel to the axis but outside the radius misses.
#[test]
fn capsule_axis_parallel_rays_cylinder_plus_caps() {
    let c = Capsule::new(Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
    assert_hit(
        c.ray_cast(&Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::NEG_Z), 20.0),
        7.0,
        Vec3::Z,
        "cap b",
    );
    assert_hit(
        c.ray_cast(&Ray::new(Vec3::new(0.0, 0.0, -10.0), Vec3::Z), 20.0),
        7.0,
        Vec3::NEG_Z,
        "cap a",
    );
    assert!(c
        .ray_cast(&Ray::new(Vec3::new(1.01, 0.0, 10.0), Vec3::NEG_Z), 20.0)
        .is_none());
    // Parallel to the axis on the side surface: touches the side at its start.
    let hit = c
        .ray_cast(&Ray::new(Vec3::new(1.0, 0.0, 10.0), Vec3::NEG_Z), 20.0)
        .unwrap();
    assert!((hit.t - 8.0).abs() < 1e-5 && (hit.normal - Vec3::X).length() < 1e-5);
    // Inside the infinite cylinder beyond an end, moving sideways out: misses.
    assert!(c
        .ray_cast(&Ray::new(Vec3::new(0.0, 0.0, 3.5), Vec3::X), 20.0)
        .is_none());
    // Zero-length core: a sphere.
    let ball = Capsule::new(Vec3::ONE, Vec3::ONE, 0.5).unwrap();
    assert_hit(
        ball.ray_cast(&Ray::new(Vec3::new(1.0, 1.0, -1.0), Vec3::Z), 5.0),
        1.5,
        Vec3::NEG_Z,
        "ball",
    );
}

/// Non-finite rays and bad `max_t` are refused, never answered with NaN.
#[test]
fn non_finite_ray_or_max_t_misses() {
    let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE).unwrap();
    let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    let bad = [
        (Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X), 1.0),
        (
            Ray::new(
                Vec3::new(-3.0, 0.0, 0.0),
                Vec3::new(f32::INFINITY, 0.0, 0.0),
            ),
            1.0,
        ),
        (Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X), f32::NAN),
        (Ray::new(Vec3::ZERO, Vec3::X), -1.0),
    ];
    for (r, max_t) in bad {
        assert!(b.ray_cast(&r, max_t).is_none());
        assert!(s.ray_cast(&r, max_t).is_none());
    }
    // max_t = ∞ is a ray.
    assert_hit(
        b.ray_cast(&Ray::new(xy(-3.0, 0.0), Vec3::X), f32::INFINITY),
        2.0,
        Vec3::NEG_X,
        "inf",
    );
}
