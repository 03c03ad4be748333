//! Tree rotations: the incremental rebalancing applied on every walk up.

use super::{DynamicBvh, Node};

impl DynamicBvh {
    /// Swaps a child of `a` with a grandchild under the other child when that shrinks
    /// the surface area of the other child (the only box the swap changes).
    pub(super) fn rotate(&mut self, a: u32) {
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
}
