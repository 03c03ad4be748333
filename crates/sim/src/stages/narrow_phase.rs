use crate::body::{Body, BodyId};
use crate::contacts::{
    Anchor, CachedFriction, CachedImpulse, ContactEvent, ContactEventKind, ContactPair, Frozen,
};
use crate::pipeline::StepReport;
use crate::WorldConfig;
use glam::Vec3;
use impact_accel::contact::PartContact;
use impact_broad::Pair;
use impact_narrow::contact::{ContactPoint, Manifold};

/// Computes the manifold of every candidate pair that has an awake body, keeps the last
/// manifold of pairs whose bodies are all asleep or static, recycles the manifold of
/// pairs that barely moved since it was computed (see [`recyclable`]), carries impulses
/// over by feature id, and records begin/end events.
///
/// `pairs` and `previous` are both sorted by pair, so matching them is a merge, not a
/// hash lookup: the order of everything downstream is the order of the pairs.
pub(crate) fn narrow_phase(
    bodies: &[Body],
    pairs: &[Pair],
    previous: &[ContactPair],
    out: NarrowOut<'_>,
    cfg: &WorldConfig,
    report: &mut StepReport,
) {
    let NarrowOut {
        contacts,
        events,
        scratch,
    } = out;
    contacts.clear();
    report.candidate_pairs = pairs.len();
    let kept = pairs.len().min(crate::pipeline::pair_limit(bodies.len()));
    report.pairs_over_limit = pairs.len() - kept;
    // A pair of bodies has one entry in `previous` per manifold (several where a body
    // is a mesh, heightfield or compound), consecutive.
    let mut at = 0;
    for &pair in &pairs[..kept] {
        // Pairs that were in contact but are no longer candidates have ended.
        while at < previous.len() && previous[at].pair < pair {
            let run = run_at(previous, at);
            if run[0].in_contact {
                events.push(event(ContactEventKind::End, &run[0], bodies));
            }
            at += run.len();
        }
        let before: &[ContactPair] = if at < previous.len() && previous[at].pair == pair {
            run_at(previous, at)
        } else {
            &[]
        };
        at += before.len();
        let (a, b) = (&bodies[pair.lo as usize], &bodies[pair.hi as usize]);
        // Every branch pushes its result straight into `contacts`: a pair is a few
        // hundred bytes, and a pyramid has 13,000 of them to carry over each step.
        let start = contacts.len();
        let mut kept = false;
        if before
            .first()
            .is_some_and(|first| recyclable(first, a, b, cfg.recycle_distance))
        {
            for p in before {
                contacts.push(p.clone());
                refresh(contacts.last_mut().unwrap(), a, b);
            }
        } else if a.is_moving() || b.is_moving() {
            if a.complex.is_some() || b.complex.is_some() {
                complex_pairs(pair, a, b, before, cfg, scratch, contacts);
            } else if let Some(manifold) =
                crate::adapter::manifold(&a.shape, &a.pose, &b.shape, &b.pose, cfg)
                    .filter(|m| !m.points.is_empty())
            {
                contacts.push(fresh(pair, [0, 0], manifold, before.first(), a, b));
            }
        } else {
            // Nothing here moved since the manifolds were made: keep them as they were.
            contacts.extend_from_slice(before);
            kept = true;
        }
        // Events are per pair of bodies: every entry of a pair shares its state.
        let was = before.first().is_some_and(|p| p.in_contact);
        if contacts.len() == start {
            if was {
                events.push(event(ContactEventKind::End, &before[0], bodies));
            }
            continue;
        }
        let entries = &mut contacts[start..];
        let touching = entries.iter().any(|c| c.touching);
        for c in entries.iter_mut() {
            c.step_impulse = 0.0;
            c.was_in_contact = was;
            c.kept = kept;
            c.in_contact = touching || (kept && was);
            for p in &c.manifold.points {
                if p.distance <= 0.0 {
                    report.contact_points += 1;
                    report.max_penetration = report.max_penetration.max(-p.distance);
                }
            }
        }
        if touching {
            report.touching_pairs += 1;
        }
    }
    while at < previous.len() {
        let run = run_at(previous, at);
        if run[0].in_contact {
            events.push(event(ContactEventKind::End, &run[0], bodies));
        }
        at += run.len();
    }
}

