//! A dynamic AABB tree with fat leaves and a cached pair set.

use crate::brute_force::sort_ray_candidates;
use crate::pair_sort::{merge_sorted, overlap_branchless, PairWriter};
use crate::{boxes_overlap, ray_enters, BroadPhase, BroadQuery, Pair, RayCandidate};
use impact_narrow::{Aabb, Ray};

const NULL: u32 = u32::MAX;

/// Above this fraction of the bodies waiting for insertion, a top-down rebuild of the
/// whole tree is cheaper (and better) than inserting them one by one.
const BULK_FRACTION: usize = 4;

/// With more than one leaf in this many changed, the simultaneous self-traversal (which
/// shares the descent among neighbouring changed leaves) beats one query per changed leaf
/// (which costs only the nodes around that leaf); measured: queries still win at 25%.
const SELF_TRAVERSAL_FRACTION: usize = 2;

/// Rebuild when the height exceeds `2·log2(n) + HEIGHT_SLACK`; rotations keep it far
/// below that in practice, the rebuild bounds it always.
const HEIGHT_SLACK: u32 = 2;

#[derive(Clone, Copy, Debug)]
struct Node {
    /// Fat box for a leaf, union of the children for an internal node.
    aabb: Aabb,
    /// Parent, or the next free node while on the free list.
    parent: u32,
    /// Children; `[NULL, NULL]` for a leaf.
    child: [u32; 2],
    /// The caller's id, for a leaf.
    body: u32,
    /// 0 for a leaf.
    height: u32,
    /// The subtree holds a leaf whose fat box changed since the last pair pass. Always
    /// the OR of the children, so a changed node's ancestors are all changed.
    changed: bool,
}

impl Node {
    #[inline]
    fn is_leaf(&self) -> bool {
        self.child[0] == NULL
    }
}

/// Counters for tests and tuning.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BvhStats {
    /// Leaves whose fat box was enlarged in place and refitted.
    pub refits: u64,
    /// Leaves removed and inserted again because they jumped outside their fat box.
    pub reinserts: u64,
    /// Tree rotations applied.
    pub rotations: u64,
    /// Full top-down rebuilds (bulk insertion or height above the bound).
    pub rebuilds: u64,
}

/// A dynamic bounding volume hierarchy over fat AABBs, with a persistent pair cache.
///
/// - Each leaf stores its body's box grown by `margin` (the *fat* box). Moving a body
///   inside its fat box costs one containment test; only escapes touch the tree.
/// - Insertion descends greedily by the surface area heuristic (the cost of the new
///   parent plus the growth inherited by every ancestor) and then walks up refitting
///   and applying tree rotations that reduce the surface area (the Box2D v3 scheme).
/// - A leaf that escapes its fat box is enlarged in place and its ancestors refitted,
///   with the same rotations on the way up (incremental rebalancing); a leaf that
///   jumps clear of its old fat box is removed and inserted again.
/// - When the height exceeds `2·log2(n) + 2`, or a quarter of the bodies arrive at
///   once, the tree is rebuilt top-down by median splits (height `⌈log2 n⌉`).
/// - The pair pass keeps the sorted set of fat-overlapping pairs between frames; only
///   pairs with a changed leaf are searched again. Each node knows whether its subtree
///   holds a changed leaf: when more than half the leaves changed, a tree-vs-itself
///   traversal skips every pair of unchanged subtrees (and splits the changed side of a
///   mixed pair first); otherwise each changed leaf queries the tree with its fat box,
///   which costs only the nodes around it. The new pairs replace the changed leaves'
///   cached ones, and the cache is filtered by the tight boxes to give the frame's pairs.
///
/// Suits scenes with a wide range of sizes and many bodies at rest or moving slowly, and
/// answers [`BroadQuery`] AABB and ray queries.
///
/// ```
/// use impact_broad::{BroadPhase, BroadQuery, DynamicBvh, RayCandidate};
/// use impact_narrow::{Aabb, Ray};
/// use glam::Vec3;
/// let mut bvh = DynamicBvh::new(0.05);
/// for i in 0..8u32 {
///     let x = 2.0 * i as f32;
///     bvh.insert(i, Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)).unwrap());
/// }
/// let mut hits = Vec::new();
/// bvh.ray_cast(&Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X), 4.5, &mut hits);
/// assert_eq!(hits, vec![RayCandidate { id: 0, t: 1.0 }, RayCandidate { id: 1, t: 3.0 }]);
/// let mut ids = Vec::new();
/// bvh.query_aabb(&Aabb::new(Vec3::splat(3.5), Vec3::splat(4.5)).unwrap(), &mut ids);
/// assert!(ids.is_empty()); // y = z = 3.5 is above every box
/// ```
#[derive(Debug, Clone)]
pub struct DynamicBvh {
    margin: f32,
    nodes: Vec<Node>,
    free: u32,
    root: u32,
    live: usize,
    present: Vec<bool>,
    tight: Vec<Aabb>,
    leaf_of: Vec<u32>,
    /// Ids whose tree position is stale: waiting for insertion (no leaf) or refit.
    stale: Vec<bool>,
    stale_ids: Vec<u32>,
    /// Ids whose cached pairs are out of date (fat box changed, inserted, removed).
    moved: Vec<bool>,
    moved_ids: Vec<u32>,
    /// Every pair of leaves whose fat boxes overlap, sorted.
    candidates: Vec<Pair>,
    found: Vec<Pair>,
    scratch: Vec<Pair>,
    stack: Vec<u32>,
    build_leaves: Vec<u32>,
    /// A bulk rebuild marked every leaf changed: the next pair pass replaces the cache.
    all_changed: bool,
    stats: BvhStats,
}

