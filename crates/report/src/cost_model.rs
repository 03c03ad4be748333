//! Section 2: the cost model T = N_v·C_v + N_p·C_p on a bounding volume hierarchy.
//!
//! The mesh is a triangulated torus (major radius 1, minor 0.35). Its hierarchy is built
//! once, top down by median splits of the triangle centroids along the widest axis, with
//! at most two triangles per leaf; every node's volume of each kind is fitted to the
//! corners of the triangles below it, in the mesh's own frame. A query overlaps two
//! copies: A stays put, B moves to a random pose, its node volumes are updated by the
//! kind's cheap update ([`Kind::update`] without a hull: sphere, OBB and capsule move
//! exactly, an AABB bounds its moved box, a k-DOP re-bounds its own polytope), and a
//! simultaneous descent finds *every* pair of overlapping triangles (as contact
//! generation needs, no early exit). The primitive test is exact: two triangles meet
//! when their ten half-spaces (two per face side, three edge planes each) are feasible.

use crate::table::{sig, Table};
use crate::timing::{median, ns_per_call};
use crate::volumes::Kind;
use crate::{Progress, ReportConfig, ReportError};
use glam::{DVec3, Vec3};
use impact_narrow::polytope::halfspaces_meet;
use impact_narrow::{overlaps, Pose, Volume};
use impact_testkit::Rng;
use std::hint::black_box;
use std::time::Instant;

/// One row of the cost-model table.
#[derive(Clone, Debug, PartialEq)]
pub struct CostRow {
    /// The volume kind of every node.
    pub kind: Kind,
    /// Node (volume–volume) tests per query, mean.
    pub node_tests: f64,
    /// Primitive (triangle–triangle) tests per query, mean.
    pub primitive_tests: f64,
    /// C_v: ns per node test in the traversal (through the `Volume` enum).
    pub c_v: f64,
    /// C_p: ns per triangle–triangle test.
    pub c_p: f64,
    /// The model's T = N_v·C_v + N_p·C_p, µs per query.
    pub predicted_us: f64,
    /// Measured traversal time, µs per query.
    pub measured_us: f64,
    /// Updating B's node volumes to the query pose, µs per query.
    pub update_us: f64,
    /// Overlapping triangle pairs found per query (the same for every kind).
    pub overlapping_pairs: f64,
}

struct Tri {
    corners: [Vec3; 3],
}

/// A triangle as ten half-spaces and its box, in f64.
#[derive(Clone)]
struct TriPlanes {
    planes: [(DVec3, f64); 5],
    lo: DVec3,
    hi: DVec3,
}

impl TriPlanes {
    fn new(c: [Vec3; 3]) -> TriPlanes {
        let [a, b, cc] = c.map(|v| v.as_dvec3());
        let n = (b - a).cross(cc - a).normalize_or_zero();
        let edge = |p: DVec3, q: DVec3| {
            let m = (q - p).cross(n).normalize_or_zero();
            (m, m.dot(p))
        };
        TriPlanes {
            planes: [
                (n, n.dot(a)),
                (-n, -n.dot(a)),
                edge(a, b),
                edge(b, cc),
                edge(cc, a),
            ],
            lo: a.min(b).min(cc),
            hi: a.max(b).max(cc),
        }
    }

    fn meets(&self, other: &TriPlanes, scratch: &mut Vec<(DVec3, f64)>) -> bool {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        if lo.cmpgt(hi).any() {
            return false;
        }
        scratch.clear();
        scratch.extend_from_slice(&self.planes);
        scratch.extend_from_slice(&other.planes);
        halfspaces_meet(lo, hi, scratch)
    }
}

#[derive(Clone, Copy)]
struct Node {
    /// Children, or `None` for a leaf.
    children: Option<(u32, u32)>,
    /// Triangles (indices into the leaf order) of a leaf.
    first: u32,
    count: u32,
}

