//! Section 5: the BVH over each volume kind on the meshes of the ray benchmarks
//! (teapot in a stadium, terrain, torus): build time, memory, nodes visited and
//! triangles tested per first-hit ray, ns per ray, and the cost model
//! T = N_v·C_v + N_p·C_p against the measured time.
//!
//! Every kind is traversed by the same binary descent ([`Bvh::ray_first_binary`]), so
//! the rows differ only in the volume: N_v = 2 × nodes visited (both children's volumes
//! are tested at each), C_v = ns per conservative ray entry of the kind, N_p = triangles
//! tested, C_p = ns per watertight ray–triangle test. The AABB's 4-wide layout, which
//! first hits use by default, is the last column.

use crate::cost_model::{with_volume, BVH_KINDS};
use crate::plot::{self, Chart, Series};
use crate::table::{sig, Table};
use crate::timing::ns_per_call;
use crate::volumes::Kind;
use crate::{Progress, ReportConfig, ReportError};
use glam::Vec3;
use impact_accel::triangle::{intersect, PreparedRay};
use impact_accel::{generate, BoundingVolume, BuildOptions, Bvh, TraversalStats, TriMesh};
use impact_narrow::Ray;
use impact_rng::SplitMix64;
use plotters::prelude::SeriesLabelPosition;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// One mesh and volume kind.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhVolumeRow {
    /// The mesh's name.
    pub mesh: &'static str,
    /// Its triangles.
    pub triangles: usize,
    /// The volume kind.
    pub kind: Kind,
    /// Build time, ms (the faster of two builds).
    pub build_ms: f64,
    /// [`Bvh::memory_bytes`] per triangle.
    pub bytes_per_triangle: f64,
    /// Inner nodes visited per ray, mean.
    pub nodes: f64,
    /// Triangles tested per ray, mean.
    pub triangles_tested: f64,
    /// C_v: ns per ray entry test of one volume.
    pub c_v: f64,
    /// C_p: ns per ray–triangle test.
    pub c_p: f64,
    /// The model's T = 2·nodes·C_v + triangles·C_p, ns per ray.
    pub predicted_ns: f64,
    /// Measured binary traversal, ns per ray.
    pub measured_ns: f64,
    /// Measured [`Bvh::ray_first`] (the AABB's 4-wide layout; the binary descent for
    /// the others), ns per ray.
    pub library_ns: f64,
    /// Rays that hit (the same for every kind).
    pub hits: usize,
}

struct Scene {
    name: &'static str,
    mesh: TriMesh,
    eye: Vec3,
    target: Vec3,
    /// Every kind, or only those whose parents merge their children's volumes (the
    /// others refit each node from its triangles: slow on the large meshes).
    all_kinds: bool,
}

fn scenes(config: &ReportConfig) -> Result<Vec<Scene>, ReportError> {
    let err = |e: impact_accel::MeshError| ReportError::Input(format!("BVH volumes mesh: {e}"));
    let (teapot, side, torus) = if config.quick {
        (4_000, 40, 1_000)
    } else {
        (250_000, 708, 10_000)
    };
    Ok(vec![
        Scene {
            name: "teapot-in-stadium",
            mesh: generate::teapot_in_stadium(teapot).map_err(err)?,
            eye: Vec3::new(0.0, -5.0, 1.5),
            target: Vec3::ZERO,
            all_kinds: config.quick,
        },
        Scene {
            name: "terrain",
            mesh: generate::terrain(side, side, 100.0, 12.0, 1).map_err(err)?,
            eye: Vec3::new(50.0, -30.0, 50.0),
            target: Vec3::new(50.0, 50.0, 0.0),
            all_kinds: config.quick,
        },
        Scene {
            name: "torus",
            mesh: generate::torus_with_triangles(torus).map_err(err)?,
            eye: Vec3::new(0.0, -4.0, 2.0),
            target: Vec3::ZERO,
            all_kinds: true,
        },
    ])
}

fn kinds(scene: &Scene) -> impl Iterator<Item = Kind> + '_ {
    BVH_KINDS.into_iter().filter(|k| {
        scene.all_kinds
            || matches!(
                k,
                Kind::Aabb | Kind::Kdop6 | Kind::Kdop14 | Kind::Kdop18 | Kind::Kdop26
            )
    })
}

