//! The k-DOP polytope: closed-form volumes and vertices, degenerate slabs, and agreement
//! between the two independent constructions (clipping a box vs feasible plane triples).
//! Hard cases from docs/hard-cases.md, section "k-DOPs".

use glam::{Quat, Vec3};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Aabb, Kdop, Pose};

use impact_testkit::kdop::{kdop_planes, random_kdop};
use impact_testkit::Rng;

/// Slabs from per-axis bounds `[lo, hi]` of `axis · x` for every axis of K.
fn kdop_with<const K: usize>(bound: impl Fn(Vec3) -> (f32, f32)) -> Kdop<K> {
    let mut slabs = [0.0; K];
    for i in 0..K / 2 {
        let (lo, hi) = bound(Kdop::<K>::axis(i));
        slabs[2 * i] = lo;
        slabs[2 * i + 1] = hi;
    }
    Kdop::new(slabs).unwrap()
}

/// Face slabs `[-1, 1]` around `c`, all other axes `|axis · (x - c)| <= other(axis)`.
fn cube_cut<const K: usize>(c: Vec3, scale: f32, other: f32) -> Kdop<K> {
    kdop_with(|a| {
        let m = a.dot(c);
        let r = if a.abs().max_element() == a.abs().element_sum() {
            scale
        } else {
            other * scale
        };
        (m - r, m + r)
    })
}

fn has_vertex(p: &ConvexPolytope, v: Vec3, tol: f32) -> bool {
    p.vertices().iter().any(|w| (*w - v).length() <= tol)
}

#[test]
fn cube_6dop_counts_and_volume() {
    let k = Kdop::<6>::from_points([Vec3::new(-1.0, -2.0, 0.5), Vec3::new(2.0, 1.0, 1.5)]).unwrap();
    let p = k.polytope();
    assert_eq!(
        (p.vertices().len(), p.faces().count(), p.edges().len()),
        (8, 6, 12)
    );
    assert!((k.volume() - 9.0).abs() < 1e-5);
}

/// Cube `[-1, 1]³` cut by `|±x ± y ± z| <= 2`: the cuts meet at the edge midpoints, a
/// cuboctahedron (12 vertices, 14 faces, 24 edges, volume 8 - 8/6 = 20/3).
#[test]
fn kdop14_cube_cut_to_cuboctahedron_closed_form() {
    let k = cube_cut::<14>(Vec3::ZERO, 1.0, 2.0);
    let p = k.polytope();
    assert_eq!(
        (p.vertices().len(), p.faces().count(), p.edges().len()),
        (12, 14, 24)
    );
    assert!((p.volume() - 20.0 / 3.0).abs() < 1e-5, "{}", p.volume());
    for v in p.vertices() {
        // Edge midpoints: one coordinate 0, two of magnitude 1.
        let a = v.abs();
        assert!(
            (a.element_sum() - 2.0).abs() < 1e-6 && a.min_element() < 1e-6,
            "{v}"
        );
    }
}

/// Corner cuts `|±x ± y ± z| <= 2.5` take a tetrahedron of legs 1/2 off each corner:
/// a truncated cube, 24 vertices, 14 faces (6 octagons, 8 triangles), 36 edges,
/// volume 8 - 8 · (1/2)³/6 = 8 - 1/6.
#[test]
fn kdop14_truncated_cube_closed_form() {
    let p = cube_cut::<14>(Vec3::ZERO, 1.0, 2.5).polytope();
    assert_eq!(
        (p.vertices().len(), p.faces().count(), p.edges().len()),
        (24, 14, 36)
    );
    assert!((p.volume() - (8.0 - 1.0 / 6.0)).abs() < 1e-5);
    let octagons = p.faces().filter(|f| f.vertices.len() == 8).count();
    let triangles = p.faces().filter(|f| f.vertices.len() == 3).count();
    assert_eq!((octagons, triangles), (6, 8));
    assert!(has_vertex(&p, Vec3::new(1.0, 1.0, 0.5), 1e-6));
}

