//! Exact k-DOP overlaps against independent references, and the k-DOP hard cases of
//! docs/hard-cases.md ("k-DOPs": degenerate slabs, empty k-DOPs,
//! brute-force projection, conservative re-bounding).
//!
//! The references share no code with the tests under test (which work on the slabs with
//! a dual active-set method): polytope pairs use SAT over both polytopes' face normals
//! and edge crosses with vertex projections in f64; spheres and capsules use the closest
//! features of the polytope built by feasible plane triples.

use glam::{DVec3, Quat, Vec3};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Aabb, Capsule, Kdop, Obb, Overlaps, Pose, Sphere};

use impact_testkit::kdop::{random_kdop, reference_polytope};
use impact_testkit::Rng;

fn size_of(p: &ConvexPolytope) -> f64 {
    let b = p.aabb();
    (b.max - b.min).as_dvec3().length()
}

/// Signed SAT separation of two polytopes: > 0 is a separating gap, < 0 is minus the
/// penetration depth (for polytopes the minimum overlap over face normals and edge
/// crosses is the depth). Vertex projections in f64: the brute-force projection check.
fn sat_separation(a: &ConvexPolytope, b: &ConvexPolytope) -> f64 {
    let mut axes: Vec<DVec3> = Vec::new();
    let push = |axes: &mut Vec<DVec3>, u: DVec3| {
        let l = u.length();
        if l > 1e-9 {
            let u = u / l;
            if !axes.iter().any(|w| w.dot(u).abs() > 1.0 - 1e-12) {
                axes.push(u);
            }
        }
    };
    for p in [a, b] {
        for &(n, _) in p.planes() {
            push(&mut axes, n.as_dvec3());
        }
    }
    let dirs = |p: &ConvexPolytope| -> Vec<DVec3> {
        let mut d: Vec<DVec3> = Vec::new();
        for &[i, j] in p.edges() {
            push(
                &mut d,
                (p.vertices()[j as usize] - p.vertices()[i as usize]).as_dvec3(),
            );
        }
        d
    };
    let (da, db) = (dirs(a), dirs(b));
    for u in &da {
        for w in &db {
            push(&mut axes, u.cross(*w));
        }
    }
    let range = |p: &ConvexPolytope, u: DVec3| {
        p.vertices()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                let d = v.as_dvec3().dot(u);
                (lo.min(d), hi.max(d))
            })
    };
    axes.iter()
        .map(|&u| {
            let (alo, ahi) = range(a, u);
            let (blo, bhi) = range(b, u);
            (blo - ahi).max(alo - bhi)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Counts (judged, mismatches) of `ours` against a signed reference margin, judging only
/// margins beyond 1e-5 of the pair's size.
#[derive(Default)]
struct Tally {
    judged: usize,
    near: usize,
}
impl Tally {
    fn judge(&mut self, ours: bool, margin: f64, size: f64, what: &str) {
        if margin.abs() <= 1e-5 * size {
            self.near += 1;
            return;
        }
        self.judged += 1;
        assert_eq!(
            ours,
            margin < 0.0,
            "{what}: margin {margin:e}, size {size:e}"
        );
    }
}

/// Places `other` (a closure building it at an offset) near-touching half the time by
/// bisecting *our* verdict, then jitters the offset by a relative 1e-4 … 1e-1.
fn place<T>(
    r: &mut Rng,
    near: bool,
    reach: f32,
    build: impl Fn(Vec3) -> T,
    ours: impl Fn(&T) -> bool,
) -> T {
    let u = r.direction();
    if !near {
        return build(u * reach * r.unit());
    }
    let (mut lo, mut hi) = (0.0f32, reach);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if ours(&build(u * m)) {
            lo = m;
        } else {
            hi = m;
        }
    }
    let jitter = r.range(-1.0, 1.0) * r.log_uniform(1e-4, 1e-1);
    build(u * lo * (1.0 + jitter))
}

fn kdop_pairs<const K1: usize, const K2: usize>(seed: u64, n: usize) -> (usize, usize) {
    let mut r = Rng::new(seed);
    let mut t = Tally::default();
    let mut slab_only_wrong = 0;
    for i in 0..n {
        let sa = r.log_uniform(1e-2, 1e2);
        let a = random_kdop::<K1>(&mut r, sa, Vec3::ZERO);
        let sb = r.log_uniform(1e-2, 1e2);
        let base = random_kdop::<K2>(&mut r, sb, Vec3::ZERO);
        let reach = 4.0 * (size_of(&a.polytope()) as f32 + sb * 2.0);
        let b = place(
            &mut r,
            i % 2 == 0,
            reach,
            |t| shift(&base, t),
            |b| a.overlaps(b),
        );
        let (pa, pb) = (reference_polytope(&a), reference_polytope(&b));
        let sep = sat_separation(&pa, &pb);
        let ours = a.overlaps(&b);
        assert_eq!(ours, b.overlaps(&a), "symmetry");
        t.judge(
            ours,
            sep,
            size_of(&pa) + size_of(&pb),
            &format!("kdop{K1}-kdop{K2} #{i}"),
        );
        if K1 == K2 && sep > 1e-5 * (size_of(&pa) + size_of(&pb)) {
            let mut same = Kdop::<K1>::new([0.0; K1]).unwrap();
            same.slabs.copy_from_slice(&b.slabs[..K1]);
            slab_only_wrong += a.intervals_overlap(&same) as usize;
        }
    }
    (t.judged, slab_only_wrong)
}

/// The slabs of `k` moved by `t` (exact for these tests' representable shifts up to
/// rounding, which only moves the pose).
fn shift<const K: usize>(k: &Kdop<K>, t: Vec3) -> Kdop<K> {
    let mut o = *k;
    for i in 0..K / 2 {
        let d = Kdop::<K>::axis(i).dot(t);
        o.slabs[2 * i] += d;
        o.slabs[2 * i + 1] += d;
    }
    o
}

/// Brute-force projection (SAT with vertex projections) on seeded random poses, half of
/// them near touching, for same and different K; also shows the same-axis slab test is
/// not exact (pairs it calls overlapping that an edge-cross axis separates).
#[test]
fn kdop_kdop_matches_brute_force_projection_hard_cases_kdops() {
    let mut judged = 0;
    let mut slab_wrong = 0;
    for (j, w) in [
        kdop_pairs::<6, 26>(1, 300),
        kdop_pairs::<14, 18>(2, 300),
        kdop_pairs::<18, 18>(3, 400),
        kdop_pairs::<26, 26>(4, 400),
        kdop_pairs::<14, 14>(5, 400),
        kdop_pairs::<26, 6>(6, 300),
    ] {
        judged += j;
        slab_wrong += w;
    }
    assert!(judged > 1800, "{judged}");
    assert!(
        slab_wrong > 0,
        "expected edge-cross separations the slab test misses"
    );
}

fn kdop_vs_others<const K: usize>(seed: u64, n: usize) -> usize {
    let mut r = Rng::new(seed);
    let mut t = Tally::default();
    for i in 0..n {
        let sa = r.log_uniform(1e-2, 1e2);
        let a = random_kdop::<K>(&mut r, sa, Vec3::ZERO);
        let pa = reference_polytope(&a);
        let sb = r.log_uniform(1e-2, 1e2);
        let h = Vec3::new(sb, sb * (0.1 + r.unit()), sb * (0.1 + r.unit()));
        let q = r.rotation();
        let reach = 4.0 * (size_of(&pa) as f32 + 2.0 * h.length());
        let obb = place(
            &mut r,
            i % 2 == 0,
            reach,
            |c| Obb::new(c, h, q).unwrap(),
            |o| a.overlaps(o),
        );
        let sep = sat_separation(&pa, &ConvexPolytope::from_obb(&obb));
        let size = size_of(&pa) + 2.0 * h.length() as f64;
        assert_eq!(a.overlaps(&obb), obb.overlaps(&a));
        t.judge(a.overlaps(&obb), sep, size, &format!("kdop{K}-obb #{i}"));
        let aabb = place(
            &mut r,
            i % 2 == 1,
            reach,
            |c| Aabb::from_center_half_extents(c, h).unwrap(),
            |b| a.overlaps(b),
        );
        let sep = sat_separation(&pa, &ConvexPolytope::from_aabb(&aabb));
        assert_eq!(a.overlaps(&aabb), aabb.overlaps(&a));
        t.judge(a.overlaps(&aabb), sep, size, &format!("kdop{K}-aabb #{i}"));
        let rad = r.log_uniform(1e-2, 1e2);
        let reach = 4.0 * (size_of(&pa) as f32 + 2.0 * rad);
        let ball = place(
            &mut r,
            i % 2 == 0,
            reach,
            |c| Sphere::new(c, rad).unwrap(),
            |s| a.overlaps(s),
        );
        let d = (pa.distance_squared_to_point(ball.center) as f64).sqrt();
        assert_eq!(a.overlaps(&ball), ball.overlaps(&a));
        t.judge(
            a.overlaps(&ball),
            d - rad as f64,
            size_of(&pa) + 2.0 * rad as f64,
            &format!("kdop{K}-sphere #{i}"),
        );
        let half = r.direction() * r.log_uniform(1e-2, 1e2);
        let cr = rad * (0.05 + 0.5 * r.unit());
        let cap = place(
            &mut r,
            i % 2 == 1,
            reach,
            |c| Capsule::new(c - half, c + half, cr).unwrap(),
            |c| a.overlaps(c),
        );
        let d = (pa.distance_squared_to_segment(cap.a, cap.b) as f64).sqrt();
        assert_eq!(a.overlaps(&cap), cap.overlaps(&a));
        let size = size_of(&pa) + 2.0 * (half.length() + cr) as f64;
        t.judge(
            a.overlaps(&cap),
            d - cr as f64,
            size,
            &format!("kdop{K}-capsule #{i}"),
        );
    }
    t.judged
}

/// OBBs and AABBs against brute-force projection; spheres and capsules against the
/// closest features of the brute-force polytope.
#[test]
fn kdop_vs_boxes_spheres_capsules_match_references() {
    let judged = kdop_vs_others::<6>(11, 150)
        + kdop_vs_others::<14>(12, 250)
        + kdop_vs_others::<18>(13, 250)
        + kdop_vs_others::<26>(14, 250);
    assert!(judged > 3400, "{judged}");
}

fn empty14() -> Kdop<14> {
    let mut slabs = [0.0f32; 14];
    for i in 0..3 {
        slabs[2 * i + 1] = 1.0;
    }
    for i in 3..7 {
        slabs[2 * i] = -3.0;
        slabs[2 * i + 1] = 3.0;
    }
    slabs[6] = 3.5; // x + y + z >= 3.5, but the box's corner only reaches 3
    slabs[7] = 4.0;
    Kdop::new(slabs).unwrap()
}

/// Hard cases, k-DOPs: an empty k-DOP overlaps nothing, not even a volume containing its
/// whole slab box, nor itself.
#[test]
fn empty_kdop_overlaps_nothing_hard_cases_kdops() {
    let e = empty14();
    assert!(e.is_empty());
    let big = 100.0;
    let sphere = Sphere::new(Vec3::splat(0.5), big).unwrap();
    let aabb = Aabb::new(Vec3::splat(-big), Vec3::splat(big)).unwrap();
    let obb = Obb::new(Vec3::ZERO, Vec3::splat(big), Quat::from_rotation_y(0.4)).unwrap();
    let capsule = Capsule::new(Vec3::splat(-big), Vec3::splat(big), big).unwrap();
    let k26 = Kdop::<26>::from_points([Vec3::splat(-big), Vec3::splat(big)]).unwrap();
    let k6 = Kdop::<6>::from_points([Vec3::splat(-big), Vec3::splat(big)]).unwrap();
    assert!(!e.overlaps(&sphere) && !sphere.overlaps(&e));
    assert!(!e.overlaps(&aabb) && !aabb.overlaps(&e));
    assert!(!e.overlaps(&obb) && !obb.overlaps(&e));
    assert!(!e.overlaps(&capsule) && !capsule.overlaps(&e));
    assert!(!e.overlaps(&k26) && !k26.overlaps(&e));
    assert!(!e.overlaps(&k6) && !k6.overlaps(&e));
    assert!(!e.overlaps(&e));
}

/// Hard cases, k-DOPs: the k-DOP of a single point overlaps itself and a k-DOP touching
/// it at that point; a hair's breadth away it does not.
#[test]
fn degenerate_point_kdop_overlaps_itself_and_touching_hard_cases_kdops() {
    fn check<const K: usize>(p: Vec3) {
        let k = Kdop::<K>::from_points([p]).unwrap();
        assert!(k.overlaps(&k), "K={K} itself");
        let touching = Kdop::<26>::from_points([p, p + Vec3::new(1.0, 0.5, 2.0)]).unwrap();
        assert!(
            k.overlaps(&touching) && touching.overlaps(&k),
            "K={K} touching"
        );
        let apart =
            Kdop::<26>::from_points([p + Vec3::new(1e-3, 0.0, 0.0), p + Vec3::new(1.0, 0.5, 2.0)])
                .unwrap();
        assert!(!k.overlaps(&apart), "K={K} apart");
        let n = Vec3::new(0.48, -0.6, 0.64);
        assert!(
            k.overlaps(&Sphere::new(p + n, 1.0).unwrap()),
            "K={K} sphere touching"
        );
        assert!(!k.overlaps(&Sphere::new(p + n, 0.999).unwrap()));
        let cap = Capsule::new(
            p + n * 2.0 + Vec3::new(0.8, 0.6, 0.0),
            p + n * 2.0 - Vec3::new(0.8, 0.6, 0.0),
            2.0,
        )
        .unwrap();
        assert!(k.overlaps(&cap), "K={K} capsule touching");
        let obb = Obb::new(p + Vec3::X, Vec3::new(1.0, 0.3, 0.3), Quat::IDENTITY).unwrap();
        assert!(k.overlaps(&obb), "K={K} obb touching");
        let aabb = Aabb::new(p - Vec3::ONE, p).unwrap();
        assert!(k.overlaps(&aabb), "K={K} aabb corner touching");
    }
    for p in [Vec3::new(0.1, 0.2, 0.3), Vec3::new(-7.25, 3.5, 1e-3)] {
        check::<6>(p);
        check::<14>(p);
        check::<18>(p);
        check::<26>(p);
    }
}

/// Hard cases, k-DOPs: the k-DOP of a segment overlaps itself, a k-DOP touching an end,
/// and a sphere touching its middle from the side.
#[test]
fn degenerate_segment_kdop_overlaps_itself_and_touching_hard_cases_kdops() {
    fn check<const K: usize>(a: Vec3, b: Vec3, side: Vec3) {
        let k = Kdop::<K>::from_points([a, b]).unwrap();
        assert!(k.overlaps(&k), "K={K}");
        let touching = Kdop::<K>::from_points([b, b + Vec3::new(1.0, 1.0, 1.0)]).unwrap();
        assert!(
            k.overlaps(&touching) && touching.overlaps(&k),
            "K={K} end touching"
        );
        let m = (a + b) * 0.5;
        assert!(
            k.overlaps(&Sphere::new(m + side, 1.0).unwrap()),
            "K={K} side touching"
        );
        assert!(
            !k.overlaps(&Sphere::new(m + side, 0.999).unwrap()),
            "K={K} side apart"
        );
    }
    // Segments whose k-DOP is exactly the segment (axis-aligned, or the diagonal for 26).
    check::<6>(
        Vec3::new(0.5, 0.25, 0.0),
        Vec3::new(2.5, 0.25, 0.0),
        Vec3::Y,
    );
    check::<14>(
        Vec3::new(0.5, 0.25, 0.0),
        Vec3::new(0.5, 0.25, 4.0),
        Vec3::new(0.6, -0.8, 0.0),
    );
    check::<18>(Vec3::ZERO, Vec3::new(0.0, 3.0, 0.0), Vec3::Z);
    check::<26>(Vec3::ZERO, Vec3::ONE, Vec3::new(1.0, -1.0, 0.0).normalize());
}

/// Hard cases, k-DOPs: the k-DOP of a planar quad overlaps itself, a box resting on it,
/// and a quad sharing an edge; a box lifted off it does not.
#[test]
fn degenerate_planar_quad_kdop_overlaps_itself_and_touching_hard_cases_kdops() {
    fn check<const K: usize>() {
        let z = 0.5;
        let quad = [
            Vec3::new(0.0, 0.0, z),
            Vec3::new(1.0, 0.0, z),
            Vec3::new(1.0, 1.0, z),
            Vec3::new(0.0, 1.0, z),
        ];
        let k = Kdop::<K>::from_points(quad).unwrap();
        assert!(k.overlaps(&k), "K={K}");
        let resting = Aabb::new(Vec3::new(0.25, 0.25, z), Vec3::new(0.75, 0.75, z + 1.0)).unwrap();
        assert!(
            k.overlaps(&resting) && resting.overlaps(&k),
            "K={K} resting"
        );
        let lifted = Aabb::new(
            Vec3::new(0.25, 0.25, z + 1e-4),
            Vec3::new(0.75, 0.75, z + 1.0),
        )
        .unwrap();
        assert!(!k.overlaps(&lifted), "K={K} lifted");
        let neighbour = Kdop::<K>::from_points(quad.map(|q| q + Vec3::X)).unwrap();
        assert!(k.overlaps(&neighbour), "K={K} shared edge");
        let tilted = Obb::new(
            Vec3::new(0.5, 0.5, z + 0.5),
            Vec3::new(0.5, 0.5, 0.5),
            Quat::from_rotation_z(0.7),
        )
        .unwrap();
        assert!(k.overlaps(&tilted), "K={K} obb resting");
        assert!(k.overlaps(&Sphere::new(Vec3::new(0.5, 0.5, z + 2.0), 2.0).unwrap()));
        assert!(!k.overlaps(&Sphere::new(Vec3::new(0.5, 0.5, z + 2.0), 1.999).unwrap()));
    }
    check::<6>();
    check::<14>();
    check::<18>();
    check::<26>();
}

/// Hard cases, k-DOPs: re-bounding after a rotation is conservative: it contains every
/// transformed vertex, and never misses a sphere that touches the moved exact shape.
#[test]
fn rebound_after_rotation_is_conservative_hard_cases_kdops() {
    fn check<const K: usize>(r: &mut Rng) {
        for _ in 0..60 {
            let s = r.log_uniform(1e-2, 1e2);
            let c = r.vec_in(1.0) * s;
            let k = random_kdop::<K>(r, s, c);
            let pose = Pose::new(r.vec_in(1.0) * 3.0 * s, r.rotation()).unwrap();
            let moved = k.rebound(&pose);
            let exact = k.polytope().transformed(&pose);
            for v in exact.vertices() {
                assert!(
                    moved.contains(*v),
                    "K={K}: vertex {v} outside the re-bound k-DOP"
                );
            }
            for _ in 0..30 {
                let c = exact.support(r.direction()) + r.vec_in(1.0) * s;
                let rad = s * r.unit();
                if exact.distance_squared_to_point(c) <= rad * rad {
                    assert!(
                        moved.overlaps(&Sphere::new(c, rad).unwrap()),
                        "K={K}: false negative"
                    );
                }
            }
            assert!(moved.volume() >= exact.volume() * (1.0 - 1e-5));
        }
    }
    let mut r = Rng::new(77);
    check::<6>(&mut r);
    check::<14>(&mut r);
    check::<18>(&mut r);
    check::<26>(&mut r);
    assert!(empty14()
        .rebound(&Pose::new(Vec3::X, Quat::from_rotation_x(1.0)).unwrap())
        .is_empty());
}

/// Coordinates of 1e5 and sizes of 1e-4 (hard cases, k-DOPs), with representable values:
/// touching stays touching, a gap of a few ulps stays a gap.
#[test]
fn kdops_at_coordinates_1e5_and_sizes_1e4() {
    let c = Vec3::splat(1e5);
    let a = Kdop::<26>::from_points([c, c + Vec3::new(2.0, 2.0, 2.0)]).unwrap(); // a rod on the diagonal
    let cube =
        |lo: Vec3| {
            Kdop::<26>::from_points((0..8).map(|i| {
                lo + Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32) * 2.0
            }))
            .unwrap()
        };
    assert!(
        a.overlaps(&cube(c + Vec3::splat(2.0))),
        "touching at the rod's end"
    );
    assert!(
        !a.overlaps(&cube(c + Vec3::new(2.0, 2.0, 2.0625))),
        "1/16 away (8 ulps)"
    );
    // Nearest the rod's end c + (2, 2, 2): distance √11 ≈ 3.3166; the f32 ulp here is
    // 1/128, so "apart" means a gap of ~8 ulps.
    assert!(a.overlaps(&Sphere::new(c + Vec3::new(1.0, 1.0, 5.0), 3.32).unwrap()));
    assert!(!a.overlaps(&Sphere::new(c + Vec3::new(1.0, 1.0, 5.0), 3.25).unwrap()));

    let s = 1e-4;
    let tiny = Kdop::<14>::from_points(
        (0..8).map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32) * s),
    )
    .unwrap();
    assert!(tiny.overlaps(&Sphere::new(Vec3::new(0.5, 0.5, 1.5) * s, 0.5 * s).unwrap()));
    assert!(!tiny.overlaps(&Sphere::new(Vec3::new(0.5, 0.5, 1.5) * s, 0.499 * s).unwrap()));
    let cap = Capsule::new(
        Vec3::new(-1.0, 0.5, 1.25) * s,
        Vec3::new(2.0, 0.5, 1.25) * s,
        0.2501 * s,
    )
    .unwrap();
    assert!(tiny.overlaps(&cap));
    let cap = Capsule::new(
        Vec3::new(-1.0, 0.5, 1.25) * s,
        Vec3::new(2.0, 0.5, 1.25) * s,
        0.2499 * s,
    )
    .unwrap();
    assert!(!tiny.overlaps(&cap));
}

