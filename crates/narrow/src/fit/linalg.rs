//! f64 helpers for the fits: covariance, symmetric eigenvectors, frames.

use glam::{DMat3, DVec3};

/// Eigenvectors of a symmetric 3×3 matrix as the columns of a right-handed rotation,
/// ordered by decreasing eigenvalue (ties keep the Jacobi order, which is deterministic).
///
/// Cyclic Jacobi rotations: unconditionally convergent for symmetric matrices and
/// accurate for the small, well-scaled covariances used here.
pub(crate) fn symmetric_eigenvectors(m: DMat3) -> DMat3 {
    let mut a = m.to_cols_array_2d(); // a[col][row]; symmetric, so the layout is moot
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    let scale = m.to_cols_array().iter().fold(0.0f64, |s, x| s.max(x.abs()));
    if scale == 0.0 {
        return DMat3::IDENTITY;
    }
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-15 * scale {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() <= 1e-300 {
                continue;
            }
            // The rotation angle that zeroes a[p][q] (Golub & Van Loan 8.4).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (row_p, row_q) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * row_p[k] - s * row_q[k];
                a[q][k] = s * row_p[k] + c * row_q[k];
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // v[i][j]: row i, column j of the eigenvector matrix (v was rotated on the right).
    let column = |j: usize| DVec3::new(v[0][j], v[1][j], v[2][j]);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let x = column(order[0]).normalize();
    let y = (column(order[1]) - x * x.dot(column(order[1]))).normalize();
    DMat3::from_cols(x, y, x.cross(y))
}

/// Mean and covariance of a point set.
pub(crate) fn point_covariance(points: &[DVec3]) -> (DVec3, DMat3) {
    let n = points.len() as f64;
    let mean = points.iter().copied().sum::<DVec3>() / n;
    let mut c = DMat3::ZERO;
    for &p in points {
        let d = p - mean;
        c += outer(d, d);
    }
    (mean, c * (1.0 / n))
}

/// Mean and covariance of a closed triangulated surface with the area as density
/// (Gottschalk, Lin, Manocha 1996): unlike the vertex covariance, it does not depend on
/// how densely each part of the surface was sampled.
pub(crate) fn surface_covariance(vertices: &[DVec3], faces: &[[u32; 3]]) -> Option<(DVec3, DMat3)> {
    let mut area = 0.0;
    let mut mean = DVec3::ZERO;
    let mut second = DMat3::ZERO;
    // Relative to one vertex, so that far-away shapes keep their precision.
    let o = *vertices.first()?;
    for f in faces {
        let [p, q, r] = f.map(|i| vertices[i as usize] - o);
        let a = 0.5 * (q - p).cross(r - p).length();
        let m = (p + q + r) / 3.0;
        area += a;
        mean += m * a;
        second += (outer(m, m) * 9.0 + outer(p, p) + outer(q, q) + outer(r, r)) * (a / 12.0);
    }
    if area <= 0.0 || area.is_nan() {
        return None;
    }
    let mean = mean / area;
    Some((mean + o, second * (1.0 / area) - outer(mean, mean)))
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Two unit vectors completing `n` (unit) to a right-handed orthonormal frame.
pub(crate) fn complete_frame(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
    let e1 = n.cross(helper).normalize();
    (e1, n.cross(e1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_recovers_a_rotated_diagonal() {
        let r = DMat3::from_quat(glam::DQuat::from_axis_angle(
            DVec3::new(1.0, 2.0, 3.0).normalize(),
            0.7,
        ));
        let m = r * DMat3::from_diagonal(DVec3::new(1.0, 9.0, 4.0)) * r.transpose();
        let v = symmetric_eigenvectors(m);
        // Largest eigenvalue first: r's y column, then z, then x (up to sign).
        for (col, expect) in [(0, 1), (1, 2), (2, 0)] {
            assert!((v.col(col).dot(r.col(expect)).abs() - 1.0).abs() < 1e-12);
        }
        assert!((v.determinant() - 1.0).abs() < 1e-12);
    }
}