impl Default for DynamicBvh {
    fn default() -> Self {
        DynamicBvh::new(0.1)
    }
}

impl DynamicBvh {
    /// An empty tree whose leaves are the bodies' boxes grown by `margin` (a negative or
    /// non-finite margin is taken as 0). The default margin is 0.1.
    pub fn new(margin: f32) -> Self {
        DynamicBvh {
            margin: if margin.is_finite() {
                margin.max(0.0)
            } else {
                0.0
            },
            nodes: Vec::new(),
            free: NULL,
            root: NULL,
            live: 0,
            present: Vec::new(),
            tight: Vec::new(),
            leaf_of: Vec::new(),
            stale: Vec::new(),
            stale_ids: Vec::new(),
            moved: Vec::new(),
            moved_ids: Vec::new(),
            candidates: Vec::new(),
            found: Vec::new(),
            scratch: Vec::new(),
            stack: Vec::new(),
            build_leaves: Vec::new(),
            all_changed: false,
            stats: BvhStats::default(),
        }
    }

    /// The fat-box margin.
    pub fn margin(&self) -> f32 {
        self.margin
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.live
    }

    /// Whether there are no bodies.
    pub fn is_empty(&self) -> bool {
        self.live == 0
    }

    /// Height of the tree (0 for a single leaf or an empty tree).
    pub fn height(&self) -> u32 {
        if self.root == NULL {
            0
        } else {
            self.nodes[self.root as usize].height
        }
    }

    /// The height bound `2·log2(n) + 2` that [`BroadPhase::pairs`] and [`Self::refit`]
    /// restore.
    pub fn height_bound(&self) -> u32 {
        let n = self.live.max(1) as f32;
        (2.0 * n.log2()).floor() as u32 + HEIGHT_SLACK
    }

    /// Work counters since construction.
    pub fn stats(&self) -> BvhStats {
        self.stats
    }

    /// The fat box of `id`'s leaf, if it is in the tree.
    pub fn fat_aabb(&self, id: u32) -> Option<Aabb> {
        match self.leaf_of.get(id as usize) {
            Some(&leaf) if leaf != NULL => Some(self.nodes[leaf as usize].aabb),
            _ => None,
        }
    }

    fn grow(&mut self, id: u32) {
        let n = id as usize + 1;
        if self.present.len() < n {
            let empty = Aabb {
                min: glam::Vec3::ZERO,
                max: glam::Vec3::ZERO,
            };
            self.present.resize(n, false);
            self.tight.resize(n, empty);
            self.leaf_of.resize(n, NULL);
            self.stale.resize(n, false);
            self.moved.resize(n, false);
        }
    }

    fn mark_stale(&mut self, id: u32) {
        if !self.stale[id as usize] {
            self.stale[id as usize] = true;
            self.stale_ids.push(id);
        }
    }

