//! Placing a leaf: the surface-area-heuristic descent and the new parent.

use super::{DynamicBvh, Node, NULL};
use impact_narrow::Aabb;

impl DynamicBvh {
    pub(super) fn new_leaf(&mut self, id: u32) -> u32 {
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

    pub(super) fn insert_leaf(&mut self, leaf: u32) {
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
    pub(super) fn replace_child(&mut self, parent: u32, old: u32, new: u32) {
        if parent == NULL {
            self.root = new;
        } else {
            let p = &mut self.nodes[parent as usize];
            let slot = (p.child[1] == old) as usize;
            p.child[slot] = new;
        }
    }
}