/// Edge cuts `|x ± y| <= 1.5` (and the other two pairs) on the cube `[-1, 1]³` each take
/// a prism of legs 1/2 and length 2 (volume 1/4) off an edge; near a corner, with
/// `u, v, w` the distances to its faces, two cuts overlap in `{u+v, u+w < 1/2}` (volume
/// 1/24) and all three in `{u+v, u+w, v+w < 1/2}` (volume 1/32). Inclusion–exclusion:
/// removed = 12/4 - 8·3/24 + 8/32 = 9/4, volume 8 - 9/4 = 23/4.
#[test]
fn kdop18_edge_cut_cube_closed_form() {
    let p = cube_cut::<18>(Vec3::ZERO, 1.0, 1.5).polytope();
    assert!((p.volume() - 23.0 / 4.0).abs() < 1e-5, "{}", p.volume());
    // Each cube corner is replaced by the point where three edge cuts meet.
    assert!(has_vertex(&p, Vec3::new(1.0, 0.5, 0.5), 1e-6));
    assert_eq!(p.faces().count(), 18);
}

/// The 26-DOP of a cube's corners is the cube: every corner and edge plane only touches
/// it, so no vertex other than the 8 corners may appear.
#[test]
fn kdop26_of_a_cube_has_exactly_its_corners() {
    for (c, s) in [
        (Vec3::ZERO, 1.0),
        (Vec3::new(3.0, -2.0, 7.0), 0.25),
        (Vec3::splat(1e5), 1.0),
    ] {
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                c + s * Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let p = Kdop::<26>::from_points(corners.iter().copied())
            .unwrap()
            .polytope();
        assert_eq!(
            (p.vertices().len(), p.faces().count(), p.edges().len()),
            (8, 6, 12),
            "at {c}"
        );
        for v in &corners {
            assert!(has_vertex(&p, *v, 0.0), "corner {v} missing at {c}");
        }
        let expect = 8.0 * s * s * s;
        assert!(
            (p.volume() - expect).abs() <= 1e-5 * expect,
            "{} vs {expect}",
            p.volume()
        );
    }
}

/// Coordinates of 1e5 (f32 ulp 0.0078) with integer-valued slabs: still exact.
#[test]
fn cuboctahedron_at_coordinates_1e5() {
    let c = Vec3::splat(1e5);
    let p = cube_cut::<26>(c, 1.0, 2.0).polytope();
    assert_eq!(p.vertices().len(), 12);
    assert!((p.volume() - 20.0 / 3.0).abs() < 1e-3, "{}", p.volume());
    assert!(has_vertex(&p, c + Vec3::new(1.0, 1.0, 0.0), 0.0));
}

/// Sizes of 1e-4 near the origin: the tolerances are relative, so nothing merges.
#[test]
fn truncated_cube_of_size_1e4() {
    let s = 1e-4;
    let p = cube_cut::<14>(Vec3::new(0.3, -0.2, 0.1), s, 2.5).polytope();
    assert_eq!(p.vertices().len(), 24);
    let expect = (8.0 - 1.0 / 6.0) * s * s * s;
    assert!(
        (p.volume() - expect).abs() < 1e-4 * expect,
        "{} vs {expect}",
        p.volume()
    );
}

/// Degenerate slabs (hard cases, k-DOPs): the k-DOP of one point is that point.
#[test]
fn degenerate_point_kdop_is_a_point_hard_cases_kdops() {
    fn check<const K: usize>(p: Vec3) {
        let k = Kdop::<K>::from_points([p]).unwrap();
        assert!(!k.is_empty(), "K={K}");
        let poly = k.polytope();
        assert_eq!(poly.vertices().len(), 1, "K={K}: {:?}", poly.vertices());
        assert!((poly.vertices()[0] - p).length() <= 1e-6 * p.length());
        assert_eq!(
            (poly.faces().count(), poly.edges().len(), poly.volume()),
            (0, 0, 0.0)
        );
        assert!(poly.vertices()[0].is_finite());
    }
    for p in [
        Vec3::new(0.1, 0.2, 0.3),
        Vec3::new(-1e5, 3.3e4, 7.77),
        Vec3::new(1e-4, -3e-5, 2e-6),
    ] {
        check::<6>(p);
        check::<14>(p);
        check::<18>(p);
        check::<26>(p);
    }
}

/// The k-DOP of a segment along a face axis or the main diagonal is the segment (every
/// slab across it is flat).
#[test]
fn degenerate_segment_kdop_is_the_segment_hard_cases_kdops() {
    fn check<const K: usize>(a: Vec3, b: Vec3) {
        let poly = Kdop::<K>::from_points([a, b]).unwrap().polytope();
        assert_eq!(poly.vertices().len(), 2, "K={K}: {:?}", poly.vertices());
        let tol = 1e-6 * (a.length() + b.length());
        assert!(has_vertex(&poly, a, tol) && has_vertex(&poly, b, tol));
        assert_eq!(
            (poly.edges().len(), poly.faces().count(), poly.volume()),
            (1, 0, 0.0)
        );
    }
    let a = Vec3::new(0.1, 0.2, 0.3);
    check::<6>(a, a + Vec3::X * 2.0);
    check::<14>(a, a + Vec3::Y * 0.7);
    check::<18>(a, a + Vec3::Z * 3.0);
    check::<26>(a, a + Vec3::X * 2.0);
    check::<26>(Vec3::ZERO, Vec3::ONE); // the diagonal: edge slabs x = y, y = z are flat
}