    fn mark_moved(&mut self, id: u32) {
        if !self.moved[id as usize] {
            self.moved[id as usize] = true;
            self.moved_ids.push(id);
        }
    }

    fn alloc(&mut self, node: Node) -> u32 {
        if self.free != NULL {
            let i = self.free;
            self.free = self.nodes[i as usize].parent;
            self.nodes[i as usize] = node;
            i
        } else {
            self.nodes.push(node);
            (self.nodes.len() - 1) as u32
        }
    }

    fn release(&mut self, i: u32) {
        self.nodes[i as usize].parent = self.free;
        self.nodes[i as usize].child = [NULL, NULL];
        self.nodes[i as usize].body = NULL;
        self.free = i;
    }

    fn new_leaf(&mut self, id: u32) -> u32 {
        let fat = self.tight[id as usize].expanded(self.margin);
        let leaf = self.alloc(Node {
            aabb: fat,
            parent: NULL,
            child: [NULL, NULL],
            body: id,
            height: 0,
            changed: true,
        });
        self.leaf_of[id as usize] = leaf;
        leaf
    }

    /// Greedy SAH descent: stop where pairing with the node itself is cheaper than the
    /// cheapest child plus the growth every ancestor inherits.
    fn best_sibling(&self, leaf_box: &Aabb) -> u32 {
        let mut index = self.root;
        loop {
            let node = &self.nodes[index as usize];
            if node.is_leaf() {
                return index;
            }
            let area = node.aabb.half_area();
            let combined = node.aabb.merged(leaf_box).half_area();
            let cost_here = 2.0 * combined;
            let inherited = 2.0 * (combined - area);
            let child_cost = |c: u32| {
                let n = &self.nodes[c as usize];
                let merged = n.aabb.merged(leaf_box).half_area();
                let own = if n.is_leaf() {
                    merged
                } else {
                    merged - n.aabb.half_area()
                };
                own + inherited
            };
            let [c0, c1] = node.child;
            let (k0, k1) = (child_cost(c0), child_cost(c1));
            // A NaN cost stops the descent.
            if cost_here.is_nan() || cost_here < k0.min(k1) {
                return index;
            }
            index = if k0 <= k1 { c0 } else { c1 };
        }
    }

    fn insert_leaf(&mut self, leaf: u32) {
        if self.root == NULL {
            self.root = leaf;
            self.nodes[leaf as usize].parent = NULL;
            return;
        }
        let leaf_box = self.nodes[leaf as usize].aabb;
        let sibling = self.best_sibling(&leaf_box);
        let old_parent = self.nodes[sibling as usize].parent;
        let parent = self.alloc(Node {
            aabb: leaf_box.merged(&self.nodes[sibling as usize].aabb),
            parent: old_parent,
            child: [sibling, leaf],
            body: NULL,
            height: self.nodes[sibling as usize].height + 1,
            changed: true,
        });
        self.nodes[sibling as usize].parent = parent;
        self.nodes[leaf as usize].parent = parent;
        self.replace_child(old_parent, sibling, parent);
        self.fix_upwards(old_parent);
    }

    /// Puts `new` where `old` hung under `parent` (or at the root).
    fn replace_child(&mut self, parent: u32, old: u32, new: u32) {
        if parent == NULL {
            self.root = new;
        } else {
            let p = &mut self.nodes[parent as usize];
            let slot = (p.child[1] == old) as usize;
            p.child[slot] = new;
        }
    }

    fn remove_leaf(&mut self, leaf: u32) {
        if leaf == self.root {
            self.root = NULL;
            self.release(leaf);
            return;
        }
        let parent = self.nodes[leaf as usize].parent;
        let grand = self.nodes[parent as usize].parent;
        let pc = self.nodes[parent as usize].child;
        let sibling = if pc[0] == leaf { pc[1] } else { pc[0] };
        self.nodes[sibling as usize].parent = grand;
        self.replace_child(grand, parent, sibling);
        self.release(parent);
        self.release(leaf);
        self.fix_upwards(grand);
    }

