//! [`KdTree`]: axis-aligned splits chosen by the surface-area heuristic, with the
//! triangles clipped to the node when their candidate planes are taken ("perfect
//! splits", Havran 2000; Wald and Havran 2006, "On building fast kd-trees for ray
//! tracing, and on doing that in O(N log N)").
//!
//! Candidates per axis are the planes between `bins` equal bins (O(n) a node, so
//! O(n log n) the tree) plus the two planes that cut the empty space off the triangles'
//! clipped box; a cut with an empty side gets the empty-space bonus. A triangle goes to
//! every child whose (padded) box its clipped part reaches. Rays use the standard stack
//! traversal: the interval is cut at the split plane, the near child first, and the
//! walk ends once the best hit lies before the next interval.

use crate::bvh::{MeshHit, TraversalStats};
use crate::clip::Polygon;
use crate::error::MeshError;
use crate::mesh::triangle_normal;
use crate::mesh::TriMesh;
use crate::space::{box_interval, boxes_meet, lanes, pad_for, partition_queries, Partition, WIDEN};
use crate::triangle::PreparedRay;
use crate::wide::{packet_of_ids, FirstHit, Packet, WideRay, PACKET};
use glam::{DVec3, Vec3};
use impact_narrow::{Aabb, Ray, Volume};
use std::mem::MaybeUninit;

/// Build settings of a [`KdTree`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdOptions {
    /// Equal bins per axis whose boundaries are the candidate planes, 2 to 256.
    pub bins: u32,
    /// Cost of a traversal step, relative to a triangle test.
    pub traversal_cost: f32,
    /// Factor on the cost of a split with an empty side (below 1 favours cutting empty
    /// space off).
    pub empty_bonus: f32,
    /// Deepest level; 0 picks `8 + 1.3 log₂ n` (Havran's rule), at most 48.
    pub max_depth: u32,
}

impl Default for KdOptions {
    /// 32 bins, traversal 1.5 triangle tests, empty bonus 0.9, automatic depth (the
    /// fewest instructions per first-hit ray on a torus and a triangle soup of 10⁴
    /// triangles, their leaves tested four triangles at a time).
    fn default() -> Self {
        KdOptions {
            bins: 32,
            traversal_cost: 1.5,
            empty_bonus: 0.9,
            max_depth: 0,
        }
    }
}

/// A node, 8 bytes: `bits & 3` is the split axis (3: a leaf); `bits >> 2` is the upper
/// child (the lower one follows its parent) or the leaf's index into `leaves`. `word` is
/// the split plane's bits, or a leaf's number of triangles, so that the walk passes an
/// empty leaf by without a look-up.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    word: u32,
    bits: u32,
}

impl Node {
    #[inline(always)]
    fn split(self) -> f32 {
        f32::from_bits(self.word)
    }
}

/// Where a leaf's triangles are: `items[items..items + count]`, and in packets of four
/// from `packets[packets]` on.
#[derive(Clone, Copy, Debug)]
struct Leaf {
    items: u32,
    count: u32,
    packets: u32,
}

const LEAF: u32 = 3;
/// The deepest tree the traversal stack holds.
pub(crate) const MAX_DEPTH: u32 = 48;
/// The most nodes a tree gets: node indices take 30 bits. Past this every node still to
/// be made is a leaf, at most one per open branch, so indices stay in range.
const MAX_NODES: usize = (1 << 30) - 2 * MAX_DEPTH as usize - 4;
/// Entries of the traversal stack: more than the deepest tree, a power of two so that
/// masking the index stands in for bounds checks.
const STACK: usize = 64;

/// The box of each triangle's part inside a node, as a split rule sees them.
pub(crate) type Clipped = (DVec3, DVec3);

/// An axis-aligned binary partition (the kd-tree's, and the BSP tree's): nodes in the
/// compact layout, leaves listing every triangle that meets their box grown by `pad`.
#[derive(Clone, Debug)]
pub(crate) struct KdCore {
    nodes: Vec<Node>,
    leaves: Vec<Leaf>,
    items: Vec<u32>,
    pub(crate) bounds: Aabb,
    pub(crate) pad: f32,
    /// The deepest path, in nodes.
    pub(crate) depth: u32,
    /// Each leaf's triangles in lanes of four, for first hits.
    packets: Vec<Packet>,
}

