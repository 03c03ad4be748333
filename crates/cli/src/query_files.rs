//! impact-rays/1 and impact-points/1: the JSON query files of `impact rays` and
//! `impact inside`. The readers take the file's text and return the validated queries,
//! or a message saying what is wrong and where (the caller adds the file name).

use glam::Vec3;
use impact_narrow::Ray;
use serde::Deserialize;

/// One entry of impact-rays/1: origin, direction, `max_t` (`null` for ∞).
type RayEntry = (f32, f32, f32, f32, f32, f32, Option<f32>);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RaysFile {
    format: String,
    rays: Vec<RayEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointsFile {
    format: String,
    points: Vec<[f32; 3]>,
}

fn check_format(found: &str, expected: &str) -> Result<(), String> {
    if found == expected {
        Ok(())
    } else {
        Err(format!("format is {found:?}, expected {expected:?}"))
    }
}

/// The rays of an impact-rays/1 file with their `max_t` (∞ for `null`).
///
/// Errors: not JSON of that shape (with the line and column), another format, a
/// non-finite origin or direction, a `max_t` that is negative or NaN.
pub fn parse_rays(text: &str) -> Result<Vec<(Ray, f32)>, String> {
    let file: RaysFile = serde_json::from_str(text).map_err(|e| e.to_string())?;
    check_format(&file.format, "impact-rays/1")?;
    let mut rays = Vec::with_capacity(file.rays.len());
    for (i, &(ox, oy, oz, dx, dy, dz, max_t)) in file.rays.iter().enumerate() {
        let ray = Ray::new(Vec3::new(ox, oy, oz), Vec3::new(dx, dy, dz));
        let max_t = max_t.unwrap_or(f32::INFINITY);
        if !ray.is_finite() || max_t.is_nan() || max_t < 0.0 {
            return Err(format!(
                "rays[{i}]: origin and direction must be finite f32 and max_t >= 0 or null"
            ));
        }
        rays.push((ray, max_t));
    }
    Ok(rays)
}

/// The points of an impact-points/1 file.
///
/// Errors: not JSON of that shape (with the line and column), another format, a
/// non-finite coordinate.
pub fn parse_points(text: &str) -> Result<Vec<Vec3>, String> {
    let file: PointsFile = serde_json::from_str(text).map_err(|e| e.to_string())?;
    check_format(&file.format, "impact-points/1")?;
    if let Some(i) = file
        .points
        .iter()
        .position(|p| p.iter().any(|c| !c.is_finite()))
    {
        return Err(format!("points[{i}]: coordinates must be finite f32"));
    }
    Ok(file.points.into_iter().map(Vec3::from_array).collect())
}
