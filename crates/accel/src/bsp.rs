//! [`BspTree`]: a binary space partition by the mesh's own planes (an autopartition),
//! with solid leaves for closed meshes.
//!
//! Each node's plane is the plane of one of its fragments, chosen among a few candidates
//! by a score that weighs the fragments it would cut against the imbalance of the two
//! sides (`split_weight · cuts + |front − back|`, counted on a sample); fragments are cut
//! by it (in f64) and the ones in the plane stay at the node. A side left with no
//! fragment is a leaf: in front of a plane (the side its triangle's normal points to),
//! outside; behind it, inside. Point membership on a closed mesh is then one descent from
//! the root, with no ray cast.
//!
//! **Plane classification.** A point is *on* a plane when its signed distance is within
//! the thickness `ε = 2⁻²⁰ ×` the mesh's [scale](crate::TriMesh::scale) (the surface band
//! of [`membership`](crate::membership)). A fragment with every corner on the plane stays
//! at the node; one with corners on both sides beyond `ε` is cut, the corners on the plane
//! going to both parts; otherwise it goes to the side its off-plane corners are on. Rays
//! and boxes are walked through both children wherever they are within `2ε` of the
//! plane, and a point within `3ε` of a plane on its way down is decided by ray parity
//! instead (it may be on the surface), so the answers equal brute force.

use crate::bvh::{MeshHit, TraversalStats};
use crate::error::MeshError;
use crate::membership::surface_tolerance;
use crate::mesh::TriMesh;
use crate::space::{partition_queries, Partition};
use crate::triangle::PreparedRay;
use glam::{DVec3, Vec3};
use impact_narrow::{Aabb, Ray, Volume};

/// Build settings of a [`BspTree`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspOptions {
    /// Splitting planes tried per node (evenly spaced among its fragments), at least 1.
    pub candidates: u32,
    /// Fragments each candidate is scored on (evenly spaced), at least 1.
    pub sample: u32,
    /// Weight of a cut fragment against one unit of imbalance.
    pub split_weight: f32,
}

impl Default for BspOptions {
    /// 8 candidates scored on 64 fragments, a cut weighing 8.
    fn default() -> Self {
        BspOptions {
            candidates: 8,
            sample: 64,
            split_weight: 8.0,
        }
    }
}

/// A piece of a triangle left at a node: its corners (f64, in the triangle's plane).
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// The mesh triangle it is part of.
    pub triangle: u32,
    /// Corners of the convex piece, in the triangle's winding.
    pub corners: Vec<DVec3>,
}

/// A node: plane `normal · x = offset`, the two sides (a node index, [`IN`] or [`OUT`]),
/// and the triangles of its fragments in the plane, `items[start..start + count]`.
#[derive(Clone, Copy, Debug)]
struct Node {
    normal: DVec3,
    offset: f64,
    front: u32,
    back: u32,
    start: u32,
    count: u32,
}

const IN: u32 = u32::MAX - 1;
const OUT: u32 = u32::MAX;

/// A BSP tree over a [`TriMesh`].
///
/// ```
/// use impact_accel::{generate, Brute, BspOptions, BspTree};
/// use glam::Vec3;
/// let mesh = generate::torus(1.0, 0.4, 32, 16).unwrap();
/// let tree = BspTree::build(&mesh, BspOptions::default()).unwrap();
/// assert!(tree.is_solid());
/// assert!(tree.contains_point(Vec3::new(1.0, 0.0, 0.0)) && !tree.contains_point(Vec3::ZERO));
/// ```
#[derive(Clone, Debug)]
pub struct BspTree {
    nodes: Vec<Node>,
    items: Vec<u32>,
    /// Zero-area triangles: no plane of their own, tested by every query.
    flat: Vec<u32>,
    tris: Vec<[Vec3; 3]>,
    eps: f64,
    depth: usize,
    solid: bool,
    scale: f32,
    options: BspOptions,
}

/// Which side of a plane a fragment is on.
enum Side {
    On,
    Front,
    Back,
    Both,
}

fn classify(dist: &[f64], eps: f64) -> Side {
    let front = dist.iter().any(|&s| s > eps);
    let back = dist.iter().any(|&s| s < -eps);
    match (front, back) {
        (false, false) => Side::On,
        (true, false) => Side::Front,
        (false, true) => Side::Back,
        (true, true) => Side::Both,
    }
}

/// The two parts of a convex polygon cut by a plane (signed distances `dist`).
fn cut(poly: &[DVec3], dist: &[f64], eps: f64) -> (Vec<DVec3>, Vec<DVec3>) {
    let (mut front, mut back) = (Vec::new(), Vec::new());
    for i in 0..poly.len() {
        let j = (i + 1) % poly.len();
        let (p, q, dp, dq) = (poly[i], poly[j], dist[i], dist[j]);
        if dp > eps {
            front.push(p);
        } else if dp < -eps {
            back.push(p);
        } else {
            front.push(p);
            back.push(p);
        }
        if (dp > eps && dq < -eps) || (dp < -eps && dq > eps) {
            let x = p + (q - p) * (dp / (dp - dq));
            front.push(x);
            back.push(x);
        }
    }
    (front, back)
}