    /// Recomputes box, height and change flag from the children.
    #[inline]
    fn recompute(&mut self, i: u32) {
        let [a, b] = self.nodes[i as usize].child;
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        let aabb = na.aabb.merged(&nb.aabb);
        let height = 1 + na.height.max(nb.height);
        let changed = na.changed || nb.changed;
        let n = &mut self.nodes[i as usize];
        n.aabb = aabb;
        n.height = height;
        n.changed = changed;
    }

    /// Walks from `start` to the root, rotating and recomputing, until a node comes out
    /// exactly as it was (its ancestors then are too).
    fn fix_upwards(&mut self, start: u32) {
        let mut i = start;
        while i != NULL {
            let before = self.nodes[i as usize];
            self.rotate(i);
            self.recompute(i);
            let after = &self.nodes[i as usize];
            if after.aabb == before.aabb
                && after.height == before.height
                && after.changed == before.changed
            {
                break;
            }
            i = after.parent;
        }
    }

    /// Swaps a child of `a` with a grandchild under the other child when that shrinks
    /// the surface area of the other child (the only box the swap changes).
    fn rotate(&mut self, a: u32) {
        let [b, c] = self.nodes[a as usize].child;
        let (nb, nc) = (self.nodes[b as usize], self.nodes[c as usize]);
        // (gain, child kept under a, grandchild swapped up, the inner node changed)
        let mut best: Option<(f32, u32, u32, u32)> = None;
        let mut consider = |keep: &Node, keep_i: u32, inner: &Node, inner_i: u32| {
            if inner.is_leaf() {
                return;
            }
            let [f, g] = inner.child;
            let (nf, ng) = (&self.nodes[f as usize], &self.nodes[g as usize]);
            let area = inner.aabb.half_area();
            // Swap `keep` with f: inner becomes keep ∪ g, and vice versa.
            for (up, stays) in [(f, ng), (g, nf)] {
                let gain = area - keep.aabb.merged(&stays.aabb).half_area();
                if gain > 0.0 && best.is_none_or(|(g0, ..)| gain > g0) {
                    best = Some((gain, keep_i, up, inner_i));
                }
            }
        };
        consider(&nb, b, &nc, c);
        consider(&nc, c, &nb, b);
        let Some((_, keep, up, inner)) = best else {
            return;
        };
        // `keep` moves down into `inner` in place of `up`; `up` takes `keep`'s slot in a.
        let slot_a = (self.nodes[a as usize].child[1] == keep) as usize;
        let slot_in = (self.nodes[inner as usize].child[1] == up) as usize;
        self.nodes[a as usize].child[slot_a] = up;
        self.nodes[up as usize].parent = a;
        self.nodes[inner as usize].child[slot_in] = keep;
        self.nodes[keep as usize].parent = inner;
        self.recompute(inner);
        self.stats.rotations += 1;
    }

    /// Rebuilds every internal node top-down by median splits on the longest axis of the
    /// leaf centres. Leaves (and their change flags) are kept.
    fn rebuild(&mut self) {
        self.build_leaves.clear();
        for id in 0..self.present.len() {
            let leaf = self.leaf_of[id];
            if leaf != NULL {
                self.build_leaves.push(leaf);
            }
        }
        // Free every internal node: all nodes that are not a current leaf.
        self.free = NULL;
        for i in (0..self.nodes.len() as u32).rev() {
            let n = &self.nodes[i as usize];
            let is_live_leaf =
                n.is_leaf() && n.body != NULL && self.leaf_of.get(n.body as usize) == Some(&i);
            if !is_live_leaf {
                self.nodes[i as usize].parent = self.free;
                self.nodes[i as usize].child = [NULL, NULL];
                self.nodes[i as usize].body = NULL;
                self.free = i;
            }
        }
        let mut leaves = std::mem::take(&mut self.build_leaves);
        self.root = if leaves.is_empty() {
            NULL
        } else {
            self.build(&mut leaves)
        };
        if self.root != NULL {
            self.nodes[self.root as usize].parent = NULL;
        }
        self.build_leaves = leaves;
        self.stats.rebuilds += 1;
    }

