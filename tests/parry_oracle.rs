//! parry3d as the oracle for every overlap pair and every ray cast.
//!
//! Run: `cargo test --release --test parry_oracle -- --nocapture`.
//!
//! For each of the 15 unordered volume pairs, 100,000 seeded poses: sizes log-uniform in
//! [1e-2, 1e2], random rotations, half of the poses placed within ±1 % of touching (found by
//! bisection on parry's verdict). Our verdict (both argument orders) must equal parry's
//! `intersection_test` on every pose farther than `BAND` × the pair's size from touching.
//!
//! "Farther than the band" is decided with parry's own test: a pose is judged when parry's
//! verdict stays the same with both volumes grown and both shrunk by the band. This needs no
//! distance query, which matters because parry's `distance` is itself unreliable on some
//! cuboid pairs (it reported 1.8e-3 for boxes 1.7e-8 apart).
//!
//! Where our verdict differs, a third check decides: parry's `distance`/`contact` (another
//! code path). If that signed distance is beyond the band and agrees with us, the pose is
//! counted as `parry_wrong` rather than a mismatch. This happens on capsule pairs, where
//! parry 0.31's GJK intersection test reports overlap for capsules a few 1e-4 of their size
//! apart (pinned, with an f64 reference, in `parry_capsule_false_positive_f64_reference`).

use glam::Vec3;
use impact_narrow::{overlaps, Ray, Volume};
use impact_oracle::reference;
use impact_oracle::volumes::try_to_parry;
use impact_testkit::volumes::{all_pairs, inflated, random_volume, size, translated, Kind};
use impact_testkit::Rng;
use parry3d::math::Pose as PPose;
use parry3d::query;
use parry3d::shape::SharedShape;

const CASES: usize = 100_000;

