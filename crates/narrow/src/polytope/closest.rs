//! Exact closest point of an intersection of half-spaces to a query point, without
//! building the polytope: Seidel's incremental method applied to the strictly convex
//! objective `|x|²` (an LP-type problem of combinatorial dimension 3).
//!
//! If the closest point over the first `i` half-spaces violates half-space `i + 1`, the
//! closest point over all `i + 1` lies on that half-space's plane (the segment between
//! the two optima crosses the plane at a feasible point no worse than the new optimum,
//! and the optimum is unique). So each violation is resolved by a 2D problem on the
//! plane, whose violations are resolved by clamping on a line: closed forms all the way,
//! no iteration tolerance. The distance only grows as half-spaces are added, so a
//! caller that only asks "within r?" can stop as soon as it is exceeded.

use super::build::Plane64;
use glam::{DVec2, DVec3};
use smallvec::SmallVec;

/// Below this |cosine| a constraint counts as parallel to a sub-problem's plane or line.
const PARALLEL: f64 = 1e-12;

/// The point of `{n_i · x <= d_i + tol}` closest to the origin (unit normals). `None`
/// when the set is empty or when the squared distance is found to exceed `give_up_sq`.
pub(crate) fn closest_to_origin(planes: &[Plane64], tol: f64, give_up_sq: f64) -> Option<DVec3> {
    let mut x = DVec3::ZERO;
    for i in 0..planes.len() {
        let h = planes[i];
        if h.n.dot(x) - h.d <= tol {
            continue;
        }
        x = closest_on_plane(&planes[..i], h, tol)?;
        if x.length_squared() > give_up_sq {
            return None;
        }
    }
    Some(x)
}

/// The point of the plane of `h` inside `cons` (relaxed by `tol`) closest to the origin.
fn closest_on_plane(cons: &[Plane64], h: Plane64, tol: f64) -> Option<DVec3> {
    // In plane coordinates y around p0 (the origin's projection), |x|² = |p0|² + |y|².
    let p0 = h.n * h.d;
    let (u, v) = h.n.any_orthonormal_pair();
    let mut lines: SmallVec<[(DVec2, f64); 32]> = SmallVec::new();
    let mut y = DVec2::ZERO;
    for c in cons {
        let a = DVec2::new(c.n.dot(u), c.n.dot(v));
        let b = c.d - c.n.dot(p0);
        if a.dot(y) - b > tol {
            let len = a.length();
            if len < PARALLEL {
                return None;
            }
            // On the line a·y = b, the closest point to y = 0 is y0; clamp along w.
            let y0 = a * (b / (len * len));
            let w = a.perp() / len;
            let (t_lo, t_hi) = super::feasible::clip_line(&lines, y0, w, tol)?;
            y = y0 + w * 0.0f64.clamp(t_lo, t_hi);
        }
        lines.push((a, b));
    }
    Some(p0 + u * y.x + v * y.y)
}

/// Closest-point solver with a warm start for sequences of nearby queries (the capsule's
/// line search): the previous answer's active set is tried first and accepted only with a
/// KKT certificate (the projection onto the active planes is feasible and its
/// multipliers are non-negative, which for a convex problem proves it optimal).
/// Otherwise the dual active-set method of Goldfarb and Idnani (1983) solves from
/// scratch: it starts at the unconstrained minimum (the origin), adds the most violated
/// half-space, and drops any active one whose multiplier would turn negative; in 3D each
/// step is a projection onto at most three planes. The distance grows monotonically, so
/// a caller asking "within r?" can stop early.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ClosestSolver {
    hint: [u8; 3],
    hint_len: u8,
}

impl ClosestSolver {
    /// The closest point of `{n_i · x <= d_i + tol}` to the origin; `None` when the set is
    /// empty or the squared distance exceeds `give_up_sq`.
    pub fn solve(&mut self, planes: &[Plane64], tol: f64, give_up_sq: f64) -> Option<DVec3> {
        self.solve_from(planes, tol, give_up_sq, None)
    }

    /// [`solve`](Self::solve), told which half-space is the most violated at the origin
    /// (a caller that has just scanned them saves the solver's first scan).
    pub fn solve_from(
        &mut self,
        planes: &[Plane64],
        tol: f64,
        give_up_sq: f64,
        most_violated: Option<usize>,
    ) -> Option<DVec3> {
        if self.hint_len > 0 {
            let hint = self.hint;
            if let Some(x) = certified(planes, &hint[..self.hint_len as usize], tol) {
                return (x.length_squared() <= give_up_sq).then_some(x);
            }
        }
        match dual_active_set(planes, tol, give_up_sq, most_violated) {
            DualResult::Optimal(x, act, n) => {
                self.hint = act;
                self.hint_len = n;
                Some(x)
            }
            DualResult::Infeasible | DualResult::Beyond => None,
            // Cycling guard tripped (never seen): the incremental method decides exactly.
            DualResult::Stalled => closest_to_origin(planes, tol, give_up_sq),
        }
    }
}

