//! Section 2: the cost model T = N_v·C_v + N_p·C_p on a bounding volume hierarchy.
//!
//! The mesh is a triangulated torus (major radius 1, minor 0.35), and its hierarchy is
//! the library's [`Bvh<V>`] (impact-accel, default build: binned SAH, at most 4
//! triangles per leaf), one per volume kind. A query overlaps two copies: A stays put, B
//! is placed at a random pose, and the simultaneous descent of
//! [`Bvh::overlapping_pairs`] finds *every* pair of overlapping triangles (as contact
//! generation needs, no early exit). A node test moves B's volume to the pose (sphere,
//! OBB and capsule exactly, an AABB bounds its moved box, a k-DOP bounds the moved
//! corners of its box) and runs the exact overlap test through the `Volume` enum; the primitive
//! test is the library's exact triangle–triangle test.

use crate::table::{sig, Table};
use crate::timing::{median, ns_per_call};
use crate::volumes::Kind;
use crate::{Progress, ReportConfig, ReportError};
use glam::Vec3;
use impact_accel::closest::triangles_meet;
use impact_accel::{BoundingVolume, BuildOptions, Bvh, TriMesh};
use impact_narrow::{overlaps, Pose};
use impact_testkit::Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// One row of the cost-model table.
#[derive(Clone, Debug, PartialEq)]
pub struct CostRow {
    /// The volume kind of every node.
    pub kind: Kind,
    /// Node (volume–volume) tests per query, mean.
    pub node_tests: f64,
    /// Primitive (triangle–triangle) tests per query, mean.
    pub primitive_tests: f64,
    /// C_v: ns per node test (moving B's volume to the pose, then the overlap test
    /// through the `Volume` enum).
    pub c_v: f64,
    /// C_p: ns per triangle–triangle test.
    pub c_p: f64,
    /// The model's T = N_v·C_v + N_p·C_p, µs per query.
    pub predicted_us: f64,
    /// Measured [`Bvh::overlapping_pairs`] time, µs per query.
    pub measured_us: f64,
    /// Overlapping triangle pairs found per query (the same for every kind).
    pub overlapping_pairs: f64,
}

/// The volume kinds a [`Bvh`] is built over, in table order (the library's sphere is
/// Welzl's minimum ball).
pub const BVH_KINDS: [Kind; 8] = [
    Kind::Sphere,
    Kind::Aabb,
    Kind::Obb,
    Kind::Capsule,
    Kind::Kdop6,
    Kind::Kdop14,
    Kind::Kdop18,
    Kind::Kdop26,
];

/// Calls `$f::<V>($args)` with the volume type of `$kind` (one of [`BVH_KINDS`]).
macro_rules! with_volume {
    ($kind:expr, $f:ident($($arg:expr),*)) => {
        match $kind {
            Kind::Aabb => $f::<impact_narrow::Aabb>($($arg),*),
            Kind::Obb => $f::<impact_narrow::Obb>($($arg),*),
            Kind::Capsule => $f::<impact_narrow::Capsule>($($arg),*),
            Kind::Kdop6 => $f::<impact_narrow::Kdop6>($($arg),*),
            Kind::Kdop14 => $f::<impact_narrow::Kdop14>($($arg),*),
            Kind::Kdop18 => $f::<impact_narrow::Kdop18>($($arg),*),
            Kind::Kdop26 => $f::<impact_narrow::Kdop26>($($arg),*),
            Kind::Sphere | Kind::SphereRitter => $f::<impact_narrow::Sphere>($($arg),*),
        }
    };
}
pub(crate) use with_volume;

/// One tested pair in this many is kept for timing C_v and C_p.
const SAMPLE: u64 = 8;

pub(crate) fn work_units(_: &ReportConfig) -> u64 {
    BVH_KINDS.len() as u64
}

/// The report's torus (major radius 1, minor 0.35).
fn torus(config: &ReportConfig) -> Result<TriMesh, ReportError> {
    let (nu, nv) = (config.mesh.0.max(3) as u32, config.mesh.1.max(3) as u32);
    impact_accel::generate::torus(1.0, 0.35, nu, nv)
        .map_err(|e| ReportError::Input(format!("cost-model torus: {e}")))
}

pub(crate) fn measure(
    config: &ReportConfig,
    progress: &Progress,
) -> Result<Vec<CostRow>, ReportError> {
    let mesh = torus(config)?;
    let mut rng = Rng::new(config.seed ^ 0xC057);
    let poses: Vec<Pose> = (0..config.queries.max(1)).map(|_| rng.pose(1.6)).collect();
    let mut rows = Vec::new();
    for kind in BVH_KINDS {
        let (nv, np, hits, c_v, c_p, measured_us) =
            with_volume!(kind, measure_kind(&mesh, &poses, config.timing_budget))?;
        rows.push(CostRow {
            kind,
            node_tests: nv,
            primitive_tests: np,
            c_v,
            c_p,
            predicted_us: (nv * c_v + np * if c_p.is_finite() { c_p } else { 0.0 }) / 1e3,
            measured_us,
            overlapping_pairs: hits,
        });
        progress.tick("BVH cost model");
    }
    Ok(rows)
}