/// Where the narrow phase writes: the step's contacts, its events, and the buffer a
/// complex pair's manifolds pass through.
pub(crate) struct NarrowOut<'a> {
    pub contacts: &'a mut Vec<ContactPair>,
    pub events: &'a mut Vec<ContactEvent>,
    pub scratch: &'a mut Scratch,
}

/// The buffers a complex pair's contacts pass through, kept by the world so that steps
/// allocate nothing once they have grown.
pub(crate) struct Scratch {
    /// The part contacts of one pair.
    pub parts: Vec<PartContact>,
    /// The triangles under one shape's box.
    pub candidates: Vec<u32>,
}

impl Default for Scratch {
    /// Room for what a body meets on a surface of ordinary tessellation (the count of
    /// triangles under a box changes as the body moves over the cells, and would
    /// otherwise grow the buffers long after the scene has settled).
    fn default() -> Self {
        Scratch {
            parts: Vec::with_capacity(64),
            candidates: Vec::with_capacity(256),
        }
    }
}

/// The entries of the pair at `contacts[at]`: it and the ones after it of the same
/// pair.
#[inline]
pub(crate) fn run_at(contacts: &[ContactPair], at: usize) -> &[ContactPair] {
    let pair = contacts[at].pair;
    let len = contacts[at..].iter().take_while(|c| c.pair == pair).count();
    &contacts[at..at + len]
}

/// The part index a manifold merged over a surface's triangles has on the surface's
/// side.
const SURFACE: u32 = u32::MAX;

/// Normals closer than this cosine (about 4°) merge into one manifold: the triangles a
/// body rests on across a gently curved or flat surface give one set of four points, as
/// a single face would.
const MERGE_COS: f32 = 0.9975;

/// The manifolds of a pair with a mesh, heightfield or compound, each a new entry of
/// `contacts`. A primitive (or compound child) against a surface has one manifold per
/// direction: its triangles' manifolds with nearly the same normal merge, their points'
/// feature ids folded with the triangle's so that each stays distinct and stable. A
/// compound's children keep one manifold per pair of parts.
fn complex_pairs(
    pair: Pair,
    a: &Body,
    b: &Body,
    before: &[ContactPair],
    cfg: &WorldConfig,
    scratch: &mut Scratch,
    contacts: &mut Vec<ContactPair>,
) {
    use impact_accel::contact::{Collider, ContactOptions};
    // A surface is thin: a body falling fast enough to cross more than the margin in
    // one step would meet it already deeper than its own size, and be pushed through.
    // The margin therefore grows by how far the pair can close in the next step (the
    // solver treats points apart as speculative: it lets the gap close, no more).
    let reach = |body: &Body| {
        if body.is_moving() {
            body.velocity.length()
                + body.angular_velocity.length() * body.local_half_extents.length()
        } else {
            0.0
        }
    };
    let options = ContactOptions {
        margin: cfg.margin + cfg.dt * (reach(a) + reach(b)),
        internal_edges: true,
    };
    crate::adapter::part_contacts(a, b, &options, &mut scratch.candidates, &mut scratch.parts);
    let surface = |c: &Collider| matches!(c, Collider::Mesh(_) | Collider::HeightField(_));
    let (surface_a, surface_b) = (surface(&a.collider()), surface(&b.collider()));
    let start = contacts.len();
    for part in scratch.parts.drain(..) {
        let (parts, fold) = if surface_b {
            ([part.part_a, SURFACE], part.part_b)
        } else if surface_a {
            ([SURFACE, part.part_b], part.part_a)
        } else {
            ([part.part_a, part.part_b], 0)
        };
        let mut m = part.manifold;
        if fold != 0 {
            for p in &mut m.points {
                p.feature ^= fold.wrapping_mul(0x9E37_79B9);
            }
        }
        let same = contacts[start..].iter_mut().find(|c| {
            c.parts == parts
                && (surface_a || surface_b)
                && c.manifold.normal.dot(m.normal) > MERGE_COS
        });
        match same {
            Some(c) => {
                for p in m.points {
                    if c.manifold.points.len() == c.manifold.points.inline_size() {
                        c.manifold.reduce_in_place();
                    }
                    c.manifold.points.push(p);
                }
            }
            None => contacts.push(ContactPair::new(pair, parts, m)),
        }
    }
    for c in &mut contacts[start..] {
        if cfg.reduce_contacts {
            c.manifold.reduce_in_place();
        }
        // The entry of the last step with the same parts and the nearest normal.
        let n = c.manifold.normal;
        let previous = before.iter().filter(|p| p.parts == c.parts).max_by(|p, q| {
            p.manifold
                .normal
                .dot(n)
                .total_cmp(&q.manifold.normal.dot(n))
        });
        let manifold = std::mem::take(&mut c.manifold);
        *c = fresh(pair, c.parts, manifold, previous, a, b);
    }
}

