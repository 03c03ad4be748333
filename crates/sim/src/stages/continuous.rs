//! Continuous collision, as Box2D v3's continuous stage: after the substeps have moved
//! the bodies, each fast dynamic body (moving more than a fraction of its own size in
//! the step) is swept from its start pose to its end pose against the static bodies
//! (and the sleeping ones, which do not move); a bullet is swept against the moving
//! dynamic bodies too, each along its own motion. A body that would tunnel is put back
//! at its first time of impact, a little short of it, velocity kept: the next step's
//! speculative contact then stops it, rigidly, since the shapes are apart.

use crate::body::{shape_aabb, Body, BodyState};
use crate::scene::{BodyKind, ContinuousParams};
use glam::{Quat, Vec3, Vec3A};
use impact_broad::BroadPhase;
use impact_narrow::contact::Shape;
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
use impact_narrow::{Aabb, Pose};

/// How far short of the time of impact a body stops, as a fraction of its smallest size:
/// enough to leave the shapes apart (the time of impact leaves rounded shapes
/// overlapping by the slop, 0.5 % of the smaller size), so the next step's contact is
/// speculative and stops the body outright instead of softly.
const BACK_OFF: f32 = 0.01;

/// The body's smallest size (ball and capsule: the diameter; box and k-DOP: the thinnest
/// side of its local box) and its reach (the furthest surface point from its centre).
fn size_and_reach(body: &Body) -> (f32, f32) {
    match &body.shape {
        Shape::Sphere(s) => (2.0 * s.radius, s.center.length() + s.radius),
        Shape::Capsule(c) => (2.0 * c.radius, c.a.length().max(c.b.length()) + c.radius),
        Shape::Plane { .. } => (f32::INFINITY, 0.0),
        _ => (
            2.0 * body.local_half_extents.min_element(),
            body.local_half_extents.length(),
        ),
    }
}

/// The motion of body `i` over the step, from its start pose (still on the body) by the
/// step's state.
fn sweep_of(body: &Body, state: &BodyState) -> Sweep {
    let mut turn = state.dq;
    if turn.w < 0.0 {
        turn = -turn;
    }
    Sweep {
        local_center: Vec3::ZERO,
        start: body.pose,
        translation: state.dp.into(),
        rotation: turn.to_scaled_axis(),
    }
}

/// A box holding every pose of the sweep: the start and end boxes for a translation; the
/// reach around the centre's path when the body also turns.
fn swept_aabb(body: &Body, sweep: &Sweep, reach: f32) -> Aabb {
    let end = sweep.pose_at(1.0);
    if sweep.rotation == Vec3::ZERO {
        let a = body.aabb(0.0);
        let b = shape_aabb(&body.shape, body.local_half_extents, &end, 0.0);
        return a.merged(&b);
    }
    let (c0, c1) = (sweep.start.translation, end.translation);
    Aabb {
        min: c0.min(c1) - Vec3::splat(reach),
        max: c0.max(c1) + Vec3::splat(reach),
    }
}

fn boxes_overlap(a: &Aabb, b: &Aabb) -> bool {
    a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

/// Sweeps the fast awake bodies and, where one would tunnel, moves its step's state back
/// to its time of impact (before the states are scattered to the bodies).
pub(crate) fn continuous(
    bodies: &[Body],
    states: &mut [BodyState],
    awake: &[u32],
    broad: &dyn BroadPhase,
    planes: &[u32],
    params: &ContinuousParams,
) {
    for &i in awake {
        let body = &bodies[i as usize];
        let state = states[i as usize];
        let (size, reach) = size_and_reach(body);
        let sweep = sweep_of(body, &state);
        let motion = sweep.translation.length() + sweep.rotation.length() * reach;
        // Compounds, meshes and heightfields have no time of impact yet: their
        // speculative contacts alone hold them.
        if body.complex.is_some() || !(body.bullet || motion > params.threshold * size) {
            continue;
        }
        let swept = swept_aabb(body, &sweep, reach);
        let mut best = 1.0f32;
        let cast = |other: &Body, other_sweep: Sweep, best: &mut f32| {
            if other.complex.is_some() {
                return;
            }
            let options = ToiOptions {
                t_max: *best,
                ..ToiOptions::default()
            };
            let toi = time_of_impact(&body.shape, &sweep, &other.shape, &other_sweep, options);
            // A failed cast still proves the shapes apart up to its `t`; at t = 0 they
            // touch already and the contact solver has them.
            let counts = matches!(toi.state, ToiState::Hit | ToiState::Failed(_));
            if counts && 0.0 < toi.t && toi.t < *best {
                *best = toi.t;
            }
        };
        for &p in planes {
            cast(&bodies[p as usize], Sweep::still(Pose::IDENTITY), &mut best);
        }
        // What does not move this step: static bodies, and for a bullet sleeping ones.
        broad.aabb_traverse(&swept, &mut |j| {
            let other = &bodies[j as usize];
            let still = other.kind == BodyKind::Static || (body.bullet && other.sleeping);
            if j != i && other.alive && still && !matches!(other.shape, Shape::Plane { .. }) {
                cast(other, Sweep::still(other.pose), &mut best);
            }
        });
        // A bullet against every other moving body whose sweep may meet its own.
        if body.bullet {
            for &j in awake {
                let other = &bodies[j as usize];
                if j == i {
                    continue;
                }
                let other_sweep = sweep_of(other, &states[j as usize]);
                let (_, other_reach) = size_and_reach(other);
                if boxes_overlap(&swept, &swept_aabb(other, &other_sweep, other_reach)) {
                    cast(other, other_sweep, &mut best);
                }
            }
        }
        if best < 1.0 {
            let back = if motion > 0.0 {
                BACK_OFF * size / motion
            } else {
                0.0
            };
            let stop = sweep.pose_at((best - back).max(0.0));
            let s = &mut states[i as usize];
            s.dp = Vec3A::from(stop.translation - body.pose.translation);
            s.dq = stop.rotation * body.pose.rotation.inverse();
            debug_assert!(s.dq.is_finite() && s.dq != Quat::from_xyzw(0.0, 0.0, 0.0, 0.0));
        }
    }
}