/// Whether `{n_i · x <= d_i + tol}` is non-empty, by the dual active-set method (its
/// infeasibility test is exact: a violated half-space whose normal is a non-negative
/// combination of active ones that cannot be satisfied). `None` if it stalled.
pub(crate) fn solve_feasibility(planes: &[Plane64], tol: f64) -> Option<bool> {
    match dual_active_set(planes, tol, f64::INFINITY, None) {
        DualResult::Optimal(..) => Some(true),
        DualResult::Infeasible => Some(false),
        DualResult::Beyond | DualResult::Stalled => None,
    }
}

enum DualResult {
    Optimal(DVec3, [u8; 3], u8),
    Infeasible,
    Beyond,
    Stalled,
}

/// Goldfarb–Idnani for `min |x|²/2` s.t. `n_i · x <= d_i + tol` (unit normals).
fn dual_active_set(
    planes: &[Plane64],
    tol: f64,
    give_up_sq: f64,
    most_violated: Option<usize>,
) -> DualResult {
    let mut x = DVec3::ZERO;
    let mut act = [0u8; 3];
    let mut mult = [0.0f64; 3];
    let mut na = 0usize;
    // From the origin with nothing active, adding a plane is a full step onto it.
    if let Some(p) = most_violated.filter(|&p| planes[p].d < -tol) {
        x = planes[p].n * planes[p].d;
        act[0] = p as u8;
        mult[0] = -planes[p].d;
        na = 1;
        if x.length_squared() > give_up_sq {
            return DualResult::Beyond;
        }
    }
    for _ in 0..4 * planes.len() + 8 {
        let (mut p, mut worst) = (usize::MAX, tol);
        for (i, q) in planes.iter().enumerate() {
            let v = q.n.dot(x) - q.d;
            if v > worst {
                worst = v;
                p = i;
            }
        }
        if p == usize::MAX {
            return DualResult::Optimal(x, act, na as u8);
        }
        let np = planes[p].n;
        let mut mult_p = 0.0;
        loop {
            let (z, r) = step_directions(planes, &act[..na], np);
            let zz = z.length_squared();
            let violation = np.dot(x) - planes[p].d;
            let full = if zz > 1e-12 {
                violation / zz
            } else {
                f64::INFINITY
            };
            let (mut partial, mut drop) = (f64::INFINITY, usize::MAX);
            for k in 0..na {
                if r[k] > 1e-14 && mult[k] / r[k] < partial {
                    partial = mult[k] / r[k];
                    drop = k;
                }
            }
            let t = full.min(partial);
            if t == f64::INFINITY {
                return DualResult::Infeasible;
            }
            if zz > 1e-12 {
                x -= z * t;
            }
            for k in 0..na {
                mult[k] -= t * r[k];
            }
            mult_p += t;
            if full <= partial {
                act[na] = p as u8;
                mult[na] = mult_p;
                na += 1;
                break;
            }
            for k in drop..na - 1 {
                act[k] = act[k + 1];
                mult[k] = mult[k + 1];
            }
            na -= 1;
        }
        if x.length_squared() > give_up_sq {
            return DualResult::Beyond;
        }
    }
    DualResult::Stalled
}

/// For the active normals `act` and a new normal `n`: `z`, the part of `n` orthogonal to
/// their span, and `r`, the coefficients of its projection onto them.
fn step_directions(planes: &[Plane64], act: &[u8], n: DVec3) -> (DVec3, [f64; 3]) {
    let a = |k: usize| planes[act[k] as usize].n;
    match act.len() {
        0 => (n, [0.0; 3]),
        1 => {
            let r0 = n.dot(a(0));
            (n - a(0) * r0, [r0, 0.0, 0.0])
        }
        2 => {
            let (a0, a1) = (a(0), a(1));
            let c = a0.dot(a1);
            let det = 1.0 - c * c;
            let (b0, b1) = (n.dot(a0), n.dot(a1));
            let r0 = (b0 - c * b1) / det;
            let r1 = (b1 - c * b0) / det;
            (n - a0 * r0 - a1 * r1, [r0, r1, 0.0])
        }
        _ => {
            let (a0, a1, a2) = (a(0), a(1), a(2));
            let (c12, c20, c01) = (a1.cross(a2), a2.cross(a0), a0.cross(a1));
            let det = a0.dot(c12);
            (
                DVec3::ZERO,
                [n.dot(c12) / det, n.dot(c20) / det, n.dot(c01) / det],
            )
        }
    }
}

