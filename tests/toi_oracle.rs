//! Time of impact against parry3d's `cast_shapes`, disagreements settled by an f64
//! reference that shares no code with either.
//!
//! 20,000 seeded linear casts per pair: shape a still at a random pose, shape b starting
//! clear of it (5 % of cases overlapping) and cast towards a point near a, at scales from
//! 0.1 to 100. Ours runs with a linear slop of 0.5 % of the smaller shape's bounding
//! radius, so at a hit the *cores* (a sphere's centre, a capsule's segment, a box or
//! polytope itself) are `target ± slop/4` apart, `target = max(slop, r_a + r_b − slop)`.
//!
//! Agreement, without the reference: both miss; both report contact at t = 0; or both
//! hit with `|t_ours − t_parry| · |cast| ≤ 4 (slop + slop/4) + δ`, `δ = 2e-5 · (size of
//! both shapes + |cast|)` for f32 rounding and GJK's tolerance. Otherwise (and on every
//! 64th case regardless) the reference decides: an f64 GJK between the cores' vertex sets
//! (its closest point on a simplex found by trying every sub-simplex, not by Voronoi
//! regions) gives the core distance `f(t)` along the cast, convex in `t`, and a golden
//! search plus bisection the first time `f` drops to a level. Ours is right when it hits
//! between the first times `f` reaches `target + slop/4 + δ` and `target − slop/4 − δ`,
//! or misses and `f` never goes below `target − slop/4 − δ`. Parry is judged the same way
//! at its own target, `r_a + r_b` (within `10 δ`; see [`judge`] for the time slack). A case where ours is wrong is a
//! mismatch; one where only parry is wrong is `parry_wrong`.

use glam::{DQuat, DVec3, Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
use impact_narrow::Pose;
use impact_rng::SplitMix64;
use parry3d::query::{cast_shapes, ShapeCastOptions};

use impact_oracle::casts::{radius, random_case, PAIRS};
use impact_oracle::shapes::to_parry;

const CASES: usize = 20_000;

// ---------------------------------------------------------------------------------------
// The f64 reference: GJK between the cores' vertex sets, brute-force sub-simplex solver.

/// A core in f64 world coordinates: a plane, or the convex hull of points.
enum RefCore {
    Plane(DVec3, f64),
    Hull(Vec<DVec3>),
}

fn dq(q: Quat) -> DQuat {
    DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64).normalize()
}

fn ref_core(shape: &Shape, pose: &Pose) -> RefCore {
    let rot = dq(pose.rotation);
    let pos = pose.translation.as_dvec3();
    let place = |p: Vec3| rot * p.as_dvec3() + pos;
    match shape {
        Shape::Plane { normal, offset } => RefCore::Plane(normal.as_dvec3(), *offset as f64),
        Shape::Sphere(s) => RefCore::Hull(vec![place(s.center)]),
        Shape::Capsule(c) => RefCore::Hull(vec![place(c.a), place(c.b)]),
        Shape::Box { half_extents } => RefCore::Hull(
            (0..8)
                .map(|i| {
                    let s = Vec3::new(
                        if i & 1 == 0 { -1.0 } else { 1.0 },
                        if i & 2 == 0 { -1.0 } else { 1.0 },
                        if i & 4 == 0 { -1.0 } else { 1.0 },
                    );
                    place(*half_extents * s)
                })
                .collect(),
        ),
        Shape::Convex(c) => RefCore::Hull(c.vertices().iter().map(|&v| place(v)).collect()),
    }
}

fn support(points: &[DVec3], d: DVec3) -> DVec3 {
    points
        .iter()
        .copied()
        .max_by(|p, q| p.dot(d).total_cmp(&q.dot(d)))
        .unwrap()
}

