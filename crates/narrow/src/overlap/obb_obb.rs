//! The 15-axis separating axis test (Gottschalk et al. 1996; RTCD 4.4.1).

use super::Overlaps;
use crate::Obb;
use glam::{Mat3, Vec3};

/// Added to every |R_ij|. When two edges are (nearly) parallel their cross product is
/// ~0 and the "|t·L| > r_a + r_b" test becomes "0 > 0" decided by rounding noise; the
/// epsilon makes such axes never separate. It scales with the extents it multiplies, so
/// the false-positive band is ~1e-6 of the box size.
const PARALLEL_EPSILON: f32 = 1e-6;

/// SAT between box A `[-ha, ha]` at the origin and box B with half extents `hb`, axes
/// `r` (columns, in A's frame) and centre `t` (in A's frame).
///
/// Plain arrays rather than `Vec3` indexing: with constant indices after unrolling, the
/// 15 tests compile to straight-line code.
#[inline]
pub(crate) fn boxes_overlap_in_a_frame(ha: Vec3, hb: Vec3, r: Mat3, t: Vec3) -> bool {
    let (ha, hb, t) = (ha.to_array(), hb.to_array(), t.to_array());
    let cols = r.to_cols_array_2d();
    // m[i][j] = A_i · B_j.
    let m = [
        [cols[0][0], cols[1][0], cols[2][0]],
        [cols[0][1], cols[1][1], cols[2][1]],
        [cols[0][2], cols[1][2], cols[2][2]],
    ];
    let mut abs = [[0.0f32; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            abs[i][j] = m[i][j].abs() + PARALLEL_EPSILON;
        }
    }

    // A's face axes.
    for i in 0..3 {
        let rb = hb[0] * abs[i][0] + hb[1] * abs[i][1] + hb[2] * abs[i][2];
        if t[i].abs() > ha[i] + rb {
            return false;
        }
    }
    // B's face axes: t·B_j = Σ_i t_i m_ij.
    for j in 0..3 {
        let tb = t[0] * m[0][j] + t[1] * m[1][j] + t[2] * m[2][j];
        let ra = ha[0] * abs[0][j] + ha[1] * abs[1][j] + ha[2] * abs[2][j];
        if tb.abs() > ra + hb[j] {
            return false;
        }
    }
    // A_i × B_j.
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ha[i1] * abs[i2][j] + ha[i2] * abs[i1][j];
            let rb = hb[j1] * abs[i][j2] + hb[j2] * abs[i][j1];
            let tl = t[i2] * m[i1][j] - t[i1] * m[i2][j];
            if tl.abs() > ra + rb {
                return false;
            }
        }
    }
    true
}

impl Overlaps<Obb> for Obb {
    #[inline]
    fn overlaps(&self, other: &Obb) -> bool {
        let at = self.axes.transpose();
        boxes_overlap_in_a_frame(
            self.half_extents,
            other.half_extents,
            at * other.axes,
            at * (other.center - self.center),
        )
    }
}