/// The projection of the origin onto the planes `set` (as equalities) if it is the
/// closest point of the whole set: feasible, and with non-negative KKT multipliers.
fn certified(planes: &[Plane64], set: &[u8], tol: f64) -> Option<DVec3> {
    let p = |k: usize| planes[set[k] as usize];
    // x = Σ μ_k n_k with n_j · x = d_j; the multipliers of |x|² are -μ.
    let x = match set.len() {
        1 => {
            let a = p(0);
            if a.d > 0.0 {
                return None;
            }
            a.n * a.d
        }
        2 => {
            let (a, b) = (p(0), p(1));
            let c = a.n.dot(b.n);
            let det = 1.0 - c * c;
            if det < 1e-12 {
                return None;
            }
            let mu_a = (a.d - c * b.d) / det;
            let mu_b = (b.d - c * a.d) / det;
            if mu_a > 0.0 || mu_b > 0.0 {
                return None;
            }
            a.n * mu_a + b.n * mu_b
        }
        _ => {
            let (a, b, c) = (p(0), p(1), p(2));
            // Solve via the dual basis: x = (d_a (n_b×n_c) + d_b (n_c×n_a) + d_c (n_a×n_b)) / det.
            let bc = b.n.cross(c.n);
            let det = a.n.dot(bc);
            if det.abs() < 1e-9 {
                return None;
            }
            let (ca, ab) = (c.n.cross(a.n), a.n.cross(b.n));
            let x = (bc * a.d + ca * b.d + ab * c.d) / det;
            // μ = G⁻¹ d; with x known, μ_k = x · (dual vector k).
            let (da, db, dc) = (bc / det, ca / det, ab / det);
            if x.dot(da) > 0.0 || x.dot(db) > 0.0 || x.dot(dc) > 0.0 {
                return None;
            }
            x
        }
    };
    planes.iter().all(|q| q.n.dot(x) - q.d <= tol).then_some(x)
}

/// The planes of a k-DOP (unit normals, f64) in a frame centred on some point, max side
/// then min side for each axis.
pub(crate) struct KdopPlanes {
    pub planes: [Plane64; 26],
    pub len: usize,
}

impl KdopPlanes {
    /// The planes of `kdop` around `center`: `d` is the signed distance from `center` to
    /// each plane, negative where `center` is outside.
    #[inline]
    pub fn around<const K: usize>(kdop: &crate::Kdop<K>, center: DVec3) -> Self {
        // One write per slot (a zeroed array first would cost a memset per query).
        let planes = std::array::from_fn(|j| {
            if j >= K {
                return Plane64 {
                    n: DVec3::ZERO,
                    d: 0.0,
                };
            }
            let (n, dmax, dmin) = super::kdop_planes(kdop, j / 2);
            let o = n.dot(center);
            if j % 2 == 0 {
                Plane64 { n, d: dmax - o }
            } else {
                Plane64 { n: -n, d: o - dmin }
            }
        });
        KdopPlanes { planes, len: K }
    }

    #[inline]
    pub fn as_slice(&self) -> &[Plane64] {
        &self.planes[..self.len]
    }
}

