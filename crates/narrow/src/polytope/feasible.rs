//! Exact emptiness test for an intersection of half-spaces in 3D (Seidel's incremental
//! linear program, deterministic order, f64).
//!
//! Used by every overlap between polytopes (k-DOP against AABB, OBB or k-DOP): two
//! convex polytopes given by half-spaces overlap exactly when the union of their
//! half-spaces has a common point. Unlike SAT over face normals and edge crosses, this
//! needs neither polytope's vertices, and unlike GJK it has no iteration tolerance:
//! each step solves a 2D or 1D sub-problem in closed form.

use super::build::Plane64;
use super::{kdop_tolerance, INV_AXIS_LEN, UNIT_AXES};
use crate::{Aabb, Kdop};
use glam::{DVec2, DVec3};
use smallvec::SmallVec;

/// A generic objective: any direction works for a feasibility test, but one off every
/// k-DOP edge direction keeps optima at unique vertices, which keeps the sub-problems
/// small.
const OBJECTIVE: DVec3 = DVec3::new(1.0, 0.577_350_269_189_625_8, 0.211_324_865_405_187_1);

/// Below this |cosine| a constraint counts as parallel to a sub-problem's plane or line.
const PARALLEL: f64 = 1e-12;

/// The interval of `t` for which `y0 + t w` satisfies every 2D half-plane `a · y <= b`
/// (relaxed by `tol`), or `None` if it is empty. Shared by the feasibility test and the
/// closest-point solver: both reduce a violated constraint to this 1D problem on its line.
pub(crate) fn clip_line(
    lines: &[(DVec2, f64)],
    y0: DVec2,
    w: DVec2,
    tol: f64,
) -> Option<(f64, f64)> {
    let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for &(ak, bk) in lines {
        let coef = ak.dot(w);
        let rhs = bk - ak.dot(y0) + tol;
        if coef.abs() < PARALLEL {
            if rhs < 0.0 {
                return None;
            }
        } else if coef > 0.0 {
            t_hi = t_hi.min(rhs / coef);
        } else {
            t_lo = t_lo.max(rhs / coef);
        }
    }
    if t_lo > t_hi || t_lo.is_nan() || t_hi.is_nan() {
        return None;
    }
    Some((t_lo, t_hi))
}

/// Whether the box `[lo, hi]` and the half-spaces `extra` (unit normals, same frame)
/// have a common point when every constraint is relaxed by `tol`. The box bounds the
/// problem; `center` should be its centre (the frame origin is best placed near it).
pub(crate) fn feasible(lo: DVec3, hi: DVec3, extra: &[Plane64], tol: f64) -> bool {
    if (lo - hi).max_element() > tol {
        return false;
    }
    let lo = lo.min(hi);
    let center = (lo + hi) * 0.5;
    let reach = (hi - lo).length() * 0.5 + 4.0 * tol;
    let mut all: SmallVec<[Plane64; 40]> = SmallVec::new();
    for k in 0..3 {
        let e = DVec3::AXES[k];
        all.push(Plane64 { n: e, d: hi[k] });
        all.push(Plane64 { n: -e, d: -lo[k] });
    }
    all.extend_from_slice(extra);
    let mut x = DVec3::select(OBJECTIVE.cmpge(DVec3::ZERO), hi, lo);
    for i in 6..all.len() {
        let h = all[i];
        if h.n.dot(x) - h.d <= tol {
            continue;
        }
        match optimum_on_plane(&all[..i], h, center, reach, tol) {
            Some(p) => x = p,
            None => return false,
        }
    }
    true
}