/// The point of the hull of `w` (1 to 4 points) closest to the origin, by trying the
/// affine minimiser of every subset and keeping the best one inside its subset; returns
/// it and the subset's points.
fn closest_on_simplex(w: &[DVec3]) -> (DVec3, Vec<DVec3>) {
    let n = w.len();
    let mut best: Option<(f64, DVec3, Vec<DVec3>)> = None;
    for mask in 1u32..(1 << n) {
        let pts: Vec<DVec3> = (0..n)
            .filter(|i| mask >> i & 1 == 1)
            .map(|i| w[i])
            .collect();
        let base = pts[0];
        let e: Vec<DVec3> = pts[1..].iter().map(|p| *p - base).collect();
        let k = e.len();
        // Normal equations of min |base + Σ μ_i e_i|².
        let mut g = [[0.0f64; 3]; 3];
        let mut rhs = [0.0f64; 3];
        for i in 0..k {
            for j in 0..k {
                g[i][j] = e[i].dot(e[j]);
            }
            rhs[i] = -e[i].dot(base);
        }
        let Some(mu) = solve(&g, &rhs, k) else {
            continue;
        };
        let sum: f64 = mu[..k].iter().sum();
        if mu[..k].iter().any(|&m| m < -1e-12) || sum > 1.0 + 1e-12 {
            continue;
        }
        let mut p = base;
        for i in 0..k {
            p += e[i] * mu[i];
        }
        let d = p.length_squared();
        if best.as_ref().is_none_or(|b| d < b.0) {
            best = Some((d, p, pts));
        }
    }
    let (_, p, pts) = best.expect("a single point is always a valid subset");
    (p, pts)
}

