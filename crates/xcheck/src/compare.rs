//! The cross-check rules: our result against a reference engine's (MuJoCo's) on the same
//! scene. `tests/mujoco/xcheck.py compare` applies the same rules; its README states and
//! justifies the tolerances.

use crate::result::{TouchingPair, XcheckResult, GROUND, HFIELD};
use crate::scene::{ShapeSpec, XcheckScene};
use glam::{DQuat, DVec3};
use impact_narrow::contact::FACE_PREFERENCE;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Tolerances of the comparison, each `relative × L + absolute` where `L` is the pair's
/// length scale: the two bounding radii plus the larger distance of the two body origins
/// from the world origin (f32 rounding grows with both). The depth tolerance of the
/// separating-axis pair types adds [`face_preference_slack`] times the reference depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Pairs whose reference signed distance is within this band of 0 may be reported
    /// touching by one engine and not the other: relative part.
    pub band_relative: f64,
    /// Band, absolute part.
    pub band_absolute: f64,
    /// Deepest signed distances of a pair both report agree within this: relative part.
    pub depth_relative: f64,
    /// Depth agreement, absolute part.
    pub depth_absolute: f64,
}

impl Default for Tolerances {
    /// The values the README justifies: band `1e-5 L + 1e-6`, depth `1e-4 L + 1e-5`.
    fn default() -> Self {
        Tolerances {
            band_relative: 1e-5,
            band_absolute: 1e-6,
            depth_relative: 1e-4,
            depth_absolute: 1e-5,
        }
    }
}

/// What a comparison found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Comparison {
    /// Hard failures, one line each (empty: the check passed).
    pub failures: Vec<String>,
    /// Pairs reported by both engines.
    pub common_pairs: usize,
    /// Pairs reported by one engine only, excused because the reference signed distance
    /// is within the band.
    pub excused_in_band: usize,
    /// Pairs whose count was checked against a MuJoCo rule, by rule name.
    pub rule_checked: BTreeMap<String, usize>,
    /// Outside the rules: pair type → (our count − reference count) → pairs.
    pub count_differences: BTreeMap<String, BTreeMap<i64, usize>>,
    /// Largest depth difference over common pairs, relative to the depth tolerance
    /// (heightfield pairs where the reference is shallower left out: see
    /// [`prism_shallower`](Self::prism_shallower)).
    pub worst_depth_ratio: f64,
    /// Heightfield pairs whose reference depth is shallower than ours beyond the depth
    /// tolerance: MuJoCo collides with each cell's triangular prisms, and near a prism's
    /// top edge the least translation out of the prism leans toward its side wall, so it
    /// can be shorter than the way out of the surface. Counted, not failed; the reverse
    /// (ours shallower) fails.
    pub prism_shallower: usize,
    /// The largest of those depth differences (metres).
    pub worst_prism_shallower: f64,
}

impl Comparison {
    /// Whether there was no hard failure.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// A human-readable summary: counts, the histogram, the first failures.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "common pairs {}, excused in band {}, worst depth difference {:.3} of tolerance",
            self.common_pairs, self.excused_in_band, self.worst_depth_ratio
        );
        if self.prism_shallower > 0 {
            let _ = writeln!(
                s,
                "  hfield pairs with the reference's prism depth shallower than ours: {} (worst by {:.3e} m)",
                self.prism_shallower, self.worst_prism_shallower
            );
        }
        for (rule, n) in &self.rule_checked {
            let _ = writeln!(s, "  rule {rule}: {n} pairs");
        }
        for (kind, hist) in &self.count_differences {
            let cells: Vec<String> = hist.iter().map(|(d, n)| format!("{d:+}: {n}")).collect();
            let _ = writeln!(s, "  counts ours-ref {kind}: {{{}}}", cells.join(", "));
        }
        for f in self.failures.iter().take(20) {
            let _ = writeln!(s, "  FAIL {f}");
        }
        if self.failures.len() > 20 {
            let _ = writeln!(s, "  ... {} failures in all", self.failures.len());
        }
        s
    }
}