/// The part of `[t0, t1]` where `s0 + t·sd >= c`.
#[inline(always)]
fn at_least(t0: f64, t1: f64, s0: f64, sd: f64, c: f64) -> Option<(f64, f64)> {
    let (lo, hi) = if sd > 0.0 {
        (t0.max((c - s0) / sd), t1)
    } else if sd < 0.0 {
        (t0, t1.min((c - s0) / sd))
    } else if s0 >= c {
        (t0, t1)
    } else {
        return None;
    };
    (lo <= hi).then_some((lo, hi))
}

impl BspTree {
    /// Builds the tree over `mesh`.
    pub fn build(mesh: &TriMesh, options: BspOptions) -> Result<BspTree, MeshError> {
        Self::build_with_fragments(mesh, options).map(|(tree, _)| tree)
    }

    /// Builds the tree and returns the fragments left at its nodes as well (they cover
    /// every triangle with a plane).
    pub fn build_with_fragments(
        mesh: &TriMesh,
        options: BspOptions,
    ) -> Result<(BspTree, Vec<Fragment>), MeshError> {
        if options.candidates == 0
            || options.sample == 0
            || !(options.split_weight >= 0.0 && options.split_weight.is_finite())
        {
            return Err(MeshError::InvalidParameter(
                "bsp needs candidates >= 1, sample >= 1, split_weight >= 0",
            ));
        }
        let n = mesh.triangles().len();
        let scale = mesh.scale();
        let eps = surface_tolerance(scale) as f64;
        let tris: Vec<[Vec3; 3]> = (0..n).map(|i| mesh.corners(i)).collect();
        let mut planes = vec![(DVec3::ZERO, 0.0); n];
        let mut flat = Vec::new();
        let mut frags: Vec<(u32, Vec<DVec3>)> = Vec::with_capacity(n);
        for (i, t) in tris.iter().enumerate() {
            let [a, b, c] = t.map(|v| v.as_dvec3());
            let normal = (b - a).cross(c - a);
            if normal == DVec3::ZERO {
                flat.push(i as u32);
                continue;
            }
            let normal = normal.normalize();
            planes[i] = (normal, normal.dot(a));
            frags.push((i as u32, vec![a, b, c]));
        }
        let mut tree = BspTree {
            nodes: Vec::new(),
            items: Vec::new(),
            solid: flat.is_empty() && mesh.is_watertight(),
            flat,
            tris,
            eps,
            depth: 0,
            scale,
            options,
        };
        let mut kept = Vec::new();
        if frags.is_empty() {
            return Ok((tree, kept));
        }
        let mut work = vec![(usize::MAX, false, 1usize, frags)];
        let mut dist = Vec::new();
        while let Some((parent, front_side, depth, frags)) = work.pop() {
            let me = tree.nodes.len() as u32;
            if parent != usize::MAX {
                if front_side {
                    tree.nodes[parent].front = me;
                } else {
                    tree.nodes[parent].back = me;
                }
            }
            tree.depth = tree.depth.max(depth);
            let (normal, offset) = planes[frags[tree.choose(&frags, &planes)].0 as usize];
            let (mut front, mut back, mut on) = (Vec::new(), Vec::new(), Vec::new());
            for (id, poly) in frags {
                dist.clear();
                dist.extend(poly.iter().map(|p| normal.dot(*p) - offset));
                match classify(&dist, eps) {
                    Side::On => {
                        if planes[id as usize].0.dot(normal) < 0.0 {
                            // Back to back in one plane: the sides no longer tell inside.
                            tree.solid = false;
                        }
                        on.push(id);
                        kept.push(Fragment {
                            triangle: id,
                            corners: poly,
                        });
                    }
                    Side::Front => front.push((id, poly)),
                    Side::Back => back.push((id, poly)),
                    Side::Both => {
                        let (f, b) = cut(&poly, &dist, eps);
                        front.push((id, f));
                        back.push((id, b));
                    }
                }
            }
            on.sort_unstable();
            on.dedup();
            tree.nodes.push(Node {
                normal,
                offset,
                front: OUT,
                back: IN,
                start: tree.items.len() as u32,
                count: on.len() as u32,
            });
            tree.items.extend_from_slice(&on);
            let me = me as usize;
            if !back.is_empty() {
                work.push((me, false, depth + 1, back));
            }
            if !front.is_empty() {
                work.push((me, true, depth + 1, front));
            }
        }
        Ok((tree, kept))
    }

