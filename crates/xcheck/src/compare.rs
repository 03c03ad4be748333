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
    /// Pairs with a compound body judged geom pair by geom pair (their counts are
    /// checked there, not as a whole).
    pub compound_pairs: usize,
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
        if self.compound_pairs > 0 {
            let _ = writeln!(
                s,
                "  compound pairs judged geom pair by geom pair: {}",
                self.compound_pairs
            );
        }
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
    match kind.trim_start_matches("compound geoms ") {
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

/// One side of a pair for the counting rules: the ground, the heightfield, or one
/// primitive at its world pose (a primitive body, or one geom of a compound).
#[derive(Clone, Copy, Debug)]
pub enum Element<'a> {
    /// The ground half-space.
    Ground,
    /// The heightfield.
    HField,
    /// A primitive at a world translation and rotation.
    Geom(&'a ShapeSpec, DVec3, DQuat),
}

/// Geom `i` of body `b` in frame `f` (the body itself for a primitive body), or the
/// ground or heightfield for a negative `b`; `None` for a geom index the body lacks.
pub fn element(scene: &XcheckScene, f: usize, b: i64, i: u32) -> Option<Element<'_>> {
    match b {
        GROUND => return Some(Element::Ground),
        HFIELD => return Some(Element::HField),
        _ => {}
    }
    let (t, q) = pose(scene, f, b);
    match &scene.bodies.get(b as usize)?.shape {
        ShapeSpec::Compound { geoms } => {
            let g = geoms.get(i as usize)?;
            let (gt, gq) = pose_of(&g.pose);
            Some(Element::Geom(&g.shape, t + q * gt, q * gq))
        }
        shape => (i == 0).then_some(Element::Geom(shape, t, q)),
    }
}

/// The contact count MuJoCo's colliders give by rule for this body pair, `None` where
/// there is no rule (or the configuration is within `band` of switching between two
/// counts). Returns the rule's name with the count. A pair with a compound body has its
/// rules per geom pair ([`element_rule`]).
pub fn count_rule(
    scene: &XcheckScene,
    f: usize,
    a: i64,
    b: i64,
    band: f64,
) -> Option<(&'static str, u64)> {
    let compound =
        |i: i64| i >= 0 && matches!(scene.bodies[i as usize].shape, ShapeSpec::Compound { .. });
    if compound(a) || compound(b) {
        return None;
    }
    element_rule(
        scene,
        element(scene, f, a, 0)?,
        element(scene, f, b, 0)?,
        band,
    )
}

/// The count rule for two elements: sphere–anything 1 (heightfield excepted), box–plane
/// `min(corners below, 4)`, capsule–plane the segment ends within the radius,
/// capsule–capsule crossing 1. A heightfield pair has no rule: MuJoCo's heightfield
/// collider gives contacts per prism the geom meets, up to 50.
pub fn element_rule(
    scene: &XcheckScene,
    a: Element,
    b: Element,
    band: f64,
) -> Option<(&'static str, u64)> {
    use Element as E;
    match (a, b) {
        (E::HField, _) | (_, E::HField) => None,
        (_, E::Geom(ShapeSpec::Sphere { .. }, ..)) | (E::Geom(ShapeSpec::Sphere { .. }, ..), _) => {
            Some(("sphere-anything: 1", 1))
        }
        (E::Ground, E::Geom(shape @ ShapeSpec::Box { .. }, t, q)) => {
            plane_count(scene, shape, t, q, band)
                .filter(|&n| n > 0)
                .map(|n| ("box-plane: min(corners below, 4)", n))
        }
        (E::Ground, E::Geom(shape @ ShapeSpec::Capsule { .. }, t, q)) => {
            plane_count(scene, shape, t, q, band)
                .filter(|&n| n > 0)
                .map(|n| ("capsule-plane: ends below", n))
        }
        (
            E::Geom(ShapeSpec::Capsule { a: a0, b: b0, .. }, _, q0),
            E::Geom(ShapeSpec::Capsule { a: a1, b: b1, .. }, _, q1),
        ) => {
            let axis = |q: DQuat, p: &[f64; 3], r: &[f64; 3]| {
                q * (DVec3::from_array(*r) - DVec3::from_array(*p))
            };
            let (u, v) = (axis(q0, a0, b0), axis(q1, a1, b1));
            let sin = u.cross(v).length() / (u.length() * v.length());
            // Crossing: clearly outside our 0.6° "lying along" band (contact::PARALLEL_SIN).
            (sin > 0.02).then_some(("capsule-capsule crossing: 1", 1))
        }
        _ => None,
    }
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

/// The name of an element's type, as in [`pair_kind`].
fn element_kind(e: Element) -> &'static str {
    match e {
        Element::Ground => "plane",
        Element::HField => "hfield",
        Element::Geom(shape, ..) => shape.kind(),
    }
}