/// How much deeper than the minimum our deepest point may be for this pair type: the
/// separating-axis pairs keep a face axis up to [`FACE_PREFERENCE`] times as deep as the
/// best edge axis (hysteresis against manifolds flipping between 4 points and 1), where
/// MuJoCo reports the minimum; other pair types have no preference.
pub fn face_preference_slack(kind: &str) -> f64 {
    match kind {
        "box-box" | "capsule-convex" | "box-convex" | "convex-convex" => {
            (FACE_PREFERENCE - 1.0) as f64
        }
        _ => 0.0,
    }
}

/// The rank that orders a pair type's name, as the contact dispatch does.
fn kind_rank(kind: &str) -> u8 {
    match kind {
        "plane" | "hfield" => 0,
        "sphere" => 1,
        "capsule" => 2,
        "box" => 3,
        "convex" => 4,
        _ => 5,
    }
}

/// The pair type's name, lower rank first: `"plane-box"`, `"sphere-capsule"`,
/// `"hfield-compound"`, ...
pub fn pair_kind(scene: &XcheckScene, a: i64, b: i64) -> String {
    let kind = |i: i64| match i {
        GROUND => "plane",
        HFIELD => "hfield",
        _ => scene.bodies[i as usize].shape.kind(),
    };
    let (mut x, mut y) = (kind(a), kind(b));
    if kind_rank(x) > kind_rank(y) {
        std::mem::swap(&mut x, &mut y);
    }
    format!("{x}-{y}")
}

/// The pose of body `i` in frame `f` in f64: translation and rotation.
fn pose(scene: &XcheckScene, f: usize, i: i64) -> (DVec3, DQuat) {
    pose_of(&scene.frames[f][i as usize])
}

/// A file pose `[x, y, z, qw, qx, qy, qz]` in f64, the quaternion normalised.
fn pose_of(p: &[f64; 7]) -> (DVec3, DQuat) {
    (
        DVec3::new(p[0], p[1], p[2]),
        DQuat::from_xyzw(p[4], p[5], p[6], p[3]).normalize(),
    )
}

/// The pair's length scale `L` (see [`Tolerances`]).
pub fn length_scale(scene: &XcheckScene, f: usize, a: i64, b: i64) -> f64 {
    let part = |i: i64| {
        if i < 0 {
            return (0.0, 0.0);
        }
        let r = scene.bodies[i as usize].shape.bounding_radius();
        (r, pose(scene, f, i).0.length())
    };
    let ((ra, pa), (rb, pb)) = (part(a), part(b));
    ra + rb + pa.max(pb)
}

/// The contact count MuJoCo's colliders give by rule for this pair, `None` where there
/// is no rule (or the configuration is within `band` of switching between two counts).
/// Returns the rule's name with the count.
///
/// A compound on the ground sums its geoms' plane rules (MuJoCo collides each geom on
/// its own); a heightfield pair has no rule (MuJoCo's heightfield collider gives a
/// contact per prism the geom meets, up to 50).
pub fn count_rule(
    scene: &XcheckScene,
    f: usize,
    a: i64,
    b: i64,
    band: f64,
) -> Option<(&'static str, u64)> {
    if a == HFIELD {
        return None;
    }
    let spec = |i: i64| (i >= 0).then(|| &scene.bodies[i as usize].shape);
    let (sa, sb) = (spec(a), spec(b));
    let compound = |s: Option<&ShapeSpec>| matches!(s, Some(ShapeSpec::Compound { .. }));
    let sphere = |s: Option<&ShapeSpec>| matches!(s, Some(ShapeSpec::Sphere { .. }));
    if !compound(sa) && !compound(sb) && (sphere(sa) || sphere(sb)) {
        return Some(("sphere-anything: 1", 1));
    }
    if a == GROUND {
        let (t, q) = pose(scene, f, b);
        return match sb? {
            ShapeSpec::Compound { geoms } => {
                let mut total = 0;
                for g in geoms {
                    let (gt, gq) = pose_of(&g.pose);
                    total += plane_count(scene, &g.shape, t + q * gt, q * gq, band)?;
                }
                (total > 0).then_some(("compound-plane: sum of the geoms' rules", total))
            }
            shape @ ShapeSpec::Box { .. } => plane_count(scene, shape, t, q, band)
                .filter(|&n| n > 0)
                .map(|n| ("box-plane: min(corners below, 4)", n)),
            shape @ ShapeSpec::Capsule { .. } => plane_count(scene, shape, t, q, band)
                .filter(|&n| n > 0)
                .map(|n| ("capsule-plane: ends below", n)),
            _ => None,
        };
    }
    if let (
        Some(ShapeSpec::Capsule { a: a0, b: b0, .. }),
        Some(ShapeSpec::Capsule { a: a1, b: b1, .. }),
    ) = (sa, sb)
    {
        let axis = |i: i64, p: &[f64; 3], q: &[f64; 3]| {
            pose(scene, f, i).1 * (DVec3::from_array(*q) - DVec3::from_array(*p))
        };
        let (u, v) = (axis(a, a0, b0), axis(b, a1, b1));
        let sin = u.cross(v).length() / (u.length() * v.length());
        // Crossing: clearly outside our 0.6° "lying along" band (contact::PARALLEL_SIN).
        if sin > 0.02 {
            return Some(("capsule-capsule crossing: 1", 1));
        }
    }
    None
}