/// A planar quad gives a flat polygon with its two faces back to back and volume 0.
#[test]
fn degenerate_planar_quad_kdop_is_flat_hard_cases_kdops() {
    fn check<const K: usize>(quad: [Vec3; 4]) -> ConvexPolytope {
        let k = Kdop::<K>::from_points(quad).unwrap();
        let poly = k.polytope();
        assert!(
            poly.vertices()
                .iter()
                .all(|v| (v.z - quad[0].z).abs() < 1e-6),
            "K={K}"
        );
        assert_eq!(poly.volume(), 0.0);
        let faces: Vec<_> = poly.faces().collect();
        assert_eq!(faces.len(), 2, "K={K}");
        assert!((faces[0].normal + faces[1].normal).length() < 1e-6);
        for q in quad {
            assert!(poly.contains(q));
        }
        // The same polygon from the independent plane-triple construction.
        let other = ConvexPolytope::from_planes(&kdop_planes(&k));
        assert_eq!(other.vertices().len(), poly.vertices().len(), "K={K}");
        for v in other.vertices() {
            assert!(has_vertex(&poly, *v, 1e-5));
        }
        poly
    }
    let square = [
        Vec3::new(0.0, 0.0, 0.5),
        Vec3::new(1.0, 0.0, 0.5),
        Vec3::new(1.0, 1.0, 0.5),
        Vec3::new(0.0, 1.0, 0.5),
    ];
    for poly in [
        check::<6>(square),
        check::<14>(square),
        check::<18>(square),
        check::<26>(square),
    ] {
        assert_eq!(poly.vertices().len(), 4);
        assert_eq!(poly.edges().len(), 4);
        for q in square {
            assert!(has_vertex(&poly, q, 1e-6));
        }
    }
    let c = Vec3::new(0.3, -0.1, 0.5);
    let tilted = [0.3f32, 1.9, 3.3, 4.4].map(|t| c + Vec3::new(t.cos(), t.sin(), 0.0));
    check::<6>(tilted);
    check::<18>(tilted);
    check::<26>(tilted);
}

#[test]
fn inconsistent_slabs_give_the_empty_polytope() {
    let mut k = cube_cut::<14>(Vec3::ZERO, 1.0, 3.0);
    k.slabs[6] = 3.5; // x + y + z >= 3.5 misses the cube, whose corner reaches 3
    assert!(k.is_empty());
    let p = k.polytope();
    assert!(p.is_empty());
    assert_eq!(
        (p.vertices().len(), p.volume(), p.support(Vec3::X)),
        (0, 0.0, Vec3::ZERO)
    );
    k.slabs[6] = 3.0; // now only the corner (1, 1, 1) is left
    assert!(!k.is_empty());
    let p = k.polytope();
    assert_eq!(p.vertices().len(), 1);
    assert!((p.vertices()[0] - Vec3::ONE).length() < 1e-6);
}