/// The optimum of [`OBJECTIVE`] on the plane of `h` subject to `cons` (relaxed by `tol`),
/// or `None` if that set is empty. `reach` bounds the distance of any feasible point
/// from `center`, which keeps the 2D problem bounded before `cons` do.
fn optimum_on_plane(
    cons: &[Plane64],
    h: Plane64,
    center: DVec3,
    reach: f64,
    tol: f64,
) -> Option<DVec3> {
    let p0 = center - h.n * (h.n.dot(center) - h.d);
    let (u, v) = h.n.any_orthonormal_pair();
    let goal = DVec2::new(OBJECTIVE.dot(u), OBJECTIVE.dot(v));
    let mut lines: SmallVec<[(DVec2, f64); 48]> = SmallVec::new();
    for e in [DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y] {
        lines.push((e, reach));
    }
    for c in cons {
        lines.push((DVec2::new(c.n.dot(u), c.n.dot(v)), c.d - c.n.dot(p0)));
    }
    let mut y = DVec2::select(
        goal.cmpge(DVec2::ZERO),
        DVec2::splat(reach),
        DVec2::splat(-reach),
    );
    for j in 4..lines.len() {
        let (a, b) = lines[j];
        if a.dot(y) - b <= tol {
            continue;
        }
        let len = a.length();
        if len < PARALLEL {
            return None; // parallel to the plane and violated everywhere on it
        }
        let y0 = a * (b / (len * len));
        let w = a.perp() / len;
        let (t_lo, t_hi) = clip_line(&lines[..j], y0, w, tol)?;
        y = y0 + w * if goal.dot(w) >= 0.0 { t_hi } else { t_lo };
    }
    Some(p0 + u * y.x + v * y.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(n: DVec3, d: f64) -> Plane64 {
        let l = n.length();
        Plane64 { n: n / l, d: d / l }
    }

    /// A unit box cut by x + y + z <= s is empty exactly for s < -3/2 (corner at -1/2).
    #[test]
    fn corner_cut_threshold() {
        let (lo, hi) = (DVec3::splat(-0.5), DVec3::splat(0.5));
        for (s, expect) in [(-1.4, true), (-1.5, true), (-1.6, false), (2.0, true)] {
            let cut = [plane(DVec3::ONE, s)];
            assert_eq!(feasible(lo, hi, &cut, 1e-12), expect, "s = {s}");
        }
    }

    /// Two opposite diagonal half-spaces leave a slab that misses the box; an edge-cross
    /// separation that no single box axis shows.
    #[test]
    fn slab_missing_box() {
        let (lo, hi) = (DVec3::ZERO, DVec3::ONE);
        let cuts = [
            plane(DVec3::new(1.0, 1.0, 0.0), 2.5),
            plane(DVec3::new(-1.0, -1.0, 0.0), -2.1),
        ];
        assert!(!feasible(lo, hi, &cuts, 1e-12));
        let cuts = [
            plane(DVec3::new(1.0, 1.0, 0.0), 2.5),
            plane(DVec3::new(-1.0, -1.0, 0.0), -1.9),
        ];
        assert!(feasible(lo, hi, &cuts, 1e-12));
    }
}

/// The slabs of one or more k-DOPs (and boxes) over the 13 shared axes of
/// [`KDOP_AXES`](crate::KDOP_AXES), intersected: axes no input constrains stay
/// unbounded. Any two volumes with k-DOP axes overlap exactly when their slab system is
/// feasible.
///
/// Bounds are kept in f64 as signed distances along the unit axes, each already relaxed
/// by the tolerance of the volume it came from ([`kdop_tolerance`]: its f32 precision),
/// so a tiny k-DOP next to a huge one is judged at the tiny one's precision.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabSystem {
    lo: [f64; 13],
    hi: [f64; 13],
}

impl SlabSystem {
    /// The slabs of one k-DOP.
    #[inline]
    pub fn of<const K: usize>(kdop: &Kdop<K>) -> Self {
        let mut s = SlabSystem {
            lo: [f64::NEG_INFINITY; 13],
            hi: [f64::INFINITY; 13],
        };
        s.add(kdop);
        s
    }

    /// Intersects with another k-DOP's slabs.
    #[inline]
    pub fn add<const K: usize>(&mut self, kdop: &Kdop<K>) {
        let tol = kdop_tolerance(kdop);
        for (i, &id) in Kdop::<K>::axis_ids().iter().enumerate() {
            let id = id as usize;
            let inv = INV_AXIS_LEN[id];
            self.lo[id] = self.lo[id].max(kdop.min(i) as f64 * inv - tol);
            self.hi[id] = self.hi[id].min(kdop.max(i) as f64 * inv + tol);
        }
    }

    /// Intersects with a box (exact input: relaxed only by f64 noise).
    #[inline]
    pub fn add_aabb(&mut self, aabb: &Aabb) {
        let tol = super::build::tolerance((aabb.max - aabb.min).as_dvec3().length(), 0.0);
        for k in 0..3 {
            self.lo[k] = self.lo[k].max(aabb.min[k] as f64 - tol);
            self.hi[k] = self.hi[k].min(aabb.max[k] as f64 + tol);
        }
    }

    /// Every bound consistent on its own: the cheap exact rejection. All of them holding
    /// does not make the system feasible.
    #[inline]
    pub fn intervals_consistent(&self) -> bool {
        (0..13).all(|i| self.lo[i] <= self.hi[i])
    }