/// N_v, N_p and hits per query, C_v, C_p (ns), measured µs per query.
type KindFigures = (f64, f64, f64, f64, f64, f64);

fn measure_kind<V: BoundingVolume>(
    mesh: &TriMesh,
    poses: &[Pose],
    budget: Duration,
) -> Result<KindFigures, ReportError> {
    let bvh = Bvh::<V>::build(mesh, BuildOptions::default())
        .map_err(|e| ReportError::Input(format!("cost-model BVH: {e}")))?;
    let node_test =
        |a: &V, b: &V, pose: &Pose| overlaps(&a.to_volume(), &b.transformed(pose).to_volume());
    // Counts, and every SAMPLE-th tested pair of every query: C_v and C_p are then timed
    // on the whole workload's mix of easy and hard pairs, in bounded memory.
    let (mut nv, mut np, mut hits) = (0u64, 0u64, 0u64);
    let mut rec_v: Vec<(V, V, usize)> = Vec::new();
    let mut rec_p: Vec<([Vec3; 3], [Vec3; 3])> = Vec::new();
    for (q, pose) in poses.iter().enumerate() {
        bvh.descend_pairs(
            &bvh,
            |a, b| {
                nv += 1;
                if nv % SAMPLE == 0 {
                    rec_v.push((*a, *b, q));
                }
                node_test(a, b, pose)
            },
            |ta, _, tb, _| {
                for b in tb {
                    let b = b.map(|v| pose.transform_point(v));
                    for &a in ta {
                        np += 1;
                        if np % SAMPLE == 0 {
                            rec_p.push((a, b));
                        }
                        hits += triangles_meet(a, b) as u64;
                    }
                }
            },
        );
    }
    // Measured T: every query once per batch, median of 5 batches.
    let mut out = Vec::new();
    let mut batches: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            for pose in poses {
                bvh.overlapping_pairs(&bvh, black_box(pose), &mut out);
                black_box(out.len());
            }
            t.elapsed().as_secs_f64() * 1e6 / poses.len() as f64
        })
        .collect();
    let measured_us = median(&mut batches);
    let c_v = ns_per_call(budget, || {
        rec_v
            .iter()
            .filter(|(a, b, q)| node_test(black_box(a), black_box(b), &poses[*q]))
            .count()
    }) / rec_v.len().max(1) as f64;
    let c_p = if rec_p.is_empty() {
        f64::NAN
    } else {
        ns_per_call(budget, || {
            rec_p
                .iter()
                .filter(|(a, b)| triangles_meet(black_box(*a), black_box(*b)))
                .count()
        }) / rec_p.len() as f64
    };
    let n = poses.len() as f64;
    Ok((
        nv as f64 / n,
        np as f64 / n,
        hits as f64 / n,
        c_v,
        c_p,
        measured_us,
    ))
}

pub(crate) fn section(config: &ReportConfig, rows: &[CostRow]) -> String {
    let tris = 2 * config.mesh.0.max(3) * config.mesh.1.max(3);
    let mut s = format!(
        "## 2. The cost model T = N_v·C_v + N_p·C_p\n\nThe library's `Bvh<V>` \
         (impact-accel; binned SAH, ≤ 4 triangles per leaf) over a {tris}-triangle torus, \
         built once per volume kind; {} queries overlap it with a copy at a random pose \
         (random rotation, offset up to 1.6 major radii) and find every overlapping \
         triangle pair (`Bvh::overlapping_pairs`). N_v and N_p are counted; C_v is the \
         node test (B's volume moved to the pose — sphere, OBB, capsule exactly, AABB \
         re-bounding its moved box, k-DOPs the moved corners of their box — then the \
         overlap test through the `Volume` enum), C_p the exact triangle–triangle test, \
         both timed on every 8th pair the traversals tested; the model's T is compared \
         with the measured query.\n\n",
        config.queries
    );
    let mut t = Table::new(&[
        "volume",
        "N_v",
        "N_p",
        "C_v ns",
        "C_p ns",
        "T model µs",
        "T measured µs",
        "hits",
    ]);
    for r in rows {
        t.row(vec![
            r.kind.name().into(),
            sig(r.node_tests),
            sig(r.primitive_tests),
            sig(r.c_v),
            sig(r.c_p),
            sig(r.predicted_us),
            sig(r.measured_us),
            sig(r.overlapping_pairs),
        ]);
    }
    s.push_str(&t.render());
    let best = |f: &dyn Fn(&CostRow) -> f64| {
        rows.iter()
            .min_by(|a, b| f(a).total_cmp(&f(b)))
            .map_or("–", |r| r.kind.name())
    };
    s.push_str(&format!(
        "Fewest primitive tests: {}; fastest query: {}. Where C_p is large against C_v the tighter volumes win (they cut N_p); where \
         it is small the cheapest node test wins. C_p is not one number: a tight \
         hierarchy hands the triangle test only pairs that nearly touch, which the \
         triangles' boxes cannot reject, so its C_p is higher than a loose one's.\n\n",
        best(&|r| r.primitive_tests),
        best(&|r| r.measured_us)
    ));
    s
}