/// The contacts MuJoCo's plane colliders give a primitive at `(t, q)` against the
/// scene's ground (0 when apart): sphere 1, box `min(corners below, 4)`, capsule the
/// segment ends within the radius. `None` for a convex shape (no rule), without a
/// ground, or when a sphere, corner or end is within `band` of the plane.
fn plane_count(
    scene: &XcheckScene,
    shape: &ShapeSpec,
    t: DVec3,
    q: DQuat,
    band: f64,
) -> Option<u64> {
    let g = scene.ground.as_ref()?;
    let n = DVec3::from_array(g.normal);
    let (n, offset) = (n / n.length(), g.offset / n.length());
    let below = |points: &[DVec3], reach: f64| -> Option<u64> {
        let mut count = 0;
        for p in points {
            let d = n.dot(*p) - offset - reach;
            if d.abs() <= band {
                return None;
            }
            count += u64::from(d < 0.0);
        }
        Some(count)
    };
    match shape {
        ShapeSpec::Sphere { radius } => below(&[t], *radius),
        ShapeSpec::Box { half_extents } => {
            let h = DVec3::from_array(*half_extents);
            let corners: Vec<DVec3> = (0..8)
                .map(|i| {
                    let s = DVec3::new(
                        if i & 1 == 0 { -1.0 } else { 1.0 },
                        if i & 2 == 0 { -1.0 } else { 1.0 },
                        if i & 4 == 0 { -1.0 } else { 1.0 },
                    );
                    t + q * (s * h)
                })
                .collect();
            below(&corners, 0.0).map(|c| c.min(4))
        }
        ShapeSpec::Capsule { radius, a, b } => {
            let ends = [DVec3::from_array(*a), DVec3::from_array(*b)].map(|p| t + q * p);
            below(&ends, *radius)
        }
        ShapeSpec::Convex { .. } | ShapeSpec::Compound { .. } => None,
    }
}

/// A pair as our result and the reference's report it (`None`: not touching there).
type Sides<'a> = (Option<&'a TouchingPair>, Option<&'a TouchingPair>);

