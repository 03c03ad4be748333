//! Contact pairs kept from step to step, and the begin/end events.

use crate::body::BodyId;
use glam::{Quat, Vec3};
use impact_broad::Pair;
use impact_narrow::contact::Manifold;
use impact_narrow::Pose;

/// The normal impulse a manifold point ended the last step with, for warm starting.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CachedImpulse {
    /// Accumulated normal impulse, N·s.
    pub normal: f32,
}

/// The friction impulses a manifold ended the last step with, for warm starting.
/// Friction acts once per manifold (at the points' centre, plus a twist about the
/// normal), so it carries over by pair, not by point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CachedFriction {
    /// Accumulated friction impulse as a world vector (the tangent basis may change
    /// between steps; the vector does not).
    pub tangent: Vec3,
    /// Accumulated twist impulse about the normal, N·m·s.
    pub twist: f32,
}

/// A manifold point pinned to both bodies at the pair's last full narrow-phase update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Anchor {
    /// The point on a's surface, in a's frame: it rides with a while the pair is
    /// recycled, so separations still follow the bodies.
    pub local_a: Vec3,
    /// The point on b's surface, in b's frame.
    pub local_b: Vec3,
    /// The solver's lever arms (contact point minus each centre of mass, world frame),
    /// frozen at the update.
    pub arm_a: Vec3,
    pub arm_b: Vec3,
}

/// The configuration a pair's manifold was computed at, to tell how far the pair has
/// moved since.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frozen {
    /// b's pose in a's frame.
    pub relative: Pose,
    /// Each body's world orientation: the normal and lever arms are world vectors, so
    /// a pair turning rigidly as a whole also invalidates them.
    pub rotation_a: Quat,
    pub rotation_b: Quat,
}

/// A pair with a non-empty manifold.
#[derive(Clone, Debug)]
pub(crate) struct ContactPair {
    pub pair: Pair,
    /// The parts of each body the manifold is between (a compound child, or the
    /// surface of a mesh or heightfield); `[0, 0]` for two primitives. A pair of bodies
    /// has one entry per manifold, consecutive, all sharing the pair's event state.
    pub parts: [u32; 2],
    /// Reduced manifold (at most 4 points), normal from `pair.lo` to `pair.hi`.
    pub manifold: Manifold,
    /// Normal impulses aligned with `manifold.points`.
    pub impulses: [CachedImpulse; 4],
    /// The manifold's friction impulses.
    pub friction: CachedFriction,
    /// The points pinned to the bodies, aligned with `manifold.points`.
    pub anchors: [Anchor; 4],
    /// Where the manifold was computed.
    pub frozen: Frozen,
    /// Whether a point is at or below zero distance.
    pub touching: bool,
    /// Whether the pair counts as in contact for events: touching, pushed by the solver
    /// this step, or asleep unchanged in contact (see `stages::contact_events`).
    pub in_contact: bool,
    /// `in_contact` of the step before.
    pub was_in_contact: bool,
    /// Whether the manifold was kept unchanged (no body of the pair moved).
    pub kept: bool,
    /// The normal impulse the solver applied to the pair over the step, N·s: the sum over
    /// substeps of the points' accumulated impulses, plus restitution's.
    pub step_impulse: f32,
}

impl ContactPair {
    /// A pair holding only its manifold, before [`fresh`](crate::stages) fills it in.
    pub(crate) fn new(pair: Pair, parts: [u32; 2], manifold: Manifold) -> ContactPair {
        ContactPair {
            pair,
            parts,
            manifold,
            impulses: [CachedImpulse::default(); 4],
            friction: CachedFriction::default(),
            anchors: [Anchor::default(); 4],
            frozen: Frozen {
                relative: Pose::IDENTITY,
                rotation_a: Quat::IDENTITY,
                rotation_b: Quat::IDENTITY,
            },
            touching: false,
            in_contact: false,
            was_in_contact: false,
            kept: false,
            step_impulse: 0.0,
        }
    }
}

/// Whether a contact began or ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactEventKind {
    /// The pair started touching in this step.
    Begin,
    /// The pair stopped touching (or a body was removed).
    End,
}

/// A contact that began or ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEvent {
    /// Begin or end.
    pub kind: ContactEventKind,
    /// The body with the smaller slot index.
    pub a: BodyId,
    /// The body with the larger slot index.
    pub b: BodyId,
    /// The manifold's normal, unit, from `a` to `b` (for an End event, the last one the
    /// pair had).
    pub normal: Vec3,
    /// The manifold's deepest point, world frame (for an End event, the last one).
    pub point: Vec3,
    /// Penetration at `point`, metres (> 0 when overlapping).
    pub depth: f32,
    /// The normal impulse the pair's contact carried through the step, N·s (0 for a
    /// pair no longer in contact, for sensors, and without the contact effect): to size
    /// a sound or damage.
    pub normal_impulse: f32,
}

impl ContactEvent {
    pub(crate) fn new(kind: ContactEventKind, a: BodyId, b: BodyId, m: &Manifold) -> ContactEvent {
        let deepest = m
            .points
            .iter()
            .min_by(|p, q| p.distance.total_cmp(&q.distance));
        ContactEvent {
            kind,
            a,
            b,
            normal: m.normal,
            point: deepest.map_or(Vec3::ZERO, |p| p.point),
            depth: deepest.map_or(0.0, |p| -p.distance),
            normal_impulse: 0.0,
        }
    }
}
