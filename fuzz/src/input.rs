//! Arbitrary bytes read as the numbers a query takes.

use glam::{Quat, Vec3};

/// A cursor over fuzz bytes: f32 bit patterns and selector bytes, zero once the bytes
/// run out (so every input decodes to something).
pub struct Input<'a> {
    bytes: &'a [u8],
}

impl<'a> Input<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Input<'a> {
        Input { bytes }
    }

    /// The next byte.
    pub fn byte(&mut self) -> u8 {
        match self.bytes.split_first() {
            Some((&b, rest)) => {
                self.bytes = rest;
                b
            }
            None => 0,
        }
    }

    /// The next four bytes as an f32 bit pattern (any: NaN, ∞, subnormal).
    pub fn f32(&mut self) -> f32 {
        f32::from_bits(u32::from_le_bytes([
            self.byte(),
            self.byte(),
            self.byte(),
            self.byte(),
        ]))
    }

    /// Three f32s.
    pub fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }

    /// A rotation: four f32s as they come (usually rejected by a constructor), or, if
    /// the selector byte is odd, normalised first (so that valid rotations are common).
    pub fn quat(&mut self) -> Quat {
        let normalise = self.byte() & 1 == 1;
        let q = Quat::from_xyzw(self.f32(), self.f32(), self.f32(), self.f32());
        if normalise {
            q.normalize()
        } else {
            q
        }
    }
}