/// Each triangle's part inside `padded`: its box when inside, else the box of the
/// clipped polygon.
fn clip_all(tris: &[[Vec3; 3]], ids: &[u32], padded: &Aabb) -> Vec<Clipped> {
    let (plo, phi) = (padded.min.as_dvec3(), padded.max.as_dvec3());
    ids.iter()
        .map(|&id| {
            let poly = Polygon::triangle(tris[id as usize]);
            let (lo, hi) = poly.bounds();
            if lo.cmpge(plo).all() && hi.cmple(phi).all() {
                return (lo, hi);
            }
            let p = poly.clipped_to(plo, phi);
            if p.is_empty() {
                // Only rounding can get here: keep the box, a superset.
                (lo.max(plo), hi.min(phi))
            } else {
                p.bounds()
            }
        })
        .collect()
}

impl KdCore {
    /// Builds the partition of the triangles `ids` inside `bounds` to depth `max_depth`
    /// (at most [`MAX_DEPTH`]), splitting each node where `choose` says (an axis and a
    /// plane, given the node's box and its triangles' clipped boxes; `None`: a leaf).
    /// Returns the boxes of the leaves as well, by leaf index.
    pub(crate) fn build(
        tris: &[[Vec3; 3]],
        ids: Vec<u32>,
        bounds: Aabb,
        pad: f32,
        max_depth: u32,
        choose: impl Fn(&Aabb, &[Clipped]) -> Option<(usize, f64)>,
    ) -> (KdCore, Vec<Aabb>) {
        let max_depth = max_depth.min(MAX_DEPTH);
        let mut core = KdCore {
            nodes: Vec::new(),
            leaves: Vec::new(),
            items: Vec::new(),
            bounds,
            pad,
            depth: 0,
            packets: Vec::new(),
        };
        let mut boxes = Vec::new();
        // Depth first: (node slot, box, depth, triangles); the lower child is built
        // right after its parent.
        let mut work = vec![(usize::MAX, bounds, 0u32, ids)];
        while let Some((parent, b, depth, ids)) = work.pop() {
            let me = core.nodes.len();
            if parent != usize::MAX {
                // The upper child: link it from its parent.
                core.nodes[parent].bits |= (me as u32) << 2;
            }
            core.depth = core.depth.max(depth + 1);
            let split = if ids.len() <= 1 || depth >= max_depth || core.nodes.len() >= MAX_NODES {
                None
            } else {
                core.split(tris, &b, &ids, &choose)
            };
            match split {
                Some((axis, split, below, above)) => {
                    core.nodes.push(Node {
                        word: split.to_bits(),
                        bits: axis as u32,
                    });
                    let (mut lo_box, mut hi_box) = (b, b);
                    lo_box.max[axis] = split;
                    hi_box.min[axis] = split;
                    work.push((me, hi_box, depth + 1, above));
                    work.push((usize::MAX, lo_box, depth + 1, below));
                }
                None => {
                    core.nodes.push(Node {
                        word: ids.len() as u32,
                        bits: LEAF | (core.leaves.len() as u32) << 2,
                    });
                    core.leaves.push(Leaf {
                        items: core.items.len() as u32,
                        count: ids.len() as u32,
                        packets: core.packets.len() as u32,
                    });
                    core.items.extend_from_slice(&ids);
                    boxes.push(b);
                    for chunk in ids.chunks(PACKET) {
                        core.packets.push(packet_of_ids(chunk, tris));
                    }
                }
            }
        }
        (core, boxes)
    }

    /// The split `choose` picks for a node, with the triangles of each side; `None` for
    /// a leaf (no split, or one that would not separate anything).
    #[allow(clippy::type_complexity)]
    fn split(
        &self,
        tris: &[[Vec3; 3]],
        b: &Aabb,
        ids: &[u32],
        choose: &impl Fn(&Aabb, &[Clipped]) -> Option<(usize, f64)>,
    ) -> Option<(usize, f32, Vec<u32>, Vec<u32>)> {
        let clipped = clip_all(tris, ids, &b.expanded(self.pad));
        let (axis, s) = choose(b, &clipped)?;
        let split = s as f32;
        if !(split > b.min[axis] && split < b.max[axis]) {
            return None;
        }
        let pad = self.pad as f64;
        let (mut below, mut above) = (Vec::new(), Vec::new());
        for (&id, &(l, h)) in ids.iter().zip(&clipped) {
            if l[axis] <= split as f64 + pad {
                below.push(id);
            }
            if h[axis] >= split as f64 - pad {
                above.push(id);
            }
        }
        if below.len() == ids.len() && above.len() == ids.len() {
            return None;
        }
        Some((axis, split, below, above))
    }