/// The tree's shape (shared by every kind) and the triangle order of its leaves.
struct Tree {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

fn torus(nu: usize, nv: usize) -> Vec<Tri> {
    let (major, minor) = (1.0f32, 0.35f32);
    let at = |i: usize, j: usize| {
        let u = std::f32::consts::TAU * (i % nu) as f32 / nu as f32;
        let v = std::f32::consts::TAU * (j % nv) as f32 / nv as f32;
        let r = major + minor * v.cos();
        Vec3::new(r * u.cos(), minor * v.sin(), r * u.sin())
    };
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            tris.push(Tri { corners: [a, c, b] });
            tris.push(Tri { corners: [a, d, c] });
        }
    }
    tris
}

fn build(tris: &[Tri]) -> Tree {
    let mut tree = Tree {
        nodes: Vec::new(),
        order: (0..tris.len() as u32).collect(),
    };
    let centroid = |i: u32| tris[i as usize].corners.iter().copied().sum::<Vec3>() / 3.0;
    fn split(tree: &mut Tree, lo: usize, hi: usize, centroid: &dyn Fn(u32) -> Vec3) -> u32 {
        let id = tree.nodes.len() as u32;
        tree.nodes.push(Node {
            children: None,
            first: lo as u32,
            count: (hi - lo) as u32,
        });
        if hi - lo <= 2 {
            return id;
        }
        let slice = &mut tree.order[lo..hi];
        let (mn, mx) = slice.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), &i| (a.min(centroid(i)), b.max(centroid(i))),
        );
        let ext = mx - mn;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = slice.len() / 2;
        slice.select_nth_unstable_by(mid, |&a, &b| {
            centroid(a)[axis]
                .total_cmp(&centroid(b)[axis])
                .then(a.cmp(&b))
        });
        let left = split(tree, lo, lo + mid, centroid);
        let right = split(tree, lo + mid, hi, centroid);
        tree.nodes[id as usize].children = Some((left, right));
        id
    }
    let n = tris.len();
    split(&mut tree, 0, n, &centroid);
    tree
}

/// Each node's volume of `kind`, fitted to the corners of its triangles.
fn fit_nodes(tree: &Tree, tris: &[Tri], kind: Kind) -> Result<Vec<Volume>, ReportError> {
    // A node's triangles are a contiguous run of the leaf order: the run of its first
    // and last leaf.
    fn span(tree: &Tree, id: u32) -> (u32, u32) {
        let n = tree.nodes[id as usize];
        match n.children {
            None => (n.first, n.first + n.count),
            Some((l, r)) => (span(tree, l).0, span(tree, r).1),
        }
    }
    (0..tree.nodes.len() as u32)
        .map(|id| {
            let (a, b) = span(tree, id);
            let pts: Vec<Vec3> = tree.order[a as usize..b as usize]
                .iter()
                .flat_map(|&t| tris[t as usize].corners)
                .collect();
            kind.fit(&pts)
                .map_err(|e| ReportError::Input(format!("BVH node fit: {e}")))
        })
        .collect()
}

/// The node pairs and triangle pairs a traversal tested.
type Tested = (Vec<(Volume, Volume)>, Vec<(u32, u32)>);

#[derive(Default, Clone, Copy)]
struct Counts {
    node_tests: u64,
    primitive_tests: u64,
    hits: u64,
}

