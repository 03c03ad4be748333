//! Top-down rebuild by median splits.

use super::{DynamicBvh, Node, NULL};

impl DynamicBvh {
    /// Rebuilds every internal node top-down by median splits on the longest axis of the
    /// leaf centres. Leaves (and their change flags) are kept.
    pub(super) fn rebuild(&mut self) {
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
}
