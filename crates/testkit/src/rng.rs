//! The seeded samplers every test draws from.

use glam::{Quat, Vec3};
use impact_narrow::Pose;
use impact_rng::SplitMix64;

/// A [`SplitMix64`] stream with the samplers tests need. Two generators built from the
/// same seed give the same draws on every platform.
#[derive(Clone, Debug)]
pub struct Rng(SplitMix64);

impl Rng {
    /// A stream starting from `seed`.
    pub const fn new(seed: u64) -> Self {
        Rng(SplitMix64::new(seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in `[0, 1)` (24 bits, exact in `f32`).
    pub fn unit(&mut self) -> f32 {
        self.0.next_f32()
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `[lo, hi)` in `f64`, from 53 bits of one draw: for generators that
    /// write `f64` files.
    pub fn range_f64(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * u
    }

    /// Log-uniform in `[lo, hi)` for `0 < lo < hi`: sizes spread evenly over decades.
    pub fn log_uniform(&mut self, lo: f32, hi: f32) -> f32 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Uniform in `[0, n)`; 0 for `n == 0`.
    pub fn below(&mut self, n: usize) -> usize {
        self.0.below(n as u64) as usize
    }

    /// A point with every coordinate uniform in `[lo, hi)`.
    pub fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }

    /// A point uniform in the cube `[-half, half)³`.
    pub fn vec_in(&mut self, half: f32) -> Vec3 {
        self.vec(-half, half)
    }

    /// A direction uniform on the unit sphere (rejection from the unit ball, skipping
    /// points too near its centre to normalise accurately).
    pub fn direction(&mut self) -> Vec3 {
        loop {
            let v = self.vec_in(1.0);
            let l = v.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }

    /// A rotation uniform over SO(3): [`SplitMix64::next_rotation`].
    pub fn rotation(&mut self) -> Quat {
        self.0.next_rotation()
    }

    /// A pose uniform in rotation whose translation lies in a random direction at a
    /// distance uniform in `[0, reach)` (translation drawn first).
    pub fn pose(&mut self, reach: f32) -> Pose {
        let translation = self.direction() * self.range(0.0, reach);
        Pose::new(translation, self.rotation()).expect("a unit rotation and a finite point")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_draws_match_the_stream_they_wrap() {
        let (mut a, mut b) = (Rng::new(9), SplitMix64::new(9));
        for _ in 0..100 {
            assert_eq!(a.unit(), b.next_f32());
        }
        assert_eq!(a.rotation(), b.next_rotation());
    }

    #[test]
    fn samplers_stay_in_their_ranges() {
        let mut r = Rng::new(4);
        for _ in 0..10_000 {
            let x = r.range(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
            let y = r.range_f64(1.0, 2.0);
            assert!((1.0..2.0).contains(&y));
            let s = r.log_uniform(1e-2, 1e2);
            assert!((1e-2..=1e2).contains(&s), "{s}");
            assert!(r.below(5) < 5);
            assert!((r.direction().length() - 1.0).abs() < 1e-6);
            let p = r.pose(2.0);
            assert!(p.translation.length() < 2.0 + 1e-6);
        }
        assert_eq!(r.below(0), 0);
    }

    #[test]
    fn directions_cover_every_octant_evenly() {
        let mut r = Rng::new(11);
        let mut octants = [0usize; 8];
        for _ in 0..16_000 {
            let d = r.direction();
            octants[(d.x > 0.0) as usize
                | ((d.y > 0.0) as usize) << 1
                | ((d.z > 0.0) as usize) << 2] += 1;
        }
        // 2,000 expected per octant; ±10 % is over 6 standard deviations.
        for n in octants {
            assert!((1_800..2_200).contains(&n), "{octants:?}");
        }
    }
}