/// The camera image's side in rays.
fn image_side(config: &ReportConfig) -> u32 {
    if config.quick {
        24
    } else {
        128
    }
}

pub(crate) fn work_units(config: &ReportConfig) -> u64 {
    // Scenes are built in `measure`; the unit count follows the same rule.
    let big = if config.quick { 8 } else { 5 };
    (2 * big + BVH_KINDS.len()) as u64
}

pub(crate) fn measure(
    config: &ReportConfig,
    progress: &Progress,
) -> Result<Vec<BvhVolumeRow>, ReportError> {
    let side = image_side(config);
    let mut rows = Vec::new();
    for scene in scenes(config)? {
        let rays = generate::camera_rays(scene.eye, scene.target, 0.9, side, side);
        for kind in kinds(&scene) {
            let row = with_volume!(kind, measure_kind(&scene, kind, &rays, config))?;
            rows.push(row);
            progress.tick("BVH volumes on meshes");
        }
    }
    Ok(rows)
}

fn measure_kind<V: BoundingVolume>(
    scene: &Scene,
    kind: Kind,
    rays: &[Ray],
    config: &ReportConfig,
) -> Result<BvhVolumeRow, ReportError> {
    let build = || {
        let t = Instant::now();
        Bvh::<V>::build(&scene.mesh, BuildOptions::default())
            .map(|b| (b, t.elapsed().as_secs_f64() * 1e3))
            .map_err(|e| ReportError::Input(format!("BVH volumes build: {e}")))
    };
    let (_, first_ms) = build()?;
    let (bvh, second_ms) = build()?;
    let mut stats = TraversalStats::default();
    let hits = rays
        .iter()
        .filter(|r| bvh.ray_first_binary(r, f32::INFINITY, &mut stats).is_some())
        .count();
    let n = rays.len().max(1) as f64;
    let (nodes, tested) = (stats.nodes as f64 / n, stats.triangles as f64 / n);
    let budget = config.timing_budget;
    let per_ray = |f: &dyn Fn(&Ray) -> bool| {
        ns_per_call(budget.max(Duration::from_millis(1)), || {
            rays.iter().filter(|r| f(black_box(r))).count()
        }) / n
    };
    let measured_ns = per_ray(&|r| {
        bvh.ray_first_binary(r, f32::INFINITY, &mut TraversalStats::default())
            .is_some()
    });
    let library_ns = per_ray(&|r| bvh.ray_first(r, f32::INFINITY).is_some());
    // C_v and C_p on each ray against a node volume and a triangle drawn at random,
    // each copied beside its ray: the tests are timed on data in cache, so a large
    // tree's cache misses stay out of C_v, as they stay out of C_p.
    let volumes: Vec<V> = bvh.node_volumes().copied().collect();
    let mut rng = SplitMix64::new(config.seed ^ 0xB7);
    let prepared: Vec<PreparedRay> = rays.iter().map(PreparedRay::new).collect();
    let vol_pairs: Vec<(usize, V)> = if volumes.is_empty() {
        Vec::new()
    } else {
        (0..prepared.len())
            .map(|i| (i, volumes[rng.below(volumes.len() as u64) as usize]))
            .collect()
    };
    let tri_pairs: Vec<(usize, [Vec3; 3])> = (0..prepared.len())
        .map(|i| {
            let t = rng.below(scene.mesh.triangles().len() as u64) as usize;
            (i, scene.mesh.corners(t))
        })
        .collect();
    let c_v = if volumes.is_empty() {
        f64::NAN
    } else {
        ns_per_call(budget, || {
            vol_pairs
                .iter()
                .filter(|(i, v)| {
                    black_box(v)
                        .ray_entry(&prepared[*i], f32::INFINITY)
                        .is_some()
                })
                .count()
        }) / vol_pairs.len() as f64
    };
    let c_p = ns_per_call(budget, || {
        tri_pairs
            .iter()
            .filter(|(i, [a, b, c])| {
                intersect(&prepared[*i], black_box(*a), *b, *c, f32::INFINITY).is_some()
            })
            .count()
    }) / tri_pairs.len() as f64;
    let c_v_or_zero = if c_v.is_finite() { c_v } else { 0.0 };
    Ok(BvhVolumeRow {
        mesh: scene.name,
        triangles: scene.mesh.triangles().len(),
        kind,
        build_ms: first_ms.min(second_ms),
        bytes_per_triangle: bvh.memory_bytes() as f64 / scene.mesh.triangles().len() as f64,
        nodes,
        triangles_tested: tested,
        c_v,
        c_p,
        predicted_ns: 2.0 * nodes * c_v_or_zero + tested * c_p,
        measured_ns,
        library_ns,
        hits,
    })
}

