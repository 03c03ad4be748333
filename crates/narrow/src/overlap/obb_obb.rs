//! The 15-axis separating axis test (Gottschalk et al. 1996; RTCD 4.4.1).

use super::Overlaps;
use crate::Obb;
use glam::{Mat3A, Vec3A, Vec3Swizzles};

/// Added to every |R_ij|. When two edges are (nearly) parallel their cross product is
/// ~0 and the "|t·L| > r_a + r_b" test becomes "0 > 0" decided by rounding noise; the
/// epsilon makes such axes never separate. It scales with the extents it multiplies, so
/// the false-positive band is ~1e-6 of the box size.
const PARALLEL_EPSILON: f32 = 1e-6;

/// SAT between box A `[-ha, ha]` at the origin and box B with half extents `hb`, axes
/// `r` (columns, in A's frame) and centre `t` (in A's frame).
///
/// The 15 axes are tested in five groups of three, each group one SIMD comparison: A's
/// faces, B's faces, and for each A axis its cross products with all three B axes. The
/// formulas are RTCD's, lane j of a group holding axis j; a group's early exit costs one
/// branch instead of three.
#[inline]
pub(crate) fn boxes_overlap_in_a_frame(ha: Vec3A, hb: Vec3A, r: Mat3A, t: Vec3A) -> bool {
    let eps = Vec3A::splat(PARALLEL_EPSILON);
    // Columns c_j = B_j in A's frame; rows w_i = (A_i · B_0, A_i · B_1, A_i · B_2).
    let cols = [r.x_axis, r.y_axis, r.z_axis];
    let rt = r.transpose();
    let rows = [rt.x_axis, rt.y_axis, rt.z_axis];
    let abs_cols = [
        cols[0].abs() + eps,
        cols[1].abs() + eps,
        cols[2].abs() + eps,
    ];
    let abs_rows = [
        rows[0].abs() + eps,
        rows[1].abs() + eps,
        rows[2].abs() + eps,
    ];

    // A's face axes: |t_i| > ha_i + Σ_j hb_j |r_ij|.
    let rb = abs_cols[0] * hb.x + abs_cols[1] * hb.y + abs_cols[2] * hb.z;
    if t.abs().cmpgt(ha + rb).any() {
        return false;
    }
    // B's face axes: |t · B_j| > Σ_i ha_i |r_ij| + hb_j.
    let tb = rows[0] * t.x + rows[1] * t.y + rows[2] * t.z;
    let ra = abs_rows[0] * ha.x + abs_rows[1] * ha.y + abs_rows[2] * ha.z;
    if tb.abs().cmpgt(ra + hb).any() {
        return false;
    }
    // A_i × B_j, j across the lanes (j1 = j + 1, j2 = j + 2 mod 3 by swizzling).
    let (hb1, hb2) = (hb.yzx(), hb.zxy());
    let ta = t.to_array();
    let hr = ha.to_array();
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let ra = abs_rows[i2] * hr[i1] + abs_rows[i1] * hr[i2];
        let rb = hb1 * abs_rows[i].zxy() + hb2 * abs_rows[i].yzx();
        let tl = rows[i1] * ta[i2] - rows[i2] * ta[i1];
        if tl.abs().cmpgt(ra + rb).any() {
            return false;
        }
    }
    true
}

impl Overlaps<Obb> for Obb {
    #[inline]
    fn overlaps(&self, other: &Obb) -> bool {
        // B in A's frame rounds differently from A in B's: one order for both.
        let (a, b) = super::canonical(self, other, |o| {
            let mut n = [0.0; 15];
            n[..3].copy_from_slice(&o.center.to_array());
            n[3..6].copy_from_slice(&o.half_extents.to_array());
            n[6..].copy_from_slice(&o.axes.to_cols_array());
            n
        });
        let at = Mat3A::from(a.axes).transpose();
        boxes_overlap_in_a_frame(
            a.half_extents.into(),
            b.half_extents.into(),
            at * Mat3A::from(b.axes),
            at * Vec3A::from(b.center - a.center),
        )
    }
}
