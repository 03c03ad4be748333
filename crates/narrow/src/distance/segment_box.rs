//! Exact segment–box distance, shared by the capsule–AABB and capsule–OBB overlap tests
//! and the capsule–box contact.
//!
//! The squared distance from `p + s d` to a box is convex and piecewise quadratic in `s`,
//! with breaks where the point crosses one of the six face planes. Minimising each piece
//! in closed form is exact and branch-light (at most 7 pieces), unlike GJK's iteration or
//! the 12 segment–edge tests of the feature-by-feature method.

use glam::Vec3;

/// Squared distance between segment `p–q` and the origin-centred box `[-h, h]`.
///
/// ```
/// use impact_narrow::distance::segment_box_distance_squared;
/// use glam::Vec3;
/// // A segment passing 1 above the top face of the unit cube.
/// let d2 = segment_box_distance_squared(Vec3::new(-5.0, 2.0, 0.0), Vec3::new(5.0, 2.0, 0.0), Vec3::ONE);
/// assert_eq!(d2, 1.0);
/// ```
pub fn segment_box_distance_squared(p: Vec3, q: Vec3, h: Vec3) -> f32 {
    segment_box_closest(p, q, h).1
}

/// The parameter `s` of the point `p + s (q - p)` of the segment closest to the
/// origin-centred box `[-h, h]`, and its squared distance (used by the capsule–box
/// contact, which needs the witness as well as the distance).
pub(crate) fn segment_box_closest(p: Vec3, q: Vec3, h: Vec3) -> (f32, f32) {
    let d = q - p;
    let mut breaks = [0.0f32; 8];
    let mut n = 1;
    for i in 0..3 {
        if d[i] != 0.0 {
            for bound in [-h[i], h[i]] {
                let s = (bound - p[i]) / d[i];
                if s > 0.0 && s < 1.0 {
                    breaks[n] = s;
                    n += 1;
                }
            }
        }
    }
    breaks[n] = 1.0;
    n += 1;
    // Insertion sort: at most 8 values, already nearly ordered per axis.
    for i in 1..n {
        let mut j = i;
        while j > 1 && breaks[j - 1] > breaks[j] {
            breaks.swap(j - 1, j);
            j -= 1;
        }
    }

    let (mut best, mut best_s) = (f32::INFINITY, 0.0);
    for w in breaks[..n].windows(2) {
        let (s0, s1) = (w[0], w[1]);
        let mid = 0.5 * (s0 + s1);
        // Per axis, the excess over the box is 0 or linear in s over the whole piece.
        let (mut alpha, mut beta) = ([0.0f32; 3], [0.0f32; 3]);
        let (mut a, mut b) = (0.0f32, 0.0f32);
        for i in 0..3 {
            let x = p[i] + d[i] * mid;
            if x > h[i] {
                alpha[i] = p[i] - h[i];
                beta[i] = d[i];
            } else if x < -h[i] {
                alpha[i] = -h[i] - p[i];
                beta[i] = -d[i];
            }
            a += beta[i] * beta[i];
            b += alpha[i] * beta[i];
        }
        let s = if a > 0.0 { (-b / a).clamp(s0, s1) } else { s0 };
        let mut f = 0.0;
        for i in 0..3 {
            let e = alpha[i] + beta[i] * s;
            f += e * e;
        }
        if f < best {
            (best, best_s) = (f, s);
        }
        if best == 0.0 {
            break;
        }
    }
    (best_s, best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over a fine sampling of the segment must never beat the exact minimum.
    #[test]
    fn exact_minimum_not_beaten_by_sampling() {
        let h = Vec3::new(1.0, 0.5, 2.0);
        let mut rng = impact_rng::SplitMix64::new(7);
        let mut rnd = || rng.next_f32() * 8.0 - 4.0;
        for _ in 0..500 {
            let p = Vec3::new(rnd(), rnd(), rnd());
            let q = Vec3::new(rnd(), rnd(), rnd());
            let exact = segment_box_distance_squared(p, q, h);
            let sampled = (0..=2000)
                .map(|k| {
                    let x = p + (q - p) * (k as f32 / 2000.0);
                    (x.abs() - h).max(Vec3::ZERO).length_squared()
                })
                .fold(f32::INFINITY, f32::min);
            assert!(exact <= sampled + 1e-5, "exact {exact} > sampled {sampled}");
            assert!(
                sampled - exact < 1e-2,
                "exact {exact} far below sampled {sampled}"
            );
        }
    }
}
