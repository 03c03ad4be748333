//! Applying pending insertions and moves, and walking up refitting.

use super::{DynamicBvh, NULL};

/// Above this fraction of the bodies waiting for insertion, a top-down rebuild of the
/// whole tree is cheaper (and better) than inserting them one by one.
const BULK_FRACTION: usize = 4;

impl DynamicBvh {
    /// Recomputes box, height and change flag from the children.
    #[inline]
    pub(super) fn recompute(&mut self, i: u32) {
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
    pub(super) fn fix_upwards(&mut self, start: u32) {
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
}
