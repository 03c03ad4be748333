//! `impact rays` and `impact inside`: queries against any OBJ mesh from a shell (formats
//! in docs/formats-mesh.md).

use impact_accel::{
    build_structure, load_obj, Degenerate, MeshQuery, ObjObjects, TriMesh, STRUCTURES,
};
use impact_narrow::Ray;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Arguments of `impact rays`.
#[derive(clap::Args)]
pub struct RaysArgs {
    /// The mesh (.obj; all objects merged, triangles in face order).
    mesh: PathBuf,
    /// The rays (impact-rays/1 JSON).
    rays: PathBuf,
    /// Where to write the hits (impact-hits/1 JSON).
    #[arg(short, long)]
    output: PathBuf,
    /// The structure to query: bvh-aabb (default, the fastest), bvh-kdop6/14/18/26,
    /// bvh-sphere, bvh-obb, bvh-capsule, the space partitions kdtree, octree,
    /// loose-octree, grid, bsp (membership by descent on closed meshes), or brute.
    #[arg(long, default_value = "bvh-aabb")]
    structure: String,
}

/// Arguments of `impact inside`.
#[derive(clap::Args)]
pub struct InsideArgs {
    /// The closed mesh (.obj).
    mesh: PathBuf,
    /// The points (impact-points/1 JSON).
    points: PathBuf,
    /// Where to write the answers (impact-inside/1 JSON).
    #[arg(short, long)]
    output: PathBuf,
    /// The structure to query (as for `impact rays`).
    #[arg(long, default_value = "bvh-aabb")]
    structure: String,
}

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

/// Reads and parses a JSON file; errors name the file and the line and column.
fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn check_format(path: &Path, found: &str, expected: &str) -> Result<(), String> {
    if found == expected {
        Ok(())
    } else {
        Err(format!(
            "{}: format is {found:?}, expected {expected:?}",
            path.display()
        ))
    }
}

fn structure<'a>(name: &str, mesh: &'a TriMesh) -> Result<Box<dyn MeshQuery + 'a>, String> {
    build_structure(name, mesh)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| {
            format!(
                "unknown structure {name:?}; one of: {}",
                STRUCTURES.join(", ")
            )
        })
}

fn load_mesh(path: &Path) -> Result<TriMesh, String> {
    load_obj(path, ObjObjects::Merged, Degenerate::Keep).map_err(|e| match e {
        impact_accel::MeshError::Obj { .. } => e.to_string(),
        other => format!("{}: {other}", path.display()),
    })
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), String> {
    let text = serde_json::to_string(value).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
}

/// `impact rays`: the first hit of every ray.
pub fn rays(args: &RaysArgs) -> Result<(), String> {
    let file: RaysFile = read_json(&args.rays)?;
    check_format(&args.rays, &file.format, "impact-rays/1")?;
    let mut rays = Vec::with_capacity(file.rays.len());
    for (i, &(ox, oy, oz, dx, dy, dz, max_t)) in file.rays.iter().enumerate() {
        let ray = Ray::new(glam::Vec3::new(ox, oy, oz), glam::Vec3::new(dx, dy, dz));
        let max_t = max_t.unwrap_or(f32::INFINITY);
        if !ray.is_finite() || max_t.is_nan() || max_t < 0.0 {
            return Err(format!(
                "{}: rays[{i}]: origin and direction must be finite f32 and max_t >= 0 or null",
                args.rays.display()
            ));
        }
        rays.push((ray, max_t));
    }
    let mesh = load_mesh(&args.mesh)?;
    let query = structure(&args.structure, &mesh)?;
    let hits: Vec<serde_json::Value> = rays
        .iter()
        .map(|(ray, max_t)| match query.ray_first(ray, *max_t) {
            Some(h) => serde_json::json!([h.t, h.triangle]),
            None => serde_json::Value::Null,
        })
        .collect();
    write_json(
        &args.output,
        &serde_json::json!({"format": "impact-hits/1", "structure": query.name(), "hits": hits}),
    )
}

/// `impact inside`: membership of every point.
pub fn inside(args: &InsideArgs) -> Result<(), String> {
    let file: PointsFile = read_json(&args.points)?;
    check_format(&args.points, &file.format, "impact-points/1")?;
    if let Some(i) = file
        .points
        .iter()
        .position(|p| p.iter().any(|c| !c.is_finite()))
    {
        return Err(format!(
            "{}: points[{i}]: coordinates must be finite f32",
            args.points.display()
        ));
    }
    let mesh = load_mesh(&args.mesh)?;
    let query = structure(&args.structure, &mesh)?;
    let inside: Vec<bool> = file
        .points
        .iter()
        .map(|&p| query.contains_point(glam::Vec3::from_array(p)))
        .collect();
    write_json(
        &args.output,
        &serde_json::json!({"format": "impact-inside/1", "inside": inside}),
    )
}
