use crate::body::{Body, BodyState};
use crate::pipeline::Effects;
use glam::{Quat, Vec3A};

/// Copies the awake dynamic bodies into the step's state array (static and sleeping
/// bodies get a fixed state) and lists them. Not a stage: the bookkeeping every step
/// needs whatever its pipeline.
pub(crate) fn gather_states(bodies: &[Body], states: &mut Vec<BodyState>, awake: &mut Vec<u32>) {
    states.resize(bodies.len(), BodyState::FIXED);
    awake.clear();
    for (i, (body, state)) in bodies.iter().zip(states.iter_mut()).enumerate() {
        if body.is_awake_dynamic() {
            *state = BodyState {
                v: body.velocity.into(),
                w: body.angular_velocity.into(),
                dp: Vec3A::ZERO,
                dq: Quat::IDENTITY,
                inv_mass: body.inv_mass,
                inv_i: body.inv_inertia_world().into(),
            };
            awake.push(i as u32);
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

/// Writes the step's motion back into the awake bodies.
pub(crate) fn scatter_states(bodies: &mut [Body], states: &[BodyState], awake: &[u32]) {
    for &i in awake {
        let (body, s) = (&mut bodies[i as usize], &states[i as usize]);
        body.pose.translation += glam::Vec3::from(s.dp);
        body.pose.rotation = (s.dq * body.pose.rotation).normalize();
        body.velocity = s.v.into();
        body.angular_velocity = s.w.into();
    }
}
