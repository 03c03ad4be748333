//! Multiple bounding volumes: a union of a small number (2–3) of simple volumes is
//! often tighter than one volume of a more complex kind. The point set is split by
//! principal component analysis (the part with the largest spread is cut at the median
//! of its principal axis, until there are enough parts) and each part is fitted on
//! its own with impact-narrow's [`fit`](impact_narrow::fit).

use glam::{DMat3, DVec3, Vec3};
use impact_narrow::ShapeError;

/// The fewest points a part keeps: every volume kind can be fitted to that many.
pub const MIN_PART_POINTS: usize = 4;

/// The principal axis (largest eigenvalue of the covariance) and that eigenvalue, by
/// power iteration from a fixed start, in f64.
fn principal_axis(points: &[Vec3]) -> (DVec3, f64) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / n;
    let mut c = DMat3::ZERO;
    for p in points {
        let d = p.as_dvec3() - mean;
        c += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    c *= 1.0 / n;
    // Start from the widest coordinate axis, so a degenerate spread still gets an axis.
    let diag = DVec3::new(c.x_axis.x, c.y_axis.y, c.z_axis.z);
    let mut v = if diag.x >= diag.y && diag.x >= diag.z {
        DVec3::X
    } else if diag.y >= diag.z {
        DVec3::Y
    } else {
        DVec3::Z
    } + DVec3::splat(1e-3);
    for _ in 0..64 {
        let w = c * v;
        let len = w.length();
        if !(len > 0.0 && len.is_finite()) {
            break;
        }
        v = w / len;
    }
    let v = v.normalize_or(DVec3::X);
    (v, v.dot(c * v))
}

/// Splits `points` into `parts` groups (1 to 3; fewer when a cut would leave a part
/// with under [`MIN_PART_POINTS`] points), deterministically: the group with the
/// largest principal spread is cut at the median of its projections on its principal
/// axis (ties in input order).
///
/// ```
/// use impact_accel::split_points;
/// use glam::Vec3;
/// // An L: a bar along x and a bar along y.
/// let mut pts: Vec<Vec3> = (0..40).map(|i| Vec3::new(i as f32 * 0.1, 0.0, 0.0)).collect();
/// pts.extend((1..40).map(|i| Vec3::new(0.0, i as f32 * 0.1, 0.0)));
/// let parts = split_points(&pts, 2);
/// assert_eq!(parts.len(), 2);
/// assert_eq!(parts.iter().map(Vec::len).sum::<usize>(), pts.len());
/// ```
pub fn split_points(points: &[Vec3], parts: usize) -> Vec<Vec<Vec3>> {
    let mut groups = vec![points.to_vec()];
    while groups.len() < parts.clamp(1, 3) {
        let (g, axis) = groups
            .iter()
            .enumerate()
            .map(|(i, g)| (i, principal_axis(g)))
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1).then(b.0.cmp(&a.0)))
            .map(|(i, (axis, _))| (i, axis))
            .unwrap_or((0, DVec3::X));
        if groups[g].len() < 2 * MIN_PART_POINTS {
            break;
        }
        let mut keyed: Vec<(f64, usize)> = groups[g]
            .iter()
            .enumerate()
            .map(|(i, p)| (p.as_dvec3().dot(axis), i))
            .collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let half = keyed.len() / 2;
        let source = std::mem::take(&mut groups[g]);
        let low: Vec<Vec3> = keyed[..half].iter().map(|&(_, i)| source[i]).collect();
        let high: Vec<Vec3> = keyed[half..].iter().map(|&(_, i)| source[i]).collect();
        groups[g] = low;
        groups.push(high);
    }
    groups
}

/// The union of `parts` volumes bounding `points`: [`split_points`], then `fit` on each
/// part.
///
/// ```
/// use impact_accel::fit_union;
/// use impact_narrow::{fit, Sphere};
/// use glam::Vec3;
/// let pts: Vec<Vec3> = (0..100).map(|i| Vec3::new(i as f32 * 0.1, 0.0, 0.0)).collect();
/// let one = fit_union(&pts, 1, fit::sphere).unwrap();
/// let two = fit_union(&pts, 2, fit::sphere).unwrap();
/// let volume = |s: &[Sphere]| s.iter().map(|s| s.radius.powi(3)).sum::<f32>();
/// assert!(volume(&two) < 0.5 * volume(&one));
/// ```
pub fn fit_union<V>(
    points: &[Vec3],
    parts: usize,
    fit: impl Fn(&[Vec3]) -> Result<V, ShapeError>,
) -> Result<Vec<V>, ShapeError> {
    split_points(points, parts).iter().map(|p| fit(p)).collect()
}