    /// Number of nodes (inner and leaves).
    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes held by nodes, leaves and triangle lists.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + self.leaves.len() * std::mem::size_of::<Leaf>()
            + self.items.len() * 4
            + self.packets.len() * std::mem::size_of::<Packet>()
    }

    /// The triangles of leaf `i`.
    #[inline(always)]
    pub(crate) fn leaf_items(&self, i: usize) -> &[u32] {
        let leaf = self.leaves[i];
        &self.items[leaf.items as usize..(leaf.items + leaf.count) as usize]
    }

    #[inline(always)]
    fn leaf(&self, node: Node) -> &[u32] {
        self.leaf_items((node.bits >> 2) as usize)
    }

    /// The leaf whose box holds `p` (a point on a plane goes below it), for `p` in
    /// the bounds.
    #[inline]
    pub(crate) fn locate(&self, p: Vec3) -> usize {
        let p = lanes(p);
        let mut n = 0usize;
        loop {
            let node = self.nodes[n];
            let axis = node.bits & 3;
            if axis == LEAF {
                return (node.bits >> 2) as usize;
            }
            n = if p[axis as usize] <= node.split() {
                n + 1
            } else {
                (node.bits >> 2) as usize
            };
        }
    }

    /// Every leaf's box (padded) and its triangles.
    pub(crate) fn leaves(&self) -> Vec<(Aabb, &[u32])> {
        let mut out = Vec::new();
        let mut work = vec![(0usize, self.bounds)];
        while let Some((n, b)) = work.pop() {
            let node = self.nodes[n];
            let axis = (node.bits & 3) as usize;
            if axis as u32 == LEAF {
                out.push((b.expanded(self.pad), self.leaf(node)));
                continue;
            }
            let (mut lo, mut hi) = (b, b);
            lo.max[axis] = node.split();
            hi.min[axis] = node.split();
            work.push((n + 1, lo));
            work.push(((node.bits >> 2) as usize, hi));
        }
        out
    }

    /// The standard stack traversal: the interval cut at each split plane, the near
    /// child first; `visit` gets the index of each leaf holding triangles and returns
    /// the bound, as in [`Partition::ray_regions`].
    #[inline(always)]
    fn walk_leaves(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        mut visit: impl FnMut(usize) -> f32,
    ) {
        const _: () = assert!(MAX_DEPTH < STACK as u32);
        let Some((t0, t1)) = box_interval(pr, &self.bounds.expanded(self.pad), max_t) else {
            return;
        };
        let (o, inv) = (lanes(pr.ray.origin), lanes(pr.inv_dir));
        // One widening for every cut. A plane's computed `t` is within three roundings
        // (2 ulps) of the true crossing, and only a crossing inside the node's interval,
        // so within `[0, t1]`, decides anything (one outside leaves a side empty whether
        // widened or not): 8 ulps of `t1` cover them all. A `t1` of +∞
        // widens every cut to the whole interval (`∞ − ∞` falls to the plain bound below).
        let w = t1 * WIDEN;
        // (node, interval) per entry; left uninitialised, as zeroing a stack sized for
        // the deepest tree costs more than a shallow tree's walk.
        let mut stack = [MaybeUninit::<(u32, f32, f32)>::uninit(); STACK];
        // Counted in a register, stored once.
        let mut nodes = 0u64;
        let mut sp = 0usize;
        let (mut n, mut lo, mut hi) = (0u32, t0, t1);
        let mut bound = max_t;
        loop {
            if lo <= bound {
                loop {
                    nodes += 1;
                    debug_assert!((n as usize) < self.nodes.len());
                    // SAFETY: `n` is the root, a lower child (built right after its
                    // parent, so it exists whenever the parent is an inner node), or an
                    // upper child index, linked when that child was pushed: always a
                    // node of the tree.
                    let node = unsafe { *self.nodes.get_unchecked(n as usize) };
                    let axis = (node.bits & 3) as usize;
                    if axis == LEAF as usize {
                        if node.word != 0 {
                            bound = visit((node.bits >> 2) as usize);
                        }
                        break;
                    }
                    // Plain comparisons: `ts` is finite or ±∞ (`inv` is finite), and a
                    // NaN from `∞ − ∞` keeps the bound.
                    let ts = (node.split() - o[axis]) * inv[axis];
                    let (up, down) = (ts + w, ts - w);
                    let a = if up < hi { up } else { hi };
                    let b = if down > lo { down } else { lo };
                    let (upper, lower) = (node.bits >> 2, n + 1);
                    // A ray moving up meets the lower side first (a zero component has
                    // the sign of its stand-in inverse).
                    let (near, far) = if inv[axis] < 0.0 {
                        (upper, lower)
                    } else {
                        (lower, upper)
                    };
                    if lo > a {
                        // Only the far side: then `b == lo <= hi`.
                        (n, lo) = (far, b);
                    } else {
                        if b <= hi {
                            stack[sp & (STACK - 1)] = MaybeUninit::new((far, b, hi));
                            sp += 1;
                        }
                        (n, hi) = (near, a);
                    }
                }
                if bound < 0.0 {
                    break;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            // SAFETY: slots are written in the order 0, 1, 2, … (the tree is shallower
            // than the stack, so the mask never wraps, and if it did every slot would
            // have been written), and `sp` is below the number of pushes: the slot holds
            // the entry its push wrote.
            (n, lo, hi) = unsafe { stack[sp & (STACK - 1)].assume_init() };
        }
        stats.nodes += nodes;
    }

    /// See [`Partition::ray_regions`].
    #[inline]
    pub(crate) fn ray_regions(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) {
        self.walk_leaves(pr, max_t, stats, |leaf| visit(self.leaf_items(leaf)))
    }

    /// The first hit of a valid ray, the leaves' triangles tested four at a time; `tris`
    /// by triangle index.
    pub(crate) fn ray_first(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        tris: &[[Vec3; 3]],
    ) -> Option<MeshHit> {
        let ray = WideRay::new(pr);
        let mut best = FirstHit::none(max_t);
        let mut triangles = 0u64;
        self.walk_leaves(pr, max_t, stats, |leaf| {
            let leaf = self.leaves[leaf];
            triangles += leaf.count as u64;
            let start = leaf.packets as usize;
            let end = start + leaf.count.div_ceil(PACKET as u32) as usize;
            for p in &self.packets[start..end] {
                p.fold_first(&ray, pr, tris, |pos| pos as u32, &mut best);
            }
            best.t
        });
        stats.triangles += triangles;
        let id = best.pos?;
        let [a, b, c] = tris[id];
        Some(MeshHit {
            t: best.t,
            triangle: id as u32,
            barycentric: best.barycentric,
            normal: triangle_normal(a, b, c),
        })
    }

    /// Hands out the triangles of every leaf meeting the (padded) box.
    pub(crate) fn box_regions(&self, q: &Aabb, mut visit: impl FnMut(&[u32])) {
        let q = q.expanded(self.pad);
        if !boxes_meet(&q, &self.bounds) {
            return;
        }
        let mut stack = [0u32; MAX_DEPTH as usize + 2];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let n = stack[sp];
            let node = self.nodes[n as usize];
            let axis = node.bits & 3;
            if axis == LEAF {
                visit(self.leaf(node));
                continue;
            }
            if q.min[axis as usize] <= node.split() {
                stack[sp] = n + 1;
                sp += 1;
            }
            if q.max[axis as usize] >= node.split() {
                stack[sp] = node.bits >> 2;
                sp += 1;
            }
        }
    }
}

