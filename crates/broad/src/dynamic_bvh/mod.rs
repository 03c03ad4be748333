//! A dynamic AABB tree with fat leaves and a cached pair set.
//!
//! The tree is split by operation: `insert` and `remove` place and take out leaves,
//! `refit` applies the pending changes and walks up refitting, `rotate` rebalances one
//! node, `build` rebuilds top-down, `pairs` keeps the pair cache, `query` answers AABB
//! and ray traversals and `validate` checks the invariants.

mod build;
mod insert;
mod pairs;
mod query;
mod refit;
mod remove;
mod rotate;
mod validate;

use crate::query_tree::QueryView;
use crate::{boxes_overlap, BroadPhase, Pair};
use impact_narrow::{Aabb, Ray};

const NULL: u32 = u32::MAX;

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
    /// Pair passes that searched the changed leaves' pairs by the simultaneous
    /// self-traversal (more than half the leaves changed, or a bulk rebuild).
    pub self_traversal_passes: u64,
    /// Pair passes that searched them by one tree query per changed leaf. A pass with no
    /// changed leaf counts in neither.
    pub leaf_query_passes: u64,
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
///   [`BvhStats`] counts the passes that took each way.
///
/// - Ray and box traversals go through a second tree kept for them: 4-wide, binned SAH
///   over the tight boxes, refitted or rebuilt by the first query after boxes changed.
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
    /// The tight boxes in a tree shaped for ray and box queries, made when one is asked.
    pub(crate) view: QueryView,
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
            view: QueryView::default(),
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
        self.view.bodies_changed();
        self.mark_stale(id);
        self.mark_moved(id);
    }

    fn update(&mut self, id: u32, aabb: Aabb) {
        let i = id as usize;
        if !self.present.get(i).copied().unwrap_or(false) {
            return;
        }
        if self.tight[i] != aabb {
            self.view.boxes_changed();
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
        self.view.bodies_changed();
        let leaf = self.leaf_of[i];
        if leaf != NULL {
            self.remove_leaf(leaf);
            self.leaf_of[i] = NULL;
        }
        self.mark_moved(id);
    }

    fn pairs(&mut self, out: &mut Vec<Pair>) {
        self.pair_pass(out);
    }

    fn ray_traverse(&self, ray: &Ray, max_t: f32, visit: &mut dyn FnMut(u32, f32) -> f32) {
        let view = self.view.tree(&self.tight, &self.present, self.live);
        if !view.is_some_and(|tree| tree.ray_traverse(ray, max_t, visit)) {
            self.ray_traverse_impl(ray, max_t, visit);
        }
    }

    fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        match self.view.tree(&self.tight, &self.present, self.live) {
            Some(tree) => tree.aabb_traverse(aabb, visit),
            None => self.aabb_traverse_impl(aabb, visit),
        }
    }

    fn refresh(&mut self) {
        self.refit();
    }
}