/// Every overlapping triangle pair of A (volumes `va`) and B (volumes `vb`, triangles
/// `tb` at the query pose), by simultaneous descent. `record` keeps the tested pairs.
#[allow(clippy::too_many_arguments)]
fn traverse(
    tree: &Tree,
    va: &[Volume],
    vb: &[Volume],
    ta: &[TriPlanes],
    tb: &[TriPlanes],
    stack: &mut Vec<(u32, u32)>,
    scratch: &mut Vec<(DVec3, f64)>,
    mut record: Option<&mut Tested>,
) -> Counts {
    let mut c = Counts::default();
    stack.clear();
    stack.push((0, 0));
    while let Some((a, b)) = stack.pop() {
        c.node_tests += 1;
        if let Some(r) = record.as_deref_mut() {
            r.0.push((va[a as usize], vb[b as usize]));
        }
        if !overlaps(&va[a as usize], &vb[b as usize]) {
            continue;
        }
        let (na, nb) = (tree.nodes[a as usize], tree.nodes[b as usize]);
        match (na.children, nb.children) {
            (None, None) => {
                for i in na.first..na.first + na.count {
                    for j in nb.first..nb.first + nb.count {
                        let (ti, tj) = (tree.order[i as usize], tree.order[j as usize]);
                        c.primitive_tests += 1;
                        if let Some(r) = record.as_deref_mut() {
                            r.1.push((ti, tj));
                        }
                        if ta[ti as usize].meets(&tb[tj as usize], scratch) {
                            c.hits += 1;
                        }
                    }
                }
            }
            // Descend the side that is not a leaf; of two inner nodes, A's (the trees
            // are the same shape, so alternation is what keeps the pairs balanced).
            (Some((l, r)), None) => {
                stack.push((l, b));
                stack.push((r, b));
            }
            (None, Some((l, r))) => {
                stack.push((a, l));
                stack.push((a, r));
            }
            (Some((l, r)), Some(_)) if a <= b => {
                stack.push((l, b));
                stack.push((r, b));
            }
            (_, Some((l, r))) => {
                stack.push((a, l));
                stack.push((a, r));
            }
        }
    }
    c
}

/// One tested pair in this many is kept for timing C_v and C_p.
const SAMPLE: usize = 8;

pub(crate) fn work_units(_: &ReportConfig) -> u64 {
    Kind::ALL.len() as u64
}

pub(crate) fn measure(
    config: &ReportConfig,
    progress: &Progress,
) -> Result<Vec<CostRow>, ReportError> {
    let budget = config.timing_budget;
    let tris = torus(config.mesh.0.max(3), config.mesh.1.max(3));
    let tree = build(&tris);
    let mut rng = Rng::new(config.seed ^ 0xC057);
    let poses: Vec<Pose> = (0..config.queries.max(1)).map(|_| rng.pose(1.6)).collect();
    let ta: Vec<TriPlanes> = tris.iter().map(|t| TriPlanes::new(t.corners)).collect();
    let tb: Vec<Vec<TriPlanes>> = poses
        .iter()
        .map(|p| {
            tris.iter()
                .map(|t| TriPlanes::new(t.corners.map(|c| p.transform_point(c))))
                .collect()
        })
        .collect();
    let mut stack = Vec::new();
    let mut scratch = Vec::new();
    let mut rows = Vec::new();
    for kind in Kind::ALL {
        let local = fit_nodes(&tree, &tris, kind)?;
        let moved: Vec<Vec<Volume>> = poses
            .iter()
            .map(|p| local.iter().map(|v| update(v, p)).collect())
            .collect();
        // Counts, and a sample of the tested pairs for C_v and C_p.
        let mut total = Counts::default();
        let (mut rec_v, mut rec_p) = (Vec::new(), Vec::new());
        for (q, vb) in moved.iter().enumerate() {
            let mut rec = (Vec::new(), Vec::new());
            let c = traverse(
                &tree,
                &local,
                vb,
                &ta,
                &tb[q],
                &mut stack,
                &mut scratch,
                Some(&mut rec),
            );
            // Every SAMPLE-th tested pair of every query: C_v and C_p are then timed on
            // the whole workload's mix of easy and hard pairs, in bounded memory.
            rec_v.extend(rec.0.into_iter().step_by(SAMPLE));
            rec_p.extend(rec.1.into_iter().step_by(SAMPLE).map(|(i, j)| (q, i, j)));
            total.node_tests += c.node_tests;
            total.primitive_tests += c.primitive_tests;
            total.hits += c.hits;
        }
        // Measured T: every query once per batch, median of 5 batches.
        let mut batches: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                for (q, vb) in moved.iter().enumerate() {
                    black_box(traverse(
                        &tree,
                        &local,
                        black_box(vb),
                        &ta,
                        &tb[q],
                        &mut stack,
                        &mut scratch,
                        None,
                    ));
                }
                t.elapsed().as_secs_f64() * 1e6 / moved.len() as f64
            })
            .collect();
        let measured_us = median(&mut batches);
        let c_v = ns_per_call(budget, || {
            rec_v
                .iter()
                .filter(|(a, b)| overlaps(black_box(a), black_box(b)))
                .count()
        }) / rec_v.len().max(1) as f64;
        let c_p = if rec_p.is_empty() {
            f64::NAN
        } else {
            ns_per_call(budget, || {
                rec_p
                    .iter()
                    .filter(|&&(q, i, j)| {
                        black_box(&ta[i as usize]).meets(&tb[q][j as usize], &mut scratch)
                    })
                    .count()
            }) / rec_p.len() as f64
        };
        let mut q = 0;
        let update_us = ns_per_call(budget, || {
            q = (q + 1) % poses.len();
            let p = &poses[q];
            local
                .iter()
                .map(|v| update(black_box(v), p))
                .collect::<Vec<_>>()
        }) / 1e3;
        let nq = poses.len() as f64;
        let (nv, np) = (
            total.node_tests as f64 / nq,
            total.primitive_tests as f64 / nq,
        );
        let c_p_or_zero = if c_p.is_finite() { c_p } else { 0.0 };
        rows.push(CostRow {
            kind,
            node_tests: nv,
            primitive_tests: np,
            c_v,
            c_p,
            predicted_us: (nv * c_v + np * c_p_or_zero) / 1e3,
            measured_us,
            update_us,
            overlapping_pairs: total.hits as f64 / nq,
        });
        progress.tick("BVH cost model");
    }
    Ok(rows)
}

