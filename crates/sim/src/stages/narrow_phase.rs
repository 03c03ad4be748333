use crate::body::{Body, BodyId};
use crate::contacts::{
    Anchor, CachedFriction, CachedImpulse, ContactEvent, ContactEventKind, ContactPair, Frozen,
};
use crate::pipeline::StepReport;
use crate::WorldConfig;
use glam::Vec3;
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
    contacts: &mut Vec<ContactPair>,
    events: &mut Vec<ContactEvent>,
    cfg: &WorldConfig,
    report: &mut StepReport,
) {
    contacts.clear();
    report.candidate_pairs = pairs.len();
    let kept = pairs.len().min(crate::pipeline::pair_limit(bodies.len()));
    report.pairs_over_limit = pairs.len() - kept;
    let mut old = previous.iter().peekable();
    for &pair in &pairs[..kept] {
        // Pairs that were in contact but are no longer candidates have ended.
        while let Some(p) = old.next_if(|p| p.pair < pair) {
            if p.in_contact {
                events.push(event(ContactEventKind::End, p, bodies));
            }
        }
        let before = old.next_if(|p| p.pair == pair);
        let (a, b) = (&bodies[pair.lo as usize], &bodies[pair.hi as usize]);
        // Every branch pushes its result straight into `contacts`: a pair is a few
        // hundred bytes, and a pyramid has 13,000 of them to carry over each step.
        let mut kept = false;
        let pushed = if let Some(before) =
            before.filter(|before| recyclable(before, a, b, cfg.recycle_distance))
        {
            contacts.push(before.clone());
            refresh(contacts.last_mut().unwrap(), a, b);
            true
        } else if a.is_moving() || b.is_moving() {
            match crate::adapter::manifold(&a.shape, &a.pose, &b.shape, &b.pose, cfg) {
                Some(manifold) if !manifold.points.is_empty() => {
                    contacts.push(fresh(pair, manifold, before, a, b));
                    true
                }
                _ => false,
            }
        } else if let Some(before) = before {
            // Nothing here moved since the manifold was made: keep it as it was.
            contacts.push(before.clone());
            kept = true;
            true
        } else {
            false
        };
        let was = before.is_some_and(|p| p.in_contact);
        if !pushed {
            if was {
                events.push(event(ContactEventKind::End, before.expect("was"), bodies));
            }
            continue;
        }
        let c = contacts.last_mut().expect("pushed");
        c.step_impulse = 0.0;
        c.was_in_contact = was;
        c.kept = kept;
        c.in_contact = c.touching || (kept && was);
        {
            if c.touching {
                report.touching_pairs += 1;
            }
            for p in &c.manifold.points {
                if p.distance <= 0.0 {
                    report.contact_points += 1;
                    report.max_penetration = report.max_penetration.max(-p.distance);
                }
            }
        }
    }
    for p in old {
        if p.in_contact {
            events.push(event(ContactEventKind::End, p, bodies));
        }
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
    for c in contacts {
        let is = c.touching || c.step_impulse > 0.0 || (c.kept && c.was_in_contact);
        c.in_contact = is;
        let kind = match (c.was_in_contact, is) {
            (false, true) => ContactEventKind::Begin,
            (true, false) => ContactEventKind::End,
            _ => continue,
        };
        let mut e = event(kind, c, bodies);
        e.normal_impulse = c.step_impulse;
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
    let (ea, eb) = (a.local_half_extents.length(), b.local_half_extents.length());
    // A plane's extent is zero: it is static and only the other body's points matter.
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

/// A pair for a newly computed manifold: impulses carried over from `before` by feature
/// id, each point pinned to both bodies.
fn fresh(
    pair: Pair,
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