/// `(contacts, deepest signed distance)` of a pair in one result.
type Touch = (u64, f64);

/// A pair as our result and the reference's report it (`None`: not touching there).
type Sides<'a> = (Option<&'a TouchingPair>, Option<&'a TouchingPair>);

/// One pair (of bodies, or of two geoms of a compound pair) as both results see it.
struct Judged<'a> {
    /// `frame F KIND (a, b)` or `... (a.i, b.j)`, for the failure lines.
    label: String,
    /// The pair type, for the histogram and the depth slack.
    kind: String,
    /// Ours and the reference's (`None`: not touching there).
    sides: (Option<Touch>, Option<Touch>),
    /// The reference's signed distance when within its near cutoff.
    near: Option<f64>,
    /// Whether one side is the heightfield (one-sided depth).
    hfield: bool,
    /// The count rule, if any.
    rule: Option<(&'a str, u64)>,
    /// Whether depth and counts are judged at this level (a compound pair broken down
    /// by geom has them judged per geom pair).
    whole: bool,
}

/// Applies rules 1–4 to one pair at length scale `scale` (band, depth, rule, histogram).
fn judge(out: &mut Comparison, p: Judged, scale: f64, cutoff: f64, tol: &Tolerances) {
    let band = tol.band_relative * scale + tol.band_absolute;
    match p.sides {
        (Some(_), Some(_)) if !p.whole => {}
        (Some((co, dmo)), Some((cr, dmr))) => {
            let depth_tol = tol.depth_relative * scale
                + tol.depth_absolute
                + face_preference_slack(&p.kind) * dmr.abs();
            let mut diff = (dmo - dmr).abs();
            if p.hfield && dmo < dmr - depth_tol {
                // MuJoCo separates a geom from one prism at a time, and near a prism's
                // top edge sideways is cheaper than off the surface: its depth may be
                // shallower than the surface's, never deeper.
                out.prism_shallower += 1;
                out.worst_prism_shallower = out.worst_prism_shallower.max(diff);
                diff = 0.0;
            }
            out.worst_depth_ratio = out.worst_depth_ratio.max(diff / depth_tol);
            if diff.is_nan() || diff > depth_tol {
                out.failures.push(format!(
                    "{}: deepest {dmo} vs reference {dmr} (tolerance {depth_tol:.2e})",
                    p.label
                ));
            }
            match p.rule {
                Some((rule, n)) => {
                    *out.rule_checked.entry(rule.to_string()).or_default() += 1;
                    if co != n || cr != n {
                        out.failures.push(format!(
                            "{}: rule '{rule}' says {n}, ours {co}, reference {cr}",
                            p.label
                        ));
                    }
                }
                None => {
                    let d = co as i64 - cr as i64;
                    *out.count_differences
                        .entry(p.kind)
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
            match p.near {
                Some(d) if d.abs() <= band && band <= cutoff => out.excused_in_band += 1,
                Some(d) => out.failures.push(format!(
                    "{}: touching in {who}, reference signed distance {d:.3e} outside the band {band:.2e}",
                    p.label
                )),
                None => out.failures.push(format!(
                    "{}: touching in {who}, reference signed distance beyond {cutoff:.1e}",
                    p.label
                )),
            }
        }
    }
}

/// Compares our result with the reference's on `scene`:
///
/// 1. per frame the touching pair sets are equal, except pairs whose reference signed
///    distance (from the reference's `near` list) is within the band of 0;
/// 2. pairs both report have deepest signed distances within the depth tolerance
///    (heightfield pairs one-sided: see [`Comparison::prism_shallower`]);
/// 3. where [`count_rule`] has a rule, both counts equal the rule's;
/// 4. elsewhere count differences go to a histogram by pair type.
///
/// A pair with a compound body that both results break down by geom (`parts`) is also
/// judged per geom pair by the same four rules (band from `near_parts`, counts by
/// [`element_rule`]); its counts are checked there, not as a whole.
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
        type PartSides = (Option<Touch>, Option<Touch>);
        let mut parts: BTreeMap<(i64, i64), BTreeMap<(u32, u32), PartSides>> = BTreeMap::new();
        for p in &o.parts {
            let e = parts.entry((p.a, p.b)).or_default();
            e.entry((p.i, p.j)).or_default().0 = Some((p.contacts, p.min_dist));
        }
        for p in &r.parts {
            let e = parts.entry((p.a, p.b)).or_default();
            e.entry((p.i, p.j)).or_default().1 = Some((p.contacts, p.min_dist));
        }
        let near_parts: BTreeMap<(i64, u32, i64, u32), f64> = r
            .near_parts
            .iter()
            .map(|p| ((p.a, p.i, p.b, p.j), p.dist))
            .collect();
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
            let both = matches!(sides, (Some(_), Some(_)));
            out.common_pairs += usize::from(both);
            let by_parts = both
                && o.parts.iter().any(|p| (p.a, p.b) == (a, b))
                && r.parts.iter().any(|p| (p.a, p.b) == (a, b));
            let band = tol.band_relative * scale + tol.band_absolute;
            let touch = |p: Option<&TouchingPair>| p.map(|p| (p.contacts, p.min_dist));
            judge(
                &mut out,
                Judged {
                    label: format!("frame {f} {kind} ({a}, {b})"),
                    kind: kind.clone(),
                    sides: (touch(sides.0), touch(sides.1)),
                    near: near.get(&(a, b)).copied(),
                    hfield: a == HFIELD,
                    rule: count_rule(scene, f, a, b, band),
                    whole: !by_parts,
                },
                scale,
                cutoff,
                tol,
            );
            if !by_parts {
                continue;
            }
            out.compound_pairs += 1;
            for (&(i, j), &part_sides) in parts.get(&(a, b)).into_iter().flatten() {
                let (Some(ea), Some(eb)) = (element(scene, f, a, i), element(scene, f, b, j))
                else {
                    out.failures.push(format!(
                        "frame {f} {kind} ({a}.{i}, {b}.{j}): no such geoms"
                    ));
                    continue;
                };
                let (ka, kb) = (element_kind(ea), element_kind(eb));
                let (ka, kb) = if kind_rank(ka) > kind_rank(kb) {
                    (kb, ka)
                } else {
                    (ka, kb)
                };
                let part_kind = format!("compound geoms {ka}-{kb}");
                judge(
                    &mut out,
                    Judged {
                        label: format!("frame {f} {part_kind} ({a}.{i}, {b}.{j})"),
                        kind: part_kind,
                        sides: part_sides,
                        near: near_parts.get(&(a, i, b, j)).copied(),
                        hfield: a == HFIELD,
                        rule: element_rule(scene, ea, eb, band),
                        whole: true,
                    },
                    scale,
                    cutoff,
                    tol,
                );
            }
        }
    }
    out
}