/// A kd-tree over a [`TriMesh`].
///
/// ```
/// use impact_accel::{generate, Brute, KdOptions, KdTree};
/// use impact_narrow::Ray;
/// use glam::Vec3;
/// let mesh = generate::torus(1.0, 0.4, 32, 16).unwrap();
/// let tree = KdTree::build(&mesh, KdOptions::default()).unwrap();
/// let ray = Ray::new(Vec3::new(-3.0, 0.1, 0.05), Vec3::X);
/// assert_eq!(tree.ray_first(&ray, f32::INFINITY), Brute::new(&mesh).ray_first(&ray, f32::INFINITY));
/// ```
#[derive(Clone, Debug)]
pub struct KdTree {
    core: KdCore,
    tris: Vec<[Vec3; 3]>,
    scale: f32,
    options: KdOptions,
}

fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let e = (hi - lo).max(DVec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

impl KdTree {
    /// Builds the tree over `mesh`.
    pub fn build(mesh: &TriMesh, options: KdOptions) -> Result<KdTree, MeshError> {
        let valid = (2..=256).contains(&options.bins)
            && options.traversal_cost > 0.0
            && options.traversal_cost.is_finite()
            && options.empty_bonus > 0.0
            && options.empty_bonus <= 1.0;
        if !valid {
            return Err(MeshError::InvalidParameter(
                "kd-tree needs 2..=256 bins, traversal_cost > 0, 0 < empty_bonus <= 1",
            ));
        }
        let n = mesh.triangles().len();
        let scale = mesh.scale();
        let pad = pad_for(scale);
        let bounds = mesh.aabb().expanded(4.0 * pad);
        let max_depth = if options.max_depth == 0 {
            (8.0 + 1.3 * (n as f64).log2()).round() as u32
        } else {
            options.max_depth
        };
        let tris: Vec<[Vec3; 3]> = (0..n).map(|i| mesh.corners(i)).collect();
        let (core, _) = KdCore::build(
            &tris,
            (0..n as u32).collect(),
            bounds,
            pad,
            max_depth,
            |b, c| sah_split(&options, pad, b, c),
        );
        Ok(KdTree {
            core,
            tris,
            scale,
            options,
        })
    }

    /// The options it was built with.
    pub fn options(&self) -> KdOptions {
        self.options
    }

    /// Number of nodes (inner and leaves).
    pub fn node_count(&self) -> usize {
        self.core.node_count()
    }

    /// Bytes held (nodes, leaves, triangle lists, triangle corners).
    pub fn memory_bytes(&self) -> usize {
        self.core.memory_bytes()
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + std::mem::size_of::<Self>()
    }

    /// Every leaf's box (padded) and its triangles.
    pub fn leaves(&self) -> Vec<(Aabb, &[u32])> {
        self.core.leaves()
    }

    /// Whether `p` is inside the closed mesh (ray parity; the surface counts as inside).
    pub fn contains_point(&self, p: Vec3) -> bool {
        crate::space::contains_point(self, p)
    }
}

/// The SAH split of a node of box `b` whose triangles' clipped boxes are `clipped`;
/// `None` when no split costs less than the leaf.
fn sah_split(options: &KdOptions, pad: f32, b: &Aabb, clipped: &[Clipped]) -> Option<(usize, f64)> {
    let n = clipped.len();
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    let area = half_area(lo, hi);
    let ci = 1.0f64;
    let ct = options.traversal_cost as f64;
    let leaf_cost = ci * n as f64;
    let mut best: Option<(f64, usize, f64)> = None;
    let bins = options.bins as usize;
    let mut union = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for &(l, h) in clipped {
        union = (union.0.min(l), union.1.max(h));
    }
    let mut consider = |cost: f64, axis: usize, s: f64| {
        if best.is_none_or(|(c, _, _)| cost < c) {
            best = Some((cost, axis, s));
        }
    };
    let sah = |axis: usize, s: f64, nl: usize, nr: usize| {
        let (mut lh, mut hl) = (hi, lo);
        lh[axis] = s;
        hl[axis] = s;
        let (pl, pr) = (half_area(lo, lh) / area, half_area(hl, hi) / area);
        let bonus = if nl == 0 || nr == 0 {
            options.empty_bonus as f64
        } else {
            1.0
        };
        bonus * (ct + ci * (pl * nl as f64 + pr * nr as f64))
    };
    let mut starts = vec![0usize; bins];
    let mut ends = vec![0usize; bins];
    for axis in 0..3 {
        let extent = hi[axis] - lo[axis];
        if extent <= 0.0 {
            continue;
        }
        starts.fill(0);
        ends.fill(0);
        let bin = |x: f64| (((x - lo[axis]) / extent * bins as f64) as usize).min(bins - 1);
        for &(l, h) in clipped {
            starts[bin(l[axis].max(lo[axis]))] += 1;
            ends[bin(h[axis].max(lo[axis]))] += 1;
        }
        // Left of plane i: triangles starting in bins below i; right: ending at or
        // above i.
        let mut nl = 0;
        let mut nr = n;
        for i in 1..bins {
            nl += starts[i - 1];
            nr -= ends[i - 1];
            let s = lo[axis] + extent * i as f64 / bins as f64;
            consider(sah(axis, s, nl, nr), axis, s);
        }
        // Empty space off each end of the triangles' box, the plane beyond the pad so
        // that the empty side really gets nothing.
        let margin = 2.0 * pad as f64;
        let (below_all, above_all) = (union.0[axis] - margin, union.1[axis] + margin);
        if below_all > lo[axis] {
            consider(sah(axis, below_all, 0, n), axis, below_all);
        }
        if above_all < hi[axis] {
            consider(sah(axis, above_all, n, 0), axis, above_all);
        }
    }
    let (cost, axis, s) = best?;
    (cost < leaf_cost).then_some((axis, s))
}

partition_queries!(KdTree);

impl Partition for KdTree {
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
        visit: impl FnMut(&[u32]) -> f32,
    ) {
        self.core.ray_regions(pr, max_t, stats, visit)
    }

    fn first_hit(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        self.core.ray_first(pr, max_t, stats, &self.tris)
    }

    fn box_regions(&self, q: &Aabb, visit: impl FnMut(&[u32])) {
        self.core.box_regions(q, visit)
    }
}