    /// Whether the slabs and the half-spaces `first` (world frame, unit normals, any
    /// tolerance already added to their offsets; checked first because they are the
    /// likeliest to separate) have a common point.
    pub fn feasible(&self, first: &[(DVec3, f64)]) -> bool {
        if !self.intervals_consistent() {
            return false;
        }
        let lo = DVec3::new(self.lo[0], self.lo[1], self.lo[2]);
        let hi = DVec3::new(self.hi[0], self.hi[1], self.hi[2]);
        let origin = (lo + hi) * 0.5;
        // Only rounding noise: the inputs' tolerances are in the bounds already.
        let tol = 1e-12 * ((hi - lo).length() + origin.abs().max_element()) + f64::MIN_POSITIVE;
        let mut planes: SmallVec<[Plane64; 40]> = SmallVec::new();
        for &(n, d) in first {
            planes.push(Plane64 {
                n,
                d: d - n.dot(origin),
            });
        }
        for (i, &n) in UNIT_AXES.iter().enumerate().skip(3) {
            let o = n.dot(origin);
            if self.hi[i].is_finite() {
                planes.push(Plane64 {
                    n,
                    d: self.hi[i] - o,
                });
            }
            if self.lo[i].is_finite() {
                planes.push(Plane64 {
                    n: -n,
                    d: o - self.lo[i],
                });
            }
        }
        // Cheap exact acceptance: the box centre already satisfies everything.
        if planes.iter().all(|p| p.d >= -tol) {
            return true;
        }
        let (blo, bhi) = (lo - origin, hi - origin);
        for k in 0..3 {
            let e = DVec3::AXES[k];
            planes.push(Plane64 { n: e, d: bhi[k] });
            planes.push(Plane64 { n: -e, d: -blo[k] });
        }
        // Feasible exactly when the closest point to the box centre exists.
        match super::closest::solve_feasibility(&planes, tol) {
            Some(answer) => answer,
            None => feasible(blo, bhi, &planes, tol),
        }
    }
}

#[cfg(test)]
mod regression {
    use super::*;
    use crate::Overlaps;

    /// A 0.1-sized 18-DOP about 5e-5 from a 200-sized 14-DOP, found by the parry
    /// comparison: judged at the small one's precision (a single shared tolerance, set by
    /// the large one's coordinates, called it touching). The box LP and the dual
    /// active-set method must agree.
    #[test]
    fn small_kdop18_near_large_kdop14_separated() {
        let a = Kdop::<18>::new([
            -0.034888122,
            0.05703575,
            -0.040846467,
            0.04493365,
            -0.04758554,
            0.06154583,
            -0.027280435,
            0.038774922,
            -0.051356144,
            0.07916108,
            -0.071141265,
            0.05922564,
            -0.07982177,
            0.07529658,
            -0.05828072,
            0.06533833,
            -0.0672417,
            0.0349281,
        ])
        .unwrap();
        let b = Kdop::<14>::new([
            -67.98862,
            22.10715,
            -64.02387,
            66.120575,
            -80.76671,
            34.88438,
            -128.11761,
            57.384964,
            -136.97107,
            -0.069869995,
            -45.130424,
            157.70831,
            -88.77533,
            82.91732,
        ])
        .unwrap();
        let mut system = SlabSystem::of(&a);
        system.add(&b);
        let lo = DVec3::new(system.lo[0], system.lo[1], system.lo[2]);
        let hi = DVec3::new(system.hi[0], system.hi[1], system.hi[2]);
        let origin = (lo + hi) * 0.5;
        let mut planes: SmallVec<[Plane64; 40]> = SmallVec::new();
        for (i, &n) in UNIT_AXES.iter().enumerate().skip(3) {
            let o = n.dot(origin);
            if system.hi[i].is_finite() {
                planes.push(Plane64 {
                    n,
                    d: system.hi[i] - o,
                });
                planes.push(Plane64 {
                    n: -n,
                    d: o - system.lo[i],
                });
            }
        }
        let lp = feasible(lo - origin, hi - origin, &planes, 1e-12);
        for k in 0..3 {
            let e = DVec3::AXES[k];
            planes.push(Plane64 {
                n: e,
                d: hi[k] - origin[k],
            });
            planes.push(Plane64 {
                n: -e,
                d: origin[k] - lo[k],
            });
        }
        let dual = super::super::closest::solve_feasibility(&planes, 1e-12);
        assert_eq!(Some(lp), dual);
        assert!(!lp);
        assert!(!a.overlaps(&b) && !b.overlaps(&a));
    }
}