/// Poses found where parry3d's GJK (ball against the ConvexPolyhedron of the same
/// vertices) reported the sphere separated by 0.2–3% of its radius. The sphere reaches a
/// point of the k-DOP: certified by that point satisfying every slab.
#[test]
fn sphere_reaching_a_kdop_face_parry_gjk_projection_regression() {
    let k = Kdop::<18>::new([
        -0.0061035845,
        0.0089928415,
        -0.0068124607,
        0.013677944,
        -0.00910058,
        0.0054381844,
        -0.012916045,
        0.013290556,
        -0.0042488524,
        0.005050796,
        -0.010641653,
        0.01911613,
        -0.014065333,
        0.007655639,
        -0.00994464,
        0.018093422,
        -0.010653516,
        0.010437782,
    ])
    .unwrap();
    let ball = Sphere::new(
        Vec3::new(-0.009984542, -0.0017880817, -0.008436255),
        0.0100903725,
    )
    .unwrap();
    // Projection onto the face (-1, 0, -1)/√2, which lies inside the k-DOP.
    let n = Vec3::new(-1.0, 0.0, -1.0).normalize();
    let h = n.dot(ball.center) - 0.0030043924;
    let q = ball.center - n * h;
    let slack = 1e-8;
    for i in 0..9 {
        let a = Kdop::<18>::axis(i);
        let d = a.dot(q);
        assert!(
            d >= k.min(i) - slack && d <= k.max(i) + slack,
            "certificate point outside slab {i}"
        );
    }
    assert!(h < ball.radius);
    assert!(k.overlaps(&ball) && ball.overlaps(&k));
}
