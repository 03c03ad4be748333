//! OBB against k-DOP: exact.
//!
//! The box's projection onto each k-DOP axis (centre ± Σ |axis · u_k| h_k) rejects
//! exactly when it misses the slab, and the box centre inside the k-DOP accepts.
//! Otherwise the box's six face planes join the k-DOP's slabs in one exact linear
//! program (Seidel's method in f64, see [`SlabSystem::feasible`]): feasible ⇔ overlap.
//! A separating-axis test would need the k-DOP's vertices and its edge directions
//! crossed with the box's (up to 3 × 49 axes); the LP needs neither.

use super::{symmetric, Overlaps};
use crate::polytope::feasible::SlabSystem;
use crate::{Kdop, Obb};
use glam::DVec3;

impl<const K: usize> Overlaps<Kdop<K>> for Obb {
    fn overlaps(&self, kdop: &Kdop<K>) -> bool {
        let system = SlabSystem::of(kdop);
        let tol = system.tolerance();
        let axes = [self.axes.x_axis, self.axes.y_axis, self.axes.z_axis];
        for i in 0..Kdop::<K>::AXIS_COUNT {
            let axis = Kdop::<K>::axis(i);
            let c = axis.dot(self.center);
            let r = (0..3)
                .map(|k| axis.dot(axes[k]).abs() * self.half_extents[k])
                .sum::<f32>()
                + tol as f32 * axis.length();
            if c - r > kdop.max(i) || c + r < kdop.min(i) {
                return false;
            }
        }
        if kdop.contains(self.center) {
            return true;
        }
        let c = self.center.as_dvec3();
        let mut planes = [(DVec3::ZERO, 0.0f64); 6];
        for k in 0..3 {
            let n = axes[k].as_dvec3().normalize();
            let h = self.half_extents[k] as f64;
            planes[2 * k] = (n, n.dot(c) + h);
            planes[2 * k + 1] = (-n, h - n.dot(c));
        }
        system.feasible(&planes, tol)
    }
}
symmetric!(const K: Obb, Kdop<K>);