pub(crate) fn plot(rows: &[BvhVolumeRow], dir: &Path) -> Result<PathBuf, ReportError> {
    let mut meshes: Vec<&str> = rows.iter().map(|r| r.mesh).collect();
    meshes.dedup();
    let series: Vec<Series> = meshes
        .iter()
        .map(|m| Series {
            name: (*m).into(),
            points: rows
                .iter()
                .filter(|r| r.mesh == *m)
                .map(|r| (r.predicted_ns, r.measured_ns))
                .collect(),
        })
        .collect();
    let labels: Vec<(String, f64, f64)> = rows
        .iter()
        .map(|r| {
            (
                format!("  {}", r.kind.name()),
                r.predicted_ns,
                r.measured_ns,
            )
        })
        .collect();
    plot::draw(
        dir,
        &Chart {
            file: "bvh_volumes_model.svg",
            title: "BVH per volume kind: model T = N_v·C_v + N_p·C_p against measured",
            x_label: "model ns per ray (log)",
            y_label: "measured ns per ray (log)",
            log_x: true,
            log_y: true,
            lines: false,
            legend: Some(SeriesLabelPosition::UpperLeft),
        },
        &series,
        &labels,
    )
}

pub(crate) fn section(config: &ReportConfig, rows: &[BvhVolumeRow], plot: &str) -> String {
    let side = image_side(config);
    let mut s = format!(
        "## 5. The BVH over each volume kind, on meshes\n\n`Bvh<V>` (impact-accel; binned \
         SAH, ≤ 4 triangles per leaf) per volume kind over the ray benchmarks' meshes{}; \
         {side} × {side} camera rays, first hits. Build = the faster of two builds; bytes = \
         `memory_bytes` per triangle. Every kind goes through the same binary descent, so \
         the rows differ only in the volume: N_v = 2 × nodes visited (both children are \
         tested), C_v = one ray entry test of the kind, N_p = triangles tested, C_p = one \
         watertight ray–triangle test, both timed on the rays against a node volume and a \
         triangle drawn at random and copied beside each ray (in cache). The last column \
         is `ray_first` as a user calls it: the AABB's 4-wide layout, the binary descent \
         for the others. On the two large meshes only the kinds whose parents merge their \
         children (AABB, k-DOPs) are built; the others refit every node from its triangles.\n\n",
        if config.quick {
            " (quick mode: small versions)"
        } else {
            ""
        }
    );
    let mut t = Table::new(&[
        "mesh",
        "volume",
        "build ms",
        "bytes/tri",
        "nodes/ray",
        "tris/ray",
        "C_v ns",
        "C_p ns",
        "T model ns",
        "T measured ns",
        "ray_first ns",
    ]);
    for r in rows {
        t.row(vec![
            format!("{} ({})", r.mesh, r.triangles),
            r.kind.name().into(),
            sig(r.build_ms),
            sig(r.bytes_per_triangle),
            sig(r.nodes),
            sig(r.triangles_tested),
            sig(r.c_v),
            sig(r.c_p),
            sig(r.predicted_ns),
            sig(r.measured_ns),
            sig(r.library_ns),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(&format!(
        "![model against measured]({plot})\n\nThe model leaves out what is neither a \
         volume nor a triangle test — the per-ray set-up, the stack, cache misses on \
         large trees — so it falls short of the measured time by that much; the random \
         pairs that time C_v and C_p also reject earlier than the near pairs a traversal \
         meets. Tighter kinds visit fewer nodes and test fewer triangles, but a ray entry \
         into anything but a box goes through a general ray cast, several times the slab \
         test's C_v.\n\n"
    ));
    s
}
