use super::hull::convex_hull;
use super::linalg::complete_frame;
use crate::error::ShapeError;
use crate::Obb;
use glam::{DMat3, DVec2, DVec3, Mat3, Vec3};

/// Hull faces tried as box axes, largest first: enough to find the faces a good box rests
/// on (big faces) without spending O(faces) rectangle searches on finely sampled curves.
const FACE_CANDIDATES: usize = 64;

/// A tight oriented box around the points.
///
/// 1. Convex hull; PCA of the hull *surface* (area-weighted covariance, Gottschalk et al.
///    1996), so that the axes do not depend on the sampling density.
/// 2. Refinement: for each candidate axis `n` — the three world axes, the three PCA axes
///    and the normals of the 64 largest hull faces — the hull is
///    projected onto the plane normal to `n` and the minimum-area enclosing rectangle of
///    the projection (one side flush with an edge of its 2D hull, Freeman & Shapira 1975)
///    gives the best box with `n` as an axis. The smallest volume wins. This includes
///    "rotations about each PCA axis" exactly, and with the world axes it guarantees the
///    box is never larger than the AABB.
/// 3. Extents are taken from the f32 local coordinates `contains` computes, so every
///    point is inside without any slack.
///
/// ```
/// use impact_narrow::fit;
/// use glam::{Quat, Vec3};
/// let q = Quat::from_rotation_z(0.6) * Quat::from_rotation_x(0.3);
/// let cube: Vec<Vec3> = (0..8)
///     .map(|i| q * Vec3::new((i & 1) as f32 * 4.0, ((i >> 1) & 1) as f32 * 2.0, ((i >> 2) & 1) as f32))
///     .collect();
/// let obb = fit::obb(&cube).unwrap();
/// assert!((obb.volume() - 8.0).abs() < 1e-4); // the 4 × 2 × 1 box itself
/// assert!(cube.iter().all(|&p| obb.contains(p)));
/// ```
pub fn obb(points: &[Vec3]) -> Result<Obb, ShapeError> {
    let hull = convex_hull(points)?;
    let (q, pca) = hull.principal_axes();

    let mut axes = vec![
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        pca.x_axis,
        pca.y_axis,
        pca.z_axis,
    ];
    let mut faces: Vec<(f64, DVec3)> = hull
        .faces()
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| q[i as usize]);
            let n = (b - a).cross(c - a);
            (n.length(), n.normalize_or_zero())
        })
        .filter(|(area, _)| *area > 0.0)
        .collect();
    faces.sort_by(|x, y| y.0.total_cmp(&x.0));
    for (_, n) in faces {
        if axes.len() >= 6 + FACE_CANDIDATES {
            break;
        }
        if axes.iter().all(|a| a.dot(n).abs() < 1.0 - 1e-9) {
            axes.push(n);
        }
    }

    let mut best = (f64::INFINITY, DMat3::IDENTITY);
    for n in axes {
        let frame = best_frame_around(&q, n);
        let v = box_volume(&q, &frame);
        if v < best.0 {
            best = (v, frame);
        }
    }
    let obb = box_in_frame(points, &q, best.1);
    // Points near f32::MAX can overflow the local coordinates.
    if !(obb.center.is_finite() && obb.half_extents.is_finite()) {
        return Err(ShapeError::NonFinite { what: "fitted OBB" });
    }
    Ok(obb)
}

/// The box with axis `n` of least volume: `n` plus the minimum-area rectangle of the
/// points projected onto the plane normal to it.
fn best_frame_around(q: &[DVec3], n: DVec3) -> DMat3 {
    let (e1, e2) = complete_frame(n);
    let flat: Vec<DVec2> = q
        .iter()
        .map(|&p| DVec2::new(p.dot(e1), p.dot(e2)))
        .collect();
    let d = min_area_rectangle_direction(&flat);
    let a0 = e1 * d.x + e2 * d.y;
    DMat3::from_cols(a0, n.cross(a0), n)
}

fn box_volume(q: &[DVec3], frame: &DMat3) -> f64 {
    (0..3)
        .map(|k| {
            let axis = frame.col(k);
            let (lo, hi) = q
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    let s = p.dot(axis);
                    (lo.min(s), hi.max(s))
                });
            hi - lo
        })
        .product()
}

/// The f32 box with the given axes: centre from the f64 extents, half extents from the
/// very f32 local coordinates [`Obb::contains`] compares.
fn box_in_frame(points: &[Vec3], q: &[DVec3], frame: DMat3) -> Obb {
    let axes = Mat3::from_cols(
        frame.x_axis.as_vec3().normalize(),
        frame.y_axis.as_vec3().normalize(),
        frame.z_axis.as_vec3().normalize(),
    );
    let mut center = DVec3::ZERO;
    for k in 0..3 {
        let axis = axes.col(k).as_dvec3();
        let (lo, hi) = q
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let s = p.dot(axis);
                (lo.min(s), hi.max(s))
            });
        center += axis * (0.5 * (lo + hi));
    }
    let mut obb = Obb {
        center: center.as_vec3(),
        half_extents: Vec3::ZERO,
        axes,
    };
    obb.half_extents = points
        .iter()
        .fold(Vec3::ZERO, |h, &p| h.max(obb.to_local(p).abs()));
    obb
}

/// The unit direction of one side of the minimum-area rectangle around 2D points.
fn min_area_rectangle_direction(p: &[DVec2]) -> DVec2 {
    let hull = convex_hull_2d(p);
    let mut best = (f64::INFINITY, DVec2::X);
    for i in 0..hull.len() {
        let Some(d) = (hull[(i + 1) % hull.len()] - hull[i]).try_normalize() else {
            continue;
        };
        let perp = d.perp();
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for &v in &hull {
            let s = DVec2::new(v.dot(d), v.dot(perp));
            lo = lo.min(s);
            hi = hi.max(s);
        }
        let area = (hi - lo).x * (hi - lo).y;
        if area < best.0 {
            best = (area, d);
        }
    }
    best.1
}

/// Andrew's monotone chain, counter-clockwise, collinear points dropped.
fn convex_hull_2d(p: &[DVec2]) -> Vec<DVec2> {
    let mut s = p.to_vec();
    s.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    s.dedup();
    if s.len() < 3 {
        return s;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * s.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(s.iter())
        } else {
            Box::new(s.iter().rev())
        };
        for &v in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], v) <= 0.0
            {
                hull.pop();
            }
            hull.push(v);
        }
        hull.pop(); // the last point starts the other chain
    }
    hull
}
