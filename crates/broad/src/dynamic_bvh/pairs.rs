//! The cached pair set and the two ways of searching the changed leaves' pairs: the
//! simultaneous self-traversal and one query per changed leaf.

use super::{DynamicBvh, NULL};
use crate::pair_sort::{merge_sorted, overlap_branchless, PairWriter};
use crate::{boxes_overlap, Pair};

/// With more than one leaf in this many changed, the simultaneous self-traversal (which
/// shares the descent among neighbouring changed leaves) beats one query per changed leaf
/// (which costs only the nodes around that leaf); measured: queries still win at 25%.
const SELF_TRAVERSAL_FRACTION: usize = 2;

impl DynamicBvh {
    /// The pair pass: searches again the pairs of changed leaves, replaces their cached
    /// pairs and filters the cache by the tight boxes into `out`.
    pub(super) fn pair_pass(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        self.refit();
        let all = std::mem::take(&mut self.all_changed);
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        if self.root != NULL {
            if all || self.moved_ids.len() * SELF_TRAVERSAL_FRACTION > self.live {
                self.stats.self_traversal_passes += 1;
                self.changed_pairs(self.root, &mut found);
            } else {
                self.stats.leaf_query_passes += !self.moved_ids.is_empty() as u64;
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
}