/// Compares our result with the reference's on `scene`:
///
/// 1. per frame the touching pair sets are equal, except pairs whose reference signed
///    distance (from the reference's `near` list) is within the band of 0;
/// 2. pairs both report have deepest signed distances within the depth tolerance;
/// 3. where [`count_rule`] has a rule, both counts equal the rule's;
/// 4. elsewhere count differences go to a histogram by pair type.
pub fn compare(
    scene: &XcheckScene,
    ours: &XcheckResult,
    reference: &XcheckResult,
    tol: &Tolerances,
) -> Comparison {
    let mut out = Comparison::default();
    if ours.frames.len() != reference.frames.len() || ours.frames.len() != scene.frames.len() {
        out.failures.push(format!(
            "frame counts differ: scene {}, ours {}, reference {}",
            scene.frames.len(),
            ours.frames.len(),
            reference.frames.len()
        ));
        return out;
    }
    let cutoff = reference.near_cutoff.unwrap_or(0.0);
    for (f, (o, r)) in ours.frames.iter().zip(&reference.frames).enumerate() {
        let key = |p: &TouchingPair| (p.a, p.b);
        let mut merged: BTreeMap<(i64, i64), Sides> = BTreeMap::new();
        for p in &o.pairs {
            merged.entry(key(p)).or_default().0 = Some(p);
        }
        for p in &r.pairs {
            merged.entry(key(p)).or_default().1 = Some(p);
        }
        let near: BTreeMap<(i64, i64), f64> = r.near.iter().map(|p| ((p.a, p.b), p.dist)).collect();
        for ((a, b), sides) in merged {
            let static_missing =
                (a == GROUND && scene.ground.is_none()) || (a == HFIELD && scene.hfield.is_none());
            if a < HFIELD || b < 0 || b as usize >= scene.bodies.len() || a >= b || static_missing {
                out.failures.push(format!(
                    "frame {f}: pair ({a}, {b}) is not a pair of this scene"
                ));
                continue;
            }
            let kind = pair_kind(scene, a, b);
            let scale = length_scale(scene, f, a, b);
            let band = tol.band_relative * scale + tol.band_absolute;
            match sides {
                (Some(po), Some(pr)) => {
                    out.common_pairs += 1;
                    let depth_tol = tol.depth_relative * scale
                        + tol.depth_absolute
                        + face_preference_slack(&kind) * pr.min_dist.abs();
                    let mut diff = (po.min_dist - pr.min_dist).abs();
                    if a == HFIELD && po.min_dist < pr.min_dist - depth_tol {
                        // MuJoCo separates a geom from one prism at a time, and near a
                        // prism's top edge sideways is cheaper than off the surface: its
                        // depth may be shallower than the surface's, never deeper.
                        out.prism_shallower += 1;
                        out.worst_prism_shallower = out.worst_prism_shallower.max(diff);
                        diff = 0.0;
                    }
                    out.worst_depth_ratio = out.worst_depth_ratio.max(diff / depth_tol);
                    if diff.is_nan() || diff > depth_tol {
                        out.failures.push(format!(
                            "frame {f} {kind} ({a}, {b}): deepest {} vs reference {} (tolerance {depth_tol:.2e})",
                            po.min_dist, pr.min_dist
                        ));
                    }
                    match count_rule(scene, f, a, b, band) {
                        Some((rule, n)) => {
                            *out.rule_checked.entry(rule.to_string()).or_default() += 1;
                            if po.contacts != n || pr.contacts != n {
                                out.failures.push(format!(
                                    "frame {f} {kind} ({a}, {b}): rule '{rule}' says {n}, ours {}, reference {}",
                                    po.contacts, pr.contacts
                                ));
                            }
                        }
                        None => {
                            let d = po.contacts as i64 - pr.contacts as i64;
                            *out.count_differences
                                .entry(kind)
                                .or_default()
                                .entry(d)
                                .or_default() += 1;
                        }
                    }
                }
                (po, _) => {
                    let who = if po.is_some() {
                        "ours only"
                    } else {
                        "reference only"
                    };
                    match near.get(&(a, b)) {
                        Some(d) if d.abs() <= band && band <= cutoff => out.excused_in_band += 1,
                        Some(d) => out.failures.push(format!(
                            "frame {f} {kind} ({a}, {b}): touching in {who}, reference signed distance {d:.3e} outside the band {band:.2e}"
                        )),
                        None => out.failures.push(format!(
                            "frame {f} {kind} ({a}, {b}): touching in {who}, reference signed distance beyond {cutoff:.1e}"
                        )),
                    }
                }
            }
        }
    }
    out
}
