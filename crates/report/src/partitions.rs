//! Section "Object or space partitioning": the BVH against the grid, the octrees, the
//! kd-tree and the BSP tree on the same meshes and rays.
//!
//! Meshes: the teapot in the stadium (a dense torus in a sparse bowl), a terrain, a closed
//! torus and a uniform soup. Per structure and mesh: build time, bytes per triangle, the
//! regions visited and triangles tested per first-hit ray, ns per first-hit ray (camera
//! rays), per any-hit ray (random segments) and, on the closed torus, per membership
//! query.

use crate::plot::{self, Chart, Series};
use crate::table::{sig, Table};
use crate::timing::ns_per_call;
use crate::{ReportConfig, ReportError};
use glam::Vec3;
use impact_accel::{
    generate, BspOptions, BspTree, BuildOptions, Bvh, Grid, GridOptions, KdOptions, KdTree,
    MeshHit, Octree, OctreeOptions, TraversalStats, TriMesh,
};
use impact_narrow::{Aabb, Ray};
use plotters::prelude::SeriesLabelPosition;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One structure on one mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionRow {
    /// The mesh.
    pub mesh: &'static str,
    /// The structure's `--structure` name.
    pub structure: &'static str,
    /// Build time, ms.
    pub build_ms: f64,
    /// Bytes held per triangle.
    pub bytes_per_triangle: f64,
    /// Regions (nodes, cells) visited per first-hit ray.
    pub nodes_per_ray: f64,
    /// Triangles tested per first-hit ray.
    pub triangles_per_ray: f64,
    /// ns per first-hit ray.
    pub first_ns: f64,
    /// ns per any-hit ray.
    pub any_ns: f64,
    /// ns per membership query (closed meshes), NaN otherwise.
    pub inside_ns: f64,
}

enum Structure {
    Bvh(Bvh<Aabb>),
    Kd(KdTree),
    Oct(Octree),
    Grid(Grid),
    Bsp(BspTree),
}

macro_rules! each {
    ($s:expr, $x:ident => $e:expr) => {
        match $s {
            Structure::Bvh($x) => $e,
            Structure::Kd($x) => $e,
            Structure::Oct($x) => $e,
            Structure::Grid($x) => $e,
            Structure::Bsp($x) => $e,
        }
    };
}

impl Structure {
    fn build(name: &str, mesh: &TriMesh) -> Result<Structure, ReportError> {
        let e = |e: impact_accel::MeshError| ReportError::Input(e.to_string());
        Ok(match name {
            "bvh-aabb" => Structure::Bvh(Bvh::build(mesh, BuildOptions::default()).map_err(e)?),
            "kdtree" => Structure::Kd(KdTree::build(mesh, KdOptions::default()).map_err(e)?),
            "octree" => Structure::Oct(Octree::build(mesh, OctreeOptions::plain()).map_err(e)?),
            "loose-octree" => {
                Structure::Oct(Octree::build(mesh, OctreeOptions::loose()).map_err(e)?)
            }
            "grid" => Structure::Grid(Grid::build(mesh, GridOptions::default()).map_err(e)?),
            _ => Structure::Bsp(BspTree::build(mesh, BspOptions::default()).map_err(e)?),
        })
    }
    fn bytes(&self) -> usize {
        each!(self, x => x.memory_bytes())
    }
    fn first(&self, r: &Ray, stats: &mut TraversalStats) -> Option<MeshHit> {
        each!(self, x => x.ray_first_counted(r, f32::INFINITY, stats))
    }
    fn any(&self, r: &Ray, t: f32) -> bool {
        each!(self, x => x.ray_any(r, t))
    }
    fn inside(&self, p: Vec3) -> bool {
        each!(self, x => x.contains_point(p))
    }
}

const STRUCTURES: [&str; 6] = [
    "bvh-aabb",
    "kdtree",
    "octree",
    "loose-octree",
    "grid",
    "bsp",
];

struct Scene {
    name: &'static str,
    mesh: TriMesh,
    camera: Vec<Ray>,
    segments: Vec<(Ray, f32)>,
}