/// The cheap update of a node volume to `pose` (no hull at hand: a k-DOP re-bounds its
/// own polytope).
fn update(v: &Volume, pose: &Pose) -> Volume {
    match *v {
        Volume::Kdop6(k) => Volume::Kdop6(k.rebound(pose)),
        Volume::Kdop14(k) => Volume::Kdop14(k.rebound(pose)),
        Volume::Kdop18(k) => Volume::Kdop18(k.rebound(pose)),
        Volume::Kdop26(k) => Volume::Kdop26(k.rebound(pose)),
        other => Kind::Aabb.update(&other, &[], pose),
    }
}

pub(crate) fn section(config: &ReportConfig, rows: &[CostRow]) -> String {
    let tris = 2 * config.mesh.0.max(3) * config.mesh.1.max(3);
    let mut s = format!(
        "## 2. The cost model T = N_v·C_v + N_p·C_p\n\nA BVH over a {tris}-triangle torus \
         (≤ 2 triangles per leaf, median splits), built once per volume kind; {} queries \
         overlap it with a copy at a random pose (random rotation, offset up to 1.6 major \
         radii) and find every overlapping triangle pair. N_v and N_p are counted; C_v is \
         the node test through the `Volume` enum, C_p the exact triangle–triangle test, \
         both timed on every 8th pair the traversals tested; the model's T is compared with the \
         measured traversal. Update = moving B's node volumes to the query pose (sphere, \
         OBB, capsule exact; AABB re-bounds its moved box; k-DOPs re-bound their own \
         polytope), which a rigid-body query pays once per pose.\n\n",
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
        "update µs",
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
            sig(r.update_us),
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
        "Fewest primitive tests: {}; fastest traversal: {}; fastest traversal plus update: \
         {}. Where C_p is large against C_v the tighter volumes win (they cut N_p); where \
         it is small the cheapest node test wins. C_p is not one number: a tight \
         hierarchy hands the triangle test only pairs that nearly touch, which the \
         triangles' boxes cannot reject, so its C_p is higher than a loose one's.\n\n",
        best(&|r| r.primitive_tests),
        best(&|r| r.measured_us),
        best(&|r| r.measured_us + r.update_us)
    ));
    s
}
