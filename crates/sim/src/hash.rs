//! The canonical state hash used for determinism checks and replays.

use crate::body::{Body, BodyId};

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

pub(crate) fn state_hash<'a>(bodies: impl Iterator<Item = (BodyId, &'a Body)>) -> u64 {
    let mut h = Fnv(0xCBF2_9CE4_8422_2325);
    for (id, body) in bodies {
        h.word(id.0);
        let p = body.pose;
        for x in p.translation.to_array() {
            h.float(x);
        }
        for x in p.rotation.to_array() {
            h.float(x);
        }
        for x in body.velocity.to_array() {
            h.float(x);
        }
        for x in body.angular_velocity.to_array() {
            h.float(x);
        }
        h.word(body.sleeping as u32);
    }
    h.0
}