fn scenes(config: &ReportConfig) -> Result<Vec<Scene>, ReportError> {
    let e = |e: impact_accel::MeshError| ReportError::Input(e.to_string());
    let q = config.quick;
    let meshes = [
        (
            "teapot in stadium",
            generate::teapot_in_stadium(if q { 800 } else { 50_000 }).map_err(e)?,
            Vec3::new(0.0, -5.0, 1.5),
            Vec3::ZERO,
        ),
        (
            "terrain",
            generate::terrain(
                if q { 24 } else { 200 },
                if q { 24 } else { 200 },
                100.0,
                12.0,
                1,
            )
            .map_err(e)?,
            Vec3::new(50.0, -30.0, 50.0),
            Vec3::new(50.0, 50.0, 0.0),
        ),
        (
            "torus",
            generate::torus_with_triangles(if q { 800 } else { 20_000 }).map_err(e)?,
            Vec3::new(0.0, -4.0, 2.0),
            Vec3::ZERO,
        ),
        (
            "soup",
            generate::soup(if q { 800 } else { 20_000 }, 10.0, 0.4, 3).map_err(e)?,
            Vec3::new(0.0, -25.0, 5.0),
            Vec3::ZERO,
        ),
    ];
    let side = if q { 24 } else { 96 };
    Ok(meshes
        .into_iter()
        .map(|(name, mesh, eye, target)| {
            let b = mesh.aabb();
            let around = generate::around(&mesh);
            let reach = 0.2 * (b.max - b.min).length();
            let segments = generate::random_rays(&around, side * side, config.seed)
                .into_iter()
                .enumerate()
                .map(|(i, r)| (r, reach * (i % 7 + 1) as f32 / 7.0))
                .collect();
            Scene {
                name,
                camera: generate::camera_rays(eye, target, 0.9, side as u32, side as u32),
                segments,
                mesh,
            }
        })
        .collect())
}

/// Measures every structure on every mesh.
pub(crate) fn measure(config: &ReportConfig) -> Result<Vec<PartitionRow>, ReportError> {
    let mut rows = Vec::new();
    for s in scenes(config)? {
        let n = s.mesh.triangles().len() as f64;
        let points: Vec<Vec3> = s
            .segments
            .iter()
            .take(1024)
            .map(|(r, _)| r.origin)
            .collect();
        for name in STRUCTURES {
            let t = Instant::now();
            let q = Structure::build(name, &s.mesh)?;
            let build_ms = t.elapsed().as_secs_f64() * 1e3;
            let mut stats = TraversalStats::default();
            for r in &s.camera {
                black_box(q.first(r, &mut stats));
            }
            let rays = s.camera.len() as f64;
            let b = config.timing_budget;
            let first_ns = ns_per_call(b, || {
                let mut st = TraversalStats::default();
                s.camera
                    .iter()
                    .filter(|r| q.first(r, &mut st).is_some())
                    .count()
            }) / rays;
            let any_ns = ns_per_call(b, || {
                s.segments.iter().filter(|(r, t)| q.any(r, *t)).count()
            }) / s.segments.len() as f64;
            let inside_ns = if s.mesh.is_watertight() {
                ns_per_call(b, || points.iter().filter(|p| q.inside(**p)).count())
                    / points.len() as f64
            } else {
                f64::NAN
            };
            rows.push(PartitionRow {
                mesh: s.name,
                structure: name,
                build_ms,
                bytes_per_triangle: q.bytes() as f64 / n,
                nodes_per_ray: stats.nodes as f64 / rays,
                triangles_per_ray: stats.triangles as f64 / rays,
                first_ns,
                any_ns,
                inside_ns,
            });
        }
    }
    Ok(rows)
}

/// Ray time against build time, one series per structure, a point per mesh.
pub(crate) fn plot(rows: &[PartitionRow], dir: &Path) -> Result<PathBuf, ReportError> {
    let series: Vec<Series> = STRUCTURES
        .iter()
        .map(|name| Series {
            name: name.to_string(),
            points: rows
                .iter()
                .filter(|r| r.structure == *name)
                .map(|r| (r.build_ms, r.first_ns))
                .collect(),
        })
        .collect();
    plot::draw(
        dir,
        &Chart {
            file: "partitions.svg",
            title: "ns per first-hit ray against build ms (one point per mesh)",
            x_label: "build ms (log)",
            y_label: "ns per first-hit ray (log)",
            log_x: true,
            log_y: true,
            lines: false,
            legend: Some(SeriesLabelPosition::UpperRight),
        },
        &series,
        &[],
    )
}

