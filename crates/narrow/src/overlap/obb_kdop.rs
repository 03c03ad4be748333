//! OBB against k-DOP: exact.
//!
//! The box's projection onto each k-DOP axis (centre ± Σ |axis · u_k| h_k) rejects
//! exactly when it misses the slab, as does the k-DOP's face box projected onto the box's
//! own axes (the face box contains the k-DOP); the box centre inside the k-DOP accepts.
//! Otherwise the box's six face planes join the k-DOP's slabs in one exact feasibility
//! problem (the dual active-set method in f64, see [`SlabSystem::feasible`]): feasible ⇔
//! overlap. A separating-axis test would need the k-DOP's vertices and its edge
//! directions crossed with the box's (up to 3 × 49 axes); this needs neither.

use super::{symmetric, Overlaps};
use crate::polytope::feasible::SlabSystem;
use crate::polytope::kdop_tolerance;
use crate::{Kdop, Obb};
use glam::DVec3;

impl<const K: usize> Overlaps<Kdop<K>> for Obb {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let tol = kdop_tolerance(kdop) as f32;
        let axes = [self.axes.x_axis, self.axes.y_axis, self.axes.z_axis];
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let axis = Kdop::<K>::axis(i);
            let c = axis.dot(self.center);
            let r = (0..3)
                .map(|k| axis.dot(axes[k]).abs() * self.half_extents[k])
                .sum::<f32>()
                + tol * axis.length();
            if c - r > kdop.max(i) || c + r < kdop.min(i) {
                return false;
            }
        }
        // The k-DOP's face box contains it, so the box's projection onto each of the OBB's
        // axes missing the OBB's slab also separates them exactly.
        let bx = kdop.aabb();
        let (bc, bh) = (bx.center() - self.center, bx.half_extents());
        for (k, u) in axes.iter().enumerate() {
            if u.dot(bc).abs() > self.half_extents[k] + u.abs().dot(bh) + tol {
                return false;
            }
        }
        if kdop.contains(self.center) {
            return true;
        }
        let c = self.center.as_dvec3();
        // The box's planes are exact up to its axes' rounding (~1e-7 of its size).
        let slack = 1e-7 * self.half_extents.as_dvec3().length();
        let mut planes = [(DVec3::ZERO, 0.0f64); 6];
        for k in 0..3 {
            let n = axes[k].as_dvec3().normalize();
            let h = self.half_extents[k] as f64 + slack;
            planes[2 * k] = (n, n.dot(c) + h);
            planes[2 * k + 1] = (-n, h - n.dot(c));
        }
        SlabSystem::of(kdop).feasible(&planes)
    }
}
symmetric!(const K: Obb, Kdop<K>);