/// `ORACLE_CASES=N` shortens a development run; CI runs the full `CASES`.
fn cases() -> usize {
    std::env::var("ORACLE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES)
}
const BAND: f32 = 1e-5;

enum Verdict {
    ParryWrong,
    InBand,
    OursWrong,
}

/// Decides a disagreement with the f64 reference (`impact_oracle::reference`), which shares
/// no code with the engine or parry. "Parry wrong" needs the reference to hold robustly:
/// separated even with both volumes grown by the band, or overlapping even with both
/// shrunk by it. A reference that agrees with us only without that margin puts the pose in
/// the band after all.
fn third_check(a: &Volume, b: &Volume, ours_ab: bool, ours_ba: bool, band: f32) -> Verdict {
    if ours_ab != ours_ba {
        return Verdict::OursWrong;
    }
    // Inflating towards the other verdict: shrink when we say overlap, grow when we say
    // apart. The reference agreeing even then proves parry wrong; agreeing only after the
    // opposite inflation puts the pose within the band of touching.
    let d = if ours_ab { -band } else { band };
    if reference::overlaps(&inflated(a, d), &inflated(b, d)) == ours_ab {
        Verdict::ParryWrong
    } else if reference::overlaps(&inflated(a, -d), &inflated(b, -d)) == ours_ab {
        Verdict::InBand
    } else {
        Verdict::OursWrong
    }
}

/// parry's verdict, or `None` where parry cannot represent the volume (a flat k-DOP hull).
fn parry_overlaps(a: &Volume, b: &Volume) -> Option<bool> {
    let (pa, sa) = try_to_parry(a)?;
    let (pb, sb) = try_to_parry(b)?;
    Some(
        query::intersection_test(&pa, sa.as_ref(), &pb, sb.as_ref())
            .expect("supported pair")
            .intersecting,
    )
}

/// A volume's parry twin, built once (a k-DOP's hull is costly) and then moved by its
/// pose alone.
struct Twin {
    pose: PPose,
    shape: SharedShape,
}

fn twin(v: &Volume) -> Option<Twin> {
    try_to_parry(v).map(|(pose, shape)| Twin { pose, shape })
}

/// parry's verdict with `b` moved by `offset`.
fn twins_overlap(a: &Twin, b: &Twin, offset: Vec3) -> bool {
    let pb = PPose::from_parts(b.pose.translation + offset, b.pose.rotation);
    query::intersection_test(&a.pose, a.shape.as_ref(), &pb, b.shape.as_ref())
        .expect("supported pair")
        .intersecting
}

/// How far to move `b` along `dir` from `a`: near touching for half the cases (bisection
/// on parry's verdict, then ±1e-7..1e-2 of the pair's size), anywhere otherwise.
fn placement(a: &Twin, b: &Twin, reach: f32, dir: Vec3, rng: &mut Rng, near: bool) -> f32 {
    let far = reach * 1.01;
    if !near {
        return rng.range(0.0, far * 1.2);
    }
    let (mut lo, mut hi) = (0.0f32, far);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if twins_overlap(a, b, dir * mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let delta = rng.log_uniform(1e-7, 1e-2) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
    0.5 * (lo + hi) + delta * far
}

#[test]
fn overlap_pairs_agree_with_parry() {
    let mut total_mismatches = 0;
    for (pair_index, (ka, kb)) in all_pairs().into_iter().enumerate() {
        if !selected(&format!("{}_{}", ka.name(), kb.name())) {
            continue;
        }
        let mut rng = Rng::new(0x1234_5678 + pair_index as u64);
        let (mut judged, mut mismatches, mut parry_wrong) = (0usize, 0usize, 0usize);
        for case in 0..cases() {
            let sa = rng_size(&mut rng);
            let a = random_volume(ka, &mut rng, sa, case);
            let a = translated(&a, rng.vec_in(1.0) * size(&a));
            let sb = rng_size(&mut rng);
            let b0 = random_volume(kb, &mut rng, sb, case / 4);
            let b0 = translated(&b0, a_center(&a));
            let dir = rng.direction();
            let band = BAND * size(&a).max(size(&b0));
            let twins =
                [0.0, band, -band].map(|d| (twin(&inflated(&a, d)), twin(&inflated(&b0, d))));
            let [(Some(ta), Some(tb)), (Some(ga), Some(gb)), (Some(sa), Some(sb))] = &twins else {
                continue;
            };
            let s = placement(ta, tb, size(&a) + size(&b0), dir, &mut rng, case % 2 == 0);
            let offset = dir * s;
            let b = translated(&b0, offset);

            let ours_ab = overlaps(&a, &b);
            let ours_ba = overlaps(&b, &a);
            // Judged only when parry's verdict survives growing and shrinking both by the band.
            let truth = twins_overlap(ta, tb, offset);
            if twins_overlap(ga, gb, offset) != truth || twins_overlap(sa, sb, offset) != truth {
                continue;
            }
            judged += 1;
            if ours_ab != truth || ours_ba != truth {
                match third_check(&a, &b, ours_ab, ours_ba, band) {
                    Verdict::ParryWrong => {
                        parry_wrong += 1;
                        continue;
                    }
                    Verdict::InBand => {
                        judged -= 1;
                        continue;
                    }
                    Verdict::OursWrong => {}
                }
                mismatches += 1;
                if mismatches <= 5 {
                    eprintln!(
                        "  mismatch {}_{} case {case}: parry {truth} (band {band:e}), ours {ours_ab}/{ours_ba}\n    a = {a:?}\n    b = {b:?}",
                        ka.name(),
                        kb.name()
                    );
                }
            }
        }
        println!(
            "oracle {}_{} cases={} judged={judged} mismatches={mismatches} parry_wrong={parry_wrong}",
            ka.name(),
            kb.name(),
            cases()
        );
        assert!(
            judged > cases() / 2,
            "too few judged cases: the pose generator is off"
        );
        total_mismatches += mismatches;
    }
    assert_eq!(
        total_mismatches, 0,
        "overlap verdicts disagree with parry3d"
    );
}

/// `ORACLE_ONLY=obb,capsule` narrows a development run to names containing one of the
/// words; CI sets nothing and runs every pair.
fn selected(name: &str) -> bool {
    match std::env::var("ORACLE_ONLY") {
        Ok(words) => words.split(',').any(|w| name.contains(w.trim())),
        Err(_) => true,
    }
}

fn rng_size(rng: &mut Rng) -> f32 {
    rng.log_uniform(1e-2, 1e2)
}

fn a_center(v: &Volume) -> Vec3 {
    v.aabb().center()
}

#[test]
fn ray_casts_agree_with_parry() {
    let mut total_mismatches = 0;
    for (index, kind) in Kind::ALL.into_iter().enumerate() {
        if !selected(&format!("ray_{}", kind.name())) {
            continue;
        }
        let mut rng = Rng::new(0xABCD + index as u64);
        let (mut judged, mut mismatches, mut parry_wrong) = (0usize, 0usize, 0usize);
        for case in 0..cases() {
            let s = rng_size(&mut rng);
            let v = random_volume(kind, &mut rng, s, case);
            let v = translated(&v, rng.vec_in(1.0) * s);
            let extent = size(&v);
            let c = a_center(&v);
            // Aim from outside (or, one case in eight, from inside) at a point near the
            // volume, so that hits, misses and grazes are all common.
            let origin = if case % 8 == 0 {
                c + rng.vec_in(0.3) * extent
            } else {
                c + rng.direction() * extent * rng.range(1.2, 4.0)
            };
            let target = c + rng.vec_in(1.2) * extent;
            let dir = (target - origin) * rng.log_uniform(0.1, 10.0);
            let max_t = if case % 3 == 0 {
                f32::MAX
            } else {
                rng.range(0.2, 2.0)
            };
            let ray = Ray::new(origin, dir);
            let ours = v.ray_cast(&ray, max_t);

            let pray = parry3d::query::Ray::new(origin, dir);
            let cast = |vol: &Volume| {
                try_to_parry(vol).map(|(pose, shape)| shape.cast_ray(&pose, &pray, max_t, true))
            };
            // Judged when parry's hit/miss is the same against the volume grown and shrunk
            // by the band; then our t must lie between parry's t for the grown and the
            // shrunk volume, widened by the band (a grazing ray's t is ill-conditioned, so
            // a fixed t tolerance would either excuse real errors or fail honest ones).
            let band = BAND * extent;
            let (Some(truth), Some(grown), Some(shrunk)) = (
                cast(&v),
                cast(&inflated(&v, band)),
                cast(&inflated(&v, -band)),
            ) else {
                continue;
            };
            if grown.is_some() != truth.is_some() || shrunk.is_some() != truth.is_some() {
                continue;
            }
            judged += 1;
            let speed = dir.length() as f64;
            let tol = |t: f64| (band as f64 + BAND as f64 * t * speed) / speed;
            let agrees =
                |ours: Option<f32>, truth: Option<f64>, grown: Option<f64>, shrunk: Option<f64>| {
                    match (ours, truth, grown, shrunk) {
                        (None, None, _, _) => true,
                        (Some(h), Some(t), Some(tg), Some(ts)) => {
                            let h = h as f64;
                            (h >= tg.min(t) - tol(t) && h <= ts.max(t) + tol(t))
                                || (h - t).abs() <= tol(t)
                        }
                        _ => false,
                    }
                };
            let f64t = |x: Option<f32>| x.map(|t| t as f64);
            let finite = ours.is_none_or(|h| h.t.is_finite() && h.normal.is_finite());
            let mut ok =
                finite && agrees(ours.map(|h| h.t), f64t(truth), f64t(grown), f64t(shrunk));
            if !ok && finite {
                // Third check: the f64 slab clip (polytope volumes), robust in the band.
                let r = |vol: &Volume| reference::ray_cast(vol, origin, dir, max_t).flatten();
                if let Some(rt) = reference::ray_cast(&v, origin, dir, max_t) {
                    let (rg, rs) = (r(&inflated(&v, band)), r(&inflated(&v, -band)));
                    let robust = rg.is_some() == rt.is_some() && rs.is_some() == rt.is_some();
                    let ours_t = ours.map(|h| h.t);
                    if robust && agrees(ours_t, rt, rg, rs) {
                        parry_wrong += 1;
                        ok = true;
                    } else if !robust && [rt, rg, rs].iter().any(|r| agrees(ours_t, *r, *r, *r)) {
                        // The reference itself flips within the band (a grazing ray).
                        judged -= 1;
                        ok = true;
                    }
                }
            }
            if !ok {
                mismatches += 1;
                if mismatches <= 5 {
                    eprintln!("  ray mismatch {} case {case}: parry {truth:?}, ours {ours:?}\n    v = {v:?}\n    ray = {ray:?} max_t = {max_t}", kind.name());
                }
            }
        }
        println!(
            "oracle ray_{} cases={} judged={judged} mismatches={mismatches} parry_wrong={parry_wrong}",
            kind.name(),
            cases()
        );
        assert!(
            judged > cases() / 4,
            "too few judged rays: the generator is off"
        );
        total_mismatches += mismatches;
    }
    assert_eq!(total_mismatches, 0, "ray casts disagree with parry3d");
}

/// Pins why `parry_wrong` exists: parry3d 0.31's `intersection_test` (GJK on the capsules'
/// support maps) reports these two capsules as intersecting, while an f64 reference puts
/// them 4.75e-5 apart — 3e-3 of the small capsule's size, far outside the band. Our verdict
/// follows the reference.
#[test]
fn parry_capsule_false_positive_f64_reference() {
    use impact_narrow::Capsule;
    let a = Volume::Capsule(Capsule {
        a: Vec3::new(-0.018725242, -0.072084785, -0.002605714),
        b: Vec3::new(0.034771387, -0.06542303, 0.080336586),
        radius: 0.017076498,
    });
    let b = Volume::Capsule(Capsule {
        a: Vec3::new(0.15479502, -0.08292441, 0.14225715),
        b: Vec3::new(-0.17583361, -0.109870344, -0.009703131),
        radius: 0.010971947,
    });
    let d = reference::distance(&a, &b).unwrap();
    assert!(!reference::overlaps(&a, &b));
    assert!((d - 4.754e-5).abs() < 1e-7, "f64 reference distance {d}");
    assert!(!overlaps(&a, &b) && !overlaps(&b, &a));
    assert!(
        parry_overlaps(&a, &b) == Some(true),
        "parry3d no longer reports this pose as overlapping: its capsule test was fixed, \
         and the oracle's parry_wrong path may be obsolete"
    );
}
