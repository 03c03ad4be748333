//! # impact-rng
//!
//! SplitMix64 (Steele, Lea and Flood 2014), the one pseudo-random stream of impact: the
//! scene and mesh generators, Welzl's shuffle, and every seeded test and benchmark (through
//! `impact-testkit`, which adds the samplers).
//!
//! Tiny, seedable and identical on every platform and Rust version, which is all a
//! deterministic engine needs from randomness: a scene file with `seed: 7` must generate
//! the same bodies in every build, so the stream cannot depend on a random crate's
//! version-to-version stability.
//!
//! ```
//! use impact_rng::SplitMix64;
//! let mut a = SplitMix64::new(1);
//! let mut b = SplitMix64::new(1);
//! assert_eq!(a.next_u64(), b.next_u64()); // same seed, same stream
//! let u = a.next_f32();
//! assert!((0.0..1.0).contains(&u));
//! ```
#![warn(missing_docs)]

use glam::Quat;

/// A SplitMix64 stream: 64 bits of state, every output a bijective mix of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A stream starting from `seed` (every seed, 0 included, gives a full-period stream).
    #[inline]
    pub const fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` from the top 24 bits, so every value is exact in `f32`.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// Uniform in `[0, n)` for `n > 0` (modulo reduction: the bias, at most n / 2⁶⁴, is
    /// irrelevant for shuffles and test streams). Returns 0 for `n == 0`.
    #[inline]
    pub fn below(&mut self, n: u64) -> u64 {
        if n == 0 {
            0
        } else {
            self.next_u64() % n
        }
    }

    /// A rotation uniform over SO(3) (Shoemake 1992, from three uniforms): the one rotation
    /// sampler of impact. Normalised in `f32`, so its length is 1 within an ulp.
    #[inline]
    pub fn next_rotation(&mut self) -> Quat {
        let (u1, u2, u3) = (self.next_f32(), self.next_f32(), self.next_f32());
        let tau = core::f32::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        Quat::from_xyzw(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
        .normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first five outputs for seed 1234567, as listed by Rosetta Code's SplitMix64
    /// task (computed there from Vigna's C reference implementation).
    #[test]
    fn matches_the_reference_stream() {
        let mut r = SplitMix64::new(1234567);
        let expected = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for e in expected {
            assert_eq!(r.next_u64(), e);
        }
    }

    #[test]
    fn rotations_are_unit_and_cover_both_hemispheres_of_each_axis() {
        let mut r = SplitMix64::new(3);
        let mut signs = [0usize; 3];
        for _ in 0..10_000 {
            let q = r.next_rotation();
            assert!((q.length() - 1.0).abs() < 1e-6);
            let x = q * glam::Vec3::X;
            for (s, c) in signs.iter_mut().zip(x.to_array()) {
                *s += (c > 0.0) as usize;
            }
        }
        // Uniform over SO(3) sends X uniformly over the sphere: each half holds ~50 %.
        for s in signs {
            assert!((4_700..5_300).contains(&s), "{signs:?}");
        }
    }

    #[test]
    fn unit_floats_stay_in_range_and_below_respects_bound() {
        let mut r = SplitMix64::new(0);
        for _ in 0..10_000 {
            let u = r.next_f32();
            assert!((0.0..1.0).contains(&u));
            assert!(r.below(7) < 7);
        }
        assert_eq!(r.below(0), 0);
    }
}