/// The Begin and End events of the pairs that still have a manifold, once the step's
/// impulses are known: a pair is in contact when it touches, when the solver pushed it
/// this step (a speculative contact that stopped a fast body before it touched: the
/// impact's impulse is in this step's event), or when it rests unchanged asleep.
pub(crate) fn contact_events(
    contacts: &mut [ContactPair],
    bodies: &[Body],
    events: &mut Vec<ContactEvent>,
) {
    let mut at = 0;
    while at < contacts.len() {
        let len = run_at(contacts, at).len();
        let run = &mut contacts[at..at + len];
        at += len;
        let touched =
            |c: &ContactPair| c.touching || c.step_impulse > 0.0 || (c.kept && c.was_in_contact);
        let is = run.iter().any(touched);
        let was = run[0].was_in_contact;
        for c in run.iter_mut() {
            c.in_contact = is;
        }
        let kind = match (was, is) {
            (false, true) => ContactEventKind::Begin,
            (true, false) => ContactEventKind::End,
            _ => continue,
        };
        // The event of a pair with several manifolds names the deepest one.
        let deepest = run
            .iter()
            .min_by(|p, q| {
                let d = |c: &ContactPair| c.manifold.deepest().unwrap_or(f32::INFINITY);
                d(p).total_cmp(&d(q))
            })
            .unwrap_or(&run[0]);
        let mut e = event(kind, deepest, bodies);
        e.normal_impulse = run.iter().map(|c| c.step_impulse).sum();
        events.push(e);
    }
}

/// The event of a pair of live bodies (a removed body's pairs end in `remove_body`).
fn event(kind: ContactEventKind, c: &ContactPair, bodies: &[Body]) -> ContactEvent {
    let handle = |i: u32| BodyId::new(i, bodies[i as usize].generation);
    ContactEvent::new(kind, handle(c.pair.lo), handle(c.pair.hi), &c.manifold)
}

/// Whether `before`'s manifold still describes the pair: no point of either body moved
/// more than `limit` (capped at a twentieth of the smaller body, so small bodies stay
/// exact) relative to the other since the manifold was computed, and neither body turned
/// more than about 11° (the normal and lever arms are world vectors).
///
/// Why recycle: a resting stack's manifolds do not change, and recomputing them every
/// step costs a third of the step. Why it also steadies tall stacks: lever arms
/// re-derived every step from a slightly leaning body feed the lean back into the
/// torque of the large warm-started impulses, a pump that topples a 60-cube column;
/// frozen arms make that torque independent of the lean. Rapier 0.36 does the same
/// (contact recycling with anchor freezing).
fn recyclable(before: &ContactPair, a: &Body, b: &Body, limit: f32) -> bool {
    // Only the solver's four points have anchors: a raw manifold with more (contact
    // reduction off, for measuring it) is computed again.
    if limit <= 0.0 || before.manifold.points.len() > before.anchors.len() {
        return false;
    }
    let (ea, eb) = (recycle_extent(a), recycle_extent(b));
    // A static surface's extent is zero: only the other body's points matter.
    let smaller = if ea == 0.0 || eb == 0.0 {
        ea.max(eb)
    } else {
        ea.min(eb)
    };
    let limit = limit.min(0.05 * smaller);
    let f = &before.frozen;
    let relative = a.pose.inverse().mul_pose(&b.pose);
    let turn = relative.rotation * f.relative.rotation.inverse();
    // |xyz| of a unit quaternion is sin(θ/2): the chord a point at distance `extent`
    // from the origin sweeps is 2 sin(θ/2) extent.
    let drift = (relative.translation - f.relative.translation).length()
        + 2.0 * Vec3::new(turn.x, turn.y, turn.z).length() * ea.max(eb);
    // cos θ from the quaternion dot cos(θ/2); 0.98 is about 11.5°.
    let cos = |q0: glam::Quat, q1: glam::Quat| 2.0 * q0.dot(q1).powi(2) - 1.0;
    drift <= limit
        && cos(f.rotation_a, a.pose.rotation) > 0.98
        && cos(f.rotation_b, b.pose.rotation) > 0.98
}

