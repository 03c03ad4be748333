//! Contact manifolds against parry3d 0.31's `query::contact` on seeded random
//! penetrating poses: the manifold's deepest point must match parry's depth within
//! 1e-4 × size and its normal within 1e-3 rad.
//!
//! Where they differ, the 1.01 × / 0.99 × separation test (moving b along the claimed
//! normal by 1.01 × the claimed depth separates, by 0.99 × does not; judged by parry's
//! boolean `intersection_test`) decides who is wrong. When the two depths are closer
//! than 1% the factors are sharpened to 1 ± half the gap (at least 1 ± 2e-4), so the
//! test can tell them apart:
//! * `parry_wrong`: our claim passes and parry's fails; or an independent reference
//!   agrees with us within the tolerances and not with parry (a normal off by 1e-3 rad
//!   changes the depth along it by only 5e-7, below what any separation test in f32 can
//!   see): for capsule pairs an f64 nested golden-section search over the segments
//!   (depth and normal), for a sphere or capsule outside a convex polytope the
//!   polytope's own exact distance functions (depth only);
//! * `ties`: the depths agree and both claims pass: two axes tie within the tolerance
//!   and the normals differ only in which of the tied axes was picked;
//! * `face_preferred` (box–box only): parry's minimum is an edge–edge axis that beats
//!   the best face axis by less than our deliberate `FACE_PREFERENCE` margin (1.05), so
//!   we report that face: our normal must be a face normal, our claim must pass the
//!   separation test, and our depth must lie between parry's and 1.05 × parry's;
//! * anything else is a mismatch, and fails the test.
//!
//! Run: `cargo test --release --test contact_oracle -- --nocapture`.

use glam::Vec3;
use impact_narrow::contact::{contact, Shape};
use impact_narrow::Pose;
use impact_oracle::shapes::{depth_is_minimal, to_parry};
use impact_testkit::contact::{angle, reference_f64};
use impact_testkit::shapes::{random_shape, Kind};
use impact_testkit::Rng;

const CASES: usize = 20_000;
const DEPTH_REL: f32 = 1e-4;
const NORMAL_RAD: f32 = 1e-3;
const FACE_PREFERENCE: f32 = impact_narrow::contact::FACE_PREFERENCE;

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    agree: usize,
    parry_wrong: usize,
    ties: usize,
    face_preferred: usize,
    mismatches: usize,
}

/// Whether `n` (or `-n`) is a face normal of a box or convex shape at `pose`.
fn is_face_normal(n: Vec3, shape: &Shape, pose: &Pose) -> bool {
    let local = pose.rotation.inverse() * n;
    match shape {
        Shape::Box { .. } => local.abs().max_element() > 1.0 - 1e-5,
        Shape::Convex(c) => c.faces().any(|f| f.normal.dot(local).abs() > 1.0 - 1e-5),
        _ => false,
    }
}

