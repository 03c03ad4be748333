//! The canonical state hash used for determinism checks and replays.

use crate::body::{Body, BodyId};
use crate::WorldError;

/// FNV-1a, 64-bit: simple, stable across platforms and Rust versions (std's hashers
/// are not promised to be).
struct Fnv(u64);

impl Fnv {
    fn word(&mut self, x: u32) {
        for byte in x.to_le_bytes() {
            self.0 ^= byte as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    fn float(&mut self, x: f32) {
        // -0.0 and 0.0 are the same state.
        self.word(if x == 0.0 { 0 } else { x.to_bits() });
    }
}

/// The names of the numbers [`floats`] returns, in its order (a pose's 7, then the
/// velocities').
pub(crate) const FIELDS: [&str; 13] = [
    "position.x",
    "position.y",
    "position.z",
    "rotation.x",
    "rotation.y",
    "rotation.z",
    "rotation.w",
    "velocity.x",
    "velocity.y",
    "velocity.z",
    "angular_velocity.x",
    "angular_velocity.y",
    "angular_velocity.z",
];

/// Every number of a body's state, in hash order: position, rotation (x, y, z, w),
/// velocity, angular velocity.
fn floats(body: &Body) -> [f32; 13] {
    let (p, q, v, w) = (
        body.pose.translation,
        body.pose.rotation,
        body.velocity,
        body.angular_velocity,
    );
    [
        p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z,
    ]
}

pub(crate) fn state_hash<'a>(bodies: impl Iterator<Item = (BodyId, &'a Body)>) -> u64 {
    hash_states(bodies.map(|(id, body)| (id, floats(body), body.sleeping)))
}

/// The state hash of bodies given as their handle, [`FIELDS`] values and sleep flag:
/// what a recording that stores them computes the hash from.
pub(crate) fn hash_states(bodies: impl Iterator<Item = (BodyId, [f32; 13], bool)>) -> u64 {
    let mut h = Fnv(0xCBF2_9CE4_8422_2325);
    for (id, floats, sleeping) in bodies {
        // The slot index alone: a world built from a scene has generation 0 throughout,
        // and the golden hashes of recordings predate generations.
        h.word(id.index());
        for x in floats {
            h.float(x);
        }
        h.word(sleeping as u32);
    }
    h.0
}

/// The first non-finite number of any body's state, in hash order, as the error of a
/// world that has taken `steps` steps.
pub(crate) fn check_finite<'a>(
    mut bodies: impl Iterator<Item = (BodyId, &'a Body)>,
    steps: u64,
) -> Result<(), WorldError> {
    bodies.try_for_each(|(id, body)| {
        match floats(body)
            .iter()
            .zip(FIELDS)
            .find(|(x, _)| !x.is_finite())
        {
            Some((&value, field)) => Err(WorldError::NonFinite {
                step: steps,
                body: id,
                field,
                value,
            }),
            None => Ok(()),
        }
    })
}
