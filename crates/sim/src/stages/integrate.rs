use crate::body::{Body, BodyState};
use crate::pipeline::Effects;
use crate::scene::BodyKind;
use glam::{Quat, Vec3, Vec3A};

/// Copies the awake dynamic and the kinematic bodies into the step's state array
/// (static and sleeping bodies get a fixed state) and lists them. A dynamic body's
/// accumulated force and torque enter as the impulse of the whole step; a kinematic
/// body with a target gets the velocities that reach it in `dt`. Not a stage: the
/// bookkeeping every step needs whatever its pipeline.
pub(crate) fn gather_states(
    bodies: &mut [Body],
    states: &mut Vec<BodyState>,
    awake: &mut Vec<u32>,
    kinematic: &mut Vec<u32>,
    dt: f32,
) {
    states.resize(bodies.len(), BodyState::FIXED);
    awake.clear();
    kinematic.clear();
    for (i, (body, state)) in bodies.iter_mut().zip(states.iter_mut()).enumerate() {
        if body.is_awake_dynamic() {
            let (mut v, mut w) = (body.velocity, body.angular_velocity);
            // Only when pushed: adding a zero impulse would turn a -0.0 into 0.0 and
            // change a recorded pose's bits.
            if body.force != Vec3::ZERO || body.torque != Vec3::ZERO {
                v += body.force * (body.inv_mass * dt);
                w += body.inv_inertia_world() * (body.torque * dt);
            }
            *state = BodyState {
                v: v.into(),
                w: w.into(),
                dp: Vec3A::ZERO,
                dq: Quat::IDENTITY,
                inv_mass: body.inv_mass,
                inv_i: body.inv_inertia_world().into(),
            };
            awake.push(i as u32);
        } else if body.alive && body.kind == BodyKind::Kinematic {
            if let Some(target) = body.target {
                body.velocity = (target.translation - body.pose.translation) / dt;
                let mut turn = target.rotation * body.pose.rotation.inverse();
                if turn.w < 0.0 {
                    turn = -turn;
                }
                let (axis, angle) = turn.to_axis_angle();
                body.angular_velocity = axis * (angle / dt);
            }
            *state = BodyState {
                v: body.velocity.into(),
                w: body.angular_velocity.into(),
                ..BodyState::FIXED
            };
            kinematic.push(i as u32);
        } else {
            *state = BodyState::FIXED;
        }
    }
}

/// Gravity and damping over one substep of length `h`. Damping is the implicit
/// `v / (1 + h c)`, unconditionally stable; with a rate of zero it multiplies by exactly
/// one, and gravity of zero adds exactly zero, so a zero effect changes no bit.
pub(crate) fn integrate_velocities(
    states: &mut [BodyState],
    awake: &[u32],
    h: f32,
    effects: &Effects,
) {
    let dv = effects.gravity.map(|g| Vec3A::from(g * h));
    let damping = effects
        .damping
        .map(|d| (1.0 / (1.0 + h * d.linear), 1.0 / (1.0 + h * d.angular)));
    for &i in awake {
        let s = &mut states[i as usize];
        if let Some(dv) = dv {
            s.v += dv;
        }
        if let Some((linear, angular)) = damping {
            s.v *= linear;
            s.w *= angular;
        }
    }
}

/// Moves each awake body by its velocity over one substep. The rotation since the step
/// began is integrated as `dq += h/2 (0, w) dq` and renormalised every substep, so its
/// length stays within rounding of one however long a body spins.
pub(crate) fn integrate_positions(states: &mut [BodyState], awake: &[u32], h: f32) {
    for &i in awake {
        let s = &mut states[i as usize];
        s.dp += s.v * h;
        let spin = Quat::from_xyzw(s.w.x, s.w.y, s.w.z, 0.0) * s.dq;
        s.dq = (s.dq + spin * (0.5 * h)).normalize();
    }
}

/// The first listed body whose state the step made NaN or infinite: its index, which
/// of its numbers (`"linear velocity"`, `"angular velocity"`, `"position"`,
/// `"rotation"`) and the offending component. Checked before anything is written back,
/// so that a failed step changes no body.
pub(crate) fn first_non_finite(
    bodies: &[Body],
    states: &[BodyState],
    list: &[u32],
) -> Option<(u32, &'static str, f32)> {
    let bad = |v: Vec3A| v.to_array().into_iter().find(|x| !x.is_finite());
    for &i in list {
        let (body, s) = (&bodies[i as usize], &states[i as usize]);
        let position = Vec3A::from(body.pose.translation) + s.dp;
        let rotation = Vec3A::new(s.dq.x, s.dq.y, s.dq.z) + Vec3A::splat(s.dq.w);
        // One test on the sum in the common case: a sum of finite numbers that
        // overflows is caught too, and then each part is looked at.
        if (s.v + s.w + position + rotation).is_finite() {
            continue;
        }
        for (field, v) in [
            ("linear velocity", s.v),
            ("angular velocity", s.w),
            ("position", position),
        ] {
            if let Some(x) = bad(v) {
                return Some((i, field, x));
            }
        }
        if let Some(x) = s.dq.to_array().into_iter().find(|x| !x.is_finite()) {
            return Some((i, "rotation", x));
        }
    }
    None
}

/// Writes the step's motion back into the awake bodies and clears the forces and
/// torques the step applied.
pub(crate) fn scatter_states(bodies: &mut [Body], states: &[BodyState], awake: &[u32]) {
    for &i in awake {
        let (body, s) = (&mut bodies[i as usize], &states[i as usize]);
        body.pose.translation += glam::Vec3::from(s.dp);
        body.pose.rotation = (s.dq * body.pose.rotation).normalize();
        body.velocity = s.v.into();
        body.angular_velocity = s.w.into();
        body.force = Vec3::ZERO;
        body.torque = Vec3::ZERO;
    }
}

/// Writes the step's motion back into the kinematic bodies: a body with a target ends
/// exactly there; its velocities stay.
pub(crate) fn scatter_kinematic(bodies: &mut [Body], states: &[BodyState], list: &[u32]) {
    for &i in list {
        let (body, s) = (&mut bodies[i as usize], &states[i as usize]);
        match body.target.take() {
            Some(target) => body.pose = target,
            None => {
                body.pose.translation += glam::Vec3::from(s.dp);
                body.pose.rotation = (s.dq * body.pose.rotation).normalize();
            }
        }
    }
}
