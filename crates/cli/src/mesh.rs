//! `impact rays` and `impact inside`: queries against any OBJ mesh from a shell (formats
//! in docs/formats-mesh.md).

use impact_accel::{
    build_structure, load_obj, Degenerate, MeshQuery, ObjObjects, TriMesh, STRUCTURES,
};
use impact_cli::query_files::{parse_points, parse_rays};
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

/// Reads a query file with one of the [`impact_cli::query_files`] readers; errors name
/// the file.
fn read_queries<T>(path: &Path, parse: fn(&str) -> Result<T, String>) -> Result<T, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(&text).map_err(|e| format!("{}: {e}", path.display()))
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
    let rays = read_queries(&args.rays, parse_rays)?;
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
    let points = read_queries(&args.points, parse_points)?;
    let mesh = load_mesh(&args.mesh)?;
    let query = structure(&args.structure, &mesh)?;
    let inside: Vec<bool> = points.iter().map(|&p| query.contains_point(p)).collect();
    write_json(
        &args.output,
        &serde_json::json!({"format": "impact-inside/1", "inside": inside}),
    )
}