fn run_pair(ka: Kind, kb: Kind, seed: u64) -> Tally {
    let name = format!("{}_{}", ka.name(), kb.name());
    let mut rng = Rng::new(seed);
    let mut tally = Tally::default();
    let mut shown = 0;
    let mut attempts = 0usize;
    while tally.cases < CASES {
        attempts += 1;
        assert!(attempts < 50 * CASES, "{name}: too few penetrating poses");
        let (a, ra) = random_shape(&mut rng, ka);
        let (b, rb) = random_shape(&mut rng, kb);
        let pa = Pose::new(rng.vec_in(1.0), rng.rotation()).unwrap();
        let centre_b = if let Shape::Plane { normal, offset } = a {
            // Near the plane's surface.
            normal * (offset + rng.range(-rb, rb)) + rng.direction() * rng.range(0.0, 1.0)
        } else {
            pa.translation + rng.direction() * rng.range(0.0, ra + rb)
        };
        let pb = Pose::new(centre_b, rng.rotation()).unwrap();
        let (sa, qa) = to_parry(&a, &pa);
        let (sb, qb) = to_parry(&b, &pb);
        let Some(reference) = parry3d::query::contact(&qa, &*sa, &qb, &*sb, 0.0).unwrap() else {
            continue;
        };
        if reference.dist >= 0.0 {
            continue;
        }
        tally.cases += 1;
        let size = ra.max(rb);
        let parry_depth = -reference.dist;
        let parry_normal = reference.normal1;
        let Some(m) = contact(&a, &pa, &b, &pb, 0.0) else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                let text = format!("{name}: no contact, parry depth {parry_depth}\n  a {a:?} {pa:?}\n  b {b:?} {pb:?}");
                eprintln!("{}", &text[..text.len().min(1500)]);
            }
            continue;
        };
        let depth = -m.deepest().unwrap();
        let depth_ok = (depth - parry_depth).abs() <= DEPTH_REL * size;
        if depth_ok && angle(m.normal, parry_normal) <= NORMAL_RAD {
            tally.agree += 1;
            continue;
        }
        // 1.01 × / 0.99 ×, sharpened to half the gap between the two depths when they
        // are closer than 1% so that the test can tell them apart.
        let gap = (depth - parry_depth).abs() / depth.max(parry_depth);
        let tau = (0.5 * gap).clamp(2.0 * DEPTH_REL, 0.01);
        let ours_ok = depth_is_minimal(&a, &pa, &b, &pb, m.normal, depth, tau);
        let parry_ok = depth_is_minimal(&a, &pa, &b, &pb, parry_normal, parry_depth, tau);
        // For capsule pairs an f64 reference (by another method) settles normals that
        // differ by more than the separation test can see.
        let reference = reference_f64(&a, &pa, &b, &pb);
        // It sides with us when our claim is within the band and parry's is not, or when
        // both are but parry's depth is off by more than ten times ours (plus 1e-6 of the
        // size): near touching, where the band is wider than the depths themselves, the
        // depth alone still tells who is right.
        let reference_sides_with_us = reference.is_some_and(|(n, d)| {
            let near = |x: Vec3| n.is_none_or(|n| angle(x, n.as_vec3()) <= NORMAL_RAD);
            let band = (DEPTH_REL * size) as f64;
            let (ours_err, theirs_err) = ((depth as f64 - d).abs(), (parry_depth as f64 - d).abs());
            let ours = near(m.normal) && ours_err <= band;
            let theirs = near(parry_normal) && theirs_err <= band;
            ours && (!theirs || theirs_err > 10.0 * ours_err + 1e-6 * size as f64)
        });
        if (ours_ok && !parry_ok) || reference_sides_with_us {
            tally.parry_wrong += 1;
        } else if ours_ok && parry_ok && depth_ok {
            tally.ties += 1;
        } else if matches!(ka, Kind::Box | Kind::Convex)
            && matches!(kb, Kind::Box | Kind::Convex)
            && (is_face_normal(m.normal, &a, &pa) || is_face_normal(m.normal, &b, &pb))
            && depth >= parry_depth
            && depth <= FACE_PREFERENCE * parry_depth + DEPTH_REL * size
            && depth_is_minimal(&a, &pa, &b, &pb, m.normal, depth, 0.01)
        {
            tally.face_preferred += 1;
        } else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                let text = format!(
                    "{name}: ours depth {depth} n {:?} (sep test {ours_ok}), parry depth {parry_depth} n {:?} (sep test {parry_ok})\n  a {a:?} {pa:?}\n  b {b:?} {pb:?}",
                    m.normal, parry_normal
                );
                eprintln!("{}", &text[..text.len().min(1500)]);
            }
        }
    }
    println!(
        "contact {name} cases={} agree={} parry_wrong={} mismatches={} ties={} face_preferred={}",
        tally.cases,
        tally.agree,
        tally.parry_wrong,
        tally.mismatches,
        tally.ties,
        tally.face_preferred
    );
    tally
}

fn check(ka: Kind, kb: Kind, seed: u64) {
    let t = run_pair(ka, kb, seed);
    assert_eq!(t.mismatches, 0, "{}_{}: {t:?}", ka.name(), kb.name());
    // The excused categories of ours must stay the exception.
    assert!(
        4 * (t.ties + t.face_preferred) <= t.cases,
        "{}_{}: {t:?}",
        ka.name(),
        kb.name()
    );
}

#[test]
fn sphere_sphere() {
    check(Kind::Sphere, Kind::Sphere, 1);
}
#[test]
fn sphere_capsule() {
    check(Kind::Sphere, Kind::Capsule, 2);
}
#[test]
fn sphere_box() {
    check(Kind::Sphere, Kind::Box, 3);
}
#[test]
fn capsule_capsule() {
    check(Kind::Capsule, Kind::Capsule, 4);
}
#[test]
fn capsule_box() {
    check(Kind::Capsule, Kind::Box, 5);
}
#[test]
fn box_box() {
    check(Kind::Box, Kind::Box, 6);
}
#[test]
fn plane_sphere() {
    check(Kind::Plane, Kind::Sphere, 7);
}
#[test]
fn plane_capsule() {
    check(Kind::Plane, Kind::Capsule, 8);
}
#[test]
fn plane_box() {
    check(Kind::Plane, Kind::Box, 9);
}
/// Reversed argument order: the same answers with the normal flipped.
#[test]
fn box_sphere_reversed() {
    check(Kind::Box, Kind::Sphere, 10);
}
#[test]
fn box_capsule_reversed() {
    check(Kind::Box, Kind::Capsule, 11);
}
#[test]
fn plane_convex() {
    check(Kind::Plane, Kind::Convex, 12);
}
#[test]
fn sphere_convex() {
    check(Kind::Sphere, Kind::Convex, 13);
}
#[test]
fn capsule_convex() {
    check(Kind::Capsule, Kind::Convex, 14);
}
#[test]
fn box_convex() {
    check(Kind::Box, Kind::Convex, 15);
}
#[test]
fn convex_convex() {
    check(Kind::Convex, Kind::Convex, 16);
}