    fn build(&mut self, leaves: &mut [u32]) -> u32 {
        if leaves.len() == 1 {
            return leaves[0];
        }
        let centre = |n: &Node| n.aabb.min + n.aabb.max;
        let (mut lo, mut hi) = (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN));
        for &l in leaves.iter() {
            let c = centre(&self.nodes[l as usize]);
            lo = lo.min(c);
            hi = hi.max(c);
        }
        let d = hi - lo;
        let axis = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mid = leaves.len() / 2;
        let nodes = &self.nodes;
        leaves.select_nth_unstable_by(mid, |&a, &b| {
            let (ca, cb) = (centre(&nodes[a as usize]), centre(&nodes[b as usize]));
            ca[axis].total_cmp(&cb[axis]).then(a.cmp(&b))
        });
        let (left, right) = leaves.split_at_mut(mid);
        let l = self.build(left);
        let r = self.build(right);
        let i = self.alloc(Node {
            aabb: self.nodes[l as usize].aabb,
            parent: NULL,
            child: [l, r],
            body: NULL,
            height: 0,
            changed: false,
        });
        self.nodes[l as usize].parent = i;
        self.nodes[r as usize].parent = i;
        self.recompute(i);
        i
    }

    /// Applies pending insertions and refits, and restores the height bound, without a
    /// pair pass. Queries are fastest right after this (or [`BroadPhase::pairs`]).
    pub fn refit(&mut self) {
        let pending = self
            .stale_ids
            .iter()
            .filter(|&&id| self.present[id as usize] && self.leaf_of[id as usize] == NULL)
            .count();
        let bulk = pending > 16 && pending * BULK_FRACTION > self.live;
        let mut ids = std::mem::take(&mut self.stale_ids);
        for &id in &ids {
            let i = id as usize;
            self.stale[i] = false;
            if !self.present[i] {
                continue;
            }
            let leaf = self.leaf_of[i];
            if leaf == NULL {
                let leaf = self.new_leaf(id);
                if !bulk {
                    self.insert_leaf(leaf);
                }
            } else if !bulk {
                self.nodes[leaf as usize].changed = true;
                self.stats.refits += 1;
                let parent = self.nodes[leaf as usize].parent;
                self.fix_upwards(parent);
            }
        }
        ids.clear();
        self.stale_ids = ids;
        if bulk {
            // Every cached pair is recomputed: mark every leaf so the traversal finds all.
            for n in self.nodes.iter_mut() {
                n.changed = n.is_leaf() && n.body != NULL;
            }
            self.all_changed = true;
        }
        if bulk || self.height() > self.height_bound() {
            self.rebuild();
        }
    }

    /// Collects every pair of fat-overlapping leaves with at least one changed leaf.
    fn changed_pairs(&self, node: u32, out: &mut Vec<Pair>) {
        let n = &self.nodes[node as usize];
        if n.is_leaf() || !n.changed {
            return;
        }
        let [a, b] = n.child;
        self.changed_pairs(a, out);
        self.changed_pairs(b, out);
        self.cross_pairs(a, b, out);
    }

    /// The same pairs as [`Self::changed_pairs`], found by querying the tree with each
    /// changed leaf's fat box; a pair of two changed leaves is kept by the smaller id.
    fn moved_leaf_pairs(&mut self, out: &mut Vec<Pair>) {
        let mut stack = std::mem::take(&mut self.stack);
        for &id in &self.moved_ids {
            let leaf = self.leaf_of[id as usize];
            if leaf == NULL {
                continue; // removed
            }
            let fat = self.nodes[leaf as usize].aabb;
            stack.clear();
            stack.push(self.root);
            while let Some(i) = stack.pop() {
                let n = &self.nodes[i as usize];
                if !boxes_overlap(&n.aabb, &fat) {
                    continue;
                }
                if n.is_leaf() {
                    let other = n.body;
                    if other != id && !(self.moved[other as usize] && other < id) {
                        out.push(Pair::new(id, other));
                    }
                } else {
                    stack.extend_from_slice(&n.child);
                }
            }
        }
        self.stack = stack;
    }

    /// Pairs between two disjoint subtrees, skipped when neither holds a changed leaf.
    fn cross_pairs(&self, a: u32, b: u32, out: &mut Vec<Pair>) {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        if !(na.changed || nb.changed) || !boxes_overlap(&na.aabb, &nb.aabb) {
            return;
        }
        match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => out.push(Pair::new(na.body, nb.body)),
            // Descend the larger subtree: its children are likelier to miss the other.
            (false, true) => self.split_cross(a, b, out),
            (true, false) => self.split_cross(b, a, out),
            // Only one side changed: split it, so its unchanged parts drop out at once
            // and the search narrows to the changed leaves, each a query of the other.
            (false, false) if na.changed != nb.changed => {
                if na.changed {
                    self.split_cross(a, b, out)
                } else {
                    self.split_cross(b, a, out)
                }
            }
            (false, false) => {
                if na.aabb.half_area() >= nb.aabb.half_area() {
                    self.split_cross(a, b, out)
                } else {
                    self.split_cross(b, a, out)
                }
            }
        }
    }

    #[inline]
    fn split_cross(&self, split: u32, other: u32, out: &mut Vec<Pair>) {
        let [c0, c1] = self.nodes[split as usize].child;
        self.cross_pairs(c0, other, out);
        self.cross_pairs(c1, other, out);
    }

    fn clear_changed(&mut self, all: bool) {
        if all {
            for n in self.nodes.iter_mut() {
                n.changed = false;
            }
        } else {
            for &id in &self.moved_ids {
                let mut i = self.leaf_of[id as usize];
                while i != NULL && self.nodes[i as usize].changed {
                    self.nodes[i as usize].changed = false;
                    i = self.nodes[i as usize].parent;
                }
            }
        }
        for &id in &self.moved_ids {
            self.moved[id as usize] = false;
        }
        self.moved_ids.clear();
    }

    fn query_node(&self, node: u32, aabb: &Aabb, out: &mut Vec<u32>) {
        let n = &self.nodes[node as usize];
        if !boxes_overlap(&n.aabb, aabb) {
            return;
        }
        if n.is_leaf() {
            if !self.stale[n.body as usize] && boxes_overlap(&self.tight[n.body as usize], aabb) {
                out.push(n.body);
            }
        } else {
            self.query_node(n.child[0], aabb, out);
            self.query_node(n.child[1], aabb, out);
        }
    }

    fn ray_node(&self, node: u32, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>) {
        let n = &self.nodes[node as usize];
        if ray_enters(ray, &n.aabb, max_t).is_none() {
            return;
        }
        if n.is_leaf() {
            let id = n.body;
            if !self.stale[id as usize] {
                if let Some(t) = ray_enters(ray, &self.tight[id as usize], max_t) {
                    out.push(RayCandidate { id, t });
                }
            }
        } else {
            self.ray_node(n.child[0], ray, max_t, out);
            self.ray_node(n.child[1], ray, max_t, out);
        }
    }

    /// Checks the tree's invariants: links agree, every internal node's box contains its
    /// children's and its height is one more than theirs, every leaf's fat box contains
    /// its body's tight box, each present body has exactly one leaf (once refitted), and
    /// the height is within [`Self::height_bound`]. Meant for tests; O(n).
    pub fn validate(&self) -> Result<(), String> {
        if !self.stale_ids.is_empty() {
            return Err("stale bodies: call pairs() or refit() first".into());
        }
        let mut leaves = 0usize;
        if self.root != NULL {
            if self.nodes[self.root as usize].parent != NULL {
                return Err("root has a parent".into());
            }
            leaves = self.validate_node(self.root)?;
        }
        if leaves != self.live {
            return Err(format!("{leaves} leaves for {} bodies", self.live));
        }
        if self.height() > self.height_bound() {
            return Err(format!(
                "height {} > bound {}",
                self.height(),
                self.height_bound()
            ));
        }
        Ok(())
    }

    fn validate_node(&self, i: u32) -> Result<usize, String> {
        let n = &self.nodes[i as usize];
        if n.is_leaf() {
            let id = n.body as usize;
            if !self.present.get(id).copied().unwrap_or(false) || self.leaf_of[id] != i {
                return Err(format!("leaf {i} for absent or relinked body {id}"));
            }
            if !n.aabb.contains_aabb(&self.tight[id]) {
                return Err(format!("fat box of {id} does not contain its tight box"));
            }
            return Ok(1);
        }
        let mut count = 0;
        for c in n.child {
            let nc = &self.nodes[c as usize];
            if nc.parent != i {
                return Err(format!("child {c} of {i} points to parent {}", nc.parent));
            }
            if !n.aabb.contains_aabb(&nc.aabb) {
                return Err(format!("node {i} does not contain child {c}"));
            }
            count += self.validate_node(c)?;
        }
        let h = 1 + self.nodes[n.child[0] as usize]
            .height
            .max(self.nodes[n.child[1] as usize].height);
        if n.height != h {
            return Err(format!("node {i} height {} != {h}", n.height));
        }
        Ok(count)
    }
}