/// How far a body's points reach from its origin, for [`recyclable`]: zero for the
/// static surfaces (plane, mesh, heightfield), which never turn, so that a body resting
/// on a terrain is judged by its own size, not by the terrain's.
fn recycle_extent(body: &Body) -> f32 {
    match &body.complex {
        Some(c) if !c.movable() => 0.0,
        _ => body.local_half_extents.length(),
    }
}

/// A pair for a newly computed manifold: impulses carried over from `before` by feature
/// id, each point pinned to both bodies.
fn fresh(
    pair: Pair,
    parts: [u32; 2],
    manifold: Manifold,
    before: Option<&ContactPair>,
    a: &Body,
    b: &Body,
) -> ContactPair {
    let mut impulses = [CachedImpulse::default(); 4];
    let friction = before.map_or(CachedFriction::default(), |b| b.friction);
    if let Some(before) = before {
        for (slot, point) in impulses.iter_mut().zip(&manifold.points) {
            if let Some(k) = matching_point(&before.manifold, point) {
                *slot = before.impulses[k];
            }
        }
    }
    let touching = manifold.points.iter().any(|p| p.distance <= 0.0);
    let n = manifold.normal;
    let mut anchors = [Anchor::default(); 4];
    for (anchor, p) in anchors.iter_mut().zip(&manifold.points) {
        let half = 0.5 * p.distance * n;
        *anchor = Anchor {
            local_a: a.pose.inverse_transform_point(p.point - half),
            local_b: b.pose.inverse_transform_point(p.point + half),
            arm_a: p.point - a.pose.translation,
            arm_b: p.point - b.pose.translation,
        };
    }
    ContactPair {
        pair,
        parts,
        manifold,
        impulses,
        friction,
        anchors,
        frozen: Frozen {
            relative: a.pose.inverse().mul_pose(&b.pose),
            rotation_a: a.pose.rotation,
            rotation_b: b.pose.rotation,
        },
        touching,
        in_contact: touching,
        was_in_contact: false,
        kept: false,
        step_impulse: 0.0,
    }
}

/// A recycled pair: each point's separation (and position) read again from its anchors
/// at the bodies' current poses; normal, lever arms, features and impulses as they were.
fn refresh(c: &mut ContactPair, a: &Body, b: &Body) {
    let n = c.manifold.normal;
    for (p, anchor) in c.manifold.points.iter_mut().zip(&c.anchors) {
        let pa = a.pose.transform_point(anchor.local_a);
        let pb = b.pose.transform_point(anchor.local_b);
        p.distance = (pb - pa).dot(n);
        p.point = 0.5 * (pa + pb);
    }
    c.touching = c.manifold.points.iter().any(|p| p.distance <= 0.0);
}

/// How far a point may have moved since the last step and still inherit its impulse
/// when its feature id changed, metres. Box–box manifolds switch reference face when
/// two faces are nearly parallel (every resting stack), which renames every point while
/// the points themselves stay put; without this fallback each switch would start the
/// stack's impulses from zero.
const REMATCH_DISTANCE: f32 = 0.05;

/// The old point with the same feature id, else the nearest old point within
/// [`REMATCH_DISTANCE`] (ties to the first, so the choice is deterministic).
fn matching_point(before: &Manifold, point: &ContactPoint) -> Option<usize> {
    let old = &before.points[..before.points.len().min(4)];
    if let Some(k) = old.iter().position(|q| q.feature == point.feature) {
        return Some(k);
    }
    let mut best = None;
    let mut best_d2 = REMATCH_DISTANCE * REMATCH_DISTANCE;
    for (k, q) in old.iter().enumerate() {
        let d2 = q.point.distance_squared(point.point);
        if d2 < best_d2 {
            best_d2 = d2;
            best = Some(k);
        }
    }
    best
}