/// Whether the segment `center + s · dir`, `s ∈ [-1/2, 1/2]`, comes within `reach` of
/// `{n_i · x <= d_i}` (`planes` in a frame centred on `center`).
///
/// `g(s)`, the squared distance from the segment's point to the polytope, is convex and
/// C¹ with `g'(s) = 2 (p - closest) · dir`. Each evaluation is an exact closest-point
/// problem; the minimum is bracketed by the sign of `g'` and located by safeguarded
/// secant steps on `g'` (piecewise linear, so the secant is exact on each piece). The
/// answer is certified either way: some `g(s) <= reach²` proves contact, and the two
/// tangent lines at the bracket ends bound the minimum from below to prove separation.
pub(crate) fn segment_within(planes: &[Plane64], dir: DVec3, reach: f64, tol: f64) -> bool {
    let r2 = reach * reach;
    let mut shifted: SmallVec<[Plane64; 32]> = SmallVec::from_slice(planes);
    let mut solver = ClosestSolver::default();
    let mut eval = |s: f64| -> Option<(f64, f64)> {
        let t = dir * (s - 0.5);
        for (q, p) in shifted.iter_mut().zip(planes) {
            q.d = p.d - p.n.dot(t);
        }
        let x = solver.solve(&shifted, tol, f64::INFINITY)?;
        Some((x.length_squared(), -2.0 * x.dot(dir)))
    };
    let Some((mut g_lo, mut d_lo)) = eval(0.0) else {
        return false;
    };
    if g_lo <= r2 {
        return true;
    }
    let Some((mut g_hi, mut d_hi)) = eval(1.0) else {
        return false;
    };
    if g_hi <= r2 {
        return true;
    }
    if d_lo >= 0.0 || d_hi <= 0.0 {
        return false; // the minimum is at an end, and both ends are too far
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut bisect = false;
    for _ in 0..60 {
        // Convexity: g >= max(tangent at lo, tangent at hi), whose minimum is where
        // they cross.
        let cross = (g_hi - g_lo + d_lo * lo - d_hi * hi) / (d_lo - d_hi);
        if g_lo + d_lo * (cross - lo) > r2 {
            return false;
        }
        let width = hi - lo;
        let mut s = if bisect {
            0.5 * (lo + hi)
        } else {
            lo - d_lo * width / (d_hi - d_lo)
        };
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        let Some((g, d)) = eval(s) else {
            return false;
        };
        if g <= r2 {
            return true;
        }
        if d == 0.0 {
            return false; // the exact minimum, and it is too far
        }
        if d < 0.0 {
            (lo, g_lo, d_lo) = (s, g, d);
        } else {
            (hi, g_hi, d_hi) = (s, g, d);
        }
        // A secant step that kept one end fixed and barely shrank the bracket is followed
        // by a bisection, so the bracket at least halves every two steps.
        bisect = !bisect && hi - lo > 0.5 * width;
        if hi - lo <= 1e-15 {
            break;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_around(c: DVec3, h: f64) -> Vec<Plane64> {
        let mut p = vec![];
        for k in 0..3 {
            let e = DVec3::AXES[k];
            p.push(Plane64 { n: e, d: c[k] + h });
            p.push(Plane64 { n: -e, d: h - c[k] });
        }
        p
    }

    /// Closest points of a cube to the origin against the box clamp formula.
    #[test]
    fn matches_box_clamp() {
        let mut seed = 3u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f64 / (1u32 << 24) as f64 * 6.0 - 3.0
        };
        for _ in 0..2000 {
            let c = DVec3::new(rnd(), rnd(), rnd());
            let h = rnd().abs() * 0.5;
            let x = closest_to_origin(&cube_around(c, h), 0.0, f64::INFINITY).unwrap();
            let expect = DVec3::ZERO.clamp(c - h, c + h);
            assert!((x - expect).length() < 1e-12, "{x} vs {expect}");
        }
    }

    /// The dual active-set method against the incremental method (two independent exact
    /// algorithms) on random half-space sets around the origin: same point, same
    /// emptiness.
    #[test]
    fn dual_active_set_matches_incremental() {
        let mut seed = 11u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f64 / (1u32 << 24) as f64 * 2.0 - 1.0
        };
        let (mut empty, mut solved) = (0, 0);
        for _ in 0..3000 {
            let n = 4 + ((rnd() + 1.0) * 10.0) as usize;
            let planes: Vec<Plane64> = (0..n)
                .map(|_| {
                    let v = DVec3::new(rnd(), rnd(), rnd());
                    Plane64 {
                        n: v.normalize(),
                        d: rnd() * 2.0 - 0.5,
                    }
                })
                .collect();
            let a = ClosestSolver::default().solve(&planes, 1e-12, f64::INFINITY);
            let b = closest_to_origin(&planes, 1e-12, f64::INFINITY);
            match (a, b) {
                (Some(x), Some(y)) => {
                    solved += 1;
                    assert!((x - y).length() < 1e-9 * (1.0 + y.length()), "{x} vs {y}");
                }
                (None, None) => empty += 1,
                _ => panic!("emptiness differs: {a:?} vs {b:?}"),
            }
        }
        assert!(empty > 100 && solved > 100, "{empty} {solved}");
    }

    /// Inconsistent half-spaces are reported empty.
    #[test]
    fn empty_set() {
        let planes = [
            Plane64 {
                n: DVec3::X,
                d: -1.0,
            },
            Plane64 {
                n: -DVec3::X,
                d: -1.0,
            },
        ];
        assert!(closest_to_origin(&planes, 1e-12, f64::INFINITY).is_none());
    }
}