impl BroadPhase for DynamicBvh {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        self.grow(id);
        if self.present[id as usize] {
            self.remove(id);
        }
        let i = id as usize;
        self.present[i] = true;
        self.tight[i] = aabb;
        self.leaf_of[i] = NULL;
        self.live += 1;
        self.mark_stale(id);
        self.mark_moved(id);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        let i = id as usize;
        if !self.present.get(i).copied().unwrap_or(false) {
            return;
        }
        self.tight[i] = aabb;
        let leaf = self.leaf_of[i];
        if leaf == NULL {
            return; // inserted this frame; its leaf is made from the latest box
        }
        let fat = self.nodes[leaf as usize].aabb;
        if fat.contains_aabb(&aabb) {
            return;
        }
        let new_fat = aabb.expanded(self.margin);
        if boxes_overlap(&fat, &new_fat) {
            self.nodes[leaf as usize].aabb = new_fat;
        } else {
            // Jumped: enlarging ancestors in place would bloat them; place it anew.
            self.remove_leaf(leaf);
            self.leaf_of[i] = NULL;
            self.stats.reinserts += 1;
        }
        self.mark_stale(id);
        self.mark_moved(id);
    }

    fn remove(&mut self, id: u32) {
        let i = id as usize;
        if !self.present.get(i).copied().unwrap_or(false) {
            return;
        }
        self.present[i] = false;
        self.live -= 1;
        let leaf = self.leaf_of[i];
        if leaf != NULL {
            self.remove_leaf(leaf);
            self.leaf_of[i] = NULL;
        }
        self.mark_moved(id);
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        self.refit();
        let all = std::mem::take(&mut self.all_changed);
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        if self.root != NULL {
            if all || self.moved_ids.len() * SELF_TRAVERSAL_FRACTION > self.live {
                self.changed_pairs(self.root, &mut found);
            } else {
                self.moved_leaf_pairs(&mut found);
            }
        }
        found.sort_unstable();
        if all {
            std::mem::swap(&mut self.candidates, &mut found);
        } else {
            // Drop the changed leaves' cached pairs (branch-free compaction: which pairs
            // go is unpredictable).
            let (moved, c) = (&self.moved, &mut self.candidates);
            let mut kept = 0;
            for k in 0..c.len() {
                let p = c[k];
                c[kept] = p;
                kept += !(moved[p.lo as usize] | moved[p.hi as usize]) as usize;
            }
            c.truncate(kept);
            merge_sorted(&self.candidates, &found, &mut self.scratch, |a, b| a < b);
            std::mem::swap(&mut self.candidates, &mut self.scratch);
        }
        self.found = found;
        self.clear_changed(all);
        let tight = &self.tight;
        let mut hits = PairWriter::new(out);
        hits.reserve(self.candidates.len());
        for p in &self.candidates {
            hits.write(
                *p,
                overlap_branchless(&tight[p.lo as usize], &tight[p.hi as usize]),
            );
        }
        hits.finish();
    }
}

impl BroadQuery for DynamicBvh {
    fn query_aabb(&self, aabb: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        if self.root != NULL {
            self.query_node(self.root, aabb, out);
        }
        // Bodies not yet (re)placed are not reachable through their ancestors' boxes.
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] && boxes_overlap(&self.tight[i], aabb) {
                out.push(id);
            }
        }
        out.sort_unstable();
    }

    fn ray_cast(&self, ray: &Ray, max_t: f32, out: &mut Vec<RayCandidate>) {
        out.clear();
        if self.root != NULL {
            self.ray_node(self.root, ray, max_t, out);
        }
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] {
                if let Some(t) = ray_enters(ray, &self.tight[i], max_t) {
                    out.push(RayCandidate { id, t });
                }
            }
        }
        sort_ray_candidates(out);
    }
}