/// Clipping a box (the fast construction) and enumerating feasible plane triples (the
/// brute-force one) must give the same vertices, faces and volume; faces are CCW from
/// outside, hold their vertices, every edge borders two faces, and V - E + F = 2.
#[test]
fn clipping_matches_plane_triples_on_random_kdops() {
    fn check<const K: usize>(r: &mut Rng) {
        for _ in 0..150 {
            let scale = r.log_uniform(1e-2, 1e2);
            let c = r.vec_in(1.0) * scale * 3.0;
            let k = random_kdop::<K>(r, scale, c);
            let a = k.polytope();
            let b = ConvexPolytope::from_planes(&kdop_planes(&k));
            let size = (a.aabb().max - a.aabb().min).length();
            let tol = 1e-5 * size;
            // Counts may differ by a merge: the two constructions' merge tolerances differ
            // slightly, so a pair of vertices ~1e-7 apart can be one vertex or two.
            for v in b.vertices() {
                assert!(
                    has_vertex(&a, *v, tol),
                    "K={K}: {v} missing from the clipped polytope"
                );
            }
            for v in a.vertices() {
                assert!(
                    has_vertex(&b, *v, tol),
                    "K={K}: {v} missing from the triples polytope"
                );
            }
            let (va, vb) = (a.volume(), b.volume());
            assert!(
                (va - vb).abs() <= 1e-4 * va.max(size * size * size * 1e-6),
                "{va} vs {vb}"
            );
            let (v, e, f) = (a.vertices().len(), a.edges().len(), a.faces().count());
            assert_eq!(
                v as i64 - e as i64 + f as i64,
                2,
                "Euler, K={K} {k:?} v{v} e{e} f{f} faces {:?} edges {:?} verts {:?} planes {:?}",
                a.faces().map(|f| f.vertices.to_vec()).collect::<Vec<_>>(),
                a.edges(),
                a.vertices(),
                a.planes()
            );
            let mut edge_uses = vec![0; e];
            for face in a.faces() {
                let ids = face.vertices;
                let mut area = Vec3::ZERO;
                for j in 0..ids.len() {
                    let p = a.vertices()[ids[j] as usize];
                    let q = a.vertices()[ids[(j + 1) % ids.len()] as usize];
                    area += p.cross(q);
                    assert!((face.normal.dot(p) - face.offset).abs() <= tol);
                    let key = [
                        ids[j].min(ids[(j + 1) % ids.len()]),
                        ids[j].max(ids[(j + 1) % ids.len()]),
                    ];
                    let at = a
                        .edges()
                        .iter()
                        .position(|x| *x == key)
                        .expect("face side is an edge");
                    edge_uses[at] += 1;
                }
                assert!(area.dot(face.normal) > 0.0, "face not CCW from outside");
            }
            assert!(edge_uses.iter().all(|&u| u == 2), "{edge_uses:?}");
        }
    }
    let mut r = Rng::new(12345);
    check::<6>(&mut r);
    check::<14>(&mut r);
    check::<18>(&mut r);
    check::<26>(&mut r);
}

/// Volume against point sampling of the slabs (brute force `contains`).
#[test]
fn volume_matches_point_sampling() {
    fn check<const K: usize>(r: &mut Rng) {
        for _ in 0..6 {
            let scale = r.log_uniform(1e-2, 1e2);
            let c = r.vec_in(1.0) * scale * 3.0;
            let k = random_kdop::<K>(r, scale, c);
            let b = k.aabb();
            let n = 40_000;
            let inside = (0..n)
                .filter(|_| k.contains(b.min + (b.max - b.min) * r.vec(0.0, 1.0)))
                .count();
            let frac = inside as f64 / n as f64;
            let box_volume = b.volume() as f64;
            let sigma = (frac * (1.0 - frac) / n as f64).sqrt() * box_volume;
            let exact = k.volume() as f64;
            assert!(
                (frac * box_volume - exact).abs() <= 4.0 * sigma + 1e-6 * box_volume,
                "K={K}: sampled {} exact {exact}",
                frac * box_volume
            );
        }
    }
    let mut r = Rng::new(999);
    check::<14>(&mut r);
    check::<18>(&mut r);
    check::<26>(&mut r);
}

#[test]
fn clipped_transformed_and_support() {
    let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
    let wedge = cube.clipped(Vec3::new(1.0, 1.0, 1.0), 1.0); // the corner tetrahedron
    assert_eq!(wedge.vertices().len(), 4);
    assert!((wedge.volume() - 1.0 / 6.0).abs() < 1e-6);
    assert_eq!(cube.clipped(Vec3::X, -0.5).vertices().len(), 0);
    assert_eq!(cube.clipped(Vec3::X, 2.0).vertices(), cube.vertices());
    let pose = Pose::new(
        Vec3::new(5.0, -1.0, 2.0),
        Quat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0),
    )
    .unwrap();
    let moved = wedge.transformed(&pose);
    assert!((moved.volume() - 1.0 / 6.0).abs() < 1e-5);
    for (a, b) in wedge.vertices().iter().zip(moved.vertices()) {
        assert!((pose.transform_point(*a) - *b).length() < 1e-5);
    }
    for f in moved.faces() {
        for &i in f.vertices {
            assert!((f.normal.dot(moved.vertices()[i as usize]) - f.offset).abs() < 1e-5);
        }
    }
    let dir = Vec3::new(0.2, 0.9, -0.4);
    let s = moved.support(dir);
    assert!(moved.vertices().iter().all(|v| v.dot(dir) <= s.dot(dir)));
    let bb = moved.aabb();
    assert!(moved.vertices().iter().all(|v| bb.contains(*v)));
}