    /// The index of the splitting fragment: the best-scoring of evenly spaced candidates.
    fn choose(&self, frags: &[(u32, Vec<DVec3>)], planes: &[(DVec3, f64)]) -> usize {
        let len = frags.len();
        let k = (self.options.candidates as usize).min(len);
        let s = (self.options.sample as usize).min(len);
        let mut best = (f64::INFINITY, 0);
        for c in 0..k {
            let idx = c * len / k;
            let (normal, offset) = planes[frags[idx].0 as usize];
            let (mut f, mut b, mut cuts) = (0i64, 0i64, 0i64);
            for j in 0..s {
                let poly = &frags[j * len / s].1;
                let (mut front, mut back) = (false, false);
                for p in poly {
                    let d = normal.dot(*p) - offset;
                    front |= d > self.eps;
                    back |= d < -self.eps;
                }
                match (front, back) {
                    (true, true) => cuts += 1,
                    (true, false) => f += 1,
                    (false, true) => b += 1,
                    _ => {}
                }
            }
            let score = self.options.split_weight as f64 * cuts as f64 + (f - b).abs() as f64;
            if score < best.0 {
                best = (score, idx);
            }
        }
        best.1
    }

    /// Whether membership is a descent (a closed mesh, no zero-area triangles, no two
    /// fragments back to back in one plane).
    pub fn is_solid(&self) -> bool {
        self.solid
    }

    /// The options it was built with.
    pub fn options(&self) -> BspOptions {
        self.options
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The deepest path, in nodes.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Bytes held (nodes, triangle lists, triangle corners).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + (self.items.len() + self.flat.len()) * 4
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + std::mem::size_of::<Self>()
    }

    /// Whether `p` is inside the closed mesh (the surface counts as inside). On a
    /// [solid](Self::is_solid) tree, one descent; a point within `3ε` of a plane on the
    /// way, and every point of a tree that is not solid, is decided by ray parity.
    pub fn contains_point(&self, p: Vec3) -> bool {
        if !p.is_finite() {
            return false;
        }
        if self.solid {
            let q = p.as_dvec3();
            let thick = 3.0 * self.eps;
            let mut n = 0u32;
            loop {
                let node = &self.nodes[n as usize];
                let s = node.normal.dot(q) - node.offset;
                if s.abs() <= thick {
                    break;
                }
                n = if s > 0.0 { node.front } else { node.back };
                match n {
                    IN => return true,
                    OUT => return false,
                    _ => {}
                }
            }
        }
        crate::space::contains_point(self, p)
    }

    #[inline(always)]
    fn own(&self, node: &Node) -> &[u32] {
        &self.items[node.start as usize..(node.start + node.count) as usize]
    }

    fn walk(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        visit: &mut impl FnMut(&[u32]) -> f32,
    ) {
        let o = pr.ray.origin.as_dvec3();
        let d = pr.ray.dir.as_dvec3();
        let band = 2.0 * self.eps;
        let mut bound = max_t;
        let mut stack = Vec::with_capacity(64);
        stack.push((0u32, 0.0, max_t as f64, false));
        while let Some((n, t0, t1, own)) = stack.pop() {
            if t0 > bound as f64 {
                continue;
            }
            let node = &self.nodes[n as usize];
            if own {
                bound = visit(self.own(node));
                if bound < 0.0 {
                    return;
                }
                continue;
            }
            stats.nodes += 1;
            let s0 = node.normal.dot(o) - node.offset;
            let sd = node.normal.dot(d);
            let front = at_least(t0, t1, s0, sd, -band);
            let back = at_least(t0, t1, -s0, -sd, -band);
            let near_is_front = s0 >= 0.0;
            let (near, far) = if near_is_front {
                ((node.front, front), (node.back, back))
            } else {
                ((node.back, back), (node.front, front))
            };
            if let (Some((a, b)), true) = (far.1, far.0 < IN) {
                stack.push((far.0, a, b, false));
            }
            if let (Some(f), Some(b), true) = (front, back, node.count > 0) {
                let (lo, hi) = (f.0.max(b.0), f.1.min(b.1));
                if lo <= hi {
                    stack.push((n, lo, hi, true));
                }
            }
            if let (Some((a, b)), true) = (near.1, near.0 < IN) {
                stack.push((near.0, a, b, false));
            }
        }
    }
}

partition_queries!(BspTree);

impl Partition for BspTree {
    fn corners(&self) -> &[[Vec3; 3]] {
        &self.tris
    }
    fn scale(&self) -> f32 {
        self.scale
    }

    fn ray_regions(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) {
        if !self.flat.is_empty() && visit(&self.flat) < 0.0 {
            return;
        }
        if self.nodes.is_empty() {
            return;
        }
        self.walk(pr, max_t, stats, &mut visit);
    }

    fn box_regions(&self, q: &Aabb, mut visit: impl FnMut(&[u32])) {
        if !self.flat.is_empty() {
            visit(&self.flat);
        }
        if self.nodes.is_empty() {
            return;
        }
        let c = q.center().as_dvec3();
        let h = q.half_extents().as_dvec3();
        let band = 2.0 * self.eps;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let mid = node.normal.dot(c) - node.offset;
            let reach = node.normal.abs().dot(h);
            let (front, back) = (mid + reach >= -band, mid - reach <= band);
            if front && back && node.count > 0 {
                visit(self.own(node));
            }
            if front && node.front < IN {
                stack.push(node.front);
            }
            if back && node.back < IN {
                stack.push(node.back);
            }
        }
    }
}