fn find<'a>(rows: &'a [PartitionRow], mesh: &str, structure: &str) -> Option<&'a PartitionRow> {
    rows.iter()
        .find(|r| r.mesh == mesh && r.structure == structure)
}

/// The markdown of the section.
pub(crate) fn section(config: &ReportConfig, rows: &[PartitionRow]) -> String {
    let mut s = String::from("## 6. Object or space partitioning\n\n");
    s.push_str(
        "The BVH (`bvh-aabb`, object partitioning) against the space partitions on the same \
         meshes: `kdtree` (SAH, clipped candidates), `octree` and `loose-octree`, `grid` \
         (3D-DDA, mailboxed) and `bsp` (balanced axis-aligned cells, classified in or out \
         on closed meshes). First \
         hits: camera rays; any hits: random segments; membership: random points, torus \
         only. Every structure returns what brute force returns \
         (`crates/accel/tests/space_partitions.rs`). ![](partitions.svg)\n\n",
    );
    let mut t = Table::new(&[
        "mesh",
        "structure",
        "build ms",
        "bytes / triangle",
        "nodes / ray",
        "triangles / ray",
        "ns first hit",
        "ns any hit",
        "ns membership",
    ]);
    for r in rows {
        t.row(vec![
            r.mesh.to_string(),
            r.structure.to_string(),
            sig(r.build_ms),
            sig(r.bytes_per_triangle),
            sig(r.nodes_per_ray),
            sig(r.triangles_per_ray),
            sig(r.first_ns),
            sig(r.any_ns),
            sig(r.inside_ns),
        ]);
    }
    s.push_str(&t.render());
    // The typology, from this run's numbers.
    let ratio = |mesh: &str, a: &str, b: &str, f: fn(&PartitionRow) -> f64| match (
        find(rows, mesh, a),
        find(rows, mesh, b),
    ) {
        (Some(x), Some(y)) => f(x) / f(y),
        _ => f64::NAN,
    };
    let first = |r: &PartitionRow| r.first_ns;
    let tests = |r: &PartitionRow| r.triangles_per_ray;
    s.push_str(&format!(
        "From these numbers: the grid's first hits cost {}× the BVH's on the uniform soup and \
         {}× on the torus, but {}× on the teapot in the stadium, where it tests {}× as many \
         triangles per ray: it wins where triangles are spread evenly and collapses where \
         they cluster. The kd-tree, adaptive, stays at {}× (teapot) and {}× (soup) of the \
         BVH. The loose octree stores each triangle once ({} against {} bytes per triangle \
         for the plain octree on the torus) and pays {}× the plain octree's ray time. The \
         BSP tree's membership (a descent to the point's cell, then its few triangles: \
         none in a cell wholly inside or outside) costs {}× ray parity through the BVH on \
         the torus.\n\n",
        sig(ratio("soup", "grid", "bvh-aabb", first)),
        sig(ratio("torus", "grid", "bvh-aabb", first)),
        sig(ratio("teapot in stadium", "grid", "bvh-aabb", first)),
        sig(ratio("teapot in stadium", "grid", "bvh-aabb", tests)),
        sig(ratio("teapot in stadium", "kdtree", "bvh-aabb", first)),
        sig(ratio("soup", "kdtree", "bvh-aabb", first)),
        sig(find(rows, "torus", "loose-octree").map_or(f64::NAN, |r| r.bytes_per_triangle)),
        sig(find(rows, "torus", "octree").map_or(f64::NAN, |r| r.bytes_per_triangle)),
        sig(ratio("torus", "loose-octree", "octree", first)),
        sig(ratio("torus", "bsp", "bvh-aabb", |r| r.inside_ns)),
    ));
    if config.quick {
        s.push_str("*(quick mode: small meshes)*\n\n");
    }
    s
}