/// Gaussian elimination with partial pivoting on the leading k × k block; `None` when
/// singular relative to the matrix's size.
fn solve(g: &[[f64; 3]; 3], rhs: &[f64; 3], k: usize) -> Option<[f64; 3]> {
    let mut m = *g;
    let mut r = *rhs;
    let norm = (0..k).map(|i| m[i][i]).fold(0.0, f64::max);
    for c in 0..k {
        let p = (c..k).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() <= 1e-13 * norm {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        let pivot = m[c];
        for i in c + 1..k {
            let f = m[i][c] / pivot[c];
            for (x, y) in m[i][c..k].iter_mut().zip(&pivot[c..k]) {
                *x -= f * y;
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..k).rev() {
        let s: f64 = (c + 1..k).map(|j| m[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / m[c][c];
    }
    Some(x)
}

/// Core distance in f64 with b's core moved by `shift`; 0 when they overlap.
fn ref_distance(a: &RefCore, b: &RefCore, shift: DVec3) -> f64 {
    match (a, b) {
        (RefCore::Plane(n, o), RefCore::Hull(pts)) => {
            let low = pts
                .iter()
                .map(|p| n.dot(*p + shift))
                .fold(f64::INFINITY, f64::min);
            (low - o).max(0.0)
        }
        (RefCore::Hull(pa), RefCore::Hull(pb)) => {
            let sup = |d: DVec3| support(pb, d) + shift - support(pa, -d);
            let mut simplex = vec![sup(DVec3::X)];
            let scale = pa
                .iter()
                .chain(pb)
                .map(|p| p.length())
                .fold(shift.length(), f64::max)
                .max(1e-300);
            let mut p = simplex[0];
            for _ in 0..200 {
                if p.length() <= 1e-12 * scale {
                    return 0.0;
                }
                let w = sup(-p);
                if p.length_squared() - p.dot(w) <= 1e-13 * scale * p.length() {
                    break;
                }
                simplex.push(w);
                let (q, kept) = closest_on_simplex(&simplex);
                if q.length_squared() >= p.length_squared() {
                    break;
                }
                p = q;
                simplex = kept;
                if simplex.len() == 4 {
                    return 0.0;
                }
            }
            p.length()
        }
        _ => unreachable!("planes are always shape a"),
    }
}

/// The first `t ∈ [0, 1]` at which `f(t) <= level`, for convex `f`.
fn first_below(f: &impl Fn(f64) -> f64, t_min: f64, level: f64) -> Option<f64> {
    if f(0.0) <= level {
        return Some(0.0);
    }
    if f(t_min) > level {
        return None;
    }
    let (mut lo, mut hi) = (0.0, t_min);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) <= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The minimiser of a convex `f` on `[0, 1]` (the test kit's golden-section search).
fn argmin(f: &impl Fn(f64) -> f64) -> f64 {
    impact_testkit::search::golden_section(f)
}

/// A claimed answer: `Some(t)` for contact at `t`, `None` for no contact in `[0, 1]`.
/// Right when the first time the core distance reaches `target + band` is at or before
/// `t`, and the first time it reaches `target − band` at or after `t − slack` (a miss: it
/// never gets below `target − band`). `slack = band / |cast|` is the time the cast takes
/// to cover the band, which keeps an exact touching time of polytopes (`target = 0`,
/// where the distance cannot tell how deep past 0 it is) on the right side.
fn judge(
    f: &impl Fn(f64) -> f64,
    t_min: f64,
    claim: Option<f64>,
    (target, band, len): (f64, f64, f64),
) -> bool {
    let early = first_below(f, t_min, target + band);
    let late = first_below(f, t_min, (target - band).max(0.0));
    let slack = band / len.max(f64::MIN_POSITIVE);
    match claim {
        Some(t) => early.is_some_and(|e| e <= t) && late.is_none_or(|l| t <= l + slack),
        None => late.is_none(),
    }
}

#[derive(Default)]
struct Tally {
    agree: usize,
    parry_wrong: usize,
    mismatches: usize,
    checked: usize,
    hits: usize,
}

#[test]
fn toi_against_parry_settled_by_an_f64_reference() {
    let mut failures = Vec::new();
    for (pi, &pair) in PAIRS.iter().enumerate() {
        let mut rng = SplitMix64::new(0x7013_0000 + pi as u64);
        let mut tally = Tally::default();
        for case_index in 0..CASES {
            let c = random_case(&mut rng, pair);
            let options = ToiOptions {
                linear_slop: Some(c.slop),
                ..ToiOptions::default()
            };
            let ours = time_of_impact(
                &c.a,
                &Sweep::still(c.pose_a),
                &c.b,
                &Sweep::linear(c.pose_b, c.cast),
                options,
            );
            let ours_claim = match ours.state {
                ToiState::Hit => Some(ours.t as f64),
                ToiState::Overlapping => Some(0.0),
                ToiState::Separated => None,
                ToiState::Failed(_) => Some(f64::NAN),
            };
            let (sa, qa) = to_parry(&c.a, &c.pose_a);
            let (sb, qb) = to_parry(&c.b, &c.pose_b);
            let opts = ShapeCastOptions {
                max_time_of_impact: 1.0,
                target_distance: 0.0,
                stop_at_penetration: true,
                compute_impact_geometry_on_penetration: false,
            };
            let parry = cast_shapes(&qa, Vec3::ZERO, &*sa, &qb, c.cast, &*sb, opts)
                .expect("parry supports every pair here")
                .map(|h| h.time_of_impact as f64);

            let total_radius = (radius(&c.a) + radius(&c.b)) as f64;
            let slop = c.slop as f64;
            let target = slop.max(total_radius - slop);
            let len = c.cast.length() as f64;
            let delta = 2e-5 * (c.size as f64 + len);
            let band = 0.25 * slop + delta;
            let agree = match (ours_claim, parry) {
                (None, None) => true,
                (Some(t), Some(p)) => (t - p).abs() * len <= 4.0 * (slop + 0.25 * slop) + delta,
                _ => false,
            };
            tally.hits += (ours.state == ToiState::Hit) as usize;
            let sampled = case_index % 64 == 0;
            if agree && !sampled {
                tally.agree += 1;
                continue;
            }
            let ra = ref_core(&c.a, &c.pose_a);
            let rb = ref_core(&c.b, &c.pose_b);
            let cast = c.cast.as_dvec3();
            let f = |t: f64| ref_distance(&ra, &rb, cast * t);
            let t_min = argmin(&f);
            let ours_right = ours_claim.is_none_or(|t| !t.is_nan())
                && judge(&f, t_min, ours_claim, (target, band, len));
            let parry_right = judge(&f, t_min, parry, (total_radius, 10.0 * delta, len));
            tally.checked += sampled as usize;
            if !ours_right {
                tally.mismatches += 1;
                if failures.len() < 20 {
                    failures.push(format!(
                        "{}-{} case {case_index}: ours {:?} t={} parry {:?} ref min {} at {} \
                         target {target} band {band}",
                        pair.0.name(),
                        pair.1.name(),
                        ours.state,
                        ours.t,
                        parry,
                        f(t_min),
                        t_min
                    ));
                }
            } else if !parry_right {
                tally.parry_wrong += 1;
            } else {
                tally.agree += 1;
            }
        }
        println!(
            "toi {}-{} cases={CASES} agree={} parry_wrong={} mismatches={} checked={} hits={}",
            pair.0.name(),
            pair.1.name(),
            tally.agree,
            tally.parry_wrong,
            tally.mismatches,
            tally.checked,
            tally.hits
        );
    }
    assert!(failures.is_empty(), "mismatches:\n{}", failures.join("\n"));
}
